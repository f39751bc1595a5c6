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
"""The mass estimator: each cycle replayed in pybullet clones, one per candidate mass."""

from __future__ import annotations

from collections import deque
from dataclasses import replace
import math
import time

import numpy as np
from shapely.geometry import Polygon
from svg_mppi_ros.geometry import box_corners, FloatArray, obstacle_corners
from svg_mppi_ros.monitoring.estimation import EstimationSettings, MassBelief, MassEstimate
from svg_mppi_ros.physics.planar import BodySpec, CloneWorld, RobotModel
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD, World

__all__ = ['MassEstimator']


def _wrap(angle: FloatArray) -> FloatArray:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _spec(o: BoxObstacle, mass: float) -> BodySpec:
    return BodySpec(o.name, (o.size[0] / 2, o.size[1] / 2, o.size[2] / 2), mass, o.friction,
                    o.static or o.mass is None)


class MassEstimator:
    """
    One :class:`MassBelief` per movable box of ``world``, fed by observed cycles.

    Call :meth:`observe` once per control cycle with the time, the robot's pose, every
    obstacle's pose (the world's order) and the command executed since the last call.
    Velocities come from pose differences, as the Vicon gives them. Each box that touched
    the robot, or moved, over the last cycle is replayed: its clones start from the poses
    and velocities of the cycle's start, step once with the executed command, and each
    candidate mass is weighed by the Gaussian likelihood of the observed end poses of
    robot and box (``position_noise``, ``yaw_noise``). Other obstacles near the box or
    the robot are in the replay, movable ones at their current estimate.

    :param world: the boxes' sizes, frictions and believed masses (the priors' centres).
    :param mass_threshold: the planner's: a box at or above it is immovable [kg].
    """

    def __init__(self, world: World, settings: EstimationSettings = EstimationSettings(),
                 robot: RobotModel | None = None,
                 mass_threshold: float = MASS_THRESHOLD) -> None:
        self.world = world
        self.settings = settings
        self.mass_threshold = float(mass_threshold)
        self.robot = robot or RobotModel(mass=world.robot.mass, size=world.robot.size)
        self.obstacles = world.obstacles
        self.beliefs = {o.name: MassBelief(o.name, o.mass, settings, mass_threshold)
                        for o in world.obstacles
                        if not o.static and o.mass is not None}
        self._count = max((len(b.log_masses) for b in self.beliefs.values()), default=1)
        self._clones: CloneWorld | None = None
        self._kept: dict[str, BodySpec] = {}     # every body the clones hold
        self._staged: set[str] = set()           # the ones in the scene now
        self._history: deque[tuple[float, FloatArray, FloatArray]] = deque(maxlen=2)
        self.seconds = 0.0              # wall time of the replays [s]
        self.replays = 0                # boxes replayed, over all cycles
        self.cycles = 0                 # cycles with at least one replay

    def estimate(self, name: str) -> float:
        """Return the mass the clones use for ``name``: the posterior MAP [kg]."""
        return self.beliefs[name].most_probable()

    def estimates(self) -> dict[str, float]:
        """Return the MAP mass of every box with a belief [kg]."""
        return {n: b.most_probable() for n, b in self.beliefs.items()}

    def summaries(self) -> dict[str, MassEstimate]:
        """Return every replayed box's :class:`MassEstimate` (untouched ones are left out)."""
        return {n: b.summary() for n, b in self.beliefs.items() if b.updates}

    def immovable(self) -> list[str]:
        """
        Return the boxes probably at or above the threshold that the robot cannot move.

        Probably: ``immovable_probability``; cannot move: :meth:`MassBelief.stalled`.
        """
        s = self.settings
        return [n for n, b in self.beliefs.items()
                if b.updates and b.p_above(self.mass_threshold) >= s.immovable_probability
                and b.stalled()]

    def reset_history(self) -> None:
        """Forget the last observations (after a gap, or a jump in the poses)."""
        self._history.clear()

    def observe(self, t: float, robot_pose: FloatArray, poses: FloatArray,
                command: FloatArray) -> list[str]:
        """
        Feed one cycle; return the boxes whose belief it changed.

        :param t: time of the observation [s].
        :param robot_pose: robot (x, y, yaw) at ``t``.
        :param poses: every obstacle's (x, y, yaw) at ``t``, shape (M, 3), world order.
        :param command: body-frame (vx, vy, wz) executed from the last observation to ``t``.
        """
        robot_pose = np.asarray(robot_pose, float).reshape(3)
        poses = np.asarray(poses, float).reshape(len(self.obstacles), 3)
        command = np.asarray(command, float).reshape(3)
        history = self._history
        if not (np.all(np.isfinite(robot_pose)) and np.all(np.isfinite(poses))):
            history.clear()
            return []
        updated: list[str] = []
        if len(history) == 2 and np.all(np.isfinite(command)):
            (t0, r0, p0), (t1, r1, p1) = history
            dt, dt_before = t - t1, t1 - t0
            if 0.0 < dt <= self.settings.max_dt and 0.0 < dt_before <= self.settings.max_dt:
                updated = self._replay(dt, (r1 - r0, p1 - p0, dt_before),
                                       (r1, p1), (robot_pose, poses), command, t1)
        history.append((float(t), robot_pose.copy(), poses.copy()))
        return updated

    # -- the replay -----------------------------------------------------------------------

    def _candidates(self, robot: FloatArray, poses: FloatArray, after: FloatArray,
                    velocities: FloatArray, dt: float
                    ) -> tuple[list[int], Polygon, list[Polygon]]:
        s = self.settings
        size = self.world.robot.size
        footprint = Polygon(box_corners(robot[0], robot[1], robot[2], size[0], size[1]))
        shapes = [Polygon(obstacle_corners(replace(o, pose=type(o.pose)(*poses[j]))))
                  for j, o in enumerate(self.obstacles)]
        moved = np.linalg.norm(after[:, :2] - poses[:, :2], axis=1)
        moving = np.linalg.norm(velocities[:, :2], axis=1) * dt
        out = []
        for j, o in enumerate(self.obstacles):
            if o.name not in self.beliefs:
                continue
            if (moved[j] > s.motion_threshold or moving[j] > s.motion_threshold
                    or footprint.distance(shapes[j]) <= s.contact_distance):
                out.append(j)
        return out, footprint, shapes

    def _replay(self, dt: float, deltas: tuple[FloatArray, FloatArray, float],
                start: tuple[FloatArray, FloatArray], end: tuple[FloatArray, FloatArray],
                command: FloatArray, t_start: float) -> list[str]:
        s = self.settings
        robot0, poses0 = start
        robot1, poses1 = end
        d_robot, d_poses, dt_before = deltas
        robot_velocity = np.array([d_robot[0], d_robot[1], _wrap(d_robot[2])]) / dt_before
        velocities = np.column_stack([d_poses[:, :2], _wrap(d_poses[:, 2])]) / dt_before
        candidates, footprint, shapes = self._candidates(robot0, poses0, poses1, velocities, dt)
        if not candidates:
            return []
        t_wall = time.perf_counter()
        clones = self._world()
        clones.set_dt(dt)
        n = self._count
        robots = list(range(n))
        updated = []
        for j in candidates:
            box = self.obstacles[j]
            belief = self.beliefs[box.name]
            near = [k for k in range(len(self.obstacles)) if k != j and (
                shapes[k].distance(shapes[j]) <= s.neighbour_distance
                or shapes[k].distance(footprint) <= s.neighbour_distance)]
            rows = [j] + near
            self._stage(clones, box, near)
            masses = belief.masses
            clones.set_clone_masses(box.name, np.concatenate(
                [masses, np.full(n - len(masses), masses[-1])]))
            fixed = {}
            for r in rows:
                o = self.obstacles[r]
                if clones.specs[o.name].fixed:
                    fixed[o.name] = tuple(poses0[r])
                else:
                    clones.reset_moving(o.name, poses0[r], velocities[r])
            clones.reset_bodies(fixed)
            clones.reset_robots(robots, np.repeat(robot0[None], n, axis=0),
                                np.repeat(robot_velocity[None], n, axis=0))
            predicted, _, _, _ = clones.step(np.repeat(command[None], n, axis=0))
            m = len(masses)
            box_predicted = clones.poses_of(box.name)[:m]
            err_pos = (np.sum((predicted[:m, :2] - robot1[:2]) ** 2, axis=1)
                       + np.sum((box_predicted[:, :2] - poses1[j, :2]) ** 2, axis=1))
            err_yaw = (_wrap(predicted[:m, 2] - robot1[2]) ** 2
                       + _wrap(box_predicted[:, 2] - poses1[j, 2]) ** 2)
            ll = -0.5 * (err_pos / s.position_noise ** 2 + err_yaw / s.yaw_noise ** 2)
            belief.update(ll)
            if belief.threshold_index >= 0:
                belief.weigh_stall(t_start, float(ll[-1] - ll[belief.threshold_index]))
            if footprint.distance(shapes[j]) <= s.contact_distance:
                belief.contact_s += dt
                if belief.first_contact is None:
                    belief.first_contact = t_start
            updated.append(box.name)
            self.replays += 1
        self.cycles += 1
        self.seconds += time.perf_counter() - t_wall
        return updated

    def _stage(self, clones: CloneWorld, box: BoxObstacle, near: list[int]) -> None:
        """
        Make the clones hold ``box`` and its ``near`` neighbours, and park the rest.

        Bodies are added once and kept (adding one to every clone costs milliseconds):
        a movable body not needed now waits in its parking slot, a static one where it
        is (it costs no solver rows), so the set of bodies only grows.
        """
        wanted = {box.name: _spec(box, float(self.beliefs[box.name].masses[0]))}
        for k in near:
            o = self.obstacles[k]
            wanted[o.name] = _spec(o, self._neighbour_mass(o))
        specs = dict(self._kept)
        specs.update(wanted)
        clones.sync_bodies(list(specs.values()))
        self._kept = specs
        # In the order the bodies were added, not a set's: a set of names iterates in an
        # order that changes with every process (string hashing), and so would the
        # clones' physics, by the last bit, and a run with it.
        for name in [n for n in specs if n in self._staged and n not in wanted]:
            if not clones.specs[name].fixed:
                clones.park(name)
        self._staged = set(wanted)

    def _neighbour_mass(self, o: BoxObstacle) -> float:
        belief = self.beliefs.get(o.name)
        return belief.most_probable() if belief is not None else (o.mass or 1.0)

    def _world(self) -> CloneWorld:
        if self._clones is None:
            self._clones = CloneWorld(self._count, self.robot, 0.08)
        return self._clones

    def close(self) -> None:
        """Release the replay's physics client."""
        if self._clones is not None:
            self._clones.close()
            self._clones = None
