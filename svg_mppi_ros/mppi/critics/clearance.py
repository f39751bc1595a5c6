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
"""Path-clearance cost (beyond the paper): leave pushed boxes beside the path, not on it."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData, register, Registered

__all__ = ['PathClearanceCritic', 'distance_to_polyline', 'nearest_on_polyline']


def distance_to_polyline(points: FloatArray, line: FloatArray) -> FloatArray:
    """
    Return each point's distance to a polyline.

    :param points: shape (..., 2).
    :param line: vertices, shape (n, 2), n >= 1.
    :return: shape (...).
    """
    return _nearest(points, line)[0]


def nearest_on_polyline(points: FloatArray, line: FloatArray
                        ) -> tuple[FloatArray, FloatArray]:
    """
    Return each point's distance to a polyline and the unit direction from it.

    The direction points from the nearest point of the line to the point; for a point
    on the line, it is the left normal of the segment it lies on (of +x for a
    one-vertex line).

    :param points: shape (..., 2).
    :param line: vertices, shape (n, 2), n >= 1.
    :return: distances, shape (...), and directions, shape (..., 2).
    """
    d, gap, seg = _nearest(points, line)
    normal = np.stack([-seg[..., 1], seg[..., 0]], axis=-1)
    normal /= np.maximum(np.linalg.norm(normal, axis=-1, keepdims=True), 1e-12)
    on_line = d < 1e-9
    direction = np.where(on_line[..., None], normal, gap / np.maximum(d, 1e-12)[..., None])
    return d, direction


def _nearest(points: FloatArray, line: FloatArray
             ) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Distance to the polyline, offset from its nearest point, and that segment's vector."""
    p = np.asarray(points, float)
    line = np.asarray(line, float).reshape(-1, 2)
    if len(line) == 1:
        a = line[:1]
        ab = np.array([[1.0, 0.0]])
        t = np.zeros(p.shape[:-1] + (1,))
    else:
        a, b = line[:-1], line[1:]                          # (S, 2)
        ab = b - a
        length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-12)
        t = np.clip(np.sum((p[..., None, :] - a) * ab, axis=-1) / length2, 0.0, 1.0)
    gap = p[..., None, :] - (a + t[..., None] * ab)         # (..., S, 2)
    dist = np.linalg.norm(gap, axis=-1)                     # (..., S)
    best = np.argmin(dist, axis=-1)[..., None]
    d = np.take_along_axis(dist, best, axis=-1)[..., 0]
    g = np.take_along_axis(gap, best[..., None], axis=-2)[..., 0, :]
    return d, g, ab[best[..., 0]]


@register
@dataclass(frozen=True, slots=True)
class PathClearanceCritic(Registered):
    """
    c_clear = how far the movable boxes end up inside the robot's corridor along the path.

    For every movable box near the robot and every rollout: d is the distance of its
    final centre from the rest of the path (from the robot's waypoint to the goal), n the
    direction from the path to the centre, and h = |hx (n . u_x)| + |hy (n . u_y)| the
    box's extent towards the path (the support of its footprint along n, with u_x, u_y
    its axes at its final yaw). The box intrudes e = max(0, h + half_width - d) into the
    corridor the robot's footprint sweeps along the path: its near face is d - h from
    the path, and the robot needs half its width. Summed over the boxes. A box shoved
    along the path stays in the corridor (e stays h + half_width); one pushed aside leaves
    it. Normalised over the batch to [0, 1] (min subtracted, so boxes that no rollout
    moves add nothing); zeros without physics or without boxes.

    The paper has no such term; without it MPPI, which sees 2 s ahead, pushes a box in
    front of itself down the path until box and robot jam at the goal or against a wall.

    ``circle`` measures the box by its circumscribed radius instead of h (the first form
    of this term). That counts a long box lying beside the path, its face already half
    the robot's width away, as up to its half-diagonal minus its half-width in the way,
    and so pays the robot for shoving boxes that are out of its way further still.

    :param half_width: half the robot's width [m].
    """

    EQUATION: ClassVar[float] = 9
    SUMMARY: ClassVar[str] = ('the path-clearance cost (beyond the paper: pushed boxes '
                              'should end beside the path)')

    weight: float = 1.0
    half_width: float = 0.2585
    eps: float = 1e-9
    circle: bool = False
    name: str = 'path_clearance'

    @classmethod
    def create(cls, weights, settings) -> PathClearanceCritic:
        """Build it from the weights and the MPPI settings' ``clearance_measure``."""
        return cls(weight=weights.path_clearance, circle=settings.clearance_measure == 'circle')

    def __call__(self, data: CriticData) -> FloatArray:
        bodies = data.batch.bodies
        k = data.batch.samples
        if self.weight == 0.0 or bodies is None or bodies.end.shape[1] == 0:
            return np.zeros(k)
        start = data.batch.states[0, 0, :2]
        first = int(np.argmin(np.linalg.norm(data.waypoints - start, axis=1)))
        rest = data.waypoints[first:]
        if self.circle:
            d = distance_to_polyline(bodies.end[:, :, :2], rest)        # (K, B)
            extent = bodies.radius[None]
        else:
            d, n = nearest_on_polyline(bodies.end[:, :, :2], rest)      # (K, B), (K, B, 2)
            yaw = bodies.end[:, :, 2]
            c, s = np.cos(yaw), np.sin(yaw)
            hx, hy = bodies.half_extents[None, :, 0], bodies.half_extents[None, :, 1]
            extent = (hx * np.abs(n[..., 0] * c + n[..., 1] * s)
                      + hy * np.abs(-n[..., 0] * s + n[..., 1] * c))
        excess = np.maximum(0.0, extent + self.half_width - d).sum(axis=1)
        spread = excess - excess.min()
        return self.weight * spread / (spread.max() + self.eps)
