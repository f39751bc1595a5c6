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
What is believed about each box, and when a change of belief is worth a new plan.

The estimator (estimation.py) learns masses; the monitor (monitor.py) times the
conditions of Sec. III-C. This module turns both into the beliefs the planner and the
clones use: the estimates applied to the world file's masses, exploring's offers, the
mark the estimator makes, and the hysteresis on a route's cost (Eq. 2 over the route).
The closed-loop runner and the nodes call these, so both believe the same.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Collection, Mapping, Sequence

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.monitoring.estimation import MassEstimate
from svg_mppi_ros.monitoring.estimator import MassEstimator
from svg_mppi_ros.monitoring.monitor import MonitorEvent
from svg_mppi_ros.planning.passage import route_push_cost
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.world import BoxObstacle, World

__all__ = ['apply_estimates', 'ESTIMATED', 'estimated_beliefs', 'estimated_mark',
           'explorable', 'remaining_path', 'route_cost_change', 'with_explored']

ESTIMATED = 'estimated immovable'       # the condition of a mark the estimator makes


def estimated_beliefs(belief: World, original: Mapping[str, float | None],
                      estimator: MassEstimator, declared: Collection[str],
                      explored: Collection[str], threshold: float) -> World:
    """
    Return what the planner believes: ``belief`` with the estimates and exploring's offers.

    :func:`apply_estimates` with the estimator's summaries, then :func:`with_explored`.
    """
    world = apply_estimates(belief, original, estimator.summaries(), declared, threshold,
                            estimator.settings.immovable_probability)
    return with_explored(world, belief, original, explored, declared, threshold)


def estimated_mark(t: float, estimator: MassEstimator, believed: World,
                   declared: set[str], threshold: float) -> tuple[MonitorEvent, str] | None:
    """
    Return the estimator's mark, if it makes one now, and why (the belief's description).

    The first box the estimator finds probably immovable that ``believed`` (from
    :func:`estimated_beliefs`) still holds movable and that has not been called immovable
    (``declared``, to which it is added). The event's ``held_s`` is the time the robot
    has spent in contact with it.
    """
    for name in estimator.immovable():
        if name not in declared and believed.obstacle(name).is_movable(threshold):
            declared.add(name)
            belief = estimator.beliefs[name]
            return MonitorEvent(t, ESTIMATED, belief.contact_s, name, None), belief.describe()
    return None


def remaining_path(path: FloatArray, xy: Sequence[float]) -> FloatArray:
    """Return the path from the point on it nearest ``xy`` to its end, shape (n, 2)."""
    path = np.asarray(path, float).reshape(-1, 2)
    if len(path) < 2:
        return path
    a, b = path[:-1], path[1:]
    ab = b - a
    xy = np.asarray(xy, float)[:2]
    t = np.clip(np.sum((xy - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12),
                0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(foot - xy, axis=1)))
    return np.vstack([foot[k], path[k + 1:]])


def apply_estimates(belief: World, original: Mapping[str, float | None],
                    estimates: Mapping[str, MassEstimate], declared: Collection[str],
                    threshold: float, immovable_probability: float) -> World:
    """
    Return ``belief`` with the estimated masses of the boxes the estimator has replayed.

    A box marked (its belief differs from ``original``, the world file's), or called
    immovable by the estimator once (``declared``), keeps the belief's mass. A box the
    world file believed movable stays just under ``threshold`` until the estimator calls
    it immovable: that call, made when its probability of weighing at least
    ``threshold`` passes ``immovable_probability``, is what makes it immovable, with a
    reason in the log. A box believed immovable takes its estimate only once it is
    probably light.
    """
    obstacles = []
    for o in belief.obstacles:
        e = estimates.get(o.name)
        if (e is None or not e.updates or o.name in declared or o.mass is None
                or o.mass != original.get(o.name)):
            obstacles.append(o)
            continue
        if o.mass < threshold:
            obstacles.append(replace(o, mass=min(e.mass, 0.99 * threshold)))
        elif e.p_immovable <= 1.0 - immovable_probability:
            obstacles.append(replace(o, mass=e.mass))
        else:
            obstacles.append(o)
    return replace(belief, obstacles=tuple(obstacles))


def explorable(belief: World, original: Mapping[str, float | None],
               p_light: Mapping[str, float], skip: Collection[str], threshold: float,
               probability: float) -> dict[str, tuple[float, float]]:
    """
    Return the boxes exploring offers the planner: believed mass [kg] and p(light), by name.

    Beyond the paper (``explore_probability``), for when no path is found: a box the
    world file believes immovable (its belief is still the world file's: no mark has
    touched it), not in ``skip`` (offered already, or called immovable), whose
    probability ``p_light`` of weighing less than ``threshold`` (the estimator's
    posterior, or its prior for a box never pushed) is at least ``probability``.
    """
    offer = {}
    for o in belief.obstacles:
        if (o.static or o.mass is None or o.name in skip or o.mass < threshold
                or o.mass != original.get(o.name) or o.name not in p_light):
            continue
        light = float(p_light[o.name])
        if light >= probability:
            offer[o.name] = (float(o.mass), light)
    return offer


def with_explored(world: World, belief: World, original: Mapping[str, float | None],
                  explored: Collection[str], declared: Collection[str],
                  threshold: float) -> World:
    """
    Return ``world`` with the boxes exploring offered (:func:`explorable`) just movable.

    ``world`` is ``belief`` with the estimates applied (:func:`apply_estimates`). An
    offered box weighs just under ``threshold`` (0.99 of it) unless it has been called
    immovable since (``declared``), marked (its ``belief`` is no longer the world
    file's), or the estimates already make it lighter.
    """
    for name in sorted(explored):
        o = world.obstacle(name)
        if name not in declared and o.mass is not None and o.mass >= threshold \
                and belief.obstacle(name).mass == original.get(name):
            world = world.with_obstacle_mass(name, 0.99 * threshold)
    return world


def route_cost_change(path: FloatArray, obstacles: Sequence[BoxObstacle], margin: float,
                      before: Mapping[str, float], after: Mapping[str, float],
                      hysteresis: float, scale: float = 1.0) -> float | None:
    """
    Return how much new masses change a route's cost, if by more than ``hysteresis``.

    The cost is the route's length plus :func:`route_push_cost` with the ``before``
    masses; the change is :func:`route_push_cost` of the mass differences (only the
    boxes whose mass changed are measured: the others cancel). ``None`` when the change
    is at most ``hysteresis`` times the cost (no reason to plan again).

    :param before: mass per movable box name the route was planned with [kg].
    :param after: the same now (a box missing from one side weighs 0 there).
    """
    moved = {n: after.get(n, 0.0) - before.get(n, 0.0) for n in sorted({*before, *after})
             if after.get(n, 0.0) != before.get(n, 0.0)}
    if not moved:
        return None
    change = route_push_cost(path, obstacles, margin, moved, scale)
    length = path_length(np.asarray(path, float).reshape(-1, 2))
    if abs(change) <= hysteresis * length:
        return None                 # the cheap test first: the cost is at least the length
    cost = length + route_push_cost(path, obstacles, margin, before, scale)
    return change if abs(change) > hysteresis * cost else None
