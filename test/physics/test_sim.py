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
"""The simulated Dingo pushes what a 150 N base can push, and stalls on the rest."""

from conftest import corridor, WORLDS
import numpy as np
import pytest
from svg_mppi_ros.physics.planar import RobotModel
from svg_mppi_ros.simulation.simulator import SimSettings, Simulator
from svg_mppi_ros.world import load_world, parse_world


def push(mass, friction, steps=60, command=(0.3, 0.0, 0.0)):
    doc = corridor([{'name': 'box', 'size': [0.6, 0.6, 0.5], 'pose': [1.5, 1.0, 0.0],
                     'mass': mass, 'friction': friction}])
    sim = Simulator(parse_world(doc))
    states = [sim.step(command) for _ in range(steps)]
    sim.close()
    return states


def test_free_motion_reaches_the_command_in_one_step():
    sim = Simulator(load_world(WORLDS / 'empty.yaml'))
    first = sim.step([0.4, -0.2, 0.3])
    # The command is applied in the heading at the start of the step (yaw 0 here).
    assert first.velocity == pytest.approx([0.4, -0.2, 0.3], abs=1e-9)
    assert first.contact_force_norm == pytest.approx(0.0, abs=1e-6)
    # Body-frame commands follow the heading: after turning 90 degrees, +x moves along +y.
    for _ in range(int(round((np.pi / 2) / (0.3 * 0.08))) - 1):
        sim.step([0.0, 0.0, 0.3])
    yaw = sim.state.robot[2]
    assert yaw == pytest.approx(np.pi / 2, abs=0.02)
    moved = sim.step([0.4, 0.0, 0.0])
    assert moved.velocity[:2] == pytest.approx([0.4 * np.cos(yaw), 0.4 * np.sin(yaw)], abs=1e-9)
    sim.close()


def test_light_box_is_pushed_at_coulomb_force():
    states = push(5.0, 0.5)
    last = states[-1]
    assert last.obstacles[4, 0] > 2.0                     # the box moved 0.5 m and more
    assert last.body_velocity[0] == pytest.approx(0.3, abs=1e-6)
    # While pushing at constant speed the contact force is mu m g = 0.5 * 5 * 9.81.
    forces = [s.contact_force_norm for s in states[-10:]]
    assert np.mean(forces) == pytest.approx(0.5 * 5.0 * 9.81, rel=0.02)


def test_heavy_box_on_high_friction_stalls_the_robot():
    states = push(200.0, 1.0)
    last = states[-1]
    assert last.obstacles[4, 0] == pytest.approx(1.5, abs=1e-3)    # did not move
    assert abs(last.body_velocity[0]) < 1e-3                        # the robot stalls
    assert last.contact_force_norm == pytest.approx(RobotModel().max_force, rel=0.02)
    # The wheels slip: odometry still reports the commanded speed.
    assert last.wheel_velocity[0] == pytest.approx(0.3)


def test_a_box_just_above_the_threshold_stops_the_robot():
    # 36 kg at mu 0.5 needs 177 N, more than the base's 150 N; 25 kg needs 123 N.
    heavy = push(36.0, 0.5)
    assert heavy[-1].obstacles[4, 0] - 1.5 < 0.02           # only the impact nudges it
    assert abs(heavy[-1].body_velocity[0]) < 1e-3
    assert heavy[-1].obstacles[4, 0] == pytest.approx(heavy[-20].obstacles[4, 0], abs=1e-6)
    assert push(25.0, 0.5)[-1].obstacles[4, 0] > 1.9


def test_simulator_uses_the_true_mass():
    world = load_world(WORLDS / 'replan.yaml')
    box = world.obstacle('upper_box')
    sim = Simulator(world)
    spec = next(s for s in sim.specs if s.name == 'upper_box')
    assert spec.mass == box.true_mass != box.mass
    sim.close()


def test_simulator_is_deterministic_and_noise_is_seeded():
    world = load_world(WORLDS / 'lp1.yaml')
    commands = np.tile([0.35, 0.05, 0.1], (40, 1))

    def trace(settings):
        sim = Simulator(world, settings)
        out = np.array([sim.step(c).robot for c in commands])
        sim.close()
        return out

    assert np.array_equal(trace(SimSettings()), trace(SimSettings()))
    noisy = SimSettings(friction_noise=0.2, mass_noise=0.2, seed=5)
    assert np.array_equal(trace(noisy), trace(noisy))
    a = Simulator(world, noisy)
    b = Simulator(world, SimSettings(friction_noise=0.2, mass_noise=0.2, seed=6))
    assert a.specs != b.specs
    a.close()
    b.close()


def test_non_finite_command_is_ignored():
    sim = Simulator(load_world(WORLDS / 'empty.yaml'))
    state = sim.step([float('nan'), 0.0, 0.0])
    assert np.all(np.isfinite(state.robot)) and state.body_velocity == pytest.approx([0, 0, 0])
    sim.close()


def test_all_bodies_force_counts_what_the_released_benchmark_counts():
    # Pushing a 5 kg box at constant speed: floor friction is a contact in the authors'
    # engine, so the box's net contact force is m a = 0 and only the robot's mu m g
    # (|Fx| + |Fy|) is left.
    states = push(5.0, 0.5)
    steady = [s.all_bodies_force for s in states[-10:]]
    robot = [abs(s.contact_force[0]) + abs(s.contact_force[1]) for s in states[-10:]]
    assert np.mean(steady) == pytest.approx(np.mean(robot), rel=0.05)
    assert np.mean(robot) == pytest.approx(0.5 * 5.0 * 9.81, rel=0.05)
    # Pressing on a box that does not move (200 kg at mu 1): the box's own net force is
    # the robot's push less its friction, 0, as it stays; the robot's 150 N remains.
    stalled = push(200.0, 1.0)[-1]
    assert stalled.all_bodies_force == pytest.approx(RobotModel().max_force, rel=0.05)
    # Pressing on a static pillar: the pillar's contact force counts as well, so twice
    # (read from its contact points, the robot's from its motor: they agree to 6 %).
    doc = corridor([{'name': 'pillar', 'size': [0.6, 0.6, 0.5], 'pose': [1.5, 1.0, 0.0],
                     'static': True}])
    sim = Simulator(parse_world(doc))
    last = [sim.step((0.3, 0.0, 0.0)) for _ in range(60)][-1]
    sim.close()
    assert last.contact_force_norm == pytest.approx(RobotModel().max_force, rel=0.02)
    assert last.all_bodies_force == pytest.approx(2 * RobotModel().max_force, rel=0.1)
