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
"""Every node ends quickly and cleanly on SIGINT or SIGTERM; a killed controller leaves nothing."""

import os
from pathlib import Path
import signal
import subprocess
import time

from conftest import children
from geometry_msgs.msg import Twist
import pytest

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'
NODES = ('controller', 'global_planner', 'movability_monitor', 'mock_vicon')


def shared_memory():
    """Return the POSIX shared-memory segments Python's multiprocessing has made."""
    return {p.name for p in Path('/dev/shm').glob('psm_*')}


def alive(pid):
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    # A zombie is dead but not yet reaped by its (new) parent.
    return Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0] != 'Z'


def start_driving_graph(graph, probe):
    """Start the four nodes, each in its own session, and wait until the robot is driven."""
    probe.subscribe(Twist, '/cmd_vel', 100)
    for name in NODES:
        extra = ('plan_on_start:=true',) if name == 'global_planner' else ()
        graph.start(name, f'world_file:={HALLWAY}', *extra, session=True)
    probe.wait_for(lambda: any(abs(m.linear.x) > 0.05 for _, m in probe.messages('/cmd_vel')),
                   90, 'a non-zero cmd_vel (MPPI running)')
    helpers = children(graph.processes['controller'].pid)
    workers = [pid for pid in helpers
               if b'spawn_main' in Path(f'/proc/{pid}/cmdline').read_bytes()]
    assert len(workers) == 2, helpers         # the two physics workers (and the tracker)
    return helpers


def end(graph, name, how):
    proc = graph.processes[name]
    t0 = time.monotonic()
    how(proc)
    try:
        code = proc.wait(10)
    except subprocess.TimeoutExpired:
        raise AssertionError(f'{name} still running 10 s after the signal:\n'
                             + graph.log(name)[-3000:])
    return code, time.monotonic() - t0


def ctrl_c(proc):
    """Press Ctrl-C in the node's terminal: SIGINT to its whole process group."""
    os.killpg(proc.pid, signal.SIGINT)


def sigterm(proc):
    """Stop it as systemd, `kill` or a launch escalation does: SIGTERM to the process."""
    proc.send_signal(signal.SIGTERM)


@pytest.mark.parametrize('how', [ctrl_c, sigterm], ids=['ctrl-c', 'sigterm'])
def test_each_node_ends_within_2_s_with_code_0_and_leaves_nothing(graph, probe, how):
    before = shared_memory()
    workers = start_driving_graph(graph, probe)
    assert shared_memory() - before                # the controller's segments exist
    times = {}
    for name in NODES:
        code, times[name] = end(graph, name, how)
        log = graph.log(name)
        assert code == 0, f'{name} exit code {code}:\n{log[-3000:]}'
        # The bound. Measured with two busy processes beside: Ctrl-C controller 0.59,
        # planner 0.33, monitor 0.37, mock_vicon 0.38 s; SIGTERM 0.68, 0.37, 0.32, 0.33 s;
        # idle over 50 cycles each, the slowest 1.18 s (docs/bench/shutdown).
        assert times[name] <= 2.0, f'{name} took {times[name]:.2f} s:\n{log[-3000:]}'
        for bad in ('Traceback', 'KeyboardInterrupt', 'leaked shared_memory',
                    'did not finish'):
            assert bad not in log, f'{name}: {bad}\n{log[-3000:]}'
    print(f'{how.__name__}: ' + ', '.join(f'{n} {t:.2f} s' for n, t in times.items()))
    assert not [w for w in workers if alive(w)]
    assert shared_memory() - before == set()


def test_a_killed_controller_leaves_no_workers_behind(graph, probe):
    workers = start_driving_graph(graph, probe)
    graph.processes['controller'].kill()                       # SIGKILL: no clean-up
    graph.processes['controller'].wait(5)
    deadline = time.monotonic() + 5.0
    while time.monotonic() < deadline and any(alive(w) for w in workers):
        time.sleep(0.1)
    assert not [w for w in workers if alive(w)], 'physics workers outlived the controller'


@pytest.mark.parametrize('node', ['mock_vicon', 'controller'])
def test_a_stop_while_a_node_is_still_starting_is_a_request_when_it_starts_held(graph, node):
    # Ctrl-C 0-100 ms after the start: before the interpreter's own handler (code -2 when
    # started directly), during its imports (a KeyboardInterrupt traceback), or while the
    # PyPI ROS wheels re-execute the interpreter (lost: the node ran on; seen at 18 ms).
    # Started held, as the launch files and bringup start the nodes, every one of them is
    # a stop request: code 0, nothing printed about it.
    for k, delay in enumerate((0.0, 0.004, 0.008, 0.012, 0.018, 0.025, 0.04, 0.1)):
        proc = graph.start(node, f'world_file:={HALLWAY}', session=True, held=True)
        time.sleep(delay)
        os.killpg(proc.pid, signal.SIGINT)
        try:
            code = proc.wait(20)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            raise AssertionError(f'{node}: SIGINT {delay} s after the start was lost')
        log = graph.log(node)
        assert code == 0, f'SIGINT {delay} s after the start: code {code}\n{log[-2000:]}'
        assert 'Traceback' not in log and 'KeyboardInterrupt' not in log, log[-2000:]
