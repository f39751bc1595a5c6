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
"""Planner benchmark: the left half of the paper's Table I on many rooms."""

from __future__ import annotations

import csv
from dataclasses import dataclass, replace
import logging
import math
from pathlib import Path
import platform
import time
from typing import Iterable, Sequence

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.bench.stats import mean_se
from svg_mppi_ros.planning import make_planner, PlannerSettings
from svg_mppi_ros.simulation.scenario import random_room
from svg_mppi_ros.text import json_text
from svg_mppi_ros.world import load_world, World

__all__ = ['PlannerResult', 'benchmark_planners', 'load_benchmark_worlds', 'markdown_table',
           'passable_without_movables', 'summarise']

log = logging.getLogger(__name__)

CSV_FIELDS = ('world', 'planner', 'path_found', 'planner_time_s', 'path_length_m', 'cost',
              'passage_nodes', 'path_passages', 'graph_nodes', 'graph_edges', 'reason')


@dataclass(frozen=True, slots=True)
class PlannerResult:
    """One planner on one world."""

    world: str
    planner: str
    path_found: bool
    planner_time_s: float
    path_length_m: float
    cost: float
    passage_nodes: int
    path_passages: int
    graph_nodes: int
    graph_edges: int
    reason: str

    def row(self) -> dict[str, object]:
        return {name: getattr(self, name) for name in CSV_FIELDS}


def load_benchmark_worlds(random_count: int | None = None, seed: int = 0,
                          worlds_dir: str | Path | None = None) -> list[World]:
    """
    Return the benchmark's worlds.

    Either ``random_count`` paper-protocol rooms, seeds ``seed`` onwards, or every
    ``*.yaml`` world file in ``worlds_dir`` (sorted by name).

    :raises ValueError: if neither or both sources are given, or the folder is empty.
    """
    if (random_count is None) == (worlds_dir is None):
        raise ValueError('give either a number of random rooms or a folder of worlds')
    if random_count is not None:
        return [random_room(seed + k) for k in range(random_count)]
    files = sorted(Path(worlds_dir).glob('*.yaml'))
    if not files:
        raise ValueError(f'{worlds_dir}: no *.yaml world files in this folder')
    return [load_world(f) for f in files]


def passable_without_movables(world: World, settings: PlannerSettings) -> bool:
    """
    Tell whether start and goal are connected once every believed-movable box is gone.

    A measure of how closed-off a room set is by what cannot be pushed, not a bound on a
    planner's success: a push path (a passage node's edges) may pass an immovable box
    closer than r, where this check keeps r from it.
    """
    kept = tuple(o for o in world.obstacles if not o.is_movable(settings.mass_threshold))
    return make_planner('nvg', settings).plan(replace(world, obstacles=kept)) is not None


def run_planner(world: World, name: str, settings: PlannerSettings, seed: int) -> PlannerResult:
    """Plan once and measure the wall time of graph + search + waypoints."""
    planner = make_planner(name, settings, seed=seed)
    t0 = time.perf_counter()
    plan = planner.plan(world)
    elapsed = time.perf_counter() - t0
    roadmap = plan.roadmap if plan is not None else planner.build_roadmap(world)
    return PlannerResult(
        world=world.name, planner=name, path_found=plan is not None, planner_time_s=elapsed,
        path_length_m=plan.length_m if plan else math.nan,
        cost=plan.cost if plan else math.nan, passage_nodes=roadmap.passage_count,
        path_passages=len(plan.passage_ids) if plan else 0, graph_nodes=len(roadmap.nodes),
        graph_edges=len(roadmap.edges),
        reason='' if plan else (roadmap.reason or 'no path in the roadmap'))


def benchmark_planners(worlds: Sequence[World], planners: Iterable[str], out_dir: str | Path,
                       settings: PlannerSettings = PlannerSettings(), seed: int = 0,
                       show_progress: bool = True) -> dict[str, object]:
    """
    Run every planner on every world; write ``results.csv`` and ``summary.json``.

    Rows are appended to the CSV as they are computed, so an interrupted run keeps what
    it measured. One untimed warm-up plan per planner runs first.

    :return: the summary written to ``summary.json``.
    """
    names = list(planners)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    for name in names:
        run_planner(worlds[0], name, settings, seed)
    progress = Progress(len(worlds) * len(names), 'planners') if show_progress else None
    results: list[PlannerResult] = []
    passable: dict[str, bool] = {}
    with open(out / 'results.csv', 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for k, world in enumerate(worlds):
            passable[world.name] = passable_without_movables(world, settings)
            for name in names:
                result = run_planner(world, name, settings, seed + k)
                results.append(result)
                writer.writerow(result.row())
                stream.flush()
                if progress:
                    progress.advance(f'{world.name} {name}')
    summary = summarise(results, names)
    summary['worlds'] = {
        'n': len(worlds),
        'passable_without_movables_rate': sum(passable.values()) / max(len(passable), 1),
        'not_passable_without_movables': sorted(w for w, ok in passable.items() if not ok),
    }
    summary['settings'] = {f: getattr(settings, f) for f in settings.__slots__}
    summary['machine'] = {'python': platform.python_version(), 'machine': platform.machine(),
                          'processor': platform.processor()}
    (out / 'summary.json').write_text(json_text(summary, indent=2) + '\n',
                                      encoding='utf-8')
    return summary


def summarise(results: Sequence[PlannerResult], names: Sequence[str]) -> dict[str, object]:
    """Return ``{"planners": {name: {n, success_rate, time_mean_s, time_se_s, ...}}}``."""
    table: dict[str, dict[str, float]] = {}
    for name in names:
        rows = [r for r in results if r.planner == name]
        found = [r for r in rows if r.path_found]
        times = [r.planner_time_s for r in rows]
        t_mean, t_se = mean_se(times)
        l_mean, l_se = mean_se([r.path_length_m for r in found])
        table[name] = {
            'n': len(rows),
            'success_rate': len(found) / len(rows) if rows else math.nan,
            'time_mean_s': t_mean,
            'time_se_s': t_se,
            'time_max_s': max(times) if times else math.nan,
            'path_length_mean_m': l_mean,
            'path_length_se_m': l_se,
            'passage_nodes_mean': (sum(r.passage_nodes for r in rows) / len(rows)
                                   if rows else math.nan),
        }
    return {'planners': table}


def markdown_table(summary: dict[str, object]) -> str:
    """Render the summary as the paper's left table (success %, time mean +- SE)."""
    lines = ['| Path Planner | Path Planning Success (%) | Planner Time (s) (Mean ± SE) | n |',
             '| --- | --- | --- | --- |']
    for name, row in summary['planners'].items():
        lines.append(f'| {name.upper()} | {100 * row["success_rate"]:.1f} | '
                     f'{row["time_mean_s"]:.4f} ± {row["time_se_s"]:.4f} | {row["n"]} |')
    return '\n'.join(lines)
