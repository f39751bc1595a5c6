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
"""What every node shares: loading the world file, tracking poses, the main loop."""

from __future__ import annotations

import math
import sys
import threading
import time
from typing import Callable

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
import numpy as np
import rclpy
from rclpy.exceptions import InvalidHandle
from rclpy.executors import Executor, ExternalShutdownException, SingleThreadedExecutor
from rclpy.impl.implementation_singleton import rclpy_implementation
from rclpy.node import Node
from rclpy.serialization import deserialize_message
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String
from svg_mppi_ros.monitoring.belief_format import records_from_message
from svg_mppi_ros.monitoring.belief_state import BeliefState, parse_mark_request, Status
from svg_mppi_ros.monitoring.estimation import EstimationSettings, MassEstimate
from svg_mppi_ros.nodes import qos, topics
from svg_mppi_ros.nodes.conversions import beliefs_message, estimates_from_message, \
    stamp_seconds, waypoints_from_path
from svg_mppi_ros.nodes.process import block_sigint, capture_stop_signals
from svg_mppi_ros.poses import (MAX_PATH_POSES, measured_pose, observed_world, ObservedWorld,
                                path_problem, PoseBook)
from svg_mppi_ros.share import package_share, resolve_world_file
from svg_mppi_ros.text import short
from svg_mppi_ros.world import load_world, World, WorldFileError

__all__ = ['BeliefInput', 'NodeStartError', 'PoseInput', 'block_sigint',
           'load_world_parameter', 'now_seconds', 'package_share', 'resolve_world_file',
           'run_node', 'tracked_bodies']


class NodeStartError(RuntimeError):
    """The node cannot start (bad parameter or world file); the message says why."""


def load_world_parameter(node: Node) -> World:
    """
    Load the world named by the ``world_file`` parameter.

    :raises NodeStartError: if the parameter is empty or the file breaks the schema.
    """
    path = node.get_parameter('world_file').value
    if not path:
        raise NodeStartError('parameter world_file is empty: give the world YAML file, e.g. '
                             '--ros-args -p world_file:=config/worlds/hallway.yaml')
    try:
        return load_world(resolve_world_file(path))
    except WorldFileError as error:
        raise NodeStartError(str(error)) from error


# A Path of MAX_PATH_POSES poses is about 80 bytes a pose on the wire.
PATH_BYTES = 128 * MAX_PATH_POSES + 4096


def subscribe_bounded(node: Node, msg_type, topic: str, callback: Callable, qos_profile,
                      max_bytes: int, refused: Callable[[str], None]):
    """
    Subscribe to ``topic``, refusing a message larger than ``max_bytes`` before decoding it.

    rclpy turns a message into Python objects before any callback sees it: a Path of
    100 000 poses held the executor (and every command) for seconds. The subscription
    takes the serialized bytes; a message too large is refused by its length, unread, and
    ``refused`` is told why.
    """
    def take(data: bytes) -> None:
        if len(data) > max_bytes:
            refused(f'{len(data)} bytes, at most {max_bytes} expected')
            return
        callback(deserialize_message(data, msg_type))
    return node.create_subscription(msg_type, topic, take, qos_profile, raw=True)


class Repeats:
    """
    Tell whether a line is worth saying: a new one at once, the same again every ``period`` s.

    For refusals of input from outside (goals, paths, names): a person sending a wrong
    goal from RViz hears about every one, a publisher repeating one bad message at 100 Hz
    does not flood the log. rclpy's ``throttle_duration_sec`` throttles a call site, and
    so would swallow a second, different refusal. The caller logs (``if repeats.fresh(
    text): logger.error(text)``): rclpy fixes a call site's severity at its first call.
    """

    def __init__(self, period: float = 2.0, memory: int = 64) -> None:
        self.period = period
        self.memory = memory
        self.said: dict[str, float] = {}

    def fresh(self, text: str) -> bool:
        """Return whether ``text`` should be said now (and remember that it was)."""
        now = time.monotonic()
        if now - self.said.get(text, -math.inf) < self.period:
            return False
        if len(self.said) >= self.memory:
            self.said = {t: w for t, w in self.said.items() if now - w < self.period}
        self.said[text] = now
        return True


def checked_waypoints(msg, world: World):
    """Return a Path message's waypoints (n, 2) and why they are refused (or ``None``)."""
    if len(msg.poses) > MAX_PATH_POSES:
        return np.zeros((0, 2)), f'{len(msg.poses)} poses, at most {MAX_PATH_POSES} expected'
    waypoints = waypoints_from_path(msg)
    if len(waypoints) and msg.header.frame_id != world.frame_id:
        return np.zeros((0, 2)), (f'frame {short(msg.header.frame_id, 40)}, expected '
                                  f'{world.frame_id!r}')
    problem = path_problem(waypoints, world.bounds)
    return (np.zeros((0, 2)), problem) if problem else (waypoints, None)


