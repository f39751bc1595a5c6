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
The rollout engine's interface, and the kinematic engine (tests, and contact-free rollouts).

MPPI sees one seam, :class:`RolloutEngine`: K rollouts from a start state. The engines
behind it: :class:`KinematicRollouts` here; pybullet clones in this process
(mppi/clones.py) or on worker processes (mppi/workers.py); both decide which rollouts
need physics with the screening (mppi/screening.py).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, Sequence

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import integrate_kinematic, PhysicsBudget, RobotState, RolloutBatch
from svg_mppi_ros.physics.planar import BodySpec

__all__ = ['KinematicRollouts', 'RolloutEngine', 'SceneBody',
           'world_to_body']


@dataclass(frozen=True, slots=True)
class SceneBody:
    """An obstacle as the rollouts see it: physics description and current pose."""

    spec: BodySpec
    pose: tuple[float, float, float]


class RolloutEngine(Protocol):
    """Predicts K rollouts from the robot's state (dynamics are injected into MPPI)."""

    samples: int
    horizon: int
    dt: float

    def rollout(self, start: RobotState, controls: FloatArray, scene: Sequence[SceneBody],
                budget: PhysicsBudget | None = None) -> RolloutBatch: ...

    def close(self) -> None: ...


def world_to_body(poses: FloatArray, world: FloatArray) -> FloatArray:
    yaw = poses[..., 2]
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * world[..., 0] + s * world[..., 1], -s * world[..., 0] + c * world[..., 1],
                     world[..., 2]], axis=-1)


class KinematicRollouts:
    """Contact-free rollouts in numpy: the model for tests and for an empty scene."""

    def __init__(self, samples: int, horizon: int, dt: float = 0.08) -> None:
        self.samples, self.horizon, self.dt = samples, horizon, dt

    def rollout(self, start: RobotState, controls: FloatArray,
                scene: Sequence[SceneBody] = (), budget: PhysicsBudget | None = None
                ) -> RolloutBatch:
        states, world = integrate_kinematic(start.pose, controls, self.dt)
        velocities = world_to_body(states[:, :-1], world)
        k, t, _ = controls.shape
        return RolloutBatch(controls, states, velocities, np.zeros((k, t)), np.zeros(k))

    def close(self) -> None:
        """Nothing to release."""


# ---------------------------------------------------------------------------------------
# Two worker processes, one per core (pybullet holds the GIL, so threads would not help).
