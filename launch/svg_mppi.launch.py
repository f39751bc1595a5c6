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
"""On the robot: global_planner, controller and movability_monitor with one params file."""

import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue

NODES = ('global_planner', 'controller', 'movability_monitor')


def nodes(names):
    """Return the launch actions of the named svg_mppi_ros executables."""
    params = LaunchConfiguration('params_file')
    overrides = {
        'world_file': LaunchConfiguration('world_file'),
        'use_sim_time': ParameterValue(LaunchConfiguration('use_sim_time'), value_type=bool),
    }
    return [Node(package='svg_mppi_ros', executable=name, name=name, output='screen',
                 emulate_tty=True, parameters=[params, overrides]) for name in names]


def arguments():
    """Return the launch arguments shared by both launch files."""
    share = get_package_share_directory('svg_mppi_ros')
    return [
        DeclareLaunchArgument('params_file',
                              default_value=os.path.join(share, 'config', 'svg_mppi.yaml'),
                              description='Parameters of every node.'),
        DeclareLaunchArgument('world_file', default_value='hallway.yaml',
                              description='World YAML: a path or a name in config/worlds.'),
        DeclareLaunchArgument('use_sim_time', default_value='false',
                              description='Follow /clock (replayed bags, mock_vicon).'),
    ]


def generate_launch_description():
    """Planner, controller, monitor: the Vicon bridge and the base come from the robot."""
    return LaunchDescription(arguments() + nodes(NODES))
