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
"""K clones as several small clone worlds, stepped only where rollouts need physics."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from numpy.typing import NDArray
from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.physics.planar import BodySpec, CloneWorld, RobotModel, SOLVER_ITERATIONS

__all__ = ['CloneGroups']


class CloneGroups:
    """
    K clones as several small :class:`CloneWorld` s, stepped only where clones are busy.

    A world's step costs time for every robot and box it holds, busy or not; when only
    some rollouts need physics, stepping just the groups that hold them saves the rest.
    Same interface as :class:`CloneWorld`, with clone indices 0..K-1 across the groups.
    """

    def __init__(self, count: int, robot: RobotModel = RobotModel(), dt: float = 0.08,
                 iterations: int = SOLVER_ITERATIONS, group_size: int = 16) -> None:
        if count < 1:
            raise ValueError(f'CloneGroups needs at least one clone, got {count}')
        sizes = [min(group_size, count - start) for start in range(0, count, group_size)]
        self.worlds = [CloneWorld(n, robot, dt, iterations) for n in sizes]
        self.count = count
        self.robot = robot
        self.group_size = group_size

    @property
    def robot_parking(self) -> tuple[float, float]:
        """See :attr:`CloneWorld.robot_parking`."""
        return self.worlds[0].robot_parking

    def set_anchor(self, x: float, y: float) -> bool:
        """See :meth:`CloneWorld.set_anchor`."""
        moved = [w.set_anchor(x, y) for w in self.worlds]
        return any(moved)

    @property
    def specs(self) -> dict[str, BodySpec]:
        return self.worlds[0].specs

    @property
    def engine_seconds(self) -> float:
        """Wall time spent inside stepSimulation, all groups [s]."""
        return sum(w.engine_seconds for w in self.worlds)

    @property
    def names(self) -> tuple[str, ...]:
        return self.worlds[0].names

    def _split(self, clones: Sequence[int]) -> dict[int, tuple[list[int], list[int]]]:
        """Map global clone indices to {group: (positions in ``clones``, local indices)}."""
        out: dict[int, tuple[list[int], list[int]]] = {}
        for position, k in enumerate(clones):
            group, local = divmod(int(k), self.group_size)
            rows, locals_ = out.setdefault(group, ([], []))
            rows.append(position)
            locals_.append(local)
        return out

    def sync_bodies(self, specs: Sequence[BodySpec]) -> bool:
        """Make every clone of every group hold exactly ``specs``."""
        changed = [w.sync_bodies(specs) for w in self.worlds]
        return any(changed)

    def reset_bodies(self, poses: dict[str, tuple[float, float, float]],
                     clones: Sequence[int] | None = None) -> None:
        """See :meth:`CloneWorld.reset_bodies`."""
        clones = range(self.count) if clones is None else clones
        for group, (_, local) in self._split(clones).items():
            self.worlds[group].reset_bodies(poses, local)

    def place_bodies(self, clones: Sequence[int], names: Sequence[str], poses: FloatArray,
                     placed: NDArray[np.bool_]) -> None:
        """See :meth:`CloneWorld.place_bodies`."""
        for group, (rows, local) in self._split(clones).items():
            self.worlds[group].place_bodies(local, names, poses, placed[rows])

    def reset_robots(self, clones: Sequence[int], poses: FloatArray,
                     velocities: FloatArray) -> None:
        """See :meth:`CloneWorld.reset_robots`."""
        for group, (rows, local) in self._split(clones).items():
            self.worlds[group].reset_robots(local, poses[rows], velocities[rows])

    def hold(self, clones: Sequence[int]) -> None:
        """See :meth:`CloneWorld.hold`."""
        for group, (_, local) in self._split(clones).items():
            self.worlds[group].hold(local)

    def body_poses(self, clone: int) -> dict[str, tuple[float, float, float]]:
        """Return every obstacle's pose in one clone (scene frame)."""
        group, (_, local) = next(iter(self._split([clone]).items()))
        return self.worlds[group].body_poses(local[0])

    def step(self, commands: FloatArray, clones: Sequence[int] | None = None
             ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Step the groups that hold ``clones`` (default all); see :meth:`CloneWorld.step`."""
        clones = list(range(self.count)) if clones is None else list(clones)
        out = [np.empty((len(clones), 3)) for _ in range(4)]
        for group, (rows, local) in self._split(clones).items():
            result = self.worlds[group].step(commands[rows], local)
            for array, part in zip(out, result):
                array[rows] = part
        return out[0], out[1], out[2], out[3]

    def close(self) -> None:
        """Disconnect every group's client."""
        for w in self.worlds:
            w.close()
