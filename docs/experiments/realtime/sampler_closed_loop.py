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
"""Closed loop before and after the sampler change: SVG-MPPI and BVG-MPPI on rooms 0-19.

Before: the rows of docs/bench/table1 (commit 0161906, the shifted Halton sampler).
After: docs/bench/sampler_scrambled_20 (scrambled, moment-matched).
Run: .venv/bin/python docs/experiments/realtime/sampler_closed_loop.py
"""
import csv
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parents[2] / 'bench'


def rows(folder):
    with open(BENCH / folder / 'results.csv', encoding='utf-8') as f:
        return {(r['world'], r['method']): r for r in csv.DictReader(f)}


before, after = rows('table1'), rows('sampler_scrambled_20')
rooms = [f'random_{i}' for i in range(20)]
print('| method | sampler | goal reached | time (s), mean | force (kN), mean / median | '
      'on the rooms both reach: time / force |')
print('| --- | --- | --- | --- | --- | --- |')
for method in ('svg-mppi', 'bvg-mppi'):
    pairs = [(before[(w, method)], after[(w, method)]) for w in rooms
             if (w, method) in before and (w, method) in after]
    both = [(b, a) for b, a in pairs if b['reached'] == 'True' and a['reached'] == 'True']
    for label, k in (('shifted (before)', 0), ('scrambled, moment-matched', 1)):
        runs = [p[k] for p in pairs]
        ok = [r for r in runs if r['reached'] == 'True']
        t = np.mean([float(r['exec_time_s']) for r in ok])
        f = [float(r['cumulative_force_kN']) for r in ok]
        tb = np.mean([float(p[k]['exec_time_s']) for p in both])
        fb = np.mean([float(p[k]['cumulative_force_kN']) for p in both])
        print(f'| {method} | {label} | {len(ok)} / {len(runs)} | {t:.1f} | '
              f'{np.mean(f):.1f} / {np.median(f):.1f} | {tb:.1f} / {fb:.1f} ({len(both)} rooms) |')
