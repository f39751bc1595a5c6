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
"""controller as ``ros2 run`` starts it: its rate, and when it refuses to drive."""

from pathlib import Path
import time

from diagnostic_msgs.msg import DiagnosticArray
from geometry_msgs.msg import Twist
import numpy as np
import pytest
import yaml

REPO = Path(__file__).resolve().parents[2]
HALLWAY = REPO / 'config' / 'worlds' / 'hallway.yaml'
PERIOD = 0.08


def speed(msg):
    return float(np.hypot(msg.linear.x, msg.linear.y) + abs(msg.angular.z))


def start_controller_with_planner(graph, probe, *extra):
    probe.subscribe(Twist, '/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true')
    graph.start('controller', f'world_file:={HALLWAY}', *extra)
    # Tracking: the robot stands at the start with a path ahead, so MPPI asks to move.
    probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/cmd_vel')), 90,
                   'a non-zero /cmd_vel')


def test_rate_holds_while_mppi_runs_and_zero_within_timeout_of_silence(graph, probe, vicon):
    probe.subscribe(DiagnosticArray, '/diagnostics')
    start_controller_with_planner(graph, probe)
    t0 = time.monotonic()
    time.sleep(12.0)   # the measurement window itself, not a wait for a condition
    window = [t for t, _ in probe.messages('/cmd_vel') if t0 <= t <= t0 + 12.0]
    rate = (len(window) - 1) / (window[-1] - window[0])
    # The timer's rate, not MPPI's: anytime K keeps each update inside the 64 ms budget.
    # Measured with two busy processes beside: 12.50 Hz, largest gap 95 ms (10 % is 1.25 Hz).
    assert 12.5 * 0.9 <= rate <= 12.5 * 1.1, rate
    gaps = np.diff(window)
    print(f'/cmd_vel over 12 s: {rate:.2f} Hz, gaps median {1e3 * np.median(gaps):.1f} ms, '
          f'max {1e3 * gaps.max():.1f} ms')
    moving = [m for t, m in probe.messages('/cmd_vel') if t0 <= t <= t0 + 12.0]
    assert np.mean([speed(m) > 0.05 for m in moving]) > 0.9
    # MPPI really ran, anytime: K started at 32 and went where the update times let it,
    # within 16..128 and the 64 ms budget, and the node reported both.
    _, diag = probe.wait_for(lambda: [
        (t, d) for t, d in probe.messages('/diagnostics')
        if d.status and d.status[0].name == 'svg_mppi: controller' and d.status[0].values],
        10, 'controller diagnostics')[-1]
    values = {kv.key: kv.value for kv in diag.status[0].values}
    assert values['update_budget_ms'] == '64.0'
    assert 16 <= int(values['samples_min']) <= int(values['samples_median'])
    assert int(values['samples_median']) <= int(values['samples_max']) <= 128
    assert int(values['samples_min']) <= int(values['samples']) <= int(values['samples_max'])
    print(f'MPPI loop: median {values["loop_ms_median"]} ms, p95 {values["loop_ms_p95"]} ms, '
          f'K {values["samples_median"]} ({values["samples_min"]}-{values["samples_max"]})')

    # Motion capture goes silent: zero Twist within pose_timeout (0.5 s) of the last pose.
    vicon.mode = 'silent'
    silent_at = time.monotonic()
    first_zero = probe.wait_for(lambda: next(
        (t for t, m in probe.messages('/cmd_vel') if t > silent_at and speed(m) == 0.0), None),
        5, 'a zero /cmd_vel after the poses stopped')
    print(f'poses silent: zero /cmd_vel {first_zero - silent_at:.3f} s after the last pose')
    # Safety bound: pose_timeout and 50 ms for delivery. Measured with two busy processes
    # beside: 0.454 s (margin 0.10 s); the check runs on every 80 ms tick, so a late tick,
    # not load, is what could break it.
    assert first_zero - silent_at <= 0.5 + 0.05
    time.sleep(1.0)
    after = [m for t, m in probe.messages('/cmd_vel') if t > first_zero]
    assert after and all(speed(m) == 0.0 for m in after)
    # It keeps publishing at the rate while refusing to drive.
    assert len(after) >= 10
    # Poses return: it drives again.
    vicon.mode = 'live'
    back = time.monotonic()
    probe.wait_for(lambda: any(speed(m) > 0.05 for t, m in probe.messages('/cmd_vel')
                               if t > back), 10, 'non-zero /cmd_vel after the poses returned')


@pytest.mark.parametrize('mode, reason', [('nan', 'pose of dingo is not finite'),
                                          ('odom', "frame 'odom', expected 'map'"),
                                          ('origin', 'pose of dingo is at the origin')])
def test_nan_or_wrong_frame_poses_give_zero_twist_and_no_crash(graph, probe, vicon, mode,
                                                               reason):
    start_controller_with_planner(graph, probe)
    vicon.mode = mode
    bad_at = time.monotonic()
    graph.wait_log('controller', reason, 10)
    time.sleep(0.3)   # whatever was in flight has arrived
    settled = time.monotonic()
    time.sleep(1.0)
    during = [m for t, m in probe.messages('/cmd_vel') if t > settled]
    assert len(during) >= 10 and all(speed(m) == 0.0 for m in during)
    assert graph.processes['controller'].poll() is None   # still running
    vicon.mode = 'live'
    probe.wait_for(lambda: any(speed(m) > 0.05 for t, m in probe.messages('/cmd_vel')
                               if t > bad_at + 1.3), 10, 'driving again')


