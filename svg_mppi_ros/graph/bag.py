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
Record and replay topics as rosbag2 bags (MCAP or sqlite3), for machines without ros2 bag.

Reading a recorded run (its picture, its beliefs replayed) needs no ROS: bench/bags.py.
"""

from __future__ import annotations

from dataclasses import dataclass
import importlib
from pathlib import Path
import queue
import sys
import threading
import time
from typing import Sequence

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock

from svg_mppi_ros.bench.bags import BagError, open_reader

__all__ = ['BagError', 'play', 'record', 'world_topics']

# Graph plumbing that ros2 bag record -a leaves out as well.
SKIPPED = ('/rosout', '/parameter_events')


def message_class(msgtype: str):
    """Return the Python class of ``pkg/msg/Name`` (the type must be installed)."""
    package, kind, name = msgtype.split('/')
    try:
        return getattr(importlib.import_module(f'{package}.{kind}'), name)
    except (ImportError, AttributeError) as error:
        raise BagError(f'message type {msgtype} is not installed here') from error


def _storage(path: Path, storage: str):
    from rosbags.rosbag2 import StoragePlugin
    plugins = {'mcap': StoragePlugin.MCAP, 'sqlite3': StoragePlugin.SQLITE3}
    if storage not in plugins:
        raise BagError(f'{path}: storage {storage!r}: expected mcap or sqlite3')
    return plugins[storage]


def _bag_qos(profile: QoSProfile):
    """Return an rclpy QoS as the Qos record rosbag2 keeps per topic."""
    from rosbags.interfaces import (Qos, QosDurability, QosHistory, QosLiveliness,
                                    QosReliability, QosTime)
    return Qos(history=QosHistory.KEEP_LAST, depth=max(1, profile.depth),
               reliability=(QosReliability.RELIABLE
                            if profile.reliability == ReliabilityPolicy.RELIABLE
                            else QosReliability.BEST_EFFORT),
               durability=(QosDurability.TRANSIENT_LOCAL
                           if profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                           else QosDurability.VOLATILE),
               deadline=QosTime(0, 0), lifespan=QosTime(0, 0),
               liveliness=QosLiveliness.AUTOMATIC, liveliness_lease_duration=QosTime(0, 0),
               avoid_ros_namespace_conventions=False)


@dataclass
class _Topic:
    connection: object
    count: int = 0


class _Recorder(Node):
    """Subscribes (serialized) to every topic it discovers, or to the ones given."""

    def __init__(self, writer, topics: Sequence[str] | None) -> None:
        super().__init__('svg_mppi_bag_recorder')
        from rosbags.typesys import get_typestore, Stores
        self.writer = writer
        self.wanted = tuple(topics) if topics else None
        self.typestore = get_typestore(Stores.ROS2_JAZZY)
        self.topics: dict[str, _Topic] = {}
        self.pending: queue.SimpleQueue = queue.SimpleQueue()
        self.create_timer(0.2, self.discover)

    def expect(self, topics: dict[str, tuple[str, bool]]) -> None:
        """Subscribe now to topics known in advance: name -> (type, latched)."""
        for topic, (msgtype, latched) in topics.items():
            if self.wanted is None or topic in self.wanted:
                self._subscribe(topic, msgtype, latched, latched, depth=100 if latched else 10)

    def discover(self) -> None:
        """Subscribe to topics that appeared since the last look."""
        for topic, types in self.get_topic_names_and_types():
            if topic in self.topics or topic in SKIPPED or not types:
                continue
            if self.wanted is not None and topic not in self.wanted:
                continue
            publishers = self.get_publishers_info_by_topic(topic)
            if not publishers:
                continue
            latched = all(p.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
                          for p in publishers)
            reliable = all(p.qos_profile.reliability == ReliabilityPolicy.RELIABLE
                           for p in publishers)
            self._subscribe(topic, types[0], latched, reliable,
                            max(p.qos_profile.depth for p in publishers))

    def _subscribe(self, topic: str, msgtype: str, latched: bool, reliable: bool,
                   depth: int) -> None:
        if topic in self.topics:
            return
        # Latched topics keep their depth, so a replay latches what the robot did.
        qos = QoSProfile(history=HistoryPolicy.KEEP_LAST,
                         depth=max(1, depth) if latched else 1000,
                         reliability=(ReliabilityPolicy.RELIABLE if reliable
                                      else ReliabilityPolicy.BEST_EFFORT),
                         durability=(DurabilityPolicy.TRANSIENT_LOCAL if latched
                                     else DurabilityPolicy.VOLATILE))
        try:
            cls = message_class(msgtype)
        except BagError as error:
            self.get_logger().warning(f'{topic}: {error}; not recorded')
            self.topics[topic] = _Topic(None)
            return
        self.topics[topic] = _Topic(None)
        self.pending.put(('topic', topic, msgtype, qos))
        self.create_subscription(cls, topic, lambda data, t=topic: self.store(t, data), qos,
                                 raw=True)
        self.get_logger().info(f'recording {topic} [{msgtype}]')

    def store(self, topic: str, data: bytes) -> None:
        """Queue one serialized message, stamped with its arrival on the node's clock."""
        self.pending.put(('message', topic, self.get_clock().now().nanoseconds, data))

    def flush(self) -> None:
        """
        Write what the callbacks queued (in the thread that opened the bag).

        The writer stays in one thread: sqlite3 refuses a connection used from another.
        """
        while True:
            try:
                item = self.pending.get_nowait()
            except queue.Empty:
                return
            if item[0] == 'topic':
                _, topic, msgtype, qos = item
                self.topics[topic].connection = self.writer.add_connection(
                    topic, msgtype, typestore=self.typestore,
                    offered_qos_profiles=[_bag_qos(qos)])
            else:
                _, topic, stamp, data = item
                entry = self.topics[topic]
                self.writer.write(entry.connection, stamp, data)
                entry.count += 1


