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
"""The mass estimator: its posterior arithmetic, and what it learns from simulated pushes."""

from dataclasses import replace
import math
from pathlib import Path

import numpy as np
import pytest
from svg_mppi_ros.monitoring.beliefs import (apply_estimates, explorable, route_cost_change,
                                             with_explored)
from svg_mppi_ros.monitoring.estimation import EstimationSettings, MassBelief, MassEstimate
from svg_mppi_ros.monitoring.estimator import MassEstimator
from svg_mppi_ros.simulation.scenario import random_room, TRULY_IMMOVABLE_MASS, with_wrong_beliefs
from svg_mppi_ros.simulation.simulator import Simulator
from svg_mppi_ros.world import Bounds, BoxObstacle, load_world, Pose2D, Robot, World

WORLDS = Path(__file__).resolve().parents[1] / 'config' / 'worlds'
VICON = np.array([0.001, 0.001, 0.004])     # the noise the runner adds (RunSettings)


def three_point_belief(outlier=1.0):
    """Candidates 1, 10 and 100 kg (10 is the prior's centre, added between 1 and 100)."""
    return MassBelief('box', 10.0, EstimationSettings(mass_min=1.0, mass_max=100.0,
                                                      points=2, prior_outlier=outlier))


def test_grid_holds_the_prior_centre_and_cells_split_log_mass_halfway():
    b = three_point_belief()
    np.testing.assert_allclose(b.masses, [1.0, 10.0, 100.0])
    np.testing.assert_allclose(b.edges, [0.0, 0.5 * math.log(10), 1.5 * math.log(10),
                                         math.log(100)])


def test_a_log_uniform_prior_weighs_cells_by_their_width_and_reads_quantiles_in_them():
    b = three_point_belief(outlier=1.0)          # all weight on the log-uniform part
    np.testing.assert_allclose(b.probabilities, [0.25, 0.5, 0.25])
    assert b.median() == pytest.approx(10.0)
    # 10 kg sits mid-cell: half the middle cell and all of the top one lie above it.
    assert b.p_above(10.0) == pytest.approx(0.25 + 0.25)
    assert b.p_above(100.0) == pytest.approx(0.0)
    lo, hi = b.interval(0.5)                     # 25 % to 75 %: the middle cell's ends
    assert lo == pytest.approx(math.sqrt(10)) and hi == pytest.approx(math.sqrt(1000))


def test_prior_mode_is_the_world_files_mass_and_its_spread_is_prior_sigma():
    b = MassBelief('box', 12.3, EstimationSettings(prior_outlier=0.0, points=64))
    assert b.most_probable() == pytest.approx(12.3)
    lo, hi = b.interval(0.9)
    # A log-normal's 90 % interval is exp(+-1.645 sigma) about its median.
    assert math.log(hi / lo) / 2 == pytest.approx(1.645 * 0.5, rel=0.05)


def test_update_is_bayes_rule():
    b = three_point_belief(outlier=1.0)
    b.update(np.log([1.0, 1.0, 6.0]))
    np.testing.assert_allclose(b.probabilities, [0.25, 0.5, 1.5] / np.float64(2.25))
    assert b.updates == 1
    with pytest.raises(ValueError, match='3 finite values'):
        b.update(np.array([0.0, math.nan, 0.0]))


def test_stalled_sums_the_evidence_of_the_last_stall_time_seconds():
    b = MassBelief('box', 10.0, EstimationSettings(stall_time=2.0, stall_evidence=3.0))
    for k in range(5):                        # 5 cycles at 1.0: 5 nats for immovable
        b.weigh_stall(0.1 * k, 1.0)
    assert b.stall_evidence() == pytest.approx(5.0) and b.stalled()
    b.weigh_stall(0.5, -2.5)                  # the box gave way once: 2.5 < 3
    assert not b.stalled()
    b.weigh_stall(2.35, 0.0)                  # 0.0-0.3 fall out of the 2 s window,
    assert b.stall_evidence() == pytest.approx(1.0 - 2.5)           # 0.4 and 0.5 stay
    b.weigh_stall(2.6, 4.0)                   # only 2.6 (and 2.35) within 2 s now
    assert b.stall_evidence() == pytest.approx(4.0) and b.stalled()


