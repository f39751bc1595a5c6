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
"""Progress cost c_prog (paper Eq. 6): rollouts that lag behind along the path pay."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, register, Registered

__all__ = ['ProgressCritic']


@register
@dataclass(frozen=True, slots=True)
class ProgressCritic(Registered):
    """
    c_prog,k = 1 - (i_T,k - min I_T) / (max I_T - min I_T).

    The furthest rollouts cost 0, the most lagging 1; when every rollout ends at the same
    waypoint index the term is 0 for all (no NaN).
    """

    EQUATION: ClassVar[float] = 6
    SUMMARY: ClassVar[str] = 'the progress cost (Eq. 6)'

    weight: float = 3.0
    name: str = 'progress'

    def __call__(self, data: CriticData) -> FloatArray:
        index = data.terminal_index.astype(float)
        lo, hi = index.min(), index.max()
        if hi <= lo:
            return np.zeros_like(index)
        return self.weight * (1.0 - (index - lo) / (hi - lo))
