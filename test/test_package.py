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


# rosdistro's database for Jazzy, the entries package.xml uses, copied verbatim with the
# commit and the date they were taken (test/data/rosdistro/README.md).
ROSDISTRO = REPO / 'test' / 'data' / 'rosdistro'
UBUNTU = 'noble'                  # the robot's Ubuntu 24.04, Jazzy's release platform
INSTALLERS = {'apt', 'pip', 'source'}


def rosdep_rule(entry):
    """Return what ``rosdep install`` on Ubuntu noble installs for an entry (None: nothing)."""
    rule = entry.get('ubuntu') if isinstance(entry, dict) else None
    if isinstance(rule, dict) and not set(rule) & INSTALLERS:
        rule = rule.get(UBUNTU, rule.get('*'))      # per-release rules; '*' for the rest
    if isinstance(rule, dict):
        packages = (rule.get('pip') or rule.get('apt') or {}).get('packages', [])
        return {'pip' if 'pip' in rule else 'apt': list(packages)} if packages else None
    return {'apt': list(rule)} if rule else None


def rosdistro():
    """(rosdep keys -> their rules on noble, ROS packages released into Jazzy)."""
    import yaml
    rules = {key: rosdep_rule(entry) for key, entry in yaml.safe_load(
        (ROSDISTRO / 'rosdep_python.yaml').read_text(encoding='utf-8')).items()}
    distribution = yaml.safe_load(
        (ROSDISTRO / 'jazzy_distribution.yaml').read_text(encoding='utf-8'))
    assert UBUNTU in distribution['release_platforms']['ubuntu']
    packages = set()
    for name, repo in distribution['repositories'].items():
        release = repo.get('release')
        if release:                 # REP 143: no package list means the repository's name
            packages |= set(release.get('packages') or [name])
    return rules, packages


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


def test_every_package_xml_key_resolves_on_the_robot_as_rosdep_would():
    rules, ros_packages = rosdistro()
    _, keys = package_keys()
    assert keys
    for key in keys:
        if key in ros_packages:
            continue
        assert key in rules, (f'package.xml: <{key}> is neither a ROS package released into '
                              'Jazzy nor a rosdep key (test/data/rosdistro)')
        assert rules[key], f'package.xml: rosdep installs nothing for <{key}> on {UBUNTU}'
    # The pip key installs the module the nodes import.
    assert rules['python3-pybullet-pip'] == {'pip': ['pybullet']}
    assert rules['python3-numpy'] == {'apt': ['python3-numpy']}


def test_the_resolver_refuses_what_rosdep_refuses():
    # The rules the resolver must read as rosdep does, from entries in rosdistro's files.
    assert rosdep_rule({'ubuntu': {'*': ['python3-tqdm'], 'xenial': None}}) == {
        'apt': ['python3-tqdm']}
    assert rosdep_rule({'ubuntu': {'bionic': ['python3-numba'],
                                   'focal': ['python3-numba']}}) is None
    assert rosdep_rule({'debian': ['python3-x']}) is None
    assert rosdep_rule({'ubuntu': {'*': ['yapf3'], 'noble': None}}) is None


def test_python3_pybullet_without_pip_is_not_a_rosdep_key():
    # The copy holds the sorted block python3-pyaudio .. python3-pyclipper of the original
    # file, where 'python3-pybullet' would sort: its absence there is its absence in rosdep.
    import yaml
    keys = list(yaml.safe_load(
        (ROSDISTRO / 'rosdep_python.yaml').read_text(encoding='utf-8')))
    block = keys[keys.index('python3-pyaudio'):keys.index('python3-pyclipper') + 1]
    assert block == sorted(block) and block[0] < 'python3-pybullet' < block[-1]
    assert 'python3-pybullet' not in keys
    assert 'python3-pybullet' not in package_keys()[1]


def test_every_third_party_module_the_nodes_import_is_declared():
    # What the executables import at run time (the bag commands' rosbags is optional and
    # has no rosdep key: docs/robot.md says how to install it; so is mujoco, the 'sim'
    # extra for the simulated world, which the robot's nodes never load).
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
    stdlib = set(sys.stdlib_module_names) | {'svg_mppi_ros', 'rosbags', 'mujoco'}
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