def test_a_robot_at_rest_against_an_immovable_box_gets_it_called_immovable():
    # Pressed against it from rest, a box at the threshold would only creep (a few mm a
    # cycle): the evidence still adds up within the stall window.
    world = load_world(WORLDS / 'replan.yaml')
    sim = Simulator(world)
    estimator = MassEstimator(world)
    rng = np.random.default_rng(0)
    try:
        s = sim.state
        estimator.observe(s.t, s.robot, s.obstacles, np.zeros(3))
        called = None
        for k in range(250):
            command = np.array([0.0, 0.3, 0.0]) if k * 0.08 < 3.4 else np.array([0.3, 0, 0])
            s = sim.step(command)        # up into the upper corridor, then into upper_box
            estimator.observe(s.t, s.robot + VICON * rng.standard_normal(3),
                              s.obstacles + VICON * rng.standard_normal(s.obstacles.shape),
                              command)
            if 'upper_box' in estimator.immovable():
                called = s.t
                break
        belief = estimator.beliefs['upper_box']
        assert called is not None and belief.first_contact is not None
        assert called - belief.first_contact < 2.0
    finally:
        estimator.close()
        sim.close()


def test_bad_settings_say_which_field():
    with pytest.raises(ValueError, match='position_noise'):
        EstimationSettings(position_noise=0.0)
    with pytest.raises(ValueError, match='mass_max'):
        EstimationSettings(mass_min=5.0, mass_max=5.0)
    with pytest.raises(ValueError, match='immovable_probability'):
        EstimationSettings(immovable_probability=1.0)


def push_world(true_mass, believed):
    box = BoxObstacle('box', (0.6, 0.6, 0.5), Pose2D(1.0, 0.0, 0.2), believed,
                      true_mass=true_mass)
    pillar = BoxObstacle('pillar', (0.4, 0.4, 0.5), Pose2D(1.0, 1.2, 0.0), None, static=True)
    return World('push', Bounds(-2, 6, -3, 3), (5.0, 0.0), Robot(start=Pose2D(0.0, 0.0, 0.0)),
                 (box, pillar))


def push(world, settings=EstimationSettings(), cycles=60, noise=VICON, seed=0):
    """Drive into the box with jittered commands; feed the estimator noisy poses."""
    rng = np.random.default_rng(seed)
    sim = Simulator(world)
    estimator = MassEstimator(world, settings)
    times = []
    try:
        s = sim.state
        estimator.observe(s.t, s.robot + noise * rng.standard_normal(3),
                          s.obstacles + noise * rng.standard_normal(s.obstacles.shape),
                          np.zeros(3))
        for _ in range(cycles):
            command = np.array([0.3, 0.0, 0.0]) + np.array([0.1, 0.05, 0.05]) \
                * rng.standard_normal(3)
            s = sim.step(command)
            estimator.observe(s.t, s.robot + noise * rng.standard_normal(3),
                              s.obstacles + noise * rng.standard_normal(s.obstacles.shape),
                              command)
            times.append((s.t, estimator.beliefs['box'].p_above(30.0),
                          'box' in estimator.immovable()))
        return estimator.beliefs['box'], times
    finally:
        estimator.close()
        sim.close()


def test_the_replay_is_the_simulator_itself_so_exact_poses_single_out_the_true_mass():
    # The simulator and the replay are one model: without pose noise the true mass,
    # on the grid as the prior's centre, predicts every pose to rounding error.
    settings = EstimationSettings(position_noise=1e-6, yaw_noise=1e-6)
    belief, _ = push(push_world(14.0, 14.0), settings, cycles=30, noise=np.zeros(3))
    assert belief.most_probable() == pytest.approx(14.0)
    assert belief.probabilities.max() > 0.999


@pytest.mark.parametrize('seed', [0, 1])
def test_a_box_heavier_than_believed_is_found_so_and_stays_movable(seed):
    # 25 kg needs most of the robot's 150 N: the pushes tell it from 10 kg. Below about
    # 20 kg they cannot (the motor keeps the commanded speed whatever the box weighs).
    belief, _ = push(push_world(25.0, 10.0), seed=seed)
    lo, hi = belief.interval()
    assert 10.0 < lo <= 25.0 <= hi
    assert belief.p_above(30.0) < 0.95          # not called immovable


def test_an_immovable_box_believed_light_is_called_immovable_within_two_seconds():
    belief, times = push(push_world(TRULY_IMMOVABLE_MASS, 10.0))
    first = next(t for t, p, _ in times if p >= 0.95)
    called = next(t for t, _, immovable in times if immovable)
    assert belief.first_contact is not None
    assert first - belief.first_contact < 2.0
    # Called once the pushes also favour immovable over the threshold (stalled).
    assert first <= called and called - belief.first_contact < 2.0
    assert belief.stalled()
    lo, hi = belief.interval()
    assert lo <= TRULY_IMMOVABLE_MASS <= hi


