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
"""The simulated world: the Dingo and the boxes of a world file, with their true masses."""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.physics.planar import BodySpec, CloneWorld, RobotModel, SOLVER_ITERATIONS
from svg_mppi_ros.simulation.base_controller import PlatformController, PlatformSettings
from svg_mppi_ros.world import World

__all__ = ['SimSettings', 'SimState', 'Simulator', 'WORLD_ENGINES']

WORLD_ENGINES = ('pybullet', 'mujoco')


@dataclass(frozen=True, slots=True)
class SimSettings:
    """
    How the simulator differs from the controller's rollouts (it is not their twin).

    :param dt: step [s] (the control period, 1 / 12.5 Hz).
    :param iterations: solver iterations (20, as the clones; box chains need about 20).
    :param friction_noise: relative std of a per-box friction perturbation.
    :param mass_noise: relative std of a per-box mass perturbation.
    :param seed: seed of those perturbations.
    :param platform: the platform controller model the command passes through (the
        base tracks the velocity it holds, averaged over each step); ``None``: the
        command drives the base at once, as in the clones.
    :param engine: ``pybullet`` (the clones' planar model) or ``mujoco`` (free boxes on a
        floor, simulation.mujoco_world; an optional dependency).
    """

    dt: float = 0.08
    iterations: int = SOLVER_ITERATIONS
    friction_noise: float = 0.0
    mass_noise: float = 0.0
    seed: int = 0
    platform: PlatformSettings | None = None
    engine: str = 'pybullet'


@dataclass(frozen=True, slots=True)
class SimState:
    """
    What the world looks like after a step.

    :param robot: pose (x, y, yaw), scene frame.
    :param velocity: world-frame velocity (vx, vy, wz) of the base.
    :param body_velocity: the same in the robot's frame.
    :param wheel_velocity: body-frame twist the wheel encoders report (what /odom
        carries): equal to ``body_velocity``, except on an axis where the base pushes at
        its force limit, where the wheels slip and report the commanded speed.
    :param obstacles: pose of every obstacle in world order, shape (N, 3).
    :param contact_force: force (Fx, Fy) [N] and torque [N m] obstacles exert on the robot.
    :param all_bodies_force: the released benchmark's force of this step (the authors'
        ``get_net_forces``): over every rigid body, robot, boxes and fixed obstacles,
        |Fx| + |Fy| of its net contact force [N]. A box's floor friction is a contact
        there, so its net contact force is m a; a fixed obstacle's is what presses on it.
    """

    t: float
    robot: FloatArray
    velocity: FloatArray
    body_velocity: FloatArray
    wheel_velocity: FloatArray
    obstacles: FloatArray
    contact_force: FloatArray
    all_bodies_force: float = 0.0

    @property
    def contact_force_norm(self) -> float:
        """Magnitude of the planar contact force on the robot [N]."""
        return float(math.hypot(self.contact_force[0], self.contact_force[1]))


