# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""Global planners: SVG and its baselines NVG, BVG and B-RRT, behind one interface."""

from __future__ import annotations

from typing import Protocol

from svg_mppi_ros.planning.roadmap import NodeKind, PassageNode, Plan, PlannerSettings, RoadMap
from svg_mppi_ros.planning.rrt import BinaryRRTPlanner
from svg_mppi_ros.planning.visibility import Movability, VisibilityGraphPlanner
from svg_mppi_ros.world import World

__all__ = [
    'PLANNER_NAMES', 'BinaryRRTPlanner', 'Movability', 'NodeKind', 'PassageNode', 'Plan',
    'Planner', 'PlannerSettings', 'RoadMap', 'VisibilityGraphPlanner', 'make_planner',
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


def make_planner(name: str, settings: PlannerSettings = PlannerSettings(),
                 seed: int = 0) -> Planner:
    """
    Return the planner called ``name``: one of ``svg``, ``nvg``, ``bvg``, ``rrt``.

    :param seed: seed of B-RRT's sampler (ignored by the graph planners).
    :raises ValueError: for an unknown name.
    """
    if name == 'svg':
        return VisibilityGraphPlanner('svg', Movability.CONTINUOUS, settings)
    if name == 'bvg':
        return VisibilityGraphPlanner('bvg', Movability.BINARY, settings)
    if name == 'nvg':
        return VisibilityGraphPlanner('nvg', Movability.NONE, settings)
    if name == 'rrt':
        return BinaryRRTPlanner(settings, seed=seed)
    raise ValueError(f'unknown planner {name!r}; expected one of {", ".join(PLANNER_NAMES)}')
