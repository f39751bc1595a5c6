# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""Path-clearance cost (beyond the paper): leave pushed boxes beside the path, not on it."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.critics.base import CriticData

__all__ = ['PathClearanceCritic', 'distance_to_polyline']


def distance_to_polyline(points: FloatArray, line: FloatArray) -> FloatArray:
    """
    Return each point's distance to a polyline.

    :param points: shape (..., 2).
    :param line: vertices, shape (n, 2), n >= 1.
    :return: shape (...).
    """
    p = np.asarray(points, float)
    line = np.asarray(line, float).reshape(-1, 2)
    if len(line) == 1:
        return np.linalg.norm(p - line[0], axis=-1)
    a, b = line[:-1], line[1:]                              # (S, 2)
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-12)
    rel = p[..., None, :] - a                               # (..., S, 2)
    t = np.clip(np.sum(rel * ab, axis=-1) / length2, 0.0, 1.0)
    nearest = a + t[..., None] * ab
    return np.min(np.linalg.norm(p[..., None, :] - nearest, axis=-1), axis=-1)


@dataclass(frozen=True, slots=True)
class PathClearanceCritic:
    """
    c_clear = how far the movable boxes end up inside the robot's corridor along the path.

    For every movable box near the robot and every rollout, with d the distance of its
    final centre from the rest of the path (from the robot's waypoint to the goal) and
    c = its circumscribed radius + half the robot's width: e = max(0, c - d), summed over
    the boxes. A box shoved along the path stays in the corridor (e stays c); one pushed
    aside leaves it. Normalised over the batch to [0, 1] (min subtracted, so boxes that
    no rollout moves add nothing); zeros without physics or without boxes.

    The paper has no such term; without it MPPI, which sees 2 s ahead, pushes a box in
    front of itself down the path until box and robot jam at the goal or against a wall.

    :param half_width: half the robot's width [m].
    """

    weight: float = 1.0
    half_width: float = 0.2585
    eps: float = 1e-9
    name: str = 'path_clearance'

    def __call__(self, data: CriticData) -> FloatArray:
        bodies = data.batch.bodies
        k = data.batch.samples
        if self.weight == 0.0 or bodies is None or bodies.end.shape[1] == 0:
            return np.zeros(k)
        start = data.batch.states[0, 0, :2]
        first = int(np.argmin(np.linalg.norm(data.waypoints - start, axis=1)))
        rest = data.waypoints[first:]
        d = distance_to_polyline(bodies.end[:, :, :2], rest)           # (K, B)
        excess = np.maximum(0.0, bodies.radius[None] + self.half_width - d).sum(axis=1)
        spread = excess - excess.min()
        return self.weight * spread / (spread.max() + self.eps)
