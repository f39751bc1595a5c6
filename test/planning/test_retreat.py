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
"""Planning back along the robot's own trail when no path leaves from where it stands."""

from conftest import corridor
import numpy as np
import pytest
from svg_mppi_ros.planning import make_planner
from svg_mppi_ros.planning.retreat import plan_with_retreat, thin_trail
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.world import parse_world


class NoPathBeyond:
    """The SVG planner, but with no path from any start east of ``x_max``."""

    def __init__(self, x_max):
        self.inner = make_planner('svg')
        self.settings = self.inner.settings
        self.x_max = x_max
        self.starts = []

    def build_roadmap(self, world, start=None, goal=None):
        return self.inner.build_roadmap(world, start, goal)

    def plan(self, world, start=None, goal=None):
        self.starts.append(start)
        return None if start[0] > self.x_max else self.inner.plan(world, start, goal)


def world(obstacles=()):
    # Goal in the west, the robot came in from the west along y = 1 to x = 4.
    return parse_world(corridor(list(obstacles), length=6.0, goal=[0.7, 1.0],
                                start=[1.0, 1.0, 0.0]))


TRAIL = np.stack([np.linspace(1.0, 4.0, 61), np.full(61, 1.0)], axis=1)


def test_no_path_from_here_backs_up_the_trail_to_the_first_point_with_one():
    planner = NoPathBeyond(x_max=2.9)
    plan = plan_with_retreat(planner, world(), TRAIL)
    assert plan is not None
    # Tried from here (x = 4), then every 0.5 m back: 3.5, 3.0, then 2.5 has a path.
    assert [round(s[0], 6) for s in planner.starts] == [4.0, 3.5, 3.0, 2.5]
    assert plan.path[0] == pytest.approx([4.0, 1.0])
    assert plan.path[plan.lead_in] == pytest.approx([2.5, 1.0])
    assert np.all(np.abs(plan.path[:plan.lead_in + 1, 1] - 1.0) < 1e-12)   # on the trail
    onward = planner.inner.plan(world(), start=(2.5, 1.0))
    assert plan.length_m == pytest.approx(1.5 + onward.length_m)
    assert plan.cost == pytest.approx(1.5 + onward.cost)
    assert plan.length_m == pytest.approx(path_length(plan.path))
    assert plan.waypoints[0] == pytest.approx([4.0, 1.0])
    assert plan.waypoints[-1] == pytest.approx([0.7, 1.0])
    assert plan.node_ids == onward.node_ids        # the roadmap's part is unchanged


def test_a_path_from_here_is_the_plain_plan():
    planner = NoPathBeyond(x_max=10.0)
    plan = plan_with_retreat(planner, world(), TRAIL)
    assert plan.lead_in == 0 and len(planner.starts) == 1
    assert plan.path[0] == pytest.approx([4.0, 1.0])


def test_the_way_back_may_not_cross_an_immovable_obstacle_and_reach_is_bounded():
    # A 40 kg box now lies across the trail at x = 2.75 (pushed there since): no point
    # behind it is tried, though 2.5 m back (x = 1.5) would have a path.
    heavy = {'name': 'heavy', 'size': [0.2, 0.2, 0.5], 'pose': [2.75, 1.0, 0.0], 'mass': 40.0}
    planner = NoPathBeyond(x_max=2.4)
    assert plan_with_retreat(planner, world([heavy]), TRAIL) is None
    assert [round(s[0], 6) for s in planner.starts] == [4.0, 3.5, 3.0]
    # A 10 kg box there is pushable: the way back may cross it.
    light = dict(heavy, mass=10.0)
    planner = NoPathBeyond(x_max=2.4)
    plan = plan_with_retreat(planner, world([light]), TRAIL)
    assert plan is not None and plan.path[plan.lead_in] == pytest.approx([2.0, 1.0])
    # Without the box, but with only 1 m of reach, nothing is found.
    short = NoPathBeyond(x_max=2.4)
    assert plan_with_retreat(short, world(), TRAIL, reach=1.0) is None
    assert [round(s[0], 6) for s in short.starts] == [4.0, 3.5, 3.0]


def test_thin_trail_keeps_the_ends_and_drops_points_closer_than_the_spacing():
    trail = np.array([[0.0, 0.0], [0.01, 0.0], [0.06, 0.0], [0.07, 0.0], [0.08, 0.0]])
    assert thin_trail(trail).tolist() == [[0.0, 0.0], [0.06, 0.0], [0.08, 0.0]]


def test_a_cancelled_search_stops_before_the_next_point():
    planner = NoPathBeyond(x_max=2.9)
    asked = []

    def cancelled():
        asked.append(len(planner.starts))
        return len(planner.starts) >= 2
    assert plan_with_retreat(planner, world(), TRAIL, cancelled=cancelled) is None
    # Here (x = 4) and 3.5 were tried; asked before 3.5 and before 3.0, stopped there.
    assert [round(s[0], 6) for s in planner.starts] == [4.0, 3.5]
    assert asked == [1, 2]
