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
What SVG's mass awareness buys and costs: SVG-MPPI against BVG-MPPI room by room.

    .venv/bin/python docs/experiments/table1/mass_awareness.py docs/bench/table1_55_physical

Reads a Table I folder of ``svg-mppi bench closed-loop --random N --seed 0`` and
regenerates its rooms (the room generator is seeded) for the boxes' true masses. On the
rooms both methods reach it prints, per method, the time, the force on the robot, how far
the boxes moved, the mass moved (sum over boxes of true mass x displacement, kg m) and the
share of it on boxes of 10 kg or more; then the rooms split by whether SVG-MPPI replanned,
and where only one of the two reached the goal, why the other did not.
"""

import json
import statistics
import sys
from pathlib import Path

from svg_mppi_ros.bench.results import read_results
from svg_mppi_ros.simulation.scenario import random_room

HEAVY_KG = 10.0


def mass_moved(row, masses):
    pushes = json.loads(row['pushes'] or '{}')
    total = sum(masses.get(name, 0.0) * d for name, d in pushes.items())
    heavy = sum(masses.get(name, 0.0) * d for name, d in pushes.items()
                if masses.get(name, 0.0) >= HEAVY_KG)
    return total, heavy


def describe(label, pairs):
    if not pairs:
        return f'| {label} | 0 | - | - | - | - | - | - | - | - |'
    cells = []
    for method in ('svg-mppi', 'bvg-mppi'):
        rows = [p[method] for p in pairs]
        cells += [statistics.mean(float(r['exec_time_s']) for r in rows),
                  statistics.mean(float(r['cumulative_force_kN']) for r in rows),
                  statistics.mean(float(r['box_displacement_m']) for r in rows),
                  statistics.mean(r['mass_moved'] for r in rows)]
    return (f'| {label} | {len(pairs)} | ' + ' | '.join(f'{c:.1f}' for c in cells) + ' |')


def main(folder):
    rows = read_results(Path(folder) / 'results.csv')
    rooms = sorted({r['world'] for r in rows}, key=lambda w: int(w.split('_')[-1]))
    by_room = {}
    for room in rooms:
        world = random_room(int(room.split('_')[-1]))
        assert world.name == room, (world.name, room)
        masses = {o.name: o.simulated_mass for o in world.obstacles
                  if not o.static and o.simulated_mass is not None}
        mine = {r['method']: r for r in rows if r['world'] == room}
        if 'svg-mppi' not in mine or 'bvg-mppi' not in mine:
            continue
        for r in mine.values():
            r['mass_moved'], r['heavy_moved'] = mass_moved(r, masses)
        by_room[room] = mine
    both = [m for m in by_room.values() if m['svg-mppi']['reached'] and m['bvg-mppi']['reached']]
    print(f'{folder}: {len(by_room)} rooms with both methods finished, '
          f'{len(both)} reached by both\n')
    print('| rooms both reach | n | SVG time (s) | SVG robot force (kN) | SVG box travel (m) | '
          'SVG mass moved (kg m) | BVG time (s) | BVG robot force (kN) | BVG box travel (m) | '
          'BVG mass moved (kg m) |')
    print('| --- |' + ' --- |' * 9)
    print(describe('all', both))
    replanned = [m for m in both if int(m['svg-mppi']['replans'])]
    print(describe('SVG-MPPI did not replan', [m for m in both if m not in replanned]))
    print(describe('SVG-MPPI replanned', replanned))
    for method in ('svg-mppi', 'bvg-mppi'):
        moved = sum(m[method]['mass_moved'] for m in both)
        heavy = sum(m[method]['heavy_moved'] for m in both)
        force = sum(float(m[method]['cumulative_force_kN']) for m in both)
        travel = sum(float(m[method]['box_displacement_m']) for m in both)
        print(f'\n{method}: {heavy / moved if moved else 0:.0%} of the mass moved on boxes of '
              f'{HEAVY_KG:.0f} kg or more; {force / travel if travel else float("nan"):.1f} kN '
              f'per box-metre, {1000 * force / moved if moved else float("nan"):.0f} N per kg m')
    less = sum(float(m['svg-mppi']['cumulative_force_kN'])
               < float(m['bvg-mppi']['cumulative_force_kN']) for m in both)
    print(f'SVG-MPPI pushed less (robot force) in {less} of {len(both)}')
    print('\nOnly one reached the goal:')
    for room, m in by_room.items():
        svg, bvg = m['svg-mppi'], m['bvg-mppi']
        if svg['reached'] != bvg['reached']:
            winner, loser = ('SVG-MPPI', bvg) if svg['reached'] else ('BVG-MPPI', svg)
            print(f'  {room}: {winner} only; the other: {loser["reason"]} '
                  f'after {int(loser["replans"])} replans')


if __name__ == '__main__':
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
