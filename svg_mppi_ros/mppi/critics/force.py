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
"""Contact-force cost c_force (paper Eq. 8): push as little as possible."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, Option, register, Registered

__all__ = ['ContactForceCritic']


@register
@dataclass(frozen=True, slots=True)
class ContactForceCritic(Registered):
    """
    c_force = f_robot / (max f_robot + eps), f_robot = sum over the horizon of |F_t|.

    |F_t| is the magnitude of the planar contact force on the robot (what the motors
    measure beyond accelerating the robot). Normalised over the batch: no contact in any
    rollout gives zeros, not NaN.

    Eq. 8's epsilon is also a scale. At the guard's 1e-6 N the term is relative: the
    batch's hardest push costs the full weight whether it moves a 5 kg or a 30 kg box.
    An epsilon of the order of a push's force summed over the horizon makes it absolute
    below that order: a light push then costs less than a heavy one, which lets the
    continuous clones' masses count (with a batch of heavy pushes, max f_robot dominates
    and the term is relative again).

    :param eps: epsilon of Eq. 8 [N, summed over the horizon], > 0.
    """

    EQUATION: ClassVar[float] = 8
    SUMMARY: ClassVar[str] = 'the contact force cost (Eq. 8)'
    OPTIONS: ClassVar[dict[str, Option]] = {'eps': Option(
        'Epsilon of the contact force cost (Eq. 8) [N over the horizon]: 1e-6 is relative '
        'to the batch; ~1000 makes light pushes cheaper than heavy ones.', 1e-9, 1e6)}

    weight: float = 1.0
    eps: float = 1e-6
    name: str = 'contact_force'

    def __post_init__(self) -> None:
        if not self.eps > 0.0:
            raise ValueError(f'ContactForceCritic: eps must be > 0 N, got {self.eps}')

    def __call__(self, data: CriticData) -> FloatArray:
        total = data.batch.forces.sum(axis=1)
        return self.weight * total / (total.max() + self.eps)
