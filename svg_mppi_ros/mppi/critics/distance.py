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
"""Waypoint distance cost c_dist (paper Eq. 5)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, register, Registered

__all__ = ['WaypointDistanceCritic']


@register
@dataclass(frozen=True, slots=True)
class WaypointDistanceCritic(Registered):
    """
    c_dist = d_{i+1,T} / alpha: terminal distance to the waypoint after the nearest one.

    :param alpha: normalising distance [m]; the waypoint spacing, so a rollout one
        waypoint behind its target costs about 1.
    """

    EQUATION: ClassVar[float] = 5
    SUMMARY: ClassVar[str] = 'the distance to the next waypoint (Eq. 5)'

    weight: float = 1.0
    alpha: float = 0.5
    name: str = 'waypoint_distance'

    def __call__(self, data: CriticData) -> FloatArray:
        terminal = data.batch.states[:, -1, :2]
        return self.weight * np.linalg.norm(data.next_waypoint - terminal, axis=1) / self.alpha
