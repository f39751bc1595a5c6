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
"""SVG and its baselines on worlds where the right answer is known."""

from dataclasses import replace

from conftest import corridor, WORLDS
import numpy as np
import pytest
from svg_mppi_ros.planning import (make_planner, MidpointFallback, Movability, NodeKind,
                                   PLANNER_NAMES, PlannerSettings, VisibilityGraphPlanner)
from svg_mppi_ros.planning.passage import node_cost
from svg_mppi_ros.planning.visibility import Scene
from svg_mppi_ros.simulation.scenario import random_room
from svg_mppi_ros.world import load_world, parse_world


def pushed(plan, world):
    """Names of the obstacle pairs whose passage nodes the plan goes through."""
    roadmap = plan.roadmap
    first = len(roadmap.nodes) - len(roadmap.passages)
    pairs = [roadmap.passages[k - first].pair for k in plan.passage_ids]
    return [{world.obstacles[i].name, world.obstacles[j].name} for i, j in pairs]


def lp2(light=8.0, heavy=28.0):
    world = load_world(WORLDS / 'lp2.yaml')
    return world.with_obstacle_mass('light', light).with_obstacle_mass('heavy', heavy)


def test_unknown_planner_is_refused():
    with pytest.raises(ValueError, match='expected one of svg, nvg, bvg, rrt'):
        make_planner('prm')


@pytest.mark.parametrize('name', PLANNER_NAMES)
def test_every_planner_crosses_the_empty_room(name):
    world = load_world(WORLDS / 'empty.yaml')
    plan = make_planner(name).plan(world)
    assert plan is not None
    assert plan.path[0] == pytest.approx(world.robot.start.xy)
    assert plan.path[-1] == pytest.approx(world.goal)
    assert plan.length_m == pytest.approx(7.0, rel=0.3 if name == 'rrt' else 1e-9)
    steps = np.linalg.norm(np.diff(plan.waypoints, axis=0), axis=1)
    assert np.all(steps[:-1] == pytest.approx(0.5)) and steps[-1] <= 0.5 + 1e-9


def test_svg_prefers_the_gap_beside_the_lighter_box():
    plan = make_planner('svg').plan(lp2())
    assert plan is not None and plan.passage_ids
    assert all('light' in pair for pair in pushed(plan, lp2()))
    # Swap the masses: now the other box is the light one and the path moves over.
    swapped = lp2(light=28.0, heavy=8.0)
    plan2 = make_planner('svg').plan(swapped)
    assert all('heavy' in pair for pair in pushed(plan2, swapped))
    assert plan2.path[:, 1].mean() > plan.path[:, 1].mean()


def test_node_cost_scale_weighs_eq2_against_path_length():
    world = lp2()
    paper = make_planner('svg').build_roadmap(world)
    half = make_planner('svg', PlannerSettings(node_cost_scale=0.5)).build_roadmap(world)
    passage = paper.kinds == NodeKind.PASSAGE
    assert np.any(paper.costs[passage] > 0.0)
    assert np.allclose(half.costs, 0.5 * paper.costs)         # search costs, Eq. 2 halved
    assert [p.cost for p in half.passages] == [p.cost for p in paper.passages]
    # At scale 0 mass only shifts the nodes (Eq. 1): the search cost is the length, and
    # swapping the masses mirrors the path about the corridor's axis.
    free = [make_planner('svg', PlannerSettings(node_cost_scale=0.0)).plan(w)
            for w in (lp2(), lp2(light=28.0, heavy=8.0))]
    assert free[0].cost == pytest.approx(free[0].length_m)
    assert free[0].length_m == pytest.approx(free[1].length_m)
    assert np.allclose(free[0].path[:, 1] - 1.4, -(free[1].path[:, 1] - 1.4))
    with pytest.raises(ValueError, match='node_cost_scale'):
        PlannerSettings(node_cost_scale=-1.0)


