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
"""
A second world engine, MuJoCo: a world that is not the controller's clones.

The clones (and the pybullet simulator) are planar: each box slides on joints with a
velocity motor as its floor friction, stepped at 0.08 s. Here a box is a free body
resting on the floor under gravity, held by Coulomb friction at its contact patch
(elliptic cones), stepped at ``timestep`` (2 ms) with the command held between control
ticks. The robot is a holonomic base (x, y, yaw joints, no floor contact) whose wheel
loop is a PI velocity controller force-limited as
:class:`~svg_mppi_ros.physics.bodies.RobotModel` is, tracking the velocity the platform
controller model holds (or the command itself without one). Static obstacles and walls
are fixed geoms. Contact friction between bodies is 0.5 (the pybullet world's), with
the floor each box's own.

An optional dependency (``pip install svg_mppi_ros[sim]``): the nodes on the robot never
import it.
"""

from __future__ import annotations

import math

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.physics.bodies import RobotModel
from svg_mppi_ros.simulation.base_controller import PlatformController
from svg_mppi_ros.simulation.simulator import SimSettings, SimState
from svg_mppi_ros.world import World

__all__ = ['MujocoSimulator', 'TIMESTEP']

TIMESTEP = 0.002          # [s]: the contacts of 0.5 m boxes stay stable well below 5 ms
CONTACT_FRICTION = 0.5    # between bodies, as the pybullet world's lateral friction
TRACKING = 0.02           # the base's velocity loop: proportional time constant [s]
INTEGRAL = 0.05           # and integral time [s] (a wheel PID holds its speed under load)


def _mujoco():
    try:
        import mujoco
    except ImportError as missing:        # an optional dependency: say how to get it
        raise RuntimeError('the MuJoCo world needs the mujoco package: pip install '
                           "'svg_mppi_ros[sim]' (or mujoco, as pinned in constraints.txt)"
                           ) from missing
    return mujoco


def world_xml(world: World, robot: RobotModel, bumper_friction: float = CONTACT_FRICTION
              ) -> str:
    """
    Return the MJCF of ``world``: floor, walls and static boxes, free boxes, the base.

    ``bumper_friction`` 0 makes the base's contacts frictionless (a probe that pushes
    with its normal force only).
    """
    b = world.bounds
    size = max(b.x_max - b.x_min, b.y_max - b.y_min, 1.0) + 4.0
    parts = [f'<mujoco model="{_safe(world.name)}">',
             f'<option timestep="{TIMESTEP}" gravity="0 0 -9.81" cone="elliptic" '
             'integrator="implicitfast" noslip_iterations="10"/>',
             '<default><geom condim="3" solref="0.005 1"/></default>',
             '<worldbody>',
             # The floor: its friction is each box's (the box's geom wins: priority).
             f'<geom name="floor" type="plane" size="{size} {size} 0.1" friction="0 0 0" '
             'contype="1" conaffinity="1" priority="0"/>']
    for o in world.obstacles:
        hx, hy, hz = o.size[0] / 2, o.size[1] / 2, o.size[2] / 2
        quat = f'{math.cos(o.pose.yaw / 2)} 0 0 {math.sin(o.pose.yaw / 2)}'
        if o.static or o.simulated_mass is None:
            parts.append(f'<geom name="{_safe(o.name)}" type="box" size="{hx} {hy} {hz}" '
                         f'pos="{o.pose.x} {o.pose.y} {hz}" quat="{quat}" '
                         f'friction="{CONTACT_FRICTION} 0.005 0.0001" contype="2" '
                         'conaffinity="2" priority="2"/>')
            continue
        parts.append(f'<body name="{_safe(o.name)}" pos="{o.pose.x} {o.pose.y} {hz}" '
                     f'quat="{quat}"><freejoint/>'
                     f'<geom type="box" size="{hx} {hy} {hz}" mass="{o.simulated_mass}" '
                     f'friction="{o.friction} 0.005 0.0001" contype="3" conaffinity="3" '
                     'priority="1"/></body>')
    rx, ry, rz = robot.size[0] / 2, robot.size[1] / 2, robot.size[2] / 2
    parts.append(f'<body name="robot" pos="0 0 {rz + 0.005}">'
                 '<joint name="rx" type="slide" axis="1 0 0"/>'
                 '<joint name="ry" type="slide" axis="0 1 0"/>'
                 '<joint name="rw" type="hinge" axis="0 0 1"/>'
                 f'<geom name="robot" type="box" size="{rx} {ry} {rz}" mass="{robot.mass}" '
                 f'friction="{bumper_friction} 0.005 0.0001" contype="2" conaffinity="2" '
                 f'priority="2" condim="{3 if bumper_friction > 0 else 1}"/></body>')
    parts.append('</worldbody><actuator>')
    parts += [f'<motor joint="{j}" ctrllimited="true" ctrlrange="{-lim} {lim}"/>'
              for j, lim in (('rx', robot.max_force), ('ry', robot.max_force),
                             ('rw', robot.max_torque))]
    parts.append('</actuator></mujoco>')
    return '\n'.join(parts)


