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
"""Each MPPI cost term against hand-computed values on a three-rollout batch."""

from dataclasses import replace
import math

import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import BodyOutcome, RolloutBatch
from svg_mppi_ros.mppi.critics import (ContactForceCritic, ControlCritic, CriticData,
                                       PathClearanceCritic, ProgressCritic, RotationCritic,
                                       WaypointDistanceCritic)
from svg_mppi_ros.mppi.critics.clearance import distance_to_polyline, nearest_on_polyline

WAYPOINTS = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0]])
U_MAX = np.array([0.4, 0.4, 0.4])


def batch():
    """Three rollouts of two steps from (0, 0): they end at x = 0.2, 0.7 and 1.2."""
    controls = np.zeros((3, 2, 3))
    controls[:, :, 0] = 0.4
    states = np.zeros((3, 3, 3))
    states[:, 1, 0] = [0.1, 0.35, 0.6]
    states[:, 2, 0] = [0.2, 0.7, 1.2]
    states[1, 2, 1] = 0.1                 # rollout 1 ends 0.1 m off the path
    states[2, 2, 2] = math.pi / 2         # rollout 2 ends facing +y
    velocities = controls.copy()
    velocities[0, :, 0] = 0.2             # rollout 0 is held back: 0.2 of 0.4 m/s
    forces = np.array([[30.0, 30.0], [0.0, 10.0], [0.0, 0.0]])
    return RolloutBatch(controls, states, velocities, forces, np.zeros(3))


@pytest.fixture
def data():
    return CriticData.build(batch(), WAYPOINTS, U_MAX)


def test_nearest_and_next_waypoint(data):
    # Terminal x 0.2 -> nearest 0.0 (index 0), 0.7 -> 0.5 (1), 1.2 -> 1.0 (2).
    assert data.terminal_index.tolist() == [0, 1, 2]
    assert data.next_waypoint.tolist() == [[0.5, 0.0], [1.0, 0.0], [1.5, 0.0]]


def test_control_cost_eq4(data):
    # Rollout 0: |0.2 - 0.4| / 0.4 = 0.5 on vx in both steps: 2 * 0.5^2 * 1.0 = 0.5.
    cost = ControlCritic(weight=2.0, axis_weights=(1.0, 1.0, 0.5))(data)
    assert cost == pytest.approx([2.0 * 0.5, 0.0, 0.0])


def test_distance_cost_eq5(data):
    # d / alpha with alpha 0.5: 0.3 / 0.5, hypot(0.3, 0.1) / 0.5, 0.3 / 0.5.
    cost = WaypointDistanceCritic(weight=1.0, alpha=0.5)(data)
    assert cost == pytest.approx([0.6, math.hypot(0.3, 0.1) / 0.5, 0.6])


def test_progress_cost_eq6(data):
    # 1 - (i - min) / (max - min) with indices 0, 1, 2.
    assert ProgressCritic(weight=3.0)(data) == pytest.approx([3.0, 1.5, 0.0])


def test_progress_cost_is_zero_when_all_rollouts_tie():
    b = batch()
    states = b.states.copy()
    states[:, 2, :2] = [0.7, 0.0]
    tied = CriticData.build(RolloutBatch(b.controls, states, b.velocities, b.forces,
                                         b.physics_steps), WAYPOINTS, U_MAX)
    assert ProgressCritic()(tied).tolist() == [0.0, 0.0, 0.0]


def test_rotation_cost_eq7(data):
    # Targets lie straight ahead (+x); rollout 2 faces +y: |0 - pi/2| / pi = 0.5.
    cost = RotationCritic(weight=1.0)(data)
    assert cost[0] == pytest.approx(0.0)
    assert cost[1] == pytest.approx(abs(math.atan2(-0.1, 0.3)) / math.pi)
    assert cost[2] == pytest.approx(0.5)


def test_rotation_wraps_around():
    b = batch()
    states = b.states.copy()
    states[0, 2, 2] = 2 * math.pi - 0.1      # almost facing +x, the long way round
    d = CriticData.build(RolloutBatch(b.controls, states, b.velocities, b.forces,
                                      b.physics_steps), WAYPOINTS, U_MAX)
    assert RotationCritic(weight=1.0)(d)[0] == pytest.approx(0.1 / math.pi)


