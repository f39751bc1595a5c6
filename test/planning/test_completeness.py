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
"""SVG against brute-force grid oracles: every path its rules admit, none the robot cannot take."""

from conftest import corridor
import numpy as np
from oracle import oracle_path_exists, robot_fits_without_movables
import pytest
from svg_mppi_ros.planning import FALLBACK_MARGIN, make_planner, PlannerSettings
from svg_mppi_ros.simulation.scenario import random_room
from svg_mppi_ros.world import parse_world

ROOMS = 60       # rooms 0-59 here; docs/experiments/completeness runs 200
SETTINGS = PlannerSettings(fallback_margin=FALLBACK_MARGIN, keep_off=True)   # run --keep-off


def box(name, x, y, sx, sy, mass=None, yaw=0.0):
    spec = {'name': name, 'size': [sx, sy, 0.5], 'pose': [x, y, yaw]}
    return spec | ({'mass': mass} if mass is not None else {'static': True})


def test_oracle_tells_a_pushable_gap_from_a_closed_one():
    # A 1.2 m corridor closed by a box leaving 0.35 m to one wall and 0.1 m to the other:
    # passable only by pushing it, so only if it is movable.
    light = parse_world(corridor([box('b', 3.0, 0.725, 0.8, 0.75, mass=10.0)], width=1.2))
    heavy = parse_world(corridor([box('b', 3.0, 0.725, 0.8, 0.75, mass=40.0)], width=1.2))
    # Two pillars 0.7 m apart (more than 2r): free passage, whatever is movable.
    open_gap = parse_world(corridor([box('p', 3.0, 0.3, 0.4, 0.6), box('q', 3.0, 1.7, 0.4, 0.6)]))
    assert oracle_path_exists(light).connected
    assert not oracle_path_exists(heavy).connected
    assert oracle_path_exists(open_gap).connected
    assert robot_fits_without_movables(light)
    assert not robot_fits_without_movables(heavy)
    # Pillars 0.5 m apart: less than the robot's 0.517 m, closed for it.
    closed = parse_world(corridor([box('p', 3.0, 0.375, 0.4, 0.75),
                                   box('q', 3.0, 1.625, 0.4, 0.75)]))
    assert not robot_fits_without_movables(closed)
    assert not oracle_path_exists(closed).connected


def test_a_gap_narrower_than_the_robot_puts_the_node_where_the_robot_fits():
    # 0.1 m between the box and each wall: Eq. 1 alone puts the node on the box's face,
    # 0.1 m from the wall, where the robot's 0.26 m half-width does not fit.
    world = parse_world(corridor([box('b', 3.0, 0.6, 0.8, 1.0, mass=10.0)], width=1.2))
    plan = make_planner('svg', PlannerSettings(keep_off=True)).plan(world)
    assert plan is not None
    first = len(plan.roadmap.nodes) - len(plan.roadmap.passages)
    on_path = [plan.roadmap.passages[k - first] for k in plan.passage_ids]
    assert on_path
    half = 0.5 * min(world.robot.size[:2]) + 0.01
    for node in on_path:
        y = node.position[1]
        assert min(y, 1.2 - y) == pytest.approx(half, abs=1e-6)     # off the wall by that
        assert 0.1 < y < 1.1                                        # so inside the box
        assert node.cost == pytest.approx(10.0)                     # d = 0: Eq. 2's full mass


@pytest.fixture(scope='module')
def rooms():
    out = []
    planner = make_planner('svg', SETTINGS)
    for seed in range(ROOMS):
        world = random_room(seed)
        out.append((world, planner.plan(world), oracle_path_exists(world).connected,
                    robot_fits_without_movables(world)))
    return out


def test_svg_finds_a_path_wherever_the_oracle_does(rooms):
    missed = [w.name for w, plan, oracle, _ in rooms if oracle and plan is None]
    assert sum(oracle for *_, oracle, _ in rooms) >= ROOMS // 4      # 20 of 0-59: no straw man
    assert missed == []


def test_svg_finds_no_path_where_the_robot_cannot_fit(rooms):
    # With every movable box gone, a room whose immovable obstacles leave no gap of the
    # robot's width has no path for it; a plan there would send it into a static box.
    impossible = [w.name for w, plan, _, fits in rooms if plan is not None and not fits]
    assert impossible == []
    # Measured: 87 of the 92 rooms of 0-99 the robot fits through, 172 of 180 of 0-199
    # (the graph's nodes keep
    # r, so a push path rounding an immovable corner at the robot's half-width has no
    # vertex to turn at; see docs/benchmarks.md).
    found = sum(plan is not None for _, plan, *_ in rooms)
    fits = sum(f for *_, f in rooms)
    assert found >= 0.9 * fits, f'SVG found {found} of the {fits} rooms the robot fits through'


def test_svg_paths_keep_the_robot_off_immovable_obstacles(rooms):
    from svg_mppi_ros.planning.passage import segment_box_distance
    from svg_mppi_ros.planning.visibility import Scene
    for world, plan, *_ in rooms:
        if plan is None:
            continue
        scene = Scene.from_world(world, SETTINGS.mass_threshold)
        fixed = scene.corners[~scene.movable]
        a, b = plan.path[:-1], plan.path[1:]
        d = segment_box_distance(np.repeat(a, len(fixed), 0), np.repeat(b, len(fixed), 0),
                                 np.tile(fixed, (len(a), 1, 1)))
        # Margins are bevelled octagons: at a box's corner an edge kept d from the box
        # may pass d cos 45 deg from it; d is half the width + 1 cm, or a node's own
        # distance from its gap's side if an oblique boundary leaves it a little less.
        assert d.min() >= 0.16, world.name
