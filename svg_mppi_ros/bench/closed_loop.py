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
import math
import multiprocessing as mp
import os
from pathlib import Path
from typing import Iterable, Sequence

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.bench.stats import finite_json, mean_se
from svg_mppi_ros.runner import RunSettings, with_tau

__all__ = ['CSV_FIELDS', 'Job', 'benchmark_closed_loop', 'markdown_tables', 'read_results',
           'summarise']

CSV_FIELDS = ('world', 'method', 'path_found', 'planner_time_s', 'reached', 'exec_time_s',
              'cumulative_force_kN', 'replans', 'reason', 'pushes')


@dataclass(frozen=True, slots=True)
class Job:
    """One run: a world (random seed or file) and a method."""

    world: str
    method: str
    seed: int | None = None
    path: str | None = None


def _load(job: Job):
    from svg_mppi_ros.scenario import random_room
    from svg_mppi_ros.world import load_world
    return random_room(job.seed) if job.path is None else load_world(job.path)


def _run(args: tuple[Job, RunSettings]) -> dict[str, object]:
    """Worker: one closed-loop run, as a CSV row."""
    os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
    from svg_mppi_ros.runner import run_closed_loop
    job, settings = args
    result = run_closed_loop(_load(job), replace(settings, method=job.method))
    row = result.summary()
    return {'world': job.world, 'method': job.method, 'path_found': row['path_found'],
            'planner_time_s': row['planner_time_s'], 'reached': row['reached'],
            'exec_time_s': row['exec_time_s'],
            'cumulative_force_kN': row['cumulative_force_kN'], 'replans': row['replans'],
            'reason': row['reason'], 'pushes': json.dumps(row['pushes'])}


def read_results(path: str | Path) -> list[dict[str, object]]:
    """Read ``results.csv`` back with typed values; a missing file gives no rows."""
    target = Path(path)
    if not target.exists():
        return []
    rows = []
    with open(target, newline='', encoding='utf-8') as stream:
        for raw in csv.DictReader(stream):
            try:
                rows.append({'world': raw['world'], 'method': raw['method'],
                             'path_found': raw['path_found'] == 'True',
                             'planner_time_s': float(raw['planner_time_s']),
                             'reached': raw['reached'] == 'True',
                             'exec_time_s': float(raw['exec_time_s']),
                             'cumulative_force_kN': float(raw['cumulative_force_kN']),
                             'replans': int(raw['replans']), 'reason': raw['reason'],
                             'pushes': raw.get('pushes', '{}')})
            except (KeyError, ValueError, TypeError):
                # A row cut short by a kill: drop it, the run is redone.
                continue
    return rows


