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
Faults injected over DDS: processes killed and restarted, the CPU taken away.

What must hold (docs/reliability.md): no crash; no motion on a stale robot pose; the
controller keeps the last path it has when the planner dies and takes the restarted
planner's path; the rest keeps driving when the monitor dies. The robot's and one
obstacle's pose streams stopping, and the controller SIGKILLed, are in
test_controller_node.py, test_vicon_faults.py and test_shutdown.py.
"""

from pathlib import Path
import signal
import subprocess
import sys
import time

from geometry_msgs.msg import Twist
import numpy as np

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'


def speed(msg):
    return float(np.hypot(msg.linear.x, msg.linear.y) + abs(msg.angular.z))


def driving_after(probe, t0, timeout):
    return probe.wait_for(lambda: next((t for t, m in probe.messages('/cmd_vel')
                                        if t > t0 and speed(m) > 0.05), None),
                          timeout, 'driving')


def moving_share(probe, start, end):
    moving = [speed(m) > 0.0 for t, m in probe.messages('/cmd_vel') if start < t <= end]
    return float(np.mean(moving)) if moving else 0.0


def start_graph(graph, probe, monitor=False):
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}')
    if monitor:
        graph.start('movability_monitor', f'world_file:={HALLWAY}')
    driving_after(probe, 0.0, 90)


def test_a_killed_planner_leaves_the_last_path_and_a_restarted_one_is_taken(
        graph, probe, vicon):
    start_graph(graph, probe)
    graph.processes['global_planner'].send_signal(signal.SIGKILL)
    graph.processes['global_planner'].wait(10)
    killed = time.monotonic()
    time.sleep(3.0)
    # The controller drives on along the path it has (it is latched there).
    share = moving_share(probe, killed, time.monotonic())
    print(f'planner killed: {100 * share:.0f} % of commands in the next 3 s drive')
    assert share > 0.9
    paths_before = graph.log('controller').count('new path')
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    restarted = time.monotonic()
    share = moving_share(probe, killed, restarted)
    probe.wait_for(lambda: graph.log('controller').count('new path') > paths_before, 60,
                   "the restarted planner's path")
    taken = time.monotonic() - restarted
    assert graph.processes['controller'].poll() is None
    driving_after(probe, time.monotonic(), 10)
    print(f'planner SIGKILLed: {100 * share:.0f} % of commands non-zero in the 3 s after; '
          f'the path of the restarted planner taken {taken:.2f} s after its start')


def test_a_killed_monitor_leaves_the_rest_driving(graph, probe, vicon):
    start_graph(graph, probe, monitor=True)
    graph.processes['movability_monitor'].send_signal(signal.SIGKILL)
    graph.processes['movability_monitor'].wait(10)
    killed = time.monotonic()
    time.sleep(3.0)
    share = moving_share(probe, killed, time.monotonic())
    print(f'monitor SIGKILLed: {100 * share:.0f} % of commands non-zero in the 3 s after')
    assert share > 0.9
    for name in ('controller', 'global_planner'):
        assert graph.processes[name].poll() is None, name


def test_under_cpu_starvation_the_graph_keeps_commanding_and_does_not_crash(
        graph, probe, vicon):
    """Two processes spinning both cores for 10 s (the 30 s figures: docs/reliability.md)."""
    start_graph(graph, probe, monitor=True)
    hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass']) for _ in range(2)]
    t0 = time.monotonic()
    try:
        time.sleep(10.0)
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait(5)
    t1 = time.monotonic()
    for name in ('controller', 'global_planner', 'movability_monitor'):
        assert graph.processes[name].poll() is None, name
        assert 'Traceback' not in graph.log(name), name
    arrivals = [t for t, _ in probe.messages('/cmd_vel') if t0 <= t <= t1]
    print(f'two busy processes, 10 s: cmd_vel {(len(arrivals) - 1) / (t1 - t0):.2f} Hz, '
          f'largest gap {1e3 * max(np.diff(arrivals)):.0f} ms')
    # Not a timing bar (a loaded test machine varies): commands must keep coming at all.
    assert len(arrivals) > 5 * 10 and max(np.diff(arrivals)) < 2.0
    driving_after(probe, t1, 10)
