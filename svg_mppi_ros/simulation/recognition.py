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
"""How long a run took to recognise a box heavier than believed: a measurement, not a belief."""

from __future__ import annotations

from typing import Sequence

import numpy as np
from shapely.geometry import Polygon

from svg_mppi_ros.geometry import box_corners
from svg_mppi_ros.world import World

__all__ = ['Recognition']


class Recognition:
    """
    From the first touch of each box believed movable that truly is not, to its mark.

    Only the simulator knows the true masses; the run's beliefs never see this.

    :param contact_distance: how close the footprints must come to count as a touch [m].
    """

    def __init__(self, world: World, threshold: float, contact_distance: float) -> None:
        self.world = world
        self.contact_distance = contact_distance
        self.heavy = {o.name for o in world.obstacles if o.is_movable(threshold)
                      and (o.simulated_mass or 0.0) >= threshold}
        self.first_touch: dict[str, float] = {}
        self.marked_at: dict[str, float] = {}

    def touch(self, state, robot_size: Sequence[float]) -> None:
        """Note the boxes the robot touches first now (``state``: the simulator's)."""
        if not self.heavy:
            return
        footprint = Polygon(box_corners(state.robot[0], state.robot[1], state.robot[2],
                                        robot_size[0], robot_size[1]))
        for j, o in enumerate(self.world.obstacles):
            if o.name in self.heavy and o.name not in self.first_touch \
                    and o.name not in self.marked_at:
                shape = Polygon(box_corners(*state.obstacles[j], o.size[0], o.size[1]))
                if footprint.distance(shape) <= self.contact_distance:
                    self.first_touch[o.name] = state.t

    def touching(self, state, robot_size: Sequence[float]):
        """Return, per obstacle, whether the robot's footprint is within reach of it."""
        footprint = Polygon(box_corners(state.robot[0], state.robot[1], state.robot[2],
                                        robot_size[0], robot_size[1]))
        return np.array([not o.static and footprint.distance(Polygon(box_corners(
            *state.obstacles[j], o.size[0], o.size[1]))) <= self.contact_distance
            for j, o in enumerate(self.world.obstacles)], dtype=bool)

    def marked(self, name: str, t: float) -> None:
        """Note that ``name`` was first marked at ``t`` [s]."""
        self.marked_at.setdefault(name, t)

    def delays(self) -> dict[str, float | None]:
        """Return, per heavy box touched, the time from first touch to mark (``None``: never)."""
        return {n: (self.marked_at[n] - t if n in self.marked_at else None)
                for n, t in self.first_touch.items()}
