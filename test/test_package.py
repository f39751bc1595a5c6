# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""The package builds with colcon the way it does on the robot."""

import os
from pathlib import Path
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

from conftest import REPO
import pytest


def test_package_xml_declares_every_run_dependency():
    root = ET.parse(REPO / 'package.xml').getroot()
    assert root.get('format') == '3'
    assert root.findtext('name') == 'svg_mppi_ros'
    deps = {e.text for e in root.iter('exec_depend')}
    for dep in ('rclpy', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'std_srvs',
                'visualization_msgs', 'python3-numpy', 'python3-shapely', 'python3-networkx',
                'python3-pybullet', 'python3-yaml'):
        assert dep in deps, dep
    assert root.find('export/build_type').text == 'ament_python'


def test_colcon_build_installs_where_ros2_run_looks(tmp_path):
    colcon = shutil.which('colcon') or str(Path(sys.executable).parent / 'colcon')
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
