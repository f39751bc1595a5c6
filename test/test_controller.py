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
"""The controller in closed loop with the simulator, and its safety stops."""

import logging

from conftest import corridor, seeds, WORLDS
import numpy as np
import pytest
from svg_mppi_ros.bench.mppi import obstacles_now
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.clones import PhysicsRollouts
from svg_mppi_ros.mppi.controller import Controller, ControllerSettings
from svg_mppi_ros.mppi.optimizer import CostWeights, MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts
from svg_mppi_ros.simulation.simulator import Simulator
from svg_mppi_ros.world import load_world, parse_world, Pose2D


def closed_loop(world, waypoints, settings, cycles):
    """Run controller and simulator in lockstep; return the final state, force sum, reason."""
    # Clones at 10 solver iterations (the simulator stays at 20): the spreads these tests'
    # margins come from were measured so.
    engine = PhysicsRollouts(settings.mppi.samples, settings.mppi.horizon, iterations=10)
    controller = Controller(settings, engine)
    sim = Simulator(world)
    state, force = sim.state, 0.0
    try:
        for _ in range(cycles):
            command = controller.update(RobotState(state.robot, state.velocity),
                                        obstacles_now(world, state.obstacles), waypoints)
            if controller.last.reason == 'goal reached':
                break
            state = sim.step(command)
            force += state.contact_force_norm
    finally:
        controller.close()
        sim.close()
    return state, force, controller.last.reason


def test_reaches_a_waypoint_two_metres_away():
    world = load_world(WORLDS / 'empty.yaml')
    waypoints = np.array([[-3.5, 0.0], [-3.0, 0.0], [-2.5, 0.0], [-2.0, 0.0], [-1.5, 0.0]])
    # Spread over twelve seeds: it stopped 0.27-0.30 m from the last waypoint, no contact.
    settings = ControllerSettings(mppi=MPPISettings(samples=16, horizon=15, seed=seeds(1)[0]))
    state, force, reason = closed_loop(world, waypoints, settings, 120)
    assert reason == 'goal reached'
    assert np.linalg.norm(state.robot[:2] - waypoints[-1]) <= 0.3 + 0.05
    assert force == pytest.approx(0.0, abs=1e-6)


@pytest.mark.slow
def test_force_term_pushes_less():
    # The waypoints run straight through a 5 kg box in an open room, with room beyond the
    # goal for the box to be pushed on. Without the force term the robot shoves the box
    # aside and along as it comes; with it, it pushes less (it keeps the box ahead of it,
    # pushed straight, instead of driving into it at full speed).
    # Spread over seeds 0-5, 100-102, 200-202: with/without force 0.01-0.97 (median
    # 0.79); the mean over any three consecutive seeds at most 0.91; one run in 24 had not
    # arrived after 150 cycles. Judged on three seeds: their forces summed, < 0.95.
    box = {'name': 'box', 'size': [0.5, 0.5, 0.5], 'pose': [2.0, 1.5, 0.0], 'mass': 5.0,
           'friction': 0.5}
    world = parse_world(corridor([box], length=6.0, width=3.0, start=[0.6, 1.5, 0.0],
                                 goal=[3.9, 1.5]))
    waypoints = np.stack([np.linspace(0.6, 3.9, 8), np.full(8, 1.5)], axis=1)
    totals = {1.0: 0.0, 0.0: 0.0}
    for seed in seeds(3):
        # The paper's five terms only: the path-clearance term (beyond the paper) pays for
        # pushing this box off the path, which is what the force term is measured against.
        for weight in (1.0, 0.0):
            mppi = MPPISettings(samples=32, seed=seed, weights=CostWeights(
                contact_force=weight, path_clearance=0.0))
            state, force, reason = closed_loop(world, waypoints,
                                               ControllerSettings(mppi=mppi), 250)
            assert reason == 'goal reached', (seed, weight)
            totals[weight] += force
    assert totals[0.0] > 3 * 1000.0                    # without the term it really pushed
    assert totals[1.0] < 0.95 * totals[0.0], totals


def kinematic_controller():
    settings = ControllerSettings(mppi=MPPISettings(samples=8, horizon=5))
    return Controller(settings, KinematicRollouts(8, 5))


@pytest.mark.parametrize('pose, velocity', [
    ([float('nan'), 0.0, 0.0], [0.0, 0.0, 0.0]),
    ([0.0, 0.0, 0.0], [0.0, float('inf'), 0.0]),
])
def test_non_finite_state_gives_zero_and_a_reason(pose, velocity, caplog):
    controller = kinematic_controller()
    with caplog.at_level(logging.WARNING):
        command = controller.update(RobotState(np.array(pose), np.array(velocity)), [],
                                    np.array([[1.0, 0.0]]))
    assert command.tolist() == [0.0, 0.0, 0.0]
    assert 'not finite' in controller.last.reason
    assert 'not finite' in caplog.text


