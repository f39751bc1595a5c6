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
"""Motion-capture poses: refused messages, freshness per body, held and unknown obstacles."""

import math

from conftest import corridor
import numpy as np
import pytest
from svg_mppi_ros.geometry import separation
from svg_mppi_ros.poses import BodyState, measured_pose, observed_world, PoseBook
from svg_mppi_ros.world import parse_world

Q_ID = (0.0, 0.0, 0.0, 1.0)


@pytest.mark.parametrize('position, quaternion, frame, reason', [
    ((math.nan, 1.0, 0.0), Q_ID, 'map', 'not finite'),
    ((1.0, 1.0, 0.0), (0.0, 0.0, math.inf, 1.0), 'map', 'not finite'),
    ((1.0, 1.0, 0.0), Q_ID, 'vicon', "frame 'vicon', expected 'map'"),
    ((0.0, 0.0, 0.0), Q_ID, 'map', 'occluded'),              # what a bridge sends
    ((1.0, 1.0, 0.0), (0.0, 0.0, 0.0, 0.0), 'map', 'norm 0'),
    ((1.0, 1.0, 0.0), (0.0, 0.0, 0.0, 1.01), 'map', 'norm 1.01'),
])
def test_a_pose_a_tracker_would_not_send_is_refused_with_the_reason(
        position, quaternion, frame, reason):
    pose, problem = measured_pose(position, quaternion, frame, 'map')
    assert pose is None and reason in problem


def test_a_nearly_unit_quaternion_is_normalised():
    # Norm 1.0005 is within 1e-3 of 1: accepted. A yaw of 90 degrees, scaled by 1.0005.
    s = math.sqrt(0.5) * 1.0005
    pose, problem = measured_pose((2.0, 0.0, 0.3), (0.0, 0.0, s, s), 'map', 'map')
    assert problem is None
    assert pose == pytest.approx([2.0, 0.0, math.pi / 2])
    # The origin is refused only exactly: a robot parked at (0, 0) but 0.1 m up is fine.
    assert measured_pose((0.0, 0.0, 0.1), Q_ID, 'map', 'map')[1] is None


def book(**kwargs):
    return PoseBook(['dingo', 'box'], 'map', robot='dingo', **kwargs)


def test_a_refused_robot_pose_stops_at_once_and_the_next_valid_one_clears_it():
    b = book()
    b.update('dingo', np.array([1.0, 1.0, 0.0]), 10.0, 'map', 10.0)
    assert b.robot_problem(10.1, 0.5) is None
    b.reject('dingo', 'at the origin (0, 0, 0): an occluded body')
    assert b.robot_problem(10.1, 0.5) == (
        'pose of dingo is at the origin (0, 0, 0): an occluded body')
    b.update('dingo', np.array([1.0, 1.1, 0.0]), 10.2, 'map', 10.2)
    assert b.robot_problem(10.3, 0.5) is None and b.rejected['dingo'] == 1


def test_an_obstacle_message_refused_keeps_its_last_valid_pose():
    b = book()
    b.update('box', np.array([2.0, 1.0, 0.0]), 10.0, 'map', 10.0)
    b.reject('box', 'at the origin')
    assert b.latest('box').pose.tolist() == [2.0, 1.0, 0.0]
    assert b.robot_problem(10.0, 0.5) == 'no pose of dingo yet'   # the robot is unaffected


def test_a_stamp_from_the_future_does_not_keep_a_pose_fresh():
    # Stamped an hour ahead, received at 10 s: 0.6 s later it is 0.6 s old, not -3599.4.
    b = book()
    b.update('dingo', np.array([1.0, 1.0, 0.0]), 3610.0, 'map', 10.0)
    assert b.robot_problem(10.4, 0.5) is None
    assert b.robot_problem(10.6, 0.5) == 'pose of dingo is 0.60 s old (pose_timeout 0.5 s)'


def test_stamp_source_receipt_ignores_a_lagging_motion_capture_clock():
    # The Vicon PC's clock is 0.4 s behind: by header stamps every pose arrives 0.4 s
    # old, which with a 0.1 s wait is past a 0.45 s timeout; by receipt it is fresh.
    for source, fresh in (('header', False), ('receipt', True)):
        b = book(stamp_source=source)
        for k in range(12):
            t = 10.0 + 0.01 * k
            b.update('dingo', np.array([1.0, 1.0, 0.0]), t - 0.4, 'map', t)
        assert (b.robot_problem(10.21, 0.45) is None) is fresh, source
        assert b.skew('dingo') == pytest.approx(0.4)
    with pytest.raises(ValueError, match='stamp_source'):
        book(stamp_source='vicon')


