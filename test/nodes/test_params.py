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
        assert table and all(f'| `{p.name}` |' in text for p in table)


def _fields(*objects):
    from dataclasses import fields
    return {f.name: getattr(o, f.name) for o in objects for f in fields(o)}


def test_every_parameter_default_is_its_settings_default():
    # The settings dataclasses are the one place a default is typed: a parameter that
    # names one of their fields (or a cost weight, as `<name>.weight`) must carry it.
    from svg_mppi_ros.mppi.controller import ControllerSettings
    from svg_mppi_ros.monitoring.monitor import MonitorSettings
    from svg_mppi_ros.mppi.optimizer import CostWeights, MPPISettings
    from svg_mppi_ros.planning import PlannerSettings
    from svg_mppi_ros.simulation.runner import RunSettings
    run = RunSettings()
    sources = {
        'global_planner': _fields(run.planner),
        'controller': {**_fields(MPPISettings(), ControllerSettings()),
                       **{name: getattr(CostWeights(), field)
                          for name, field in CostWeights.parameters().items()}},
        'movability_monitor': {**_fields(MonitorSettings()),
                               'goal_tolerance': ControllerSettings().goal_tolerance,
                               'mass_threshold': PlannerSettings().mass_threshold},
    }
    checked = 0
    for node, defaults in sources.items():
        for p in TABLES[node]:
            if p.name in defaults:
                assert p.default == defaults[p.name], f'{node} {p.name}'
                checked += 1
    assert checked >= 30
    controller = {p.name for p in TABLES['controller']}
    assert set(CostWeights.parameters()) <= controller      # every weight, by its one name


def test_every_cli_default_is_its_settings_default():
    from svg_mppi_ros.cli import build_parser
    from svg_mppi_ros.monitoring.monitor import MonitorSettings
    from svg_mppi_ros.simulation.runner import RunSettings
    run = RunSettings()
    defaults = {**_fields(run.planner), **_fields(run.mppi), **_fields(MonitorSettings()),
                'timeout': run.timeout_s}
    args = vars(build_parser().parse_args(['bench', 'closed-loop', '--random', '1',
                                           '--out', 'x']))
    checked = 0
    for name, value in args.items():
        if name in defaults and value is not None and name != 'weights':  # a text spec
            assert value == defaults[name], name
            checked += 1
    assert checked >= 8
