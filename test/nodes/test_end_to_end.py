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
"""The whole graph in separate processes over DDS: mock_vicon, planner, controller, monitor."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path as PathMsg
import numpy as np
from std_msgs.msg import String
from svg_mppi_ros.monitoring.belief_state import parse_mark_request

REPO = Path(__file__).resolve().parents[2]
WORLDS = REPO / 'config' / 'worlds'


def start_all(graph, world, *monitor_params):
    graph.start('mock_vicon', f'world_file:={world}')
    graph.start('global_planner', f'world_file:={world}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={world}')
    graph.start('movability_monitor', f'world_file:={world}', *monitor_params)


def distance_to(goal, probe, topic):
    def near():
        msgs = probe.messages(topic)
        if not msgs:
            return None
        p = msgs[-1][1].pose.position
        return np.hypot(p.x - goal[0], p.y - goal[1]) <= 0.30
    return near


def wait_for_explanation(probe, what):
    """Wait for the monitor's statuses that explain a mark (they carry a condition)."""
    return probe.wait_for(lambda: [
        d.status[0] for _, d in probe.messages('/diagnostics')
        if d.status and d.status[0].name == 'svg_mppi: movability monitor'
        and any(kv.key == 'condition' for kv in d.status[0].values)], 10, what)


def test_hallway_goal_reached_by_pushing_the_light_box(graph, probe):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(PoseStamped, '/vicon/movable3', qos.POSES)   # box_c, 5 kg
    probe.subscribe(PoseStamped, '/vicon/movable2', qos.POSES)   # box_b, 20 kg
    probe.subscribe(DiagnosticArray, '/diagnostics')
    from geometry_msgs.msg import Twist
    probe.subscribe(Twist, '/cmd_vel', 100)
    start_all(graph, WORLDS / 'hallway.yaml')
    probe.wait_for(distance_to((4.5, 2.0), probe, '/vicon/dingo'), 150, 'the goal')
    # The controller's own loop-time figures while it pushed (reported, not judged).
    loops = [{kv.key: kv.value for kv in d.status[0].values}
             for _, d in probe.messages('/diagnostics')
             if d.status and d.status[0].name == 'svg_mppi: controller' and d.status[0].values]
    times = [t for t, _ in probe.messages('/cmd_vel')]
    print(f'hallway over DDS: /cmd_vel {(len(times) - 1) / (times[-1] - times[0]):.2f} Hz; '
          f'MPPI loop median {loops[-1]["loop_ms_median"]} ms, p95 {loops[-1]["loop_ms_p95"]} '
          f'ms, max {loops[-1]["loop_ms_max"]} ms over {loops[-1]["updates"]} updates')
    c = probe.messages('/vicon/movable3')[-1][1].pose.position
    b = probe.messages('/vicon/movable2')[-1][1].pose.position
    moved_c = np.hypot(c.x - 1.4, c.y - 2.015)
    moved_b = np.hypot(b.x - 1.6, b.y - 1.105)
    print(f'hallway over DDS: box C (5 kg) moved {moved_c:.2f} m, box B (20 kg) {moved_b:.2f} m')
    # The light box is pushed out of the B-C gap in every run: over 8 runs (seeds 1-6,
    # and seed 1 twice more) C moved 0.36-3.38 m. Which other box the robot brushes on
    # the way is chaotic over DDS: B moved 0-1.04 m, and in one of the 8 runs more than C
    # did, so B is not judged here (the choice of the lighter box is asserted, over
    # seeds, in test_controller.py and by the planner tests).
    assert moved_c > 0.2, (moved_c, moved_b)
    graph.wait_log('controller', '/cmd_vel: goal reached', 10)


