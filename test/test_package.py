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
"""The package builds with colcon the way it does on the robot."""

import os
from pathlib import Path
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

from conftest import REPO
import pytest


# Every rosdep key package.xml may use, with where rosdistro defines it for Jazzy. Checked
# against ros/rosdistro (rosdep/python.yaml, rosdep/base.yaml and jazzy/distribution.yaml)
# in Dec 2026; a key not listed here must be checked there before it is added.
ROSDEP_KEYS = {
    # rosdep/python.yaml (apt on Ubuntu 24.04, except the -pip key: pip)
    'python3-numpy': 'python.yaml', 'python3-shapely': 'python.yaml',
    'python3-networkx': 'python.yaml', 'python3-yaml': 'python.yaml',
    'python3-matplotlib': 'python.yaml', 'python3-pytest': 'python.yaml',
    'python3-hypothesis': 'python.yaml', 'python3-scipy': 'python.yaml',
    'python3-pybullet-pip': 'python.yaml (pip: pybullet)',
    # ROS packages released into Jazzy (jazzy/distribution.yaml)
    'rclpy': 'rclpy', 'geometry_msgs': 'common_interfaces', 'nav_msgs': 'common_interfaces',
    'std_msgs': 'common_interfaces', 'std_srvs': 'common_interfaces',
    'visualization_msgs': 'common_interfaces', 'diagnostic_msgs': 'common_interfaces',
    'rosgraph_msgs': 'rcl_interfaces', 'rcl_interfaces': 'rcl_interfaces',
    'builtin_interfaces': 'rcl_interfaces', 'ament_index_python': 'ament_index',
    'launch': 'launch', 'launch_ros': 'launch_ros', 'ament_copyright': 'ament_lint',
    'ament_flake8': 'ament_lint', 'ament_pep257': 'ament_lint',
}
# Keys that do not exist in rosdistro and so make `rosdep install` abort.
NOT_ROSDEP_KEYS = ('python3-pybullet', 'python3-rosbags', 'python3-rosbags-pip')


def package_keys():
    root = ET.parse(REPO / 'package.xml').getroot()
    return root, [
        e.text for e in root if e.tag.endswith('depend')]


def test_package_xml_declares_every_run_dependency():
    root, keys = package_keys()
    assert root.get('format') == '3'
    assert root.findtext('name') == 'svg_mppi_ros'
    deps = {e.text for e in root.iter('exec_depend')}
    for dep in ('rclpy', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'std_srvs',
                'visualization_msgs', 'diagnostic_msgs', 'rosgraph_msgs', 'rcl_interfaces',
                'builtin_interfaces', 'python3-numpy', 'python3-shapely', 'python3-networkx',
                'python3-pybullet-pip', 'python3-yaml', 'launch', 'launch_ros'):
        assert dep in deps, dep
    assert root.find('export/build_type').text == 'ament_python'


def test_every_package_xml_key_exists_in_rosdistro_for_jazzy():
    _, keys = package_keys()
    unknown = [k for k in keys if k not in ROSDEP_KEYS]
    assert not unknown, f'not known to be a rosdep key for Jazzy: {unknown}'
    assert not set(keys) & set(NOT_ROSDEP_KEYS)


def test_every_third_party_module_the_nodes_import_is_declared():
    # What the executables import at run time (the bag commands' rosbags is optional and
    # has no rosdep key: docs/robot.md says how to install it).
    import ast
    modules = set()
    for path in (REPO / 'svg_mppi_ros').rglob('*.py'):
        for node in ast.walk(ast.parse(path.read_text(encoding='utf-8'))):
            if isinstance(node, ast.Import):
                modules |= {a.name.split('.')[0] for a in node.names}
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                modules.add(node.module.split('.')[0])
    key_of = {'numpy': 'python3-numpy', 'shapely': 'python3-shapely',
              'networkx': 'python3-networkx', 'yaml': 'python3-yaml',
              'matplotlib': 'python3-matplotlib', 'mpl_toolkits': 'python3-matplotlib',
              'pybullet': 'python3-pybullet-pip'}
    _, keys = package_keys()
    stdlib = set(sys.stdlib_module_names) | {'svg_mppi_ros', 'rosbags'}
    for module in sorted(modules - stdlib):
        key = key_of.get(module, module)
        assert key in keys, f'{module} is imported but package.xml does not declare {key}'


def test_colcon_build_installs_where_ros2_run_looks(tmp_path):
    # This interpreter's colcon: PATH may lead to another Python's (the 3.12 run).
    colcon = str(Path(sys.executable).parent / 'colcon')
    if not os.path.exists(colcon):
        colcon = shutil.which('colcon') or colcon
    if not os.path.exists(colcon):
        pytest.fail('colcon is not installed (requirements-dev.txt installs it)')
    result = subprocess.run(
        [colcon, '--log-base', str(tmp_path / 'log'), 'build', '--base-paths', str(REPO),
         '--build-base', str(tmp_path / 'build'), '--install-base', str(tmp_path / 'install')],
        cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert result.returncode == 0, result.stdout + result.stderr
    install = tmp_path / 'install' / 'svg_mppi_ros'
    assert (install / 'lib' / 'svg_mppi_ros' / 'svg-mppi').exists()
    share = install / 'share' / 'svg_mppi_ros'
    assert (share / 'package.xml').exists()
    assert (share / 'config' / 'worlds' / 'hallway.yaml').exists()
    marker = install / 'share' / 'ament_index' / 'resource_index' / 'packages' / 'svg_mppi_ros'
    assert marker.exists()
