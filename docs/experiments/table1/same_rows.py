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
Compare recomputed closed-loop rows with stored ones, field by field, to the digit.

    python docs/experiments/table1/same_rows.py STORED/results.csv NEW/results.csv

Prints every row that differs (with the fields and both values) and the count of equal
rows; exit code 1 if any differs.
"""

import csv
import sys

FIELDS = ('path_found', 'reached', 'exec_time_s', 'cumulative_force_kN', 'replans', 'reason',
          'force_all_kN', 'force_paper_kN', 'box_displacement_m')


def main(stored_csv: str, new_csv: str) -> int:
    with open(stored_csv, encoding='utf-8') as f:
        stored = {(r['world'], r['method']): r for r in csv.DictReader(f)}
    with open(new_csv, encoding='utf-8') as f:
        new = list(csv.DictReader(f))
    same = differ = 0
    for row in new:
        old = stored.get((row['world'], row['method']))
        if old is None:
            print(f'{row["world"]} {row["method"]}: not in the stored rows')
            differ += 1
            continue
        changes = [f'{k}: {old[k]} -> {row[k]}' for k in FIELDS if old.get(k) != row.get(k)]
        if changes:
            differ += 1
            print(f'{row["world"]} {row["method"]}: ' + '; '.join(changes))
        else:
            same += 1
    print(f'{same} rows equal to the digit, {differ} differ, of {len(new)}')
    return 1 if differ else 0


if __name__ == '__main__':
    raise SystemExit(main(*sys.argv[1:3]))
