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
"""MPPI benchmark: the cost of one update in real closed-loop runs, against raw physics."""

from __future__ import annotations

import csv
from pathlib import Path
import platform
import time
from typing import Sequence

import numpy as np

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.controller import Controller, ControllerSettings, make_engine
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.mppi.policy import scene_bodies
from svg_mppi_ros.planning import make_planner
from svg_mppi_ros.sim import Simulator
from svg_mppi_ros.text import json_text
from svg_mppi_ros.world import Pose2D, World

__all__ = ['benchmark_mppi', 'markdown_table']

CSV_FIELDS = ('world', 'K', 'cycle', 'update_ms', 'raw_ms', 'physics_rollouts',
              'physics_steps_mean', 'distance_to_goal_m')


def obstacles_now(world: World, poses: np.ndarray) -> tuple:
    """Return the world's obstacles at the simulator's current poses (same beliefs)."""
    return world.with_obstacle_poses({o.name: Pose2D(*poses[j])
                                      for j, o in enumerate(world.obstacles)}).obstacles


def benchmark_mppi(worlds: Sequence[World], samples: Sequence[int], out_dir: str | Path,
                   cycles: int = 100, horizon: int = 25, workers: int = 2,
                   show_progress: bool = True) -> dict:
    """
    Time MPPI updates over closed-loop runs (SVG path, simulator with true masses).

    Per cycle: one ``Controller.update`` (scene, reset, K x T rollouts, costs, weights,
    update) is timed; then, with the same controls and state, the raw stepping of all K
    clones from step 0 with nothing else (the physics-only reference).

    :return: the summary written to ``summary.json``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    progress = Progress(len(samples) * len(worlds) * cycles, 'mppi') if show_progress else None
    rows: list[dict] = []
    with open(out / 'results.csv', 'w', newline='', encoding='utf-8') as stream:
        writer = csv.DictWriter(stream, fieldnames=CSV_FIELDS)
        writer.writeheader()
        for k in samples:
            settings = ControllerSettings(mppi=MPPISettings(samples=k, horizon=horizon))
            # One engine for every world: their robot is the same (the Dingo-O).
            engine = make_engine(settings.mppi, worlds[0].robot, workers)
            try:
                for world in worlds:
                    for row in _run(world, settings, engine, cycles, progress):
                        rows.append(row)
                        writer.writerow(row)
                    stream.flush()
            finally:
                engine.close()
    summary = summarise(rows, samples, horizon)
    summary['machine'] = {'python': platform.python_version(), 'machine': platform.machine(),
                          'workers': workers}
    summary['worlds'] = [w.name for w in worlds]
    summary['cycles_per_world'] = cycles
    (out / 'summary.json').write_text(json_text(summary, indent=2) + '\n', encoding='utf-8')
    return summary


def _run(world: World, settings: ControllerSettings, engine, cycles: int,
         progress: Progress | None) -> list[dict]:
    plan = make_planner('svg').plan(world)
    rows: list[dict] = []
    if plan is None:
        if progress:
            for _ in range(cycles):
                progress.advance(f'{world.name}: no path')
        return rows
    controller = Controller(settings, engine)
    sim = Simulator(world)
    state = sim.state
    k = settings.mppi.samples
    try:
        for cycle in range(cycles):
            obstacles = obstacles_now(world, state.obstacles)
            robot = RobotState(state.robot, state.velocity)
            t0 = time.perf_counter()
            command = controller.update(robot, obstacles, plan.waypoints)
            update = time.perf_counter() - t0
            result = controller.last.result
            raw = float('nan')
            physics = 0
            steps = 0.0
            if result is not None:
                scene = scene_bodies(obstacles, settings.policy)
                t1 = time.perf_counter()
                engine.raw_rollout(robot, result.controls, scene)
                raw = time.perf_counter() - t1
                physics = int(np.count_nonzero(result.batch.physics_steps))
                steps = float(result.batch.physics_steps.sum() / k)
            state = sim.step(command)
            goal = float(np.linalg.norm(state.robot[:2] - plan.waypoints[-1]))
            if result is not None:
                rows.append({'world': world.name, 'K': k, 'cycle': cycle,
                             'update_ms': 1e3 * update, 'raw_ms': 1e3 * raw,
                             'physics_rollouts': physics, 'physics_steps_mean': steps,
                             'distance_to_goal_m': goal})
            if progress:
                progress.advance(f'{world.name} K={k}')
            if controller.last.reason == 'goal reached':
                if progress:
                    for _ in range(cycles - cycle - 1):
                        progress.advance(f'{world.name} K={k} (goal reached)')
                break
    finally:
        sim.close()
        controller.mppi.reset()
    return rows


def summarise(rows: Sequence[dict], samples: Sequence[int], horizon: int) -> dict:
    """Per K: median and p95 update time, median raw time, efficiency = raw / update."""
    results = []
    for k in samples:
        mine = [r for r in rows if r['K'] == k]
        update = np.array([r['update_ms'] for r in mine])
        raw = np.array([r['raw_ms'] for r in mine])
        if len(mine) == 0:
            results.append({'K': k, 'T': horizon, 'cycles': 0})
            continue
        results.append({
            'K': k, 'T': horizon, 'cycles': len(mine),
            'update_ms_median': float(np.median(update)),
            'update_ms_p95': float(np.percentile(update, 95)),
            'update_ms_max': float(update.max()),
            'raw_ms_median': float(np.median(raw)),
            'efficiency': float(np.median(raw) / np.median(update)),
            'physics_rollout_fraction': float(np.mean([r['physics_rollouts'] for r in mine]) / k),
        })
    return {'results': results}


def markdown_table(summary: dict) -> str:
    """Render the summary as a markdown table."""
    lines = ['| K | T | cycles | update median (ms) | update p95 (ms) | raw median (ms) | '
             'efficiency | rollouts simulated in pybullet |',
             '| --- | --- | --- | --- | --- | --- | --- | --- |']
    for r in summary['results']:
        if not r.get('cycles'):
            lines.append(f'| {r["K"]} | {r["T"]} | 0 | - | - | - | - | - |')
            continue
        lines.append(f'| {r["K"]} | {r["T"]} | {r["cycles"]} | {r["update_ms_median"]:.1f} | '
                     f'{r["update_ms_p95"]:.1f} | {r["raw_ms_median"]:.1f} | '
                     f'{r["efficiency"]:.2f} | {100 * r["physics_rollout_fraction"]:.0f} % |')
    return '\n'.join(lines)
