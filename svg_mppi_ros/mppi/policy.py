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
"""How the clones see obstacle masses: continuous, binary or no movability (Sec. IV-B)."""

from __future__ import annotations

from typing import Iterable

from svg_mppi_ros.mppi.rollout import SceneBody
from svg_mppi_ros.physics.planar import BodySpec
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD, Movability

__all__ = ['NOMINAL_MASS', 'scene_bodies']

# The binary policy's mass for every movable box [kg]: the mean of the benchmark's 4-36 kg.
NOMINAL_MASS = 20.0


def scene_bodies(obstacles: Iterable[BoxObstacle], policy: Movability,
                 mass_threshold: float = MASS_THRESHOLD,
                 nominal_mass: float = NOMINAL_MASS) -> list[SceneBody]:
    """
    Turn obstacles (current poses, believed masses) into the bodies the clones simulate.

    Only the belief ``mass`` is used, never ``true_mass``: the controller knows what the
    planner knows. ``nominal_mass`` is the binary policy's mass for every movable box (the
    mean of the benchmark's 4-36 kg range).
    """
    out = []
    for o in obstacles:
        half = (o.size[0] / 2, o.size[1] / 2, o.size[2] / 2)
        movable = o.is_movable(mass_threshold)
        if policy == Movability.NONE or o.static or o.mass is None:
            fixed, mass = True, 1.0
        elif policy == Movability.BINARY:
            fixed, mass = not movable, nominal_mass
        else:
            fixed, mass = False, float(o.mass)
        if fixed:
            mass = 1.0
        out.append(SceneBody(BodySpec(o.name, half, mass, o.friction, fixed),
                             (o.pose.x, o.pose.y, o.pose.yaw)))
    return out
