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
"""Uniform resampling of a polyline path into waypoints."""

from __future__ import annotations

import numpy as np

from svg_mppi_ros.geometry import FloatArray

__all__ = ['interpolate_waypoints', 'path_length']


def path_length(path: FloatArray) -> float:
    """Length [m] of a polyline of shape (n, 2)."""
    if len(path) < 2:
        return 0.0
    return float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))


def interpolate_waypoints(path: FloatArray, spacing: float) -> FloatArray:
    """
    Resample a polyline every ``spacing`` metres of arc length (paper Sec. III-A).

    A first-order (linear) interpolation: the waypoints lie on the path, the first is
    the start, consecutive ones are ``spacing`` apart along the path, and the last is the
    goal (closer than ``spacing`` to its predecessor when the length is not a multiple).
    A path shorter than ``spacing`` gives start and goal; a single point gives itself.

    >>> interpolate_waypoints(np.array([[0.0, 0.0], [1.2, 0.0]]), 0.5)[:, 0].tolist()
    [0.0, 0.5, 1.0, 1.2]

    :param path: shape (n, 2), n >= 1.
    :return: shape (m, 2).
    """
    path = np.asarray(path, dtype=float)
    if spacing <= 0.0:
        raise ValueError(f'waypoint spacing must be positive, got {spacing!r}')
    if len(path) == 0:
        raise ValueError('cannot interpolate an empty path')
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    keep = np.concatenate([[True], seg > 1e-12])
    path = path[keep]
    if len(path) == 1:
        return path.copy()
    arc = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    total = arc[-1]
    stations = np.arange(0.0, total, spacing)
    if total - stations[-1] > 1e-9:
        stations = np.append(stations, total)
    else:
        stations[-1] = total
    x = np.interp(stations, arc, path[:, 0])
    y = np.interp(stations, arc, path[:, 1])
    return np.stack([x, y], axis=1)