def test_svg_falls_back_to_midpoint_nodes_only_where_eq1_nodes_connect_nothing():
    # Before passage nodes kept the robot's width from immovable sides (keep_off), random
    # room 37 was such a room; that path ran past a pillar closer than the robot fits, and
    # no room of 0-119 needs the fallback since. Its two parts are checked on their own.
    settings = PlannerSettings(fallback_margin=0.26)

    class Nothing:
        name = 'svg'

        def plan(self, world, start=None, goal=None):
            return None

    room = random_room(0)
    mid = VisibilityGraphPlanner('svg-mid', Movability.CONTINUOUS, settings, midpoints=True)
    plan = MidpointFallback(Nothing(), mid, settings).plan(room)
    assert plan is not None and plan.planner == 'svg-mid'
    scene = Scene.from_world(room, settings.mass_threshold)
    nodes = mid.build_roadmap(room).passages
    assert nodes
    for node in nodes:
        i, j = node.pair
        if scene.movable[i] and scene.movable[j]:
            # At the midpoint of its boundary, and still weighed by Eq. 2 there.
            assert node.gamma == 0.5
            assert np.allclose(node.position, node.boundary.mean(axis=0))
            d_i, d_j = node.distances
            assert node.cost == pytest.approx(node_cost(d_i, d_j, scene.masses[i],
                                                        scene.masses[j], 0.3))
    # Where Eq. 1's nodes find a path, the fallback changes nothing.
    for world in (lp2(), random_room(0)):
        a = make_planner('svg', settings).plan(world)
        b = make_planner('svg', replace(settings, midpoint_fallback=False)).plan(world)
        assert a.planner == b.planner and np.array_equal(a.path, b.path)


def backed_lanes():
    """
    Return a 4 m corridor split by a pillar, each lane closed by 0.8 x 0.6 m boxes.

    South, from the pillar (y 1.7-2.3) down: 0.1 m gap, a 4 kg box A, 0.1 m, a 35 kg
    box H, 0.3 m, the wall. North, up: 0.1 m, a 10 kg box B, 0.2 m, a 5 kg box L,
    0.2 m, the wall.
    """
    def box(name, y, mass):
        return {'name': name, 'size': [0.8, 0.6, 0.5], 'pose': [3.0, y, 0.0], 'mass': mass}
    return parse_world(corridor([
        {'name': 'pillar', 'size': [0.8, 0.6, 0.5], 'pose': [3.0, 2.0, 0.0], 'static': True},
        box('a', 1.3, 4.0), box('h', 0.6, 35.0), box('b', 2.7, 10.0), box('l', 3.5, 5.0),
    ], width=4.0))


def test_svg_counts_the_box_behind_the_one_it_pushes():
    world = backed_lanes()
    # The paper's Eq. 2: the 4 kg box A is the cheapest push (4 per node, through either
    # of its gaps; B costs 10, L beside the wall 5).
    paper = make_planner('svg').plan(world)
    gaps = pushed(paper, world)
    assert len(gaps) == 2 and all('a' in g for g in gaps)
    assert paper.cost - paper.length_m == pytest.approx(2 * 4.0)
    # But A cannot give way: pushed the r = 0.3 m the robot needs, it meets H (too heavy
    # to push) 0.1 m down, or the pillar 0.1 m up: 4 + 30 kg either way. B pushed up
    # meets L 0.2 m away: 10 + 5; L pushed down meets B: 5 + 10; between B and L each
    # meets a wall or the pillar: both sides + 30. The north lane wins.
    plan = make_planner('svg', PlannerSettings(count_backing=True)).plan(world)
    gaps = pushed(plan, world)
    assert gaps in ([{'pillar', 'b'}] * 2, [{'wall_north', 'l'}] * 2)      # 15 each
    assert plan.cost - plan.length_m == pytest.approx(2 * 15.0)
    names = [o.name for o in world.obstacles]
    cost = {frozenset(names[k] for k in n.pair): n.cost for n in plan.roadmap.passages}
    assert cost[frozenset({'pillar', 'a'})] == pytest.approx(34.0)
    assert cost[frozenset({'a', 'h'})] == pytest.approx(34.0)
    assert cost[frozenset({'wall_north', 'l'})] == pytest.approx(15.0)


