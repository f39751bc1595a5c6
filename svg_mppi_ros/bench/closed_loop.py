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
"""Table I: every method on every world in closed loop, in parallel and resumable."""

from __future__ import annotations

import csv
from dataclasses import asdict, dataclass, replace
import json
import multiprocessing as mp
import os
from pathlib import Path
import sys
import threading
import time
from typing import Iterable, Sequence

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.bench.results import CSV_FIELDS, read_results
from svg_mppi_ros.bench.tables import summarise
from svg_mppi_ros.simulation.runs import preset, RunSettings, with_tau
from svg_mppi_ros.text import finite_json, json_text

__all__ = ['FolderLock', 'Job', 'benchmark_closed_loop', 'jobs_for', 'settings_for']

# A worker's row also carries how long its run took (for the time left), not stored.
WALL = '_wall_s'


@dataclass(frozen=True, slots=True)
class Job:
    """One run: a world (random seed or file) and a method."""

    world: str
    method: str
    seed: int | None = None
    path: str | None = None


def _load(job: Job):
    from svg_mppi_ros.simulation.scenario import random_room
    from svg_mppi_ros.world import load_world
    return random_room(job.seed) if job.path is None else load_world(job.path)


def _watch_parent(parent: int) -> None:
    """
    Pool initializer: end this worker as soon as the benchmark is gone.

    A pool's workers outlive a SIGKILLed parent (each finishes its run, minutes of two
    cores). A daemon thread looks every half second and ends the worker when its parent
    has changed.
    """
    def watch() -> None:
        while True:
            time.sleep(0.5)
            if os.getppid() != parent:
                os._exit(1)
    threading.Thread(target=watch, name='watch-parent', daemon=True).start()


def _run(args: tuple[Job, RunSettings]) -> dict[str, object]:
    """Worker: one closed-loop run, as a CSV row."""
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    from svg_mppi_ros.simulation.runner import run_closed_loop
    job, settings = args
    start = time.monotonic()
    result = run_closed_loop(_load(job), replace(settings, method=job.method))
    row = result.summary()
    return {'world': job.world, 'method': job.method, 'path_found': row['path_found'],
            'planner_time_s': row['planner_time_s'], 'reached': row['reached'],
            'exec_time_s': row['exec_time_s'],
            'cumulative_force_kN': row['cumulative_force_kN'], 'replans': row['replans'],
            'reason': row['reason'], 'pushes': json.dumps(row['pushes']),
            'force_all_kN': row['force_all_kN'], 'force_paper_kN': row['force_paper_kN'],
            'box_displacement_m': row['box_displacement_m'],
            'recognised_s': json.dumps(row['recognised_s']),
            'beliefs': json.dumps(row['beliefs']),
            'update_ms_p95': row['update_ms_p95'],
            'estimation_ms_p95': row['estimation_ms_p95'],
            WALL: time.monotonic() - start}