def now_seconds(node: Node) -> float:
    """Return the node's clock (ROS time under use_sim_time) in seconds."""
    return node.get_clock().now().nanoseconds * 1e-9


def tracked_bodies(world: World) -> list[tuple[str, str]]:
    """
    Return (name, topic) of every body whose pose comes from motion capture.

    The robot and every obstacle that is not static: walls and fixed furniture stay where
    the world file puts them (a real Vicon does not track walls), so no node waits for,
    or stops on, a wall's pose.
    """
    return [(world.robot.name, world.robot.topic)] + [
        (o.name, o.topic) for o in world.obstacles if not o.static]


RCLError = rclpy_implementation.RCLError


def _never(msg: PoseStamped) -> None:
    """Stand in for a callback no executor will call (the subscriptions are polled)."""


class PoseInput:
    """
    The PoseStamped topic of every tracked body, checked into a book ``pose_rate`` times a second.

    Motion capture publishes every body at 100 Hz or more; a Python callback per message
    (a few thousand a second in a dense room) took most of a core in each node. So the
    subscriptions keep only their latest message (depth 1) and belong to a helper node
    that no executor spins (``<node>_poses``); a timer of the node takes each one's latest
    pose ``pose_rate`` times a second. A refused message
    (:func:`~svg_mppi_ros.poses.measured_pose`) is logged, at most every 2 s per body. A
    receipt-minus-stamp skew above 0.1 s (the motion-capture computer's clock against this
    one) is logged once, with the value.
    """

    WARN_EVERY = 2.0
    SKEW_LIMIT = 0.1

    def __init__(self, node: Node, world: World) -> None:
        self.node = node
        self.world = world
        self.values = {p: node.get_parameter(p).value for p in (
            'pose_timeout', 'obstacle_pose_timeout', 'stamp_source', 'pose_rate')}
        self.book = PoseBook([name for name, _ in tracked_bodies(world)], world.frame_id,
                             robot=world.robot.name,
                             stamp_source=str(self.values['stamp_source']))
        self.topics = dict(tracked_bodies(world))
        self._warned: dict[str, float] = {}
        self._skew_told = False
        self._polls = 0
        self._held: tuple[str, ...] = ()
        self._unknown: tuple[str, ...] = ()
        # Its own arguments only: a launch's `-r __node:=controller` would otherwise rename
        # it too. The topics are resolved by the node, so its remappings still hold.
        self._helper = rclpy.create_node(f'{node.get_name()}_poses',
                                         namespace=node.get_namespace(), context=node.context,
                                         use_global_arguments=False, enable_rosout=False,
                                         start_parameter_services=False)
        self._subscriptions = [
            (name, self._helper.create_subscription(
                PoseStamped, node.resolve_topic_name(topic), _never, qos.LATEST_POSE))
            for name, topic in self.topics.items()]
        node.create_timer(1.0 / float(self.values['pose_rate']), self.poll)

    def poll(self) -> None:
        """Take the latest pose of every body, if a new one has arrived, into the book."""
        received = now_seconds(self.node)
        for name, subscription in self._subscriptions:
            try:
                with subscription.handle:
                    taken = subscription.handle.take_message(PoseStamped, False)
            except (InvalidHandle, RCLError):
                return                          # shutting down
            if taken is not None:
                self._store(name, taken[0], received)
        self._polls += 1
        if not self._skew_told and self._polls % 25 == 0:
            for name in self.book.names:
                self._tell_skew(name)

    def destroy(self) -> None:
        """Leave the graph with the helper node."""
        self._helper.destroy_node()

    def _store(self, name: str, msg: PoseStamped, received: float) -> None:
        p, q = msg.pose.position, msg.pose.orientation
        pose, problem = measured_pose((p.x, p.y, p.z), (q.x, q.y, q.z, q.w),
                                      msg.header.frame_id, self.world.frame_id,
                                      self.world.bounds)
        if problem is not None:
            self.book.reject(name, problem)
            if received - self._warned.get(name, -math.inf) >= self.WARN_EVERY:
                self._warned[name] = received
                self.node.get_logger().warning(
                    f'pose of {name} on {self.topics[name]} refused: {problem} '
                    f'({self.book.rejected[name]} refused so far)')
            return
        self.book.update(name, pose, stamp_seconds(msg.header.stamp), msg.header.frame_id,
                         received)

    def _tell_skew(self, name: str) -> None:
        skew = self.book.skew(name)
        if self._skew_told or skew is None or abs(skew) <= self.SKEW_LIMIT:
            return
        self._skew_told = True
        when = 'after' if skew > 0 else 'before'
        if self.book.stamp_source == 'header':
            advice = ('a pose counts as that much older (pose_timeout '
                      f'{self.values["pose_timeout"]} s): synchronise the clocks (chrony, '
                      'docs/robot.md) or set stamp_source:=receipt')
        else:
            advice = 'stamp_source is receipt: ages count from arrival'
        self.node.get_logger().warning(
            f'poses of {name} arrive {abs(skew):.3f} s {when} their header stamps (the '
            f'least of the last 25): the motion-capture clock differs from this one; {advice}')

    def robot_problem(self, now: float, lookahead: float = 0.0) -> str | None:
        """Return why the robot's pose must not be acted on (``now + lookahead``)."""
        return self.book.robot_problem(now + lookahead, float(self.values['pose_timeout']))

    def observe(self, beliefs: World, now: float, unknown_mass: float) -> ObservedWorld:
        """Return the beliefs at the measured poses; log obstacles going unknown or back."""
        observed = observed_world(beliefs, self.book, now, float(self.values['pose_timeout']),
                                  float(self.values['obstacle_pose_timeout']), unknown_mass)
        log = self.node.get_logger()
        for name in observed.unknown:
            if name not in self._unknown:
                log.warning(f'{name}: no valid pose for {self.values["obstacle_pose_timeout"]}'
                            ' s; unknown: kept at its last pose and believed immovable')
        for name in self._unknown:
            if name not in observed.unknown:
                log.info(f'{name}: tracked again')
        for name in observed.held:
            if name not in self._held:
                log.info(f'{name}: no fresh pose; its last valid pose stands in')
        self._held, self._unknown = observed.held, observed.unknown
        return observed


