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
from pathlib import Path

from ament_flake8.main import main_with_errors
import pytest

REPO = Path(__file__).resolve().parents[1]


@pytest.mark.flake8
@pytest.mark.linter
def test_flake8():
    paths = [str(REPO / p) for p in ('svg_mppi_ros', 'test', 'launch', 'setup.py')]
    rc, errors = main_with_errors(argv=paths)
    assert rc == 0, f'Found {len(errors)} code style errors / warnings:\n' + '\n'.join(errors)


def test_flake8_plugins_are_active():
    """The ament_flake8 wheel omits these plugins; without them test_flake8 passes blindly."""
    from importlib.metadata import entry_points
    codes = {ep.name for ep in entry_points(group='flake8.extension')}
    for prefix in ('Q0', 'I', 'A00', 'C4', 'D'):
        assert any(code.startswith(prefix) for code in codes), f'flake8 plugin {prefix} missing'
