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
"""The local controller: MPPI over pybullet clones along the planner's waypoints."""

from __future__ import annotations

from dataclasses import dataclass, field
import logging
import time
from typing import Sequence

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.anytime import AnytimeSettings, SampleBudget
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.clones import PhysicsRollouts
from svg_mppi_ros.mppi.optimizer import MPPI, MPPIResult, MPPISettings
from svg_mppi_ros.mppi.policy import NOMINAL_MASS, scene_bodies
from svg_mppi_ros.mppi.rollout import RolloutEngine
from svg_mppi_ros.mppi.workers import ParallelRollouts
from svg_mppi_ros.physics.planar import RobotModel
from svg_mppi_ros.settings import GOAL_TOLERANCE_SPEC, setting
from svg_mppi_ros.world import BoxObstacle, GOAL_TOLERANCE, MASS_THRESHOLD, Movability, Robot

__all__ = ['Controller', 'ControllerOutput', 'ControllerSettings', 'make_engine']

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class ControllerSettings:
    """
    Controller parameters: MPPI's, when the goal is reached, the clones' movability.

    ``anytime`` lets K follow the measured update times (``mppi.samples`` is where it
    starts); ``None`` keeps K fixed, as offline runs must to give the same result on
    every machine.
    """

    mppi: MPPISettings = field(default_factory=MPPISettings)
    goal_tolerance: float = setting(GOAL_TOLERANCE, spec=GOAL_TOLERANCE_SPEC)
    policy: Movability = Movability.CONTINUOUS     # continuous: SVG-MPPI's clones
    nominal_mass: float = setting(NOMINAL_MASS, 'Mass of every movable box under the '
                                  'binary policy.', unit='kg', low=0.1, high=1000.0)
    anytime: AnytimeSettings | None = None


@dataclass(frozen=True, slots=True)
class ControllerOutput:
    """What one update decided, and why."""

    command: FloatArray
    reason: str
    result: MPPIResult | None = None
    samples: int = 0          # K of this update (0 when MPPI did not run)
    seconds: float = 0.0      # wall time of the MPPI update

    @property
    def best_rollout(self) -> FloatArray | None:
        """Poses (T + 1, 3) of the highest-weight rollout, for visualisation."""
        if self.result is None:
            return None
        return self.result.batch.states[self.result.best]

    @property
    def sampled_rollouts(self) -> FloatArray | None:
        """Poses (K, T + 1, 3) of every sampled rollout (contact-free where pruned)."""
        return None if self.result is None else self.result.states


def make_engine(settings: MPPISettings, robot: Robot | None = None,
                workers: int = 2) -> RolloutEngine:
    """
    Build the rollout engine: pybullet clones of ``robot`` on ``workers`` processes.

    The one way an engine is made (controller, runner, nodes, benchmarks): the clones
    follow ``settings`` (samples, horizon, dt, solver iterations) and the world's robot
    (its mass and footprint; the Dingo-O when ``None``). ``workers`` 1 keeps the clones
    in this process.
    """
    robot = robot if robot is not None else Robot()
    model = RobotModel(mass=robot.mass, size=robot.size)
    if workers > 1:
        return ParallelRollouts(settings.samples, settings.horizon, settings.dt, model,
                                settings.physics_iterations, workers=workers)
    return PhysicsRollouts(settings.samples, settings.horizon, settings.dt, model,
                           settings.physics_iterations)


class Controller:
    """
    ``update(state, obstacles, waypoints) -> (vx, vy, wz)``, body frame.

    Zero command, with the reason in :attr:`last`, when the state is not finite, there are
    no waypoints, or the robot is within ``goal_tolerance`` of the last waypoint.
    """

    def __init__(self, settings: ControllerSettings = ControllerSettings(),
                 engine: RolloutEngine | None = None,
                 mass_threshold: float = MASS_THRESHOLD) -> None:
        self.settings = settings
        self.mass_threshold = mass_threshold      # the planner's; the binary policy's line
        self.engine = engine if engine is not None else make_engine(settings.mppi)
        self.mppi = MPPI(settings.mppi, self.engine)
        self.budget = self._budget(settings)
        self.last = ControllerOutput(np.zeros(3), 'not started')

    def _budget(self, settings: ControllerSettings) -> SampleBudget | None:
        if settings.anytime is None:
            return None
        budget = SampleBudget(settings.anytime.capped(self.engine.samples),
                              settings.mppi.samples)
        self.mppi.set_samples(budget.samples)
        return budget

    def configure(self, settings: ControllerSettings) -> None:
        """Adopt new weights, sample count (up to the engine's) or policy; keep the warm start."""
        self.mppi.configure(settings.mppi)
        if settings.anytime != self.settings.anytime:
            self.budget = self._budget(settings)
        elif self.budget is not None:
            self.mppi.set_samples(self.budget.samples)
        self.settings = settings

    def update(self, state: RobotState, obstacles: Sequence[BoxObstacle],
               waypoints: FloatArray) -> FloatArray:
        """
        Compute the next body-frame velocity command.

        :param state: estimated robot pose and world velocity.
        :param obstacles: obstacles at their current poses with believed masses.
        :param waypoints: the global plan's waypoints (n, 2).
        """
        zero = np.zeros(3)
        waypoints = np.asarray(waypoints, float).reshape(-1, 2)
        if not state.is_finite():
            return self._stop(f'robot state is not finite: pose {state.pose.tolist()}, '
                              f'velocity {state.velocity.tolist()}')
        if len(waypoints) == 0:
            return self._stop('no waypoints')
        if not np.all(np.isfinite(waypoints)):
            return self._stop('waypoints are not finite')
        for o in obstacles:
            if not np.all(np.isfinite([o.pose.x, o.pose.y, o.pose.yaw])):
                return self._stop(f'obstacle {o.name} pose is not finite')
        if np.linalg.norm(state.pose[:2] - waypoints[-1]) <= self.settings.goal_tolerance:
            self.mppi.reset()
            self.last = ControllerOutput(zero, 'goal reached')
            return zero
        scene = scene_bodies(obstacles, self.settings.policy, self.mass_threshold,
                             self.settings.nominal_mass)
        samples = self.mppi.settings.samples
        t0 = time.perf_counter()
        result = self.mppi.step(state, waypoints, scene)
        seconds = time.perf_counter() - t0
        if self.budget is not None:
            self.mppi.set_samples(self.budget.record(samples, seconds))
        command = result.command
        if not np.all(np.isfinite(command)):
            self.mppi.reset()
            return self._stop('MPPI produced a non-finite command')
        self.last = ControllerOutput(command, 'tracking', result, samples, seconds)
        return command

    def _stop(self, reason: str) -> FloatArray:
        log.warning('zero command: %s', reason)
        self.last = ControllerOutput(np.zeros(3), reason)
        return np.zeros(3)

    def close(self) -> None:
        """Release the rollout engine (worker processes, physics clients)."""
        self.engine.close()