def run_node(make: Callable[[], Node],
             make_executor: Callable[[], Executor] = SingleThreadedExecutor) -> int:
    """
    Run a node until SIGINT, SIGTERM or shutdown; return the process exit code.

    A signal only asks for the stop (:mod:`svg_mppi_ros.nodes.process`): the executor
    turns at least every 0.1 s, and the loop ends at the next turn, so no exception
    ever lands inside rclpy. A stop asked for while the node is being built ends it as
    soon as it is built. Then the node's ``close()`` (the MPPI workers and their shared
    memory), the node, and the context go down in that order, whatever signals follow.
    A :class:`NodeStartError` while constructing prints its reason and returns 2.
    """
    stop = capture_stop_signals()
    for flag, rule in zip(sys.argv, sys.argv[1:]):
        if flag in ('-p', '--param') and rule.endswith(':='):
            print(f'error: parameter {rule[:-2]} has no value: give -p {rule}VALUE',
                  file=sys.stderr)
            return 2
    if stop.requested:
        return 0
    try:
        # rclpy's handlers would shut the context down under the executor and raise
        # KeyboardInterrupt; the stop request replaces both.
        rclpy.init(args=sys.argv, signal_handler_options=SignalHandlerOptions.NO)
    except RCLError as error:           # e.g. '-p world_file:=' (no value) or a bad remap
        first = str(error).strip().splitlines()[0] if str(error).strip() else repr(error)
        print(f'error: the ROS arguments {sys.argv[1:]} cannot be parsed: {first}',
              file=sys.stderr)
        return 2
    node = None
    try:
        if stop.requested:
            return 0
        try:
            node = make()
        except NodeStartError as error:
            print(f'error: {error}', file=sys.stderr)
            return 2
        executor = make_executor()
        executor.add_node(node)
        while not stop.requested and rclpy.ok():
            executor.spin_once(timeout_sec=SPIN_TURN)
    except ExternalShutdownException:
        pass
    finally:
        if node is not None:
            close = getattr(node, 'close', None)
            if close is not None:
                close()
            node.destroy_node()
        rclpy.try_shutdown()
    return 0


# The longest the executor waits before the loop looks at a stop request [s].
SPIN_TURN = 0.1


