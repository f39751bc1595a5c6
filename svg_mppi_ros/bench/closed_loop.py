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
import sys
import threading
import time
from typing import Iterable, Sequence

import numpy as np

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.bench.stats import mean_se
from svg_mppi_ros.runner import RunSettings, with_tau
from svg_mppi_ros.text import finite_json, json_text

__all__ = ['CSV_FIELDS', 'FolderLock', 'Job', 'PAPER_TABLE_I', 'benchmark_closed_loop',
           'comparison_table', 'estimation_table', 'markdown_tables', 'read_results',
           'summarise']

# A box counts as pushed, for the calibration, after this long in contact [s].
PUSHED_S = 0.24
# A worker's row also carries how long its run took (for the time left), not stored.
WALL = '_wall_s'
CSV_FIELDS = ('world', 'method', 'path_found', 'planner_time_s', 'reached', 'exec_time_s',
              'cumulative_force_kN', 'replans', 'reason', 'pushes', 'force_all_kN',
              'force_paper_kN', 'box_displacement_m', 'recognised_s', 'beliefs',
              'update_ms_p95', 'estimation_ms_p95')
# Rows written before the all-bodies forces were recorded (2026-12-17) end at 'pushes';
# rows before the mass estimator (2026-12-17) at 'box_displacement_m'.
OLD_FIELDS = CSV_FIELDS[:10]
OLD_FIELDS_13 = CSV_FIELDS[:13]
_MISSING = {'recognised_s': '{}', 'beliefs': '{}'}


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
    from svg_mppi_ros.runner import run_closed_loop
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


def _typed(raw: Sequence[str]) -> dict[str, object]:
    """Return one CSV record as a typed row; ``ValueError`` if it is not a whole row."""
    if len(raw) in (len(OLD_FIELDS), len(OLD_FIELDS_13)):
        raw = list(raw) + [_MISSING.get(f, 'nan') for f in CSV_FIELDS[len(raw):]]
    if len(raw) != len(CSV_FIELDS):
        raise ValueError(f'{len(raw)} fields, {len(CSV_FIELDS)} expected')
    r = dict(zip(CSV_FIELDS, raw))
    for key in ('path_found', 'reached'):
        if r[key] not in ('True', 'False'):
            raise ValueError(f'{key} is {r[key]!r}, True or False expected')
    pushes = json.loads(r['pushes'])               # a row cut in its last field fails here
    if not isinstance(pushes, dict):
        raise ValueError('pushes is not a JSON object')
    if not r['world'] or not r['method']:
        raise ValueError('no world or method')
    return {'world': r['world'], 'method': r['method'], 'path_found': r['path_found'] == 'True',
            'planner_time_s': float(r['planner_time_s']), 'reached': r['reached'] == 'True',
            'exec_time_s': float(r['exec_time_s']),
            'cumulative_force_kN': float(r['cumulative_force_kN']),
            'replans': int(r['replans']), 'reason': r['reason'], 'pushes': r['pushes'],
            'force_all_kN': _float(r['force_all_kN']),
            'force_paper_kN': _float(r['force_paper_kN']),
            'box_displacement_m': _float(r['box_displacement_m']),
            'recognised_s': _json_object(r['recognised_s'], 'recognised_s'),
            'beliefs': _json_object(r['beliefs'], 'beliefs'),   # JSON text, as pushes
            'update_ms_p95': _float(r['update_ms_p95']),
            'estimation_ms_p95': _float(r['estimation_ms_p95'])}


def _float(text: str) -> float:
    """Return the number; NaN as the one ``math.nan``, so rows read twice compare equal."""
    value = float(text)
    return value if value == value else math.nan


def _json_object(text: str, key: str) -> str:
    """Return ``text`` if it is a JSON object (rows keep JSON fields as text)."""
    if not isinstance(json.loads(text), dict):
        raise ValueError(f'{key} is not a JSON object')
    return text


