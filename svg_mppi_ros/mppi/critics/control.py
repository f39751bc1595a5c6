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
"""Control cost c_ctrl (paper Eq. 4): predicted velocity against the command."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, register, Registered

__all__ = ['ControlCritic']


@register
@dataclass(frozen=True, slots=True)
class ControlCritic(Registered):
    """
    c_ctrl = (|x_dot_t - v_t| / u_max)^T W_ctrl (|x_dot_t - v_t| / u_max), every step.

    x_dot_t is the body-frame velocity the rollout reached, v_t the command; a gap means
    the robot is held back (pushing, blocked). It is the stage cost (t < T) and part of
    the terminal cost (t = T), so summed over all T steps, undiscounted.

    :param axis_weights: the diagonal of W_ctrl for (vx, vy, wz).
    """

    EQUATION: ClassVar[float] = 4
    SUMMARY: ClassVar[str] = 'the control cost (Eq. 4)'

    weight: float = 0.05
    axis_weights: tuple[float, float, float] = (1.0, 1.0, 0.5)
    name: str = 'control'

    def __call__(self, data: CriticData) -> FloatArray:
        batch = data.batch
        gap = np.abs(batch.velocities - batch.controls) / data.u_max       # (K, T, 3)
        per_step = np.sum(gap * gap * np.asarray(self.axis_weights), axis=2)
        return self.weight * per_step.sum(axis=1)
