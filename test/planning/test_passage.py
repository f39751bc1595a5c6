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
"""Passage nodes against hand-computed numbers (paper Eq. 1-2, three-stage construction)."""

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Polygon
from svg_mppi_ros.geometry import box_corners
from svg_mppi_ros.planning.passage import (backing_masses, boundary_gamma, edge_push_costs,
                                           node_cost, passage_boundaries, passage_nodes,
                                           polygons_overlap, route_push_cost,
                                           segment_box_distance)
from svg_mppi_ros.world import BoxObstacle, Pose2D

R = 0.3
# Two unit squares side by side: i spans x [-0.5, 0.5], j spans x [0.9, 1.9]; gap 0.4.
BOX_I = box_corners(0.0, 0.0, 0.0, 1.0, 1.0)
BOX_J = box_corners(1.4, 0.0, 0.0, 1.0, 1.0)


def nodes_for(mass_i, mass_j, movable_i=True, movable_j=True, box_j=BOX_J, binary=False):
    masses = np.array([[mass_i, mass_j]])
    pushable = np.array([[movable_i, movable_j]])
    shift = np.ones((1, 2)) if binary else np.where(pushable, masses, math.inf)
    cost = np.zeros((1, 2)) if binary else np.where(pushable, masses, 0.0)
    return passage_nodes([(0, 1)], BOX_I[None], box_j[None], shift, cost, R)


def test_gamma_is_the_heavier_share():
    # gamma = m_j / (m_i + m_j): 20 / (5 + 20).
    assert boundary_gamma(5.0, 20.0) == pytest.approx(0.8)
    assert boundary_gamma(20.0, 5.0) == pytest.approx(0.2)
    assert boundary_gamma(7.0, math.inf) == 1.0
    assert boundary_gamma(math.inf, 7.0) == 0.0


def test_node_cost_eq2_by_hand():
    # max(0, 1 - 0.1/0.3) 5 + max(0, 1 - 0.25/0.3) 20 = 10/3 + 10/3.
    assert node_cost(0.1, 0.25, 5.0, 20.0, R) == pytest.approx(20.0 / 3.0)
    # Farther than r from both: free.
    assert node_cost(0.31, 0.4, 5.0, 20.0, R) == 0.0


def test_boundaries_of_two_facing_squares():
    found, gap = passage_boundaries(BOX_I[None], BOX_J[None], 2 * R)
    assert gap[0] == pytest.approx(0.4)
    ends = sorted(tuple(np.round(b.ravel(), 9)) for b in found[0])
    # Entry and exit: from i's facing corners to j's, at y = -0.5 and y = +0.5.
    assert ends == [(0.5, -0.5, 0.9, -0.5), (0.5, 0.5, 0.9, 0.5)]


def test_nodes_shift_towards_the_lighter_box():
    nodes = nodes_for(5.0, 20.0)
    assert len(nodes) == 2
    for node in nodes:
        # v_z = v_j + 0.8 (v_i - v_j): x = 0.9 - 0.8 * 0.4 = 0.58, 0.08 from the light box.
        assert node.position[0] == pytest.approx(0.58)
        assert abs(node.position[1]) == pytest.approx(0.5)
        assert node.distances == pytest.approx((0.08, 0.32))
        # Eq. 2: (1 - 0.08 / 0.3) 5 + 0 (0.32 > r).
        assert node.cost == pytest.approx((1 - 0.08 / 0.3) * 5.0)
    swapped = nodes_for(20.0, 5.0)
    assert swapped[0].position[0] == pytest.approx(0.9 - 0.2 * 0.4)


def test_immovable_neighbour_adds_no_mass_and_pulls_the_node_to_the_light_box():
    nodes = nodes_for(5.0, 40.0, movable_j=False)
    for node in nodes:
        assert node.position[0] == pytest.approx(0.5)   # on the light box, outside j
        assert node.distances == pytest.approx((0.0, 0.4))
        assert node.cost == pytest.approx(5.0)            # (1 - 0) 5 + no term for j


