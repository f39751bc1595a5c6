# Copyright 2026 The svg_mppi_ros authors
# SPDX-License-Identifier: Apache-2.0
"""The core never imports rclpy or message packages."""

from pathlib import Path
import subprocess
import sys

REPO = Path(__file__).resolve().parents[1]
ROS_MODULES = ['rclpy', 'geometry_msgs', 'nav_msgs', 'std_msgs', 'std_srvs',
               'visualization_msgs', 'diagnostic_msgs', 'tf2_ros', 'builtin_interfaces']


def core_modules():
    package = REPO / 'svg_mppi_ros'
    for path in sorted(package.rglob('*.py')):
        rel = path.relative_to(REPO).with_suffix('')
        if 'nodes' in rel.parts:
            continue
        parts = list(rel.parts)
        if parts[-1] == '__init__':
            parts = parts[:-1]
        yield '.'.join(parts)


def test_core_imports_without_ros():
    modules = list(core_modules())
    assert 'svg_mppi_ros.planning.visibility' in modules
    code = ('import sys\n'
            f'for name in {ROS_MODULES!r}:\n'
            '    sys.modules[name] = None\n'
            f'for module in {modules!r}:\n'
            '    __import__(module)\n'
            'print("ok", len(sys.modules))\n')
    result = subprocess.run([sys.executable, '-c', code], cwd=REPO, capture_output=True,
                            text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith('ok')
