# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""Contact-force cost c_force (paper Eq. 8): push as little as possible."""

from __future__ import annotations

from dataclasses import dataclass

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData

__all__ = ['ContactForceCritic']


@dataclass(frozen=True, slots=True)
class ContactForceCritic:
    """
    c_force = f_robot / (max f_robot + eps), f_robot = sum over the horizon of |F_t|.

    |F_t| is the magnitude of the planar contact force on the robot (what the motors
    measure beyond accelerating the robot). Normalised over the batch: no contact in any
    rollout gives zeros, not NaN.

    :param eps: guard of the normalisation [N].
    """

    weight: float = 1.0
    eps: float = 1e-6
    name: str = 'contact_force'

    def __call__(self, data: CriticData) -> FloatArray:
        total = data.batch.forces.sum(axis=1)
        return self.weight * total / (total.max() + self.eps)
