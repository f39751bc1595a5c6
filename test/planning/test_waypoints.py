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
"""Linear resampling of the path every 0.5 m."""

import numpy as np
import pytest
from svg_mppi_ros.planning.waypoints import interpolate_waypoints, path_length


def test_corner_path_is_resampled_along_its_arc_length():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.7]])          # 1.7 m
    points = interpolate_waypoints(path, 0.5)
    assert np.allclose(points, [[0, 0], [0.5, 0], [1.0, 0], [1.0, 0.5], [1.0, 0.7]])
    assert path_length(path) == pytest.approx(1.7)


def test_exact_multiple_ends_on_the_goal_once():
    points = interpolate_waypoints(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.5)
    assert points[:, 0].tolist() == pytest.approx([0.0, 0.5, 1.0])


def test_degenerate_paths():
    assert interpolate_waypoints(np.array([[1.0, 2.0]]), 0.5).tolist() == [[1.0, 2.0]]
    dup = interpolate_waypoints(np.array([[0.0, 0.0], [0.0, 0.0], [0.3, 0.0]]), 0.5)
    assert np.allclose(dup, [[0.0, 0.0], [0.3, 0.0]])
    with pytest.raises(ValueError):
        interpolate_waypoints(np.array([[0.0, 0.0], [1.0, 0.0]]), 0.0)
