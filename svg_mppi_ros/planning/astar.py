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
"""A* over a roadmap with edge length plus node cost and a Euclidean heuristic."""

from __future__ import annotations

import heapq

import numpy as np

from svg_mppi_ros.planning.roadmap import RoadMap

__all__ = ['astar']


def astar(roadmap: RoadMap) -> list[int] | None:
    """
    Find the cheapest path from ``roadmap.start`` to ``roadmap.goal`` (paper Sec. III-A).

    The cost of a path is its length plus the node cost of every node on it; an edge
    (u, v) weighs |u - v| + (C_u + C_v) / 2 (+ its own cost, if the roadmap has edge
    costs), so an interior node pays its whole cost and start and goal (cost 0) nothing.
    The Euclidean distance to the goal is an admissible heuristic since node and edge
    costs are non-negative.

    :return: node indices from start to goal, or ``None`` if the goal is unreachable.
    """
    start, goal = roadmap.start, roadmap.goal
    if goal < 0 or start < 0:
        return None
    nodes = roadmap.nodes
    if start == goal or np.linalg.norm(nodes[start] - nodes[goal]) <= 1e-9:
        return [start]
    n = len(nodes)
    edges = roadmap.edges
    if len(edges) == 0:
        return None
    weights = roadmap.edge_lengths() + 0.5 * (roadmap.costs[edges[:, 0]]
                                              + roadmap.costs[edges[:, 1]])
    if roadmap.edge_costs is not None:
        weights = weights + roadmap.edge_costs
    # CSR adjacency, both directions.
    src = np.concatenate([edges[:, 0], edges[:, 1]])
    dst = np.concatenate([edges[:, 1], edges[:, 0]])
    wgt = np.concatenate([weights, weights])
    order = np.argsort(src, kind='stable')
    dst, wgt = dst[order].tolist(), wgt[order].tolist()
    indptr = np.searchsorted(src[order], np.arange(n + 1)).tolist()
    heuristic = np.linalg.norm(nodes - nodes[goal], axis=1).tolist()

    best = [float('inf')] * n
    parent = [-1] * n
    closed = [False] * n
    best[start] = 0.0
    frontier = [(heuristic[start], 0.0, start)]
    while frontier:
        _, g, u = heapq.heappop(frontier)
        if closed[u]:
            continue
        if u == goal:
            path = [u]
            while path[-1] != start:
                path.append(parent[path[-1]])
            return path[::-1]
        closed[u] = True
        for k in range(indptr[u], indptr[u + 1]):
            v = dst[k]
            if closed[v]:
                continue
            candidate = g + wgt[k]
            if candidate < best[v]:
                best[v] = candidate
                parent[v] = u
                heapq.heappush(frontier, (candidate + heuristic[v], candidate, v))
    return None