class BeliefInput:
    """
    A node's :class:`~svg_mppi_ros.monitoring.belief_state.BeliefState`, kept up by the graph.

    The planner owns the records (``owner``) and publishes them on ``svg_mppi/beliefs``
    (:meth:`publish`); the controller and the monitor follow them, and believe the mark
    requests on ``svg_mppi/non_movable`` they send or hear until the planner has
    answered them. The estimates come from ``svg_mppi/mass_beliefs`` unless the node
    makes them (``estimates``: false, the monitor). Every access takes :attr:`lock`.

    :param on_estimates: called after each accepted estimates message.
    :param on_answer: a follower's: called with the planner's answer when it answers a
        request this node sent.
    """

    def __init__(self, node: Node, world: World, non_movable_mass: float, threshold: float,
                 owner: bool = False, estimates: bool = True,
                 on_estimates: Callable[[], None] | None = None,
                 on_answer: Callable[[str], None] | None = None) -> None:
        self.node = node
        self.lock = threading.Lock()
        self.state = BeliefState(world, non_movable_mass, threshold,
                                 EstimationSettings().immovable_probability)
        self.owner = owner
        self.on_estimates = on_estimates
        self.on_answer = on_answer
        self.heard = False            # a message from the estimator has arrived
        self.epoch = str(time.time_ns())
        if estimates:
            node.create_subscription(DiagnosticArray, topics.MASS_BELIEFS,
                                     self._on_estimates, qos.latched(1))
        if owner:
            self.publisher = node.create_publisher(DiagnosticArray, topics.BELIEFS,
                                                   qos.latched(1))
        else:
            node.create_subscription(DiagnosticArray, topics.BELIEFS, self._on_records,
                                     qos.latched(1))
            node.create_subscription(String, topics.NON_MOVABLE, self._on_request,
                                     qos.LATCHED_NAMES)

    def configure(self, non_movable_mass: float, threshold: float) -> None:
        """Take changed parameters."""
        with self.lock:
            self.state.non_movable_mass = float(non_movable_mass)
            self.state.threshold = float(threshold)

    def request(self, text: str, own: bool = False) -> tuple[str, str] | None:
        """
        Note a follower's mark request; return (name, reason), ``None`` if refused.

        A box of another world file is refused with a warning.
        """
        name, reason = parse_mark_request(text)
        with self.lock:
            known = name in self.state.boxes
            if known:
                self.state.request(name, reason, own)
        if not known:
            self.node.get_logger().warning(
                f'{topics.NON_MOVABLE}: no obstacle named {short(name)}; ignored',
                throttle_duration_sec=5.0)
            return None
        return name, reason

    def _on_request(self, msg: String) -> None:
        self.request(msg.data)

    def _on_records(self, msg: DiagnosticArray) -> None:
        parsed = records_from_message(msg)
        if parsed is None:
            return
        records, epoch, version, answer = parsed
        try:
            with self.lock:
                waiting = set(self.state.pending())
                taken = self.state.follow(records, epoch, version)
                answered = waiting - set(self.state.pending())
        except ValueError as problem:
            self.node.get_logger().warning(f'{topics.BELIEFS}: {short(str(problem), 200)}; '
                                           'ignored', throttle_duration_sec=5.0)
            return
        if taken and answered and self.on_answer is not None:
            self.on_answer(answer)

    def _on_estimates(self, msg: DiagnosticArray) -> None:
        estimates, problems = estimates_from_message(msg)
        for problem in problems:
            self.node.get_logger().warning(f'{topics.MASS_BELIEFS}: {problem}; ignored',
                                           throttle_duration_sec=5.0)
        with self.lock:
            self.state.set_estimates(estimates)
            self.heard = True
        if self.on_estimates is not None:
            self.on_estimates()

    def set_estimates(self, estimates: dict[str, MassEstimate]) -> None:
        """Take estimates the node made itself (the monitor's estimator)."""
        with self.lock:
            self.state.set_estimates(estimates)

    def snapshot(self) -> tuple[World, World, set[str]]:
        """Return the marked world, the clones' view of it, and the boxes declared."""
        with self.lock:
            return (self.state.marked_world(), self.state.clone_view(),
                    self.state.declared())

    def summary(self) -> str:
        """Return the boxes not believed as the world file says, ``box=STATUS`` by name."""
        with self.lock:
            return ','.join(f'{n}={self.state.status(n).name}' for n in sorted(self.state.boxes)
                            if self.state.status(n) is not Status.AS_FILE)

    def clone_view(self, marked: World) -> World:
        """Return the clones' beliefs of ``marked`` (a marked world at the current poses)."""
        with self.lock:
            return self.state.clone_view(marked)

    def publish(self, answer: str) -> None:
        """Publish the records (the owner), with the answer to the last request."""
        with self.lock:
            msg = beliefs_message(self.state, self.epoch, answer,
                                  self.node.get_clock().now().to_msg())
        self.publisher.publish(msg)