def test_hallway_goal_reached_in_a_world_that_is_not_the_model(graph, probe):
    """
    mock_vicon under the lab preset: the MuJoCo world, the platform model, a noisy Vicon.

    The clones stay pybullet's planar model: the robot must still arrive (its time is
    printed; the gap it measures is a benchmark's, docs/experiments/reality_gap.md).
    """
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    world = WORLDS / 'hallway.yaml'
    graph.start('mock_vicon', f'world_file:={world}', 'reality:=lab')
    graph.start('global_planner', f'world_file:={world}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={world}')
    graph.start('movability_monitor', f'world_file:={world}')
    start = time.monotonic()
    probe.wait_for(distance_to((4.5, 2.0), probe, '/vicon/dingo'), 150, 'the goal')
    print(f'hallway under lab over DDS: goal after {time.monotonic() - start:.1f} s')
    assert 'Traceback' not in graph.log('mock_vicon')


def test_replan_world_monitor_names_the_box_and_the_robot_arrives(graph, probe):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    probe.subscribe(DiagnosticArray, '/diagnostics')
    world = WORLDS / 'replan.yaml'
    start_all(graph, world, 'tau_replan:=3.0', 'mass_estimation:=false')   # the paper's
    names = probe.wait_for(lambda: probe.messages('/svg_mppi/non_movable'), 120,
                           'a non-movable obstacle')
    assert parse_mark_request(names[0][1].data)[0] == 'upper_box'   # the box, then why
    paths = probe.wait_for(lambda: len(probe.messages('/svg_mppi/path')) >= 2 and
                           probe.messages('/svg_mppi/path'), 30, 'a new path')
    first = np.array([[p.pose.position.x, p.pose.position.y] for p in paths[0][1].poses])
    last = np.array([[p.pose.position.x, p.pose.position.y] for p in paths[-1][1].poses])
    assert first[:, 1].max() > 0.5 and last[:, 1].min() < -0.5   # over, then under
    # The explanation is a message of its own: it may arrive after the new path.
    explained = wait_for_explanation(probe, 'the replan explained on /diagnostics')
    values = {kv.key: kv.value for kv in explained[0].values}
    assert values['obstacle'] == 'upper_box' and float(values['held_s']) >= 3.0
    assert values['mass_before_kg'] == '5.0' and values['mass_after_kg'] == '1000.0'
    graph.wait_log('movability_monitor', 'planner answered', 20)
    probe.wait_for(distance_to((3.5, 0.0), probe, '/vicon/dingo'), 150, 'the goal')