def world_topics(world) -> dict[str, tuple[str, bool]]:
    """
    Return the topics a run on ``world`` carries: name -> (type, latched).

    Not cmd_vel: it is Twist or TwistStamped (the controller's command_type), and is
    recorded in whichever type it is discovered with.
    """
    topics = {world.robot.topic: ('geometry_msgs/msg/PoseStamped', False)}
    topics.update({o.topic: ('geometry_msgs/msg/PoseStamped', False) for o in world.obstacles})
    topics.update({'/odom': ('nav_msgs/msg/Odometry', False),
                   '/svg_mppi/path': ('nav_msgs/msg/Path', True),
                   '/svg_mppi/non_movable': ('std_msgs/msg/String', True),
                   '/svg_mppi/beliefs': ('diagnostic_msgs/msg/DiagnosticArray', True)})
    return topics


def record(out: str | Path, duration: float | None = None, topics: Sequence[str] = (),
           storage: str = 'mcap', until=None, world=None) -> dict[str, int]:
    """
    Record topics into a new bag folder ``out``; return the message count per topic.

    Records every topic it discovers (like ``ros2 bag record -a``) or only ``topics``,
    until ``duration`` seconds have passed, ``until()`` is true, or Ctrl-C. With a
    ``world``, its topics are subscribed before anything is discovered, so the first
    messages are not lost to discovery. The bag is closed (metadata written) whatever ends
    it, so nothing received is lost.
    """
    from rosbags.rosbag2 import Writer, WriterError
    out = Path(out)
    try:
        writer = Writer(out, version=9, storage_plugin=_storage(out, storage))
        writer.open()
    except WriterError as error:
        raise BagError(f'{out}: {error}') from error
    context_owned = not rclpy.ok()
    if context_owned:
        rclpy.init()
    recorder = _Recorder(writer, list(topics) or None)
    if world is not None:
        recorder.expect(world_topics(world))
    print(f'bag: recording into {out}', file=sys.stderr, flush=True)
    executor = SingleThreadedExecutor()
    executor.add_node(recorder)
    # Spin in a thread of its own (spin_once takes one message per call: too slow for
    # Vicon rates); this thread only watches the clock.
    spinner = threading.Thread(target=_spin_quietly, args=(executor,), daemon=True)
    spinner.start()
    start = time.monotonic()
    last_report = start
    try:
        while rclpy.ok() and spinner.is_alive():
            time.sleep(0.05)
            recorder.flush()
            now = time.monotonic()
            if duration is not None and now - start >= duration:
                break
            if until is not None and until():
                break
            if now - last_report >= 5.0:
                last_report = now
                total = sum(t.count for t in recorder.topics.values())
                print(f'bag: {now - start:.0f} s, {total} messages on '
                      f'{len(recorder.topics)} topics', file=sys.stderr)
    except KeyboardInterrupt:
        pass
    finally:
        executor.shutdown()
        spinner.join(5.0)
        recorder.flush()
        writer.close()
        counts = {t: e.count for t, e in recorder.topics.items() if e.connection is not None}
        for topic in topics:
            if not counts.get(topic):
                print(f'bag: warning: no messages on {topic} (nothing published it while '
                      'recording; is the name right?)', file=sys.stderr)
        recorder.destroy_node()
        if context_owned:
            rclpy.try_shutdown()
    return counts


