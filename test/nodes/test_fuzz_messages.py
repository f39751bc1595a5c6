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
Fuzzed messages into every subscription of a running graph.

FUZZ_MESSAGES (default 100; docs/reliability.md runs 1000) messages per subscription,
drawn from a seeded generator of the values that break things: NaN, infinities, 1e12,
zero and non-unit quaternions, empty and 10 000-character frames and names, stamps far
in the past and the future, empty and huge paths. Every node must keep running without a
traceback, keep its log lines short, and drive again once valid input returns. Then
parameter sets of any name, type and value: each is applied or refused with a reason,
and no node falls over.
"""

import math
import os
import random
import time

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry, Path as PathMsg
import numpy as np
from rosgraph import FakeVicon, REPO
from std_msgs.msg import String

HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'
COUNT = int(os.environ.get('FUZZ_MESSAGES', '100'))
SEED = int(os.environ.get('FUZZ_SEED', '0'))
WEIRD = [math.nan, math.inf, -math.inf, 0.0, -0.0, 1e12, -1e12, 1e-300, 1.7e308, 5.0e-324]


def number(rng):
    return rng.choice(WEIRD) if rng.random() < 0.4 else rng.uniform(-10.0, 10.0)


def text(rng):
    kind = rng.random()
    if kind < 0.3:
        return rng.choice(['', 'map', 'odom', 'vicon', 'world', 'base_link', ' map'])
    if kind < 0.4:
        return 'x' * 10_000
    return ''.join(chr(rng.randrange(32, 0x250)) for _ in range(rng.randrange(0, 40)))


def stamp(rng, msg, now):
    if rng.random() < 0.5:
        sec = int(now) + rng.choice([0, 0, -3600, 3600, -10 ** 6])
    else:
        sec = rng.randrange(0, 2 ** 31 - 1)
    msg.sec, msg.nanosec = max(0, sec), rng.randrange(0, 10 ** 9)


def pose(rng, now):
    msg = PoseStamped()
    msg.header.frame_id = 'map' if rng.random() < 0.5 else text(rng)
    stamp(rng, msg.header.stamp, now)
    p, q = msg.pose.position, msg.pose.orientation
    p.x, p.y, p.z = (number(rng) if rng.random() < 0.5 else rng.uniform(-4.0, 5.0)
                     for _ in range(3))
    q.x, q.y, q.z, q.w = (number(rng) for _ in range(4))
    if rng.random() < 0.3:                       # a unit quaternion, so the rest is judged
        yaw = rng.uniform(-math.pi, math.pi)
        q.x, q.y, q.z, q.w = 0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2)
    return msg


def path(rng, now):
    msg = PathMsg()
    msg.header.frame_id = 'map' if rng.random() < 0.6 else text(rng)
    stamp(rng, msg.header.stamp, now)
    n = rng.choice([0, 1, 2, 5, 30, 300, 20_000]) if rng.random() < 0.95 else 0
    msg.poses = [pose(rng, now) for _ in range(min(n, 300))]
    if n > 300:
        msg.poses = msg.poses * (n // 300)
    return msg


def twist(rng):
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = (number(rng) for _ in range(3))
    return msg


def odom(rng, now):
    msg = Odometry()
    msg.header.frame_id = text(rng)
    stamp(rng, msg.header.stamp, now)
    msg.pose.pose = pose(rng, now).pose
    msg.twist.twist = twist(rng)
    return msg


def beliefs(rng):
    """Return a DiagnosticArray for svg_mppi/beliefs: the planner's names and keys, any values."""
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    msg = DiagnosticArray()
    for _ in range(rng.randrange(0, 5)):
        name = rng.choice(['svg_mppi: beliefs', 'svg_mppi: belief of movable3',
                           'svg_mppi: belief of ' + text(rng), text(rng)])
        keys = ['epoch', 'version', 'status', 'order', 'answered', 'reason', 'offered',
                'released', 'marked_before', text(rng)]
        values = [KeyValue(key=rng.choice(keys),
                           value=rng.choice([text(rng), str(rng.randrange(-5, 10 ** 6)),
                                             'MARKED', 'ESTIMATED', 'true']))
                  for _ in range(rng.randrange(0, 8))]
        msg.status.append(DiagnosticStatus(name=name, message=text(rng), values=values))
    return msg


def speed(msg):
    return float(np.hypot(msg.linear.x, msg.linear.y) + abs(msg.angular.z))