def test_a_box_over_the_threshold_that_the_robot_moves_is_not_called_immovable():
    # 34 kg is over the planner's 30 kg and within what the Dingo's 150 N pushes: the
    # posterior finds it heavy, but the box gives way, so it is no dead end.
    belief, times = push(push_world(34.0, 20.0))
    lo, hi = belief.interval()
    assert 30.0 < lo <= 34.0 <= hi
    assert belief.p_above(30.0) >= 0.95
    assert belief.contact_s > EstimationSettings().stall_time
    assert belief.stall_evidence() < 0.0 and not belief.stalled()
    assert not any(immovable for _, _, immovable in times)


def test_a_right_belief_stays_movable():
    belief, _ = push(push_world(10.0, 10.0))
    lo, hi = belief.interval()
    assert lo <= 10.0 <= hi
    assert belief.p_above(30.0) < 0.05


def test_boxes_nobody_touches_are_not_replayed():
    belief, _ = push(push_world(10.0, 10.0), cycles=3)   # 3 cycles: 0.1 m, far from it
    assert belief.updates == 0


def test_route_cost_change_applies_the_hysteresis_to_length_plus_eq2():
    box = BoxObstacle('b', (1.0, 1.0, 0.5), Pose2D(0.5, 0.5, 0.0), 12.0)
    path = np.array([[-1.0, 1.1], [2.0, 1.1]])         # 3 m, depth 2/3 into b's margin
    # cost 3 + 2/3 x 12 = 11; 18 kg adds 2/3 x 6 = 4 > 0.25 x 11; 15 kg adds 2 < 2.75.
    assert route_cost_change(path, [box], 0.3, {'b': 12.0}, {'b': 18.0}, 0.25) == \
        pytest.approx(4.0)
    assert route_cost_change(path, [box], 0.3, {'b': 12.0}, {'b': 15.0}, 0.25) is None
    assert route_cost_change(path, [box], 0.3, {'b': 12.0}, {'b': 12.0}, 0.0) is None
    assert route_cost_change(path, [box], 0.3, {'b': 12.0}, {}, 0.25) == pytest.approx(-8.0)


def test_estimates_enter_a_belief_by_the_marking_rule():
    world = push_world(400.0, 10.0)
    heavy = BoxObstacle('safe', (0.6, 0.6, 0.5), Pose2D(3.0, 2.0, 0.0), 50.0)
    world = World(world.name, world.bounds, world.goal, world.robot, world.obstacles + (heavy,))
    original = {o.name: o.mass for o in world.obstacles}

    def estimate(name, mass, p):
        return MassEstimate(name, mass, mass / 2, mass * 2, p, 1.0, 5)
    estimates = {'box': estimate('box', 120.0, 0.9), 'safe': estimate('safe', 8.0, 0.01)}
    out = apply_estimates(world, original, estimates, set(), 30.0, 0.95)
    # Believed movable: it stays under the threshold until the estimator marks it.
    assert out.obstacle('box').mass == pytest.approx(0.99 * 30.0)
    # Believed immovable but probably light: the estimate.
    assert out.obstacle('safe').mass == 8.0
    # Marked (by anyone) or marked once and given back: the belief's own mass.
    marked = world.with_obstacle_mass('box', 1000.0)
    assert apply_estimates(marked, original, estimates, set(), 30.0, 0.95
                           ).obstacle('box').mass == 1000.0
    assert apply_estimates(world, original, estimates, {'box'}, 30.0, 0.95
                           ).obstacle('box').mass == 10.0
    # Not replayed yet: the world file's.
    untouched = {'box': MassEstimate('box', 120.0, 60.0, 240.0, 0.9, 0.0, 0)}
    assert apply_estimates(world, original, untouched, set(), 30.0, 0.95
                           ).obstacle('box').mass == 10.0


def test_wrong_beliefs_are_reproducible_and_as_asked():
    world = random_room(3)
    a = with_wrong_beliefs(world, 0.5, 0.2, seed=1)
    assert a == with_wrong_beliefs(world, 0.5, 0.2, seed=1)
    assert a != with_wrong_beliefs(world, 0.5, 0.2, seed=2)
    before = {o.name: o for o in world.obstacles}
    movable = [o for o in a.obstacles if o.is_movable(30.0)]
    heavy = [o for o in movable if o.true_mass == TRULY_IMMOVABLE_MASS]
    assert len(heavy) == round(0.2 * len(movable))
    for o in a.obstacles:
        if o.static:
            assert o == before[o.name]
        elif o.true_mass != TRULY_IMMOVABLE_MASS:
            assert o.true_mass == before[o.name].mass     # the truth is the room's
    # Over many rooms the log ratio of belief to truth has the asked spread.
    ratios = [math.log(o.mass / o.true_mass) for seed in range(20)
              for o in with_wrong_beliefs(random_room(seed), 0.5, 0.0, seed).obstacles
              if not o.static]
    assert np.std(ratios) == pytest.approx(0.5, rel=0.15)
    assert abs(np.mean(ratios)) < 0.1