def test_bvg_ignores_mass():
    a = make_planner('bvg').plan(lp2())
    b = make_planner('bvg').plan(lp2(light=28.0, heavy=8.0))
    assert np.allclose(a.path, b.path)
    assert a.cost == pytest.approx(a.length_m)           # no node costs
    assert all(c == 0.0 for c in a.roadmap.costs)


def test_nvg_finds_no_path_where_only_a_push_gets_through():
    world = load_world(WORLDS / 'lp1.yaml')
    assert make_planner('nvg').plan(world) is None
    svg = make_planner('svg').plan(world)
    assert svg is not None
    assert all('box' in pair for pair in pushed(svg, world)) and svg.passage_ids
    # The push is paid for: the box sits on the wall side of both gaps (0.2 m), so the
    # node lies on the box and Eq. 2 charges its whole 10 kg per passage node.
    assert svg.cost - svg.length_m == pytest.approx(10.0 * len(svg.passage_ids))
    # Pushed sideways the box would have to move r = 0.3 m, and the other wall is 0.2 m
    # behind it: counting what lies behind, it counts 30 kg (the threshold) more.
    backed = make_planner('svg', PlannerSettings(count_backing=True)).plan(world)
    assert backed.cost - backed.length_m == pytest.approx(40.0 * len(backed.passage_ids))


def test_hallway_passes_between_b_and_c_as_in_the_paper():
    world = load_world(WORLDS / 'hallway.yaml')
    plan = make_planner('svg').plan(world)
    assert pushed(plan, world) and all(pair == {'box_b', 'box_c'}
                                       for pair in pushed(plan, world))


def test_replan_world_switches_route_once_the_box_is_immovable():
    world = load_world(WORLDS / 'replan.yaml')
    first = make_planner('svg').plan(world)
    assert all('upper_box' in pair for pair in pushed(first, world))
    assert first.path[:, 1].max() > 0.5
    believed = world.with_obstacle_mass('upper_box', 1000.0)
    second = make_planner('svg').plan(believed)
    assert all('lower_box' in pair for pair in pushed(second, believed))
    assert second.path[:, 1].min() < -0.5


def test_heavy_boxes_get_no_passage_nodes():
    both_heavy = lp2(light=30.0, heavy=35.0)
    roadmap = make_planner('svg').build_roadmap(both_heavy)
    movable_pairs = [p.pair for p in roadmap.passages]
    assert movable_pairs == []
    assert make_planner('svg').plan(both_heavy) is None


@pytest.mark.parametrize('backing', [False, True])
def test_every_passage_node_carries_its_eq2_cost(backing):
    world = random_room(3)
    roadmap = make_planner('svg', PlannerSettings(count_backing=backing)).build_roadmap(world)
    assert roadmap.passages
    for node in roadmap.passages:
        i, j = node.pair
        mi = world.obstacles[i].mass if world.obstacles[i].is_movable(30.0) else 0.0
        mj = world.obstacles[j].mass if world.obstacles[j].is_movable(30.0) else 0.0
        mi, mj = mi + node.behind[0], mj + node.behind[1]
        assert node.cost == pytest.approx(node_cost(*node.distances, mi, mj, 0.3))
        # A node that touches a movable box's margin is never free.
        near_movable = (mi > 0 and node.distances[0] < 0.3) or (mj > 0 and node.distances[1] < 0.3)
        assert (node.cost > 0.0) == near_movable
    # In this room of 4-36 kg boxes 0.1 m apart, some pushed boxes have others behind them.
    backed = [n for n in roadmap.passages if max(n.behind) > 0.0]
    assert bool(backed) == backing
    kinds = roadmap.kinds
    passage_costs = roadmap.costs[kinds == NodeKind.PASSAGE]
    assert np.array_equal(passage_costs, [p.cost for p in roadmap.passages])
    assert np.all(roadmap.costs[kinds != NodeKind.PASSAGE] == 0.0)


