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
"""Planning from an earlier point of the robot's own trail when none exists from here."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import replace

import numpy as np

from svg_mppi_ros.geometry import ConvexSet, FloatArray, obstacle_corners
from svg_mppi_ros.planning import Planner
from svg_mppi_ros.planning.roadmap import Plan
from svg_mppi_ros.planning.waypoints import interpolate_waypoints
from svg_mppi_ros.world import World

__all__ = ['RETREAT_REACH', 'RETREAT_STEP', 'plan_with_retreat', 'thin_trail']

RETREAT_STEP = 0.5    # m of trail between the points tried
RETREAT_REACH = 6.0   # m of trail walked back at most


def thin_trail(trail: FloatArray, spacing: float = 0.05) -> FloatArray:
    """
    Keep the trail's points at least ``spacing`` apart (the first and last always).

    :param trail: positions, oldest first, shape (n, 2).
    """
    trail = np.asarray(trail, float).reshape(-1, 2)
    if len(trail) < 3:
        return trail.copy()
    keep = [0]
    for k in range(1, len(trail) - 1):
        if np.linalg.norm(trail[k] - trail[keep[-1]]) >= spacing - 1e-9:
            keep.append(k)
    keep.append(len(trail) - 1)
    return trail[keep]


def plan_with_retreat(planner: Planner, world: World, trail: FloatArray,
                      goal: tuple[float, float] | None = None, step: float = RETREAT_STEP,
                      reach: float = RETREAT_REACH,
                      cancelled: Callable[[], bool] | None = None) -> Plan | None:
    """
    Plan from the robot's position, or else back along its trail and on from there.

    Beyond the paper. When the monitor marks the box the robot is stuck at, the robot
    may stand where no path leaves (even with earlier marks undone): the planner keeps a
    start inside a margin from going deeper, and the pocket the robot pushed into may
    only open past the marked box. Undoing
    the mark then sends it into the same jam again. The way it came is a way out: every
    ``step`` metres back along the trail, up to ``reach``, plan again from that point;
    the first point with a path gives the plan, which first retraces the trail to it.
    A point is skipped if the trail back to it crosses an obstacle believed immovable
    (one pushed there since).

    :param trail: the robot's positions, oldest first, the last where it stands now,
        shape (n, 2).
    :param goal: default: the world's.
    :param cancelled: asked before every point after the first; when it returns true the
        search stops with ``None`` (a node shutting down: up to 13 points of four graph
        builds each must not hold up its exit).
    :return: the plan (``lead_in`` counts the retraced vertices before the roadmap's
        path), or ``None`` if no point within reach has a path.
    """
    trail = thin_trail(trail)
    here = trail[-1]
    plan = planner.plan(world, start=(float(here[0]), float(here[1])), goal=goal)
    if plan is not None or len(trail) < 2:
        return plan
    back = trail[::-1]                                  # from here, backwards in time
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(back, axis=0), axis=1))])
    fixed = [obstacle_corners(o) for o in world.obstacles
             if not o.is_movable(planner.settings.mass_threshold)]
    blocks = ConvexSet(np.array(fixed).reshape(-1, 4, 2)) if fixed else None
    spacing = planner.settings.waypoint_spacing
    distance = step
    while distance <= min(reach, arc[-1]) + 1e-9:
        if cancelled is not None and cancelled():
            return None
        k = int(np.searchsorted(arc, distance - 1e-9))
        way_back = back[:k + 1]
        distance = arc[k] + step
        if blocks is not None and np.any(blocks.crossed(way_back[:-1], way_back[1:])):
            continue
        point = way_back[-1]
        onward = planner.plan(world, start=(float(point[0]), float(point[1])), goal=goal)
        if onward is None:
            continue
        path = np.vstack([way_back[:-1], onward.path])
        retraced = float(arc[k])
        return replace(onward, path=path, waypoints=interpolate_waypoints(path, spacing),
                       length_m=retraced + onward.length_m, cost=retraced + onward.cost,
                       lead_in=len(way_back) - 1)
    return None
