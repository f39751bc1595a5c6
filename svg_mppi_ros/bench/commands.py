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
"""The svg-mppi bench commands: each runs one benchmark from its parsed arguments."""

from __future__ import annotations

import argparse
from dataclasses import replace
from pathlib import Path
import sys

from svg_mppi_ros.options import METHODS, names_of, planner_settings, run_settings
from svg_mppi_ros.planning import PLANNER_NAMES
from svg_mppi_ros.world import load_world

__all__ = ['closed_loop', 'compare', 'graph', 'mppi', 'planners', 'shutdown']


def planners(args: argparse.Namespace) -> int:
    """Benchmark the planners on the shipped and random worlds (bench planners)."""
    from svg_mppi_ros.bench.charts import save_planner_bench_figure
    from svg_mppi_ros.bench.planners import (benchmark_planners, load_benchmark_worlds,
                                             markdown_table)
    names = names_of(args.planners, PLANNER_NAMES, 'bench planners', 'planner')
    worlds = load_benchmark_worlds(args.random, args.seed, args.worlds)
    summary = benchmark_planners(worlds, names, args.out, planner_settings(args), seed=args.seed)
    save_planner_bench_figure(Path(args.out) / 'summary.png', summary)
    print(markdown_table(summary))
    w = summary['worlds']
    print(f'\n{100 * w["passable_without_movables_rate"]:.1f} % of the {w["n"]} rooms are '
          'passable without pushing an immovable obstacle.')
    print(f'results in {args.out}/results.csv, summary.json, summary.png', file=sys.stderr)
    return 0


def closed_loop(args: argparse.Namespace) -> int:
    """Run Table I: every method on every world in closed loop (bench closed-loop)."""
    from svg_mppi_ros.bench.closed_loop import benchmark_closed_loop, jobs_for
    from svg_mppi_ros.bench.tables import markdown_tables
    from svg_mppi_ros.bench.charts import save_closed_loop_figure
    methods = names_of(args.methods, list(METHODS), 'bench closed-loop', 'method')
    if args.random is not None:
        worlds = [(f'random_{args.seed + k}', args.seed + k, None) for k in range(args.random)]
    else:
        files = sorted(Path(args.worlds).glob('*.yaml'))
        if not files:
            raise SystemExit(f'{args.worlds}: no *.yaml world files in this folder')
        worlds = [(load_world(f).name, None, str(f)) for f in files]
    settings = run_settings(args, 0)
    settings = replace(settings, mppi=replace(settings.mppi, seed=args.mppi_seed))
    summary = benchmark_closed_loop(jobs_for(worlds, methods), settings, args.out,
                                    workers=args.workers)
    save_closed_loop_figure(Path(args.out) / 'summary.png', summary)
    print(markdown_tables(summary))
    print(f'results in {args.out}/results.csv, summary.json, summary.png', file=sys.stderr)
    return 0


def compare(args: argparse.Namespace) -> int:
    """Compare stored closed-loop folders, paired by room (bench compare)."""
    from svg_mppi_ros.bench.results import read_results
    from svg_mppi_ros.bench.tables import folder_summary, paired, protocols_table
    summaries = []
    for folder in args.folders:
        try:
            summaries.append(folder_summary(folder))
        except ValueError as error:
            raise SystemExit(f'svg-mppi bench compare: {error}') from None
    print(protocols_table(summaries))
    for folder, summary in zip(args.folders, summaries):
        key = 'force_paper_kN' if summary['protocol'] == 'paper' else 'cumulative_force_kN'
        pair = paired(read_results(Path(folder) / 'results.csv'), 'svg-mppi', 'bvg-mppi', key)
        if pair['rooms_finished']:
            print(f"\n{folder} ({summary['protocol']}): SVG-MPPI against BVG-MPPI on the "
                  f"{pair['rooms_both_reached']} rooms both reached (of "
                  f"{pair['rooms_finished']} both finished; reached {pair['first_reached']} "
                  f"and {pair['second_reached']}): {pair['first_time_mean_s']:.1f} s / "
                  f"{pair['first_force_mean_kN']:.1f} kN against "
                  f"{pair['second_time_mean_s']:.1f} s / {pair['second_force_mean_kN']:.1f} kN; "
                  f"SVG-MPPI pushed less in {pair['first_less_force']}, median force ratio "
                  f"{pair['force_ratio_median']:.2f}")
    if args.png:
        from svg_mppi_ros.bench.charts import save_protocols_figure
        save_protocols_figure(args.png, summaries)
        print(f'wrote {args.png}', file=sys.stderr)
    return 0


def mppi(args: argparse.Namespace) -> int:
    """Time the MPPI update on the shipped and dense rooms (bench mppi)."""
    from svg_mppi_ros.bench.mppi import benchmark_mppi, markdown_table
    from svg_mppi_ros.bench.planners import load_benchmark_worlds
    try:
        samples = [int(k) for k in args.samples.split(',') if k.strip()]
    except ValueError:
        raise SystemExit(f'svg-mppi bench mppi: --samples expects integers like 64,128, '
                         f'got {args.samples!r}') from None
    if not samples or min(samples) < 2:
        raise SystemExit('svg-mppi bench mppi: every sample count must be at least 2')
    worlds = load_benchmark_worlds(args.random, args.seed, args.worlds)
    anytime = None
    if args.anytime:
        from svg_mppi_ros.mppi.anytime import AnytimeSettings
        try:
            anytime = AnytimeSettings(update_budget=args.update_budget,
                                      min_samples=min(args.min_samples, min(samples)),
                                      max_samples=max(samples))
        except ValueError as error:
            raise SystemExit(f'svg-mppi bench mppi: {error}') from None
    summary = benchmark_mppi(worlds, samples, args.out, cycles=args.cycles,
                             workers=args.workers, anytime=anytime, accuracy=args.accuracy)
    from svg_mppi_ros.bench.charts import save_mppi_bench_figure
    save_mppi_bench_figure(Path(args.out) / 'summary.png', {Path(args.out).name: summary},
                           budget_ms=1e3 * args.update_budget)
    print(markdown_table(summary))
    print(f'results in {args.out}/results.csv, summary.json, summary.png', file=sys.stderr)
    return 0


def graph(args: argparse.Namespace) -> int:
    """Measure the running ROS graph: command rate and gaps (bench graph)."""
    from svg_mppi_ros.graph.bench import run
    return run(args)


def shutdown(args: argparse.Namespace) -> int:
    """Stop each node at random moments, start-up included (bench shutdown)."""
    from svg_mppi_ros.graph.shutdown import run
    return run(args)