def test_an_obstacle_goes_from_fresh_to_held_to_unknown():
    b = book()
    b.update('dingo', np.array([0.0, 1.0, 0.0]), 0.0, 'map', 0.0)
    assert b.state('box', 5.0, 0.5, 10.0) == BodyState.WAITING     # never seen, 5 s in
    assert b.state('box', 10.5, 0.5, 10.0) == BodyState.UNKNOWN    # never seen, 10.5 s in
    b.update('box', np.array([2.0, 1.0, 0.0]), 20.0, 'map', 20.0)
    assert [b.state('box', t, 0.5, 10.0) for t in (20.3, 21.0, 29.9, 30.1)] == [
        BodyState.FRESH, BodyState.HELD, BodyState.HELD, BodyState.UNKNOWN]


WORLD = parse_world(corridor([{'name': 'box', 'size': [0.6, 0.6, 0.5], 'pose': [2.0, 1.0, 0.0],
                               'mass': 5.0}]))


def test_a_held_box_the_robot_pushes_into_moves_out_of_its_footprint_and_stays_moved():
    b = PoseBook(['dingo', 'box'], 'map', robot='dingo')
    b.update('box', np.array([2.0, 1.0, 0.0]), 0.0, 'map', 0.0)
    # The robot (0.517 m square) has driven 0.1 m into the box's last pose: its front at
    # 1.5 + 0.2585 = 1.7585, the box's back at 2.0 - 0.3 = 1.7; the box moves 0.0585 m.
    b.update('dingo', np.array([1.5, 1.0, 0.0]), 2.0, 'map', 2.0)
    seen = observed_world(WORLD, b, 2.0, 0.5, 10.0, 1000.0)
    assert seen.held == ('box',) and seen.unknown == ()
    box = seen.world.obstacle('box')
    assert (box.pose.x, box.pose.y) == pytest.approx((2.0585, 1.0))
    assert box.mass == 5.0
    assert b.latest('box').pose[0] == pytest.approx(2.0585)     # remembered: pushed on
    b.update('dingo', np.array([1.6, 1.0, 0.0]), 2.5, 'map', 2.5)
    box = observed_world(WORLD, b, 2.5, 0.5, 10.0, 1000.0).world.obstacle('box')
    assert box.pose.x == pytest.approx(2.1585)


def test_an_unknown_box_is_kept_and_believed_immovable_and_a_fresh_one_left_alone():
    b = PoseBook(['dingo', 'box'], 'map', robot='dingo')
    b.update('box', np.array([2.2, 1.1, 0.3]), 0.0, 'map', 0.0)
    b.update('dingo', np.array([1.5, 1.0, 0.0]), 0.0, 'map', 0.0)
    fresh = observed_world(WORLD, b, 0.1, 0.5, 10.0, 1000.0)
    assert fresh.held == () and fresh.unknown == ()
    assert fresh.world.obstacle('box').pose.x == 2.2
    b.update('dingo', np.array([1.5, 1.0, 0.0]), 11.0, 'map', 11.0)
    lost = observed_world(WORLD, b, 11.0, 0.5, 10.0, 1000.0)
    assert lost.unknown == ('box',)
    assert lost.world.obstacle('box').mass == 1000.0
    assert lost.world.obstacle('box').pose.x == 2.2
    assert WORLD.obstacle('box').mass == 5.0                    # the beliefs are untouched


@pytest.mark.parametrize('b, size_b, expected', [
    ((0.9, 0.0, 0.0), (1.0, 1.0), (0.1, 0.0)),          # 0.1 m overlap along x
    ((0.0, -0.95, 0.0), (1.0, 1.0), (0.0, -0.05)),      # below: pushed further down
    ((2.0, 0.0, 0.0), (1.0, 1.0), (0.0, 0.0)),          # apart
    # Rotated 45 degrees, half-diagonal 0.4243: reach along x 0.5 + 0.4243, centre 0.8.
    ((0.8, 0.0, math.pi / 4), (0.6, 0.6), (0.1243, 0.0)),
])
def test_separation_is_the_shortest_way_out(b, size_b, expected):
    moved = separation((0.0, 0.0, 0.0), (1.0, 1.0), b, size_b)
    assert moved == pytest.approx(expected, abs=1e-4)