def test_the_oracle_believes_the_true_masses_of_the_wrong_room():
    from svg_mppi_ros.simulation.runner import believed_world, RunSettings
    world = random_room(3)
    wrong = believed_world(world, RunSettings(belief_noise=0.5, immovable_fraction=0.2))
    oracle = believed_world(world, RunSettings(belief_noise=0.5, immovable_fraction=0.2,
                                               believe_truth=True))
    assert [o.simulated_mass for o in oracle.obstacles] == \
        [o.simulated_mass for o in wrong.obstacles]
    heavy = [o.name for o in wrong.obstacles
             if o.is_movable(30.0) and o.true_mass == TRULY_IMMOVABLE_MASS]
    assert heavy
    for o in oracle.obstacles:
        assert o.mass == (None if o.static else o.simulated_mass)
        assert o.is_movable(30.0) == (not o.static and o.name not in heavy
                                      and o.simulated_mass < 30.0)


def barrier_world():
    """
    Return a wall across the room with two ways through it.

    The short way is a gap that a box believed 1 kg fills but that truly weighs 400 kg;
    the long way, 2.2 m longer, is an opening by the north wall.
    """
    box = BoxObstacle('door', (0.4, 0.76, 0.5), Pose2D(0.0, 0.0, 0.0), 1.0, '/vicon/door',
                      true_mass=TRULY_IMMOVABLE_MASS)
    south = BoxObstacle('south', (0.3, 2.6, 0.5), Pose2D(0.0, -1.7, 0.0), None, '/vicon/south',
                        static=True)
    north = BoxObstacle('north', (0.3, 1.8, 0.5), Pose2D(0.0, 1.3, 0.0), None, '/vicon/north',
                        static=True)
    return World('barrier', Bounds(-3, 3, -3, 3), (2.5, 0.0), Robot(start=Pose2D(-2.5, 0.0)),
                 (box, south, north))


def test_closed_loop_calls_the_heavy_door_immovable_at_once_and_goes_round():
    # Measured: the mark 0.32 s after the first touch, the goal at 20.6 s; with the
    # monitor alone (no progress, 25 s) the mark after 24.1 s and the goal at 45.1 s.
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.monitoring.beliefs import ESTIMATED
    from svg_mppi_ros.simulation.runner import run_closed_loop, RunSettings
    settings = RunSettings(timeout_s=80.0, stuck_s=30.0, mass_estimation=True,
                           explore_probability=0.0, mppi=MPPISettings(samples=32, seed=0))
    result = run_closed_loop(barrier_world(), settings)
    assert result.reached
    assert [e.condition for e in result.events] == [ESTIMATED]
    assert result.events[0].obstacle == 'door'
    assert result.recognised_s['door'] < 5.0       # the monitor needs 25-30 s
    assert result.pushes['door'] < 0.05
    assert result.trajectory[:, 1].max() > 1.8     # through the opening in the north
    true, _, low, high, p, pushed_s = result.beliefs['door']
    assert low <= true <= high and p >= 0.95 and pushed_s > 0.0


def closed_door_world(believed: float, true: float) -> World:
    """Return the barrier with its north opening shut: the door is the only way through."""
    world = barrier_world()
    door = replace(world.obstacle('door'), mass=believed, true_mass=true)
    north = BoxObstacle('north', (0.3, 2.62, 0.5), Pose2D(0.0, 1.69, 0.0), None,
                        '/vicon/north', static=True)
    return replace(world, name='closed_door',
                   obstacles=(door, world.obstacle('south'), north))


def test_exploring_tries_a_box_believed_heavy_when_it_is_the_only_way():
    # The door is believed 35 kg (immovable: no path at all) but truly weighs 8 kg. With
    # exploring, its prior (lognormal about 35 kg, sigma 0.5) gives p = 0.38 of under
    # 30 kg (0.39 on the grid): it is offered, pushed aside, and the robot arrives.
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.simulation.runner import run_closed_loop, RunSettings
    settings = RunSettings(timeout_s=60.0, stuck_s=30.0, mass_estimation=True,
                           explore_probability=0.0, mppi=MPPISettings(samples=32, seed=0))
    world = closed_door_world(35.0, 8.0)
    assert run_closed_loop(world, settings).reason == 'no path'
    result = run_closed_loop(world, replace(settings, explore_probability=0.2))
    assert result.reached
    assert result.pushes['door'] > 0.2
    true, _, low, high, p, pushed_s = result.beliefs['door']
    assert high < 30.0 and p < 0.05             # found light while pushing it
    # A box far more likely heavy is not offered.
    far = replace(settings, explore_probability=0.5)
    assert run_closed_loop(world, far).reason == 'no path'


