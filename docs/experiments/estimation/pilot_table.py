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
"""
The exploring pilot's rooms beside the same rooms of the other wrong-belief arms.

    .venv/bin/python docs/experiments/estimation/pilot_table.py

Prints a markdown table: for each room of ``wrong_on_explore_pilot``, the goal time (and
replans) or why the run ended, with exploring, the estimator alone, the monitor alone
and the true masses believed.
"""

import csv
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / 'bench' / 'estimation'


def rows(*folders):
    """Return the rows of these folders by room."""
    out = {}
    for folder in folders:
        with open(BENCH / folder / 'results.csv', encoding='utf-8') as f:
            out.update({r['world']: r for r in csv.DictReader(f)})
    return out


def cell(row):
    """Return the goal time and replans, or why the run ended."""
    if row['reached'] == 'True':
        return f"{float(row['exec_time_s']):.1f} s ({row['replans']} replans)"
    return row['reason']


def main():
    arms = [rows('wrong_on_explore_pilot'), rows('wrong_on'), rows('wrong_off'),
            rows('wrong_oracle', 'wrong_oracle_25')]
    print('| room | exploring (P = 0.2) | estimator on | monitor only | true masses believed |')
    print('| --- | --- | --- | --- | --- |')
    for room in arms[0]:
        print(f'| {room} | ' + ' | '.join(cell(arm[room]) for arm in arms) + ' |')


if __name__ == '__main__':
    main()