def read_results(path: str | Path, problems: list[str] | None = None
                 ) -> list[dict[str, object]]:
    """
    Read ``results.csv`` back with typed values; a missing file gives no rows.

    Records are read by position, so a header cut or damaged by a kill loses no row. A
    record that is not a whole row (cut by a kill mid-write, a field that does not parse,
    the ``pushes`` JSON unfinished) is dropped, and so is a second row of a (world,
    method) already read: its run is recomputed (or kept once). Each is told in
    ``problems``, with its line.
    """
    target = Path(path)
    if not target.exists():
        return []
    problems = [] if problems is None else problems
    rows: list[dict[str, object]] = []
    seen: set[tuple[str, str]] = set()
    with open(target, newline='', encoding='utf-8', errors='replace') as stream:
        reader = csv.reader(stream)
        while True:
            try:
                raw = next(reader)
            except StopIteration:
                break
            except csv.Error as error:
                problems.append(f'line {reader.line_num}: {error}; dropped')
                continue
            line = reader.line_num
            if tuple(raw) in (CSV_FIELDS, OLD_FIELDS, OLD_FIELDS_13) or not any(raw):
                continue
            try:
                row = _typed(raw)
            except (ValueError, TypeError) as error:
                if line == 1 and all(f in ','.join(CSV_FIELDS) for f in raw):
                    problems.append('line 1: a damaged header; rewritten')
                else:
                    problems.append(f'line {line}: not a whole row ({error}); dropped, '
                                    'that run is recomputed')
                continue
            key = (str(row['world']), str(row['method']))
            if key in seen:
                problems.append(f'line {line}: {key[0]} {key[1]} again; kept once')
                continue
            seen.add(key)
            rows.append(row)
    return rows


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
                 'believe_truth': False, 'explore_probability': 0.0}
# Fields that change nothing without the mass estimator.
_ESTIMATOR_ONLY = ('estimation', 'vicon_noise', 'replan_hysteresis', 'explore_probability')


def _comparable(record: dict[str, object]) -> dict[str, object]:
    """Return settings as compared on resuming: fields added since filled, idle dropped."""
    out = {**_ADDED_FIELDS, **record}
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


def summarise(rows: Sequence[dict[str, object]], methods: Sequence[str],
              protocol: str = 'physical') -> dict[str, object]:
    """
    Table I per method: success rates over all runs, times and force over successful ones.

    ``exec_*`` and ``force_*`` average the runs that reached the goal, as the paper does.
    ``force_kN`` is the protocol's force: the contact force on the robot (``physical``),
    or every body's, reset at each replan (``paper``); both others are there too
    (``force_robot_kN``, ``force_all_kN``, ``force_paper_kN``; rows from before they
    were recorded count as missing), and ``force_per_box_metre_kN``: the robot's force
    over how far the boxes moved, both summed over the successful runs.
    """
    table = {}
    for method in methods:
        mine = [r for r in rows if r['method'] == method]
        found = [r for r in mine if r['path_found']]
        reached = [r for r in mine if r['reached']]
        plan_mean, plan_se = mean_se([float(r['planner_time_s']) for r in mine])
        exec_mean, exec_se = mean_se([float(r['exec_time_s']) for r in reached])
        key = 'force_paper_kN' if protocol == 'paper' else 'cumulative_force_kN'
        force_mean, force_se = mean_se(_finite(r[key] for r in reached))
        extra = {}
        for name, field in (('force_robot_kN', 'cumulative_force_kN'),
                            ('force_all_kN', 'force_all_kN'),
                            ('force_paper_kN', 'force_paper_kN')):
            extra[name + '_mean'], extra[name + '_se'] = mean_se(
                _finite(r.get(field, math.nan) for r in reached))
        moved = [(float(r['cumulative_force_kN']), float(r.get('box_displacement_m', math.nan)))
                 for r in reached]
        moved = [(f, d) for f, d in moved if math.isfinite(d)]
        metres = sum(d for _, d in moved)
        extra['force_per_box_metre_kN'] = (sum(f for f, _ in moved) / metres if metres > 0
                                           else math.nan)
        n = len(mine)
        table[method] = {
            'n': n,
            'path_success_rate': len(found) / n if n else math.nan,
            'planner_time_mean_s': plan_mean, 'planner_time_se_s': plan_se,
            'exec_success_rate': len(reached) / n if n else math.nan,
            'exec_time_mean_s': exec_mean, 'exec_time_se_s': exec_se,
            'force_kN_mean': force_mean, 'force_kN_se': force_se,
            **extra,
            'replans_mean': float(np.mean([int(r['replans']) for r in mine])) if mine
            else math.nan,
            **_estimation_summary(mine),
            'failures': _count(r['reason'] for r in mine if not r['reached']),
        }
    return {'methods': table, 'protocol': protocol}


