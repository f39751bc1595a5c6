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
"""The floorless planar pybullet model: robot and boxes as 3-DOF bodies (docs/physics.md)."""

from __future__ import annotations

from dataclasses import replace
import math
import time
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.physics.bodies import BodySpec, GRAVITY, RobotModel
from svg_mppi_ros.physics.quiet import import_pybullet

pb = import_pybullet()

__all__ = ['BodySpec', 'CloneWorld', 'GRAVITY', 'RobotModel', 'SOLVER_ITERATIONS']

# Solver iterations of every pybullet world, simulator and clones alike: box-pushes-box
# chains are right to under 0.3 cm at 20 and 1.4-5 cm off at 10 (docs/physics.md).
SOLVER_ITERATIONS = 20
# The parking square of each clone, relative to its scene anchor, as fractions of the clone
# spacing (8 m to 32 m at 40 m): the scenes near the robot, some 6 m across, sit at the
# cell corners; slots are PARKING_PITCH apart, the robot's first.
PARKING_NEAR, PARKING_FAR = 0.2, 0.8
PARKING_PITCH = 2.0
ANCHOR_SLACK = 0.05


class CloneWorld:
    """
    K clones of one scene in one pybullet DIRECT client, stepped together.

    Every movable body is a floorless planar multibody (prismatic x, prismatic y,
    revolute yaw; gravity 0): box floor friction is a zero-target velocity motor with
    force mu m g, the robot a velocity motor limited to its force and torque. Fixed
    obstacles are static bodies (no joints, no solver rows). Clones sit on a grid far
    apart, so no collision filtering is needed; robots are chained into one simulation
    island by zero-force gear constraints, and boxes sleep after every reset (the two
    scaling fixes of docs/physics.md). Bodies are added and removed by name
    (:meth:`sync_bodies`), so a clone holds only the obstacles near the robot: every
    box is its own island, and Bullet scans every motor once per island. The contact
    force on the robot is read from the motor: F = m dv/dt - F_motor.
    The client is owned by this object and closed by :meth:`close`.
    """

    def __init__(self, count: int, robot: RobotModel = RobotModel(), dt: float = 0.08,
                 iterations: int = SOLVER_ITERATIONS, spacing: float = 40.0) -> None:
        if count < 1:
            raise ValueError(f'CloneWorld needs at least one clone, got {count}')
        self.count = count
        self.robot = robot
        self.dt = dt
        self.client = pb.connect(pb.DIRECT)
        c = self.client
        pb.setGravity(0, 0, 0, physicsClientId=c)
        pb.setPhysicsEngineParameter(fixedTimeStep=dt, numSubSteps=1,
                                     numSolverIterations=iterations, physicsClientId=c)
        side = int(math.ceil(math.sqrt(count)))
        self.offsets = np.array([[spacing * (k % side), spacing * (k // side)]
                                 for k in range(count)], dtype=float)
        robot_half = (robot.size[0] / 2, robot.size[1] / 2, robot.size[2] / 2)
        self.robot_ids = [self._planar(robot_half, robot.mass, self.offsets[k])
                          for k in range(count)]
        for k in range(count):
            pb.changeDynamics(self.robot_ids[k], -1,
                              activationState=pb.ACTIVATION_STATE_DISABLE_SLEEPING,
                              physicsClientId=c)
        for k in range(count - 1):
            gear = pb.createConstraint(self.robot_ids[k], 2, self.robot_ids[k + 1], 2,
                                       pb.JOINT_GEAR, [0, 0, 1], [0, 0, 0], [0, 0, 0],
                                       physicsClientId=c)
            pb.changeConstraint(gear, gearRatio=1.0, maxForce=0.0, physicsClientId=c)
        self.specs: dict[str, BodySpec] = {}
        self._uids: dict[str, list[int]] = {}
        self._slots: dict[str, int] = {}
        # Where unused robots and boxes wait: a square in the middle of each clone's cell,
        # PARKING_NEAR..PARKING_FAR from the scene's anchor on both axes, so no parked body
        # touches its own scene, another clone's scene or another clone's parked bodies.
        self.spacing = spacing
        self.anchor = (0.0, 0.0)
        # Where each static body was last put, per clone: moving it again is skipped.
        self._static_at: dict[tuple[str, int], tuple[float, float, float]] = {}
        self._prev_velocity = np.zeros((count, 3))
        self._yaw = np.zeros(count)
        # Wall time spent inside stepSimulation since the world was made [s].
        self.engine_seconds = 0.0

    @property
    def names(self) -> tuple[str, ...]:
        """Names of the obstacles in every clone, in insertion order."""
        return tuple(self.specs)

    # -- construction ---------------------------------------------------------------------

    def _planar(self, half: Sequence[float], mass: float, offset: FloatArray) -> int:
        c = self.client
        shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(half), physicsClientId=c)
        uid = pb.createMultiBody(
            baseMass=0, baseCollisionShapeIndex=-1,
            basePosition=[float(offset[0]), float(offset[1]), float(half[2])],
            linkMasses=[0, 0, mass], linkCollisionShapeIndices=[-1, -1, shape],
            linkVisualShapeIndices=[-1] * 3, linkPositions=[[0, 0, 0]] * 3,
            linkOrientations=[[0, 0, 0, 1]] * 3, linkInertialFramePositions=[[0, 0, 0]] * 3,
            linkInertialFrameOrientations=[[0, 0, 0, 1]] * 3, linkParentIndices=[0, 1, 2],
            linkJointTypes=[pb.JOINT_PRISMATIC, pb.JOINT_PRISMATIC, pb.JOINT_REVOLUTE],
            linkJointAxis=[[1, 0, 0], [0, 1, 0], [0, 0, 1]], physicsClientId=c)
        for link in range(3):
            pb.changeDynamics(uid, link, linearDamping=0, angularDamping=0, jointDamping=0,
                              physicsClientId=c)
        pb.changeDynamics(uid, 2, localInertiaDiagonal=_box_inertia(half, mass),
                          lateralFriction=0.5, physicsClientId=c)
        return uid

    def _add(self, spec: BodySpec) -> list[int]:
        c = self.client
        uids = []
        for k in range(self.count):
            if spec.fixed:
                shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=list(spec.half_extents),
                                                physicsClientId=c)
                ox, oy = self.offsets[k]
                # A static rigid body, not a fixed-base multibody: Bullet then skips it in
                # every per-multibody pass of a step (0.35 us less per body and clone-step).
                uid = pb.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape,
                                         basePosition=[ox, oy, spec.half_extents[2]],
                                         useMaximalCoordinates=True, physicsClientId=c)
            else:
                uid = self._planar(spec.half_extents, spec.mass, self.offsets[k])
                self._set_friction(uid, spec)
                pb.changeDynamics(uid, -1, activationState=pb.ACTIVATION_STATE_ENABLE_SLEEPING,
                                  physicsClientId=c)
                # A new box waits asleep in its own parking slot, not piled on the others.
                pb.resetJointStatesMultiDof(uid, [0, 1, 2], self._parking_spot(spec.name),
                                            [[0.0], [0.0], [0.0]], physicsClientId=c)
                pb.changeDynamics(uid, -1, activationState=pb.ACTIVATION_STATE_SLEEP,
                                  physicsClientId=c)
            uids.append(uid)
        return uids

    @property
    def robot_parking(self) -> tuple[float, float]:
        """Where every robot waits when its clone is unused (scene frame)."""
        return self._slot_position(0)

    def set_anchor(self, x: float, y: float) -> bool:
        """
        Keep the parking squares beside scene point (x, y).

        They move when (x, y) is farther than ``ANCHOR_SLACK`` x the spacing from the
        anchor on either axis. The anchor follows the robot, so its scene never reaches
        the parked bodies however far it drives; the slack keeps a hovering robot from
        moving them every cycle.

        :return: whether the anchor moved (the parked bodies must move too).
        """
        slack = ANCHOR_SLACK * self.spacing
        if max(abs(x - self.anchor[0]), abs(y - self.anchor[1])) <= slack:
            return False
        self.anchor = (x, y)
        return True

    def _slot_position(self, slot: int) -> tuple[float, float]:
        near = PARKING_NEAR * self.spacing
        per_row = int((PARKING_FAR - PARKING_NEAR) * self.spacing / PARKING_PITCH) + 1
        return (self.anchor[0] + near + PARKING_PITCH * (slot % per_row),
                self.anchor[1] + near + PARKING_PITCH * (slot // per_row))

    def _parking_spot(self, name: str) -> list[list[float]]:
        """Joint positions of ``name``'s parking slot (slots are reused after removal)."""
        if name not in self._slots:
            used = set(self._slots.values())
            self._slots[name] = next(s for s in range(1, len(used) + 2) if s not in used)
        x, y = self._slot_position(self._slots[name])
        return [[x], [y], [0.0]]

    def _set_friction(self, uid: int, spec: BodySpec) -> None:
        pb.setJointMotorControlArray(uid, [0, 1, 2], pb.VELOCITY_CONTROL,
                                     targetVelocities=[0, 0, 0],
                                     forces=list(spec.friction_forces),
                                     physicsClientId=self.client)

    def sync_bodies(self, specs: Sequence[BodySpec]) -> bool:
        """
        Make every clone hold exactly ``specs``: add, remove or update bodies by name.

        A mass change of a movable body is applied in place; a change of shape or of
        fixed/movable rebuilds that body. New bodies need :meth:`reset_bodies` next.

        :return: whether anything changed.
        """
        wanted = {s.name: s for s in specs}
        changed = False
        for name in list(self.specs):
            old, new = self.specs[name], wanted.get(name)
            if new is None or new.fixed != old.fixed or new.half_extents != old.half_extents:
                for uid in self._uids.pop(name):
                    pb.removeBody(uid, physicsClientId=self.client)
                del self.specs[name]
                self._slots.pop(name, None)
                for k in range(self.count):
                    self._static_at.pop((name, k), None)
                changed = True
            elif new != old:
                if not new.fixed:
                    for uid in self._uids[name]:
                        pb.changeDynamics(uid, 2, mass=new.mass,
                                          localInertiaDiagonal=_box_inertia(new.half_extents,
                                                                            new.mass),
                                          physicsClientId=self.client)
                        self._set_friction(uid, new)
                self.specs[name] = new
                changed = True
        for name, spec in wanted.items():
            if name not in self.specs:
                self._uids[name] = self._add(spec)
                self.specs[name] = spec
                changed = True
        return changed

    # -- state ----------------------------------------------------------------------------

    def set_dt(self, dt: float) -> None:
        """Step ``dt`` seconds from now on (a measured control period, say)."""
        if dt != self.dt:
            pb.setPhysicsEngineParameter(fixedTimeStep=dt, physicsClientId=self.client)
            self.dt = dt

    def set_clone_masses(self, name: str, masses: Sequence[float]) -> None:
        """
        Give movable body ``name`` another mass in every clone: ``masses[k]`` in clone k.

        Its floor friction follows (mu m g). The next :meth:`sync_bodies` sets one mass
        in every clone again, whatever its spec says.
        """
        spec = self.specs[name]
        if spec.fixed:
            raise ValueError(f'{name} is fixed; only a movable body has a mass to set')
        if len(masses) != self.count:
            raise ValueError(f'set_clone_masses({name!r}) needs {self.count} masses, '
                             f'got {len(masses)}')
        for uid, mass in zip(self._uids[name], masses):
            one = replace(spec, mass=float(mass))
            pb.changeDynamics(uid, 2, mass=one.mass,
                              localInertiaDiagonal=_box_inertia(spec.half_extents, one.mass),
                              physicsClientId=self.client)
            self._set_friction(uid, one)
        self.specs[name] = replace(spec, mass=math.nan)     # never equal: resynced next time

    def reset_moving(self, name: str, pose: Sequence[float], velocity: Sequence[float]) -> None:
        """
        Put movable body ``name`` at ``pose`` moving at world ``velocity``, in every clone.

        A body at rest is put to sleep (it wakes when touched), a moving one woken.
        """
        if self.specs[name].fixed:
            raise ValueError(f'{name} is fixed; only a movable body can be set moving')
        c = self.client
        x, y, yaw = (float(v) for v in pose)
        vx, vy, wz = (float(v) for v in velocity)
        state = (pb.ACTIVATION_STATE_WAKE_UP if (vx, vy, wz) != (0.0, 0.0, 0.0)
                 else pb.ACTIVATION_STATE_SLEEP)
        for uid in self._uids[name]:
            pb.resetJointStatesMultiDof(uid, [0, 1, 2], [[x], [y], [yaw]],
                                        [[vx], [vy], [wz]], physicsClientId=c)
            pb.changeDynamics(uid, -1, activationState=state, physicsClientId=c)

    def park(self, name: str) -> None:
        """Send movable body ``name`` to its parking slot, asleep, in every clone."""
        spot = self._parking_spot(name)
        for uid in self._uids[name]:
            pb.resetJointStatesMultiDof(uid, [0, 1, 2], spot, [[0.0], [0.0], [0.0]],
                                        physicsClientId=self.client)
            pb.changeDynamics(uid, -1, activationState=pb.ACTIVATION_STATE_SLEEP,
                              physicsClientId=self.client)

    def poses_of(self, name: str) -> FloatArray:
        """Return movable body ``name``'s pose (x, y, yaw) in every clone, shape (K, 3)."""
        read = pb.getJointStates
        rows = [[j[0] for j in read(uid, [0, 1, 2], physicsClientId=self.client)]
                for uid in self._uids[name]]
        return np.array(rows, dtype=float)

    def reset_bodies(self, poses: dict[str, tuple[float, float, float]],
                     clones: Sequence[int] | None = None) -> None:
        """
        Put the named obstacles at rest at ``poses`` (scene frame) in ``clones`` (all).

        Movable boxes are put to sleep; they wake when something touches them.
        """
        c = self.client
        for name, (x, y, yaw) in poses.items():
            uids = self._uids[name]
            fixed = self.specs[name].fixed
            orientation = pb.getQuaternionFromEuler([0.0, 0.0, yaw]) if fixed else None
            for k in (range(self.count) if clones is None else clones):
                uid = uids[k]
                if fixed:
                    if self._static_at.get((name, k)) == (x, y, yaw):
                        continue                # a static body stays where it was put
                    ox, oy = self.offsets[k]
                    pb.resetBasePositionAndOrientation(
                        uid, [ox + x, oy + y, self.specs[name].half_extents[2]], orientation,
                        physicsClientId=c)
                    self._static_at[(name, k)] = (x, y, yaw)
                else:
                    pb.resetJointStatesMultiDof(uid, [0, 1, 2], [[x], [y], [yaw]],
                                                [[0.0], [0.0], [0.0]], physicsClientId=c)
                    pb.changeDynamics(uid, -1, activationState=pb.ACTIVATION_STATE_SLEEP,
                                      physicsClientId=c)

    def place_bodies(self, clones: Sequence[int], names: Sequence[str], poses: FloatArray,
                     placed: NDArray[np.bool_]) -> None:
        """
        Put obstacles at rest, each clone with its own selection.

        Body ``j`` goes to ``poses[j]`` in clone ``clones[m]`` where ``placed[m, j]``, and
        otherwise to its own parking slot far from everything, where it sleeps and
        touches nothing.
        """
        c = self.client
        reset = pb.resetJointStatesMultiDof
        sleep = pb.changeDynamics
        zero = [[0.0], [0.0], [0.0]]
        joints = [0, 1, 2]
        for j, name in enumerate(names):
            if self.specs[name].fixed:
                # Static obstacles stay everywhere: they cost no solver rows.
                self.reset_bodies({name: tuple(poses[j])}, clones)
                continue
            uids = self._uids[name]
            x, y, yaw = (float(v) for v in poses[j])
            here = [[x], [y], [yaw]]
            away = self._parking_spot(name)
            for m, k in enumerate(clones):
                reset(uids[k], joints, here if placed[m, j] else away, zero, physicsClientId=c)
                sleep(uids[k], -1, activationState=pb.ACTIVATION_STATE_SLEEP,
                      physicsClientId=c)

    def reset_robots(self, clones: Sequence[int], poses: FloatArray,
                     velocities: FloatArray) -> None:
        """Put the robots of ``clones`` at ``poses`` (M, 3) moving at world ``velocities``."""
        c = self.client
        for k, (x, y, yaw), (vx, vy, wz) in zip(clones, poses.tolist(), velocities.tolist()):
            pb.resetJointStatesMultiDof(self.robot_ids[k], [0, 1, 2], [[x], [y], [yaw]],
                                        [[vx], [vy], [wz]], physicsClientId=c)
            self._prev_velocity[k] = (vx, vy, wz)
            self._yaw[k] = yaw

    def hold(self, clones: Sequence[int]) -> None:
        """Command the robots of ``clones`` to stand still (until their next command)."""
        m = self.robot
        for k in clones:
            pb.setJointMotorControlArray(self.robot_ids[k], (0, 1, 2), pb.VELOCITY_CONTROL,
                                         targetVelocities=(0.0, 0.0, 0.0),
                                         forces=(m.max_force, m.max_force, m.max_torque),
                                         physicsClientId=self.client)

    def body_poses(self, clone: int) -> dict[str, tuple[float, float, float]]:
        """Return every obstacle's pose in one clone (scene frame)."""
        out = {}
        for name, uids in self._uids.items():
            uid = uids[clone]
            if self.specs[name].fixed:
                pos, orn = pb.getBasePositionAndOrientation(uid, physicsClientId=self.client)
                yaw = pb.getEulerFromQuaternion(orn)[2]
                ox, oy = self.offsets[clone]
                out[name] = (pos[0] - ox, pos[1] - oy, yaw)
            else:
                js = pb.getJointStates(uid, [0, 1, 2], physicsClientId=self.client)
                out[name] = (js[0][0], js[1][0], js[2][0])
        return out

    def body_velocities(self, clone: int) -> dict[str, tuple[float, float]]:
        """Return the planar velocity (vx, vy) of every movable obstacle in one clone."""
        out = {}
        for name, uids in self._uids.items():
            if not self.specs[name].fixed:
                jx, jy = pb.getJointStates(uids[clone], [0, 1], physicsClientId=self.client)
                out[name] = (jx[1], jy[1])
        return out

    def fixed_contact_forces(self, clone: int) -> dict[str, tuple[float, float]]:
        """
        Return the planar contact force (Fx, Fy) [N] on every fixed obstacle in one clone.

        The sum over its contact points of the normal force along the normal (pointing
        from the other body to it) and both friction forces, from the last step.
        """
        out = {}
        for name, uids in self._uids.items():
            if not self.specs[name].fixed:
                continue
            fx = fy = 0.0
            for p in pb.getContactPoints(bodyA=uids[clone], physicsClientId=self.client):
                # p[7]: normal on B (from B to A); p[9]: normal force; p[10..13]: friction.
                sign = 1.0 if p[1] == uids[clone] else -1.0
                fx += sign * (p[9] * p[7][0] + p[10] * p[11][0] + p[12] * p[13][0])
                fy += sign * (p[9] * p[7][1] + p[10] * p[11][1] + p[12] * p[13][1])
            out[name] = (fx, fy)
        return out

    def step(self, commands: FloatArray, clones: Sequence[int] | None = None
             ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """
        Advance the world by dt with body-frame velocity ``commands`` (M, 3).

        The command is turned into world axes with the yaw of the previous step (the
        joints are world-aligned), as a velocity-controlled base does.

        :param clones: which clones the commands are for (default all, M = K); the other
            robots keep their last command.
        :return: robot poses (M, 3), world velocities (M, 3), contact force on the robot
            (M, 3: Fx, Fy [N], torque [N m]) and motor force/torque (M, 3).
        """
        c = self.client
        idx = list(range(self.count)) if clones is None else list(clones)
        m = self.robot
        limits = (m.max_force, m.max_force, m.max_torque)
        yaw = self._yaw[idx]
        cos, sin = np.cos(yaw), np.sin(yaw)
        vx = (cos * commands[:, 0] - sin * commands[:, 1]).tolist()
        vy = (sin * commands[:, 0] + cos * commands[:, 1]).tolist()
        wz = commands[:, 2].tolist()
        ids = self.robot_ids
        control = pb.setJointMotorControlArray
        velocity_mode = pb.VELOCITY_CONTROL
        joints = (0, 1, 2)
        for n, k in enumerate(idx):
            control(ids[k], joints, velocity_mode, targetVelocities=(vx[n], vy[n], wz[n]),
                    forces=limits, physicsClientId=c)
        t0 = time.perf_counter()
        pb.stepSimulation(physicsClientId=c)
        self.engine_seconds += time.perf_counter() - t0
        read = pb.getJointStates
        rows = []
        for k in idx:
            jx, jy, jz = read(ids[k], joints, physicsClientId=c)
            rows.append((jx[0], jy[0], jz[0], jx[1], jy[1], jz[1], jx[3], jy[3], jz[3]))
        raw = np.array(rows)
        poses, vel, motor = raw[:, 0:3], raw[:, 3:6], raw[:, 6:9]
        inertia = np.array([m.mass, m.mass, m.inertia])
        force = inertia * (vel - self._prev_velocity[idx]) / self.dt - motor
        self._prev_velocity[idx] = vel
        self._yaw[idx] = poses[:, 2]
        return poses, vel, force, motor

    def close(self) -> None:
        """Disconnect the pybullet client."""
        if getattr(self, 'client', -1) >= 0:
            try:
                pb.disconnect(physicsClientId=self.client)
            except pb.error:
                pass
            self.client = -1

    def __del__(self) -> None:
        self.close()


def _box_inertia(half: Sequence[float], mass: float) -> list[float]:
    hx, hy, hz = half
    return [mass * (4 * hy * hy + 4 * hz * hz) / 12, mass * (4 * hx * hx + 4 * hz * hz) / 12,
            mass * (4 * hx * hx + 4 * hy * hy) / 12]
