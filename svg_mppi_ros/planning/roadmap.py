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
"""Roadmaps (graphs and trees) and the plans found on them."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
import enum

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.settings import check_ranges, setting
from svg_mppi_ros.world import MASS_THRESHOLD

__all__ = ['FALLBACK_MARGIN', 'NodeKind', 'PassageNode', 'Plan', 'PlannerSettings', 'RoadMap']

# The smaller margin tried where r finds no path: the robot's half-width plus 1.5 mm.
FALLBACK_MARGIN = 0.26


class NodeKind(enum.IntEnum):
    """What a roadmap node is."""

    FREE = 0      # vertex of an inflated obstacle (V_free), or an RRT tree node
    PASSAGE = 1   # passage node (V_passage): reaching it means pushing an obstacle
    START = 2
    GOAL = 3


@dataclass(frozen=True, slots=True)
class PlannerSettings:
    """
    Numbers shared by every planner (paper Sec. IV-A; beyond it, each says so).

    ``mass_threshold`` is owned here: the monitor, the estimator and the controller's
    binary policy take the planner's.
    """

    safety_margin: float = setting(0.30, 'Obstacle inflation r.', unit='m', low=0.0,
                                   above=True, high=2.0)
    mass_threshold: float = setting(MASS_THRESHOLD, 'Max pushable mass: at or above it an '
                                    'obstacle is immovable.', unit='kg', low=0.0,
                                    above=True, high=1000.0)
    waypoint_spacing: float = setting(0.50, 'Waypoint interval of the path.', unit='m',
                                      low=0.0, above=True, high=5.0)
    rrt_margin: float = setting(0.01, 'B-RRT inflation of obstacles below the threshold.',
                                unit='m', low=0.0)
    rrt_step: float = setting(0.5, 'B-RRT extension step.', unit='m', low=0.0, above=True)
    rrt_goal_bias: float = setting(0.05, 'B-RRT: probability of sampling the goal.',
                                   low=0.0, high=1.0)
    rrt_max_iterations: int = setting(5000, 'B-RRT samples before giving up.', low=1)
    rrt_connect: bool = setting(True, 'B-RRT: two trees, from start and goal, joined by '
                                'CONNECT (Kuffner and LaValle 2000), then shortcut; false: '
                                'one tree with goal bias.')
    rrt_time_budget: float = setting(1.0, "B-RRT (connect) wall-time budget (the paper's "
                                     'B-RRT took 1.12 +- 0.48 s); rrt_max_iterations still '
                                     'caps the samples, so a seeded plan is reproducible.',
                                     unit='s', low=0.0, above=True)
    fallback_margin: float | None = setting(
        FALLBACK_MARGIN, "A smaller r planned with when r finds no path (the robot's "
        'half-width plus 1.5 mm); None or 0: never.', unit='m', low=0.0, high=2.0)
    count_backing: bool = setting(False, 'SVG, beyond the paper: a pushed box weighs in Eq. '
                                  '1-2 with what lies in the way it must move.')
    node_cost_scale: float = setting(1.0, 'SVG: metres of path one kg of Eq. 2 node cost is '
                                     'worth in A* (1: the paper).', low=0.0, high=1000.0)
    midpoint_fallback: bool = setting(True, 'SVG, beyond the paper: with no path through '
                                      'Eq. 1 nodes, plan again with passage nodes at the '
                                      'gap midpoints.')
    edge_cost: bool = setting(False, 'SVG, beyond the paper: an edge pays Eq. 2 for every '
                              'box it passes deeper into the margin of than its ends lie.')
    eq1_shift: bool = setting(True, 'SVG: place passage nodes by Eq. 1 (the paper); false, '
                              'an ablation: at the gap midpoints, weighed by Eq. 2.')
    keep_off: bool = setting(False, 'SVG and BVG, beyond the paper: passage nodes keep the '
                             "robot's half-width + 1 cm from immovable obstacles (no path "
                             'through gaps it does not fit; not yet measured in Table I).')

    def __post_init__(self) -> None:
        if self.fallback_margin == 0.0:
            object.__setattr__(self, 'fallback_margin', None)
        check_ranges(self)
        if not self.rrt_margin < self.safety_margin:
            raise ValueError('PlannerSettings.rrt_margin must be in [0, safety_margin), '
                             f'got {self.rrt_margin!r}')
        if self.fallback_margin is not None and not self.fallback_margin < self.safety_margin:
            raise ValueError('PlannerSettings.fallback_margin must be in (0, safety_margin) '
                             f'or None, got {self.fallback_margin!r}')


@dataclass(frozen=True, slots=True)
class PassageNode:
    """
    A passage node between obstacles ``i`` and ``j`` (paper Eq. 1-2).

    :param position: the node, shape (2,).
    :param boundary: the entry or exit boundary it lies on, shape (2, 2): the point on
        obstacle ``i`` first, then the point on obstacle ``j``.
    :param gamma: fraction of the boundary from obstacle ``j``'s point towards ``i``'s.
    :param distances: (d_i, d_j), distances [m] from the node to both footprints.
    :param cost: node cost C_z of Eq. 2.
    :param behind: mass [kg] counted with ``i`` and with ``j`` for what lies in the way
        each must be pushed (``PlannerSettings.count_backing``; 0 in the paper's Eq. 2).
    :param push: beyond the paper, where a gap beside an immovable obstacle is narrower
        than the robot: how far the pair's movable box must move (a vector [m]) for the
        robot to stand at the node (``PlannerSettings.keep_off``); the node's edges avoid
        the box where it then lies.
    """

    position: FloatArray
    pair: tuple[int, int]
    boundary: FloatArray
    gamma: float
    distances: tuple[float, float]
    cost: float
    behind: tuple[float, float] = (0.0, 0.0)
    push: tuple[float, float] = (0.0, 0.0)


@dataclass(frozen=True, slots=True)
class RoadMap:
    """
    A planner's graph (visibility graph) or tree (RRT), arrays only.

    :param nodes: node positions, shape (N, 2).
    :param kinds: :class:`NodeKind` per node, shape (N,).
    :param costs: node cost per node (Eq. 2 for passage nodes, else 0), shape (N,).
    :param edges: undirected edges as node index pairs, shape (E, 2).
    :param start: index of the start node.
    :param goal: index of the goal node, or -1 if the roadmap never reached it.
    :param passages: passage node details, in node order of the PASSAGE nodes.
    :param reason: why no path can exist, if that is known while building.
    :param edge_costs: cost per edge on top of its length (SVG's edge push cost,
        ``PlannerSettings.edge_cost``), shape (E,); ``None`` for none.
    """

    planner: str
    nodes: FloatArray
    kinds: NDArray[np.int8]
    costs: FloatArray
    edges: NDArray[np.intp]
    start: int
    goal: int
    passages: tuple[PassageNode, ...] = ()
    reason: str = ''
    edge_costs: FloatArray | None = None

    @property
    def passage_count(self) -> int:
        return int(np.count_nonzero(self.kinds == NodeKind.PASSAGE))

    def path_cost(self, ids: Sequence[int], path: FloatArray) -> float:
        """
        Return the search objective of a path through nodes ``ids`` with vertices ``path``.

        Length plus the node costs, plus the edge costs of its roadmap edges (a shortcut
        that is no roadmap edge runs in free space and costs its length only).
        """
        cost = path_length(path) + float(np.sum(self.costs[list(ids)]))
        if self.edge_costs is not None and len(ids) > 1 and len(self.edges):
            lookup = {(int(u), int(v)): float(c) for (u, v), c in zip(self.edges, self.edge_costs)}
            for u, v in zip(ids[:-1], ids[1:]):
                cost += lookup.get((min(u, v), max(u, v)), 0.0)
        return cost

    def edge_lengths(self) -> FloatArray:
        """Euclidean length of every edge [m], shape (E,)."""
        if len(self.edges) == 0:
            return np.zeros(0)
        return np.linalg.norm(self.nodes[self.edges[:, 0]] - self.nodes[self.edges[:, 1]],
                              axis=1)

    def to_networkx(self) -> nx.Graph:
        """Return the roadmap as a networkx graph (``pos``, ``cost``, ``kind``; ``length``)."""
        graph = nx.Graph()
        for k, (pos, kind, cost) in enumerate(zip(self.nodes, self.kinds, self.costs)):
            graph.add_node(k, pos=(float(pos[0]), float(pos[1])), cost=float(cost),
                           kind=NodeKind(int(kind)).name.lower())
        for (u, v), length in zip(self.edges, self.edge_lengths()):
            graph.add_edge(int(u), int(v), length=float(length))
        return graph


@dataclass(frozen=True, slots=True)
class Plan:
    """
    A path found on a roadmap.

    :param path: the path's vertices from start to goal, shape (n, 2).
    :param waypoints: the path resampled every ``waypoint_spacing`` metres, shape (m, 2).
    :param node_ids: roadmap node index of every path vertex after the first
        ``lead_in``.
    :param length_m: path length [m].
    :param cost: the search objective: length plus the node (and edge) costs of the path.
    :param lead_in: how many leading path vertices retrace the robot's own trail to where
        the roadmap's path starts (:func:`svg_mppi_ros.planning.retreat.plan_with_retreat`);
        they are no roadmap nodes.
    """

    planner: str
    path: FloatArray
    waypoints: FloatArray
    node_ids: tuple[int, ...]
    length_m: float
    cost: float
    roadmap: RoadMap = field(repr=False)
    lead_in: int = 0

    @property
    def passage_ids(self) -> tuple[int, ...]:
        """Roadmap indices of the passage nodes the path goes through."""
        kinds = self.roadmap.kinds
        return tuple(k for k in self.node_ids if kinds[k] == NodeKind.PASSAGE)
