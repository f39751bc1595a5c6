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
"""
A brute-force completeness oracle for SVG: a fine grid search under SVG's own rules.

The robot's centre may stand wherever

- it is inside the room and outside every footprint (by ``slack``);
- it keeps r (the safety margin) from every immovable obstacle (static, or believed at or
  above the mass threshold), or, where it lies within r of a box believed movable (it is
  pushing through the gap between that box and the immovable one, a gap narrower than
  2r), at least the room its footprint needs: half its width + 1 cm;
- margins of movable boxes never block: the robot pushes.

These are the rules SVG's graph is built on (passage nodes only between obstacles at
least one of which is movable, through gaps narrower than 2r; the edges of a passage node
keep half the width + 1 cm from immovable obstacles). The oracle is conservative: every
threshold is tightened by ``slack`` (two grid cells) and cells join only through their
four sides, so a path it reports exists with room to spare, and a planner built on the
same rules must find one.

Uses scipy (a test dependency), never imported by the package.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np
from scipy import ndimage

from svg_mppi_ros.geometry import ConvexSet
from svg_mppi_ros.planning.visibility import Scene
from svg_mppi_ros.world import World

__all__ = ['OracleResult', 'oracle_path_exists', 'robot_fits_without_movables']


@dataclass(frozen=True)
class OracleResult:
    """What the grid search found."""

    connected: bool
    admissible: np.ndarray       # (ny, nx) bool
    resolution: float
    origin: tuple[float, float]

    def cell(self, xy) -> tuple[int, int]:
        """Return the (row, column) of the cell holding ``xy``."""
        return (int(round((xy[1] - self.origin[1]) / self.resolution)),
                int(round((xy[0] - self.origin[0]) / self.resolution)))


def _distance_to(mask: np.ndarray, resolution: float) -> np.ndarray:
    """Euclidean distance from every cell centre to the nearest cell of ``mask`` [m]."""
    if not mask.any():
        return np.full(mask.shape, np.inf)
    return ndimage.distance_transform_edt(~mask) * resolution


def oracle_path_exists(world: World, safety_margin: float = 0.30, mass_threshold: float = 30.0,
                       resolution: float = 0.01, slack: float | None = None,
                       pushing_room: float | None = None) -> OracleResult:
    """
    Tell whether SVG's rules admit a path from the robot's start to the world's goal.

    :param resolution: grid cell size [m].
    :param slack: how much every threshold is tightened [m] (default two cells).
    :param pushing_room: least distance from immovable obstacles while pushing [m]
        (default: half the robot's width + 1 cm).
    """
    slack = 2 * resolution if slack is None else slack
    scene = Scene.from_world(world, mass_threshold).clear_of(np.asarray(world.goal, float))
    x_min, x_max, y_min, y_max = scene.bounds
    xs = np.arange(x_min, x_max + 0.5 * resolution, resolution)
    ys = np.arange(y_min, y_max + 0.5 * resolution, resolution)
    gx, gy = np.meshgrid(xs, ys)

    shape = gx.shape
    movable_cells = np.zeros(shape, dtype=bool)
    fixed_cells = np.zeros(shape, dtype=bool)
    for corners, movable in zip(scene.corners, scene.movable):
        # Rasterise each footprint in its bounding window only.
        lo = np.floor((corners.min(axis=0) - (xs[0], ys[0])) / resolution).astype(int)
        hi = np.ceil((corners.max(axis=0) - (xs[0], ys[0])) / resolution).astype(int) + 1
        c0, r0 = np.maximum(lo, 0)
        c1, r1 = np.minimum(hi, (len(xs), len(ys)))
        if c0 >= c1 or r0 >= r1:
            continue            # outside the room: a wall
        window = np.stack([gx[r0:r1, c0:c1].ravel(), gy[r0:r1, c0:c1].ravel()], axis=1)
        inside = ConvexSet(corners[None]).contains(window)[:, 0].reshape(r1 - r0, c1 - c0)
        target = movable_cells if movable else fixed_cells
        target[r0:r1, c0:c1] |= inside
    # The walls lie outside the bounds: the grid's border stands for them.
    border = np.zeros(shape, dtype=bool)
    border[0, :] = border[-1, :] = border[:, 0] = border[:, -1] = True
    d_fixed = np.minimum(_distance_to(fixed_cells, resolution),
                         _distance_to(border, resolution) + 0.5 * resolution)
    d_movable = _distance_to(movable_cells, resolution)

    r = safety_margin
    if pushing_room is None:
        pushing_room = scene.robot_half_width + 0.01
    off_footprints = (d_movable > slack) & (d_fixed > slack) & ~movable_cells & ~fixed_cells
    clear_of_fixed = d_fixed >= r + slack
    pushing = (d_movable < r - slack) & (d_fixed >= pushing_room + slack)
    admissible = off_footprints & (clear_of_fixed | pushing)

    labels, _ = ndimage.label(admissible)      # 4-connected
    result = OracleResult(False, admissible, resolution, (float(xs[0]), float(ys[0])))
    start = result.cell(world.robot.start.xy)
    goal = result.cell(world.goal)
    connected = bool(labels[start] != 0 and labels[start] == labels[goal])
    return OracleResult(connected, admissible, resolution, result.origin)


def robot_fits_without_movables(world: World, mass_threshold: float = 30.0,
                                resolution: float = 0.01) -> bool:
    """
    Tell whether the robot fits from start to goal once every movable box is gone.

    The ceiling of any planner that does not push immovable obstacles (static, or at or
    above the threshold): the robot's centre keeps half its width + 1 cm from them (less
    is a collision for any heading), and boxes believed movable are pushed out of the way
    wherever they stand.
    """
    kept = tuple(o for o in world.obstacles if not o.is_movable(mass_threshold))
    room = 0.5 * min(world.robot.size[0], world.robot.size[1]) + 0.01
    return oracle_path_exists(replace(world, obstacles=kept), room, mass_threshold,
                              resolution, 0.5 * resolution, room).connected
