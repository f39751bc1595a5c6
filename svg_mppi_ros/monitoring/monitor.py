# Copyright 2026 The svg_mppi_ros authors
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.
"""Movability evaluation (paper Sec. III-C): notice a push that does not work."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from shapely.geometry import Polygon

from svg_mppi_ros.geometry import box_corners, FloatArray, obstacle_corners
from svg_mppi_ros.settings import check_ranges, setting
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD

__all__ = ['MonitorEvent', 'MonitorSettings', 'MovabilityMonitor', 'obstacle_in_contact']

STALLED = 'stalled'
DEVIATING = 'deviating'
SLIPPING = 'slipping'
NO_PROGRESS = 'no progress'


@dataclass(frozen=True, slots=True)
class MonitorSettings:
    """
    Thresholds of Sec. III-C (the paper's epsilon, lambda, mu and tau), and the window.

    Beyond the paper, the no-progress window: a robot that rocks against a jammed box
    flips the three conditions on and off, so their unbroken timer never reaches
    tau_replan.
    """

    epsilon: float = setting(0.1, 'Stalled: wheel speed below epsilon while asked to move '
                             '(Sec. III-C).', unit='m/s', low=0.0, above=True, high=10.0)
    deviation: float = setting(0.75, 'Deviating: |measured - desired| above lambda '
                               '|desired| (Sec. III-C).', low=0.0, above=True, high=10.0)
    slip: float = setting(0.1, 'Slipping: wheels faster than mu while the robot stands '
                          'still (Sec. III-C).', unit='m/s', low=0.0, above=True, high=10.0)
    tau_replan: float = setting(30.0, 'A condition must hold this long before replanning.',
                                unit='s', low=0.0, above=True, high=3600.0)
    contact_distance: float = setting(0.10, 'An obstacle this close to the robot footprint '
                                      'is the one being pushed.', unit='m', low=0.0,
                                      above=True, high=2.0)
    progress_window: float = setting(25.0, 'Beyond the paper: replan when the robot, away '
                                     'from the goal, stays within progress_radius for this '
                                     'long; 0 = off.', unit='s', low=0.0, high=3600.0)
    progress_radius: float = setting(0.50, 'See progress_window (0.5: MPPI that will not '
                                     'push a box hovers 0.3-0.45 m about one spot).',
                                     unit='m', low=0.0, above=True, high=10.0)
    progress_name_distance: float = setting(
        0.50, 'A no-progress event names the nearest movable obstacle this close to the '
        'robot footprint (a robot hovering in front of a box is near it, not on it).',
        unit='m', low=0.0, above=True, high=10.0)
    progress_needs_command: bool = setting(
        False, 'No progress counts only if the robot was asked to move on half the window '
        '(false: standing still in front of a box counts too).')

    def __post_init__(self) -> None:
        check_ranges(self)


@dataclass(frozen=True, slots=True)
class MonitorEvent:
    """
    The monitor fired: a condition held for ``held_s`` seconds.

    :param obstacle: name of the obstacle in contact (nearest, believed movable), or
        ``None`` if no such obstacle touches the robot.
    """

    t: float
    condition: str
    held_s: float
    obstacle: str | None
    distance_m: float | None


class MovabilityMonitor:
    """
    Times the three conditions of Sec. III-C and fires after ``tau_replan``.

    Each update gets the desired velocity (the command), the wheel velocity (odometry)
    and the robot pose; the measured velocity comes from pose differences. Conditions,
    judged on the planar speed:

    * stalled: the robot is asked to move (|desired| >= epsilon) but its wheels turn
      slower than epsilon;
    * deviating: |measured - desired| > lambda |desired|, with |desired| >= epsilon;
    * slipping: the wheels turn faster than mu while the robot stands still (measured
      speed below mu).

    The timer starts when any condition holds and resets when none does, at the goal,
    and after firing. Time is an argument (simulated or ROS time).

    Beyond the paper, a fourth trigger with its own window (``progress_window``): the
    robot, asked to move (|desired| >= epsilon on at least half the samples), has stayed
    within ``progress_radius`` of the window's mean position for the whole window. A robot
    that rocks against a jammed box flips the three conditions on and off, so their
    unbroken timer never reaches tau_replan; this one sees that it gets nowhere.
    """

    def __init__(self, settings: MonitorSettings = MonitorSettings(),
                 mass_threshold: float = MASS_THRESHOLD) -> None:
        self.settings = settings
        self.mass_threshold = mass_threshold     # never named at or above it: fixed already
        self._since: float | None = None
        self._last_pose: FloatArray | None = None
        self._last_t: float | None = None
        self._window: deque[tuple[float, float, float, bool]] = deque()

    def reset(self) -> None:
        """Forget the timer and the last pose (after a replan, or a new goal)."""
        self._since = None
        self._last_pose = None
        self._last_t = None
        self._window.clear()

    @property
    def timer_s(self) -> float:
        """How long the current condition has held (0 when none holds)."""
        if self._since is None or self._last_t is None:
            return 0.0
        return self._last_t - self._since

    def conditions(self, desired: FloatArray, wheels: FloatArray | None, measured: FloatArray
                   ) -> list[str]:
        """
        Return the conditions that hold for these body-frame velocities (vx, vy, wz).

        Without wheel velocities (``wheels`` is ``None``: no odometry) only deviating can
        be judged: stalled and slipping compare the wheels with the command or the motion.
        """
        s = self.settings
        want = float(np.hypot(desired[0], desired[1]))
        move = float(np.hypot(measured[0], measured[1]))
        gap = float(np.hypot(measured[0] - desired[0], measured[1] - desired[1]))
        held = []
        if wheels is not None:
            turn = float(np.hypot(wheels[0], wheels[1]))
            if want >= s.epsilon and turn < s.epsilon:
                held.append(STALLED)
        if want >= s.epsilon and gap > s.deviation * want:
            held.append(DEVIATING)
        if wheels is not None and turn > s.slip and move < s.slip:
            held.append(SLIPPING)
        return held

    def update(self, t: float, desired: FloatArray, wheels: FloatArray | None, pose: FloatArray,
               obstacles: Sequence[BoxObstacle],
               robot_size: tuple[float, float] = (0.517, 0.517),
               goal_reached: bool = False) -> MonitorEvent | None:
        """
        Feed one sample; return an event when a condition has held for ``tau_replan``.

        :param t: time [s].
        :param desired: commanded body-frame velocity (vx, vy, wz).
        :param wheels: body-frame velocity the wheels report (odometry twist); ``None``
            without odometry (then only deviating and no progress are judged).
        :param pose: robot pose (x, y, yaw).
        :param obstacles: obstacles with current poses and believed masses.
        """
        pose = np.asarray(pose, float)
        desired = np.asarray(desired, float)
        wheels = None if wheels is None else np.asarray(wheels, float)
        measured = self._measured(t, pose)
        finite = np.all(np.isfinite(desired)) and (wheels is None or np.all(np.isfinite(wheels)))
        if goal_reached or measured is None or not finite:
            self._since = None
            if goal_reached:
                self._window.clear()
            return None
        stuck = self._no_progress(t, pose, desired)
        held = self.conditions(desired, wheels, measured)
        if not held:
            self._since = None
        elif self._since is None:
            self._since = t
        duration = 0.0 if self._since is None else t - self._since
        if duration >= self.settings.tau_replan:
            condition = held[0]
        elif stuck is not None:
            condition, duration = NO_PROGRESS, stuck
        else:
            return None
        self._since = None
        self._window.clear()
        reach = self.settings.contact_distance
        if condition == NO_PROGRESS:
            reach = max(reach, self.settings.progress_name_distance)
        name, distance = obstacle_in_contact(pose, robot_size, obstacles, reach,
                                             self.mass_threshold)
        return MonitorEvent(t, condition, duration, name, distance)

    def _no_progress(self, t: float, pose: FloatArray, desired: FloatArray) -> float | None:
        """Return the window's span if the robot has got nowhere over it, else ``None``."""
        s = self.settings
        if s.progress_window <= 0.0:
            return None
        window = self._window
        window.append((t, float(pose[0]), float(pose[1]),
                       bool(math.hypot(desired[0], desired[1]) >= s.epsilon)))
        while len(window) > 1 and window[1][0] <= t - s.progress_window:
            window.popleft()
        span = t - window[0][0]
        if span < s.progress_window:
            return None
        samples = np.array(window)
        if s.progress_needs_command and samples[:, 3].mean() < 0.5:
            return None
        xy = samples[:, 1:3]
        spread = float(np.max(np.linalg.norm(xy - xy.mean(axis=0), axis=1)))
        return span if spread < s.progress_radius else None

    def _measured(self, t: float, pose: FloatArray) -> FloatArray | None:
        """Body-frame velocity from the last two poses; ``None`` on the first sample."""
        last, last_t = self._last_pose, self._last_t
        self._last_pose, self._last_t = pose.copy(), t
        if last is None or last_t is None or t <= last_t:
            return None
        dt = t - last_t
        dx, dy = (pose[:2] - last[:2]) / dt
        c, s = math.cos(pose[2]), math.sin(pose[2])
        dyaw = (pose[2] - last[2] + math.pi) % (2 * math.pi) - math.pi
        return np.array([c * dx + s * dy, -s * dx + c * dy, dyaw / dt])


def obstacle_in_contact(pose: FloatArray, robot_size: tuple[float, float],
                        obstacles: Sequence[BoxObstacle], contact_distance: float,
                        mass_threshold: float = math.inf
                        ) -> tuple[str | None, float | None]:
    """
    Return the obstacle the robot is pushing, and its distance [m].

    That is the nearest obstacle that is not static, and believed lighter than
    ``mass_threshold``, within ``contact_distance`` of the robot's footprint; (None,
    None) if there is none.
    """
    robot = Polygon(box_corners(pose[0], pose[1], pose[2], robot_size[0], robot_size[1]))
    best: tuple[str | None, float | None] = (None, None)
    for o in obstacles:
        if o.static or o.mass is None or o.mass >= mass_threshold:
            continue
        d = robot.distance(Polygon(obstacle_corners(o)))
        if d <= contact_distance and (best[1] is None or d < best[1]):
            best = (o.name, float(d))
    return best