def test_force_cost_eq8(data):
    # Sums 60, 10, 0 N over the horizon, normalised by the largest.
    cost = ContactForceCritic(weight=1.0)(data)
    assert cost == pytest.approx([1.0, 10.0 / 60.0, 0.0], rel=1e-6)


def test_force_cost_eq8_epsilon_makes_a_light_batch_cheap(data):
    # Sums 60, 10, 0 N; epsilon 140 N: 60 / 200, 10 / 200, 0. Forces ten times larger
    # (a heavy batch) come back near the relative term: 600 / 740, 100 / 740.
    cost = ContactForceCritic(weight=2.0, eps=140.0)(data)
    assert cost == pytest.approx([0.6, 0.1, 0.0], rel=1e-9)
    b = data.batch
    heavy = CriticData.build(RolloutBatch(b.controls, b.states, b.velocities, 10 * b.forces,
                                          b.physics_steps), WAYPOINTS, U_MAX)
    assert ContactForceCritic(weight=1.0, eps=140.0)(heavy) == pytest.approx(
        [600 / 740, 100 / 740, 0.0], rel=1e-9)
    with pytest.raises(ValueError, match='eps'):
        ContactForceCritic(eps=0.0)


def test_force_cost_without_contact_is_zero_not_nan():
    b = batch()
    free = CriticData.build(RolloutBatch(b.controls, b.states, b.velocities,
                                         np.zeros_like(b.forces), b.physics_steps),
                            WAYPOINTS, U_MAX)
    assert ContactForceCritic()(free).tolist() == [0.0, 0.0, 0.0]


def test_waypoint_search_starts_at_the_robot():
    # A path that doubles back: the start is near the last waypoint of the way out,
    # so rollouts there aim onwards, not at the first stretch.
    loop = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.5], [0.0, 0.5]])
    b = batch()
    states = b.states.copy()
    states[:, 0, :2] = [1.0, 0.45]
    states[:, 2, :2] = [[0.2, 0.45], [0.9, 0.45], [0.4, 0.45]]
    d = CriticData.build(RolloutBatch(b.controls, states, b.velocities, b.forces,
                                      b.physics_steps), loop, U_MAX)
    assert d.terminal_index.tolist() == [3, 2, 3]


def test_waypoint_window_stops_shortcuts_across_a_bend():
    # A U-shaped path: out along y = 0, back along y = 0.6. A rollout from the start that
    # ends at (0.5, 0.6) is nearest to the far leg's waypoint, which a window of 3 hides.
    u_path = np.array([[0.0, 0.0], [0.5, 0.0], [1.0, 0.0], [1.5, 0.0], [1.5, 0.6],
                       [1.0, 0.6], [0.5, 0.6]])
    b = batch()
    states = b.states.copy()
    states[:, 2, :2] = [0.5, 0.6]
    cut = RolloutBatch(b.controls, states, b.velocities, b.forces, b.physics_steps)
    assert CriticData.build(cut, u_path, U_MAX).terminal_index.tolist() == [6, 6, 6]
    windowed = CriticData.build(cut, u_path, U_MAX, window=3)
    assert windowed.terminal_index.tolist() == [1, 1, 1]


def test_distance_to_polyline():
    line = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    points = np.array([[0.5, 0.3], [2.0, 0.5], [-1.0, 0.0], [1.0, 2.0]])
    # Above the first segment 0.3; right of the second 1.0; before the start 1.0; beyond
    # the end 1.0.
    assert distance_to_polyline(points, line) == pytest.approx([0.3, 1.0, 1.0, 1.0])
    assert distance_to_polyline(points[:1], line[:1]) == pytest.approx([math.hypot(0.5, 0.3)])


def test_nearest_on_polyline_gives_the_direction_from_the_line():
    line = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    points = np.array([[0.5, 0.3], [0.5, -0.2], [2.0, 0.5], [0.5, 0.0], [1.5, 1.5]])
    d, n = nearest_on_polyline(points, line)
    assert d == pytest.approx([0.3, 0.2, 1.0, 0.0, math.hypot(0.5, 0.5)])
    # Above, below, right of the second segment; on the line: its left normal; past the
    # end: from the end vertex.
    expected = [[0, 1], [0, -1], [1, 0], [0, 1], [math.sqrt(0.5), math.sqrt(0.5)]]
    assert n == pytest.approx(np.array(expected, float))