def test_monitor_retries_an_absent_planner_without_blocking(graph, probe):
    """No planner: the monitor fires, logs and retries; it keeps judging meanwhile."""
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import path_message
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    world = WORLDS / 'replan.yaml'
    graph.start('mock_vicon', f'world_file:={world}')
    graph.start('movability_monitor', f'world_file:={world}', 'tau_replan:=1.0',
                'retry_period:=0.2', 'mass_estimation:=false')
    # The test plays the controller: drive +x into the static divider at 0.3 m/s.
    from geometry_msgs.msg import Twist
    cmd = probe.node.create_publisher(Twist, '/cmd_vel', qos.COMMAND)
    path = probe.node.create_publisher(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    path.publish(path_message(np.array([[-3.0, 0.0], [3.0, 0.0]]), 'map',
                              probe.node.get_clock().now().to_msg()))
    twist = Twist()
    twist.linear.x = 0.3
    probe.node.create_timer(0.08, lambda: cmd.publish(twist))
    graph.wait_log('movability_monitor', '/svg_mppi/replan is not available', 120)
    assert graph.processes['movability_monitor'].poll() is None


def test_mass_estimation_marks_a_heavy_box_that_stands_up_to_the_push(graph, probe):
    """
    The test plays the controller: up into the upper corridor, then +x into upper_box.

    The box is believed 5 kg and weighs 300. The monitor's estimator must mark it, with
    its reason, after the stall window of pushing (0.8 s), long before the paper's 30 s
    or the 25 s no-progress window; the planner is absent (the monitor retries it).
    """
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import path_message
    from geometry_msgs.msg import Twist
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    probe.subscribe(DiagnosticArray, '/diagnostics')
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    world = WORLDS / 'replan.yaml'
    graph.start('mock_vicon', f'world_file:={world}')
    graph.start('movability_monitor', f'world_file:={world}', 'mass_estimation:=true')
    cmd = probe.node.create_publisher(Twist, '/cmd_vel', qos.COMMAND)
    path = probe.node.create_publisher(PathMsg, '/svg_mppi/path', qos.LATCHED_PATH)
    path.publish(path_message(np.array([[-3.5, 0.0], [-3.5, 1.0], [3.5, 1.0]]), 'map',
                              probe.node.get_clock().now().to_msg()))
    in_corridor = []

    def drive() -> None:
        # Steered by the poses, not the clock: a loaded machine slows the simulation.
        poses = probe.messages('/vicon/dingo')
        twist = Twist()
        if poses and (in_corridor or poses[-1][1].pose.position.y >= 1.0):
            in_corridor.append(True)
            twist.linear.x = 0.3                     # east, into upper_box at x = 0
        elif poses:
            twist.linear.y = 0.3                     # from y = 0 to the corridor, y = 1
        cmd.publish(twist)
    probe.node.create_timer(0.08, drive)
    names = probe.wait_for(lambda: probe.messages('/svg_mppi/non_movable'), 60,
                           'a non-movable obstacle')
    assert parse_mark_request(names[0][1].data)[0] == 'upper_box'   # the box, then why
    explained = wait_for_explanation(probe, 'the mark explained on /diagnostics')
    values = {kv.key: kv.value for kv in explained[0].values}
    assert values['condition'] == 'estimated immovable'
    print(f"upper_box marked immovable after {float(values['held_s']):.2f} s held")
    assert float(values['held_s']) < 5.0                  # seconds of pushing it
    assert 'upper_box' in explained[0].message and 'kg likely' in explained[0].message


def test_mass_estimation_turns_the_robot_from_the_heavy_box_and_it_arrives(graph, probe):
    """
    upper_box is believed 5 kg and weighs 300: the estimator says so after a push.

    Then either the estimator marks the box, once the pushes favour immovable over the
    threshold (in the simulator, 0.24 s into the push), or the planner takes the lower
    corridor first, because the estimates raised the upper route's Eq. 2 cost (they do
    within a second; over DDS the two race). Either way no condition of the paper's
    monitor (30 s) nor the no-progress window (25 s) has to fire: without the estimator
    the mark is theirs.
    """
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import estimates_from_message
    from visualization_msgs.msg import MarkerArray
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    probe.subscribe(DiagnosticArray, '/diagnostics')
    probe.subscribe(DiagnosticArray, '/svg_mppi/mass_beliefs', qos.latched(1))
    probe.subscribe(MarkerArray, '/svg_mppi/mass_markers', qos.MARKERS)
    world = WORLDS / 'replan.yaml'
    bag = graph.logs / 'estimation_bag'
    recorder = graph.start('record', executable='svg-mppi', args=(
        'bag', 'record', str(bag), '--duration', '30', '--world', str(world), '--topics',
        '/vicon/dingo', '/vicon/upper_box', '/vicon/lower_box', '/cmd_vel',
        '/svg_mppi/mass_beliefs'))
    graph.wait_log('record', 'recording into', 30)
    # tau_replan and the no-progress window as on the robot (30 s, 25 s).
    start_all(graph, world, 'mass_estimation:=true')
    beliefs = probe.wait_for(lambda: [
        m for _, m in probe.messages('/svg_mppi/mass_beliefs')
        if estimates_from_message(m)[0].get('upper_box')
        and estimates_from_message(m)[0]['upper_box'].p_immovable >= 0.95], 120,
        'the belief that upper_box is heavy')
    upper = estimates_from_message(beliefs[-1])[0]['upper_box']
    assert upper.low <= 300.0 <= upper.high
    print(f'upper_box believed heavy after {upper.pushed_s:.2f} s of pushing')
    assert upper.pushed_s < 5.0                      # seconds of pushing it
    texts = probe.wait_for(lambda: [mk.text for _, m in probe.messages('/svg_mppi/mass_markers')
                                    for mk in m.markers if mk.text.startswith('upper_box')],
                           10, 'a text marker over upper_box')
    assert 'kg' in texts[-1]
    probe.wait_for(distance_to((3.5, 0.0), probe, '/vicon/dingo'), 150, 'the goal')
    marks = [parse_mark_request(m.data)[0]
             for _, m in probe.messages('/svg_mppi/non_movable')]
    rerouted = 'mass estimates changed the route' in graph.log('global_planner')
    assert rerouted or 'upper_box' in marks
    for status in [d.status[0] for _, d in probe.messages('/diagnostics')
                   if d.status and d.status[0].name == 'svg_mppi: movability monitor']:
        values = {kv.key: kv.value for kv in status.values}
        if 'condition' in values:                    # a mark, explained: the estimator's
            assert values['condition'] == 'estimated immovable', status.message
            assert 'kg likely' in status.message
    assert 'lower_box' not in marks
    # The bag replayed into the estimator gives the beliefs the monitor published.
    assert recorder.wait(60) == 0
    from svg_mppi_ros.bench.bags import beliefs_from_bag
    from svg_mppi_ros.world import load_world
    out = beliefs_from_bag(bag, load_world(world))
    published = out.recorded[-1][1]['upper_box']
    replayed = out.replayed['upper_box'][-1][1]
    print(f'upper_box published {published}, replayed {replayed}; marks {out.marks}')
    # The replay ticks where the bag's clock puts them, the node where its timer fell. On
    # an idle machine the two agree closely (16 cycles replayed by both; 45.1-849.7 kg
    # published against 45.0-848.2 kg replayed); with two busy processes beside, the
    # node's late ticks judge fewer, longer cycles (measured: 11 updates and 0.89 s in
    # contact live, 18 and 1.45 s replayed; lows 33.4 and 52.8 kg). What holds however
    # the node's ticks fell is judged: the same conclusion, each interval holding the
    # true mass, the two intervals overlapping. The MAP is not compared: above the most
    # the robot can push, every mass explains a box that does not move, and the flat
    # posterior's mode falls anywhere on it (300.8 and 49.6 kg in one run).
    print(f'pushed_s live {published.pushed_s:.2f} s, replayed {replayed.pushed_s:.2f} s; '
          f'updates {published.updates} and {replayed.updates}; intervals '
          f'{published.low:.1f}-{published.high:.1f} and {replayed.low:.1f}-'
          f'{replayed.high:.1f} kg')
    assert published.updates > 0 and replayed.updates > 0
    for estimate in (published, replayed):
        assert estimate.low <= 300.0 <= estimate.high, estimate
    assert max(published.low, replayed.low) <= min(published.high, replayed.high)
    assert replayed.p_immovable >= 0.95 and published.p_immovable >= 0.95


def start_exploring(graph, probe, world):
    """Start the graph, the estimator first, the planner exploring; return what it offers."""
    from svg_mppi_ros.nodes.conversions import explored_names
    graph.start('mock_vicon', f'world_file:={world}')
    graph.start('movability_monitor', f'world_file:={world}', 'mass_estimation:=true')
    graph.wait_log('movability_monitor', 'tau_replan', 30)
    graph.start('controller', f'world_file:={world}')
    graph.start('global_planner', f'world_file:={world}', 'plan_on_start:=true',
                'explore_probability:=0.2')
    explored = probe.wait_for(lambda: probe.messages('/svg_mppi/explored'), 60, 'exploring')
    return explored_names(explored[-1][1])


def test_exploring_finds_the_way_the_world_file_believes_shut(graph, probe, tmp_path):
    """
    A wall with one door, believed 35 kg (immovable) and truly 8 kg: no path believed.

    With explore_probability 0.2 and mass_estimation on, the planner offers the door
    (its prior: p = 0.39 of under 30 kg) and names it on svg_mppi/explored; the
    controller's clones take it as movable and push it, the estimator learns it is light
    and the robot arrives (as test_estimation's closed-loop run does).
    """
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.world import Bounds, BoxObstacle, Pose2D, Robot, save_world, World
    door = BoxObstacle('door', (0.4, 0.76, 0.5), Pose2D(0.0, 0.0, 0.0), 35.0, '/vicon/door',
                       true_mass=8.0)
    south = BoxObstacle('south', (0.3, 2.6, 0.5), Pose2D(0.0, -1.7, 0.0), None,
                        '/vicon/south', static=True)
    north = BoxObstacle('north', (0.3, 2.62, 0.5), Pose2D(0.0, 1.69, 0.0), None,
                        '/vicon/north', static=True)
    world = tmp_path / 'door.yaml'
    save_world(World('closed_door', Bounds(-3, 3, -3, 3), (2.5, 0.0),
                     Robot(start=Pose2D(-2.5, 0.0)), (door, south, north)), world)
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(PoseStamped, '/vicon/door', qos.POSES)
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    probe.subscribe(String, '/svg_mppi/explored', qos.latched(1))
    explored = start_exploring(graph, probe, world)
    assert explored == {'door'}
    probe.wait_for(distance_to((2.5, 0.0), probe, '/vicon/dingo'), 150, 'the goal')
    door_at = probe.messages('/vicon/door')[-1][1].pose.position
    assert np.hypot(door_at.x, door_at.y) > 0.2                  # pushed out of the way
    assert probe.messages('/svg_mppi/non_movable') == []


def test_an_explored_box_that_is_heavy_is_marked_by_the_estimator(graph, probe, tmp_path):
    """
    replan.yaml believed shut: upper_box 35 kg (truly 300), lower_box 40 kg (truly 15).

    Both offered (p = 0.39 and 0.30 of under 30 kg); the planner takes the upper way
    first (measured in the runner: the same), the monitor's estimator, told it is
    offered, marks it after a push (not the 25 s window), and the robot pushes the lower
    box through instead, learnt light (the runner: 10-17 kg, truly 15).
    """
    import yaml
    from diagnostic_msgs.msg import DiagnosticArray
    from svg_mppi_ros.nodes import qos
    from svg_mppi_ros.nodes.conversions import estimates_from_message
    doc = yaml.safe_load((WORLDS / 'replan.yaml').read_text())
    for o in doc['obstacles']:
        if o['name'] == 'upper_box':
            o['mass'] = 35.0
        elif o['name'] == 'lower_box':
            o['mass'], o['true_mass'] = 40.0, 15.0
    world = tmp_path / 'shut.yaml'
    world.write_text(yaml.safe_dump(doc))
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(String, '/svg_mppi/non_movable', qos.LATCHED_NAMES)
    probe.subscribe(String, '/svg_mppi/explored', qos.latched(1))
    probe.subscribe(DiagnosticArray, '/svg_mppi/mass_beliefs', qos.latched(1))
    explored = start_exploring(graph, probe, world)
    assert explored == {'upper_box', 'lower_box'}
    probe.wait_for(distance_to((3.5, 0.0), probe, '/vicon/dingo'), 150, 'the goal')
    marks = [parse_mark_request(m.data)[0]
             for _, m in probe.messages('/svg_mppi/non_movable')]
    assert 'lower_box' not in marks
    if 'upper_box' in marks:                # it went the upper way first
        # marked by the estimator ("upper_box: 58 kg likely ..."), not by a window
        lines = graph.log('movability_monitor').splitlines()
        assert any('upper_box: ' in line and 'kg likely' in line for line in lines)
        assert not any('no progress' in line and 'upper_box' in line for line in lines)
    lower = [estimates_from_message(m)[0].get('lower_box')
             for _, m in probe.messages('/svg_mppi/mass_beliefs')]
    lower = [e for e in lower if e is not None]
    assert lower and lower[-1].p_immovable < 0.05 and lower[-1].high < 30.0, lower[-1]
