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
"""The node graph measured as the robot would feel it: the gaps between commands."""

from __future__ import annotations

import math
import os
from pathlib import Path
import subprocess
import sys
import tempfile
import threading
import time
from typing import Sequence

import numpy as np
import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor

from svg_mppi_ros.graph.bringup import default_params_file, find_executable, \
    stop_processes
from svg_mppi_ros.nodes import qos, topics
from svg_mppi_ros.nodes.commands import KINDS
from svg_mppi_ros.nodes.common import resolve_world_file
from svg_mppi_ros.text import json_text
from svg_mppi_ros.world import load_world

__all__ = ['command_gaps']


class _Probe:
    """A node on the graph's domain recording cmd_vel arrival times and the robot's poses."""

    def __init__(self, kind: str, robot_topic: str) -> None:
        from geometry_msgs.msg import PoseStamped
        self.context = Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node('svg_mppi_bench', context=self.context)
        self.lock = threading.Lock()
        self.commands: list[tuple[float, float]] = []      # (arrival, |v|)
        self.poses: list[tuple[float, float, float]] = []
        self.controller: dict[str, str] = {}      # the controller's latest loop figures
        self.node.create_subscription(KINDS[kind], '/' + topics.CMD_VEL, self._command, 100)
        from diagnostic_msgs.msg import DiagnosticArray
        self.node.create_subscription(DiagnosticArray, topics.DIAGNOSTICS, self._diagnostics,
                                      10)
        self.node.create_subscription(PoseStamped, robot_topic, self._pose, qos.POSES)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while self.running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.02)

    def _command(self, msg) -> None:
        body = getattr(msg, 'twist', msg)
        with self.lock:
            self.commands.append((time.monotonic(),
                                  math.hypot(body.linear.x, body.linear.y) + abs(body.angular.z)))

    def _diagnostics(self, msg) -> None:
        for status in msg.status:
            if status.name == 'svg_mppi: controller' and status.values:
                with self.lock:
                    self.controller = {kv.key: kv.value for kv in status.values}

    def _pose(self, msg) -> None:
        with self.lock:
            self.poses.append((time.monotonic(), msg.pose.position.x, msg.pose.position.y))

    def moving_since(self, t0: float) -> bool:
        with self.lock:
            return any(t > t0 and v > 0.02 for t, v in self.commands)

    def close(self) -> None:
        self.running = False
        self.thread.join(5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


def _start(name: str, params: Sequence[str], logs: Path, session: bool = True
           ) -> subprocess.Popen:
    cmd = find_executable(name) + ['--ros-args', '--params-file', str(default_params_file())]
    cmd += [a for p in params for a in ('-p', p)]
    env = dict(os.environ, PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0')
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    log = open(logs / f'{name}.log', 'a', encoding='utf-8')
    try:
        return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=env,
                                start_new_session=session)
    finally:
        log.close()


def _summary(values: Sequence[float]) -> dict[str, float]:
    a = np.asarray(values, float)
    return {'median': float(np.median(a)), 'p95': float(np.percentile(a, 95)),
            'p99': float(np.percentile(a, 99)), 'max': float(a.max())}


def command_gaps(world_file: str, command_rate: float, duration: float, command_type: str,
                 logs: Path, busy: int = 0, mass_estimation: bool = False) -> dict:
    """
    Run the simulated graph on ``world_file`` and time cmd_vel as the base receives it.

    Measures from the first non-zero command until the robot is within 0.3 m of the
    goal or ``duration`` seconds have passed, so every gap falls while MPPI is running.
    With ``busy``, that many processes spin a core each for the whole window (CPU
    starvation: on two cores, two of them take as much CPU as the whole graph). With
    ``mass_estimation`` the monitor runs the mass estimator. The controller's own
    loop-time figures (its /diagnostics at the end of the window) come with the result.
    """
    world_path = resolve_world_file(world_file)
    world = load_world(world_path)
    kind = 'twist_stamped' if command_type == 'twist_stamped' else 'twist'
    probe = _Probe(kind, world.robot.topic)
    wf = f'world_file:={world_path}'
    processes = [_start('mock_vicon', [wf], logs),
                 _start('global_planner', [wf, 'plan_on_start:=true'], logs),
                 _start('controller', [wf, f'command_rate:={command_rate}',
                                       f'command_type:={command_type}'], logs),
                 _start('movability_monitor',
                        [wf, f'mass_estimation:={str(mass_estimation).lower()}'], logs)]
    try:
        deadline = time.monotonic() + 120.0
        while not probe.moving_since(0.0):
            if time.monotonic() > deadline:
                raise RuntimeError(f'no command on cmd_vel in 120 s (logs in {logs})')
            time.sleep(0.05)
        hogs = [subprocess.Popen([sys.executable, '-c', 'while True: pass'])
                for _ in range(busy)]
        processes += hogs
        t0 = time.monotonic()
        goal = np.asarray(world.goal, float)
        reached = False
        while time.monotonic() - t0 < duration:
            with probe.lock:
                last = probe.poses[-1] if probe.poses else None
            if last is not None and math.hypot(last[1] - goal[0], last[2] - goal[1]) <= 0.3:
                reached = True
                break
            time.sleep(0.05)
        t1 = time.monotonic()
        alive = {name: proc.poll() is None for name, proc in zip(
            ('mock_vicon', 'global_planner', 'controller', 'movability_monitor'), processes)}
    finally:
        for hog in processes[4:]:
            hog.kill()
            hog.wait(5)
        stop_processes(processes[:4])
        probe.close()
    with probe.lock:
        arrivals = [t for t, _ in probe.commands if t0 <= t <= t1]
        loop = dict(probe.controller)
    gaps = np.diff(arrivals) * 1e3
    return {'world': world.name, 'command_rate_hz': command_rate, 'command_type': command_type,
            'busy_processes': busy, 'mass_estimation': mass_estimation, 'nodes_alive': alive,
            'controller_loop_ms': {k: loop.get(k) for k in ('loop_ms_median', 'loop_ms_p95',
                                                            'loop_ms_max', 'updates')},
            'window_s': round(t1 - t0, 2), 'reached_goal': reached,
            'commands': len(arrivals), 'rate_hz': (len(arrivals) - 1) / (t1 - t0),
            'gap_ms': _summary(gaps),
            'gaps_over_100_ms': int(np.sum(gaps > 100.0)),
            'gaps_over_period_x1.5': int(np.sum(gaps > 1.5e3 / command_rate))}


def run(args) -> int:
    """``svg-mppi bench graph``: the command gaps, JSON on stdout and in ``--out``."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    logs = Path(tempfile.mkdtemp(prefix='svg_mppi_bench_graph_'))
    result: dict = {'domain': os.environ.get('ROS_DOMAIN_ID', '0'), 'logs': str(logs),
                    'python': sys.version.split()[0], 'cpus': os.cpu_count()}
    result['commands'] = [command_gaps(w, rate, args.duration, args.command_type, logs,
                                       args.busy, args.mass_estimation == 'on')
                          for w in args.worlds for rate in args.command_rates]
    for row in result['commands']:
        print(f'{row["world"]}: cmd_vel at {row["command_rate_hz"]:g} Hz -> '
              f'{row["rate_hz"]:.2f} Hz over {row["window_s"]} s, gaps median '
              f'{row["gap_ms"]["median"]:.1f} ms, p99 {row["gap_ms"]["p99"]:.1f} ms, max '
              f'{row["gap_ms"]["max"]:.1f} ms; {row["gaps_over_100_ms"]} over 100 ms; '
              f'MPPI update p95 {row["controller_loop_ms"]["loop_ms_p95"]} ms'
              f'{" (mass estimation on)" if row["mass_estimation"] else ""}'
              f'{"; " + str(args.busy) + " busy processes" if args.busy else ""}; nodes alive: '
              f'{sum(row["nodes_alive"].values())} of 4', file=sys.stderr)
    (out / 'graph.json').write_text(json_text(result, indent=1) + '\n', encoding='utf-8')
    print(json_text(result))
    return 0
