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
"""The closed loop: planner, controller, simulator and movability monitor in lockstep."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import logging
import math
import time

import numpy as np

from svg_mppi_ros.controller import Controller, ControllerSettings, make_engine
from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.monitor import beliefs_to_try, marks_of, MonitorEvent, MonitorSettings, \
    MovabilityMonitor
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.mppi.rollout import RolloutEngine
from svg_mppi_ros.planning import FALLBACK_MARGIN, make_planner, Plan, PlannerSettings
from svg_mppi_ros.planning.retreat import plan_with_retreat
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.sim import SimSettings, Simulator
from svg_mppi_ros.world import Movability, Pose2D, World

__all__ = ['METHODS', 'RunResult', 'RunSettings', 'run_closed_loop']

log = logging.getLogger(__name__)

# Each method of the paper's Table I: its planner and the movability its clones see.
METHODS = {
    'svg-mppi': ('svg', Movability.CONTINUOUS),
    'nvg-mppi': ('nvg', Movability.NONE),
    'bvg-mppi': ('bvg', Movability.BINARY),
    'rrt-mppi': ('rrt', Movability.BINARY),
}


@dataclass(frozen=True, slots=True)
class RunSettings:
    """
    One closed-loop run.

    :param replan: act on the movability monitor (mark the obstacle, plan again).
    :param timeout_s: simulated time limit [s].
    :param stuck_s: end early when the distance to the goal has not shrunk by 0.1 m for
        this long [s] (the run counts as failed, labelled ``stuck``).
    :param non_movable_mass: believed mass given to an obstacle the monitor names [kg].
    :param planner: the global planner's numbers (r, threshold, and the fallback margin
        tried where r finds no path, ``FALLBACK_MARGIN`` (0.26 m) by default).
    :param clones: how the controller's clones see masses, a :class:`Movability` value,
        for ablations (a method's planner with another method's controller); ``''``: the
        method's own.
    """

    method: str = 'svg-mppi'
    replan: bool = True
    monitor: MonitorSettings = field(default_factory=MonitorSettings)
    timeout_s: float = 300.0
    stuck_s: float = 90.0
    seed: int = 0
    mppi: MPPISettings = field(default_factory=MPPISettings)
    sim: SimSettings = field(default_factory=SimSettings)
    non_movable_mass: float = 1000.0
    goal_tolerance: float = 0.30
    planner: PlannerSettings = field(
        default_factory=lambda: PlannerSettings(fallback_margin=FALLBACK_MARGIN))
    clones: str = ''

    def __post_init__(self) -> None:
        if self.method not in METHODS:
            raise ValueError(f'unknown method {self.method!r}; expected one of '
                             f'{", ".join(METHODS)}')
        policies = [p.value for p in Movability]
        if self.clones and self.clones not in policies:
            raise ValueError(f'unknown clone policy {self.clones!r}; expected one of '
                             f'{", ".join(policies)} (or empty: the method\'s own)')


@dataclass(frozen=True, slots=True)
class RunResult:
    """
    What a run did (JSON-friendly via :meth:`summary`).

    :param trajectory: robot poses (N, 3), one per control step, start included.
    :param obstacles_start: obstacle poses at the start (M, 3); ``obstacles_end`` at the end.
    :param obstacle_trajectory: obstacle poses at every step (N, M, 3), for animations.
    :param forces: contact force magnitude on the robot after each control step [N],
        shape (N - 1,); their sum / 1000 is ``cumulative_force_kN``.
    :param paths: every path planned (the first, then one per replan).
    """

    world: str
    method: str
    path_found: bool
    planner_time_s: float
    reached: bool
    exec_time_s: float
    cumulative_force_kN: float
    replans: int
    pushes: dict[str, float]
    reason: str
    trajectory: FloatArray
    obstacles_start: FloatArray
    obstacles_end: FloatArray
    paths: tuple[FloatArray, ...] = ()
    events: tuple[MonitorEvent, ...] = ()
    obstacle_trajectory: FloatArray | None = None
    forces: FloatArray | None = None

    def summary(self) -> dict[str, object]:
        """Return the result without its arrays (for JSON)."""
        return {'world': self.world, 'method': self.method, 'path_found': self.path_found,
                'planner_time_s': self.planner_time_s, 'reached': self.reached,
                'exec_time_s': self.exec_time_s,
                'cumulative_force_kN': self.cumulative_force_kN, 'replans': self.replans,
                'pushes': self.pushes, 'reason': self.reason,
                'events': [{'t': e.t, 'condition': e.condition, 'held_s': e.held_s,
                            'obstacle': e.obstacle} for e in self.events]}


def _plan(world: World, name: str, settings: PlannerSettings, seed: int,
          trail: FloatArray) -> tuple[Plan | None, float]:
    """Plan from the end of the robot's ``trail`` (n, 2), or back along it if need be."""
    planner = make_planner(name, settings, seed=seed)
    t0 = time.perf_counter()
    plan = plan_with_retreat(planner, world, trail)
    return plan, time.perf_counter() - t0


