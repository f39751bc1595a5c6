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
On a Clearpath Jazzy Dingo-O: svg_mppi.launch.py in the robot's namespace.

    ros2 launch svg_mppi_ros dingo.launch.py namespace:=do100_0001 world_file:=/path/lab.yaml

Clearpath's platform takes cmd_vel in the robot's namespace through twist_mux (TwistStamped
in Jazzy; teleop and the e-stop rank above it) and publishes wheel odometry on
platform/odom; its velocity controller stops after 0.1 s without a command, so commands go
out at 25 Hz. The goal comes from goal_pose (RViz's 2D Goal Pose). docs/robot.md walks
through the bring-up.
"""

import importlib.util
import os

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, GroupAction
from launch_ros.actions import Node


def robot_launch():
    """Import svg_mppi.launch.py from the package's share folder."""
    path = os.path.join(get_package_share_directory('svg_mppi_ros'), 'launch',
                        'svg_mppi.launch.py')
    spec = importlib.util.spec_from_file_location('svg_mppi_launch', path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def generate_launch_description():
    """Start the robot's nodes with Clearpath's names; namespace and world file are required."""
    robot = robot_launch()
    required = [
        DeclareLaunchArgument('namespace', description="The robot's namespace "
                              '(robot.yaml: system.ros2.namespace), e.g. do100_0001.'),
        DeclareLaunchArgument('world_file', description='The lab world YAML, written from '
                              'config/worlds/lab_template.yaml.'),
    ]
    rest = [a for a in robot.arguments(odom_topic='platform/odom', command_rate='25.0')
            if a.name not in ('namespace', 'world_file')]
    actions = robot.nodes()
    return LaunchDescription(required + rest + [GroupAction(actions)]
                             + robot.InterruptOnShutdown(
                                 [a for a in actions if isinstance(a, Node)]).entities())
