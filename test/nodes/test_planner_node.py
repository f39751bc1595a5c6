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
"""global_planner as ``ros2 run`` starts it, fed by mock_vicon or by the test's poses."""

import math
from pathlib import Path

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path as PathMsg
import numpy as np
import pytest
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray
import yaml

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'


def latched(depth=1):
    from svg_mppi_ros.nodes import qos
    return qos.latched(depth)


def path_points(msg):
    return np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses])


def y_at(points, x):
    """Return the path's y where it crosses x (linear between its vertices)."""
    for (x0, y0), (x1, y1) in zip(points[:-1], points[1:]):
        if min(x0, x1) <= x <= max(x0, x1) and x0 != x1:
            return y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    raise AssertionError(f'path never crosses x = {x}')


def test_hallway_path_goes_through_the_lighter_gap(graph, probe):
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    probe.subscribe(MarkerArray, '/svg_mppi/graph', latched())
    graph.start('mock_vicon', f'world_file:={HALLWAY}')
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a path')
    _, msg = probe.messages('/svg_mppi/path')[-1]
    assert msg.header.frame_id == 'map'
    points = path_points(msg)
    # Starts at the robot, ends at the goal (hallway.yaml), waypoints 0.5 m apart.
    assert np.allclose(points[0], [-3.0, 1.5], atol=0.02)
    assert np.allclose(points[-1], [4.5, 2.0], atol=1e-6)
    steps = np.linalg.norm(np.diff(points, axis=0), axis=1)
    assert steps.max() <= 0.5 + 1e-6
    # The boxes stand at x 1.2-1.6: B (20 kg) spans y 0.80-1.41, C (5 kg) 1.71-2.32, A
    # (25 kg) 2.42-3.03. The cheapest gap is B-C (25 kg in it, A-C has 30), and Eq. 1 puts
    # the node nearer the light C: the path crosses x = 1.5 above B's centre, below C's.
    y = y_at(points, 1.5)
    assert 1.105 < y < 2.015, y
    # The roadmap went out too: passage nodes coloured by cost.
    _, markers = probe.wait_for(lambda: probe.messages('/svg_mppi/graph'), 10, 'graph')[-1]
    namespaces = {m.ns: m for m in markers.markers}
    assert namespaces['passages'].points and namespaces['edges'].points


def start_on_replan_world(graph, probe):
    """Start mock_vicon and the planner on replan.yaml; wait for the path over the box."""
    replan = REPO / 'config' / 'worlds' / 'replan.yaml'
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    graph.start('mock_vicon', f'world_file:={replan}')
    graph.start('global_planner', f'world_file:={replan}', 'plan_on_start:=true')
    probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a first path')
    first = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert first[:, 1].max() > 0.5    # over the upper box, believed light (test_planners)


def test_planner_replans_around_a_box_named_non_movable(graph, probe, tmp_path):
    start_on_replan_world(graph, probe)
    names = probe.node.create_publisher(String, '/svg_mppi/non_movable', latched(100))
    names.publish(String(data='upper_box'))
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) >= 2, 30, 'a second path')
    second = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert second[:, 1].min() < -0.5  # the lower corridor
    log = graph.wait_log('global_planner', 'upper_box is not movable', 5)
    assert '-> 1000.0 kg' in log
    # With the lower box immovable as well there is no way at all: the lower box stays
    # marked and the earlier mark is undone (monitor.beliefs_to_try, as the runner
    # does), so the path over the upper box is published again, not an empty one.
    names.publish(String(data='lower_box'))
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) >= 3, 30, 'a third path')
    third = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert len(third) and third[:, 1].max() > 0.5 and third[:, 1].min() > -0.5
    graph.wait_log('global_planner', 'no path with lower_box non-movable: marked immovable, '
                   'upper_box movable again', 5)


def beliefs_of(probe, node):
    """Return ``node``'s latest beliefs: ``box=STATUS`` of every box not as the file says."""
    prefix = 'svg_mppi: belief of '
    if node == 'global_planner':
        msgs = probe.messages('/svg_mppi/beliefs')
        if not msgs:
            return None
        out = []
        for st in msgs[-1][1].status:
            status = {kv.key: kv.value for kv in st.values}.get('status')
            if st.name.startswith(prefix) and status != 'AS_FILE':
                out.append(f'{st.name[len(prefix):]}={status}')
        return ','.join(sorted(out))
    name = {'controller': 'svg_mppi: controller',
            'movability_monitor': 'svg_mppi: movability monitor'}[node]
    for _, msg in reversed(probe.messages('/diagnostics')):
        for st in msg.status:
            values = {kv.key: kv.value for kv in st.values}
            if st.name == name and 'beliefs' in values:
                return values['beliefs']
    return None


@pytest.mark.parametrize('first, second', [('upper_box', 'lower_box'),
                                           ('lower_box', 'upper_box')])
