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
"""Without a robot: svg_mppi.launch.py plus mock_vicon (the simulated Dingo and Vicon)."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import IncludeLaunchDescription
from launch.launch_description_sources import PythonLaunchDescriptionSource
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node


def generate_launch_description():
    """mock_vicon stands in for the Vicon bridge and the base; the rest is the robot's."""
    share = get_package_share_directory('svg_mppi_ros')
    robot = IncludeLaunchDescription(
        PythonLaunchDescriptionSource(os.path.join(share, 'launch', 'svg_mppi.launch.py')))
    mock = Node(package='svg_mppi_ros', executable='mock_vicon', name='mock_vicon',
                output='screen', emulate_tty=True,
                parameters=[LaunchConfiguration('params_file'),
                            {'world_file': LaunchConfiguration('world_file')}])
    return LaunchDescription([robot, mock])
