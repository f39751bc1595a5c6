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
"""The installed launch files, run by the ROS 2 launch system as ``ros2 launch`` runs them."""

import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from conftest import children
from geometry_msgs.msg import PoseStamped, Twist, TwistStamped
from nav_msgs.msg import Odometry, Path as PathMsg
import numpy as np
import pytest

try:
    import launch_ros  # noqa: F401 - only whether the launch system is there
    HAVE_LAUNCH = True
except ImportError:
    HAVE_LAUNCH = False

pytestmark = pytest.mark.skipif(
    not HAVE_LAUNCH, reason='the ROS 2 launch system (launch, launch_ros) is not installed: '
    'it is not on PyPI; on a ROS 2 Jazzy install, source /opt/ros/jazzy/setup.bash')

# What `ros2 launch FILE ARG:=VALUE ...` does: one LaunchService running the file.
RUNNER = """
import faulthandler, signal, sys
faulthandler.register(signal.SIGUSR1, all_threads=True)   # where a hung launch is waiting
from launch import LaunchDescription, LaunchService
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
arguments = [a.split(':=', 1) for a in sys.argv[2:]]
service = LaunchService(argv=sys.argv[2:])
service.include_launch_description(LaunchDescription([IncludeLaunchDescription(
    PythonLaunchDescriptionSource(sys.argv[1]), launch_arguments=arguments)]))
sys.exit(service.run())
"""
GOAL = (4.5, 2.0)                               # hallway.yaml


def launch(graph, name, launch_file, *arguments):
    """Start ``launch_file`` of the colcon install under the launch system."""
    env = dict(graph.env, AMENT_PREFIX_PATH=os.pathsep.join(
        [str(graph.install.prefix)] + [p for p in os.environ.get(
            'AMENT_PREFIX_PATH', '').split(os.pathsep) if p]))
    env['PATH'] = str(graph.install.prefix / 'bin') + os.pathsep + env.get('PATH', '')
    log = open(graph.logs / f'{name}.log', 'w', encoding='utf-8')
    proc = subprocess.Popen(
        [sys.executable, '-c', RUNNER, str(graph.install.share('launch', launch_file)),
         *arguments], stdout=log, stderr=subprocess.STDOUT, env=env, cwd=graph.logs,
        start_new_session=True)
    log.close()
    graph.processes[name] = proc
    return proc


def wait_or_dump(graph, name, timeout):
    """Wait for the launch ``name`` to end; if it does not, fail with its threads' stacks."""
    proc = graph.processes[name]
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        proc.send_signal(signal.SIGUSR1)
        time.sleep(1.0)
        raise AssertionError(f'{name} still running {timeout} s after the signal:\n'
                             + graph.log(name)[-6000:])


def interrupt(graph, name):
    """
    Ctrl-C in the launch's terminal; return how long it took to end, and its log.

    A terminal sends SIGINT to its whole foreground process group: the launch service,
    every node and the controller's physics workers. The launch service then only waits
    (it sends SIGINT itself only when noninteractive), and escalates to SIGTERM after 5 s.
    """
    proc = graph.processes[name]
    t0 = time.monotonic()
    os.killpg(proc.pid, signal.SIGINT)
    wait_or_dump(graph, name, 15)
    return time.monotonic() - t0, graph.log(name)


def assert_clean_exit(elapsed, log, processes):
    """Every node ended by itself within 3 s, exit code 0, nothing escalated."""
    # Measured with two busy processes beside: 1.00-1.15 s for the launch and its four
    # nodes after a Ctrl-C to the group; 3 s leaves the launch service's own exit room.
    assert elapsed <= 3.0, f'{elapsed:.1f} s:\n{log[-3000:]}'
    assert 'SIGTERM' not in log and 'SIGKILL' not in log, log[-3000:]
    assert 'Traceback' not in log and 'leaked shared_memory' not in log, log[-3000:]
    assert log.count('process has finished cleanly') == processes, log[-3000:]