def _estimation_summary(rows: Sequence[dict[str, object]]) -> dict[str, object]:
    """
    Return what the wrong-belief benchmark reports beyond Table I, over every run.

    ``recognised_*``: for every box believed movable that truly weighs at least the
    threshold and that the robot touched, the seconds from the first touch to its mark
    (estimator or monitor); ``heavy_unrecognised`` counts those never marked.
    ``coverage``: the share of the boxes pushed (in contact with the robot for at least
    ``PUSHED_S``, three cycles) whose true mass ends in its 90 % interval;
    ``coverage_replayed`` the same over every box the estimator replayed (some only
    brushed, their belief still the prior). ``*_ms_p95``: the median over runs of each
    run's 95th percentile.
    """
    times, never, inside, total, inside_all, total_all = [], 0, 0, 0, 0, 0
    for r in rows:
        for value in json.loads(str(r.get('recognised_s') or '{}')).values():
            if value is None:
                never += 1
            else:
                times.append(float(value))
        for true, _, low, high, _, pushed_s in json.loads(str(r.get('beliefs') or '{}')
                                                          ).values():
            hit = low <= true <= high
            total_all += 1
            inside_all += hit
            if pushed_s >= PUSHED_S:
                total += 1
                inside += hit
    update = _finite(r.get('update_ms_p95', math.nan) for r in rows)
    estimation = _finite(r.get('estimation_ms_p95', math.nan) for r in rows)
    return {
        'heavy_touched': len(times) + never, 'heavy_unrecognised': never,
        'recognised_median_s': float(np.median(times)) if times else math.nan,
        'recognised_within_5s': sum(t <= 5.0 for t in times),
        'pushed_boxes': total, 'coverage': inside / total if total else math.nan,
        'replayed_boxes': total_all,
        'coverage_replayed': inside_all / total_all if total_all else math.nan,
        'update_ms_p95': float(np.median(update)) if update else math.nan,
        'estimation_ms_p95': float(np.median(estimation)) if estimation else math.nan,
    }


