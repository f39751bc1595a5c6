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
"""The clone worlds: where unused bodies park, static bodies, engine time."""

import numpy as np
import pytest
from svg_mppi_ros.physics.groups import CloneGroups
from svg_mppi_ros.physics.planar import BodySpec, CloneWorld, pb


def parked_positions(world):
    """World-frame (x, y) of every parking spot in use: robots and movable boxes."""
    spots = []
    for k in range(world.count):
        ox, oy = world.offsets[k]
        rx, ry = world.robot_parking
        spots.append((ox + rx, oy + ry))
        for name, spec in world.specs.items():
            if not spec.fixed:
                (x,), (y,), _ = world._parking_spot(name)
                spots.append((ox + x, oy + y))
    return np.array(spots)


def test_no_parked_body_meets_another_or_any_scene():
    # Before: clone k's parked robot sat on the first parking slot of clone k + 4's boxes.
    world = CloneWorld(16)
    world.sync_bodies([BodySpec(f'b{i}', (0.56, 0.56, 0.25), 10.0, 0.5, False)
                       for i in range(40)])
    for anchor in [(0.0, 0.0), (37.5, -12.0)]:
        world.set_anchor(*anchor)
        spots = parked_positions(world)
        gaps = np.linalg.norm(spots[:, None] - spots[None], axis=2)
        np.fill_diagonal(gaps, np.inf)
        # 2 m apart: more than a 1.125 m box's and the robot's half-diagonals (0.80 + 0.37).
        assert gaps.min() >= 2.0 - 1e-9
        # Every clone's scene (within 8 m of its anchor) is clear of every parking spot.
        scenes = world.offsets + np.array(anchor)
        to_scene = np.linalg.norm(spots[:, None] - scenes[None], axis=2)
        assert to_scene.min() > 10.0
    world.close()


def test_parking_follows_the_robot_but_not_every_step():
    world = CloneWorld(4)
    assert not world.set_anchor(1.5, -1.9)         # within 2 m of (0, 0): stays
    assert world.robot_parking == (8.0, 8.0)
    assert world.set_anchor(30.0, 0.0)             # far: moves with the robot
    assert world.robot_parking == (38.0, 8.0)
    world.close()


def test_a_static_body_is_a_rigid_body_and_is_put_where_asked_once():
    world = CloneWorld(2)
    world.sync_bodies([BodySpec('wall', (2.0, 0.05, 0.25), 0.0, 0.5, True)])
    uid = world._uids['wall'][1]
    # A static rigid body has no joints (a fixed-base multibody of pybullet would have
    # its links' motors scanned every step).
    assert pb.getNumJoints(uid, physicsClientId=world.client) == 0
    world.reset_bodies({'wall': (1.0, 2.0, 0.5)})
    assert world.body_poses(1)['wall'] == pytest.approx((1.0, 2.0, 0.5), abs=1e-9)
    calls = []
    original = pb.resetBasePositionAndOrientation
    try:
        pb.resetBasePositionAndOrientation = lambda *a, **k: calls.append(a)
        world.reset_bodies({'wall': (1.0, 2.0, 0.5)})       # where it is: no call
        assert calls == []
        world.reset_bodies({'wall': (1.0, 2.5, 0.5)}, [0])  # moved in clone 0 only
        assert len(calls) == 1
    finally:
        pb.resetBasePositionAndOrientation = original
    world.close()


def test_engine_time_is_counted_per_group():
    groups = CloneGroups(20, group_size=16)
    before = groups.engine_seconds
    groups.step(np.zeros((20, 3)))
    assert groups.engine_seconds > before
    assert groups.engine_seconds == sum(w.engine_seconds for w in groups.worlds)
    groups.close()
