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
SVG's path success against two grid oracles on paper-protocol rooms (boxes 0.375-1.125 m).

- ``oracle``: the robot's centre under SVG's own rules (test/oracle.py): r from
  immovable obstacles except while pushing a movable box, then half its width + 1 cm;
  never inside a footprint. SVG must find a path wherever this one does.
- ``ceiling``: every movable box removed, half the width + 1 cm from what is left: no
  planner that refuses to push static or >= 30 kg obstacles can do better.

Run from the repository root (needs scipy, a test dependency)::

    .venv/bin/python docs/experiments/completeness/planner_completeness.py --rooms 200 \
        --out docs/bench/planner_completeness.json
"""

import argparse
import json
from pathlib import Path
import platform
import subprocess
import sys
import time

import numpy as np

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / 'test'))

from oracle import oracle_path_exists, robot_fits_without_movables  # noqa: E402
from svg_mppi_ros.planning import FALLBACK_MARGIN, make_planner, PlannerSettings  # noqa: E402
from svg_mppi_ros.simulation.scenario import random_room  # noqa: E402


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--rooms', type=int, default=200)
    parser.add_argument('--seed', type=int, default=0)
    parser.add_argument('--out', type=Path, default=None)
    args = parser.parse_args()
    # With keep_off (``--keep-off``): the planner these oracles were built to check; and
    # the default (keep_off off), alone and as ``run`` plans (with the margin fallback).
    planners = {}
    for keep_off, name in ((True, 'svg'), (False, 'svg-default')):
        for margin, suffix in ((None, ''), (FALLBACK_MARGIN, f'+fallback@{FALLBACK_MARGIN:g}')):
            planners[name + suffix] = make_planner(
                'svg', PlannerSettings(fallback_margin=margin, keep_off=keep_off))
    for planner in planners.values():
        planner.plan(random_room(args.seed))          # warm-up
    rows = []
    t_start = time.monotonic()
    for k in range(args.rooms):
        world = random_room(args.seed + k)
        row = {'world': world.name, 'oracle': oracle_path_exists(world).connected,
               'ceiling': robot_fits_without_movables(world)}
        for name, planner in planners.items():
            t0 = time.perf_counter()
            plan = planner.plan(world)
            row[name + '_time_s'] = time.perf_counter() - t0
            row[name] = plan is not None
        rows.append(row)
        if (k + 1) % 20 == 0:
            print(f'{k + 1}/{args.rooms} rooms, {time.monotonic() - t_start:.0f} s', flush=True)
    summary = {'rooms': args.rooms, 'seeds': [args.seed, args.seed + args.rooms - 1],
               'oracle_found': sum(r['oracle'] for r in rows),
               'ceiling_found': sum(r['ceiling'] for r in rows),
               'not_passable_for_the_robot': [r['world'] for r in rows if not r['ceiling']]}
    for name in planners:
        summary[name] = {
            'found': sum(r[name] for r in rows),
            'time_mean_ms': 1000 * float(np.mean([r[name + '_time_s'] for r in rows])),
            'missed_where_oracle_found': [r['world'] for r in rows if r['oracle'] and not r[name]],
            'missed_where_the_robot_fits': [r['world'] for r in rows
                                            if r['ceiling'] and not r[name]],
        }
    summary['commit'] = subprocess.run(['git', 'rev-parse', '--short', 'HEAD'], cwd=REPO,
                                       capture_output=True, text=True).stdout.strip()
    summary['python'] = platform.python_version()
    summary['numpy'] = np.__version__
    text = json.dumps(summary, indent=2)
    print(text)
    if args.out:
        args.out.write_text(json.dumps({'summary': summary, 'rows': rows}, indent=1) + '\n')


if __name__ == '__main__':
    main()
