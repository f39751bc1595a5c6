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
"""
How far the simulated world is from the controller's model: three named presets.

``twin`` is the controller's own model (the world the figures before it were measured
in). ``lab`` is a Dingo-O in a Vicon room: the MuJoCo world, Clearpath's platform
controller with 30 ms of command latency, a Vicon at 100 Hz with 5 ms of latency and
0.5 mm / 0.1 deg of noise (a calibrated Vicon's figures), and every box's floor
friction off by a factor lognormal(0, 0.2) (the world file's friction is a guess).
``harsh`` is what a bad day brings: the MuJoCo world, 100 ms of latency, 3 mm / 1 deg
of noise, 10 % of the frames lost, a pushed box hidden for up to 0.5 s, friction off
by lognormal(0, 0.4) and every true mass by lognormal(0, 0.3). The perturbations are
drawn from the room's name and the run's seed, so a room under a preset is the same
room for every method.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
import zlib

import numpy as np

from svg_mppi_ros.simulation.base_controller import PlatformSettings
from svg_mppi_ros.simulation.vicon import ViconSettings
from svg_mppi_ros.world import World

__all__ = ['perturbed_world', 'REALITIES', 'Reality', 'reality', 'room_seed']


@dataclass(frozen=True, slots=True)
class Reality:
    """
    One preset: the platform model, the motion capture, the world's perturbations.

    :param engine: the world engine (``pybullet``: the clones' own planar model).
    :param platform: the platform controller model (``None``: the command acts at once).
    :param vicon: what the nodes see of the poses.
    :param friction_sigma: each box's friction times lognormal(0, this).
    :param mass_sigma: each box's true mass times lognormal(0, this).
    """

    name: str
    engine: str = 'pybullet'
    platform: PlatformSettings | None = None
    vicon: ViconSettings = ViconSettings()
    friction_sigma: float = 0.0
    mass_sigma: float = 0.0


REALITIES: dict[str, Reality] = {
    'twin': Reality('twin'),
    'lab': Reality('lab', 'mujoco', PlatformSettings(latency=0.03),
                   ViconSettings(latency=0.005, position_noise=0.0005,
                                 yaw_noise=math.radians(0.1)), friction_sigma=0.2),
    'harsh': Reality('harsh', 'mujoco', PlatformSettings(latency=0.1),
                     ViconSettings(latency=0.005, position_noise=0.003,
                                   yaw_noise=math.radians(1.0), frame_loss=0.1,
                                   occlusion_s=0.5), friction_sigma=0.4, mass_sigma=0.3),
}


def reality(name: str) -> Reality:
    """Return the preset ``name``, or say which there are."""
    if name not in REALITIES:
        raise ValueError(f'unknown reality {name!r}; expected one of {", ".join(REALITIES)}')
    return REALITIES[name]


def room_seed(world: World, seed: int, what: str) -> int:
    """Return a seed drawn from the room's name, the run's seed and what it is for."""
    return zlib.crc32(f'{world.name}/{seed}/{what}'.encode())


def perturbed_world(world: World, preset: Reality, seed: int) -> World:
    """
    Return ``world`` with the preset's friction and true-mass perturbations, per box.

    Beliefs (``mass``) stay the world file's: only what the simulator simulates changes.
    """
    if preset.friction_sigma == 0.0 and preset.mass_sigma == 0.0:
        return world
    rng = np.random.default_rng(room_seed(world, seed, 'world'))
    obstacles = []
    for o in world.obstacles:
        f, m = rng.standard_normal(2)
        if o.static or o.mass is None:
            obstacles.append(o)
            continue
        true = o.simulated_mass * math.exp(preset.mass_sigma * m)
        obstacles.append(replace(o, friction=o.friction * math.exp(preset.friction_sigma * f),
                                 true_mass=true))
    return replace(world, obstacles=tuple(obstacles))
