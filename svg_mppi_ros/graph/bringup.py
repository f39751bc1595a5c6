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
"""Start the node executables as ``ros2 launch`` would, for machines without it."""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import threading
import time
from typing import Sequence

from svg_mppi_ros.nodes.common import package_share, resolve_world_file
from svg_mppi_ros.nodes.process import held_popen
from svg_mppi_ros.text import json_text
from svg_mppi_ros.world import GOAL_TOLERANCE

__all__ = ['Bringup', 'BringupResult', 'find_executable', 'ROBOT_NODES', 'SIM_NODES',
           'stop_processes']

ROBOT_NODES = ('global_planner', 'controller', 'movability_monitor')
SIM_NODES = ('mock_vicon',) + ROBOT_NODES


def find_executable(name: str) -> list[str]:
    """
    Return the command that starts node ``name``, looked up as ``ros2 run`` does.

    Under every prefix of ``AMENT_PREFIX_PATH`` and a colcon ``install/`` in the current
    folder (``lib/svg_mppi_ros/NAME``), then on ``PATH`` (a pip install), then the module.
    """
    prefixes = [Path(p) for p in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep) if p]
    prefixes.append(Path.cwd() / 'install' / 'svg_mppi_ros')
    for prefix in prefixes:
        candidate = prefix / 'lib' / 'svg_mppi_ros' / name
        if candidate.is_file() and os.access(candidate, os.X_OK):
            return [str(candidate)]
    here = Path(sys.executable).parent / name
    if here.is_file():
        return [str(here)]
    found = shutil.which(name)
    if found:
        return [found]
    return [sys.executable, '-m', f'svg_mppi_ros.nodes.{name}']


def stop_processes(processes: Sequence[subprocess.Popen]) -> None:
    """Ctrl-C each process group still running, then wait; SIGKILL one that outlasts 10 s."""
    for proc in processes:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGINT)
    for proc in processes:
        try:
            proc.wait(10)
        except subprocess.TimeoutExpired:
            os.killpg(proc.pid, signal.SIGKILL)
            proc.wait(5)


def default_params_file() -> Path:
    """Return the package's ``config/svg_mppi.yaml``."""
    for root in package_share():
        candidate = root / 'config' / 'svg_mppi.yaml'
        if candidate.exists():
            return candidate
    raise FileNotFoundError('config/svg_mppi.yaml not found in the package')


@dataclass
class BringupResult:
    """How a bring-up ended."""

    reached: bool = False
    elapsed_s: float = math.nan
    reason: str = ''
    exit_codes: dict[str, int | None] = field(default_factory=dict)


