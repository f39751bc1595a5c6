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
"""A* on edge length plus node cost."""

import networkx as nx
import numpy as np
import pytest
from svg_mppi_ros.planning.astar import astar
from svg_mppi_ros.planning.roadmap import NodeKind, RoadMap


def roadmap(nodes, edges, costs=None):
    nodes = np.asarray(nodes, float)
    costs = np.zeros(len(nodes)) if costs is None else np.asarray(costs, float)
    kinds = np.full(len(nodes), NodeKind.FREE, np.int8)
    return RoadMap('test', nodes, kinds, costs, np.asarray(edges, np.intp).reshape(-1, 2), 0, 1)


def test_costly_node_is_avoided_when_the_detour_is_cheaper():
    # start (0, 0), goal (4, 0); via (2, 0) is 4 m but costs 3; via (2, 2) is 5.66 m.
    nodes = [(0, 0), (4, 0), (2, 0), (2, 2)]
    edges = [(0, 2), (2, 1), (0, 3), (3, 1)]
    assert astar(roadmap(nodes, edges, [0, 0, 3.0, 0])) == [0, 3, 1]
    assert astar(roadmap(nodes, edges, [0, 0, 1.0, 0])) == [0, 2, 1]


def test_unreachable_goal_gives_none():
    assert astar(roadmap([(0, 0), (1, 0), (0, 1)], [(0, 2)])) is None
    assert astar(roadmap([(0, 0), (1, 0)], np.zeros((0, 2)))) is None


@pytest.mark.parametrize('seed', range(5))
def test_matches_dijkstra_on_random_graphs(seed):
    rng = np.random.default_rng(seed)
    nodes = rng.uniform(0, 10, (40, 2))
    costs = rng.uniform(0, 5, 40) * (rng.random(40) < 0.3)
    costs[:2] = 0.0
    pairs = np.array([(i, j) for i in range(40) for j in range(i + 1, 40) if rng.random() < 0.15])
    rm = roadmap(nodes, pairs, costs)
    graph = nx.Graph()
    for (u, v), length in zip(pairs, rm.edge_lengths()):
        graph.add_edge(int(u), int(v), weight=length + 0.5 * (costs[u] + costs[v]))
    ids = astar(rm)
    try:
        expected = nx.dijkstra_path_length(graph, 0, 1)
    except (nx.NetworkXNoPath, nx.NodeNotFound):
        assert ids is None
        return
    got = sum(graph[u][v]['weight'] for u, v in zip(ids[:-1], ids[1:]))
    assert got == pytest.approx(expected)
