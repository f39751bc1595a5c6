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
"""MPPI benchmark: a tiny real run writes the summary the issue asks for."""

import json

from conftest import WORLDS
import pytest
from svg_mppi_ros.bench.mppi import benchmark_mppi, markdown_table, summarise
from svg_mppi_ros.cli import main
from svg_mppi_ros.mppi.anytime import AnytimeSettings
from svg_mppi_ros.simulation.scenario import random_room
from svg_mppi_ros.world import load_world


def test_tiny_benchmark_writes_summary(tmp_path):
    world = load_world(WORLDS / 'lp1.yaml')
    summary = benchmark_mppi([world], [8, 16], tmp_path, cycles=4, horizon=10, workers=1,
                             show_progress=False)
    stored = json.loads((tmp_path / 'summary.json').read_text(encoding='utf-8'))
    assert stored == json.loads(json.dumps(summary))
    rows = {r['K']: r for r in stored['results']}
    assert set(rows) == {8, 16}
    for k, r in rows.items():
        assert r['T'] == 10 and r['cycles'] == 4
        assert 0 < r['update_ms_median'] <= r['update_ms_p95']
        assert r['raw_ms_median'] > 0
        assert r['efficiency'] == pytest.approx(r['raw_ms_median'] / r['update_ms_median'])
    assert (tmp_path / 'results.csv').read_text().count('\n') == 1 + 8
    assert '| 16 | 16 (16-16) | 4 |' in markdown_table(stored)


@pytest.mark.parametrize('iterations', [20, 100])
def test_anytime_and_prediction_error_in_a_room_where_every_rollout_pushes(tmp_path,
                                                                           iterations):
    # The robot of paper room 3 starts among boxes: nearly every rollout needs physics.
    # Against a reference at the controller's own 20 iterations the same rollouts agree to
    # a millimetre or two (only the clones' histories differ: Bullet's solver order);
    # rollouts compared with the wrong ones would be centimetres to decimetres apart.
    summary = benchmark_mppi([random_room(3)], [16], tmp_path, cycles=6, horizon=10,
                             workers=1, show_progress=False, accuracy=True,
                             reference_iterations=iterations,
                             anytime=AnytimeSettings(update_budget=0.01, min_samples=8,
                                                     max_samples=16))
    r = summary['results'][0]
    assert 8 <= r['samples_min'] <= r['samples_median'] <= r['samples_max'] <= 16
    assert r['physics_rollout_fraction'] > 0.5
    assert 0 < r['physics_share'] <= 1
    assert 0 < r['engine_us_per_clone_step'] < r['all_in_us_per_clone_step']
    if iterations == 20:
        assert r['robot_error_max_m'] < 0.002 and r['box_error_max_m'] < 0.005
    else:
        assert 0 < r['robot_error_mean_m'] <= r['robot_error_max_m'] < 0.05
    rows = (tmp_path / 'results.csv').read_text().splitlines()
    assert rows[0].split(',')[3] == 'samples_used'


def test_summary_by_hand():
    rows = [{'K': 4, 'update_ms': u, 'raw_ms': r, 'physics_rollouts': p}
            for u, r, p in [(10.0, 8.0, 4), (20.0, 9.0, 2), (30.0, 10.0, 0)]]
    result = summarise(rows, [4], 25)['results'][0]
    assert result['update_ms_median'] == 20.0
    assert result['raw_ms_median'] == 9.0
    assert result['efficiency'] == pytest.approx(0.45)
    assert result['update_ms_p95'] == pytest.approx(29.0)
    assert result['physics_rollout_fraction'] == pytest.approx(0.5)


def test_bad_sample_list_is_refused(tmp_path):
    with pytest.raises(SystemExit, match='--samples expects integers'):
        main(['bench', 'mppi', '--worlds', str(WORLDS), '--samples', '64,abc',
              '--out', str(tmp_path)])