def test_path_clearance_cost():
    # One box 1.0 x 0.3 m (half extents 0.5, 0.15), starting on the path at x = 1.0,
    # its long side along the path. Rollout 0 leaves it there (d = 0, extent towards
    # the path 0.15: excess 0.15 + 0.2585 = 0.4085); rollout 1 pushes it aside to
    # y = 0.45 (its face 0.30 m from the path, beyond the robot's half-width: 0);
    # rollout 2 to y = 0.3 and turns it across the path (extent 0.5: 0.5 + 0.2585 - 0.3
    # = 0.4585).
    start = np.array([[1.0, 0.0, 0.0]])
    end = np.array([[[1.0, 0.0, 0.0]], [[1.0, 0.45, 0.0]], [[1.0, 0.3, math.pi / 2]]])
    pushed = replace(batch(), bodies=BodyOutcome(start, end, np.array([[0.5, 0.15]])))
    data = CriticData.build(pushed, WAYPOINTS, U_MAX)
    cost = PathClearanceCritic(weight=2.0)(data)
    # Minus the batch minimum (0), over the spread (0.4585), times 2.
    assert cost == pytest.approx([2.0 * 0.4085 / 0.4585, 0.0, 2.0])
    # Measured by its circumscribed circle (radius 0.5220), the box beside the path is
    # still 0.5220 + 0.2585 - 0.45 = 0.3305 in the way: excess 0.7805, 0.3305, 0.4805.
    circle = PathClearanceCritic(weight=2.0, circle=True)(data)
    radius = math.hypot(0.5, 0.15)
    e = np.array([radius + 0.2585, radius + 0.2585 - 0.45, radius + 0.2585 - 0.3])
    assert circle == pytest.approx(2.0 * (e - e.min()) / (e.max() - e.min()))
    assert circle[1] == 0.0 and circle[2] > 0.0    # the circle prefers the box beside
    # No physics (kinematic engine) or no boxes: nothing to judge.
    assert PathClearanceCritic()(CriticData.build(batch(), WAYPOINTS, U_MAX)).tolist() == [0, 0, 0]


def test_a_registered_critic_needs_its_weights_and_becomes_a_parameter_and_a_cost_term():
    # Adding a critic touches its own file and one line per setting in CostWeights (a
    # plain dataclass a reader sees); the registry names what is missing.
    from dataclasses import dataclass
    from typing import ClassVar

    from svg_mppi_ros.mppi.critics import base, CRITICS
    from svg_mppi_ros.mppi.optimizer import (check_weights, CostWeights, make_critics,
                                             MPPISettings)

    @dataclass(frozen=True, slots=True)
    class SpeedCritic(base.Registered):
        EQUATION: ClassVar[float] = 10
        SUMMARY: ClassVar[str] = 'the speed cost'
        OPTIONS: ClassVar[dict] = {'limit': base.Option('Speed limit [m/s].', 0.0, 2.0)}
        weight: float = 0.7
        limit: float = 0.3
        name: str = 'speed'

        def __call__(self, data):
            return self.weight * np.ones(data.batch.samples)

    @dataclass(frozen=True, slots=True)
    class Weights(CostWeights):
        speed: float = 0.7
        speed_limit: float = 0.3

    before = list(CRITICS)
    try:
        base.register(SpeedCritic)
        with pytest.raises(RuntimeError, match=r"missing \['speed', 'speed_limit'\]"):
            check_weights(CostWeights)
        assert list(check_weights(Weights))[-2:] == ['speed', 'speed_limit']
        assert Weights.parameter('speed_limit') == 'speed.limit'
        weights = Weights(speed=2.0)
        critics = make_critics(weights, MPPISettings())
        assert [c.name for c in critics][-1] == 'speed'
        assert (critics[-1].weight, critics[-1].limit) == (2.0, 0.3)
        with pytest.raises(ValueError, match='registered already'):
            base.register(SpeedCritic)
    finally:
        CRITICS[:] = before
    assert [base.key_of(c) for c in CRITICS] == ['control', 'waypoint_distance', 'progress',
                                                 'rotation', 'contact_force', 'path_clearance']
