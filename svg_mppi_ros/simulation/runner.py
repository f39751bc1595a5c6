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

from dataclasses import dataclass, replace
import logging
import math
import time
import zlib

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.monitoring.belief_state import BeliefState
from svg_mppi_ros.monitoring.beliefs import ESTIMATED, estimated_mark
from svg_mppi_ros.monitoring.estimator import MassEstimator
from svg_mppi_ros.monitoring.monitor import MonitorEvent, MovabilityMonitor
from svg_mppi_ros.monitoring.replanning import ESTIMATES_CHANGED, Replanner, ReplanSettings
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.controller import Controller, ControllerSettings, make_engine
from svg_mppi_ros.mppi.policy import NOMINAL_MASS
from svg_mppi_ros.mppi.rollout import RolloutEngine
from svg_mppi_ros.physics.planar import RobotModel
from svg_mppi_ros.planning import make_planner, Plan, PlannerSettings
from svg_mppi_ros.planning.retreat import plan_with_retreat
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.simulation.reality import perturbed_world, reality, room_seed
from svg_mppi_ros.simulation.recognition import Recognition
from svg_mppi_ros.simulation.runs import METHODS, PAPER_BINARY_MASS, PAPER_METHODS, PROTOCOLS, \
    RunResult, RunSettings, with_tau
from svg_mppi_ros.simulation.scenario import with_wrong_beliefs
from svg_mppi_ros.simulation.vicon import ViconModel
from svg_mppi_ros.simulation.worlds import make_simulator
from svg_mppi_ros.world import Movability, Pose2D, World

__all__ = ['METHODS', 'PROTOCOLS', 'RunResult', 'RunSettings', 'believed_world', 'with_tau',
           'run_closed_loop']


log = logging.getLogger(__name__)


def _plan(world: World, name: str, settings: PlannerSettings, seed: int,
          trail: FloatArray) -> tuple[Plan | None, float]:
    """Plan from the end of the robot's ``trail`` (n, 2), or back along it if need be."""
    planner = make_planner(name, settings, seed=seed)
    t0 = time.perf_counter()
    plan = plan_with_retreat(planner, world, trail)
    return plan, time.perf_counter() - t0


