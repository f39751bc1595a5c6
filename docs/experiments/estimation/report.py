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
The wrong-belief comparison of issue 23 as one markdown table, from benchmark folders.

    .venv/bin/python docs/experiments/estimation/report.py \\
        'wrong beliefs, estimator on=docs/bench/estimation/wrong_on' \\
        'wrong beliefs, monitor only=docs/bench/estimation/wrong_off' ...

Each argument is LABEL=FOLDER, a folder of ``svg-mppi bench closed-loop`` (or several
joined by ``+``: one benchmark run in parts, each part its own rooms); rows are
compared over the rooms every folder has finished (pairs, so a half-run folder does not
compare other rooms). Prints the table of
:func:`svg_mppi_ros.bench.tables.estimation_table`.
"""

import sys

from svg_mppi_ros.bench.results import read_results
from svg_mppi_ros.bench.tables import estimation_table, summarise


def main(arguments):
    folders = {}
    for item in arguments:
        label, sep, folder = item.partition('=')
        if not sep:
            raise SystemExit(f'{item!r}: expected LABEL=FOLDER')
        # Table I's folders hold every method: only SVG-MPPI's rows are compared.
        folders[label] = [r for part in folder.split('+')
                          for r in read_results(f'{part}/results.csv')
                          if r['method'] == 'svg-mppi']
    common = set.intersection(*({r['world'] for r in rows} for rows in folders.values()))
    summaries = {label: summarise([r for r in rows if r['world'] in common], ['svg-mppi'])
                 for label, rows in folders.items()}
    print(f'{len(common)} rooms finished in every folder\n')
    print(estimation_table(summaries))
    print()
    print(paired_table(folders, common))
    print()
    print(differences(folders, common))


def mean(values):
    """Return the mean of ``values``, NaN if there are none."""
    values = list(values)
    return sum(values) / len(values) if values else float('nan')


def paired_table(folders, common):
    """
    Return time and force on the rooms every folder reached, and time over all rooms.

    Table I averages each folder over its own successes, which compares different rooms
    when the successes differ; here the rooms are the same. "time, all rooms" counts a
    failed run at the time it ended (the 300 s limit for a timeout).
    """
    by_label = {label: {r['world']: r for r in rows if r['world'] in common}
                for label, rows in folders.items()}
    reached = set.intersection(*({w for w, r in rows.items() if r['reached']}
                                 for rows in by_label.values()))
    lines = [f'| rooms | time, the {len(reached)} rooms all reach (s) | force there (kN) | '
             f'time, all {len(common)} rooms, a failure at its end (s) |',
             '| --- | --- | --- | --- |']
    for label, rows in by_label.items():
        lines.append(
            f'| {label} | {mean(rows[w]["exec_time_s"] for w in reached):.1f} | '
            f'{mean(rows[w]["cumulative_force_kN"] for w in reached):.1f} | '
            f'{mean(r["exec_time_s"] for r in rows.values()):.1f} |')
    return '\n'.join(lines)


def differences(folders, common):
    """Return, for every folder after the first, the rooms only it or only the first reaches."""
    reached = {label: {r['world'] for r in rows if r['world'] in common and r['reached']}
               for label, rows in folders.items()}
    labels = list(reached)
    order = sorted(common, key=lambda w: (len(w), w))
    lines = []
    for label in labels[1:]:
        gain = [w for w in order if w in reached[labels[0]] and w not in reached[label]]
        loss = [w for w in order if w in reached[label] and w not in reached[labels[0]]]
        lines.append(f'- only {labels[0]}: {", ".join(gain) or "none"}; '
                     f'only {label}: {", ".join(loss) or "none"}')
    for label, rows in folders.items():
        none = [r['world'] for r in sorted(rows, key=lambda r: (len(r['world']), r['world']))
                if r['world'] in common and r['reason'] == 'no path']
        lines.append(f'- {label}: no path at the start in {len(none)} rooms '
                     f'({", ".join(none) or "none"})')
    return '\n'.join(lines)


if __name__ == '__main__':
    main(sys.argv[1:])