def test_a_thousand_bad_messages_per_subscription_crash_nothing(graph, probe):
    from diagnostic_msgs.msg import DiagnosticArray
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import pose_message
    rng = random.Random(SEED)
    vicon = FakeVicon(probe, HALLWAY)
    try:
        probe.subscribe(Twist, '/cmd_vel', 100)
        nodes = ('global_planner', 'controller', 'movability_monitor')
        graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
        graph.start('controller', f'world_file:={HALLWAY}')
        graph.start('movability_monitor', f'world_file:={HALLWAY}')
        probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/cmd_vel')),
                       90, 'driving')
        node = probe.node
        now = time.time
        targets = [
            ('/vicon/dingo', PoseStamped, qos.POSES_PUBLISHER, lambda: pose(rng, now())),
            ('/vicon/movable3', PoseStamped, qos.POSES_PUBLISHER, lambda: pose(rng, now())),
            ('/goal_pose', PoseStamped, 10, lambda: pose(rng, now())),
            ('/svg_mppi/path', PathMsg, qos.LATCHED_PATH, lambda: path(rng, now())),
            ('/svg_mppi/non_movable', String, qos.LATCHED_NAMES,
             lambda: String(data=text(rng))),
            ('/svg_mppi/beliefs', DiagnosticArray, qos.latched(1), lambda: beliefs(rng)),
            ('/cmd_vel', Twist, qos.COMMAND, lambda: twist(rng)),
            ('/odom', Odometry, 10, lambda: odom(rng, now())),
        ]
        sent = {}
        for topic, kind, profile, make in targets:
            pub = node.create_publisher(kind, topic, profile)
            if topic.startswith('/vicon/'):
                vicon.hidden = {topic}          # only the fuzz speaks for this body
            time.sleep(0.3)
            for _ in range(COUNT):
                pub.publish(make())
                time.sleep(0.005)
            sent[topic] = COUNT
            vicon.hidden = set()
            for name in nodes:
                assert graph.processes[name].poll() is None, (topic, name, graph.log(name))
        # Valid input again: the world's goal, and the motion capture as it was.
        back = time.monotonic()
        goal = node.create_publisher(PoseStamped, '/goal_pose', 10)
        goal.publish(pose_message((4.5, 2.0, 0.0), 'map', node.get_clock().now().to_msg()))
        resumed = probe.wait_for(lambda: next(
            (t for t, m in probe.messages('/cmd_vel') if t > back + 0.5 and speed(m) > 0.05),
            None), 60, 'driving again after the fuzz')
        for name in nodes:
            log = graph.log(name)
            assert graph.processes[name].poll() is None, name
            assert 'Traceback' not in log, (name, log[-3000:])
            longest = max(len(line) for line in log.splitlines())
            assert longest < 1000, (name, longest)
        # Parameter sets: names of each node's table (and unknown ones), any type, any value.
        answered = refused = 0
        for name in nodes:
            for request in parameter_sets(rng, name, max(10, COUNT // 10)):
                result = set_parameters(probe, name, request)
                answered += len(result.results)
                refused += sum(not r.successful for r in result.results)
                assert len(result.results) == len(request.parameters)
                assert all(r.successful or r.reason for r in result.results)
            assert graph.processes[name].poll() is None, (name, graph.log(name)[-3000:])
        for name in nodes:
            log = graph.log(name)
            assert 'Traceback' not in log, (name, log[-3000:])
        print(f'fuzz: {sum(sent.values())} messages on {len(sent)} subscriptions '
              f'({COUNT} each, seed {SEED}); nodes alive {len(nodes)} of {len(nodes)}; '
              f'0 tracebacks; driving again {resumed - back:.2f} s after valid input; '
              f'{answered} parameter changes, {refused} refused with a reason')
    finally:
        vicon.close()


def parameter_sets(rng, node, count):
    """Draw ``count`` SetParameters requests for ``node``: one to three changes each."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    from svg_mppi_ros.nodes import params
    table = {'global_planner': params.PLANNER, 'controller': params.CONTROLLER,
             'movability_monitor': params.MONITOR}[node]
    names = [p.name for p in table] + ['no_such_parameter', '', 'x' * 300]
    requests = []
    for _ in range(count):
        request = SetParameters.Request()
        for _ in range(rng.randint(1, 3)):
            kind = rng.choice(['double', 'integer', 'string', 'bool', 'double_array'])
            value = ParameterValue()
            if kind == 'double':
                value.type, value.double_value = ParameterType.PARAMETER_DOUBLE, number(rng)
            elif kind == 'integer':
                value.type = ParameterType.PARAMETER_INTEGER
                value.integer_value = rng.choice([0, -1, 1, 2 ** 31, -(2 ** 63), 2 ** 63 - 1,
                                                  rng.randint(-100, 10 ** 6)])
            elif kind == 'string':
                value.type, value.string_value = ParameterType.PARAMETER_STRING, text(rng)
            elif kind == 'bool':
                value.type, value.bool_value = ParameterType.PARAMETER_BOOL, rng.random() < 0.5
            else:
                value.type = ParameterType.PARAMETER_DOUBLE_ARRAY
                value.double_array_value = [number(rng) for _ in range(rng.randint(0, 4))]
            request.parameters.append(Parameter(name=rng.choice(names), value=value))
        requests.append(request)
    return requests


def set_parameters(probe, node, request):
    from rcl_interfaces.srv import SetParameters
    client = probe.node.create_client(SetParameters, f'/{node}/set_parameters')
    probe.wait_for(client.service_is_ready, 20, f'the {node} parameter service')
    future = client.call_async(request)
    result = probe.wait_for(lambda: future.done() and future.result(), 20, 'set_parameters')
    probe.node.destroy_client(client)
    return result
