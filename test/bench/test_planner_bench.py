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
"""Planner benchmark: statistics by hand, files written, worlds loaded."""

import csv
import json
import math

from conftest import WORLDS
import pytest
from svg_mppi_ros.bench.planners import (benchmark_planners, load_benchmark_worlds,
                                         markdown_table, PlannerResult, summarise)
from svg_mppi_ros.bench.stats import mean_se
from svg_mppi_ros.world import load_world


def result(planner, found, seconds, length=5.0):
    return PlannerResult('w', planner, found, seconds, length if found else math.nan,
                         length if found else math.nan, 2, 1, 10, 20, '' if found else 'x')


def test_mean_and_standard_error_by_hand():
    # mean 3; sample sd sqrt(((1-3)^2 + (3-3)^2 + (5-3)^2) / 2) = 2; se = 2 / sqrt(3).
    assert mean_se([1.0, 3.0, 5.0]) == pytest.approx((3.0, 2.0 / math.sqrt(3.0)))
    assert mean_se([4.0]) == (4.0, 0.0)
    assert all(math.isnan(v) for v in mean_se([]))


def test_summary_against_hand_computed_rows():
    rows = [result('svg', True, 0.010), result('svg', True, 0.020), result('svg', False, 0.030),
            result('nvg', False, 0.002), result('nvg', True, 0.004, length=7.0)]
    summary = summarise(rows, ['svg', 'nvg'])['planners']
    assert summary['svg']['n'] == 3
    assert summary['svg']['success_rate'] == pytest.approx(2 / 3)
    assert summary['svg']['time_mean_s'] == pytest.approx(0.020)
    assert summary['svg']['time_se_s'] == pytest.approx(0.01 / math.sqrt(3))
    assert summary['svg']['path_length_mean_m'] == pytest.approx(5.0)
    assert summary['nvg']['success_rate'] == pytest.approx(0.5)
    table = markdown_table({'planners': summary})
    assert '| SVG | 66.7 | 0.0200 ± 0.0058 | 3 |' in table


def test_benchmark_writes_results_and_summary(tmp_path):
    worlds = load_benchmark_worlds(worlds_dir=WORLDS)
    assert [w.name for w in worlds][0] == 'empty'
    summary = benchmark_planners(worlds, ['svg', 'nvg'], tmp_path, show_progress=False)
    with open(tmp_path / 'results.csv', encoding='utf-8') as stream:
        rows = list(csv.DictReader(stream))
    assert len(rows) == 2 * len(worlds)
    assert {'world', 'planner', 'path_found', 'planner_time_s', 'path_length_m', 'cost',
            'passage_nodes'} <= set(rows[0])
    stored = json.loads((tmp_path / 'summary.json').read_text(encoding='utf-8'))
    assert stored['planners']['svg']['n'] == len(worlds)
    # Every shipped world can be crossed by pushing; only the empty room without.
    assert stored['planners']['svg']['success_rate'] == 1.0
    assert stored['planners']['nvg']['success_rate'] == pytest.approx(1 / len(worlds))
    assert summary['worlds']['n'] == len(worlds)


def test_world_sources_are_exclusive(tmp_path):
    with pytest.raises(ValueError):
        load_benchmark_worlds()
    with pytest.raises(ValueError, match='no \\*.yaml'):
        load_benchmark_worlds(worlds_dir=tmp_path)
    assert [w.name for w in load_benchmark_worlds(2, seed=4)] == ['random_4', 'random_5']


def test_summary_is_strict_json_when_nothing_was_found(tmp_path):
    lp1 = load_world(WORLDS / 'lp1.yaml')
    benchmark_planners([lp1], ['nvg'], tmp_path, show_progress=False)
    text = (tmp_path / 'summary.json').read_text(encoding='utf-8')
    assert 'NaN' not in text
    assert json.loads(text)['planners']['nvg']['path_length_mean_m'] is None