class Bringup:
    """
    The nodes as subprocesses with one params file; stopped together on Ctrl-C.

    Each process's output is echoed line by line with its name in front. Optionally a
    recorder (``svg-mppi bag record``) runs beside them.
    """

    def __init__(self, nodes: Sequence[str], params_file: Path, world_file: Path | None,
                 extra: Sequence[str] = (), record: Path | None = None,
                 quiet: bool = False) -> None:
        self.nodes = tuple(nodes)
        self.params_file = params_file
        self.world_file = world_file
        self.extra = tuple(extra)
        self.record = record
        self.quiet = quiet
        self.processes: dict[str, subprocess.Popen] = {}
        self.threads: list[threading.Thread] = []
        self.ready = threading.Event()

    def command(self, name: str) -> list[str]:
        """Return the full command line of node ``name``."""
        cmd = find_executable(name) + ['--ros-args', '--params-file', str(self.params_file)]
        if self.world_file is not None:
            cmd += ['-p', f'world_file:={self.world_file}']
        for item in self.extra:
            node, sep, assignment = item.partition(':')
            if sep and node in SIM_NODES:
                if node == name:
                    cmd += ['-p', assignment]
            else:
                cmd += ['-p', item]
        return cmd

    def start(self) -> None:
        """Start the recorder first (so it sees the first messages), then every node."""
        env = dict(os.environ, PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0')
        env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
        env.setdefault('OPENBLAS_NUM_THREADS', '1')
        if self.record is not None:
            cmd = [sys.executable, '-m', 'svg_mppi_ros.cli', 'bag', 'record', str(self.record)]
            if self.world_file is not None:
                cmd += ['--world', str(self.world_file)]
            self._launch('bag', cmd, env)
            # The recorder subscribes the world's topics before it says so: wait for that,
            # and the run's first poses are in the bag.
            if not self.ready.wait(30.0):
                print('bringup: the recorder did not start in 30 s; going on without waiting',
                      file=sys.stderr)
        for name in self.nodes:
            self._launch(name, self.command(name), env)

    def _launch(self, name: str, cmd: list[str], env: dict[str, str]) -> None:
        # Each node in a process group of its own: the node and the physics workers it
        # spawns are stopped together, and a terminal's Ctrl-C reaches them only through
        # this process (which stops them in order). A node starts with its stop signals
        # held, so a stop asked for while it is still starting is a request too.
        start = subprocess.Popen if name == 'bag' else held_popen
        proc = start(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                     env=env, text=True, bufsize=1, start_new_session=True)
        self.processes[name] = proc
        thread = threading.Thread(target=self._echo, args=(name, proc), daemon=True)
        thread.start()
        self.threads.append(thread)

    def _echo(self, name: str, proc: subprocess.Popen) -> None:
        for line in proc.stdout:
            if name == 'bag' and 'bag: recording into' in line:
                self.ready.set()
            if not self.quiet and 'pybullet build time' not in line:
                print(f'[{name}] {line}', end='', file=sys.stderr, flush=True)

    def failed(self) -> str | None:
        """Return which process died (and how), or ``None`` while all run."""
        for name, proc in self.processes.items():
            code = proc.poll()
            if code is not None:
                return f'{name} exited with code {code}'
        return None

    def stop(self, timeout: float = 10.0) -> dict[str, int | None]:
        """Send SIGINT to the nodes, then to the recorder; kill what outlives ``timeout``."""
        nodes = [p for n, p in self.processes.items() if n != 'bag']
        order = [nodes, [p for n, p in self.processes.items() if n == 'bag']]
        for group in order:
            for proc in group:
                if proc.poll() is None:
                    proc.send_signal(signal.SIGINT)
            deadline = time.monotonic() + timeout
            for proc in group:
                try:
                    proc.wait(max(0.1, deadline - time.monotonic()))
                except subprocess.TimeoutExpired:
                    print(f'bringup: pid {proc.pid} did not stop in {timeout:g} s; killing it',
                          file=sys.stderr)
                    proc.kill()
                    proc.wait(5)
            for proc in group:
                # Whatever the node left behind in its group (physics workers) goes too.
                try:
                    os.killpg(proc.pid, signal.SIGKILL)
                except (ProcessLookupError, PermissionError):
                    pass
        for thread in self.threads:
            thread.join(0.5)
        return {n: p.returncode for n, p in self.processes.items()}


def watch_goal(world, timeout: float, tolerance: float, stop_flag: threading.Event,
               bringup: Bringup) -> BringupResult:
    """Follow the robot's pose topic until it is within ``tolerance`` of the goal."""
    import rclpy
    from geometry_msgs.msg import PoseStamped
    from rclpy.signals import SignalHandlerOptions
    from svg_mppi_ros.nodes import qos
    # The caller's SIGINT handler stays in charge (it stops the nodes in order).
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    node = rclpy.create_node('svg_mppi_bringup_watch')
    latest: list[PoseStamped] = []
    node.create_subscription(PoseStamped, world.robot.topic, latest.append, qos.POSES)
    start = time.monotonic()
    result = BringupResult(reason='interrupted')
    last_report = start
    try:
        while not stop_flag.is_set():
            rclpy.spin_once(node, timeout_sec=0.1)
            now = time.monotonic()
            problem = bringup.failed()
            if problem:
                result = BringupResult(False, now - start, problem)
                break
            if latest:
                p = latest[-1].pose.position
                distance = math.hypot(p.x - world.goal[0], p.y - world.goal[1])
                del latest[:-1]
                if now - last_report >= 10.0:
                    last_report = now
                    print(f'bringup: {now - start:.0f} s, {distance:.2f} m to the goal',
                          file=sys.stderr)
                if distance <= tolerance:
                    result = BringupResult(True, now - start, 'goal reached')
                    break
            if now - start > timeout:
                result = BringupResult(False, now - start, f'goal not reached in {timeout:g} s')
                break
    except KeyboardInterrupt:
        result = BringupResult(False, time.monotonic() - start, 'interrupted')
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return result


def run_bringup(sim: bool, world_file: str | None, params_file: str | None,
                extra: Sequence[str], record: str | None, until_goal: bool, timeout: float,
                png: str | None, quiet: bool = False) -> int:
    """``svg-mppi bringup``: start, wait (for Ctrl-C or the goal), stop, report."""
    from svg_mppi_ros.world import load_world, WorldFileError
    params = Path(params_file) if params_file else default_params_file()
    world_path = resolve_world_file(world_file) if world_file else None
    if world_path is None:
        import yaml
        doc = yaml.safe_load(params.read_text(encoding='utf-8'))
        section = doc.get('/**/global_planner', doc.get('global_planner', {}))
        world_path = resolve_world_file(section['ros__parameters']['world_file'])
    try:
        world = load_world(world_path)
    except WorldFileError as error:
        print(f'error: {error}', file=sys.stderr)
        return 2
    bag = Path(record) if record else None
    if bag is not None and bag.exists():
        print(f'error: {bag} exists already; the recorder never overwrites a bag',
              file=sys.stderr)
        return 2
    if sim:
        # In simulation the goal is the world file's; on the robot it comes from goal_pose.
        extra = ('global_planner:plan_on_start:=true', *extra)
    bringup = Bringup(SIM_NODES if sim else ROBOT_NODES, params, world_path, extra, bag, quiet)
    print(f'bringup: {", ".join(bringup.nodes)} on world {world.name} '
          f'(ROS_DOMAIN_ID={os.environ.get("ROS_DOMAIN_ID", "0")}, params {params})',
          file=sys.stderr)
    stop_flag = threading.Event()
    # Ctrl-C and SIGTERM both mean: stop everything in order. Set explicitly: a process
    # started in the background by a shell inherits SIGINT ignored, and would never stop.
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    for s in previous:
        signal.signal(s, lambda *_: stop_flag.set())
    bringup.start()
    try:
        if until_goal:
            result = watch_goal(world, timeout, GOAL_TOLERANCE, stop_flag, bringup)
        else:
            result = BringupResult(reason='interrupted')
            start = time.monotonic()
            try:
                while not stop_flag.is_set():
                    problem = bringup.failed()
                    if problem:
                        result = BringupResult(False, time.monotonic() - start, problem)
                        break
                    time.sleep(0.2)
            except KeyboardInterrupt:
                pass
            if result.reason == 'interrupted':
                result.elapsed_s = time.monotonic() - start
    finally:
        result.exit_codes = bringup.stop()
        for s, handler in previous.items():
            signal.signal(s, handler)
    summary = {'world': world.name, 'reached': result.reached, 'elapsed_s': result.elapsed_s,
               'reason': result.reason, 'exit_codes': result.exit_codes,
               'pids': {n: p.pid for n, p in bringup.processes.items()},
               'bag': str(bag) if bag else None}
    if png and bag is not None and (bag / 'metadata.yaml').exists():
        from svg_mppi_ros.bench.figures import save_run_figure
        from svg_mppi_ros.bench.bags import run_from_bag
        from svg_mppi_ros.planning import PlannerSettings
        run = run_from_bag(bag, world)
        save_run_figure(png, world, run, PlannerSettings())
        summary['png'] = png
        summary['pushes_m'] = run.pushes
        print(f'wrote {png}', file=sys.stderr)
    print(json_text(summary))
    if until_goal:
        return 0 if result.reached else 1
    return 0 if result.reason in ('interrupted', '') else 1
