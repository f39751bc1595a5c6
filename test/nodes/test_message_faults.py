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
Bad messages into running nodes (issue 19's probe): each one a regression test.

Every node keeps running; an input the robot must not act on brings the command to zero
within 0.5 s; driving resumes when valid input returns; the logs stay short.
"""

from pathlib import Path
import time

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Path as PathMsg
import numpy as np
import pytest
from std_msgs.msg import String

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'


def speed(msg):
    return float(np.hypot(msg.linear.x, msg.linear.y) + abs(msg.angular.z))


def drive(graph, probe, *nodes):
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}')
    for node in nodes:
        graph.start(node, f'world_file:={HALLWAY}')
    wait_driving(probe, 90)


def wait_driving(probe, timeout, after=0.0):
    return probe.wait_for(lambda: next((t for t, m in probe.messages('/cmd_vel')
                                        if t > after and speed(m) > 0.05), None),
                          timeout, 'driving')


def first_zero_after(probe, sent, timeout=5.0):
    return probe.wait_for(lambda: next((t for t, m in probe.messages('/cmd_vel')
                                        if t > sent + 0.02 and speed(m) == 0.0), None),
                          timeout, 'a zero command')


def largest_gap(probe, start, end):
    times = [t for t, _ in probe.messages('/cmd_vel') if start <= t <= end]
    return max(np.diff(times)) if len(times) > 1 else float('inf')


def path(points, frame='map'):
    msg = PathMsg()
    msg.header.frame_id = frame
    for x, y in points:
        pose = PoseStamped()
        pose.header.frame_id = frame
        pose.pose.position.x, pose.pose.position.y = float(x), float(y)
        pose.pose.orientation.w = 1.0
        msg.poses.append(pose)
    return msg


def alive(graph, *names):
    for name in names:
        assert graph.processes[name].poll() is None, f'{name} died:\n{graph.log(name)[-2000:]}'


def test_an_absurd_robot_pose_zeroes_the_command_and_driving_resumes(graph, probe, vicon):
    drive(graph, probe)
    for mode, why in (('far', 'more than 2 m outside the room'),
                      ('unnormalised', 'not a unit quaternion (norm 2)')):
        vicon.mode = mode
        sent = time.monotonic()
        zero = first_zero_after(probe, sent) - sent
        print(f'absurd robot pose ({mode}): zero /cmd_vel {zero:.3f} s after it')
        # Safety bound: pose_timeout and a tick. Measured with two busy processes beside:
        # 0.063 s (far) and 0.077 s (unnormalised): an absurd pose is refused on arrival.
        assert zero <= 0.5 + 0.1
        time.sleep(1.0)
        later = [m for t, m in probe.messages('/cmd_vel') if t > sent + 0.6]
        assert len(later) >= 3 and all(speed(m) == 0.0 for m in later)   # 12.5 Hz, >= 0.4 s
        log = graph.wait_log('controller', why, 5)
        vicon.mode = 'live'
        back = time.monotonic()
        resumed = wait_driving(probe, 10, back) - back
        assert resumed < 3.0
        assert max(len(line) for line in log.splitlines()) < 400
        print(f'robot pose {mode}: zero after {zero:.3f} s, driving again {resumed:.3f} s '
              'after valid poses')


def test_a_path_of_100000_poses_is_refused_unread_and_commands_keep_coming(
        graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    drive(graph, probe, 'movability_monitor')
    pub = probe.node.create_publisher(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    huge = path(np.column_stack([np.linspace(-3, 4, 100_000), np.full(100_000, 1.5)]))
    before = time.monotonic()
    pub.publish(huge)                 # 8 MB: serialising it here takes a while
    sent = time.monotonic()
    zero = first_zero_after(probe, sent) - sent
    # Safety bounds: the refused path stops the robot within pose_timeout, and the size
    # check before any parsing keeps the 80 ms tick. Measured with two busy processes
    # beside: zero after 0.097 s, largest gap 101 ms (bounds 0.5 s and 200 ms).
    assert zero <= 0.5
    time.sleep(2.0)
    gap = largest_gap(probe, before, time.monotonic())
    assert gap < 0.2
    print(f'100 000-pose path: zero {zero:.3f} s after it was sent, largest command gap '
          f'{1e3 * gap:.0f} ms')
    graph.wait_log('controller', 'path refused:', 5)
    assert 'bytes, at most' in graph.log('controller')
    pub.publish(path([(-3.0, 1.5), (0.0, 2.0), (4.5, 2.0)]))          # a valid one again
    back = time.monotonic()
    wait_driving(probe, 10, back)
    alive(graph, 'controller', 'movability_monitor', 'global_planner')


def test_a_path_that_cannot_be_followed_stops_the_robot_once(graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    drive(graph, probe)
    pub = probe.node.create_publisher(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    for points, why in (([(-3.0, 1.5), (float('nan'), 2.0)], 'is not finite'),
                        ([(-3.0, 1.5), (1e12, 2.0)], 'outside the room'),
                        ([(-3.0, 1.5), (4.5, 30.0)], 'outside the room')):
        refusals = graph.log('controller').count('path refused')
        sent = time.monotonic()
        pub.publish(path(points))
        zero = first_zero_after(probe, sent) - sent
        print(f'path refused ({why}): zero after {zero:.3f} s')
        # Measured with two busy processes beside: 0.065-0.075 s (bound 0.5 s).
        assert zero <= 0.5
        time.sleep(2.0)
        later = [m for t, m in probe.messages('/cmd_vel') if t > sent + 0.5]
        assert len(later) >= 10 and all(speed(m) == 0.0 for m in later)  # 12.5 Hz for 1.5 s
        log = graph.wait_log('controller', why, 5)
        assert log.count('path refused') == refusals + 1               # not every cycle
        pub.publish(path([(-3.0, 1.5), (0.0, 2.0), (4.5, 2.0)]))      # valid again
        wait_driving(probe, 10, time.monotonic())
    assert 'not finite' not in graph.log('controller').split('path refused')[-1].split(
        '\n', 1)[1]


def test_bad_names_on_non_movable_keep_every_node_up_and_the_robot_driving(
        graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    drive(graph, probe, 'movability_monitor')
    pub = probe.node.create_publisher(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    sent = time.monotonic()
    for name in ('no_such_box', '', 'x' * 10_000, '\x00\n\t', 'box_c' * 3):
        pub.publish(String(data=name))
        time.sleep(0.2)
    time.sleep(1.0)
    moving = [speed(m) > 0.0 for t, m in probe.messages('/cmd_vel') if t > sent]
    assert np.mean(moving) > 0.9
    alive(graph, 'controller', 'movability_monitor', 'global_planner')
    for name in ('controller', 'global_planner'):
        log = graph.log(name)
        assert 'no obstacle named' in log
        assert max(len(line) for line in log.splitlines()) < 400, name


def test_an_invalid_goal_is_refused_and_the_path_stays(graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import pose_message
    probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    drive(graph, probe)
    goal = probe.node.create_publisher(PoseStamped, '/goal_pose', 10)
    probe.wait_for(lambda: probe.node.count_subscribers('/goal_pose') > 0, 20, 'the planner')
    for position, frame, why in (((1e12, 2.0), 'map', 'outside the room'),
                                 ((float('nan'), 2.0), 'map', 'not finite'),
                                 ((4.5, 2.0), 'f' * 10_000, "frame 'ffff")):
        before = len(probe.messages('/svg_mppi/path'))
        goal.publish(pose_message((*position, 0.0), frame,
                                  probe.node.get_clock().now().to_msg()))
        log = graph.wait_log('global_planner', why, 10)
        assert max(len(line) for line in log.splitlines()) < 400
        time.sleep(1.0)
        assert len(probe.messages('/svg_mppi/path')) == before
        sent = time.monotonic()
        time.sleep(1.0)
        assert any(speed(m) > 0.05 for t, m in probe.messages('/cmd_vel') if t > sent)


@pytest.mark.parametrize('node, argument, says', [
    *[(node, 'world_file:=', 'parameter world_file has no value') for node in (
        'global_planner', 'controller', 'movability_monitor', 'mock_vicon')],
    ('controller', 'world_file:=/no/such/world.yaml', 'cannot read the file'),
])
def test_a_bad_world_file_argument_is_one_line_and_exit_2(graph, node, argument, says):
    proc = graph.start(node, argument)
    assert proc.wait(60) == 2
    log = graph.log(node)
    assert 'Traceback' not in log and says in log
    # pybullet's C library prints its banner on import; everything else is our one line.
    lines = [line for line in log.splitlines()
             if line.strip() and not line.startswith('pybullet build time')]
    assert len(lines) == 1, log
