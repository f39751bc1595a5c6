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
"""Footprints, inflated margins and the vectorised segment tests."""

import math

import numpy as np
import pytest
from shapely.geometry import LineString, Point, Polygon
from svg_mppi_ros.geometry import box_corners, ConvexSet, inflate_box


def test_box_corners_rotate_about_the_centre():
    corners = box_corners(1.0, 2.0, math.pi / 2, 2.0, 1.0)
    # Length 2 along the box's x axis, which now points along world y.
    assert corners.min(axis=0) == pytest.approx([0.5, 1.0])
    assert corners.max(axis=0) == pytest.approx([1.5, 3.0])
    assert Polygon(corners).exterior.is_ccw


def test_octagon_circumscribes_the_rounded_margin():
    corners = box_corners(0.0, 0.0, 0.4, 1.0, 0.6)
    octagon = inflate_box(corners, 0.3)
    assert octagon.shape == (8, 2)
    poly = Polygon(octagon)
    assert poly.exterior.is_ccw
    # Every point within r of the box is inside, and no vertex is more than
    # r / cos(pi/8) (8 % more) away from the box.
    assert poly.buffer(1e-9).contains(Polygon(corners).buffer(0.3, quad_segs=64))
    box = Polygon(corners)
    dists = [box.distance(Point(v)) for v in octagon]
    assert max(dists) == pytest.approx(0.3 / math.cos(math.pi / 8))
    # Each octagon edge is tangent to the rounded margin: its midpoint lies at r.
    mids = 0.5 * (octagon + np.roll(octagon, -1, axis=0))
    assert [box.distance(Point(m)) for m in mids] == pytest.approx([0.3] * 8)


def test_contains_is_strict():
    square = ConvexSet([box_corners(0.0, 0.0, 0.0, 2.0, 2.0)])
    inside = square.contains(np.array([[0.0, 0.0], [1.0, 0.0], [1.5, 0.0], [0.999, 0.999]]))
    assert inside[:, 0].tolist() == [True, False, False, True]


@pytest.mark.parametrize('a, b, crosses', [
    ((-2.0, 0.0), (2.0, 0.0), True),     # straight through
    ((-2.0, 1.0), (2.0, 1.0), False),    # along the top edge
    ((-2.0, 2.0), (0.0, 1.0), False),    # ends on the edge
    ((1.0, 1.0), (2.0, 3.0), False),     # leaves from a vertex outwards
    ((1.0, 1.0), (-1.0, -1.0), True),    # diagonal between two vertices
    ((-2.0, 1.5), (2.0, 1.5), False),    # misses
    ((0.2, 0.2), (0.3, 0.3), True),      # wholly inside
])
def test_clip_counts_only_the_interior(a, b, crosses):
    square = box_corners(0.0, 0.0, 0.0, 2.0, 2.0)
    set_ = ConvexSet([square])
    got = set_.crossed(np.array([a]), np.array([b]))[0, 0]
    assert got == crosses


def test_clip_agrees_with_shapely_on_random_segments():
    rng = np.random.default_rng(3)
    polys = np.array([inflate_box(box_corners(*rng.uniform(-3, 3, 2), rng.uniform(-3, 3),
                                              *rng.uniform(0.3, 1.5, 2)), 0.3)
                      for _ in range(6)])
    set_ = ConvexSet(polys)
    a = rng.uniform(-4, 4, (300, 2))
    b = rng.uniform(-4, 4, (300, 2))
    got = set_.crossed(a, b)
    shrunk = [Polygon(p).buffer(-1e-6) for p in polys]
    expected = np.array([[LineString([p, q]).intersects(s) for s in shrunk]
                         for p, q in zip(a, b)])
    assert got.any() and not got.all()
    assert np.array_equal(got, expected)


def test_excess_measures_octagon_distance():
    corners = box_corners(0.0, 0.0, 0.0, 1.0, 1.0)
    margins = ConvexSet([inflate_box(corners, 0.3)])
    # Straight out from a face, the octagon measure is the Euclidean distance.
    assert 0.3 + margins.excess(np.array([[0.7, 0.0]]))[0, 0] == pytest.approx(0.2)
    # Diagonally out from a corner, the octagon measure is the diagonal face's offset.
    point = np.array([[0.5 + 0.1, 0.5 + 0.1]])
    assert 0.3 + margins.excess(point)[0, 0] == pytest.approx(0.2 / math.sqrt(2) * 1.0, rel=1e-6)
