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
"""The MuJoCo world is right where physics says what is right."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from svg_mppi_ros.simulation.base_controller import PlatformSettings
from svg_mppi_ros.simulation.simulator import SimSettings, Simulator
from svg_mppi_ros.simulation.worlds import make_simulator
from svg_mppi_ros.world import Bounds, BoxObstacle, Pose2D, Robot, World

pytest.importorskip('mujoco', reason="the MuJoCo world needs the 'sim' extra (mujoco)")
from svg_mppi_ros.simulation.mujoco_world import MujocoSimulator  # noqa: E402, I100

G = 9.81


def push_world(mass=20.0, mu=0.5, y=0.0):
    """Return a 0.5 m box 0.09 m ahead of the robot's front, ``y`` off its centre line."""
    box = BoxObstacle('box', (0.5, 0.5, 0.5), Pose2D(0.6, y, 0.0), mass, '/vicon/box',
                      friction=mu)
    return World('push', Bounds(-3, 5, -3, 3), (4.0, 0.0), Robot(start=Pose2D(0.0, 0.0)),
                 (box,))


@pytest.mark.parametrize('mass, mu', [(20.0, 0.5), (10.0, 0.8)])
def test_a_box_pushed_at_constant_speed_takes_mu_m_g(mass, mu):
    # A frictionless probe pushes with its normal force only: what it pushes against is
    # the floor's Coulomb friction (a bumper with friction also loads the box downwards).
    sim = MujocoSimulator(push_world(mass, mu), bumper_friction=0.0)
    forces, speeds = [], []
    for _ in range(60):                                  # 4.8 s at 0.2 m/s
        state = sim.step([0.2, 0.0, 0.0])
        forces.append(-state.contact_force[0])
        speeds.append(state.body_velocity[0])
    assert np.mean(speeds[-25:]) == pytest.approx(0.2, rel=0.05)   # the PI wheel loop
    assert np.mean(forces[-25:]) == pytest.approx(mu * mass * G, rel=0.05)


def test_a_box_at_rest_stays_at_rest():
    sim = MujocoSimulator(push_world())
    start = sim.state.obstacles.copy()
    for _ in range(60):
        state = sim.step([0.0, 0.0, 0.0])
    assert np.abs(state.obstacles - start).max() < 1e-3


@pytest.mark.parametrize('offset, sign', [(0.15, 1.0), (-0.15, -1.0)])
def test_a_box_pushed_off_centre_turns_away_from_the_push(offset, sign):
    # Pushed at a point right of its centre (the box lies left, y > 0) a box turns
    # counter-clockwise: the contact's torque about its centre is -r_y F_x > 0. The base,
    # which holds its speed but not its heading, turns with the face it pushes (measured:
    # 0.019 rad each after 4.8 s, and the box slides 0.04 m further out).
    sim = MujocoSimulator(push_world(y=offset))
    for _ in range(60):
        state = sim.step([0.2, 0.0, 0.0])
    assert sign * state.obstacles[0, 2] > 0.01
    assert sign * (state.obstacles[0, 1] - offset) > 0.02


def test_the_mujoco_base_follows_the_platform_model():
    world = push_world()
    world = replace(world, obstacles=())
    sim = MujocoSimulator(world, SimSettings(platform=PlatformSettings(latency=0.03),
                                             engine='mujoco'))
    speeds = [sim.step([0.4, 0.0, 0.0]).body_velocity[0] for _ in range(8)]
    # 1.0 m/s^2 after 30 ms: 0.04 at 0.08 s, 0.12 at 0.16 s, ... 0.4 from 0.44 s.
    assert speeds[:3] == pytest.approx([0.04, 0.12, 0.2], abs=0.02)
    assert speeds[-1] == pytest.approx(0.4, abs=0.02)


def test_the_world_engine_is_chosen_by_the_settings():
    world = push_world()
    assert isinstance(make_simulator(world, SimSettings()), Simulator)
    assert isinstance(make_simulator(world, SimSettings(engine='mujoco')), MujocoSimulator)
    with pytest.raises(ValueError, match='unknown world engine'):
        make_simulator(world, SimSettings(engine='ode'))
