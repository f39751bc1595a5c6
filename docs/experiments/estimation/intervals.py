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
How far the rooms alone let two benchmark arms' success and time differ: paired bootstrap.

    .venv/bin/python docs/experiments/estimation/intervals.py A B [--draws 20000] [--method M]

A and B are benchmark folders (``folder+folder`` joins a run stored in parts). Over the
rooms both finished (rows of ``--method``, svg-mppi by default): the success difference A - B in points and the change of mean
execution time where both reach the goal (A / B - 1), each with the 95 % interval of
20000 resamplings of the rooms (with replacement, pairs kept together). An interval that
holds a bar's value cannot say whether the bar is met.
"""

import argparse
import csv
from pathlib import Path

import numpy as np


def load(spec: str, method: str) -> dict[str, dict[str, str]]:
    """Return the rows of ``method`` in a folder, or in ``a+b`` folders, by room."""
    rows = {}
    for folder in spec.split('+'):
        with open(Path(folder) / 'results.csv', newline='', encoding='utf-8') as f:
            rows.update({r['world']: r for r in csv.DictReader(f) if r['method'] == method})
    return rows


def main() -> None:
    """Print both differences and their intervals."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('a')
    parser.add_argument('b')
    parser.add_argument('--draws', type=int, default=20000)
    parser.add_argument('--method', default='svg-mppi')
    args = parser.parse_args()
    a, b = load(args.a, args.method), load(args.b, args.method)
    rooms = sorted(set(a) & set(b))
    rng = np.random.default_rng(0)
    won = np.array([a[r]['reached'] == 'True' for r in rooms], float)
    base = np.array([b[r]['reached'] == 'True' for r in rooms], float)
    pick = rng.integers(0, len(rooms), (args.draws, len(rooms)))
    diff = 100.0 * (won[pick].mean(axis=1) - base[pick].mean(axis=1))
    low, high = np.percentile(diff, [2.5, 97.5])
    print(f'{len(rooms)} rooms: success {100 * won.mean():.1f} against {100 * base.mean():.1f} %, '
          f'{100 * (won.mean() - base.mean()):+.1f} points (95 %: {low:+.1f} to {high:+.1f})')
    both = [r for r in rooms if a[r]['reached'] == 'True' and b[r]['reached'] == 'True']
    ta = np.array([float(a[r]['exec_time_s']) for r in both])
    tb = np.array([float(b[r]['exec_time_s']) for r in both])
    pick = rng.integers(0, len(both), (args.draws, len(both)))
    change = 100.0 * (ta[pick].mean(axis=1) / tb[pick].mean(axis=1) - 1.0)
    low, high = np.percentile(change, [2.5, 97.5])
    print(f'{len(both)} rooms both reach: time {ta.mean():.1f} against {tb.mean():.1f} s, '
          f'{100 * (ta.mean() / tb.mean() - 1):+.1f} % (95 %: {low:+.1f} to {high:+.1f})')


if __name__ == '__main__':
    main()
