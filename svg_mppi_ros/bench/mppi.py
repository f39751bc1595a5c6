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
from dataclasses import replace
from pathlib import Path
import platform
import time
from typing import Sequence

import numpy as np

from svg_mppi_ros.bench.progress import Progress
from svg_mppi_ros.mppi.anytime import AnytimeSettings
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.clones import PhysicsRollouts
from svg_mppi_ros.mppi.controller import Controller, ControllerSettings, make_engine
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.mppi.policy import scene_bodies
from svg_mppi_ros.planning import make_planner
from svg_mppi_ros.simulation.simulator import Simulator
from svg_mppi_ros.text import json_text
from svg_mppi_ros.world import Pose2D, World

__all__ = ['benchmark_mppi', 'markdown_table']

CSV_FIELDS = ('world', 'K', 'cycle', 'samples_used', 'update_ms', 'raw_ms',
              'physics_rollouts', 'physics_steps_mean', 'clone_steps', 'engine_ms',
              'simulate_ms', 'robot_error_mean_m', 'robot_error_max_m', 'box_error_mean_m',
              'box_error_max_m', 'distance_to_goal_m', 'workers')
# The converged setting prediction errors are measured against: the same clones at this
# many solver iterations (the controller's 20 are within 0.3 cm on box chains).
REFERENCE_ITERATIONS = 100


def obstacles_now(world: World, poses: np.ndarray) -> tuple:
    """Return the world's obstacles at the simulator's current poses (same beliefs)."""
    return world.with_obstacle_poses({o.name: Pose2D(*poses[j])
                                      for j, o in enumerate(world.obstacles)}).obstacles