def test_no_path_between_two_immovable_obstacles_too_close_for_the_robot():
    # A static block and a 40 kg box leave a 0.4 m gap: nobody gets through.
    doc = corridor([{'name': 'block', 'size': [0.6, 0.8, 0.5], 'pose': [3.0, 0.4, 0.0],
                     'static': True},
                    {'name': 'crate', 'size': [0.6, 0.8, 0.5], 'pose': [3.0, 1.6, 0.0],
                     'mass': 40.0}])
    world = parse_world(doc)
    for name in ('svg', 'bvg', 'nvg'):
        assert make_planner(name).plan(world) is None, name


@pytest.mark.parametrize('name', ['svg', 'nvg', 'bvg', 'rrt'])
def test_edge_cases(name):
    world = load_world(WORLDS / 'empty.yaml')
    planner = make_planner(name)
    same = planner.plan(world, start=(0.0, 0.0), goal=(0.0, 0.0))
    assert same is not None and same.length_m == 0.0 and len(same.waypoints) == 1
    short = planner.plan(world, start=(0.0, 0.0), goal=(0.2, 0.0))
    assert short is not None
    assert np.allclose(short.waypoints, [[0.0, 0.0], [0.2, 0.0]])
    assert planner.plan(world, start=(0.0, 0.0), goal=(9.0, 0.0)) is None
    assert 'outside the room' in planner.build_roadmap(world, goal=(9.0, 0.0)).reason


@pytest.mark.parametrize('name', ['svg', 'nvg', 'bvg', 'rrt'])
def test_start_inside_a_margin_or_a_box(name):
    world = load_world(WORLDS / 'lp2.yaml')
    light = world.obstacle('light')
    beside = (light.pose.x - 0.3 - 0.15, light.pose.y)   # 0.15 m from the box face
    plan = make_planner(name).plan(world, start=beside, goal=(0.7, 1.4))
    assert plan is not None
    inside = (light.pose.x, light.pose.y)
    planner = make_planner(name)
    assert planner.plan(world, start=inside) is None
    assert 'inside' in planner.build_roadmap(world, start=inside).reason


@pytest.mark.parametrize('name', ['svg', 'bvg', 'rrt'])
def test_a_goal_under_a_movable_box_is_planned_to_the_box_under_a_wall_is_not(name):
    # A box pushed onto the goal is the controller's to push off (random_36 pushed a
    # 12 kg box over it and every replan said "goal inside obstacle").
    world = lp2(light=8.0, heavy=100.0)
    light, heavy = world.obstacle('light'), world.obstacle('heavy')
    plan = make_planner(name).plan(world, goal=(light.pose.x, light.pose.y))
    assert plan is not None
    assert plan.path[-1] == pytest.approx([light.pose.x, light.pose.y])
    # Above the mass threshold the box is an obstacle like a wall: no path, and why.
    planner = make_planner(name)
    under_heavy = (heavy.pose.x, heavy.pose.y)
    assert planner.plan(world, goal=under_heavy) is None
    assert 'goal' in planner.build_roadmap(world, goal=under_heavy).reason
    assert 'inside' in planner.build_roadmap(world, goal=under_heavy).reason


def test_plans_are_deterministic():
    world = random_room(11)
    for name in PLANNER_NAMES:
        a = make_planner(name, seed=4).plan(world)
        b = make_planner(name, seed=4).plan(world)
        assert (a is None) == (b is None)
        if a is not None:
            assert np.array_equal(a.path, b.path)


def test_rrt_may_graze_light_boxes_but_not_heavy_ones():
    world = lp2()
    assert make_planner('nvg').plan(world) is None
    assert make_planner('rrt').plan(world) is not None     # through the 0.4 m gap
    assert make_planner('rrt').plan(lp2(light=31.0, heavy=32.0)) is None