def estimation_table(summaries: dict[str, dict[str, object]], method: str = 'svg-mppi'
                     ) -> str:
    """
    One markdown row per labelled summary (e.g. ``wrong beliefs, estimation on``).

    Success, time and force as Table I; replans per run; for the boxes believed movable
    that are not, how many the robot touched, the median seconds from first touch to
    their mark, and how many were never marked; the posterior coverage; update times.
    """
    def num(value, digits, scale=1.0):
        return '-' if value is None or not math.isfinite(value) else \
            f'{scale * value:.{digits}f}'

    lines = ['| rooms | success (%) | time (s) | force (kN) | replans | immovable boxes '
             'touched | first touch to mark (s, median) | never marked | in 90 % interval '
             '(%) | update p95 (ms) | estimator p95 (ms) |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for label, summary in summaries.items():
        r = summary['methods'][method]
        lines.append(
            f'| {label} | {num(r["exec_success_rate"], 1, 100)} | '
            f'{num(r["exec_time_mean_s"], 1)} ± {num(r["exec_time_se_s"], 1)} | '
            f'{num(r["force_kN_mean"], 1)} ± {num(r["force_kN_se"], 1)} | '
            f'{num(r["replans_mean"], 2)} | {r["heavy_touched"]} | '
            f'{num(r["recognised_median_s"], 1)} | {r["heavy_unrecognised"]} | '
            f'{num(r["coverage"], 1, 100)} ({r["pushed_boxes"]} boxes) | '
            f'{num(r["update_ms_p95"], 0)} | {num(r["estimation_ms_p95"], 1)} |')
    return '\n'.join(lines)


def _finite(values: Iterable[object]) -> list[float]:
    return [float(v) for v in values if math.isfinite(float(v))]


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


# The paper's Table I (55 random rooms, every figure k/55; a GPU): per method, planning
# success [%], planner time [s], execution success [%], execution time [s] and cumulative
# force [kN] (means).
PAPER_TABLE_I: dict[str, dict[str, float]] = {
    'nvg-mppi': {'path_success': 16.4, 'planner_time_s': 0.169, 'exec_success': 12.7,
                 'exec_time_s': 109.0, 'force_kN': 39.0},
    'bvg-mppi': {'path_success': 98.2, 'planner_time_s': 0.195, 'exec_success': 49.1,
                 'exec_time_s': 129.0, 'force_kN': 165.0},
    'rrt-mppi': {'path_success': 92.7, 'planner_time_s': 1.120, 'exec_success': 50.9,
                 'exec_time_s': 130.0, 'force_kN': 175.0},
    'svg-mppi': {'path_success': 98.2, 'planner_time_s': 0.196, 'exec_success': 54.5,
                 'exec_time_s': 120.0, 'force_kN': 97.0},
}


def comparison_table(summary: dict[str, object]) -> str:
    """
    One markdown table: every method's figures here beside the paper's (in brackets).

    Planner time here is per run (every replan summed); the paper's is per plan.
    """
    lines = ['| method | path found (%) | planner time per run (s) | goal reached (%) | '
             'execution time (s) | cumulative force (kN) | n |',
             '| --- | --- | --- | --- | --- | --- | --- |']

    def num(value, digits):
        return '-' if value is None or not math.isfinite(value) else f'{value:.{digits}f}'

    for method, r in summary['methods'].items():
        paper = PAPER_TABLE_I.get(method, {})

        def both(ours, key, digits):
            theirs = paper.get(key)
            return f'{num(ours, digits)} ({num(theirs, digits)})' if theirs else num(ours, digits)

        lines.append(
            f'| {method.upper()} | {both(100 * r["path_success_rate"], "path_success", 1)} | '
            f'{both(r["planner_time_mean_s"], "planner_time_s", 3)} | '
            f'{both(100 * r["exec_success_rate"], "exec_success", 1)} | '
            f'{both(r["exec_time_mean_s"], "exec_time_s", 1)} | '
            f'{both(r["force_kN_mean"], "force_kN", 1)} | {r["n"]} |')
    return '\n'.join(lines)


PROTOCOL_LABELS = {'paper': "ours, the authors' protocol",
                   'physical': 'ours, physical protocol'}


def folder_summary(folder: str | Path) -> dict[str, object]:
    """
    Summary of a stored closed-loop folder, recomputed from its rows.

    The protocol comes from its ``settings.json``, the methods in the order they were run.
    """
    folder = Path(folder)
    rows = read_results(folder / 'results.csv')
    if not rows:
        raise ValueError(f'{folder}: no finished runs in results.csv')
    settings_path = folder / 'settings.json'
    protocol = 'physical'
    if settings_path.exists():
        protocol = str(json.loads(settings_path.read_text()).get('protocol', 'physical'))
    ran = {str(r['method']) for r in rows}
    methods = [m for m in PAPER_TABLE_I if m in ran] + sorted(ran - set(PAPER_TABLE_I))
    summary = summarise(rows, methods, protocol)
    summary['rooms'] = len({r['world'] for r in rows})
    return summary


def protocols_table(summaries: Sequence[dict[str, object]]) -> str:
    """
    Table I under each protocol, beside the paper's: per method a row for each.

    ``force`` is each protocol's own measure (``physical``: the contact force on the
    robot, never reset; ``paper``: over every body, reset at each replan); ``robot`` is
    the force on the robot whatever the protocol, ``all bodies`` the authors' sum over
    every body without their reset, and ``per box-metre`` the robot's force over how far
    the boxes moved. Times and forces average the runs that reached the goal.
    """
    lines = ['| method | source | path found (%) | planner time per run (s) | '
             'goal reached (%) | execution time (s) | force (kN) | robot force (kN) | '
             'all bodies, never reset (kN) | kN per box-metre | n |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']

    def num(value, digits):
        return '-' if value is None or not math.isfinite(value) else f'{value:.{digits}f}'

    methods = list(dict.fromkeys(m for s in summaries for m in s['methods']))
    for method in methods:
        paper = PAPER_TABLE_I.get(method)
        if paper:
            lines.append(f'| {method.upper()} | paper, Table I (GPU) | '
                         f'{num(paper["path_success"], 1)} | {num(paper["planner_time_s"], 3)} | '
                         f'{num(paper["exec_success"], 1)} | {num(paper["exec_time_s"], 1)} | '
                         f'{num(paper["force_kN"], 1)} | - | - | - | 55 |')
        for summary in summaries:
            r = summary['methods'].get(method)
            if r is None:
                continue
            source = PROTOCOL_LABELS.get(str(summary['protocol']), str(summary['protocol']))
            lines.append(
                f'| {method.upper()} | {source} | {num(100 * r["path_success_rate"], 1)} | '
                f'{num(r["planner_time_mean_s"], 3)} | {num(100 * r["exec_success_rate"], 1)} | '
                f'{num(r["exec_time_mean_s"], 1)} | {num(r["force_kN_mean"], 1)} | '
                f'{num(r["force_robot_kN_mean"], 1)} | {num(r["force_all_kN_mean"], 1)} | '
                f'{num(r["force_per_box_metre_kN"], 1)} | {r["n"]} |')
    return '\n'.join(lines)


def paired(rows: Sequence[dict[str, object]], first: str, second: str,
           force_key: str = 'cumulative_force_kN') -> dict[str, object]:
    """
    Two methods on the rooms both reached: means of time and force, and per-room force ratios.

    ``force_key`` picks the force (``cumulative_force_kN``: on the robot;
    ``force_paper_kN``: the authors' measure). Rooms either method has not finished are
    left out.
    """
    by = {}
    for r in rows:
        by.setdefault(str(r['world']), {})[str(r['method'])] = r
    both = [(m[first], m[second]) for m in by.values()
            if first in m and second in m and m[first]['reached'] and m[second]['reached']]
    finished = [m for m in by.values() if first in m and second in m]
    out: dict[str, object] = {'rooms_finished': len(finished), 'rooms_both_reached': len(both),
                              'first': first, 'second': second}
    for tag, k, name in (('first', 0, first), ('second', 1, second)):
        out[f'{tag}_reached'] = sum(1 for m in finished if m[name]['reached'])
        out[f'{tag}_time_mean_s'] = (float(np.mean([float(p[k]['exec_time_s']) for p in both]))
                                     if both else math.nan)
        out[f'{tag}_force_mean_kN'] = (float(np.mean(_finite(p[k][force_key] for p in both)))
                                       if both else math.nan)
    ratios = [float(a[force_key]) / float(b[force_key]) for a, b in both
              if math.isfinite(float(a[force_key])) and float(b[force_key]) > 0]
    out['force_ratio_median'] = float(np.median(ratios)) if ratios else math.nan
    out['first_less_force'] = sum(1 for x in ratios if x < 1.0)
    return out


def jobs_for(worlds: Sequence[tuple[str, int | None, str | None]], methods: Sequence[str]
             ) -> list[Job]:
    """Every (world, method) pair, world by world."""
    return [Job(name, m, seed, path) for name, seed, path in worlds for m in methods]


def settings_for(samples: int, timeout_s: float, tau_replan: float) -> RunSettings:
    """Run settings of the benchmark (MPPI sample count, time limit, replan timer)."""
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    base = RunSettings(timeout_s=timeout_s, mppi=MPPISettings(samples=samples))
    return with_tau(base, tau_replan)
