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
"""What every critic sees: the batch plus quantities several critics share."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import RolloutBatch

__all__ = ['Critic', 'CriticData']


@dataclass(frozen=True, slots=True)
class CriticData:
    """
    A rollout batch with the waypoint bookkeeping computed once.

    :param waypoints: the path's waypoints, shape (n, 2).
    :param terminal_index: index i of the waypoint nearest to each rollout's terminal
        state, searched from the robot's current waypoint on, shape (K,).
    :param next_waypoint: p_{i+1}, the waypoint each rollout should head for, shape (K, 2).
    :param u_max: the larger control limit magnitude per axis, shape (3,).
    """

    batch: RolloutBatch
    waypoints: FloatArray
    terminal_index: NDArray[np.intp]
    next_waypoint: FloatArray
    u_max: FloatArray

    @classmethod
    def build(cls, batch: RolloutBatch, waypoints: FloatArray, u_max: FloatArray,
              window: int | None = None) -> CriticData:
        """
        Find each rollout's nearest waypoint at t = T (paper Eq. 5-6).

        The search starts at the waypoint nearest to the start pose, so a path that
        passes close to itself cannot pull rollouts back to an earlier stretch; with
        ``window`` it also stops that many waypoints ahead, so a rollout that cuts across
        a bend of the path (through boxes the path goes round) does not count as progress.
        """
        waypoints = np.asarray(waypoints, float).reshape(-1, 2)
        start = batch.states[0, 0, :2]
        first = int(np.argmin(np.linalg.norm(waypoints - start, axis=1)))
        ahead = waypoints[first:] if window is None else waypoints[first:first + window]
        terminal = batch.states[:, -1, :2]
        d = np.linalg.norm(terminal[:, None, :] - ahead[None], axis=2)     # (K, n - first)
        index = first + np.argmin(d, axis=1)
        nxt = np.minimum(index + 1, len(waypoints) - 1)
        return cls(batch, waypoints, index.astype(np.intp), waypoints[nxt],
                   np.asarray(u_max, float))


class Critic(Protocol):
    """One cost term: returns its weighted cost per rollout, shape (K,)."""

    name: str
    weight: float

    def __call__(self, data: CriticData) -> FloatArray: ...