def benchmark_mppi(worlds: Sequence[World], samples: Sequence[int], out_dir: str | Path,
                   cycles: int = 100, horizon: int = 25, workers: int = 2,
                   show_progress: bool = True, anytime: AnytimeSettings | None = None,
                   accuracy: bool = False, reference_iterations: int = REFERENCE_ITERATIONS
                   ) -> dict:
    """
    Time MPPI updates over closed-loop runs (SVG path, simulator with true masses).

    Per cycle: one ``Controller.update`` (scene, reset, K x T rollouts, costs, weights,
    update) is timed, with the time the physics workers spent in ``stepSimulation`` and
    the clone-steps they took; then, with the same controls and state, the raw stepping of
    all K clones from step 0 with nothing else (the physics-only reference). With
    ``anytime``, each K of ``samples`` is the most K may reach (``max_samples``) and K
    follows the update times from 32 (or K, if smaller). With ``accuracy``, the same batch
    is also rolled out at ``reference_iterations`` solver iterations in this process and
    the final robot and box poses of the simulated rollouts are compared.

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
            limits = None if anytime is None else anytime.capped(k)
            start = k if limits is None else min(MPPISettings().samples, k)
            settings = ControllerSettings(mppi=MPPISettings(samples=start, horizon=horizon),
                                          anytime=limits)
            capacity = replace(settings.mppi, samples=k)
            # One engine for every world: their robot is the same (the Dingo-O).
            engine = make_engine(capacity, worlds[0].robot, workers)
            reference = (PhysicsRollouts(k, horizon, capacity.dt,
                                         iterations=reference_iterations)
                         if accuracy else None)
            try:
                for world in worlds:
                    for row in _run(world, settings, engine, cycles, progress, k, reference,
                                    workers):
                        rows.append(row)
                        writer.writerow(row)
                    stream.flush()
            finally:
                engine.close()
                if reference is not None:
                    reference.close()
    summary = summarise(rows, samples, horizon)
    summary['machine'] = {'python': platform.python_version(), 'machine': platform.machine(),
                          'workers': workers}
    summary['worlds'] = [w.name for w in worlds]
    summary['cycles_per_world'] = cycles
    summary['anytime'] = None if anytime is None else {
        'update_budget_ms': 1e3 * anytime.update_budget, 'min_samples': anytime.min_samples}
    summary['reference_iterations'] = reference_iterations if accuracy else None
    (out / 'summary.json').write_text(json_text(summary, indent=2) + '\n', encoding='utf-8')
    return summary


def _errors(batch, reference) -> dict:
    """Return the final robot and box pose errors of the simulated rollouts."""
    simulated = batch.physics_steps > 0
    if not simulated.any():
        return {}
    robot = np.linalg.norm(batch.states[simulated, -1, :2]
                           - reference.states[simulated, -1, :2], axis=1)
    out = {'robot_error_mean_m': float(robot.mean()), 'robot_error_max_m': float(robot.max())}
    if batch.bodies is not None and batch.bodies.end.size:
        box = np.linalg.norm(batch.bodies.end[simulated, :, :2]
                             - reference.bodies.end[simulated, :, :2], axis=2)
        moved = np.linalg.norm(reference.bodies.end[simulated, :, :2]
                               - reference.bodies.start[None, :, :2], axis=2) > 1e-3
        if moved.any():
            out.update(box_error_mean_m=float(box[moved].mean()),
                       box_error_max_m=float(box[moved].max()))
    return out


def _run(world: World, settings: ControllerSettings, engine, cycles: int,
         progress: Progress | None, label: int, reference: PhysicsRollouts | None = None,
         workers: int = 1) -> list[dict]:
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
    try:
        for cycle in range(cycles):
            obstacles = obstacles_now(world, state.obstacles)
            robot = RobotState(state.robot, state.velocity)
            t0 = time.perf_counter()
            command = controller.update(robot, obstacles, plan.waypoints)
            update = time.perf_counter() - t0
            result = controller.last.result
            used = controller.last.samples
            engine_s, simulate_s = getattr(engine, 'timing', (0.0, 0.0))
            raw = float('nan')
            physics = 0
            steps = 0.0
            errors: dict = {}
            if result is not None:
                scene = scene_bodies(obstacles, settings.policy)
                if reference is not None:
                    errors = _errors(result.batch, reference.rollout(
                        robot, result.controls, scene, None))
                t1 = time.perf_counter()
                engine.raw_rollout(robot, result.controls, scene)
                raw = time.perf_counter() - t1
                physics = int(np.count_nonzero(result.batch.physics_steps))
                steps = float(result.batch.physics_steps.sum())
            state = sim.step(command)
            goal = float(np.linalg.norm(state.robot[:2] - plan.waypoints[-1]))
            if result is not None:
                rows.append({'world': world.name, 'K': label, 'cycle': cycle,
                             'samples_used': used, 'update_ms': 1e3 * update,
                             'raw_ms': 1e3 * raw, 'physics_rollouts': physics,
                             'physics_steps_mean': steps / used, 'clone_steps': steps,
                             'engine_ms': 1e3 * engine_s, 'simulate_ms': 1e3 * simulate_s,
                             'distance_to_goal_m': goal, 'workers': workers, **errors})
            if progress:
                progress.advance(f'{world.name} K={used}')
            if controller.last.reason == 'goal reached':
                if progress:
                    for _ in range(cycles - cycle - 1):
                        progress.advance(f'{world.name} K={label} (goal reached)')
                break
    finally:
        sim.close()
        controller.mppi.reset()
    return rows


def summarise(rows: Sequence[dict], samples: Sequence[int], horizon: int) -> dict:
    """
    Per K: update times, raw physics time, K reached, clone-step costs, prediction errors.

    ``efficiency`` is raw / update (medians); ``physics_share`` the CPU time the workers
    spent in stepSimulation over the update's wall time on every worker; the clone-step
    costs are per simulated rollout-step: ``engine_us`` in stepSimulation, ``all_in_us``
    the whole update's wall time on every worker.
    """
    results = []
    for k in samples:
        mine = [r for r in rows if r['K'] == k]
        if len(mine) == 0:
            results.append({'K': k, 'T': horizon, 'cycles': 0})
            continue
        update = np.array([r['update_ms'] for r in mine])
        raw = np.array([r['raw_ms'] for r in mine])
        used = np.array([r.get('samples_used', k) for r in mine])
        entry = {
            'K': k, 'T': horizon, 'cycles': len(mine),
            'update_ms_median': float(np.median(update)),
            'update_ms_p95': float(np.percentile(update, 95)),
            'update_ms_max': float(update.max()),
            'raw_ms_median': float(np.median(raw)),
            'efficiency': float(np.median(raw) / np.median(update)),
            'physics_rollout_fraction': float(np.mean([r['physics_rollouts'] / r.get(
                'samples_used', k) for r in mine])),
            'samples_median': float(np.median(used)), 'samples_min': int(used.min()),
            'samples_max': int(used.max()),
        }
        steps = float(sum(r.get('clone_steps', 0.0) for r in mine))
        engine = sum(r.get('engine_ms', 0.0) for r in mine)
        wall = sum(r['update_ms'] * r.get('workers', 1) for r in mine)
        if steps > 0 and engine > 0:
            entry.update(engine_us_per_clone_step=1e3 * engine / steps,
                         all_in_us_per_clone_step=1e3 * wall / steps,
                         physics_share=engine / wall)
        for key in ('robot_error', 'box_error'):
            measured = [r for r in mine if f'{key}_mean_m' in r]
            if measured:
                entry[f'{key}_mean_m'] = float(np.mean([r[f'{key}_mean_m'] for r in measured]))
                entry[f'{key}_max_m'] = float(max(r[f'{key}_max_m'] for r in measured))
        results.append(entry)
    return {'results': results}


def markdown_table(summary: dict) -> str:
    """Render the summary as a markdown table."""
    def num(r, key, form='.1f', scale=1.0):
        value = r.get(key)
        return '-' if value is None else format(scale * value, form)
    lines = ['| K | K used (median, min-max) | cycles | update median (ms) | p95 | max | '
             'raw median (ms) | physics share | engine (us / clone-step) | all-in | '
             'rollouts in pybullet | robot error mean / max (cm) | box error mean / max (cm) |',
             '| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |']
    for r in summary['results']:
        if not r.get('cycles'):
            lines.append(f'| {r["K"]} | - | 0 |' + ' - |' * 10)
            continue
        lines.append(
            f'| {r["K"]} | {r["samples_median"]:.0f} ({r["samples_min"]}-{r["samples_max"]}) | '
            f'{r["cycles"]} | {r["update_ms_median"]:.1f} | {r["update_ms_p95"]:.1f} | '
            f'{r["update_ms_max"]:.1f} | {r["raw_ms_median"]:.1f} | '
            f'{num(r, "physics_share", ".2f")} | {num(r, "engine_us_per_clone_step")} | '
            f'{num(r, "all_in_us_per_clone_step")} | '
            f'{100 * r["physics_rollout_fraction"]:.0f} % | '
            f'{num(r, "robot_error_mean_m", ".2f", 100)} / '
            f'{num(r, "robot_error_max_m", ".1f", 100)} | '
            f'{num(r, "box_error_mean_m", ".2f", 100)} / '
            f'{num(r, "box_error_max_m", ".1f", 100)} |')
    return '\n'.join(lines)