def benchmark_closed_loop(jobs: Sequence[Job], settings: RunSettings, out_dir: str | Path,
                          workers: int = 2, show_progress: bool = True) -> dict[str, object]:
    """
    Run every job not yet in ``out_dir/results.csv``; then summarise all of them.

    Rows are appended and flushed as runs finish, so a killed benchmark loses at most the
    runs in flight and continues where it stopped when started again.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    _check_settings(out / 'settings.json', settings)
    results_path = out / 'results.csv'
    done = read_results(results_path)
    # Rewrite the file without any partial row before appending to it.
    with open(results_path, 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for row in done:
            writer.writerow(row)
    finished = {(r['world'], r['method']) for r in done}
    todo = [j for j in jobs if (j.world, j.method) not in finished]
    progress = Progress(len(todo), 'closed loop') if show_progress and todo else None
    with open(results_path, 'a', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
        for row in _execute(todo, settings, workers):
            writer.writerow(row)
            stream.flush()
            done.append(row)
            if progress:
                progress.advance(f'{row["world"]} {row["method"]}: '
                                 f'{"reached" if row["reached"] else row["reason"]}')
    methods = list(dict.fromkeys(j.method for j in jobs))
    wanted = {(j.world, j.method) for j in jobs}
    summary = summarise([r for r in done if (r['world'], r['method']) in wanted], methods)
    (out / 'summary.json').write_text(json.dumps(finite_json(summary), indent=2) + '\n',
                                      encoding='utf-8')
    return summary


def _check_settings(path: Path, settings: RunSettings) -> None:
    """
    Record the run settings next to the results; refuse to resume with other settings.

    :raises ValueError: if ``path`` holds settings other than ``settings``.
    """
    # The method varies per job; everything else must match for rows to be comparable.
    record = finite_json(asdict(replace(settings, method='svg-mppi')))
    text = json.dumps(record, indent=2, sort_keys=True) + '\n'
    if path.exists():
        if json.loads(path.read_text(encoding='utf-8')) != json.loads(text):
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
        with context.Pool(workers) as pool:
            yield from pool.imap_unordered(_run, [(j, settings) for j in jobs])
    finally:
        if saved is None:
            os.environ.pop('OPENBLAS_NUM_THREADS', None)
        else:
            os.environ['OPENBLAS_NUM_THREADS'] = saved


def summarise(rows: Sequence[dict[str, object]], methods: Sequence[str]) -> dict[str, object]:
    """
    Table I per method: success rates over all runs, times and force over successful ones.

    ``exec_*`` and ``force_*`` average the runs that reached the goal, as the paper does.
    """
    table = {}
    for method in methods:
        mine = [r for r in rows if r['method'] == method]
        found = [r for r in mine if r['path_found']]
        reached = [r for r in mine if r['reached']]
        plan_mean, plan_se = mean_se([float(r['planner_time_s']) for r in mine])
        exec_mean, exec_se = mean_se([float(r['exec_time_s']) for r in reached])
        force_mean, force_se = mean_se([float(r['cumulative_force_kN']) for r in reached])
        n = len(mine)
        table[method] = {
            'n': n,
            'path_success_rate': len(found) / n if n else math.nan,
            'planner_time_mean_s': plan_mean, 'planner_time_se_s': plan_se,
            'exec_success_rate': len(reached) / n if n else math.nan,
            'exec_time_mean_s': exec_mean, 'exec_time_se_s': exec_se,
            'force_kN_mean': force_mean, 'force_kN_se': force_se,
            'failures': _count(r['reason'] for r in mine if not r['reached']),
        }
    return {'methods': table}


def _count(reasons: Iterable[object]) -> dict[str, int]:
    out: dict[str, int] = {}
    for reason in reasons:
        out[str(reason)] = out.get(str(reason), 0) + 1
    return out


def markdown_tables(summary: dict[str, object]) -> str:
    """Both halves of Table I as markdown."""
    rows = summary['methods']
    left = ['| Path Planner | Path Planning Success (%) | Planner Time (s) (Mean ± SE) |',
            '| --- | --- | --- |']
    right = ['| Control Strategy | Execution to Goal Success (%) | Execution Time (s) '
             '(Mean ± SE) | Cumulative Force (kN) (Mean ± SE) | n |',
             '| --- | --- | --- | --- | --- |']

    def pm(mean, se, digits):
        # No successful run: nothing to average (the paper's table leaves it empty).
        if mean is None or not math.isfinite(mean):
            return '-'
        return f'{mean:.{digits}f} ± {se:.{digits}f}'

    for method, r in rows.items():
        planner = method.split('-')[0].upper()
        left.append(f'| {planner} | {100 * r["path_success_rate"]:.1f} | '
                    f'{pm(r["planner_time_mean_s"], r["planner_time_se_s"], 4)} |')
        right.append(f'| {method.upper()} | {100 * r["exec_success_rate"]:.1f} | '
                     f'{pm(r["exec_time_mean_s"], r["exec_time_se_s"], 1)} | '
                     f'{pm(r["force_kN_mean"], r["force_kN_se"], 1)} | {r["n"]} |')
    return '\n'.join(left) + '\n\n' + '\n'.join(right)


def jobs_for(worlds: Sequence[tuple[str, int | None, str | None]], methods: Sequence[str]
             ) -> list[Job]:
    """Every (world, method) pair, world by world."""
    return [Job(name, m, seed, path) for name, seed, path in worlds for m in methods]


def settings_for(samples: int, timeout_s: float, tau_replan: float) -> RunSettings:
    """Run settings of the benchmark (MPPI sample count, time limit, replan timer)."""
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    base = RunSettings(timeout_s=timeout_s, mppi=MPPISettings(samples=samples))
    return with_tau(base, tau_replan)
