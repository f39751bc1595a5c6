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
"""The simulated world of a world engine: pybullet's planar one, or MuJoCo's (optional)."""

from __future__ import annotations

from svg_mppi_ros.physics.bodies import RobotModel
from svg_mppi_ros.simulation.simulator import SimSettings, Simulator, WORLD_ENGINES
from svg_mppi_ros.world import World

__all__ = ['make_simulator']


def make_simulator(world: World, settings: SimSettings = SimSettings(),
                   robot: RobotModel | None = None):
    """Return the simulated world of ``settings.engine`` (``Simulator``'s interface)."""
    if settings.engine not in WORLD_ENGINES:
        raise ValueError(f'unknown world engine {settings.engine!r}; expected one of '
                         f'{", ".join(WORLD_ENGINES)}')
    if settings.engine == 'mujoco':
        from svg_mppi_ros.simulation.mujoco_world import MujocoSimulator
        return MujocoSimulator(world, settings, robot)
    return Simulator(world, settings, robot)
