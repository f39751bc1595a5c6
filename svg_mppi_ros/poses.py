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
"""Motion-capture poses: checked, kept per body, and turned into the world the nodes act on."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
import math
import threading
from typing import Sequence

import numpy as np

from svg_mppi_ros.geometry import FloatArray, separation, yaw_of_quaternion
from svg_mppi_ros.text import short
from svg_mppi_ros.world import Bounds, Pose2D, World

__all__ = ['AREA_MARGIN', 'BodyState', 'MAX_PATH_POSES', 'measured_pose', 'observed_world',
           'ObservedWorld', 'outside', 'path_problem', 'PoseBook', 'StampedPose',
           'STAMP_SOURCES']

AREA_MARGIN = 2.0       # [m] how far outside the room a measured pose or waypoint may lie
MAX_HEIGHT = 10.0       # [m]
MAX_PATH_POSES = 5000   # a path of 250 m at 5 cm spacing; ours have tens


def outside(area: Bounds, margin: float) -> str:
    """Say what "outside the room" means, for a refusal."""
    return (f'more than {margin:g} m outside the room (x in [{area.x_min:g}, '
            f'{area.x_max:g}], y in [{area.y_min:g}, {area.y_max:g}])')


def path_problem(waypoints: FloatArray, area: Bounds,
                 margin: float = AREA_MARGIN) -> str | None:
    """
    Return why a path (n, 2) must not be followed, or ``None``.

    Refused: more than ``MAX_PATH_POSES`` waypoints, a non-finite one, or one more than
    ``margin`` outside ``area``. An empty path is valid: it means stop.
    """
    if len(waypoints) > MAX_PATH_POSES:
        return f'{len(waypoints)} poses, at most {MAX_PATH_POSES} expected'
    if len(waypoints) == 0:
        return None
    finite = np.isfinite(waypoints).all(axis=1)
    if not finite.all():
        k = int(np.argmin(finite))
        return f'waypoint {k} is not finite: {waypoints[k].tolist()}'
    low = np.array([area.x_min - margin, area.y_min - margin])
    high = np.array([area.x_max + margin, area.y_max + margin])
    out = ((waypoints < low) | (waypoints > high)).any(axis=1)
    if out.any():
        k = int(np.argmax(out))
        x, y = waypoints[k]
        return f'waypoint {k} at ({x:.4g}, {y:.4g}) is {outside(area, margin)}'
    return None


STAMP_SOURCES = ('header', 'receipt')
# A position of exactly (0, 0, 0) is what Vicon bridges publish for an occluded body.
_ORIGIN = 1e-9
# A quaternion whose norm is this far from 1 is not a rotation a tracker would send.
_QUATERNION_TOLERANCE = 1e-3


def measured_pose(position: Sequence[float], quaternion: Sequence[float], frame_id: str,
                  expected_frame: str, area: Bounds | None = None,
                  margin: float = AREA_MARGIN) -> tuple[FloatArray | None, str | None]:
    """
    Check one motion-capture pose; return (x, y, yaw) or ``None`` and why it is refused.

    Refused: a NaN or infinity; a position at exactly the origin (an occluded body, as
    ros2-vicon-receiver and vrpn bridges publish it); a quaternion of norm 0 or further
    than 1e-3 from 1; a frame other than ``expected_frame``; a position more than
    ``margin`` outside ``area`` (the room; a 1e12 is a broken stream, not a pose) or
    higher than ``MAX_HEIGHT``. Plain floats, no arrays: it runs for every pose of every
    body, a few thousand times a second.

    :param position: (x, y, z) [m].
    :param quaternion: (x, y, z, w).
    :param area: the room's bounds, or ``None`` for no area check.
    """
    px, py, pz = (float(v) for v in position)
    qx, qy, qz, qw = (float(v) for v in quaternion)
    if not all(map(math.isfinite, (px, py, pz, qx, qy, qz, qw))):
        return None, (f'not finite: position {[px, py, pz]}, orientation '
                      f'{[qx, qy, qz, qw]}')
    if frame_id != expected_frame:
        return None, f'in frame {short(frame_id, 40)}, expected {expected_frame!r}'
    if abs(px) < _ORIGIN and abs(py) < _ORIGIN and abs(pz) < _ORIGIN:
        return None, 'at the origin (0, 0, 0): an occluded body'
    if area is not None and not area.contains(px, py, margin):
        return None, f'at ({px:.4g}, {py:.4g}), {outside(area, margin)}'
    if abs(pz) > MAX_HEIGHT:
        return None, f'at height {pz:.4g} m, more than {MAX_HEIGHT:g} m from the floor'
    norm = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    if abs(norm - 1.0) > _QUATERNION_TOLERANCE:
        return None, f'orientation is not a unit quaternion (norm {norm:.4g})'
    qx, qy, qz, qw = qx / norm, qy / norm, qz / norm, qw / norm
    return np.array([px, py, yaw_of_quaternion(qx, qy, qz, qw)]), None


@dataclass(frozen=True, slots=True)
class StampedPose:
    """
    A valid pose (x, y, yaw) with when it was measured and when it arrived [s].

    Its age counts from the earlier of the two: a stamp from the future (a clock ahead of
    this one) cannot keep a pose fresh after it stops arriving.
    """

    pose: FloatArray
    stamp: float
    frame_id: str
    received: float

    def age(self, now: float) -> float:
        """Return how old the pose is at ``now`` [s]."""
        return now - min(self.stamp, self.received)


class BodyState:
    """What the book knows of a body: ``fresh``, ``held``, ``unknown`` or ``waiting``."""

    FRESH = 'fresh'       # a valid pose within pose_timeout
    HELD = 'held'         # older: the last valid pose stands in (an occluded box)
    UNKNOWN = 'unknown'   # no valid pose for obstacle_pose_timeout
    WAITING = 'waiting'   # never measured, and obstacle_pose_timeout has not passed


class PoseBook:
    """
    The latest valid pose of every tracked body, with freshness and rejections (thread-safe).

    Poses arrive on their own threads; the nodes act on a consistent snapshot. Invalid
    messages (:func:`measured_pose`) never replace a valid pose; for the robot they make
    its pose unfit at once. A body's velocity is estimated from its poses over
    ``velocity_window``.

    :param robot: the robot's name (its pose must be fresh; the others may be held).
    :param stamp_source: ``header`` (the pose's own stamp) or ``receipt`` (arrival time),
        the time a pose counts as measured.
    :param started: when tracking began [s]: a body never measured becomes unknown
        ``obstacle_pose_timeout`` after it. Default: the arrival of the first pose of any
        body (a replayed bag's clock may start anywhere).
    """

    def __init__(self, names: Sequence[str], frame_id: str, robot: str | None = None,
                 stamp_source: str = 'header', started: float | None = None,
                 velocity_window: float = 0.16) -> None:
        if stamp_source not in STAMP_SOURCES:
            raise ValueError(f'stamp_source {stamp_source!r}: expected one of '
                             f'{", ".join(STAMP_SOURCES)}')
        self.names = tuple(names)
        self.frame_id = frame_id
        self.robot = robot if robot is not None else (self.names[0] if self.names else '')
        self.stamp_source = stamp_source
        self.started = started
        self.velocity_window = velocity_window
        self._lock = threading.Lock()
        self._latest: dict[str, StampedPose] = {}
        self._invalid: dict[str, str] = {}
        self._history: dict[str, deque[tuple[float, FloatArray]]] = {
            n: deque(maxlen=64) for n in self.names}
        self._skews: dict[str, deque[float]] = {n: deque(maxlen=25) for n in self.names}
        self.rejected: dict[str, int] = dict.fromkeys(self.names, 0)

    def update(self, name: str, pose: FloatArray, stamp: float, frame_id: str,
               received: float | None = None) -> None:
        """
        Record a valid measurement of ``name`` (names not tracked are ignored).

        :param stamp: the pose's header stamp [s].
        :param received: when it arrived [s] (default: ``stamp``).
        """
        if name not in self._history:
            return
        received = stamp if received is None else float(received)
        measured = float(stamp) if self.stamp_source == 'header' else received
        entry = StampedPose(np.asarray(pose, float).copy(), measured, frame_id, received)
        with self._lock:
            if self.started is None:
                self.started = received
            self._latest[name] = entry
            self._invalid.pop(name, None)
            self._skews[name].append(received - float(stamp))
            history = self._history[name]
            if not history or measured > history[-1][0]:
                history.append((measured, entry.pose))

    def reject(self, name: str, reason: str) -> None:
        """Count a refused message of ``name``; the robot's pose is unfit until the next."""
        if name not in self._history:
            return
        with self._lock:
            self.rejected[name] += 1
            if name == self.robot:
                self._invalid[name] = reason

    def hold(self, name: str, pose: FloatArray) -> None:
        """Replace the stand-in pose of a held body (its stamps stay: it is an estimate)."""
        with self._lock:
            entry = self._latest.get(name)
            if entry is not None:
                self._latest[name] = replace(entry, pose=np.asarray(pose, float).copy())

    def missing(self) -> list[str]:
        """Return the names never measured."""
        with self._lock:
            return [n for n in self.names if n not in self._latest]

    def latest(self, name: str) -> StampedPose | None:
        """Return the latest valid measurement of ``name``, or ``None``."""
        with self._lock:
            return self._latest.get(name)

    def robot_problem(self, now: float, timeout: float) -> str | None:
        """Return why the robot's pose must not be acted on at ``now``, or ``None``."""
        with self._lock:
            entry = self._latest.get(self.robot)
            invalid = self._invalid.get(self.robot)
        if invalid is not None:
            return f'pose of {self.robot} is {invalid}'
        if entry is None:
            return f'no pose of {self.robot} yet'
        age = entry.age(now)
        if age > timeout:
            return f'pose of {self.robot} is {age:.2f} s old (pose_timeout {timeout:g} s)'
        return None

    def state(self, name: str, now: float, pose_timeout: float,
              obstacle_timeout: float) -> str:
        """Return the :class:`BodyState` of ``name`` at ``now``."""
        with self._lock:
            entry = self._latest.get(name)
        if entry is None:
            if self.started is None or now - self.started <= obstacle_timeout:
                return BodyState.WAITING
            return BodyState.UNKNOWN
        age = entry.age(now)
        if age <= pose_timeout:
            return BodyState.FRESH
        return BodyState.HELD if age <= obstacle_timeout else BodyState.UNKNOWN

    def skew(self, name: str) -> float | None:
        """
        Return receipt minus header stamp of ``name``'s recent poses [s], or ``None``.

        The least over the last poses: transport and publishing delays only add to it, so
        what is left is the motion-capture computer's clock against this one (plus the
        quickest delivery, a millisecond or so on a LAN).
        """
        with self._lock:
            skews = list(self._skews.get(name, ()))
        return float(min(skews)) if len(skews) >= 10 else None

    def poses(self) -> dict[str, FloatArray]:
        """Return the latest valid pose of every measured body."""
        with self._lock:
            return {n: e.pose.copy() for n, e in self._latest.items()}

    def velocity(self, name: str) -> FloatArray:
        """
        Estimate the world-frame motion (vx, vy, wz) of ``name`` from its recent poses.

        Differences the newest pose with the oldest within ``velocity_window`` of it;
        zero with fewer than two poses.
        """
        with self._lock:
            history = list(self._history.get(name, ()))
        if len(history) < 2:
            return np.zeros(3)
        t1, p1 = history[-1]
        t0, p0 = history[-2]
        for t, p in reversed(history[:-1]):
            if t1 - t > self.velocity_window:
                break
            t0, p0 = t, p
        dt = t1 - t0
        if dt <= 0:
            return np.zeros(3)
        dyaw = (p1[2] - p0[2] + math.pi) % (2 * math.pi) - math.pi
        return np.array([(p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt, dyaw / dt])


@dataclass(frozen=True, slots=True)
class ObservedWorld:
    """
    The beliefs at the measured poses, and the obstacles whose poses are not fresh.

    :param held: obstacles whose last valid pose stands in (occluded, or silent less than
        ``obstacle_pose_timeout``), moved out of the robot's footprint where it overlaps
        them (the robot is pushing a box it hides from the cameras).
    :param unknown: obstacles with no valid pose for ``obstacle_pose_timeout``: at their
        last pose (or the world file's) and believed immovable.
    """

    world: World
    held: tuple[str, ...]
    unknown: tuple[str, ...]


def observed_world(beliefs: World, book: PoseBook, now: float, pose_timeout: float,
                   obstacle_timeout: float, unknown_mass: float) -> ObservedWorld:
    """
    Return the world the nodes act on: every tracked obstacle at its latest valid pose.

    A held obstacle that the robot's footprint overlaps is moved out of it along the
    shortest way and the book remembers the move, so a box pushed while the robot hides
    it travels with the robot. An unknown obstacle keeps its last pose and gets
    ``unknown_mass`` (neither planned through nor pushed in the clones).
    """
    robot = book.latest(beliefs.robot.name)
    poses: dict[str, Pose2D] = {}
    held, unknown = [], []
    for obstacle in beliefs.obstacles:
        if obstacle.static or obstacle.name not in book.names:
            continue
        state = book.state(obstacle.name, now, pose_timeout, obstacle_timeout)
        entry = book.latest(obstacle.name)
        pose = None if entry is None else entry.pose
        if state == BodyState.HELD and robot is not None and pose is not None:
            shift = separation(robot.pose, beliefs.robot.size, pose, obstacle.size)
            if np.any(shift):
                pose = pose + np.array([shift[0], shift[1], 0.0])
                book.hold(obstacle.name, pose)
            held.append(obstacle.name)
        elif state == BodyState.UNKNOWN:
            unknown.append(obstacle.name)
        if pose is not None:
            poses[obstacle.name] = Pose2D(*map(float, pose))
    world = beliefs.with_obstacle_poses(poses)
    for name in unknown:
        if (world.obstacle(name).mass or 0.0) < unknown_mass:
            world = world.with_obstacle_mass(name, unknown_mass)
    return ObservedWorld(world, tuple(held), tuple(unknown))
