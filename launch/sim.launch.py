# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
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