class Simulator:
    """
    The world file as a pybullet world, driven by body-frame velocity commands.

    Uses ``true_mass`` (the belief ``mass`` when there is none), the same planar model as
    the rollouts (:class:`CloneWorld` with one clone) and as many solver iterations.
    Deterministic: the same world, settings and commands give the same states.
    """

    def __init__(self, world: World, settings: SimSettings = SimSettings(),
                 robot: RobotModel | None = None) -> None:
        self.world = world
        self.settings = settings
        self.robot_model = robot or RobotModel(mass=world.robot.mass, size=world.robot.size)
        rng = np.random.default_rng(settings.seed)
        specs = []
        for o in world.obstacles:
            mass = o.simulated_mass
            fixed = o.static or mass is None
            friction = o.friction
            if not fixed:
                mass = mass * max(0.1, 1.0 + settings.mass_noise * rng.standard_normal())
                friction = friction * max(0.0, 1.0 + settings.friction_noise
                                          * rng.standard_normal())
            specs.append(BodySpec(o.name, (o.size[0] / 2, o.size[1] / 2, o.size[2] / 2),
                                  mass if mass is not None else 1.0, friction, fixed))
        self.specs = tuple(specs)
        self._world = CloneWorld(1, self.robot_model, settings.dt, settings.iterations)
        self._world.sync_bodies(specs)
        self._world.reset_bodies({o.name: (o.pose.x, o.pose.y, o.pose.yaw)
                                  for o in world.obstacles})
        start = world.robot.start
        self._world.reset_robots([0], np.array([[start.x, start.y, start.yaw]]), np.zeros((1, 3)))
        self.t = 0.0
        self.platform = None if settings.platform is None else \
            PlatformController(settings.platform)
        self._masses = {sp.name: sp.mass for sp in specs if not sp.fixed}
        self._box_velocity = self._world.body_velocities(0)
        self._state = self._observe(np.array([start.x, start.y, start.yaw]), np.zeros(3),
                                    np.zeros(3), np.zeros(3), np.zeros(3))

    @property
    def state(self) -> SimState:
        """Return the latest state."""
        return self._state

    def step(self, command: FloatArray) -> SimState:
        """
        Apply body-frame velocity (vx, vy, wz) for one step of ``dt`` seconds.

        Non-finite commands are treated as zero (a real base's driver refuses them).
        """
        cmd = np.asarray(command, dtype=float).reshape(3)
        if not np.all(np.isfinite(cmd)):
            cmd = np.zeros(3)
        if self.platform is not None:
            self.platform.command(self.t, cmd)
            cmd = self.platform.mean_velocity(self.t + self.settings.dt)
        poses, vel, force, motor = self._world.step(cmd[None])
        self.t += self.settings.dt
        self._state = self._observe(poses[0], vel[0], force[0], motor[0], cmd)
        self._state = replace(self._state, all_bodies_force=self._all_bodies_force(force[0]))
        return self._state

    def _all_bodies_force(self, robot_force: FloatArray) -> float:
        """|Fx| + |Fy| of the net contact force on every body, summed (SimState)."""
        total = abs(float(robot_force[0])) + abs(float(robot_force[1]))
        velocity = self._world.body_velocities(0)
        for name, (vx, vy) in velocity.items():
            ox, oy = self._box_velocity.get(name, (vx, vy))
            total += self._masses[name] * (abs(vx - ox) + abs(vy - oy)) / self.settings.dt
        self._box_velocity = velocity
        for fx, fy in self._world.fixed_contact_forces(0).values():
            total += abs(fx) + abs(fy)
        return total

    def _observe(self, pose: FloatArray, velocity: FloatArray, force: FloatArray,
                 motor: FloatArray, command: FloatArray) -> SimState:
        c, s = math.cos(pose[2]), math.sin(pose[2])
        body = np.array([c * velocity[0] + s * velocity[1], -s * velocity[0] + c * velocity[1],
                         velocity[2]])
        limits = np.array([self.robot_model.max_force, self.robot_model.max_force,
                           self.robot_model.max_torque])
        saturated = np.abs(motor) >= 0.98 * limits
        # World-axis saturation, judged per body axis by the axis' main world component.
        body_sat = np.array([saturated[0] if abs(c) >= abs(s) else saturated[1],
                             saturated[1] if abs(c) >= abs(s) else saturated[0], saturated[2]])
        wheels = np.where(body_sat, command, body)
        names = [o.name for o in self.world.obstacles]
        poses = self._world.body_poses(0)
        obstacles = np.array([poses[n] for n in names]).reshape(-1, 3)
        return SimState(t=self.t, robot=np.asarray(pose, float).copy(),
                        velocity=np.asarray(velocity, float).copy(), body_velocity=body,
                        wheel_velocity=wheels, obstacles=obstacles,
                        contact_force=np.asarray(force, float).copy())

    def close(self) -> None:
        """Release the physics client."""
        self._world.close()
