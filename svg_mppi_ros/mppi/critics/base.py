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

from dataclasses import dataclass, fields, MISSING
from typing import Any, ClassVar, Protocol

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import RolloutBatch

__all__ = ['CRITICS', 'Critic', 'CriticData', 'Option', 'Registered', 'default_of', 'key_of',
           'register']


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


@dataclass(frozen=True, slots=True)
class Option:
    """A setting of a critic besides its weight: a field of the critic, tuned like one."""

    description: str
    low: float
    high: float


# Every critic of the cost, in the order of its equation (the sum's order).
CRITICS: list[type] = []


def register(cls: type) -> type:
    """
    Class decorator: the critic joins MPPI's cost, and its weight becomes a setting.

    The critic class (a dataclass with fields ``weight`` and ``name``, their defaults the
    method's) declares ``EQUATION`` (its order in the sum), ``SUMMARY`` (what it costs,
    for the parameter description) and, if any, ``OPTIONS``: further fields tuned like
    weights (``{'eps': Option(...)}``). From these come the fields of
    :class:`~svg_mppi_ros.mppi.optimizer.CostWeights` (``<name>`` and
    ``<name>_<option>``), the controller's parameters (``<name>.weight``,
    ``<name>.<option>``), ``--weights`` and the critics MPPI scores with: adding a
    critic touches its own file (and its test) only.
    """
    if any(key_of(c) == key_of(cls) for c in CRITICS):
        raise ValueError(f'a critic named {key_of(cls)!r} is registered already')
    CRITICS.append(cls)
    CRITICS.sort(key=lambda c: c.EQUATION)
    return cls


def default_of(cls: type, field_name: str) -> Any:
    """Return a dataclass field's default."""
    for f in fields(cls):
        if f.name == field_name:
            if f.default is MISSING:
                raise ValueError(f'{cls.__name__}.{field_name} has no default')
            return f.default
    raise ValueError(f'{cls.__name__} has no field {field_name!r}')


def key_of(cls: type) -> str:
    """Return a critic's name (its ``name`` field's default): its settings' prefix."""
    return default_of(cls, 'name')


class Registered:
    """What :func:`register` reads; critics may override :meth:`create`."""

    __slots__ = ()
    EQUATION: ClassVar[float]
    SUMMARY: ClassVar[str]
    OPTIONS: ClassVar[dict[str, Option]] = {}

    @classmethod
    def create(cls, weights: Any, settings: Any) -> Critic:
        """Build the critic from the cost weights (and the MPPI settings, if it needs)."""
        key = key_of(cls)
        return cls(weight=getattr(weights, key),
                   **{o: getattr(weights, f'{key}_{o}') for o in cls.OPTIONS})
