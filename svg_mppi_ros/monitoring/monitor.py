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
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD

__all__ = ['MonitorEvent', 'MonitorSettings', 'MovabilityMonitor', 'obstacle_in_contact']

STALLED = 'stalled'
DEVIATING = 'deviating'
SLIPPING = 'slipping'
NO_PROGRESS = 'no progress'


@dataclass(frozen=True, slots=True)
class MonitorSettings:
    """
    Thresholds of Sec. III-C (defaults: the paper's).

    :param epsilon: wheel speed below which the robot counts as stalled [m/s] (epsilon).
    :param deviation: relative gap between measured and desired velocity that counts as
        ineffective motion (lambda).
    :param slip: wheel speed above which a robot that does not move is slipping [m/s] (mu).
    :param tau_replan: how long a condition must hold before replanning [s].
    :param contact_distance: how close an obstacle's footprint must be to the robot's to
        count as the one being pushed [m].
    :param progress_window: beyond the paper: fire when the robot, away from the goal,
        has stayed within ``progress_radius`` of one spot for this long [s]; 0 turns it
        off.
    :param progress_radius: see ``progress_window`` [m]. 0.5 m: MPPI that will not push
        a box hovers in front of it, 0.3-0.45 m from one spot (at 0.25 m five rooms of
        Table I ran into the stuck limit; docs/experiments/closed_loop.md).
    :param progress_name_distance: a no-progress event names the nearest movable obstacle
        within this distance of the footprint, or ``contact_distance`` if that is larger
        [m]. A robot that hovers in front of a box it will not push is near it, not on
        it (0.1 m, ``contact_distance``, names only what it touches, as the paper's
        conditions do).
    :param progress_needs_command: count a window as no progress only if the robot was
        asked to move (at or above ``epsilon``) on at least half its samples. Off by
        default: MPPI that will not push a box often stands still in front of it,
        commanding nothing, and that is the same failure as hovering. At the goal the
        window never fires either way.
    :param mass_threshold: an obstacle believed at or above this mass [kg] is never named
        (the planner already goes round it): the one named is the nearest one still
        believed movable. Beyond the paper; naming a box marked before changes nothing,
        and a robot could name the same marked box again and again while the box in its
        way, farther off, was never named. Default: the planner's threshold.
    """

    epsilon: float = 0.1
    deviation: float = 0.75
    slip: float = 0.1
    tau_replan: float = 30.0
    contact_distance: float = 0.10
    progress_window: float = 25.0
    progress_radius: float = 0.50
    progress_name_distance: float = 0.50
    progress_needs_command: bool = False
    mass_threshold: float = MASS_THRESHOLD

    def __post_init__(self) -> None:
        for name in ('epsilon', 'deviation', 'slip', 'tau_replan', 'contact_distance',
                     'progress_radius', 'progress_name_distance', 'mass_threshold'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'MonitorSettings.{name} must be a positive number, '
                                 f'got {value!r}')
        if not (math.isfinite(self.progress_window) and self.progress_window >= 0):
            raise ValueError('MonitorSettings.progress_window must be a number >= 0 '
                             f'(0: off), got {self.progress_window!r}')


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

    def __init__(self, settings: MonitorSettings = MonitorSettings()) -> None:
        self.settings = settings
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
                                             self.settings.mass_threshold)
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
