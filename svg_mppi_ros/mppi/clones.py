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
"""The local engine: every rollout that needs physics stepped in pybullet clones here."""

from __future__ import annotations

import math
import time
from typing import Sequence

import numpy as np
from numpy.typing import NDArray
from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import PhysicsBudget, RobotState, RolloutBatch
from svg_mppi_ros.mppi.rollout import SceneBody
from svg_mppi_ros.mppi.screening import BodySelector, ContactScreen, near_bodies, Screened
from svg_mppi_ros.physics.groups import CloneGroups
from svg_mppi_ros.physics.planar import RobotModel, SOLVER_ITERATIONS

__all__ = ['PhysicsRollouts']


class PhysicsRollouts:
    """
    Rollouts over pybullet clones of the scene near the robot, in this process.

    Each rollout is integrated kinematically (exact in free space); only rollouts that
    come within contact distance of a body are handed to a clone, from the step where
    that happens. The clones hold only bodies within ``reach`` of the robot (a 2 s
    horizon cannot touch the others); they are added and removed as the robot moves.
    """

    def __init__(self, samples: int, horizon: int, dt: float = 0.08,
                 robot: RobotModel = RobotModel(), iterations: int = SOLVER_ITERATIONS,
                 max_speed: float = 0.4 * math.sqrt(2.0), reach: float | None = None) -> None:
        self.samples, self.horizon, self.dt = samples, horizon, dt
        self.robot = robot
        self.world = CloneGroups(samples, robot, dt, iterations)
        self.screen = ContactScreen(robot, dt, max_speed)
        self.reach = reach if reach is not None else (
            max_speed * horizon * dt + self.screen.inflation + 0.2)
        self.selector = BodySelector()
        # The last batch's physics: (seconds in stepSimulation, seconds simulating).
        self.timing = (0.0, 0.0)
        self._dirty: set[int] = set(range(samples))
        self._park(sorted(self._dirty))

    def _park(self, clones: Sequence[int], bodies: bool = True) -> None:
        """Move the robots (and, with ``bodies``, the movable boxes) of ``clones`` away."""
        if not clones:
            return
        poses = np.tile([*self.world.robot_parking, 0.0], (len(clones), 1))
        self.world.reset_robots(clones, poses, np.zeros((len(clones), 3)))
        self.world.hold(clones)
        # Boxes a finished rollout pushed may still be awake and touching: park them too.
        movable = [n for n, s in self.world.specs.items() if not s.fixed]
        if movable and bodies:
            self.world.place_bodies(clones, movable, np.zeros((len(movable), 3)),
                                    np.zeros((len(clones), len(movable)), dtype=bool))
        self._dirty.difference_update(clones)

    def prepare(self, start: RobotState, scene: Sequence[SceneBody]) -> list[SceneBody]:
        """Sync the clones with every body near the robot; return those bodies."""
        near = near_bodies(scene, start.pose, self.reach)
        self.world.sync_bodies([b.spec for b in near])
        return near

    def rollout(self, start: RobotState, controls: FloatArray, scene: Sequence[SceneBody],
                budget: PhysicsBudget | None = None) -> RolloutBatch:
        screened = Screened.of(self, start, controls, scene, budget)
        self.world.sync_bodies([b.spec for b in screened.held])
        states, world = screened.states, screened.world        # continued in place
        forces = np.zeros(controls.shape[:2])
        ends = np.zeros((len(screened.contact), len(screened.held), 3))
        self.simulate(start, controls, states, world, forces, screened.contact,
                      screened.first[screened.contact], screened.held, screened.placement(),
                      ends)
        return screened.batch(controls, states, world, forces, ends, self.horizon)

    def simulate(self, start: RobotState, controls: FloatArray, states: FloatArray,
                 world: FloatArray, forces: FloatArray, rollouts: NDArray[np.intp],
                 first: NDArray[np.intp], bodies: Sequence[SceneBody],
                 placed: NDArray[np.bool_] | None = None,
                 ends: FloatArray | None = None) -> None:
        """
        Continue ``rollouts`` in pybullet from step ``first``, writing into the arrays.

        ``states`` and ``world`` hold the kinematic prediction on entry and the physical
        one on exit for these rollouts; ``forces`` gets their contact force magnitudes.
        ``placed`` (rollouts x bodies) says which bodies each clone holds (default: all);
        ``ends`` (rollouts x bodies x 3), if given, gets each body's final pose.
        """
        engine0, t0 = self.world.engine_seconds, time.perf_counter()
        try:
            self._simulate(start, controls, states, world, forces, rollouts, first, bodies,
                           placed, ends)
        finally:
            self.timing = (self.world.engine_seconds - engine0, time.perf_counter() - t0)

    def _simulate(self, start: RobotState, controls: FloatArray, states: FloatArray,
                  world: FloatArray, forces: FloatArray, rollouts: NDArray[np.intp],
                  first: NDArray[np.intp], bodies: Sequence[SceneBody],
                  placed: NDArray[np.bool_] | None, ends: FloatArray | None) -> None:
        m = len(rollouts)
        if self.world.set_anchor(float(start.pose[0]), float(start.pose[1])):
            self._dirty = set(range(self.samples))       # every parked body moves along
        self._park(sorted(self._dirty - set(range(m))))
        if m == 0:
            return
        if m > self.samples:
            raise ValueError(f'{m} rollouts for {self.samples} clones')
        clones = np.arange(m)
        if placed is None:
            placed = np.ones((m, len(bodies)), dtype=bool)
        names = [b.spec.name for b in bodies]
        starts = np.array([b.pose for b in bodies], dtype=float).reshape(-1, 3)
        self.world.place_bodies(clones.tolist(), names, starts, placed)
        self._park(clones.tolist(), bodies=False)
        self._dirty.update(clones.tolist())
        for s in range(int(first.min()), self.horizon):
            starting = np.nonzero(first == s)[0]
            if len(starting):
                r = rollouts[starting]
                vel = world[r, s - 1] if s > 0 else np.tile(start.velocity, (len(r), 1))
                self.world.reset_robots(clones[starting].tolist(), states[r, s], vel)
            active = np.nonzero(first <= s)[0]
            r = rollouts[active]
            poses, vel, force, _ = self.world.step(controls[r, s], clones[active].tolist())
            states[r, s + 1] = poses
            world[r, s] = vel
            forces[r, s] = np.hypot(force[:, 0], force[:, 1])
        if ends is not None:
            for i in range(m):
                final = self.world.body_poses(i)
                for j, name in enumerate(names):
                    ends[i, j] = final[name] if placed[i, j] else starts[j]

    def raw_rollout(self, start: RobotState, controls: FloatArray,
                    scene: Sequence[SceneBody]) -> None:
        """
        Step every rollout in pybullet from step 0 with nothing else.

        The benchmark's reference for the cost of the physics alone: reset, then K x T
        clone-steps with commands in and states out, no screening, no costs. It uses the
        bodies the clones hold now (those the last :meth:`rollout` chose), every one placed.
        """
        poses = {b.spec.name: b.pose for b in scene}
        n = min(len(controls), self.samples)
        clones = list(range(n))
        self.world.reset_bodies({name: poses[name] for name in self.world.names}, clones)
        self.world.reset_robots(clones, np.tile(start.pose, (n, 1)),
                                np.tile(start.velocity, (n, 1)))
        self._dirty.update(clones)
        for s in range(self.horizon):
            self.world.step(controls[:n, s], clones)

    def close(self) -> None:
        """Release the pybullet client."""
        self.world.close()