def test_roadmap_exports_to_networkx():
    roadmap = make_planner('svg').build_roadmap(lp2())
    graph = roadmap.to_networkx()
    assert graph.number_of_nodes() == len(roadmap.nodes)
    assert graph.number_of_edges() == len(roadmap.edges)
    kinds = {data['kind'] for _, data in graph.nodes(data=True)}
    assert {'start', 'goal', 'free', 'passage'} <= kinds


def test_nvg_is_the_all_fixed_case_of_the_same_machinery():
    world = lp2()
    fixed = replace(world, obstacles=tuple(replace(o, static=True) for o in world.obstacles))
    a = make_planner('nvg').build_roadmap(world)
    b = make_planner('svg').build_roadmap(fixed)
    assert np.array_equal(a.nodes, b.nodes) and np.array_equal(a.edges, b.edges)


@pytest.mark.parametrize('start', [(-2.6, 0.55), (-2.55, 0.5), (-2.6, 0.45)])
def test_a_start_inside_an_immovable_margin_leaves_it(start):
    # Where a replan finds the robot after it rubbed the divider's corner (-2.5, 0.3):
    # 0.15-0.27 m from it, inside the 0.3 m margin. The way out is over the margin's own
    # vertices (on the west side, x = -2.5 - 0.3), which no line from inside is tangent to.
    world = load_world(WORLDS / 'replan.yaml').with_obstacle_mass('upper_box', 1000.0)
    plan = make_planner('svg').plan(world, start=start)
    assert plan is not None
    assert plan.path[1][0] <= -2.6 and plan.path[:, 1].min() < -0.5   # west, then under


def test_a_passage_node_inside_a_margin_reaches_that_margins_vertices():
    # A 0.15 m gap between a static pillar and a 5 kg box; Eq. 1 puts both passage nodes
    # on the box, 0.15 m from the pillar, inside its 0.3 m margin. The goal lies south-east,
    # round the pillar's corner: from the exit node (3.2, 1.35) the way on is over the
    # pillar margin's vertex east of that corner, and no line from inside a convex margin
    # is tangent to its own vertex. With the tangency test applied there, this had no path.
    from shapely.geometry import Point, Polygon
    from svg_mppi_ros.geometry import obstacle_corners
    world = parse_world(corridor([
        {'name': 'pillar', 'size': [0.4, 1.2, 0.5], 'pose': [3.0, 0.6, 0.0], 'static': True},
        {'name': 'box', 'size': [0.4, 0.65, 0.5], 'pose': [3.0, 1.675, 0.0], 'mass': 5.0},
    ], goal=[4.2, 0.45]))
    planner = make_planner('svg')
    plan = planner.plan(world)
    assert plan is not None
    assert pushed(plan, world) == [{'pillar', 'box'}] * 2
    kinds = [plan.roadmap.kinds[k] for k in plan.node_ids]
    assert kinds == [NodeKind.START, NodeKind.PASSAGE, NodeKind.PASSAGE, NodeKind.FREE,
                     NodeKind.GOAL]
    pillar = Polygon(obstacle_corners(world.obstacle('pillar')))
    exit_node, vertex = plan.path[2], plan.path[3]
    assert pillar.distance(Point(exit_node)) == pytest.approx(0.15, abs=1e-6)
    r = planner.settings.safety_margin
    assert pillar.distance(Point(vertex)) == pytest.approx(r, abs=0.03)   # on the margin
    assert vertex[0] > 3.2 and vertex[1] > 1.2                           # past the corner


