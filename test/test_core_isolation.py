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
"""The core (all but nodes/ and graph/, the ROS layer) never imports rclpy or messages."""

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
        if rel.parts[1] in ('nodes', 'graph'):      # the ROS layer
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