def near_goal(probe, topic):
    def near():
        msgs = probe.messages(topic)
        if msgs:
            p = msgs[-1][1].pose.position
            return np.hypot(p.x - GOAL[0], p.y - GOAL[1]) <= 0.30
    return near


def test_sim_launch_drives_the_hallway_to_its_goal_and_ctrl_c_ends_it_cleanly(graph, probe):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(Twist, '/cmd_vel', 100)
    launch(graph, 'launch', 'sim.launch.py', 'world_file:=hallway.yaml')
    t0 = time.monotonic()
    probe.wait_for(near_goal(probe, '/vicon/dingo'), 150, 'the goal')
    print(f'sim.launch.py: hallway goal reached {time.monotonic() - t0:.1f} s after launch')
    assert any(abs(m.linear.x) > 0.05 for _, m in probe.messages('/cmd_vel'))
    elapsed, log = interrupt(graph, 'launch')
    print(f'sim.launch.py: all four nodes ended {elapsed:.2f} s after SIGINT')
    assert_clean_exit(elapsed, log, 4)


def test_namespace_and_twist_stamped_move_the_whole_graph_and_it_still_arrives(graph, probe):
    from svg_mppi_ros.nodes import qos
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    probe.subscribe(TwistStamped, '/r1/cmd_vel', 100)
    probe.subscribe(PathMsg, '/r1/svg_mppi/path', qos.LATCHED_PATH)
    probe.subscribe(Odometry, '/r1/odom')
    launch(graph, 'launch', 'sim.launch.py', 'world_file:=hallway.yaml', 'namespace:=r1',
           'command_type:=twist_stamped')
    probe.wait_for(near_goal(probe, '/vicon/dingo'), 150, 'the goal')
    node = probe.node
    names = dict(node.get_topic_names_and_types())
    ours = [t for t in names if 'svg_mppi' in t or t.endswith(('cmd_vel', 'odom', 'goal_pose'))]
    assert ours and all(t.startswith('/r1/') for t in ours), ours
    assert names['/r1/cmd_vel'] == ['geometry_msgs/msg/TwistStamped']
    services = [s for s, _ in node.get_service_names_and_types() if 'svg_mppi' in s]
    assert set(services) >= {'/r1/svg_mppi/replan', '/r1/svg_mppi/cancel'}
    assert {n for n, ns in node.get_node_names_and_namespaces() if ns == '/r1'} >= {
        'global_planner', 'controller', 'movability_monitor', 'mock_vicon'}
    stamped = probe.messages('/r1/cmd_vel')
    assert stamped and all(m.header.frame_id == 'base_link' for _, m in stamped[-20:])
    assert probe.messages('/r1/svg_mppi/path') and probe.messages('/r1/odom')
    elapsed, log = interrupt(graph, 'launch')
    print(f'sim.launch.py namespace:=r1 command_type:=twist_stamped: goal reached; ended '
          f'{elapsed:.2f} s after SIGINT')
    assert_clean_exit(elapsed, log, 4)


def test_sim_launch_on_sim_time_publishes_the_clock_the_nodes_follow(graph, probe):
    from rosgraph_msgs.msg import Clock
    from svg_mppi_ros.nodes import qos
    probe.subscribe(Clock, '/clock')
    probe.subscribe(PoseStamped, '/vicon/dingo', qos.POSES)
    launch(graph, 'launch', 'sim.launch.py', 'world_file:=hallway.yaml', 'use_sim_time:=true')

    def moved():
        msgs = probe.messages('/vicon/dingo')
        return msgs and msgs[-1][1].pose.position.x > -2.5     # starts at -3.0
    probe.wait_for(moved, 90, 'the robot moving 0.5 m on simulated time')
    clock = probe.wait_for(lambda: probe.messages('/clock'), 10, '/clock')
    assert clock[-1][1].clock.sec < time.time() - 1e6              # simulated, from 0
    log = graph.log('launch')
    assert 'already registered for node name' not in log          # one node per name
    elapsed, log = interrupt(graph, 'launch')
    assert_clean_exit(elapsed, log, 4)


