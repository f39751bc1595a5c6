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
"""Random rooms by the paper's protocol."""

import itertools

import pytest
from shapely.geometry import Point, Polygon
from svg_mppi_ros.geometry import obstacle_corners
from svg_mppi_ros.simulation.scenario import random_room, RoomSpec
from svg_mppi_ros.world import parse_world, world_to_dict


def test_same_seed_same_room_other_seed_other_room():
    assert random_room(5) == random_room(5)
    assert random_room(5) != random_room(6)


@pytest.mark.parametrize('seed', [0, 1, 2, 3])
def test_room_follows_the_protocol(seed):
    spec = RoomSpec()
    world = random_room(seed, spec)
    b = world.bounds
    assert (b.width, b.height) == (8.0, 4.0)
    boxes = [o for o in world.obstacles if not o.name.startswith('wall_')]
    walls = [o for o in world.obstacles if o.name.startswith('wall_')]
    assert len(walls) == 4 and all(w.static for w in walls)
    area = b.width * b.height
    movable = [o for o in boxes if not o.static]
    static = [o for o in boxes if o.static]
    movable_area = sum(o.size[0] * o.size[1] for o in movable)
    static_area = sum(o.size[0] * o.size[1] for o in static)
    # Placement stops at the first box past the target, so at most one box too many.
    assert 0.20 * area <= movable_area < 0.20 * area + 1.125 ** 2
    assert 0.05 * area <= static_area < 0.05 * area + 1.125 ** 2
    assert all(4.0 <= o.mass <= 36.0 for o in movable)
    shapes = [Polygon(obstacle_corners(o)) for o in boxes]
    room = Polygon([(b.x_min, b.y_min), (b.x_max, b.y_min), (b.x_max, b.y_max),
                    (b.x_min, b.y_max)])
    assert all(room.contains(s) for s in shapes)
    for s, t in itertools.combinations(shapes, 2):
        assert s.distance(t) >= spec.min_gap - 1e-9
    for point in (Point(world.robot.start.xy), Point(world.goal)):
        assert min(point.distance(s) for s in shapes) >= 0.3
    # Start and goal at opposite ends.
    assert world.robot.start.x < b.x_min + 1.0 and world.goal[0] > b.x_max - 1.0


def test_room_is_a_valid_world_file():
    world = random_room(9)
    assert parse_world(world_to_dict(world)) == world


def test_impossible_spec_fails_clearly():
    with pytest.raises(RuntimeError, match='could not place'):
        random_room(0, RoomSpec(movable_fraction=0.9, max_attempts=500))
