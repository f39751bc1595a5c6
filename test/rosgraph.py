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
"""The ROS graph under test: colcon-installed executables, a probe node, clean teardown."""

# conftest.py imports the fixtures, so every test folder has them.

from __future__ import annotations

import itertools
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import threading
import time
from typing import Callable

from geometry_msgs.msg import PoseStamped
import pytest

REPO = Path(__file__).resolve().parents[1]

# Test-unique domains: this pytest process's base plus a counter per test (60 in turn).
# SVG_MPPI_TEST_DOMAIN_BASE sets the base, for two suites on one machine (e.g. 160: the
# default bases stay within 30-153, and a domain id is at most 232).
_DOMAINS = itertools.count()
_BASE_DOMAIN = int(os.environ.get('SVG_MPPI_TEST_DOMAIN_BASE', 30 + (os.getpid() % 10) * 7))


def next_domain() -> int:
    """Return a ROS_DOMAIN_ID no other test of this session uses."""
    return _BASE_DOMAIN + next(_DOMAINS) % 60


class Install:
    """A colcon install of the package: where ``ros2 run`` finds its executables."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.prefix = root / 'svg_mppi_ros'
        version = f'python{sys.version_info.major}.{sys.version_info.minor}'
        self.site = self.prefix / 'lib' / version / 'site-packages'

    def executable(self, name: str) -> Path:
        """Return the path ``ros2 run svg_mppi_ros NAME`` would start."""
        return self.prefix / 'lib' / 'svg_mppi_ros' / name

    def share(self, *parts: str) -> Path:
        """Return a path under the package's share folder."""
        return self.prefix.joinpath('share', 'svg_mppi_ros', *parts)


