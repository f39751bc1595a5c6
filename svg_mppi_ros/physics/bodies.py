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
"""What the physics is told: the robot's limits and each box's size, mass and friction."""

from __future__ import annotations

from dataclasses import dataclass
import math

__all__ = ['BodySpec', 'FIXED_FORCE', 'GRAVITY', 'RobotModel']

GRAVITY = 9.81
# Force limit that makes a box "fixed" (static walls, or policy-fixed boxes) [N].
FIXED_FORCE = 1e7


@dataclass(frozen=True, slots=True)
class RobotModel:
    """
    The Dingo-O as a velocity-controlled planar base with limited force and torque.

    150 N lets it push up to mu m g = 150 N, e.g. 30 kg at mu = 0.5; it reaches
    0.4 m/s within one 0.08 s step in free space (17.5 kg * 0.4 / 0.08 = 87.5 N).
    """

    mass: float = 17.5
    size: tuple[float, float, float] = (0.517, 0.517, 0.3)
    max_force: float = 150.0
    max_torque: float = 40.0

    @property
    def inertia(self) -> float:
        """Yaw inertia of a uniform box [kg m^2]."""
        return self.mass * (self.size[0] ** 2 + self.size[1] ** 2) / 12.0


@dataclass(frozen=True, slots=True)
class BodySpec:
    """
    One obstacle as the physics sees it.

    :param half_extents: box half sizes (x, y, z) [m].
    :param mass: the mass to simulate [kg] (belief in rollouts, truth in the simulator).
    :param friction: floor friction coefficient mu (Coulomb, mu m g).
    :param fixed: never moves (static obstacle, or fixed by the movability policy).
    """

    name: str
    half_extents: tuple[float, float, float]
    mass: float
    friction: float
    fixed: bool

    @property
    def friction_forces(self) -> tuple[float, float, float]:
        """Max force of the zero-velocity motors that model floor friction."""
        if self.fixed:
            return (FIXED_FORCE, FIXED_FORCE, FIXED_FORCE)
        force = self.friction * self.mass * GRAVITY
        # Torque of uniform friction over the footprint: mu m g times the mean distance of
        # the footprint from its centre, 0.75 sqrt((hx^2 + hy^2) / 2) within 5 % for any
        # aspect ratio (0.765 a for a square of half side a, 0.707 h for a thin rod).
        hx, hy = self.half_extents[0], self.half_extents[1]
        r_eff = 0.75 * math.sqrt(0.5 * (hx * hx + hy * hy))
        return (force, force, force * r_eff)