def test_an_explored_box_that_is_truly_heavy_is_marked_at_once_and_the_run_ends():
    # Believed 35 kg, truly 400: offered, pushed, called immovable within seconds (the
    # estimator's mark, not the monitor's 25 s), and with no other way the run ends.
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.monitoring.beliefs import ESTIMATED
    from svg_mppi_ros.simulation.runner import run_closed_loop, RunSettings
    settings = RunSettings(timeout_s=60.0, stuck_s=30.0, mass_estimation=True,
                           explore_probability=0.2, mppi=MPPISettings(samples=32, seed=0))
    result = run_closed_loop(closed_door_world(35.0, TRULY_IMMOVABLE_MASS), settings)
    assert result.reason == 'no path after replanning'
    assert [e.condition for e in result.events] == [ESTIMATED]
    assert result.events[0].obstacle == 'door'
    assert result.exec_time_s < 20.0


def four_boxes_world() -> World:
    """Boxes believed 35, 60 and 10 kg, and a wall: what exploring may offer."""
    def box(name, x, mass):
        return BoxObstacle(name, (0.4, 0.4, 0.5), Pose2D(x, 0.0, 0.0), mass, f'/vicon/{name}')
    wall = BoxObstacle('wall', (0.3, 1.0, 0.5), Pose2D(2.0, 1.5, 0.0), None, '/vicon/wall',
                       static=True)
    return World('four', Bounds(-3, 3, -3, 3), (2.5, 0.0), Robot(start=Pose2D(-2.5, 0.0)),
                 (box('b35', -1.0, 35.0), box('b60', 0.0, 60.0), box('b10', 1.0, 10.0), wall))


def test_exploring_offers_boxes_believed_heavy_that_are_likely_enough_light():
    # The priors (lognormal about the world file's mass, sigma 0.5, 10 % log-uniform):
    # p(under 30 kg) = 0.39 for 35 kg and 0.12 for 60 kg, read off the grid's cells.
    world = four_boxes_world()
    original = {o.name: o.mass for o in world.obstacles}
    p_light = {o.name: 1.0 - MassBelief(o.name, o.mass).p_above(30.0)
               for o in world.obstacles if o.mass is not None}
    assert p_light['b35'] == pytest.approx(0.391, abs=0.002)
    assert p_light['b60'] == pytest.approx(0.125, abs=0.002)
    offer = explorable(world, original, p_light, (), 30.0, 0.2)
    assert offer == {'b35': (35.0, pytest.approx(p_light['b35']))}
    # A laxer probability takes the 60 kg box too; never the 10 kg one (movable already)
    # nor the wall.
    assert set(explorable(world, original, p_light, (), 30.0, 0.1)) == {'b35', 'b60'}
    # Not a box offered already or called immovable (skip), nor one a mark has touched.
    assert explorable(world, original, p_light, {'b35'}, 30.0, 0.1).keys() == {'b60'}
    marked = world.with_obstacle_mass('b35', 1000.0)
    assert explorable(marked, original, p_light, (), 30.0, 0.2) == {}


def test_an_explored_box_weighs_just_under_the_threshold_until_it_is_marked():
    world = four_boxes_world()
    original = {o.name: o.mass for o in world.obstacles}
    out = with_explored(world, world, original, {'b35', 'b60'}, (), 30.0)
    assert out.obstacle('b35').mass == pytest.approx(29.7)
    assert out.obstacle('b60').mass == pytest.approx(29.7)
    assert out.obstacle('b10').mass == 10.0
    # Called immovable since, or marked (the belief is not the world file's): as it was.
    assert with_explored(world, world, original, {'b35'}, {'b35'}, 30.0).obstacle(
        'b35').mass == 35.0
    marked = world.with_obstacle_mass('b35', 1000.0)
    assert with_explored(marked, marked, original, {'b35'}, (), 30.0).obstacle(
        'b35').mass == 1000.0
    # Estimates that made it lighter already stand.
    light = world.with_obstacle_mass('b35', 12.0)
    assert with_explored(light, world, original, {'b35'}, (), 30.0).obstacle(
        'b35').mass == 12.0