def test_non_finite_obstacle_or_missing_path_gives_zero():
    controller = kinematic_controller()
    world = load_world(WORLDS / 'lp1.yaml')
    broken = world.with_obstacle_poses({'box': Pose2D(float('nan'), 0.8, 0.0)}).obstacles
    state = RobotState.at(0.7, 0.8)
    assert controller.update(state, broken, np.array([[5.3, 0.8]])).tolist() == [0.0, 0.0, 0.0]
    assert 'box' in controller.last.reason
    assert controller.update(state, world.obstacles, np.zeros((0, 2))).tolist() == [0, 0, 0]
    assert controller.last.reason == 'no waypoints'


def test_goal_reached_gives_zero():
    controller = kinematic_controller()
    command = controller.update(RobotState.at(0.9, 0.0), [], np.array([[0.0, 0.0], [1.0, 0.0]]))
    assert command.tolist() == [0.0, 0.0, 0.0]
    assert controller.last.reason == 'goal reached'
    moving = controller.update(RobotState.at(0.0, 0.0), [], np.array([[0.0, 0.0], [1.0, 0.0]]))
    assert controller.last.reason == 'tracking' and moving[0] > 0.0
    assert controller.last.best_rollout.shape == (6, 3)
    assert controller.last.sampled_rollouts.shape == (8, 6, 3)


def push_two_boxes(light_first, weights, measure, seed, cycles=250):
    """
    Two boxes 0.14 m apart straddle the path; return how far (lighter, heavier) moved.

    ``None`` if the robot has not arrived after ``cycles`` control steps.
    """
    light, heavy = (5.0, 25.0) if light_first else (25.0, 5.0)
    boxes = [{'name': 'a', 'size': [0.5, 0.5, 0.5], 'pose': [2.0, 0.68, 0.0], 'mass': light,
              'friction': 0.5},
             {'name': 'b', 'size': [0.5, 0.5, 0.5], 'pose': [2.0, 1.32, 0.0], 'mass': heavy,
              'friction': 0.5}]
    world = parse_world(corridor(boxes, length=4.5, width=2.0, start=[0.6, 1.0, 0.0],
                                 goal=[3.9, 1.0]))
    waypoints = np.stack([np.linspace(0.6, 3.9, 8), np.full(8, 1.0)], axis=1)
    settings = ControllerSettings(mppi=MPPISettings(samples=32, weights=weights,
                                                    clearance_measure=measure, seed=seed))
    state, force, reason = closed_loop(world, waypoints, settings, cycles)
    if reason != 'goal reached':
        return None
    moved = np.linalg.norm(state.obstacles[4:6, :2] - [[2.0, 0.68], [2.0, 1.32]], axis=1)
    return (moved[0], moved[1]) if light_first else (moved[1], moved[0])


@pytest.mark.slow
@pytest.mark.parametrize('light_first', [True, False])
def test_where_it_must_push_it_pushes_the_lighter_box(light_first):
    # The paper's five terms. Spread over seeds 0-5, 100-102, 200-202 (both orders, 200
    # cycles): the light box moved 1.56-2.06 m; the heavy one 0 m in 21 of 23 arrivals,
    # 0.003 and 0.27 m in the others; one run in 24 had not arrived. Judged on three
    # seeds: at least two arrive, the heavy box moves less than a third of the light one
    # in every arrival, and it stays put (< 0.1 m) in most.
    runs = [push_two_boxes(light_first, CostWeights(path_clearance=0.0), 'circle', seed)
            for seed in seeds(3)]
    arrived = [r for r in runs if r is not None]
    assert len(arrived) >= 2, runs
    assert all(lighter > 0.5 and heavier < lighter / 3 for lighter, heavier in arrived), runs
    assert np.median([heavier for _, heavier in arrived]) < 0.1, runs


@pytest.mark.slow
@pytest.mark.parametrize('light_first, n', [(True, 5), (False, 3)])
def test_with_path_clearance_by_footprint_it_mostly_pushes_the_lighter_box(light_first, n):
    # With the path-clearance term (beyond the paper) measuring boxes by footprint the
    # choice is less certain. Spread over seeds 0-5, 100-102, 200-202 with the light box
    # first: heavy/light moved 0.03-0.33 in 10 of 12, and in two (seeds 5 and 102) the
    # robot shoved the heavy box (2.2 and 0.76 m) instead. With the heavy box first
    # heavy/light <= 0.12 in all 12. So the light-first order is judged on the median of
    # five seeds, the other on three. (A single seed is a coin toss between machines:
    # one fresh install moved the heavy box 0.134 m where this test once asked < 0.1.)
    # (Measured by the circumscribed circle, Table I's default, the heavy box is shoved
    # aside too, 0.4-1.6 m: README, "Path clearance", a known cost.)
    runs = [push_two_boxes(light_first, CostWeights(), 'footprint', seed) for seed in seeds(n)]
    arrived = [r for r in runs if r is not None]
    assert len(arrived) >= n - 1, runs
    assert np.median([heavier / lighter for lighter, heavier in arrived]) < 1 / 3, runs
    assert np.median([lighter for lighter, _ in arrived]) > 0.5, runs
