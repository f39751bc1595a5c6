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
"""The velocity command topic in either type, Twist or TwistStamped, matched to the graph."""

from __future__ import annotations

from collections import Counter
from typing import Callable

from geometry_msgs.msg import Twist, TwistStamped
from rclpy.node import Node
from rclpy.qos import QoSProfile

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.nodes.conversions import command_from_twist, stamp_seconds, twist

__all__ = ['CommandPublisher', 'CommandSubscriber', 'KINDS', 'choose_kind']

# Our name for each type, and the type's name in the ROS graph.
KINDS = {'twist': Twist, 'twist_stamped': TwistStamped}
GRAPH_NAMES = {'geometry_msgs/msg/Twist': 'twist',
               'geometry_msgs/msg/TwistStamped': 'twist_stamped'}
# How often a topic that has not matched yet is looked at again [s].
CHECK_PERIOD = 0.5


def choose_kind(kinds: Counter) -> str:
    """
    Return the type to publish commands in, given how many subscribers take each.

    Twist when nobody listens yet; the one type every subscriber takes; TwistStamped
    when both are taken (Jazzy's twist_mux and base controllers take it; a Twist
    subscriber beside one is a tool, not the base).
    """
    if kinds.get('twist_stamped'):
        return 'twist_stamped'
    return 'twist'


def _kinds_on(node: Node, topic: str, endpoints: Callable) -> Counter:
    own = node.get_fully_qualified_name()
    found: Counter = Counter()
    for info in endpoints(topic):
        name = info.node_namespace.rstrip('/') + '/' + info.node_name
        if name != own and info.topic_type in GRAPH_NAMES:
            found[GRAPH_NAMES[info.topic_type]] += 1
    return found


class CommandPublisher:
    """
    Publishes body-frame (vx, vy, wz) commands as Twist or TwistStamped.

    ``mode`` ``auto`` takes the type of the subscribers already on the (resolved) topic
    when created, and looks again every 0.5 s while no subscriber has matched, so a base
    that starts later is still served; ``twist`` or ``twist_stamped`` fix it.

    :param on_change: called with (topic, kind, why) whenever the type is chosen.
    """

    def __init__(self, node: Node, topic: str, mode: str, frame_id: str, qos: QoSProfile,
                 on_change: Callable[[str, str, str], None]) -> None:
        if mode not in ('auto', *KINDS):
            raise ValueError(f'command_type {mode!r}: expected auto, twist or twist_stamped')
        self.node = node
        self.mode = mode
        self.frame_id = frame_id
        self.qos = qos
        self.on_change = on_change
        self.topic = node.resolve_topic_name(topic)
        self.kind = ''
        self.publisher = None
        if mode == 'auto':
            self._choose()
            node.create_timer(CHECK_PERIOD, self._recheck)
        else:
            self._switch(mode, f'command_type {mode}')

    def _choose(self) -> None:
        kinds = _kinds_on(self.node, self.topic, self.node.get_subscriptions_info_by_topic)
        kind = choose_kind(kinds)
        if not kinds:
            why = 'auto: no subscriber yet'
        else:
            why = 'auto: taken by ' + ', '.join(f'{n} {k}' for k, n in sorted(kinds.items()))
        if kind != self.kind:
            self._switch(kind, why)

    def _recheck(self) -> None:
        if self.publisher is not None and self.publisher.get_subscription_count() == 0:
            self._choose()

    def _switch(self, kind: str, why: str) -> None:
        if self.publisher is not None:
            self.node.destroy_publisher(self.publisher)
        self.publisher = self.node.create_publisher(KINDS[kind], self.topic, self.qos)
        self.kind = kind
        self.on_change(self.topic, kind, why)

    @property
    def subscribers(self) -> int:
        """Return how many subscribers of the chosen type have matched."""
        return 0 if self.publisher is None else self.publisher.get_subscription_count()

    def publish(self, command: FloatArray) -> None:
        """Publish one command, stamped now in ``frame_id`` if the type has a header."""
        body = twist(command)
        if self.kind == 'twist_stamped':
            msg = TwistStamped(twist=body)
            msg.header.stamp = self.node.get_clock().now().to_msg()
            msg.header.frame_id = self.frame_id
            self.publisher.publish(msg)
        else:
            self.publisher.publish(body)


class CommandSubscriber:
    """
    Receives commands of whichever type the publishers on the topic use.

    Subscribes once a publisher is there, in its type, and looks again every 0.5 s
    while no publisher has matched (a controller restarted with the other type). It
    never subscribes before a publisher exists, so a controller choosing its type
    (``auto``) sees only the real consumers.

    :param callback: gets (vx, vy, wz) and the header stamp [s] (``None`` for a Twist).
    """

    def __init__(self, node: Node, topic: str, qos: QoSProfile,
                 callback: Callable[[FloatArray, float | None], None]) -> None:
        self.node = node
        self.qos = qos
        self.callback = callback
        self.topic = node.resolve_topic_name(topic)
        self.kind = ''
        self.subscription = None
        self._check()
        node.create_timer(CHECK_PERIOD, self._check)

    def _check(self) -> None:
        if self.subscription is not None and self.subscription.get_publisher_count() > 0:
            return
        kinds = _kinds_on(self.node, self.topic, self.node.get_publishers_info_by_topic)
        if not kinds:
            return
        kind = kinds.most_common(1)[0][0] if len(kinds) == 1 else choose_kind(kinds)
        if kind == self.kind:
            return
        if self.subscription is not None:
            self.node.destroy_subscription(self.subscription)
        self.kind = kind
        self.subscription = self.node.create_subscription(KINDS[kind], self.topic,
                                                          self._receive, self.qos)
        self.node.get_logger().info(f'{self.topic}: receiving {KINDS[kind].__name__}')

    def _receive(self, msg) -> None:
        if isinstance(msg, TwistStamped):
            self.callback(command_from_twist(msg.twist), stamp_seconds(msg.header.stamp))
        else:
            self.callback(command_from_twist(msg), None)
