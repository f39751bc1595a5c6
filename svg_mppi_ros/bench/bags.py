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
"""
Recorded runs, read without ROS: the run's picture and its mass beliefs replayed.

Bags are read with rosbags (MCAP or sqlite3), so ``svg-mppi bag plot`` and ``bag beliefs``
load no rclpy; recording and playing them is the ROS layer's (graph/bag.py).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from pathlib import Path
import sys

import numpy as np
from rosbags.typesys import get_typestore, Stores
from svg_mppi_ros.geometry import yaw_of_quaternion
from svg_mppi_ros.monitoring.belief_format import estimates_from_message
from svg_mppi_ros.monitoring.estimation import EstimationSettings
from svg_mppi_ros.monitoring.estimator import MassEstimator
from svg_mppi_ros.simulation.runner import RunResult
from svg_mppi_ros.world import GOAL_TOLERANCE

__all__ = ['BagBeliefs', 'BagError', 'beliefs_from_bag', 'open_reader', 'run_from_bag']


class BagError(RuntimeError):
    """A bag cannot be written or read; the message names the path and the problem."""


def open_reader(path: Path):
    from rosbags.rosbag2 import Reader
    if not (path / 'metadata.yaml').exists():
        raise BagError(f'{path}: not a rosbag2 folder (no metadata.yaml)')
    try:
        reader = Reader(path)
        reader.open()
    except Exception as error:  # noqa: B902 - rosbags raises its own errors per storage
        raise BagError(f'{path}: cannot read the bag: {error}') from error
    return reader


def run_from_bag(bag: str | Path, world, goal_tolerance: float = GOAL_TOLERANCE):
    """
    Return what a recorded run did, as a :class:`RunResult` (for the run picture).

    Trajectory from the robot's pose topic; obstacles' start and end poses from the first
    and last message of theirs; every path the planner published. The contact force is
    not observable from topics (NaN).
    """
    path = Path(bag)
    reader = open_reader(path)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    topics = {world.robot.topic: world.robot.name}
    topics.update({o.topic: o.name for o in world.obstacles})
    first: dict[str, tuple[float, float, float]] = {}
    last: dict[str, tuple[float, float, float]] = {}
    robot, times, paths = [], [], []
    try:
        expected = dict.fromkeys(topics, 'geometry_msgs/msg/PoseStamped')
        expected['/svg_mppi/path'] = 'nav_msgs/msg/Path'
        wanted = []
        for c in reader.connections:
            if c.topic not in expected:
                continue
            if c.msgtype != expected[c.topic]:
                print(f'bag: {path}: {c.topic} holds {c.msgtype}, expected '
                      f'{expected[c.topic]}; skipped', file=sys.stderr)
                continue
            wanted.append(c)
        recorded = {c.topic for c in wanted}
        missing = [o.name for o in world.obstacles
                   if not o.static and o.topic not in recorded]
        if world.robot.topic not in recorded or missing:
            absent = ([world.robot.name] if world.robot.topic not in recorded else []) + missing
            raise BagError(f'{path}: no poses of {", ".join(absent[:5])}'
                           f'{" ..." if len(absent) > 5 else ""} (world {world.name}, '
                           f'{world.source}); was the bag recorded with another world?')
        for connection, stamp, data in reader.messages(connections=wanted):
            try:
                msg = typestore.deserialize_cdr(data, connection.msgtype)
            except Exception as error:  # noqa: B902 - rosbags raises its own per type
                raise BagError(f'{path}: a message on {connection.topic} cannot be decoded '
                               f'({type(error).__name__}: {error})') from error
            if connection.topic == '/svg_mppi/path':
                points = np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])
                if len(points):
                    paths.append(points)
                continue
            p, q = msg.pose.position, msg.pose.orientation
            pose = (p.x, p.y, yaw_of_quaternion(q.x, q.y, q.z, q.w))
            name = topics[connection.topic]
            first.setdefault(name, pose)
            last[name] = pose
            if name == world.robot.name:
                robot.append(pose)
                times.append(stamp * 1e-9)
    finally:
        reader.close()
    if not robot:
        raise BagError(f'{path}: no messages on the robot topic {world.robot.topic}')
    trajectory = np.array(robot)
    start = np.array([first.get(o.name, (o.pose.x, o.pose.y, o.pose.yaw))
                      for o in world.obstacles]).reshape(-1, 3)
    end = np.array([last.get(o.name, (o.pose.x, o.pose.y, o.pose.yaw))
                    for o in world.obstacles]).reshape(-1, 3)
    goal = np.asarray(world.goal)
    distance = np.hypot(*(trajectory[:, :2] - goal).T)
    reached = bool(np.any(distance <= goal_tolerance))
    moving = np.nonzero(np.hypot(*(trajectory[:, :2] - trajectory[0, :2]).T) > 0.02)[0]
    t0 = times[moving[0]] if len(moving) else times[0]
    t1 = times[int(np.argmax(distance <= goal_tolerance))] if reached else times[-1]
    pushes = {o.name: float(np.hypot(*(end[k, :2] - start[k, :2])))
              for k, o in enumerate(world.obstacles) if not o.static}
    return RunResult(world=world.name, method='ros graph', path_found=bool(paths),
                     planner_time_s=math.nan, reached=reached, exec_time_s=t1 - t0,
                     cumulative_force_kN=math.nan, replans=max(0, len(paths) - 1),
                     pushes=pushes, reason='goal reached' if reached else 'not reached',
                     trajectory=trajectory, obstacles_start=start, obstacles_end=end,
                     paths=tuple(paths))


@dataclass(frozen=True)
class BagBeliefs:
    """
    The mass beliefs of a recorded run: replayed into the estimator, and as recorded.

    :param replayed: per box, (t, estimate) after every cycle that changed it; ``t`` in
        seconds of the bag's clock (receipt), from its first message.
    :param recorded: (t, estimates) of every ``svg_mppi/mass_beliefs`` message in the bag.
    :param marks: per box, when the replay first called it immovable (probably heavy, and stalled).
    """

    replayed: dict[str, list]
    recorded: list
    marks: dict[str, float]


def beliefs_from_bag(bag: str | Path, world, settings=None, rate: float = 12.5,
                     pose_timeout: float = 0.5, mass_threshold: float = 30.0) -> BagBeliefs:
    """
    Replay a recorded run into the mass estimator as the movability monitor ran it.

    The monitor judges ``rate`` times a second on the latest poses; so does this, on the
    bag's clock: at each tick with a new robot pose it feeds the estimator that pose's
    stamp, every body's latest pose, and the command in force since the last tick (the
    latest ``cmd_vel``, Twist or TwistStamped, if not older than ``pose_timeout``).
    The ticks fall where the recording's clock puts them, not where the node's fell, so
    the two agree to the sampling of the poses, not to the bit.

    :param settings: :class:`svg_mppi_ros.monitoring.estimation.EstimationSettings` (the monitor's
        defaults if ``None``); ``mass_threshold`` the planner's [kg].
    """
    settings = settings or EstimationSettings()
    path = Path(bag)
    estimator = MassEstimator(world, settings, mass_threshold=mass_threshold)
    reader = open_reader(path)
    typestore = get_typestore(Stores.ROS2_JAZZY)
    bodies = {world.robot.topic: world.robot.name}
    bodies.update({o.topic: o.name for o in world.obstacles if not o.static})
    index = {o.name: k for k, o in enumerate(world.obstacles)}
    poses = np.array([[o.pose.x, o.pose.y, o.pose.yaw] for o in world.obstacles]).reshape(-1, 3)
    robot: tuple[float, np.ndarray] | None = None
    command: tuple[float, np.ndarray] | None = None
    command_since = np.zeros(3)
    last_stamp = None
    replayed: dict[str, list] = {}
    recorded: list = []
    marks: dict[str, float] = {}
    t0 = next_tick = None
    period = 1.0 / rate

    def tick(now: float) -> None:
        nonlocal command_since, last_stamp
        if robot is None or robot[0] == last_stamp:
            return
        last_stamp = robot[0]
        desired = np.zeros(3)
        if command is not None and now - command[0] <= pose_timeout:
            desired = command[1]
        for name in estimator.observe(robot[0], robot[1], poses, command_since):
            e = estimator.beliefs[name].summary()
            replayed.setdefault(name, []).append((now - t0, e))
        for name in estimator.immovable():
            marks.setdefault(name, now - t0)
        command_since = desired

    try:
        wanted = [c for c in reader.connections if c.topic in bodies
                  or c.topic.endswith('cmd_vel') or c.topic.endswith('svg_mppi/mass_beliefs')]
        if world.robot.topic not in {c.topic for c in wanted}:
            raise BagError(f'{path}: no poses of {world.robot.name} on {world.robot.topic} '
                           f'(world {world.name}); was the bag recorded with another world?')
        for connection, stamp, data in reader.messages(connections=wanted):
            now = stamp * 1e-9
            if t0 is None:
                t0 = next_tick = now
            while next_tick <= now:
                tick(next_tick)
                next_tick += period
            try:
                msg = typestore.deserialize_cdr(data, connection.msgtype)
            except Exception as error:  # noqa: B902 - rosbags raises its own per type
                raise BagError(f'{path}: a message on {connection.topic} cannot be decoded '
                               f'({type(error).__name__}: {error})') from error
            if connection.topic in bodies:
                p, q = msg.pose.position, msg.pose.orientation
                pose = np.array([p.x, p.y, yaw_of_quaternion(q.x, q.y, q.z, q.w)])
                if not np.all(np.isfinite(pose)):
                    continue
                name = bodies[connection.topic]
                if name == world.robot.name:
                    robot = (msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec, pose)
                else:
                    poses[index[name]] = pose
            elif connection.topic.endswith('cmd_vel'):
                twist = msg.twist if connection.msgtype.endswith('TwistStamped') else msg
                command = (now, np.array([twist.linear.x, twist.linear.y, twist.angular.z]))
            else:
                recorded.append((now - t0, estimates_from_message(msg)[0]))
    finally:
        reader.close()
        estimator.close()
    return BagBeliefs(replayed, recorded, marks)
