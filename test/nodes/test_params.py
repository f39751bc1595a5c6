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
"""The parameter tables against the params file users start from."""

from pathlib import Path

import pytest
from svg_mppi_ros.nodes import params
import yaml

REPO = Path(__file__).resolve().parents[2]
TABLES = {'global_planner': params.PLANNER, 'controller': params.CONTROLLER,
          'movability_monitor': params.MONITOR, 'mock_vicon': params.MOCK_VICON}


@pytest.mark.parametrize('node', sorted(TABLES))
def test_the_params_file_holds_every_parameter_at_its_default(node):
    doc = yaml.safe_load((REPO / 'config' / 'svg_mppi.yaml').read_text(encoding='utf-8'))
    values = doc[f'/**/{node}']['ros__parameters']
    table = {p.name: p for p in TABLES[node]}
    assert set(values) == set(table)
    for name, value in values.items():
        if name == 'world_file':
            continue
        assert value == table[name].default, name
        assert type(value) is type(table[name].default), name      # 0.3, never 0


def test_velocity_limits_reach_mppi():
    values = {p.name: p.default for p in params.CONTROLLER}
    values.update(vx_max=0.2, vy_min=-0.1, wz_max=0.25)
    settings = params.mppi_settings(values)
    assert settings.u_max == (0.2, 0.4, 0.25)
    assert settings.u_min == (-0.2, -0.1, -0.4)


def test_docs_parameters_md_is_what_the_tables_generate():
    text = (REPO / 'docs' / 'parameters.md').read_text(encoding='utf-8')
    assert text == params.markdown(), (
        'docs/parameters.md differs from the parameter tables: regenerate it with '
        'python -m svg_mppi_ros.nodes.params > docs/parameters.md')
    for node, table in params.NODES.items():
        assert f'## {node}' in text
        assert all(f'| `{p.name}` |' in text for p in table)