@pytest.fixture(scope='session')
def install(tmp_path_factory) -> Install:
    """Build the package once with colcon, as on the robot."""
    base = tmp_path_factory.mktemp('colcon')
    # This interpreter's colcon: PATH may lead to another Python's (the 3.12 run).
    colcon = str(Path(sys.executable).parent / 'colcon')
    if not os.path.exists(colcon):
        colcon = shutil.which('colcon') or colcon
    result = subprocess.run(
        [colcon, '--log-base', str(base / 'log'), 'build', '--base-paths', str(REPO),
         '--build-base', str(base / 'build'), '--install-base', str(base / 'install')],
        cwd=base, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    return Install(base / 'install')


class Graph:
    """
    Processes of one test's ROS graph, all on one private domain and on loopback.

    Each process's output goes to a log file; :meth:`stop` sends SIGINT (what Ctrl-C and
    ``ros2 launch`` send), then kills what is left.
    """

    def __init__(self, install: Install, logs: Path) -> None:
        self.install = install
        self.logs = logs
        self.domain = next_domain()
        self.env = dict(os.environ, ROS_DOMAIN_ID=str(self.domain),
                        ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST', OPENBLAS_NUM_THREADS='1',
                        PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0',
                        PYTHONPATH=os.pathsep.join(
                            [str(install.site)] + os.environ.get('PYTHONPATH', '').split(
                                os.pathsep)).rstrip(os.pathsep))
        self.processes: dict[str, subprocess.Popen] = {}

    def start(self, name: str, *params: str, executable: str | None = None,
              args: tuple[str, ...] = (), remaps: tuple[str, ...] = (),
              session: bool = False, held: bool = False) -> subprocess.Popen:
        """
        Start an installed executable with ``-p name:=value`` parameters and remaps.

        :param session: in a process group of its own, as a terminal runs it (a Ctrl-C
            there reaches the node and every process it started).
        :param held: as ``svg-mppi bringup`` starts it, its stop signals held from the fork
            until its handlers take them (``held_popen``); else as ``ros2 run`` does.
        """
        exe = self.install.executable(executable or name)
        cmd = [str(exe), *args]
        if (executable or name) == 'controller' and not any(
                p.startswith('seed:=') for p in params):
            from conftest import TEST_SEED
            params = (*params, f'seed:={TEST_SEED}')
        if params or remaps:
            cmd += ['--ros-args'] + [a for p in params for a in ('-p', p)]
            cmd += [a for r in remaps for a in ('-r', r)]
        log = open(self.logs / f'{name}.log', 'w', encoding='utf-8')
        if held:
            from svg_mppi_ros.nodes.process import held_popen
            start = held_popen
        else:
            start = subprocess.Popen
        proc = start(cmd, stdout=log, stderr=subprocess.STDOUT, env=self.env,
                     cwd=self.logs, start_new_session=session)
        log.close()
        self.processes[name] = proc
        return proc

    def log(self, name: str) -> str:
        """Return what the process ``name`` has printed so far."""
        return (self.logs / f'{name}.log').read_text(encoding='utf-8', errors='replace')

    def wait_log(self, name: str, text: str, timeout: float) -> str:
        """Wait until ``text`` appears in the log of ``name``; return the log."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            log = self.log(name)
            if text in log:
                return log
            if self.processes[name].poll() is not None:
                break
            time.sleep(0.1)
        log = self.log(name)
        assert text in log, f'{name} never logged {text!r} in {timeout} s:\n{log[-3000:]}'
        return log

    def stop(self) -> None:
        """Interrupt every process (a group leader with its group), then kill what is left."""
        for proc in self.processes.values():
            if proc.poll() is None:
                _signal(proc, signal.SIGINT)
        deadline = time.monotonic() + 10.0
        for proc in self.processes.values():
            try:
                proc.wait(max(0.1, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                _signal(proc, signal.SIGKILL)
                proc.wait(5)
        for proc in self.processes.values():
            _signal(proc, signal.SIGKILL)     # what a launch left in its group


def _signal(proc: subprocess.Popen, sig: int) -> None:
    """Send ``sig`` to ``proc``, or to its whole group if it leads one (a launch)."""
    try:
        if os.getpgid(proc.pid) == proc.pid:
            os.killpg(proc.pid, sig)
        elif proc.poll() is None:
            proc.send_signal(sig)
    except (ProcessLookupError, PermissionError):
        pass


@pytest.fixture
def graph(install, tmp_path):
    """Give each test a fresh graph, stopped afterwards whatever happens."""
    g = Graph(install, tmp_path)
    try:
        yield g
    finally:
        g.stop()


class Probe:
    """
    The test's own node on the graph's domain, spun in a background thread.

    Records every message of the topics it subscribes to with its arrival time.
    """

    def __init__(self, domain: int) -> None:
        import rclpy
        from rclpy.context import Context
        from rclpy.executors import SingleThreadedExecutor
        self.context = Context()
        rclpy.init(context=self.context, domain_id=domain)
        self.node = rclpy.create_node('probe', context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.lock = threading.Lock()
        self.received: dict[str, list[tuple[float, object]]] = {}
        self.running = True
        self.thread = threading.Thread(target=self._spin, daemon=True)
        self.thread.start()

    def _spin(self) -> None:
        while self.running and self.context.ok():
            self.executor.spin_once(timeout_sec=0.02)

    def subscribe(self, msg_type, topic: str, qos=10) -> None:
        """Record every message on ``topic``."""
        self.received[topic] = []

        def store(msg, topic=topic):
            with self.lock:
                self.received[topic].append((time.monotonic(), msg))
        self.node.create_subscription(msg_type, topic, store, qos)

    def messages(self, topic: str) -> list[tuple[float, object]]:
        """Return (arrival time, message) of everything received on ``topic``."""
        with self.lock:
            return list(self.received[topic])

    def wait_for(self, condition: Callable[[], object], timeout: float, what: str):
        """Wait until ``condition()`` is truthy; return its value or fail naming ``what``."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            value = condition()
            if value:
                return value
            time.sleep(0.02)
        raise AssertionError(f'timed out after {timeout} s waiting for {what}')

    def close(self) -> None:
        """Stop spinning and leave the graph."""
        import rclpy
        self.running = False
        self.thread.join(5)
        self.executor.shutdown()
        self.node.destroy_node()
        rclpy.try_shutdown(context=self.context)


@pytest.fixture
def probe(graph):
    """Give the test a probe node on its graph's domain."""
    p = Probe(graph.domain)
    try:
        yield p
    finally:
        p.close()


class FakeVicon:
    """
    The test as motion capture: every tracked body of a world at 100 Hz, stamped now.

    ``mode``: ``live``; ``silent`` (nothing); ``nan``, ``odom`` (the robot's pose NaN, or in
    frame odom); ``origin`` (the robot at (0, 0, 0) with a zero quaternion, as a bridge
    sends an occluded body); ``far`` (the robot at 1e12 m); ``unnormalised`` (the robot's
    quaternion of norm 2); ``future`` (one robot pose stamped an hour ahead, then
    nothing). ``lag`` [s] stamps every pose that much in the past (a motion-capture
    clock behind this one). ``hidden``: topics whose poses are withheld (occluded).
    """

    def __init__(self, probe, world_path):
        from svg_mppi_ros.nodes import qos
        from svg_mppi_ros.nodes.conversions import pose_message
        from svg_mppi_ros.world import load_world
        self.pose_message = pose_message
        world = load_world(world_path)
        self.node = probe.node
        self.bodies = [(world.robot.topic, [*world.robot.start.xy, world.robot.start.yaw])]
        # What a real Vicon tracks: the robot and the movable boxes, not the walls.
        self.bodies += [(o.topic, [o.pose.x, o.pose.y, o.pose.yaw]) for o in world.obstacles
                        if not o.static]
        self.pubs = [self.node.create_publisher(PoseStamped, t, qos.POSES_PUBLISHER)
                     for t, _ in self.bodies]
        self.mode = 'live'
        self.lag = 0.0
        self.hidden: set[str] = set()
        self.running = True
        self.thread = threading.Thread(target=self._run, daemon=True)
        self.thread.start()

    def _run(self):
        from rclpy.duration import Duration
        while self.running:
            mode = self.mode
            if mode not in ('silent', 'quiet'):
                now = self.node.get_clock().now()
                stamp = (now - Duration(seconds=self.lag)).to_msg()
                if mode == 'future':
                    stamp = (now + Duration(seconds=3600.0)).to_msg()
                for k, (pub, (topic, pose)) in enumerate(zip(self.pubs, self.bodies)):
                    if topic in self.hidden:
                        continue
                    pose = list(pose)
                    frame = 'map'
                    if k == 0 and mode == 'nan':
                        pose[0] = float('nan')
                    if k == 0 and mode == 'odom':
                        frame = 'odom'
                    msg = self.pose_message(pose, frame, stamp)
                    if k == 0 and mode == 'origin':
                        msg.pose.position.x = msg.pose.position.y = 0.0
                        msg.pose.orientation.z = msg.pose.orientation.w = 0.0
                    if k == 0 and mode == 'far':
                        msg.pose.position.x = 1e12
                    if k == 0 and mode == 'unnormalised':
                        o = msg.pose.orientation
                        o.x, o.y, o.z, o.w = 2 * o.x, 2 * o.y, 2 * o.z, 2 * o.w
                    pub.publish(msg)
                if mode == 'future':
                    self.mode = 'quiet'
            time.sleep(0.01)

    def close(self):
        self.running = False
        self.thread.join(2)


@pytest.fixture
def vicon(probe):
    """Give the test motion capture of the hallway world."""
    v = FakeVicon(probe, REPO / 'config' / 'worlds' / 'hallway.yaml')
    try:
        yield v
    finally:
        v.close()
