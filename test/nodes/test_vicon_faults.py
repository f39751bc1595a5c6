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
"""What a real motion-capture set-up and base do to the graph: occlusion, clocks, types."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Path as PathMsg
import numpy as np
import pytest
from std_srvs.srv import Trigger

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'


def speed(msg):
    return float(np.hypot(msg.linear.x, msg.linear.y) + abs(msg.angular.z))


def position(probe, topic):
    p = probe.messages(topic)[-1][1].pose.position
    return np.array([p.x, p.y])


def set_parameters(probe, node, **values):
    """Set string parameters of ``node`` over its service; return the results."""
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    client = probe.node.create_client(SetParameters, f'/{node}/set_parameters')
    probe.wait_for(client.service_is_ready, 20, f'the {node} parameter service')
    request = SetParameters.Request(parameters=[
        Parameter(name=k, value=ParameterValue(type=ParameterType.PARAMETER_STRING,
                                               string_value=v)) for k, v in values.items()])
    future = client.call_async(request)
    return probe.wait_for(lambda: future.done() and future.result(), 10, 'set_parameters')


@pytest.mark.parametrize('occluded_as', ['silence', 'origin'])
def test_a_box_occluded_while_the_robot_pushes_it_does_not_stop_the_robot(graph, probe,
                                                                          occluded_as):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(PoseStamped, '/vicon/movable3', qos.POSES)     # box_c, 5 kg
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('mock_vicon', f'world_file:={HALLWAY}')
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}')
    graph.start('movability_monitor', f'world_file:={HALLWAY}')

    box_before = np.array([1.4, 2.015])                            # hallway.yaml

    def pushing():
        if probe.messages('/vicon/movable3'):
            return np.linalg.norm(position(probe, '/vicon/movable3') - box_before) > 0.03
    probe.wait_for(pushing, 120, 'the robot pushing box C')
    result = set_parameters(probe, 'mock_vicon', occluded='box_c', occluded_as=occluded_as)
    assert result.results[0].successful
    hidden = time.monotonic()
    time.sleep(3.0)                         # the occlusion itself: 3 s without box C
    set_parameters(probe, 'mock_vicon', occluded='')
    shown = time.monotonic()
    robot = [m.pose.position for t, m in probe.messages('/vicon/dingo') if hidden < t < shown]
    robot_then, robot_after = (np.array([p.x, p.y]) for p in (robot[0], robot[-1]))
    during = [m for t, m in probe.messages('/cmd_vel') if hidden + 0.3 < t < shown]
    moving = np.mean([speed(m) > 0.02 for m in during])
    print(f'box C occluded 3 s ({occluded_as}): {100 * moving:.0f} % of {len(during)} '
          f'commands non-zero; the robot moved {np.linalg.norm(robot_after - robot_then):.2f} '
          'm meanwhile')
    assert len(during) >= 30 and moving > 0.8
    log = graph.log('controller')
    assert 'box_c: no fresh pose; its last valid pose stands in' in log
    assert 'cmd_vel: pose of box_c' not in log             # never a reason to stop
    if occluded_as == 'origin':
        assert 'pose of box_c on /vicon/movable3 refused: at the origin' in log
        return                          # the goal after it: once is enough (silence)
    goal = np.array([4.5, 2.0])
    probe.wait_for(lambda: np.linalg.norm(position(probe, '/vicon/dingo') - goal) <= 0.30,
                   150, 'the goal after the occlusion')


def start_controller(graph, probe, *params):
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}', *params)


def test_a_motion_capture_clock_behind_stops_the_robot_unless_stamps_are_receipt(
        graph, probe, vicon):
    # The Vicon PC's clock 0.6 s behind: every pose arrives 0.6 s old (pose_timeout 0.5).
    vicon.lag = 0.6
    start_controller(graph, probe)
    import re
    log = graph.wait_log('controller', 's old (pose_timeout 0.5 s)', 60)
    # 0.6 s behind, plus up to a poll period and the command period it looks ahead.
    # Measured with two busy processes beside: 0.700 s (the bound's upper end 0.75 s is
    # 0.6 s, one 80 ms command period and 70 ms for a late tick).
    age = float(re.search(r'pose of dingo is ([\d.]+) s old', log).group(1))
    print(f'stale poses: pose age {age:.3f} s when the controller refused it')
    assert 0.6 <= age <= 0.75, age
    log = graph.wait_log('controller', 'after their header stamps', 10)   # told, with value
    assert 'arrive 0.60' in log
    time.sleep(1.0)
    commands = probe.messages('/cmd_vel')
    assert len(commands) >= 10 and all(speed(m) == 0.0 for _, m in commands)
    # Said once, not at every command (issue 19's probe: 417 such lines in one run).
    assert graph.log('controller').count('pose of dingo is') == 1
    graph.processes['controller'].terminate()
    graph.processes['controller'].wait(10)
    graph.start('controller', f'world_file:={HALLWAY}', 'stamp_source:=receipt',
                executable='controller')
    probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/cmd_vel')), 90,
                   'driving with stamp_source receipt')


def test_a_pose_stamped_an_hour_ahead_does_not_outlive_pose_timeout(graph, probe, vicon):
    start_controller(graph, probe)
    probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/cmd_vel')), 90,
                   'driving')
    vicon.mode = 'future'        # one pose from the future, then silence
    sent = time.monotonic()
    first_zero = probe.wait_for(lambda: next(
        (t for t, m in probe.messages('/cmd_vel') if t > sent + 0.05 and speed(m) == 0.0),
        None), 5, 'a zero command')
    print(f'a pose from the future: zero /cmd_vel {first_zero - sent:.3f} s after it')
    # Safety bound: pose_timeout, a tick, 50 ms for delivery. Measured with two busy
    # processes beside: 0.472 s (margin 0.18 s).
    assert first_zero - sent <= 0.5 + 0.1 + 0.05
    time.sleep(1.0)
    later = [m for t, m in probe.messages('/cmd_vel') if t > first_zero]
    assert len(later) >= 5 and all(speed(m) == 0.0 for m in later)       # 12.5 Hz for 1 s


def test_command_type_auto_takes_the_subscribers_type_also_when_they_come_later(
        graph, probe, vicon):
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}')
    graph.wait_log('controller', 'publishing geometry_msgs/Twist (auto: no subscriber yet)', 60)
    # A base taking TwistStamped appears (twist_mux with use_stamped, as Clearpath's).
    probe.subscribe(TwistStamped, '/cmd_vel', 100)
    probe.wait_for(lambda: any(speed(m.twist) > 0.05 for _, m in probe.messages('/cmd_vel')),
                   30, 'a TwistStamped command')
    log = graph.log('controller')
    assert 'publishing geometry_msgs/TwistStamped (auto: taken by 1 twist_stamped)' in log
    recent = probe.messages('/cmd_vel')[-10:]
    assert all(m.header.frame_id == 'base_link' for _, m in recent)
    stamps = [m.header.stamp.sec + 1e-9 * m.header.stamp.nanosec for _, m in recent]
    assert abs(stamps[-1] - time.time()) < 1.0 and np.all(np.diff(stamps) > 0)


def test_goal_from_goal_pose_and_cancel(graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import pose_message
    probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}')         # plan_on_start false
    graph.start('controller', f'world_file:={HALLWAY}')
    graph.wait_log('global_planner', 'waiting for a goal on /goal_pose', 60)
    time.sleep(2.0)
    assert not probe.messages('/svg_mppi/path')                     # nothing planned yet
    goal = probe.node.create_publisher(PoseStamped, '/goal_pose', 10)
    probe.wait_for(lambda: probe.node.count_subscribers('/goal_pose') > 0, 20, 'the planner')
    goal.publish(pose_message((4.5, 2.0, 0.0), 'map', probe.node.get_clock().now().to_msg()))
    path = probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 20, 'a path to the goal')
    last = path[-1][1].poses[-1].pose.position
    assert (last.x, last.y) == pytest.approx((4.5, 2.0))
    probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/cmd_vel')), 60,
                   'driving to it')
    cancel = probe.node.create_client(Trigger, '/svg_mppi/cancel')
    probe.wait_for(cancel.service_is_ready, 10, 'svg_mppi/cancel')
    future = cancel.call_async(Trigger.Request())
    answer = probe.wait_for(lambda: future.done() and future.result(), 10, 'cancel answered')
    cancelled = time.monotonic()
    assert answer.success and 'stops' in answer.message
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')[-1][1].poses) == 0, 10,
                   'the empty path')
    time.sleep(0.5)
    after = [m for t, m in probe.messages('/cmd_vel') if t > cancelled + 0.3]
    assert after and all(speed(m) == 0.0 for m in after)
    graph.wait_log('controller', 'the path is empty', 5)


def test_without_odometry_the_monitor_says_so_and_still_judges_deviation(graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(DiagnosticArray, '/diagnostics')
    graph.start('movability_monitor', f'world_file:={HALLWAY}', 'tau_replan:=1.0',
                'odom_timeout:=1.0', 'mass_estimation:=false')
    # The test plays the controller: asks for 0.3 m/s; the fake Vicon's robot never moves.
    cmd = probe.node.create_publisher(Twist, '/cmd_vel', qos.COMMAND)
    forward = Twist()
    forward.linear.x = 0.3
    probe.node.create_timer(0.08, lambda: cmd.publish(forward))
    log = graph.wait_log('movability_monitor', 'no odometry on /odom for 1.0 s', 30)
    log = graph.wait_log('movability_monitor', 'deviating for 1.', 30)
    assert log.count('no odometry on /odom') == 1                     # said once
    # The status published after the log line says so (one published before it may
    # still say 'waiting': diagnostics go out every second).
    probe.wait_for(lambda: [
        d for _, d in probe.messages('/diagnostics')
        if d.status and d.status[0].name == 'svg_mppi: movability monitor' and any(
            kv.key == 'odometry' and kv.value == 'missing' for kv in d.status[0].values)],
        10, "the status saying 'missing'")


def test_an_obstacle_silent_past_obstacle_pose_timeout_is_unknown_and_planned_around(
        graph, probe, vicon):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true',
                'obstacle_pose_timeout:=1.0')
    first = probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 30, 'the first path')
    graph.wait_log('global_planner', 'all poses arrived', 5)
    vicon.hidden = {'/vicon/movable3'}                 # box C, 5 kg, in the planned gap
    log = graph.wait_log('global_planner', 'box_c unknown (no pose)', 15)
    assert 'box_c: no valid pose for 1.0 s; unknown' in log
    paths = probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) > len(first) and
                           probe.messages('/svg_mppi/path'), 10, 'a new path')
    before = np.array([[q.pose.position.x, q.pose.position.y] for q in first[-1][1].poses])
    after = np.array([[q.pose.position.x, q.pose.position.y] for q in paths[-1][1].poses])
    # Box C believed immovable now: the way through the B-C gap at y ~ 1.6 is given up.
    assert before.shape != after.shape or not np.allclose(before, after)
    vicon.hidden = set()
    graph.wait_log('global_planner', 'box_c: tracked again', 10)