def believed_world(world: World, settings: RunSettings) -> World:
    """
    Return ``world`` as a run with ``settings`` believes it.

    With ``belief_noise`` or ``immovable_fraction`` the beliefs are made wrong
    (:func:`svg_mppi_ros.simulation.scenario.with_wrong_beliefs`), drawn from the run's seed
    and the world's name, so that every run of a room with the same settings believes the
    same; otherwise ``world`` itself. With ``believe_truth`` every belief is then the true
    mass.
    """
    if settings.belief_noise > 0.0 or settings.immovable_fraction > 0.0:
        world = with_wrong_beliefs(world, settings.belief_noise, settings.immovable_fraction,
                                   seed=zlib.crc32(f'{world.name}/{settings.seed}'.encode()),
                                   mass_threshold=settings.planner.mass_threshold)
    if settings.believe_truth:
        world = replace(world, obstacles=tuple(
            o if o.static or o.mass is None else replace(o, mass=o.simulated_mass)
            for o in world.obstacles))
    return world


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
    forgotten as well (:func:`svg_mppi_ros.monitoring.replanning.replan_after_mark`). Stops at the
    goal, at the timeout, when no path exists, or when the robot makes no progress for
    ``stuck_s``. Simulated time throughout.

    With ``belief_noise`` or ``immovable_fraction`` the world's beliefs are made wrong
    first, drawn from the run's seed and the world's name.
    """
    loop = _ClosedLoop(believed_world(world, settings), settings)
    if not loop.first_plan():
        return loop.no_path()
    loop.start(engine)
    try:
        for _ in range(int(round(settings.timeout_s / settings.mppi.dt))):
            if not loop.step():
                break
    finally:
        loop.close()
    return loop.result()


@dataclass(frozen=True, slots=True)
class _Seen:
    """What the nodes would see of the world: robot pose, obstacle poses, robot velocity."""

    robot: FloatArray
    obstacles: FloatArray
    velocity: FloatArray


class _ClosedLoop:
    """The steps of :func:`run_closed_loop`: plan, start, step (and replan), result."""

    def __init__(self, world: World, settings: RunSettings) -> None:
        self.world, self.settings = world, settings
        paper = settings.protocol == 'paper'
        self.planner_name, policy = (PAPER_METHODS if paper else METHODS)[settings.method]
        self.policy = Movability(settings.clones) if settings.clones else policy
        # The released benchmark replans SVG-MPPI only; its B-RRT clones push 1 kg boxes.
        self.replans = settings.replan and (not paper or settings.method == 'svg-mppi')
        self.nominal_mass = PAPER_BINARY_MASS if paper else NOMINAL_MASS
        # The world that is not the model (simulation.reality): the simulator steps the
        # perturbed world behind the platform model; everything else sees the motion
        # capture's poses of it and believes the world file.
        preset = reality(settings.reality)
        self.truth = perturbed_world(world, preset, settings.seed)
        sim = replace(settings.sim, engine=settings.world_engine or preset.engine,
                      platform=preset.platform or settings.sim.platform)
        self.sim = make_simulator(self.truth, sim)
        self.state = self.sim.state
        self.vicon = ViconModel(preset.vicon, len(world.obstacles),
                                room_seed(world, settings.seed, 'vicon'))
        self.start_obstacles = self.state.obstacles.copy()
        self.names = [o.name for o in world.obstacles]
        self.planner_time = 0.0
        self.trajectory = [self.state.robot.copy()]
        self.obstacle_trajectory = [self.state.obstacles.copy()]
        self.paths: list[FloatArray] = []
        self.events: list[MonitorEvent] = []
        self.forces: list[float] = []
        self.force_all = 0.0          # every body's |Fx| + |Fy|, summed over steps [N]
        self.force_paper = 0.0        # the same since the last replan
        self.reason, self.reached = 'timeout', False
        self.best_distance, self.best_t = math.inf, 0.0
        self.controller: Controller | None = None
        self.own_engine = False
        self.update_ms: list[float] = []
        # Beyond the paper (mass_estimation): the estimator and what it decided.
        self.threshold = settings.planner.mass_threshold
        self.estimator: MassEstimator | None = None
        if settings.mass_estimation:
            self.estimator = MassEstimator(
                world, settings.estimation,
                RobotModel(mass=world.robot.mass, size=world.robot.size), self.threshold)
        self.beliefs = BeliefState(world, settings.non_movable_mass, self.threshold,
                                   settings.estimation.immovable_probability)
        p = settings.planner
        self.replanner = Replanner(
            self.beliefs, ReplanSettings(settings.replan_hysteresis,
                                         settings.explore_probability, p.safety_margin,
                                         p.node_cost_scale),
            self._plan, None if self.estimator is None else self._p_light)
        self.trail = self.state.robot[None, :2]
        self.rng = np.random.default_rng(settings.seed + 1)
        self.estimation_ms: list[float] = []
        self.belief_history: list[tuple[float, str, float, float, float]] = []
        self.recognition = Recognition(self.truth, self.threshold,
                                       settings.monitor.contact_distance)
        self.seen = self._see(self.state, None)

    @property
    def plan(self) -> Plan | None:
        """Return the route followed."""
        return self.replanner.route

    def _plan(self, belief: World) -> Plan | None:
        plan, elapsed = _plan(belief, self.planner_name, self.settings.planner,
                              self.settings.seed, self.trail)
        self.planner_time += elapsed
        return plan

    def _p_light(self) -> dict[str, float]:
        return {n: 1.0 - b.p_above(self.threshold) for n, b in self.estimator.beliefs.items()}

    def _attempt(self, marked: World, explore: bool = True) -> Plan | None:
        plan = self.replanner.attempt(marked, explore)
        self._tell_offer()
        return plan

    def _tell_offer(self) -> None:
        offer = self.replanner.last_offer
        if offer:
            log.info('t=%.1f s: no path with these beliefs; trying boxes that may be light: '
                     '%s', self.state.t, ', '.join(
                         f'{n} ({mass:.0f} kg, p = {light:.2f} of under '
                         f'{self.threshold:.0f} kg)' for n, (mass, light) in offer.items()))

    def first_plan(self) -> bool:
        """Plan from the start; tell whether there is a path."""
        plan = self._attempt(self.beliefs.marked_world())
        if plan is not None:
            self.replanner.take(plan)
            self.paths.append(plan.path)
        return plan is not None

    def no_path(self) -> RunResult:
        """Return the result of a run that found no path to start with."""
        self.sim.close()
        return RunResult(world=self.world.name, method=self.settings.method, path_found=False,
                         planner_time_s=self.planner_time, reached=False, exec_time_s=0.0,
                         cumulative_force_kN=0.0, replans=0, pushes={}, reason='no path',
                         trajectory=self.state.robot[None].copy(),
                         obstacles_start=self.start_obstacles,
                         obstacles_end=self.start_obstacles.copy())

    def start(self, engine: RolloutEngine | None) -> None:
        """Build the controller (on ``engine``, or clones of its own) and the monitor."""
        s = self.settings
        self.own_engine = engine is None
        engine = engine or make_engine(s.mppi, self.world.robot, workers=1)
        self.controller = Controller(ControllerSettings(mppi=s.mppi, policy=self.policy,
                                                        goal_tolerance=s.goal_tolerance,
                                                        nominal_mass=self.nominal_mass),
                                     engine, self.threshold)
        # The monitor never names what the planner already believes immovable.
        self.monitor = MovabilityMonitor(s.monitor, s.planner.mass_threshold)
        if self.estimator is not None:
            self._observe(np.zeros(3))

    def _poses(self) -> dict[str, Pose2D]:
        return {n: Pose2D(*self.seen.obstacles[j]) for j, n in enumerate(self.names)}

    def _at_poses(self, belief: World) -> World:
        return belief.with_obstacle_poses(self._poses())

    def step(self) -> bool:
        """Take one control step: command, simulate, judge, replan; tell whether to go on."""
        obstacles = self._at_poses(self.beliefs.clone_view()).obstacles
        seen = self.seen
        command = self.controller.update(RobotState(seen.robot, seen.velocity), obstacles,
                                         self.plan.waypoints)
        self.update_ms.append(1000.0 * self.controller.last.seconds)
        if self.controller.last.reason == 'goal reached':
            self.reached, self.reason = True, 'goal reached'
            return False
        self.state = state = self.sim.step(command)
        self.seen = seen = self._see(state, seen)
        self.trajectory.append(state.robot.copy())
        self.obstacle_trajectory.append(state.obstacles.copy())
        self.forces.append(state.contact_force_norm)
        self.force_all += state.all_bodies_force
        self.force_paper += state.all_bodies_force
        distance = float(np.linalg.norm(state.robot[:2] - np.asarray(self.world.goal)))
        if distance < self.best_distance - 0.1:
            self.best_distance, self.best_t = distance, state.t
        elif state.t - self.best_t > self.settings.stuck_s:
            self.reason = 'stuck'
            return False
        self.recognition.touch(state, self.world.robot.size)
        changed = self._observe(command) if self.estimator is not None else []
        event = self.monitor.update(state.t, command, state.wheel_velocity, seen.robot,
                                    obstacles, self.world.robot.size[:2])
        if not self.replans:
            return True
        if event is not None:
            return self.replan(event)
        if not changed:
            return True
        mark = estimated_mark(state.t, self.estimator, self.beliefs.planner_view(),
                              set(self.beliefs.declared()), self.threshold)
        if mark is not None:
            log.info('t=%.1f s: %s', state.t, mark[1])
            return self.replan(mark[0], f'{ESTIMATED}: {mark[1]}')
        if self.replanner.cost_change(self._at_poses(self.beliefs.marked_world()),
                                      self.seen.robot[:2]) is not None:
            return self._replan_for_cost()
        return True

    def _see(self, state, before: _Seen | None) -> _Seen:
        """Return what the motion capture shows of ``state`` (the poses, the velocity)."""
        if self.vicon.settings.exact:
            return _Seen(state.robot, state.obstacles, state.velocity)
        touching = None
        if self.vicon.settings.occlusion_s > 0.0:
            touching = self.recognition.touching(state, self.world.robot.size)
        robot, obstacles = self.vicon.observe(state.t, state.robot, state.obstacles, touching)
        velocity = np.zeros(3)
        if before is not None:
            velocity = (robot - before.robot) / self.settings.mppi.dt
            velocity[2] = ((robot[2] - before.robot[2] + math.pi) % (2 * math.pi) - math.pi) \
                / self.settings.mppi.dt
        return _Seen(robot, obstacles, velocity)

    def _observe(self, command: FloatArray) -> list[str]:
        """Feed the estimator this cycle's poses: the motion capture's, or with noise added."""
        if not self.vicon.settings.exact:
            robot, poses = self.seen.robot, self.seen.obstacles
        else:
            sp, sy = self.settings.vicon_noise
            scale = np.array([sp, sp, sy])
            robot = self.state.robot + scale * self.rng.standard_normal(3)
            poses = self.state.obstacles + scale * self.rng.standard_normal(
                self.state.obstacles.shape)
        t0 = time.perf_counter()
        changed = self.estimator.observe(self.state.t, robot, poses, command)
        if changed:
            self.beliefs.set_estimates(self.estimator.summaries())
            self.estimation_ms.append(1000.0 * (time.perf_counter() - t0))
            for name in changed:
                b = self.estimator.beliefs[name]
                self.belief_history.append((self.state.t, name, b.most_probable(), *b.interval()))
        return changed

    def _replan_for_cost(self) -> bool:
        """Plan again with the estimates; keep the plan if none is found."""
        t = self.state.t
        self.trail = np.array(self.trajectory)[:, :2]
        plan = self.replanner.replan_for_cost(self._at_poses(self.beliefs.marked_world()))
        if plan is None:
            log.info("t=%.1f s: the estimates changed the route's cost; no other path, "
                     'keeping it', t)
            return True
        log.info("t=%.1f s: the estimates changed the route's push cost; planned again", t)
        self.events.append(MonitorEvent(t, ESTIMATES_CHANGED, 0.0, None, None))
        self.paths.append(plan.path)
        return True

    def replan(self, event: MonitorEvent, reason: str | None = None) -> bool:
        """Mark the obstacle the monitor named and plan again; False if no path is left."""
        s, t = self.settings, self.state.t
        self.events.append(event)
        if event.obstacle is not None:
            log.info('t=%.1f s: %s for %.1f s, %s is not movable (%.1f -> %.1f kg)',
                     event.t, event.condition, event.held_s, event.obstacle,
                     self.beliefs.marked_world().obstacle(event.obstacle).mass or math.nan,
                     s.non_movable_mass)
            self.recognition.marked(event.obstacle, t)
        self.trail = np.array(self.trajectory)[:, :2]
        plan = self.replanner.after_mark(
            event.obstacle, reason or event.condition, self._at_poses,
            tell=lambda why: log.info('t=%.1f s: no path; %s', t, why))
        self._tell_offer()
        if plan is None:
            self.reason = 'no path after replanning'
            return False
        if plan.lead_in:
            log.info('t=%.1f s: no path from here; back %.1f m along the trail first', t,
                     path_length(plan.path[:plan.lead_in + 1]))
        self.paths.append(plan.path)
        self.force_paper = 0.0            # the released benchmark's exec_net_forces = 0.0
        self.controller.mppi.reset()
        self.monitor.reset()
        self.best_distance, self.best_t = math.inf, t
        return True

    def close(self) -> None:
        """Stop the clones this run made, and the simulator."""
        if self.own_engine and self.controller is not None:
            self.controller.close()
        if self.estimator is not None:
            self.estimator.close()
        self.sim.close()

    def result(self) -> RunResult:
        """Return what the run did."""
        end = self.state.obstacles.copy()
        pushes = {n: float(np.linalg.norm(end[j, :2] - self.start_obstacles[j, :2]))
                  for j, n in enumerate(self.names) if not self.world.obstacles[j].static}
        return RunResult(
            world=self.world.name, method=self.settings.method, path_found=True,
            planner_time_s=self.planner_time, reached=self.reached, exec_time_s=self.state.t,
            cumulative_force_kN=float(np.sum(self.forces)) / 1000.0,
            replans=len(self.paths) - 1, pushes=pushes, reason=self.reason,
            trajectory=np.array(self.trajectory), obstacles_start=self.start_obstacles,
            obstacles_end=end, paths=tuple(self.paths), events=tuple(self.events),
            obstacle_trajectory=np.array(self.obstacle_trajectory),
            forces=np.array(self.forces), force_all_kN=self.force_all / 1000.0,
            force_paper_kN=self.force_paper / 1000.0,
            box_displacement_m=float(sum(pushes.values())), recognised_s=self.recognition.delays(),
            beliefs=self._beliefs(), belief_history=tuple(self.belief_history),
            update_ms_p95=_p95(self.update_ms), estimation_ms_p95=_p95(self.estimation_ms))

    def _beliefs(self) -> dict[str, list[float]]:
        if self.estimator is None:
            return {}
        return {n: [float(self.world.obstacle(n).simulated_mass), b.most_probable(), *b.interval(),
                    b.p_above(self.threshold), b.contact_s]
                for n, b in self.estimator.beliefs.items() if b.updates}


def _p95(values: list[float]) -> float:
    return float(np.percentile(values, 95)) if values else math.nan
