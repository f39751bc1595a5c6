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
"""Rollout data: the robot's state and a batch of predicted trajectories, as arrays."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray

__all__ = ['BodyOutcome', 'MARGIN_ALL', 'PhysicsBudget',
           'RobotState', 'RolloutBatch', 'body_to_world',
           'integrate_kinematic', 'select_for_physics']


@dataclass(frozen=True, slots=True)
class RobotState:
    """
    The robot's estimated state.

    :param pose: (x, y, yaw) in the world frame.
    :param velocity: world-frame velocity (vx, vy, wz).
    """

    pose: FloatArray
    velocity: FloatArray

    @classmethod
    def at(cls, x: float, y: float, yaw: float = 0.0) -> RobotState:
        return cls(np.array([x, y, yaw], float), np.zeros(3))

    def is_finite(self) -> bool:
        return bool(np.all(np.isfinite(self.pose)) and np.all(np.isfinite(self.velocity)))


@dataclass(frozen=True, slots=True)
class BodyOutcome:
    """
    The movable bodies near the robot: where they start and where each rollout leaves them.

    :param start: poses at the start, shape (B, 3).
    :param end: poses after the horizon per rollout, shape (K, B, 3) (the start pose for a
        rollout that never touched them).
    :param half_extents: half the footprint's sides (along the body's x and y) [m],
        shape (B, 2).
    """

    start: FloatArray
    end: FloatArray
    half_extents: FloatArray

    @property
    def radius(self) -> FloatArray:
        """Circumscribed radius of each footprint [m], shape (B,)."""
        return np.hypot(self.half_extents[:, 0], self.half_extents[:, 1])

    def subset(self, index: NDArray[np.intp]) -> BodyOutcome:
        """Return the outcome of rollouts ``index`` only."""
        return BodyOutcome(self.start, self.end[index], self.half_extents)


@dataclass(frozen=True, slots=True)
class RolloutBatch:
    """
    K rollouts of T steps.

    :param controls: commanded body-frame velocities, shape (K, T, 3).
    :param states: poses (x, y, yaw), shape (K, T + 1, 3); ``states[:, 0]`` is the start.
    :param velocities: body-frame velocity reached in each step, shape (K, T, 3).
    :param forces: contact force magnitude on the robot in each step [N], shape (K, T).
    :param physics_steps: how many steps of each rollout pybullet computed, shape (K,)
        (the others were contact-free and integrated exactly in numpy).
    :param valid: whether each rollout was predicted (False: it would touch a body but
        fell outside the physics budget, so its states are contact-free and wrong).
    :param bodies: where the movable bodies near the robot end up in each rollout, or
        ``None`` from an engine without physics.
    """

    controls: FloatArray
    states: FloatArray
    velocities: FloatArray
    forces: FloatArray
    physics_steps: FloatArray
    valid: NDArray[np.bool_] | None = None
    bodies: BodyOutcome | None = None

    def subset(self, index: NDArray[np.intp]) -> RolloutBatch:
        """Return the rollouts ``index`` only."""
        valid = None if self.valid is None else self.valid[index]
        bodies = None if self.bodies is None else self.bodies.subset(index)
        return RolloutBatch(self.controls[index], self.states[index], self.velocities[index],
                            self.forces[index], self.physics_steps[index], valid, bodies)

    @property
    def samples(self) -> int:
        return self.controls.shape[0]

    @property
    def horizon(self) -> int:
        return self.controls.shape[1]


def body_to_world(yaw: FloatArray, body: FloatArray) -> FloatArray:
    """Rotate body-frame velocities (..., 3) by ``yaw`` (...) into world axes."""
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * body[..., 0] - s * body[..., 1], s * body[..., 0] + c * body[..., 1],
                     body[..., 2]], axis=-1)


def integrate_kinematic(pose: FloatArray, controls: FloatArray, dt: float
                        ) -> tuple[FloatArray, FloatArray]:
    """
    Roll out body-frame velocity commands without contact, exactly as the physics does.

    A velocity-controlled base in free space reaches the commanded velocity within one
    step (its force limit exceeds m v / dt); the command is turned into world axes with the
    yaw at the start of the step, and the pose advances by the new velocity times dt
    (semi-implicit Euler, as Bullet integrates).

    :param pose: start pose (3,).
    :param controls: shape (K, T, 3).
    :return: poses (K, T + 1, 3) and world velocities (K, T, 3).
    """
    k, t, _ = controls.shape
    states = np.empty((k, t + 1, 3))
    states[:, 0] = pose
    # Yaw is independent of position: integrate it first, then rotate every command.
    states[:, 1:, 2] = pose[2] + np.cumsum(controls[:, :, 2], axis=1) * dt
    yaw_before = states[:, :-1, 2]
    world = body_to_world(yaw_before, controls)
    states[:, 1:, :2] = pose[:2] + np.cumsum(world[:, :, :2], axis=1) * dt
    return states, world


# A physics margin at or above this sends every rollout that reaches a body to physics:
# contact-free costs are bounded sums of distances, angles and commands over the horizon
# and never differ by so much, so no rollout needs pricing to be chosen.
MARGIN_ALL = 1e9


@dataclass(frozen=True, slots=True)
class PhysicsBudget:
    """
    Which contact rollouts deserve physics, when not all can have it.

    :param margin: rollouts whose contact-free cost exceeds the best by more than this are
        not simulated (at or above :data:`MARGIN_ALL`: none is turned away by cost).
    :param most: at most this many rollouts are simulated (best first).
    :param price: each rollout's contact-free cost (K,) from the controls and the
        contact-free prediction (states, world-frame velocities), as
        :func:`integrate_kinematic` returns it; called only when the budget can turn a
        rollout away.
    """

    margin: float
    most: int
    price: Callable[[FloatArray, FloatArray, FloatArray], FloatArray]

    def can_turn_away(self, contacts: int) -> bool:
        """Tell whether ``contacts`` rollouts that reach a body need pricing to choose."""
        return contacts > self.most or self.margin < MARGIN_ALL


def select_for_physics(first: NDArray[np.intp], horizon: int, budget: PhysicsBudget | None,
                       priority: Callable[[], FloatArray] = lambda: np.zeros(0)
                       ) -> tuple[NDArray[np.intp], NDArray[np.bool_]]:
    """
    Pick the rollouts to simulate among those that reach a body (``first`` < T).

    Contact-free rollouts need no physics and are always valid. Of the others, those
    within ``margin`` of the best contact-free cost of the whole batch (``priority()``,
    asked for only when the budget can turn one away) are simulated, best first, up to
    ``most``; the rest are marked invalid.

    :return: indices to simulate (ascending) and the validity of every rollout.
    """
    contact = np.nonzero(first < horizon)[0]
    valid = np.ones(len(first), dtype=bool)
    if budget is None or len(contact) == 0 or not budget.can_turn_away(len(contact)):
        return contact, valid
    cost = priority()
    best = float(np.min(cost))
    ranked = contact[np.argsort(cost[contact], kind='stable')]
    ranked = ranked[cost[ranked] <= best + budget.margin][:max(budget.most, 0)]
    chosen = np.sort(ranked)
    valid[contact] = False
    valid[chosen] = True
    return chosen, valid