def test_no_path_means_zero_twist(graph, probe, vicon, tmp_path):
    probe.subscribe(Twist, '/cmd_vel')
    graph.start('controller', f'world_file:={HALLWAY}')
    probe.wait_for(lambda: len(probe.messages('/cmd_vel')) >= 20, 60, '20 commands')
    assert all(speed(m) == 0.0 for _, m in probe.messages('/cmd_vel'))
    graph.wait_log('controller', '/cmd_vel: no path yet', 5)


def test_changing_weights_and_samples_at_run_time_takes_effect(graph, probe, vicon):
    from rcl_interfaces.msg import Parameter, ParameterType, ParameterValue
    from rcl_interfaces.srv import SetParameters
    probe.subscribe(DiagnosticArray, '/diagnostics')
    start_controller_with_planner(graph, probe)
    client = probe.node.create_client(SetParameters, '/controller/set_parameters')
    probe.wait_for(client.service_is_ready, 10, 'the controller parameter service')

    def set_params(**values):
        request = SetParameters.Request()
        for name, value in values.items():
            name = name.replace('__', '.')
            if isinstance(value, bool):
                v = ParameterValue(type=ParameterType.PARAMETER_BOOL, bool_value=value)
            elif isinstance(value, int):
                v = ParameterValue(type=ParameterType.PARAMETER_INTEGER, integer_value=value)
            else:
                v = ParameterValue(type=ParameterType.PARAMETER_DOUBLE, double_value=value)
            request.parameters.append(Parameter(name=name, value=v))
        future = client.call_async(request)
        return probe.wait_for(lambda: future.done() and future.result(), 10, 'set_parameters')

    # Anytime off, K fixed at 32 (the hallway lets anytime MPPI reach 128).
    result = set_params(samples=32, adapt_samples=False, contact_force__weight=2.0)
    assert len(result.results) == 3 and all(r.successful for r in result.results)
    changed = time.monotonic()
    probe.wait_for(lambda: any(
        {kv.key: kv.value for kv in d.status[0].values}.get('samples') == '32'
        for t, d in probe.messages('/diagnostics')
        if t > changed and d.status and d.status[0].name == 'svg_mppi: controller'),
        10, 'diagnostics reporting K = 32')
    # Past the clones built at start: refused, with the reason.
    result = set_params(samples=100000)
    assert not result.results[0].successful
    result = set_params(samples=4096)
    assert not result.results[0].successful and 'max_samples' in result.results[0].reason
    # It kept driving through the change.

    def later():
        msgs = [m for t, m in probe.messages('/cmd_vel') if t > changed + 0.5]
        return msgs if len(msgs) >= 12 else None
    after = probe.wait_for(later, 10, 'a second of commands after the change')
    assert np.mean([speed(m) > 0.05 for m in after]) > 0.8


def test_params_file_configures_every_node(install):
    params = yaml.safe_load(install.share('config', 'svg_mppi.yaml').read_text())
    for node in ('global_planner', 'controller', 'movability_monitor', 'mock_vicon'):
        # /**/: the file applies in any namespace (a plain key does not, under one).
        assert params[f'/**/{node}']['ros__parameters']['world_file'].endswith('.yaml')
    controller = params['/**/controller']['ros__parameters']
    assert controller['samples'] == 32 and controller['control_rate'] == 12.5
    assert controller['command_type'] == 'auto'
    assert params['/**/global_planner']['ros__parameters']['plan_on_start'] is False


def test_topics_can_be_remapped(graph, probe, vicon):
    probe.subscribe(Twist, '/dingo/cmd_vel', 100)
    graph.start('global_planner', f'world_file:={HALLWAY}', 'plan_on_start:=true',
                remaps=('/svg_mppi/path:=/plans/hallway',))
    graph.start('controller', f'world_file:={HALLWAY}',
                remaps=('/cmd_vel:=/dingo/cmd_vel', '/svg_mppi/path:=/plans/hallway'))
    # Only if both remaps hold does the controller get a path and command the base.
    probe.wait_for(lambda: any(speed(m) > 0.05 for _, m in probe.messages('/dingo/cmd_vel')),
                   90, 'a non-zero command on /dingo/cmd_vel')


def test_a_second_ctrl_c_during_shutdown_still_exits_cleanly(graph, probe, vicon):
    """Ctrl-C pressed twice: the clean-up of the first (MPPI workers) is not cut short."""
    import signal
    import subprocess
    start_controller_with_planner(graph, probe)
    proc = graph.processes['controller']
    proc.send_signal(signal.SIGINT)
    time.sleep(0.05)
    proc.send_signal(signal.SIGINT)
    try:
        code = proc.wait(20)
    except subprocess.TimeoutExpired:
        raise AssertionError('controller did not stop in 20 s:\n' + graph.log('controller'))
    log = graph.log('controller')
    assert code == 0 and 'Traceback' not in log, log[-3000:]
