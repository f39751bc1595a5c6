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
"""Global planners: SVG and its baselines NVG, BVG and B-RRT, behind one interface."""

from __future__ import annotations

from dataclasses import replace
from typing import Protocol

from svg_mppi_ros.planning.roadmap import (FALLBACK_MARGIN, NodeKind, PassageNode, Plan,
                                           PlannerSettings, RoadMap)
from svg_mppi_ros.planning.rrt import BinaryRRTPlanner
from svg_mppi_ros.planning.visibility import VisibilityGraphPlanner
from svg_mppi_ros.world import Movability, World

__all__ = [
    'FALLBACK_MARGIN',
    'PLANNER_NAMES', 'BinaryRRTPlanner', 'FewestHops', 'MarginFallback', 'MidpointFallback',
    'Movability',
    'NodeKind', 'PassageNode', 'Plan', 'Planner', 'PlannerSettings', 'RoadMap',
    'VisibilityGraphPlanner', 'make_planner',
]

PLANNER_NAMES = ('svg', 'nvg', 'bvg', 'rrt')


class Planner(Protocol):
    """What every global planner offers."""

    name: str
    settings: PlannerSettings

    def build_roadmap(self, world: World, start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None) -> RoadMap: ...

    def plan(self, world: World, start: tuple[float, float] | None = None,
             goal: tuple[float, float] | None = None) -> Plan | None: ...


class MarginFallback:
    """
    A planner that, finding no path at its safety margin r, tries again at a smaller one.

    r (0.30 m) keeps a 0.517 m robot 4 cm clear of every side it passes; many rooms of
    the paper's protocol connect start and goal only through gaps the robot fits through
    with less. Rather than report no path, plan again with ``fallback_margin`` (default
    0.26 m: the robot's half-width plus 1.5 mm). The plan's ``planner`` name gets the
    margin it was found at, e.g. ``svg@0.26``. ``settings`` (default: the primary
    planner's) are the ones the wrapper reports as its own.
    """

    def __init__(self, inner: Planner, fallback: Planner,
                 settings: PlannerSettings | None = None) -> None:
        self.inner = inner
        self.fallback = fallback
        self.name = inner.name
        self.settings = inner.settings if settings is None else settings

    def build_roadmap(self, world: World, start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None) -> RoadMap:
        """Build the primary planner's roadmap (what pictures show)."""
        return self.inner.build_roadmap(world, start, goal)

    def plan(self, world: World, start: tuple[float, float] | None = None,
             goal: tuple[float, float] | None = None) -> Plan | None:
        """Plan with the primary planner; if no path exists, with the fallback."""
        plan = self.inner.plan(world, start, goal)
        if plan is not None:
            return plan
        plan = self.fallback.plan(world, start, goal)
        return None if plan is None else self._name_fallback_plan(plan)

    def _name_fallback_plan(self, plan: Plan) -> Plan:
        return replace(plan, planner=f'{plan.planner}@{self.fallback.settings.safety_margin:g}')


class MidpointFallback(MarginFallback):
    """
    SVG that, finding no path through Eq. 1's passage nodes, plans again with midpoints.

    Eq. 1 moves a node toward the lighter obstacle, onto its face when the other side
    is fixed. Where the gap is corner to corner, that one node can lead nowhere: a
    pillar 0.55 m from the corner of a 27 kg box left SVG with no path at either
    margin, while BVG's node in the middle of the same gap connected.
    Rather than report no path, the planner tries again with every passage node at the
    middle of its boundary, weighed by Eq. 2 there. Plans found so are named
    ``svg-mid`` (``svg-mid@0.26`` at the fallback margin).
    """

    def _name_fallback_plan(self, plan: Plan) -> Plan:
        return plan     # named by its own planner: svg-mid, svg-mid@0.26


class FewestHops:
    """
    SVG's graph searched by the number of edges, as the authors' released BVG-MPPI is.

    Their benchmark (``tests/setup_1``) builds BVG's path on SVG's own graph, true masses
    in it, with ``nx.shortest_path`` unweighted: fewest hops, lengths and node costs
    ignored. Used by ``--protocol paper``; the plan is named ``svg-hops``.
    """

    def __init__(self, settings: PlannerSettings = PlannerSettings()) -> None:
        self.name = 'svg-hops'
        self.settings = settings
        self.graph = VisibilityGraphPlanner('svg-hops', Movability.CONTINUOUS, settings)

    def build_roadmap(self, world: World, start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None) -> RoadMap:
        return self.graph.build_roadmap(world, start, goal)

    def plan(self, world: World, start: tuple[float, float] | None = None,
             goal: tuple[float, float] | None = None) -> Plan | None:
        """Plan with the fewest edges (ties: networkx's breadth-first order)."""
        import networkx as nx
        from svg_mppi_ros.planning.waypoints import interpolate_waypoints, path_length
        roadmap = self.build_roadmap(world, start, goal)
        if roadmap.reason or roadmap.goal < 0:
            return None
        try:
            ids = nx.shortest_path(roadmap.to_networkx(), roadmap.start, roadmap.goal)
        except nx.NetworkXNoPath:
            return None
        path = roadmap.nodes[ids]
        return Plan(planner=self.name, path=path,
                    waypoints=interpolate_waypoints(path, self.settings.waypoint_spacing),
                    node_ids=tuple(int(k) for k in ids), length_m=path_length(path),
                    cost=roadmap.path_cost(ids, path), roadmap=roadmap)


def make_planner(name: str, settings: PlannerSettings = PlannerSettings(),
                 seed: int = 0) -> Planner:
    """
    Return the planner called ``name``: ``svg``, ``nvg``, ``bvg``, ``rrt`` or ``svg-hops``.

    ``svg-hops`` is :class:`FewestHops`, the paper protocol's BVG.

    With ``settings.fallback_margin`` set, the planner is wrapped in
    :class:`MarginFallback`; SVG with ``settings.midpoint_fallback`` (the default) in
    :class:`MidpointFallback` around that.

    :param seed: seed of B-RRT's sampler (ignored by the graph planners).
    :raises ValueError: for an unknown name.
    """
    if name == 'svg-hops':
        return _with_margin_fallback(FewestHops, settings)
    planner = _with_margin_fallback(lambda s: _make_one(name, s, seed), settings)
    if name == 'svg' and settings.midpoint_fallback:
        mid = _with_margin_fallback(
            lambda s: VisibilityGraphPlanner('svg-mid', Movability.CONTINUOUS, s,
                                             midpoints=True), settings)
        return MidpointFallback(planner, mid, settings)
    return planner


def _with_margin_fallback(make, settings: PlannerSettings) -> Planner:
    if settings.fallback_margin is not None:
        primary = replace(settings, fallback_margin=None)
        fallback = replace(primary, safety_margin=settings.fallback_margin,
                           rrt_margin=min(primary.rrt_margin, settings.fallback_margin / 2))
        return MarginFallback(make(primary), make(fallback))
    return make(settings)


def _make_one(name: str, settings: PlannerSettings, seed: int) -> Planner:
    if name == 'svg':
        return VisibilityGraphPlanner('svg', Movability.CONTINUOUS, settings,
                                      midpoints=not settings.eq1_shift)
    if name == 'bvg':
        return VisibilityGraphPlanner('bvg', Movability.BINARY, settings)
    if name == 'nvg':
        return VisibilityGraphPlanner('nvg', Movability.NONE, settings)
    if name == 'rrt':
        return BinaryRRTPlanner(settings, seed=seed)
    raise ValueError(f'unknown planner {name!r}; expected one of {", ".join(PLANNER_NAMES)}')
