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
World model and world files: robot, box obstacles and room, loaded from and saved to YAML.

The model (:mod:`.model`) is what every part reads; the file format and its checks
(:mod:`.file`, docs/world_format.md) are apart from it.
"""

from svg_mppi_ros.world.file import load_world, parse_world, save_world, world_to_dict, \
    WorldFileError
from svg_mppi_ros.world.model import Bounds, BoxObstacle, DEFAULT_FRICTION, DINGO_MASS, \
    DINGO_SIZE, GOAL_TOLERANCE, MASS_THRESHOLD, Movability, Pose2D, Robot, World

__all__ = [
    'Bounds', 'BoxObstacle', 'DEFAULT_FRICTION', 'DINGO_MASS', 'DINGO_SIZE', 'GOAL_TOLERANCE',
    'MASS_THRESHOLD', 'Movability', 'Pose2D', 'Robot', 'World', 'WorldFileError',
    'load_world', 'parse_world', 'save_world', 'world_to_dict',
]