def descendants(pid):
    """Return every process under ``pid``: the nodes, the physics workers, their trackers."""
    found, todo = [], [pid]
    while todo:
        kids = children(todo.pop())
        found += kids
        todo += kids
    return found


def shared_memory():
    """Return the POSIX shared-memory segments Python's multiprocessing has made."""
    return {p.name for p in Path('/dev/shm').glob('psm_*')}


def gone(pid):
    """Whether ``pid`` has ended (a zombie not yet reaped by its new parent counts)."""
    try:
        return Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0] == 'Z'
    except OSError:
        return True


@pytest.mark.parametrize('signum', [signal.SIGINT, signal.SIGTERM], ids=['sigint', 'sigterm'])
def test_signalling_only_the_launch_process_ends_every_node_cleanly(graph, probe, signum):
    # As systemd, a supervisor or `kill -INT PID` stops a robot's launch: the signal reaches
    # the launch service alone, not its process group. SIGINT: the launch interrupts every
    # node (InterruptOnShutdown) and reports each one's exit. SIGTERM: the launch service
    # ends at once without stopping its nodes; each node then gets SIGTERM from the kernel
    # (its parent died) and stops; the launch is gone, so nothing reports exit codes, and
    # what is judged is that every process is gone and nothing is left in /dev/shm.
    before = shared_memory()
    probe.subscribe(Twist, '/cmd_vel', 100)
    proc = launch(graph, 'launch', 'sim.launch.py', 'world_file:=hallway.yaml')
    probe.wait_for(lambda: any(abs(m.linear.x) > 0.05 for _, m in probe.messages('/cmd_vel')),
                   90, 'a non-zero cmd_vel (MPPI running)')
    tree = descendants(proc.pid)
    assert len(tree) >= 6, tree                 # four nodes and the controller's workers
    assert shared_memory() - before             # the controller's segments exist
    t0 = time.monotonic()
    os.kill(proc.pid, signum)
    wait_or_dump(graph, 'launch', 15)
    while time.monotonic() - t0 < 15 and not all(gone(p) for p in tree):
        time.sleep(0.02)
    elapsed = time.monotonic() - t0
    log = graph.log('launch')
    print(f'sim.launch.py, {signal.Signals(signum).name} to the launch process only: '
          f'all {len(tree)} processes gone {elapsed:.2f} s after it')
    assert all(gone(p) for p in tree), (tree, log[-3000:])
    # Every node stops within 2 s of the signal (the bound), its workers with it.
    # Measured with two busy processes beside: SIGINT 0.89-1.21 s (7 runs), SIGTERM
    # 0.83-1.16 s (4 runs), all seven processes gone.
    assert elapsed <= 2.0, f'{elapsed:.1f} s:\n{log[-3000:]}'
    assert 'escalating' not in log and 'SIGKILL' not in log, log[-3000:]
    assert 'Traceback' not in log and 'leaked shared_memory' not in log, log[-3000:]
    if signum == signal.SIGINT:
        assert proc.returncode == 0, log[-3000:]
        assert log.count('process has finished cleanly') == 4, log[-3000:]
    deadline = time.monotonic() + 2.0           # the resource tracker unlinks last
    while time.monotonic() < deadline and shared_memory() - before:
        time.sleep(0.05)
    assert shared_memory() - before == set()


def test_dingo_launch_needs_the_robot_namespace_and_world_and_says_so(graph):
    proc = launch(graph, 'dingo', 'dingo.launch.py')
    assert proc.wait(30) != 0
    log = graph.log('dingo')
    assert "missing required argument 'namespace'" in log, log[-2000:]