def test_binary_policy_uses_the_midpoint_without_cost():
    nodes = nodes_for(5.0, 20.0, binary=True)
    assert [n.position[0] for n in nodes] == pytest.approx([0.7, 0.7])
    assert [n.cost for n in nodes] == [0.0, 0.0]


def test_no_passage_across_a_wide_gap():
    far = box_corners(1.6, 0.0, 0.0, 1.0, 1.0)      # gap 0.6 = 2r
    assert nodes_for(5.0, 20.0, box_j=far) == []


def test_no_passage_between_overlapping_or_touching_boxes():
    overlap = box_corners(0.8, 0.3, 0.5, 1.0, 1.0)
    touch = box_corners(1.0, 0.0, 0.0, 1.0, 1.0)
    assert polygons_overlap(BOX_I[None], overlap[None])[0]
    assert polygons_overlap(BOX_I[None], touch[None])[0]
    assert not polygons_overlap(BOX_I[None], BOX_J[None])[0]
    assert nodes_for(5.0, 20.0, box_j=overlap) == []
    assert nodes_for(5.0, 20.0, box_j=touch) == []


def test_corner_to_corner_gap_gives_one_node():
    # Only the facing corners (0.5, 0.5) and (0.8, 0.8) are within 2r: a flat hull.
    diagonal = box_corners(1.3, 1.3, 0.0, 1.0, 1.0)
    nodes = nodes_for(10.0, 10.0, box_j=diagonal)
    assert len(nodes) == 1
    assert nodes[0].position == pytest.approx([0.65, 0.65])
    d = 0.15 * math.sqrt(2.0)
    assert nodes[0].cost == pytest.approx(2 * (1 - d / R) * 10.0)


def behind_i(nodes, gap_left, mass_k=12.0, pushable_k=True, movable_j=True):
    """backing_masses for BOX_I, BOX_J and a unit box K ``gap_left`` to the left of i."""
    box_k = box_corners(-1.0 - gap_left, 0.0, 0.0, 1.0, 1.0)
    corners = np.array([BOX_I, BOX_J, box_k])
    masses = np.array([5.0, 20.0 if movable_j else math.inf, mass_k])
    pushable = np.array([True, movable_j, pushable_k])
    return backing_masses(nodes, corners, masses, pushable, R, blocked_mass=30.0)


def test_backing_counts_what_the_pushed_box_must_shove():
    # Nodes 0.08 from i and 0.32 from j: i must give r - 0.08 = 0.22 m to the left, j
    # nothing (it is beyond r). K 0.15 m left of i lies in that sweep, at 0.25 m it does not.
    nodes = nodes_for(5.0, 20.0)
    assert behind_i(nodes, 0.15) == {(0, 1): (12.0, 0.0)}
    assert behind_i(nodes, 0.15, mass_k=40.0, pushable_k=False) == {(0, 1): (30.0, 0.0)}
    assert behind_i(nodes, 0.25) == {}


def test_backing_lets_the_room_beyond_r_on_the_other_side_count():
    # An immovable j 0.4 m away: the node sits on i (Eq. 1), but the robot may use the
    # 0.1 m beyond r on j's side, so i gives 0.3 - 0.1 = 0.2 m, not 0.3.
    nodes = nodes_for(5.0, 40.0, movable_j=False)
    assert behind_i(nodes, 0.15, movable_j=False) == {(0, 1): (12.0, 0.0)}
    assert behind_i(nodes, 0.25, movable_j=False) == {}


def test_backed_masses_move_the_node_and_enter_eq2():
    # i weighs 5 + 12 behind it: gamma = 20 / 37, and Eq. 2 charges 17 kg on i's side.
    behind = np.array([[12.0, 0.0]])
    masses = np.array([[5.0, 20.0]]) + behind
    nodes = passage_nodes([(0, 1)], BOX_I[None], BOX_J[None], masses, masses, R, behind)
    d_i = 0.4 * (1 - 20.0 / 37.0)
    for node in nodes:
        assert node.position[0] == pytest.approx(0.5 + d_i)
        assert node.behind == (12.0, 0.0)
        assert node.cost == pytest.approx((1 - d_i / R) * 17.0 + (1 - (0.4 - d_i) / R) * 20.0)