def run_closed_loop(world: World, settings: RunSettings = RunSettings(),
                    engine: RolloutEngine | None = None) -> RunResult:
    """
    Drive the simulated robot to the goal with the chosen method.

    Plans once at the start and again whenever the monitor fires (if ``replan``), from
    the current poses, after setting the named obstacle's believed mass to
    ``non_movable_mass``. Each belief tried plans from where the robot stands or, if no
    path leaves from there, from a point up to 6 m back along its own trail (the plan
    retraces the trail to it, :func:`svg_mppi_ros.planning.retreat.plan_with_retreat`).
    If the mark leaves no path, one earlier mark at a time is undone (oldest first), then
    the obstacle stays movable, and if there is still none, every earlier mark is
    forgotten as well (:func:`svg_mppi_ros.monitor.beliefs_to_try`). Stops at the goal,
    at the timeout, when no path exists, or when the robot makes no progress for
    ``stuck_s``. Simulated time throughout.
    """
    planner_name, policy = METHODS[settings.method]
    policy = Movability(settings.clones) if settings.clones else policy
    sim = Simulator(world, settings.sim)
    belief = world
    state = sim.state
    start_obstacles = state.obstacles.copy()
    names = [o.name for o in world.obstacles]
    plan, planner_time = _plan(belief, planner_name, settings.planner, settings.seed,
                               state.robot[None, :2])
    if plan is None:
        sim.close()
        return RunResult(world.name, settings.method, False, planner_time, False, 0.0, 0.0, 0,
                         {}, 'no path', state.robot[None].copy(), start_obstacles,
                         start_obstacles.copy())
    own_engine = engine is None
    engine = engine or make_engine(settings.mppi, world.robot, workers=1)
    controller = Controller(ControllerSettings(mppi=settings.mppi, policy=policy,
                                               goal_tolerance=settings.goal_tolerance), engine)
    # The monitor never names what the planner already believes immovable.
    monitor = MovabilityMonitor(replace(settings.monitor,
                                        mass_threshold=settings.planner.mass_threshold))
    trajectory = [state.robot.copy()]
    obstacle_trajectory = [state.obstacles.copy()]
    paths = [plan.path]
    events: list[MonitorEvent] = []
    marks: list[str] = []      # obstacles believed immovable now, oldest mark first
    forces: list[float] = []
    reason = 'timeout'
    reached = False
    best_distance = math.inf
    best_t = 0.0
    steps = int(round(settings.timeout_s / settings.mppi.dt))
    try:
        for _ in range(steps):
            obstacles = belief.with_obstacle_poses(
                {n: Pose2D(*state.obstacles[j]) for j, n in enumerate(names)}).obstacles
            command = controller.update(RobotState(state.robot, state.velocity), obstacles,
                                        plan.waypoints)
            if controller.last.reason == 'goal reached':
                reached, reason = True, 'goal reached'
                break
            state = sim.step(command)
            trajectory.append(state.robot.copy())
            obstacle_trajectory.append(state.obstacles.copy())
            forces.append(state.contact_force_norm)
            distance = float(np.linalg.norm(state.robot[:2] - np.asarray(world.goal)))
            if distance < best_distance - 0.1:
                best_distance, best_t = distance, state.t
            elif state.t - best_t > settings.stuck_s:
                reason = 'stuck'
                break
            event = monitor.update(state.t, command, state.wheel_velocity, state.robot,
                                   obstacles, world.robot.size[:2])
            if event is None or not settings.replan:
                continue
            events.append(event)
            before = belief
            earlier = [n for n in marks if n != event.obstacle]
            if event.obstacle is not None:
                log.info('t=%.1f s: %s for %.1f s, %s is not movable (%.1f -> %.1f kg)',
                         event.t, event.condition, event.held_s, event.obstacle,
                         belief.obstacle(event.obstacle).mass or math.nan,
                         settings.non_movable_mass)
                belief = belief.with_obstacle_mass(event.obstacle, settings.non_movable_mass)
            poses = {n: Pose2D(*state.obstacles[j]) for j, n in enumerate(names)}
            trail = np.array(trajectory)[:, :2]
            new_plan = None
            for k, (belief, why) in enumerate(beliefs_to_try(belief, before, world, earlier)):
                if k:
                    log.info('t=%.1f s: no path; %s', state.t, why)
                new_plan, dt_plan = _plan(belief.with_obstacle_poses(poses), planner_name,
                                          settings.planner, settings.seed, trail)
                planner_time += dt_plan
                if new_plan is not None:
                    break
            if new_plan is None:
                reason = 'no path after replanning'
                break
            named = [event.obstacle] if event.obstacle else []
            marks = marks_of(belief, world, marks + named)
            if new_plan.lead_in:
                log.info('t=%.1f s: no path from here; back %.1f m along the trail first',
                         state.t, path_length(new_plan.path[:new_plan.lead_in + 1]))
            plan = new_plan
            paths.append(plan.path)
            controller.mppi.reset()
            monitor.reset()
            best_distance, best_t = math.inf, state.t
    finally:
        if own_engine:
            controller.close()
        sim.close()
    end = state.obstacles.copy()
    pushes = {n: float(np.linalg.norm(end[j, :2] - start_obstacles[j, :2]))
              for j, n in enumerate(names) if not world.obstacles[j].static}
    return RunResult(world.name, settings.method, True, planner_time, reached, state.t,
                     float(np.sum(forces)) / 1000.0, len(paths) - 1, pushes, reason,
                     np.array(trajectory), start_obstacles, end, tuple(paths), tuple(events),
                     np.array(obstacle_trajectory), np.array(forces))


def with_tau(settings: RunSettings, tau_replan: float) -> RunSettings:
    """Return ``settings`` with another replan timer."""
    return replace(settings, monitor=replace(settings.monitor, tau_replan=tau_replan))
