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
"""The closed-loop benchmark's figures: Table I rows, paired comparisons, the estimator's."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Iterable, Sequence

import numpy as np
from svg_mppi_ros.bench.results import read_results
from svg_mppi_ros.bench.stats import mean_se

__all__ = ['comparison_table', 'estimation_table', 'folder_summary', 'markdown_tables', 'paired',
           'PAPER_TABLE_I', 'PROTOCOL_LABELS', 'protocols_table', 'summarise']

# A box counts as pushed, for the calibration, after this long in contact [s].
PUSHED_S = 0.24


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
