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
Without a robot: svg_mppi.launch.py's nodes plus mock_vicon (the simulated Dingo and Vicon).

    ros2 launch svg_mppi_ros sim.launch.py world_file:=replan.yaml [namespace:=r1]

The planner plans to the world file's goal at start (plan_on_start true); with
use_sim_time:=true mock_vicon publishes /clock and the other nodes follow it.
"""

import importlib.util
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import GroupAction
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node
from launch_ros.parameter_descriptions import ParameterValue


def robot_launch():
    """Import svg_mppi.launch.py from the package's share folder."""
    path = os.path.join(get_package_share_directory('svg_mppi_ros'), 'launch',
                        'svg_mppi.launch.py')
    spec = importlib.util.spec_from_file_location('svg_mppi_launch', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def generate_launch_description():
    """mock_vicon stands in for the Vicon bridge and the base; the rest is the robot's."""
    robot = robot_launch()
    config = LaunchConfiguration
    mock = Node(package='svg_mppi_ros', executable='mock_vicon', name='mock_vicon',
                output='screen', emulate_tty=True,
                remappings=[('odom', config('odom_topic'))],
                parameters=[config('params_file'), {
                    'world_file': config('world_file'),
                    # It makes the clock, so it never follows one.
                    'publish_clock': ParameterValue(config('use_sim_time'), value_type=bool),
                }], **robot.held_start('mock_vicon'))
    actions = robot.nodes() + [mock]
    return LaunchDescription(robot.arguments(plan_on_start='true') + [GroupAction(actions)]
                             + robot.InterruptOnShutdown(
                                 [a for a in actions if isinstance(a, Node)]).entities())