def _spin_quietly(executor: SingleThreadedExecutor) -> None:
    """Spin until the executor or the context shuts down (Ctrl-C included)."""
    try:
        executor.spin()
    except (KeyboardInterrupt, RuntimeError):
        # rclpy may fail to take a message while the context shuts down: that is the end.
        pass
    except ExternalShutdownException:
        pass


def _replay_qos(connection) -> QoSProfile:
    from rosbags.interfaces import QosDurability, QosReliability
    profiles = connection.ext.offered_qos_profiles
    qos = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                     reliability=ReliabilityPolicy.RELIABLE)
    if profiles:
        p = profiles[0]
        if getattr(p, 'durability', None) == QosDurability.TRANSIENT_LOCAL:
            qos.durability = DurabilityPolicy.TRANSIENT_LOCAL
            qos.depth = max(1, int(p.depth))
        if getattr(p, 'reliability', None) == QosReliability.BEST_EFFORT:
            qos.reliability = ReliabilityPolicy.BEST_EFFORT
    return qos


def play(bag: str | Path, rate: float = 1.0, loop: bool = False, clock: bool = False,
         topics: Sequence[str] = ()) -> int:
    """
    Publish a bag's messages with their original timing (scaled by ``rate``).

    Latched topics are published latched again. With ``clock``, ``/clock`` follows the
    bag's time (for nodes run with ``use_sim_time``). Returns the messages published.
    """
    if not rate > 0:
        raise BagError(f'--rate must be > 0, got {rate}')
    path = Path(bag)
    reader = open_reader(path)
    context_owned = not rclpy.ok()
    if context_owned:
        rclpy.init()
    node = rclpy.create_node('svg_mppi_bag_player')
    connections = [c for c in reader.connections if not topics or c.topic in topics]
    publishers = {}
    for c in connections:
        if c.topic not in publishers:
            publishers[c.topic] = node.create_publisher(message_class(c.msgtype), c.topic,
                                                        _replay_qos(c))
    clock_pub = node.create_publisher(Clock, '/clock', 10) if clock else None
    published = 0
    try:
        # Give subscribers a moment to match before the first message.
        time.sleep(0.5)
        while True:
            start_wall = time.monotonic()
            first = None
            for connection, stamp, data in reader.messages(connections=connections):
                first = stamp if first is None else first
                due = start_wall + (stamp - first) * 1e-9 / rate
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)
                if clock_pub is not None:
                    msg = Clock()
                    msg.clock.sec, msg.clock.nanosec = divmod(int(stamp), 1_000_000_000)
                    clock_pub.publish(msg)
                publishers[connection.topic].publish(bytes(data))
                published += 1
            if not loop:
                break
    except KeyboardInterrupt:
        pass
    finally:
        reader.close()
        node.destroy_node()
        if context_owned:
            rclpy.try_shutdown()
    return published
