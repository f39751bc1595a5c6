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
"""Rotation cost c_rot (paper Eq. 7): face the next waypoint."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, register, Registered

__all__ = ['RotationCritic']


@register
@dataclass(frozen=True, slots=True)
class RotationCritic(Registered):
    """
    c_rot = |theta_target - theta_T| / pi, theta_target = atan2 towards p_{i+1}.

    The angle difference is wrapped to [-pi, pi], so the cost lies in [0, 1]. A rollout
    standing on its target waypoint has no direction to face and costs 0.
    """

    EQUATION: ClassVar[float] = 7
    SUMMARY: ClassVar[str] = 'the rotation cost (Eq. 7)'

    weight: float = 0.3
    name: str = 'rotation'

    def __call__(self, data: CriticData) -> FloatArray:
        terminal = data.batch.states[:, -1]
        delta = data.next_waypoint - terminal[:, :2]
        target = np.arctan2(delta[:, 1], delta[:, 0])
        error = np.abs((target - terminal[:, 2] + np.pi) % (2 * np.pi) - np.pi)
        error[np.linalg.norm(delta, axis=1) < 1e-9] = 0.0
        return self.weight * error / np.pi
