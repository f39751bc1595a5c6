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
"""Table I benchmark: statistics by hand, and resuming after an interruption."""

import json
import math

from conftest import WORLDS
import pytest
from svg_mppi_ros.bench.closed_loop import (benchmark_closed_loop, Job, markdown_tables,
                                            read_results, settings_for, summarise)

HEADER = ('world,method,path_found,planner_time_s,reached,exec_time_s,cumulative_force_kN,'
          'replans,reason,pushes\n')


def test_summary_against_a_hand_computed_csv(tmp_path):
    csv = tmp_path / 'results.csv'
    csv.write_text(HEADER
                   + 'a,svg-mppi,True,0.01,True,100.0,10.0,0,goal reached,{}\n'
                   + 'b,svg-mppi,True,0.03,True,120.0,30.0,1,goal reached,{}\n'
                   + 'c,svg-mppi,True,0.02,False,300.0,99.0,2,timeout,{}\n'
                   + 'd,svg-mppi,False,0.02,False,0.0,0.0,0,no path,{}\n'
                   + 'a,nvg-mppi,False,0.001,False,0.0,0.0,0,no path,{}\n', encoding='utf-8')
    table = summarise(read_results(csv), ['svg-mppi', 'nvg-mppi'])['methods']
    svg = table['svg-mppi']
    assert svg['n'] == 4
    assert svg['path_success_rate'] == pytest.approx(0.75)
    assert svg['exec_success_rate'] == pytest.approx(0.5)
    # Time and force over the two successful runs: mean 110 s, sd 14.14, se 10.
    assert svg['exec_time_mean_s'] == pytest.approx(110.0)
    assert svg['exec_time_se_s'] == pytest.approx(10.0)
    assert svg['force_kN_mean'] == pytest.approx(20.0)
    assert svg['force_kN_se'] == pytest.approx(10.0)
    assert svg['planner_time_mean_s'] == pytest.approx(0.02)
    assert svg['failures'] == {'timeout': 1, 'no path': 1}
    assert math.isnan(table['nvg-mppi']['exec_time_mean_s'])
    text = markdown_tables({'methods': table})
    assert '| SVG | 75.0 | 0.0200 ± 0.0041 |' in text
    assert '| SVG-MPPI | 50.0 | 110.0 ± 10.0 | 20.0 ± 10.0 | 4 |' in text


def test_interrupted_benchmark_resumes_without_losing_runs(tmp_path):
    empty = str(WORLDS / 'empty.yaml')
    jobs = [Job('empty', 'svg-mppi', path=empty), Job('empty', 'nvg-mppi', path=empty)]
    # A run that finished before the kill (kept as is), and a row cut short by it.
    (tmp_path / 'results.csv').write_text(
        HEADER + 'empty,svg-mppi,True,0.5,True,42.0,1.5,0,goal reached,{}\n'
        + 'empty,nvg-mppi,True,0.0', encoding='utf-8')
    settings = settings_for(samples=8, timeout_s=40.0, tau_replan=30.0)
    summary = benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)
    rows = read_results(tmp_path / 'results.csv')
    assert len(rows) == 2
    kept = next(r for r in rows if r['method'] == 'svg-mppi')
    assert kept['exec_time_s'] == 42.0                      # not recomputed
    redone = next(r for r in rows if r['method'] == 'nvg-mppi')
    assert redone['reached'] and redone['exec_time_s'] < 40.0
    stored = json.loads((tmp_path / 'summary.json').read_text(encoding='utf-8'))
    assert stored == json.loads(json.dumps(summary).replace('NaN', 'null'))
    assert stored['methods']['svg-mppi']['exec_time_mean_s'] == 42.0
    # Started again with everything done, it computes nothing new.
    again = benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)
    assert again == summary