@pytest.mark.parametrize('seed', [16, 20])
def test_shortcuts_skip_doubling_back_through_free_space(seed):
    from shapely.geometry import LineString, Polygon
    from svg_mppi_ros.geometry import obstacle_corners
    from svg_mppi_ros.planning.visibility import plan_on_roadmap
    world = random_room(seed)
    planner = make_planner('svg')
    raw = plan_on_roadmap(planner.build_roadmap(world), planner.settings.waypoint_spacing)
    plan = planner.plan(world)
    # These two rooms' A* paths go out and come back (random_16: to a passage node
    # 0.9 m east of the start, back north-west; random_9 did too until passage nodes
    # could reach the vertices of the margins they lie in): the shortcut drops vertices, shortens
    # the path by a metre or more and lowers the search cost by the skipped node costs.
    assert len(plan.path) < len(raw.path)
    assert plan.length_m < raw.length_m - 1.0
    assert plan.cost < raw.cost - 1.0
    kept = list(plan.node_ids)
    assert kept == [k for k in raw.node_ids if k in kept]     # a subsequence, in order
    raw_segments = set(zip(raw.node_ids, raw.node_ids[1:]))
    footprints = [Polygon(obstacle_corners(o)) for o in world.obstacles]
    r = planner.settings.safety_margin
    for (i, j), (a, b) in zip(zip(kept, kept[1:]), zip(plan.path, plan.path[1:])):
        if (i, j) in raw_segments:
            continue
        # A new segment keeps r from everything (r cos 22.5 deg: the octagon's measure).
        line = LineString([a, b])
        assert min(line.distance(f) for f in footprints) >= r * np.cos(np.pi / 8) - 1e-6
    assert plan.waypoints[0] == pytest.approx(raw.waypoints[0])
    assert plan.waypoints[-1] == pytest.approx(raw.waypoints[-1])


def door_and_box():
    """
    Return a corridor with a 0.35 m door beside a pillar and a 25 kg box past it.

    The door (5 kg) must be pushed; from the passage node beyond it the straight edge to
    the goal passes 0.23 m below the box, inside its margin, which the paper's graph
    lets a passage node's edges cross at no cost.
    """
    return parse_world(corridor([
        {'name': 'pillar', 'size': [0.2, 1.4, 0.5], 'pose': [2.0, 1.3, 0.0], 'static': True},
        {'name': 'door', 'size': [0.2, 0.25, 0.5], 'pose': [2.0, 0.125, 0.0], 'mass': 5.0},
        {'name': 'box', 'size': [0.6, 0.4, 0.5], 'pose': [3.5, 1.1, 0.0], 'mass': 25.0},
    ]))


def test_svg_edge_cost_charges_eq2_for_a_box_an_edge_passes_and_steers_round_it():
    from shapely.geometry import LineString, Polygon
    from svg_mppi_ros.geometry import obstacle_corners
    world = door_and_box()
    box = Polygon(obstacle_corners(world.obstacles[-1]))
    paper = make_planner('svg').plan(world)
    assert pushed(paper, world) == [{'pillar', 'door'}]
    gap = LineString(paper.path).distance(box)
    assert gap < 0.25                                   # it brushes the 25 kg box
    door_cost = 5.0
    assert paper.cost == pytest.approx(paper.length_m + door_cost)
    # With keep_off the node keeps the robot's room from the pillar and the wall both,
    # 2 cm off the door's face (it lies against the wall), so Eq. 2 charges a little less.
    fits = make_planner('svg', PlannerSettings(keep_off=True)).plan(world)
    assert pushed(fits, world) == [{'pillar', 'door'}]
    assert 4.5 < sum(fits.roadmap.costs[k] for k in fits.node_ids) < 5.0
    charged = make_planner('svg', PlannerSettings(edge_cost=True))
    plan = charged.plan(world)
    assert pushed(plan, world) == [{'pillar', 'door'}]
    # Now it goes round below the box's margin (a few mm longer) and pays nothing more.
    assert LineString(plan.path).distance(box) >= 0.3 - 1e-6
    assert plan.length_m == pytest.approx(paper.length_m, abs=0.05)
    assert plan.cost == pytest.approx(plan.length_m + door_cost)
    # The paper's path on the charged graph pays Eq. 2 for the depth it reached.
    roadmap = charged.build_roadmap(world)
    assert roadmap.path_cost(paper.node_ids, paper.path) == pytest.approx(
        paper.cost + 25.0 * (1.0 - gap / 0.3))
    # BVG knows no masses: the edge cost does not apply to it.
    assert make_planner('bvg', PlannerSettings(edge_cost=True)).build_roadmap(
        world).edge_costs is None


