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
Ctrl-C at random moments: each node started and interrupted many times, every exit judged.

A cycle starts the node in a session of its own (as a terminal does), waits a random
time drawn from zero to twice the node's start-up time, and sends SIGINT to its process
group (the node and its physics workers, as Ctrl-C does). What it judges: the exit code,
the time from the signal to the exit, tracebacks and "Exception ignored" lines in the
node's output, shared-memory segments left in /dev/shm, and processes left behind.

Each cycle also says where the signal landed: ``bootstrap`` (before the entry point took
over SIGINT: the interpreter and the console-script wrapper are still starting, and the
signal is Python's own), ``start-up`` (handlers installed, not yet ready: importing,
starting workers, waiting for poses) or ``running`` (after the node's first log line).
"""

from __future__ import annotations

import os
from pathlib import Path
import random
import signal
import subprocess
import sys
import tempfile
import time
from typing import Sequence

from svg_mppi_ros.graph.bringup import default_params_file, find_executable, \
    stop_processes
from svg_mppi_ros.nodes.process import held_start_prefix, NODES
from svg_mppi_ros.share import resolve_world_file
from svg_mppi_ros.text import json_text

__all__ = ['NODES', 'ctrl_c_cycles', 'run']

#: What each node needs beside it to be doing its work when the signal lands.
SUPPORT = {'controller': ('mock_vicon', 'global_planner'), 'global_planner': ('mock_vicon',),
           'movability_monitor': ('mock_vicon',), 'mock_vicon': ()}

#: The log line that says a node is doing its work: the controller's is MPPI driving the
#: robot (its physics workers mid-rollout), the others' their first line once set up.
READY = {'controller': '/cmd_vel: tracking'}

SIGINT_BIT = 1 << (signal.SIGINT - 1)
PROBLEMS = ('Traceback', 'Exception ignored', 'KeyboardInterrupt', 'leaked shared_memory')


def _environment() -> dict[str, str]:
    env = dict(os.environ, PYTHONUNBUFFERED='1', RCUTILS_LOGGING_BUFFERED_STREAM='0')
    env.setdefault('ROS_AUTOMATIC_DISCOVERY_RANGE', 'LOCALHOST')
    return env


#: How a node is started: as the package's launch files start it (through ``env``, its
#: stop signals held until it takes them), or directly, as ``ros2 run`` starts it.
STARTS = ('launch', 'direct')


def _start(name: str, params: Sequence[str], log_path: Path, how: str = 'launch'
           ) -> subprocess.Popen:
    cmd = find_executable(name) + ['--ros-args', '--params-file', str(default_params_file())]
    cmd += [a for p in params for a in ('-p', p)]
    if how == 'launch':
        cmd = [*held_start_prefix(), *cmd]
    with open(log_path, 'w', encoding='utf-8') as log:
        return subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT, env=_environment(),
                                start_new_session=True)


def _catches_sigint(pid: int) -> bool:
    """Whether process ``pid`` has a handler installed for SIGINT (its SigCgt mask)."""
    try:
        for line in Path(f'/proc/{pid}/status').read_text().splitlines():
            if line.startswith('SigCgt:'):
                return bool(int(line.split()[1], 16) & SIGINT_BIT)
    except OSError:
        pass
    return False


def _descendants(pid: int) -> set[int]:
    """Return the processes below ``pid`` (from /proc)."""
    parents: dict[int, int] = {}
    for stat in Path('/proc').glob('[0-9]*/stat'):
        try:
            parents[int(stat.parent.name)] = int(stat.read_text().rsplit(')', 1)[1].split()[1])
        except (OSError, ValueError, IndexError):
            continue
    found, frontier = set(), {pid}
    while frontier:
        frontier = {child for child, parent in parents.items() if parent in frontier}
        found |= frontier
    return found


def _alive(pid: int) -> bool:
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != 'Z'


def _shared_memory() -> set[str]:
    return {p.name for p in Path('/dev/shm').glob('psm_*')}


def _ready(log_path: Path, node: str) -> bool:
    """Whether the node has logged that it is doing its work (``READY``, or any line)."""
    try:
        return READY.get(node, '[INFO]') in log_path.read_text(encoding='utf-8',
                                                               errors='replace')
    except OSError:
        return False


def ctrl_c_cycles(node: str, world_file: str, cycles: int, logs: Path,
                  rng: random.Random, progress=None, how: str = 'launch') -> dict:
    """
    Start ``node`` ``cycles`` times and Ctrl-C it at a random moment; judge each exit.

    The first cycle measures the node's start-up time (launch to the log line that says
    it is working, ``READY``); later ones wait uniformly between 0 and twice the median
    start-up time so far, so about half the signals land during start-up. The nodes the
    node needs (``SUPPORT``) run beside it; for the controller the simulated robot
    restarts every cycle, so MPPI drives once it is ready. ``how``: one of
    :data:`STARTS`.
    """
    world_path = resolve_world_file(world_file)
    wf = f'world_file:={world_path}'
    params = {'global_planner': [wf, 'plan_on_start:=true']}
    support: dict[str, subprocess.Popen] = {}
    ready_times: list[float] = []
    rows = []
    try:
        for name in SUPPORT[node]:
            if name != 'mock_vicon' or node != 'controller':
                support[name] = _start(name, params.get(name, [wf]),
                                       logs / f'{node}_support_{name}.log')
        for k in range(cycles):
            if node == 'controller':
                if 'mock_vicon' in support:
                    stop_processes([support['mock_vicon']])
                support['mock_vicon'] = _start('mock_vicon', [wf],
                                               logs / f'{node}_support_mock_vicon_{k}.log')
            log_path = logs / f'{node}_{k:03d}.log'
            before_shm = _shared_memory()
            if ready_times:
                ready_times.sort()
                delay = rng.uniform(0.0, 2.0 * ready_times[len(ready_times) // 2])
            else:
                delay = None
            start = time.monotonic()
            proc = _start(node, params.get(node, [wf]), log_path, how)
            ready_at = None
            while True:
                now = time.monotonic()
                if ready_at is None and _ready(log_path, node):
                    ready_at = now
                    if k == 0:
                        delay = ready_at - start + 1.0
                if delay is not None and now - start >= delay:
                    break
                if now - start > 120.0 or proc.poll() is not None:
                    raise RuntimeError(f'{node} cycle {k}: not ready in 120 s or ended early '
                                       f'(code {proc.poll()}; {log_path})')
                time.sleep(0.002 if delay is not None and delay - (now - start) < 0.02
                           else 0.01)
            handlers = _catches_sigint(proc.pid)
            below = _descendants(proc.pid)
            ready_now = ready_at is not None or _ready(log_path, node)
            phase = 'running' if ready_now else ('start-up' if handlers else 'bootstrap')
            t0 = time.monotonic()
            os.killpg(proc.pid, signal.SIGINT)
            try:
                code = proc.wait(30)
            except subprocess.TimeoutExpired:
                os.killpg(proc.pid, signal.SIGKILL)
                code = proc.wait(5)
            exit_s = time.monotonic() - t0
            if ready_at is None and _ready(log_path, node):
                ready_at = None           # it logged while stopping: not a start-up time
            elif ready_at is not None:
                ready_times.append(ready_at - start)
            time.sleep(0.3)               # a resource tracker's last clean-up
            left_alive = sorted(pid for pid in below if _alive(pid))
            text = log_path.read_text(encoding='utf-8', errors='replace')
            row = {'node': node, 'cycle': k, 'delay_s': round(t0 - start, 3), 'phase': phase,
                   'code': code, 'exit_s': round(exit_s, 3),
                   'processes_at_signal': len(below),
                   'shm_left': len(_shared_memory() - before_shm),
                   'processes_left': len(left_alive)}
            row |= {p.lower().replace(' ', '_'): text.count(p) for p in PROBLEMS}
            rows.append(row)
            if progress is not None:
                progress(row)
            for pid in left_alive:             # never leave one running for the next cycle
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
    finally:
        stop_processes(list(support.values()))
    return summarise(node, rows, ready_times)


def _clean(row: dict) -> bool:
    return (row['code'] == 0 and row['shm_left'] == 0 and row['processes_left'] == 0
            and not any(row[p.lower().replace(' ', '_')] for p in PROBLEMS))


def summarise(node: str, rows: list[dict], ready_times: Sequence[float] = ()) -> dict:
    """Per-node totals, exit-time quantiles and the phase counts of ``rows``."""
    times = sorted(r['exit_s'] for r in rows)

    def quantile(q: float) -> float:
        return times[min(len(times) - 1, int(q * len(times)))] if times else float('nan')

    phases = {p: sum(r['phase'] == p for r in rows)
              for p in ('bootstrap', 'start-up', 'running')}
    return {'node': node, 'cycles': len(rows), 'phases': phases,
            'clean': sum(_clean(r) for r in rows),
            'nonzero_codes': sum(r['code'] != 0 for r in rows),
            'tracebacks': sum(r['traceback'] for r in rows),
            'exceptions_ignored': sum(r['exception_ignored'] for r in rows),
            'shm_left': sum(r['shm_left'] for r in rows),
            'processes_left': sum(r['processes_left'] for r in rows),
            'exit_s': {'median': quantile(0.5), 'p95': quantile(0.95),
                       'max': times[-1] if times else float('nan')},
            'start_up_s_median': (sorted(ready_times)[len(ready_times) // 2]
                                  if ready_times else None),
            'not_clean': [r for r in rows if not _clean(r)], 'rows': rows}


def run(args) -> int:
    """``svg-mppi bench shutdown``: JSON in ``--out``/shutdown.json, a line per cycle."""
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    logs = Path(tempfile.mkdtemp(prefix='svg_mppi_bench_shutdown_'))
    rng = random.Random(args.seed)
    # The nodes get SIGINT at its default, as from a terminal or a launch: not the
    # ignored SIGINT of a shell's background job, which this process may have inherited
    # and would pass on (a node ignores it until its handlers are in).
    if signal.getsignal(signal.SIGINT) == signal.SIG_IGN:
        signal.signal(signal.SIGINT, signal.default_int_handler)
    hogs = [subprocess.Popen(['yes'], stdout=subprocess.DEVNULL) for _ in range(args.busy)]
    result: dict = {'domain': os.environ.get('ROS_DOMAIN_ID', '0'), 'logs': str(logs),
                    'python': sys.version.split()[0], 'cpus': os.cpu_count(),
                    'seed': args.seed, 'busy_processes': args.busy, 'world': args.world,
                    'start': args.start, 'prefix': list(held_start_prefix())
                    if args.start == 'launch' else [],
                    'executables': {n: find_executable(n) for n in args.nodes}, 'nodes': []}

    def progress(row: dict) -> None:
        print(f'{row["node"]} {row["cycle"] + 1}/{args.cycles}: SIGINT after '
              f'{row["delay_s"]:.2f} s ({row["phase"]}) -> code {row["code"]} in '
              f'{row["exit_s"]:.2f} s' + ('' if _clean(row) else '  NOT CLEAN'),
              file=sys.stderr, flush=True)

    try:
        for node in args.nodes:
            result['nodes'].append(ctrl_c_cycles(node, args.world, args.cycles, logs, rng,
                                                 progress, args.start))
            (out / 'shutdown.json').write_text(json_text(result, indent=1) + '\n',
                                               encoding='utf-8')
    finally:
        for hog in hogs:
            hog.kill()
            hog.wait(5)
    for s in result['nodes']:
        print(f'{s["node"]}: {s["clean"]}/{s["cycles"]} clean ({s["phases"]["bootstrap"]} in '
              f'bootstrap, {s["phases"]["start-up"]} in start-up, {s["phases"]["running"]} '
              f'running); {s["nonzero_codes"]} non-zero codes, {s["tracebacks"]} tracebacks, '
              f'{s["exceptions_ignored"]} "Exception ignored", {s["shm_left"]} segments and '
              f'{s["processes_left"]} processes left; exit median {s["exit_s"]["median"]:.2f}'
              f' s, p95 {s["exit_s"]["p95"]:.2f} s, max {s["exit_s"]["max"]:.2f} s',
              file=sys.stderr)
    print(json_text([{k: v for k, v in s.items() if k != 'rows'} for s in result['nodes']],
                    indent=1))
    return 0 if all(s['clean'] == s['cycles'] for s in result['nodes']) else 1
