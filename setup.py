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
from glob import glob

from setuptools import find_packages, setup

package_name = 'svg_mppi_ros'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test', 'test.*']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
        ('share/' + package_name + '/config', glob('config/*.yaml')),
        ('share/' + package_name + '/config/worlds', glob('config/worlds/*.yaml')),
        ('share/' + package_name + '/config', glob('config/*.rviz')),
        ('share/' + package_name + '/launch', glob('launch/*.launch.py')),
    ],
    install_requires=['setuptools', 'numpy', 'shapely>=2.0', 'networkx', 'pyyaml',
                      'matplotlib', 'pybullet', 'rosbags>=0.10'],
    # The MuJoCo world engine, for simulation and benchmarks only (not on the robot).
    extras_require={'sim': ['mujoco']},
    zip_safe=True,
    maintainer='svg_mppi_ros maintainers',
    maintainer_email='svg-mppi@example.org',
    description='SVG-MPPI: pushing through clutter with movability awareness.',
    license='Apache-2.0',
    tests_require=['pytest', 'hypothesis'],
    entry_points={
        'console_scripts': [
            'svg-mppi = svg_mppi_ros.cli:main',
            # Each node's entry point takes over SIGINT and SIGTERM before importing it
            # (svg_mppi_ros/nodes/process.py), then runs the module's main().
            'global_planner = svg_mppi_ros.nodes.process:global_planner',
            'controller = svg_mppi_ros.nodes.process:controller',
            'movability_monitor = svg_mppi_ros.nodes.process:movability_monitor',
            'mock_vicon = svg_mppi_ros.nodes.process:mock_vicon',
        ],
    },
)