def test_svg_without_eq1_shift_puts_nodes_midway_and_still_weighs_them():
    world = lp2()
    paper = make_planner('svg').build_roadmap(world)
    mid = make_planner('svg', PlannerSettings(eq1_shift=False)).build_roadmap(world)
    assert paper.passages and any(abs(p.gamma - 0.5) > 0.1 for p in paper.passages)
    assert mid.passages and all(p.gamma == pytest.approx(0.5) for p in mid.passages)
    for p in mid.passages:
        masses = [world.obstacles[k].mass if world.obstacles[k].is_movable(30.0) else 0.0
                  for k in p.pair]
        assert p.cost == pytest.approx(node_cost(*p.distances, *masses, 0.3))
    assert max(p.cost for p in mid.passages) > 0.0


def test_rrt_connect_joins_two_trees_and_shortcuts_the_path():
    # A wall across the corridor with one opening near the north wall: the start's tree
    # and the goal's tree meet through it, and the shortcut leaves straight runs only.
    world = parse_world(corridor([
        {'name': 'wall', 'size': [0.2, 1.3, 0.5], 'pose': [3.0, 0.65, 0.0], 'static': True},
    ]))
    settings = PlannerSettings()
    plan = make_planner('rrt', settings, seed=3).plan(world)
    assert plan is not None
    roadmap = plan.roadmap
    assert roadmap.kinds[1] == NodeKind.GOAL and roadmap.goal == 1
    # Both trees grew: nodes hang below the start and below the goal.
    children_of = {int(b) for a, b in roadmap.edges if a in (0, 1)}
    assert any(int(a) == 1 for a, _ in roadmap.edges)
    assert children_of
    # Shortcut: start, a turn or two by the opening, goal; each run is collision-free.
    assert 3 <= len(plan.path) <= 5
    assert plan.path[:, 1].max() > 1.3                       # through the opening
    single = make_planner('rrt', replace(settings, rrt_connect=False), seed=3).plan(world)
    assert single is not None and plan.length_m < single.length_m
    # An empty room needs no tree at all: start and goal see each other.
    empty = parse_world(corridor([]))
    straight = make_planner('rrt', settings).plan(empty)
    assert len(straight.path) == 2


def test_rrt_connect_stops_at_its_time_budget():
    import time
    world = lp2(light=31.0, heavy=32.0)                     # no way through: never joins
    settings = PlannerSettings(rrt_time_budget=0.05, rrt_max_iterations=10 ** 5)
    t0 = time.perf_counter()
    roadmap = make_planner('rrt', settings).build_roadmap(world)
    print(f'RRT-Connect with a 0.05 s budget stopped after {time.perf_counter() - t0:.3f} s')
    assert time.perf_counter() - t0 < 2.0                   # 1e5 samples would take a minute
    assert roadmap.goal == -1 and '0.05 s' in roadmap.reason


def test_fewest_hops_searches_svgs_graph_by_edge_count():
    # The paper protocol's BVG: SVG's graph (true masses in it), fewest edges.
    import networkx as nx
    world = random_room(0)
    from svg_mppi_ros.planning.visibility import plan_on_roadmap
    hops = make_planner('svg-hops').plan(world)
    cheapest = plan_on_roadmap(hops.roadmap, 0.5)              # A* on the same graph
    graph = hops.roadmap.to_networkx()
    assert hops.planner == 'svg-hops'
    assert len(hops.node_ids) - 1 == nx.shortest_path_length(graph, 0, 1)
    assert len(hops.node_ids) < len(cheapest.node_ids)         # here: 10 against 12
    assert hops.cost > cheapest.cost                           # it pushes more mass
