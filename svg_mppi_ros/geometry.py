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
"""Planar geometry: box footprints, inflated margins and vectorised segment tests."""

from __future__ import annotations

import math
from typing import Sequence, TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray

if TYPE_CHECKING:                   # geometry reads a box's fields; it needs no import
    from svg_mppi_ros.world.model import BoxObstacle

__all__ = [
    'ConvexSet', 'FloatArray', 'box_corners', 'inflate_box', 'obstacle_corners', 'separation',
    'yaw_of_quaternion',
]

FloatArray = NDArray[np.float64]


def yaw_of_quaternion(x: float, y: float, z: float, w: float) -> float:
    """Return the yaw (rotation about z, REP 103) of a unit quaternion; NaN stays NaN."""
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def box_corners(x: float, y: float, yaw: float, length: float, width: float) -> FloatArray:
    """
    Return the four corners of an oriented rectangle, counter-clockwise.

    :param length: extent along the box's own x axis [m].
    :param width: extent along the box's own y axis [m].
    :return: array of shape (4, 2).
    """
    c, s = math.cos(yaw), math.sin(yaw)
    half = np.array([[1.0, 1.0], [-1.0, 1.0], [-1.0, -1.0], [1.0, -1.0]])
    half *= (0.5 * length, 0.5 * width)
    rot = np.array([[c, -s], [s, c]])
    return half @ rot.T + (x, y)


def obstacle_corners(obstacle: BoxObstacle) -> FloatArray:
    """Return the obstacle's footprint corners, shape (4, 2), counter-clockwise."""
    p = obstacle.pose
    return box_corners(p.x, p.y, p.yaw, obstacle.size[0], obstacle.size[1])


def separation(pose_a: Sequence[float], size_a: Sequence[float], pose_b: Sequence[float],
               size_b: Sequence[float]) -> FloatArray:
    """
    Return the shortest translation of rectangle b that ends its overlap with rectangle a.

    Separating-axis test over the four edge normals; zero when they do not overlap.

    :param pose_a: (x, y, yaw) of a; ``size_a`` its (length, width) [m].
    :return: shape (2,), the move of b [m].

    >>> separation((0, 0, 0), (1, 1), (0.9, 0, 0), (1, 1)).round(3).tolist()
    [0.1, 0.0]
    """
    centre = np.asarray(pose_b[:2], float) - np.asarray(pose_a[:2], float)
    axes_a = _box_axes(pose_a[2])
    axes_b = _box_axes(pose_b[2])
    half_a = 0.5 * np.asarray(size_a[:2], float)
    half_b = 0.5 * np.asarray(size_b[:2], float)
    best = (math.inf, np.zeros(2))
    for axis in np.vstack([axes_a, axes_b]):
        reach = np.abs(axes_a @ axis) @ half_a + np.abs(axes_b @ axis) @ half_b
        offset = float(centre @ axis)
        overlap = reach - abs(offset)
        if overlap <= 0.0:
            return np.zeros(2)
        if overlap < best[0]:
            best = (overlap, axis * overlap * (1.0 if offset >= 0.0 else -1.0))
    return best[1]


def _box_axes(yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s], [-s, c]])


def inflate_box(corners: FloatArray, margin: float) -> FloatArray:
    """
    Inflate convex counter-clockwise polygons by ``margin`` as circumscribed polygons.

    Each corner is replaced by two vertices so that every edge of the result is tangent
    to the exact (rounded) buffer of radius ``margin``: the result contains every point
    within ``margin`` of the polygon, and its vertices lie only 8 % further out than the
    margin (the paper's inflation by the safety margin r, Sec. II-B).

    :param corners: shape (V, 2) or a stack (P, V, 2), counter-clockwise, convex.
    :return: shape (2V, 2) or (P, 2V, 2), counter-clockwise. For a rectangle, an octagon.
    """
    corners = np.asarray(corners, dtype=float)
    if margin <= 0.0:
        return corners.copy()
    prev_pts = np.roll(corners, 1, axis=-2)
    next_pts = np.roll(corners, -1, axis=-2)
    t_in = _unit(corners - prev_pts)
    t_out = _unit(next_pts - corners)
    n_in = np.stack([t_in[..., 1], -t_in[..., 0]], axis=-1)    # normal of the arriving edge
    n_out = np.stack([t_out[..., 1], -t_out[..., 0]], axis=-1)  # normal of the leaving edge
    # Tangent offsets along the half-angle; exact for right angles, conservative otherwise.
    turn = np.arccos(np.clip(np.sum(n_in * n_out, axis=-1), -1.0, 1.0))
    k = np.tan(0.25 * turn)[..., None]
    out = np.empty(corners.shape[:-2] + (2 * corners.shape[-2], 2))
    out[..., 0::2, :] = corners + margin * (n_in + k * t_in)
    out[..., 1::2, :] = corners + margin * (n_out - k * t_out)
    return out


def _unit(v: FloatArray) -> FloatArray:
    return v / np.linalg.norm(v, axis=-1, keepdims=True)


def _outward_normals(a: FloatArray, b: FloatArray) -> FloatArray:
    d = _unit(b - a)
    return np.stack([d[..., 1], -d[..., 0]], axis=-1)