def test_planner_controller_and_monitor_believe_the_same_marks(graph, probe, first, second):
    """
    Two mark requests back to back: the second leaves no way, so the first is undone.

    The planner decides (one plan per request); the controller and the monitor hear the
    requests and the planner's records in whatever order DDS delivers them, and end
    with the planner's beliefs: ``second`` marked, ``first`` as the world file says.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from svg_mppi_ros.monitoring.belief_state import mark_request
    replan = REPO / 'config' / 'worlds' / 'replan.yaml'
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    probe.subscribe(DiagnosticArray, '/svg_mppi/beliefs', latched())
    probe.subscribe(DiagnosticArray, '/diagnostics')
    graph.start('mock_vicon', f'world_file:={replan}')
    graph.start('global_planner', f'world_file:={replan}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={replan}', 'diagnostics_period:=0.5')
    graph.start('movability_monitor', f'world_file:={replan}', 'tau_replan:=300.0',
                'progress_window:=0.0', 'mass_estimation:=false', 'diagnostics_period:=0.5')
    probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a first path')
    nodes = ('global_planner', 'controller', 'movability_monitor')
    probe.wait_for(lambda: all(beliefs_of(probe, n) == '' for n in nodes), 30,
                   'every node reporting its beliefs')
    names = probe.node.create_publisher(String, '/svg_mppi/non_movable', latched(100))
    names.publish(String(data=mark_request(first, 'stalled for 30.0 s')))
    names.publish(String(data=mark_request(second, 'no progress for 25.0 s')))
    expected = f'{second}=MARKED'
    probe.wait_for(lambda: all(beliefs_of(probe, n) == expected for n in nodes), 60,
                   f'planner, controller and monitor all believing {expected}')
    graph.wait_log('global_planner', f'no path with {second} non-movable: marked immovable, '
                   f'{first} movable again', 5)
    # One plan per request: the first path and one more for each mark.
    assert len(probe.messages('/svg_mppi/path')) == 3


def test_goal_outside_the_room_or_in_a_wall_is_refused(graph, probe):
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    graph.start('mock_vicon', f'world_file:={HALLWAY}')
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a path')
    goals = probe.node.create_publisher(PoseStamped, '/goal_pose', 10)
    probe.wait_for(lambda: goals.get_subscription_count() > 0, 10, 'the planner on /goal_pose')

    def goal(x, y, frame='map'):
        msg = PoseStamped()
        msg.header.frame_id = frame
        msg.pose.position.x, msg.pose.position.y = x, y
        msg.pose.orientation.w = 1.0
        goals.publish(msg)

    goal(9.0, 2.0)                       # x beyond the room's 5.0
    graph.wait_log('global_planner', 'goal refused: goal (9.00, 2.00) is outside the room', 10)
    goal(0.5, 3.4)                       # the middle of wall_north
    graph.wait_log('global_planner', 'inside static obstacle wall_north', 10)
    goal(0.0, 2.0, frame='odom')
    graph.wait_log('global_planner', "frame 'odom', expected 'map'", 10)
    assert len(probe.messages('/svg_mppi/path')) == 1   # the previous path stays
    goal(3.0, 1.2)
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) == 2, 20, 'the new path')
    assert np.allclose(path_points(probe.messages('/svg_mppi/path')[-1][1])[-1], [3.0, 1.2])


@pytest.mark.parametrize('node', ['global_planner', 'controller', 'movability_monitor',
                                  'mock_vicon'])
def test_a_malformed_world_file_stops_the_node_naming_file_and_field(graph, tmp_path, node):
    doc = yaml.safe_load(HALLWAY.read_text())
    doc['obstacles'][5]['mass'] = -3.0            # box_b
    bad = tmp_path / 'bad_world.yaml'
    bad.write_text(yaml.safe_dump(doc), encoding='utf-8')
    proc = graph.start(node, f'world_file:={bad}')
    assert proc.wait(60) != 0
    log = graph.log(node)
    assert 'bad_world.yaml' in log and 'obstacles[5].mass' in log, log


def test_no_world_file_is_a_clear_error(graph):
    proc = graph.start('global_planner')
    assert proc.wait(60) != 0
    assert 'world_file is empty' in graph.log('global_planner')


def test_yaw_of_quaternions_round_trips():
    from svg_mppi_ros.nodes.conversions import quaternion_from_yaw, yaw_from_quaternion
    for yaw in (-3.0, -math.pi / 2, 0.0, 0.4, 3.0):
        assert yaw_from_quaternion(quaternion_from_yaw(yaw)) == pytest.approx(yaw)


def test_mock_vicon_clock_drives_nodes_on_sim_time(graph, probe):
    from rosgraph_msgs.msg import Clock
    from svg_mppi_ros.nodes.conversions import stamp_seconds
    probe.subscribe(Clock, '/clock')
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    graph.start('mock_vicon', f'world_file:={HALLWAY}', 'publish_clock:=true')
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true',
                'use_sim_time:=true')
    clocks = probe.wait_for(lambda: len(probe.messages('/clock')) >= 20 and
                            probe.messages('/clock'), 60, '20 /clock messages')
    times = [stamp_seconds(m.clock) for _, m in clocks]
    # Simulated time from 0, one physics step (0.08 s) per message.
    assert times[0] < 30.0 and np.allclose(np.diff(times[:20]), 0.08, atol=1e-6)
    _, msg = probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a path')[-1]
    # The planner stamped its path on the simulated clock, not the wall clock.
    assert stamp_seconds(msg.header.stamp) < 60.0


def test_planner_replans_when_the_mass_estimates_change_the_routes_cost(graph, probe):
    """upper_box believed 5 kg, estimated 29 kg: the path over it costs more than under."""
    from diagnostic_msgs.msg import DiagnosticArray
    from svg_mppi_ros.monitoring.estimation import MassEstimate
    from svg_mppi_ros.nodes.conversions import estimates_message
    start_on_replan_world(graph, probe)
    beliefs = probe.node.create_publisher(DiagnosticArray, '/svg_mppi/mass_beliefs',
                                          latched())
    stamp = probe.node.get_clock().now().to_msg()
    # A small change first (5 -> 5.5 kg): under the 25 % hysteresis, no new path.
    beliefs.publish(estimates_message([MassEstimate('upper_box', 5.5, 3.0, 9.0, 0.0, 0.5, 4)],
                                      stamp))
    graph.wait_log('global_planner', 'route kept', 30)        # heard, judged, kept
    assert len(probe.messages('/svg_mppi/path')) == 1
    beliefs.publish(estimates_message([MassEstimate('upper_box', 29.0, 24.0, 33.0, 0.4, 1.0,
                                                    9)], stamp))
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) >= 2, 30, 'a second path')
    second = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert second[:, 1].min() < -0.5                   # the lower corridor (15 kg box)
    graph.wait_log('global_planner', "mass estimates changed the route's push cost", 5)


def test_planner_explores_a_box_believed_heavy_when_there_is_no_path(graph, probe, tmp_path):
    """
    replan.yaml with upper_box believed 35 kg and lower_box 60 kg: no way believed.

    With explore_probability 0.2 and an estimator publishing, the planner offers the box
    whose prior gives p = 0.39 of under 30 kg (upper_box; lower_box's 0.12 is too little),
    plans over it (at the estimator's first message: the plan before it could not explore)
    and names it on svg_mppi/explored; once it is marked non-movable it is
    not offered again and, with lower_box unlikely light, the robot is stopped.
    """
    from diagnostic_msgs.msg import DiagnosticArray
    from svg_mppi_ros.nodes.conversions import estimates_message
    doc = yaml.safe_load((REPO / 'config' / 'worlds' / 'replan.yaml').read_text())
    for o in doc['obstacles']:
        o['mass'] = {'upper_box': 35.0, 'lower_box': 60.0}.get(o['name'], o.get('mass'))
    world = tmp_path / 'shut.yaml'
    world.write_text(yaml.safe_dump(doc))
    probe.subscribe(PathMsg, '/svg_mppi/path', latched())
    probe.subscribe(String, '/svg_mppi/explored', latched())
    probe.subscribe(DiagnosticArray, '/diagnostics')
    graph.start('mock_vicon', f'world_file:={world}')
    graph.start('global_planner', f'world_file:={world}', 'plan_on_start:=true',
                'explore_probability:=0.2')
    # No estimator yet: no exploring, no path (an empty one).
    probe.wait_for(lambda: probe.messages('/svg_mppi/path'), 60, 'a first (empty) path')
    assert len(probe.messages('/svg_mppi/path')[-1][1].poses) == 0
    graph.wait_log('global_planner', 'no estimates have come on /svg_mppi/mass_beliefs', 5)
    beliefs = probe.node.create_publisher(DiagnosticArray, '/svg_mppi/mass_beliefs',
                                          latched())
    # The estimator's first message: the planner plans again, now exploring.
    beliefs.publish(estimates_message([], probe.node.get_clock().now().to_msg()))
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) >= 2, 30, 'a second path')
    over = path_points(probe.messages('/svg_mppi/path')[-1][1])
    assert len(over) and over[:, 1].max() > 0.5          # over upper_box
    explored = probe.wait_for(lambda: probe.messages('/svg_mppi/explored'), 10, 'explored')
    assert explored[-1][1].data == 'upper_box'
    graph.wait_log('global_planner', 'trying boxes that may be light: upper_box (35 kg, '
                   'p = 0.39 of under 30 kg)', 5)
    graph.wait_log('global_planner', 'the mass estimator is up, exploring is possible: svg '
                   'path', 5)
    told = probe.wait_for(lambda: [d.status[0] for _, d in probe.messages('/diagnostics')
                                   if d.status[0].name == 'svg_mppi: global planner'], 5,
                          'exploring on /diagnostics')
    assert 'upper_box (35 kg, p = 0.39' in told[0].message
    assert {kv.key: kv.value for kv in told[0].values}['exploring'] == 'upper_box'
    count = len(probe.messages('/svg_mppi/path'))
    names = probe.node.create_publisher(String, '/svg_mppi/non_movable', latched(100))
    names.publish(String(data='upper_box'))
    probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) > count, 30, 'a third path')
    assert len(probe.messages('/svg_mppi/path')[-1][1].poses) == 0
    assert 'lower_box (' not in graph.log('global_planner')
