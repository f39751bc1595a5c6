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
The K-against-quality table of docs/experiments/mppi_realtime.md, from the stored runs.

    .venv/bin/python docs/experiments/realtime/k_quality.py

Reads docs/bench/k_quality_{32,64,128,256}/results.csv (SVG-MPPI on rooms 0-19, fixed K)
and prints, per K: rooms finished, goals reached, mean time and mean / median force over
the runs that reached the goal, and the same means over the rooms every K finished and
reached (paired). A folder still running counts what it has.
"""

from pathlib import Path

import numpy as np

from svg_mppi_ros.bench.results import read_results

BENCH = Path(__file__).resolve().parents[2] / 'bench'
KS = (32, 64, 128, 256)


def main() -> None:
    rows = {k: {r['world']: r for r in read_results(BENCH / f'k_quality_{k}' / 'results.csv')}
            for k in KS}
    paired = set.intersection(*({w for w, r in rows[k].items() if r['reached']} for k in KS))
    print(f'paired: the {len(paired)} rooms every K finished and reached: '
          f'{", ".join(sorted(paired, key=lambda w: int(w.split("_")[1])))}\n')
    print('| K | rooms finished | goal reached | time (s), mean | force (kN), mean / median '
          '| paired: time / force |')
    print('| --- | --- | --- | --- | --- | --- |')
    for k in KS:
        done = rows[k]
        reached = [r for r in done.values() if r['reached']]
        time = np.mean([r['exec_time_s'] for r in reached])
        force = [r['cumulative_force_kN'] for r in reached]
        pt = np.mean([done[w]['exec_time_s'] for w in paired])
        pf = np.mean([done[w]['cumulative_force_kN'] for w in paired])
        print(f'| {k} | {len(done)} | {len(reached)} / {len(done)} | {time:.1f} | '
              f'{np.mean(force):.1f} / {np.median(force):.1f} | {pt:.1f} s / {pf:.1f} kN |')


if __name__ == '__main__':
    main()