class ConvexSet:
    """
    A stack of convex polygons with the same vertex count, as half-planes.

    Polygon ``p`` is ``{x : n[p, k] . x <= c[p, k] for all k}``. Tests are vectorised over
    many points or segments at once (no Python loop over edges or polygons).
    """

    def __init__(self, polygons: Sequence[FloatArray] | FloatArray) -> None:
        self.vertices = np.asarray(polygons, dtype=float).reshape(-1, _vertex_count(polygons), 2)
        nxt = np.roll(self.vertices, -1, axis=1)
        self.normals = _outward_normals(self.vertices, nxt)               # (P, V, 2)
        self.offsets = np.einsum('pvi,pvi->pv', self.normals, self.vertices)  # (P, V)
        self.lo = self.vertices.min(axis=1)                               # (P, 2)
        self.hi = self.vertices.max(axis=1)

    def __len__(self) -> int:
        return len(self.vertices)

    def contains(self, points: FloatArray, eps: float = 1e-9) -> NDArray[np.bool_]:
        """
        Tell which points lie strictly inside which polygon (more than ``eps`` deep).

        :param points: shape (N, 2).
        :return: bool array of shape (N, P).
        """
        if len(self) == 0 or len(points) == 0:
            return np.zeros((len(points), len(self)), dtype=bool)
        side = np.einsum('pvi,ni->npv', self.normals, points) - self.offsets[None]
        return np.all(side < -eps, axis=2)

    def excess(self, points: FloatArray) -> FloatArray:
        """
        Return max_k (n_k . x - c_k) for every point and polygon, shape (N, P).

        Negative inside, positive outside. For polygons from :func:`inflate_box` with
        margin r, ``r + excess`` is the largest margin whose inflated polygon still leaves
        the point outside (the polygon's own "distance", not the Euclidean one).
        """
        if len(self) == 0 or len(points) == 0:
            return np.zeros((len(points), len(self)))
        side = (self.normals[None, :, :, 0] * points[:, None, None, 0]
                + self.normals[None, :, :, 1] * points[:, None, None, 1] - self.offsets[None])
        return side.max(axis=2)

    def candidate_pairs(self, a: FloatArray, b: FloatArray, eps: float = 1e-7
                        ) -> tuple[NDArray[np.intp], NDArray[np.intp]]:
        """
        Return the (segment, polygon) pairs whose bounding boxes overlap.

        :param a: segment starts, shape (E, 2).
        :param b: segment ends, shape (E, 2).
        :return: (segment indices, polygon indices).
        """
        empty = np.zeros(0, dtype=np.intp)
        if len(self) == 0 or len(a) == 0:
            return empty, empty
        seg_lo = np.minimum(a, b)
        seg_hi = np.maximum(a, b)
        overlap = ((seg_lo[:, None, 0] <= self.hi[None, :, 0] - eps)
                   & (seg_hi[:, None, 0] >= self.lo[None, :, 0] + eps)
                   & (seg_lo[:, None, 1] <= self.hi[None, :, 1] - eps)
                   & (seg_hi[:, None, 1] >= self.lo[None, :, 1] + eps))
        return np.nonzero(overlap)

    def clip(self, a: FloatArray, b: FloatArray, seg: NDArray[np.intp], poly: NDArray[np.intp],
             eps: float | FloatArray = 1e-7) -> NDArray[np.bool_]:
        """
        Tell whether segment ``seg[m]`` passes through the interior of polygon ``poly[m]``.

        A segment counts as crossing when it enters the polygon with every edge moved
        inwards by ``eps``, so segments that run along an edge or touch a vertex
        (visibility-graph edges between the polygon's own vertices) do not. For a
        polygon from :func:`inflate_box` with margin r, ``eps = r - d`` tests the box
        inflated by d instead. Cyrus-Beck clipping, vectorised over pairs.

        :param a: segment starts, shape (E, 2); ``b`` the ends.
        :param eps: inward shift [m], a number or one per pair, shape (M,).
        :return: shape (M,).
        """
        ax, ay = a[seg, 0:1], a[seg, 1:2]
        dx, dy = b[seg, 0:1] - ax, b[seg, 1:2] - ay
        nx, ny = self.normals[poly, :, 0], self.normals[poly, :, 1]
        shift = np.reshape(eps, (-1, 1)) if np.ndim(eps) else eps
        na = nx * ax + ny * ay - (self.offsets[poly] - shift)  # <= 0: inside at t = 0
        nd = nx * dx + ny * dy
        entering = nd < -1e-15
        leaving = nd > 1e-15
        outside_parallel = np.any(~entering & ~leaving & (na > 0.0), axis=1)
        with np.errstate(divide='ignore', invalid='ignore'):
            t = -na / nd
        t_enter = np.max(np.where(entering, t, 0.0), axis=1, initial=0.0)
        t_exit = np.min(np.where(leaving, t, 1.0), axis=1, initial=1.0)
        return (~outside_parallel) & (t_exit - t_enter > 1e-12)

    def crossed(self, a: FloatArray, b: FloatArray, eps: float = 1e-7) -> NDArray[np.bool_]:
        """
        Tell which segments cross which polygon's interior.

        :return: bool array of shape (E, P).
        """
        out = np.zeros((len(a), len(self)), dtype=bool)
        ei, pi = self.candidate_pairs(a, b, eps)
        hit = self.clip(a, b, ei, pi, eps)
        out[ei[hit], pi[hit]] = True
        return out


def _vertex_count(polygons: Sequence[FloatArray] | FloatArray) -> int:
    if len(polygons) == 0:
        return 4
    return len(polygons[0])