class FolderLock:
    """
    An exclusive lock on a results folder, so two benchmarks never interleave in it.

    ``flock`` on ``<folder>/.lock``: the kernel releases it when the holder dies, even by
    SIGKILL, so a killed benchmark never leaves a stale lock behind.
    """

    def __init__(self, folder: Path) -> None:
        self.path = Path(folder) / '.lock'
        self.stream = None

    def __enter__(self) -> FolderLock:
        import fcntl
        self.stream = open(self.path, 'a+', encoding='utf-8')
        try:
            fcntl.flock(self.stream, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self.stream.seek(0)
            holder = self.stream.read().strip() or 'another process'
            self.stream.close()
            raise RuntimeError(f'{self.path.parent}: another benchmark ({holder}) is writing '
                               'to this folder; wait for it, or use another --out') from None
        self.stream.seek(0)
        self.stream.truncate()
        self.stream.write(f'pid {os.getpid()}\n')
        self.stream.flush()
        return self

    def __exit__(self, *exc) -> None:
        self.stream.close()


def benchmark_closed_loop(jobs: Sequence[Job], settings: RunSettings, out_dir: str | Path,
                          workers: int = 2, show_progress: bool = True) -> dict[str, object]:
    """
    Run every job not yet in ``out_dir/results.csv``; then summarise all of them.

    Rows are appended and flushed as runs finish, so a killed benchmark loses at most the
    runs in flight and continues where it stopped when started again; a damaged or
    repeated record is reported and dropped (:func:`read_results`). The folder is locked
    while it runs (:class:`FolderLock`); the workers end when the benchmark does, however
    it ends.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    with FolderLock(out):
        return _benchmark(jobs, settings, out, workers, show_progress)


def _benchmark(jobs: Sequence[Job], settings: RunSettings, out: Path, workers: int,
               show_progress: bool) -> dict[str, object]:
    _check_settings(out / 'settings.json', settings)
    results_path = out / 'results.csv'
    problems: list[str] = []
    done = read_results(results_path, problems)
    for problem in problems:
        print(f'{results_path}: {problem}', file=sys.stderr)
    # Rewrite the file without any partial row before appending to it (to a new name,
    # then renamed: a kill now loses nothing).
    tmp = results_path.with_name(results_path.name + '.tmp')
    with open(tmp, 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for row in done:
            writer.writerow(row)
        stream.flush()
        os.fsync(stream.fileno())
    tmp.replace(results_path)
    finished = {(r['world'], r['method']) for r in done}
    todo = [j for j in jobs if (j.world, j.method) not in finished]
    if show_progress and done:
        print(f'{results_path}: {len(done)} finished runs found, {len(todo)} of '
              f'{len(jobs)} to run', file=sys.stderr)
    progress = Progress(len(todo), 'closed loop', workers=min(workers, len(todo))) \
        if show_progress and todo else None
    try:
        with open(results_path, 'a', newline='', encoding='utf-8') as stream:
            writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
            for row in _execute(todo, settings, workers):
                wall = row.pop(WALL, None)
                writer.writerow(row)
                stream.flush()
                done.append(row)
                if progress:
                    progress.advance(f'{row["world"]} {row["method"]}: '
                                     f'{"reached" if row["reached"] else row["reason"]}',
                                     duration=wall)
    finally:
        if progress:
            progress.close()
    methods = list(dict.fromkeys(j.method for j in jobs))
    wanted = {(j.world, j.method) for j in jobs}
    summary = summarise([r for r in done if (r['world'], r['method']) in wanted], methods,
                        settings.protocol)
    (out / 'summary.json').write_text(json_text(summary, indent=2) + '\n',
                                      encoding='utf-8')
    return summary


# RunSettings fields added after results were stored, with the value all those had.
_ADDED_FIELDS = {'mass_estimation': False, 'belief_noise': 0.0, 'immovable_fraction': 0.0,
                 'believe_truth': False, 'explore_probability': 0.0, 'reality': 'twin',
                 'world_engine': ''}
# Fields removed since, with where they are now: the threshold is the planner's alone.
_REMOVED_FIELDS = {('monitor', 'mass_threshold'): 'planner.mass_threshold',
                   ('estimation', 'mass_threshold'): 'planner.mass_threshold'}
# Fields added inside a part since, with the value all stored results had.
_ADDED_NESTED = {('sim', 'platform'): None, ('sim', 'engine'): 'pybullet'}
# Fields that change nothing without the mass estimator.
_ESTIMATOR_ONLY = ('estimation', 'vicon_noise', 'replan_hysteresis', 'explore_probability')


def _comparable(record: dict[str, object]) -> dict[str, object]:
    """Return settings as compared on resuming: fields added since filled, idle dropped."""
    out = {**_ADDED_FIELDS, **record}
    for (part, name), value in _ADDED_NESTED.items():
        if isinstance(out.get(part), dict):
            out[part] = {name: value, **out[part]}
    for (part, name) in _REMOVED_FIELDS:
        if isinstance(out.get(part), dict) and name in out[part]:
            out[part] = {k: v for k, v in out[part].items() if k != name}
    if not out['mass_estimation']:
        for key in _ESTIMATOR_ONLY:
            out.pop(key, None)
    return out


def _check_settings(path: Path, settings: RunSettings) -> None:
    """
    Record the run settings next to the results; refuse to resume with other settings.

    :raises ValueError: if ``path`` holds settings other than ``settings``.
    """
    # The method varies per job; everything else must match for rows to be comparable.
    record = finite_json(asdict(replace(settings, method='svg-mppi')))
    text = json.dumps(record, indent=2, sort_keys=True) + '\n'
    if path.exists():
        stored = json.loads(path.read_text(encoding='utf-8'))
        if _comparable(stored) != _comparable(json.loads(text)):
            raise ValueError(f'{path}: these results were computed with other settings; '
                             'use another --out folder (or delete it) to run with these')
        return
    path.write_text(text, encoding='utf-8')


def _execute(jobs: Sequence[Job], settings: RunSettings, workers: int
             ) -> Iterable[dict[str, object]]:
    if not jobs:
        return
    if workers <= 1:
        for job in jobs:
            yield _run((job, settings))
        return
    context = mp.get_context('spawn')
    saved = os.environ.get('OPENBLAS_NUM_THREADS')
    os.environ['OPENBLAS_NUM_THREADS'] = '1'
    try:
        with context.Pool(workers, initializer=_watch_parent, initargs=(os.getpid(),)) as pool:
            yield from pool.imap_unordered(_run, [(j, settings) for j in jobs])
    finally:
        if saved is None:
            os.environ.pop('OPENBLAS_NUM_THREADS', None)
        else:
            os.environ['OPENBLAS_NUM_THREADS'] = saved


def jobs_for(worlds: Sequence[tuple[str, int | None, str | None]], methods: Sequence[str]
             ) -> list[Job]:
    """Every (world, method) pair, world by world."""
    return [Job(name, m, seed, path) for name, seed, path in worlds for m in methods]


def settings_for(samples: int, timeout_s: float, tau_replan: float,
                 name: str = 'robot') -> RunSettings:
    """Run settings of preset ``name`` with an MPPI sample count, time limit, replan timer."""
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    base = preset(name, timeout_s=timeout_s, mppi=MPPISettings(samples=samples))
    return with_tau(base, tau_replan)