def _safe(name: str) -> str:
    return ''.join(c if c.isalnum() or c in '_-' else '_' for c in name)


class MujocoSimulator:
    """
    The world file in MuJoCo, driven by body-frame velocity commands: the Simulator's API.

    Uses each box's ``true_mass`` and friction; deterministic for the same inputs.
    """

    def __init__(self, world: World, settings: SimSettings = SimSettings(),
                 robot: RobotModel | None = None,
                 bumper_friction: float = CONTACT_FRICTION) -> None:
        mujoco = _mujoco()
        self._mj = mujoco
        self.world = world
        self.settings = settings
        self.robot_model = robot or RobotModel(mass=world.robot.mass, size=world.robot.size)
        xml = world_xml(world, self.robot_model, bumper_friction)
        self.model = mujoco.MjModel.from_xml_string(xml)
        self.data = mujoco.MjData(self.model)
        self.substeps = max(1, int(round(settings.dt / TIMESTEP)))
        self.platform = None if settings.platform is None else \
            PlatformController(settings.platform)
        start = world.robot.start
        self._joint = {n: self.model.joint(n).qposadr[0] for n in ('rx', 'ry', 'rw')}
        self._dof = {n: self.model.joint(n).dofadr[0] for n in ('rx', 'ry', 'rw')}
        self.data.qpos[[self._joint['rx'], self._joint['ry'], self._joint['rw']]] = \
            (start.x, start.y, start.yaw)
        self._robot_geom = self.model.geom('robot').id
        self._robot_body = self.model.body('robot').id
        self._boxes = [(j, o, self.model.body(_safe(o.name)).id)
                       for j, o in enumerate(world.obstacles)
                       if not (o.static or o.simulated_mass is None)]
        self._fixed_geoms = {self.model.geom(_safe(o.name)).id for o in world.obstacles
                             if o.static or o.simulated_mass is None}
        self._limits = np.array([self.robot_model.max_force, self.robot_model.max_force,
                                 self.robot_model.max_torque])
        self._gain = np.array([self.robot_model.mass, self.robot_model.mass,
                               self.robot_model.inertia]) / TRACKING
        self._integral = np.zeros(3)
        mujoco.mj_forward(self.model, self.data)
        for _ in range(int(0.2 / TIMESTEP)):            # let the boxes settle on the floor
            mujoco.mj_step(self.model, self.data)
        self.data.time = 0.0
        self.t = 0.0
        self._box_velocity = self._box_velocities()
        self._state = self._observe(np.zeros(3), np.zeros(3), np.zeros(3), 0.0)

    @property
    def state(self) -> SimState:
        """Return the latest state."""
        return self._state

    def step(self, command: FloatArray) -> SimState:
        """Apply body-frame velocity (vx, vy, wz) for ``dt`` (non-finite: zero)."""
        mujoco = self._mj
        cmd = np.asarray(command, dtype=float).reshape(3)
        if not np.all(np.isfinite(cmd)):
            cmd = np.zeros(3)
        if self.platform is not None:
            self.platform.command(self.t, cmd)
        force = np.zeros(3)
        saturated = np.zeros(3, dtype=bool)
        fixed = 0.0
        target = cmd
        for k in range(self.substeps):
            now = self.t + k * TIMESTEP
            if self.platform is not None:
                target = self.platform.mean_velocity(now + TIMESTEP)
            saturated |= self._drive(target)
            mujoco.mj_step(self.model, self.data)
            contact, on_fixed = self._contact_forces()
            force += contact / self.substeps
            fixed += on_fixed / self.substeps
        self.t += self.settings.dt
        self._state = self._observe(target, force, saturated, fixed)
        return self._state

    def _drive(self, target: FloatArray) -> FloatArray:
        """
        Set the base's forces for a body-frame velocity: a PI loop, force-limited.

        Return which world axes are at their limit (the wheels slip there).
        """
        yaw = self.data.qpos[self._joint['rw']]
        c, s = math.cos(yaw), math.sin(yaw)
        ref = np.array([c * target[0] - s * target[1], s * target[0] + c * target[1],
                        target[2]])
        qv = self.data.qvel
        error = ref - np.array([qv[self._dof['rx']], qv[self._dof['ry']], qv[self._dof['rw']]])
        # The integral only grows while the force is not at its limit (no wind-up).
        demand = self._gain * (error + self._integral / INTEGRAL)
        free = np.abs(demand) < self._limits
        self._integral = np.where(free, self._integral + error * TIMESTEP, self._integral)
        force = np.clip(self._gain * (error + self._integral / INTEGRAL), -self._limits,
                        self._limits)
        self.data.ctrl[:] = force
        return np.abs(force) >= 0.98 * self._limits

    def _contact_forces(self) -> tuple[FloatArray, float]:
        """Return (Fx, Fy, Mz) on the robot from its contacts, and |F| on fixed bodies."""
        mujoco = self._mj
        total = np.zeros(3)
        fixed = 0.0
        f6 = np.zeros(6)
        robot_xy = self.data.xpos[self._robot_body][:2]
        for i in range(self.data.ncon):
            con = self.data.contact[i]
            mujoco.mj_contactForce(self.model, self.data, i, f6)
            frame = np.asarray(con.frame).reshape(3, 3)
            world = frame.T @ f6[:3]              # the force on geom2, world frame
            g1, g2 = con.geom1, con.geom2
            if self._robot_geom in (g1, g2):
                on_robot = world if g2 == self._robot_geom else -world
                r = np.asarray(con.pos)[:2] - robot_xy
                total += (on_robot[0], on_robot[1], r[0] * on_robot[1] - r[1] * on_robot[0])
            if g1 in self._fixed_geoms or g2 in self._fixed_geoms:
                fixed += abs(world[0]) + abs(world[1])
        return total, fixed

    def _box_velocities(self) -> dict[str, tuple[float, float]]:
        """Return each box's planar velocity (its free joint's linear velocity, world)."""
        out = {}
        for _, o, b in self._boxes:
            dof = self.model.jnt_dofadr[self.model.body_jntadr[b]]
            out[o.name] = (float(self.data.qvel[dof]), float(self.data.qvel[dof + 1]))
        return out

    def _observe(self, command: FloatArray, force: FloatArray, saturated, fixed: float
                 ) -> SimState:
        q = self.data.qpos
        pose = np.array([q[self._joint['rx']], q[self._joint['ry']], q[self._joint['rw']]])
        qv = self.data.qvel
        velocity = np.array([qv[self._dof['rx']], qv[self._dof['ry']], qv[self._dof['rw']]])
        c, s = math.cos(pose[2]), math.sin(pose[2])
        body = np.array([c * velocity[0] + s * velocity[1], -s * velocity[0] + c * velocity[1],
                         velocity[2]])
        sat = np.asarray(saturated, bool)
        body_sat = np.array([sat[0] if abs(c) >= abs(s) else sat[1],
                             sat[1] if abs(c) >= abs(s) else sat[0], sat[2]])
        wheels = np.where(body_sat, command, body)
        obstacles = np.array([[o.pose.x, o.pose.y, o.pose.yaw] for o in self.world.obstacles],
                             float).reshape(-1, 3)
        for j, _, b in self._boxes:
            x, y = self.data.xpos[b][:2]
            w, _, _, z = self.data.xquat[b]
            obstacles[j] = (x, y, 2.0 * math.atan2(z, w))
        all_force = abs(force[0]) + abs(force[1]) + fixed
        velocities = self._box_velocities()
        for _, o, _ in self._boxes:
            vx, vy = velocities[o.name]
            ox, oy = self._box_velocity.get(o.name, (vx, vy))
            all_force += o.simulated_mass * (abs(vx - ox) + abs(vy - oy)) / self.settings.dt
        self._box_velocity = velocities
        return SimState(t=self.t, robot=pose, velocity=velocity, body_velocity=body,
                        wheel_velocity=wheels, obstacles=obstacles,
                        contact_force=np.asarray(force, float).copy(),
                        all_bodies_force=float(all_force))

    def close(self) -> None:
        """Nothing to release (MuJoCo frees the model with the object)."""