def test_segment_box_distance_matches_shapely():
    rng = np.random.default_rng(4)
    boxes = np.array([box_corners(*rng.uniform(-1, 1, 2), rng.uniform(-3, 3),
                                  *rng.uniform(0.2, 1.0, 2)) for _ in range(300)])
    a = rng.uniform(-2, 2, (300, 2))
    b = a + rng.uniform(-1.5, 1.5, (300, 2))
    b[:20] = a[:20]                      # points, too
    got = segment_box_distance(a, b, boxes)
    want = [LineString([p, q]).distance(Polygon(c)) if np.any(p != q)
            else Polygon(c).distance(LineString([p, p + 1e-12])) for p, q, c in zip(a, b, boxes)]
    assert got == pytest.approx(want, abs=1e-9)
    assert np.count_nonzero(got == 0.0) > 10 and np.count_nonzero(got > 0.3) > 20


def test_edge_push_cost_is_eq2_of_the_depth_beyond_the_ends():
    # BOX_I spans x, y in [-0.5, 0.5]; 12 kg. An edge along y = 0.6 from x = -2 to 2 comes
    # 0.1 m from it (depth 1 - 0.1 / 0.3 = 2/3), its ends are far: 12 * 2/3 = 8.
    masses = np.array([12.0])
    a, b = np.array([[-2.0, 0.6]]), np.array([[2.0, 0.6]])
    assert edge_push_costs(a, b, BOX_I[None], masses, R) == pytest.approx([8.0])
    # An end already 0.1 m deep pays nothing more, nor does an edge whose deepest point
    # is its end. One cutting the corner (0.5, 0.5) along x + y = 1.05, 0.05 / sqrt(2) m
    # from it, with both ends 0.25 m off the faces, pays the difference of the depths.
    assert edge_push_costs(np.array([[0.0, 0.6]]), b, BOX_I[None], masses, R) == \
        pytest.approx([0.0])
    assert edge_push_costs(np.array([[-2.0, 0.7]]), np.array([[0.0, 0.6]]), BOX_I[None],
                           masses, R) == pytest.approx([0.0])
    corner = edge_push_costs(np.array([[0.3, 0.75]]), np.array([[0.75, 0.3]]), BOX_I[None],
                             masses, R)
    assert corner == pytest.approx([12.0 * ((1 - 0.05 / math.sqrt(2) / R) - (1 - 0.25 / R))])
    passing = edge_push_costs(np.array([[-2.0, 0.62]]), np.array([[2.0, 0.62]]), BOX_I[None],
                              masses, R)
    assert passing == pytest.approx([12.0 * (1.0 - 0.12 / R)])
    # Outside the margin, an immovable obstacle (mass 0) or a skipped pair: nothing.
    assert edge_push_costs(np.array([[-2.0, 0.85]]), np.array([[2.0, 0.85]]), BOX_I[None],
                           masses, R) == pytest.approx([0.0])
    assert edge_push_costs(a, b, BOX_I[None], np.array([0.0]), R) == pytest.approx([0.0])
    assert edge_push_costs(a, b, BOX_I[None], masses, R, np.array([[True]])) == \
        pytest.approx([0.0])
    # Two boxes along one edge add up.
    both = np.stack([BOX_I, box_corners(0.0, 1.2, 0.0, 1.0, 1.0)])
    assert edge_push_costs(a, b, both, np.array([12.0, 6.0]), R) == \
        pytest.approx([12.0 * 2 / 3 + 6.0 * 2 / 3])


def test_route_push_cost_is_eq2_over_the_route():
    box = BoxObstacle('b', (1.0, 1.0, 0.5), Pose2D(0.5, 0.5, 0.0), 12.0)
    path = np.array([[-1.0, 1.1], [2.0, 1.1]])          # 0.1 m off the box's top face
    # max(0, 1 - 0.1 / 0.3) x 12 kg = 8
    assert route_push_cost(path, [box], 0.3, {'b': 12.0}) == pytest.approx(8.0)
    assert route_push_cost(path, [box], 0.3, {'b': 24.0}, scale=0.5) == pytest.approx(8.0)
    assert route_push_cost(path, [box], 0.3, {}) == 0.0
