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
"""A closed-loop benchmark's results.csv: its fields, and rows read back however they were cut."""

from __future__ import annotations

import csv
import json
import math
from pathlib import Path
from typing import Sequence

__all__ = ['CSV_FIELDS', 'OLD_FIELDS', 'OLD_FIELDS_13', 'read_results']


CSV_FIELDS = ('world', 'method', 'path_found', 'planner_time_s', 'reached', 'exec_time_s',
              'cumulative_force_kN', 'replans', 'reason', 'pushes', 'force_all_kN',
              'force_paper_kN', 'box_displacement_m', 'recognised_s', 'beliefs',
              'update_ms_p95', 'estimation_ms_p95')


# Rows of older results: without the all-bodies forces they end at 'pushes'; without
# the mass estimator, at 'box_displacement_m' (both still read).
OLD_FIELDS = CSV_FIELDS[:10]


OLD_FIELDS_13 = CSV_FIELDS[:13]


_MISSING = {'recognised_s': '{}', 'beliefs': '{}'}


def _typed(raw: Sequence[str]) -> dict[str, object]:
    """Return one CSV record as a typed row; ``ValueError`` if it is not a whole row."""
    if len(raw) in (len(OLD_FIELDS), len(OLD_FIELDS_13)):
        raw = list(raw) + [_MISSING.get(f, 'nan') for f in CSV_FIELDS[len(raw):]]
    if len(raw) != len(CSV_FIELDS):
        raise ValueError(f'{len(raw)} fields, {len(CSV_FIELDS)} expected')
    r = dict(zip(CSV_FIELDS, raw))
    for key in ('path_found', 'reached'):
        if r[key] not in ('True', 'False'):
            raise ValueError(f'{key} is {r[key]!r}, True or False expected')
    pushes = json.loads(r['pushes'])               # a row cut in its last field fails here
    if not isinstance(pushes, dict):
        raise ValueError('pushes is not a JSON object')
    if not r['world'] or not r['method']:
        raise ValueError('no world or method')
    return {'world': r['world'], 'method': r['method'], 'path_found': r['path_found'] == 'True',
            'planner_time_s': float(r['planner_time_s']), 'reached': r['reached'] == 'True',
            'exec_time_s': float(r['exec_time_s']),
            'cumulative_force_kN': float(r['cumulative_force_kN']),
            'replans': int(r['replans']), 'reason': r['reason'], 'pushes': r['pushes'],
            'force_all_kN': _float(r['force_all_kN']),
            'force_paper_kN': _float(r['force_paper_kN']),
            'box_displacement_m': _float(r['box_displacement_m']),
            'recognised_s': _json_object(r['recognised_s'], 'recognised_s'),
            'beliefs': _json_object(r['beliefs'], 'beliefs'),   # JSON text, as pushes
            'update_ms_p95': _float(r['update_ms_p95']),
            'estimation_ms_p95': _float(r['estimation_ms_p95'])}


def _float(text: str) -> float:
    """Return the number; NaN as the one ``math.nan``, so rows read twice compare equal."""
    value = float(text)
    return value if value == value else math.nan


def _json_object(text: str, key: str) -> str:
    """Return ``text`` if it is a JSON object (rows keep JSON fields as text)."""
    if not isinstance(json.loads(text), dict):
        raise ValueError(f'{key} is not a JSON object')
    return text


def read_results(path: str | Path, problems: list[str] | None = None
                 ) -> list[dict[str, object]]:
    """
    Read ``results.csv`` back with typed values; a missing file gives no rows.

    Records are read by position, so a header cut or damaged by a kill loses no row. A
    record that is not a whole row (cut by a kill mid-write, a field that does not parse,
    the ``pushes`` JSON unfinished) is dropped, and so is a second row of a (world,
    method) already read: its run is recomputed (or kept once). Each is told in
    ``problems``, with its line.
    """
    target = Path(path)
    if not target.exists():
        return []
    problems = [] if problems is None else problems
    rows: list[dict[str, object]] = []
    seen: set[tuple[str, str]] = set()
    with open(target, newline='', encoding='utf-8', errors='replace') as stream:
        reader = csv.reader(stream)
        while True:
            try:
                raw = next(reader)
            except StopIteration:
                break
            except csv.Error as error:
                problems.append(f'line {reader.line_num}: {error}; dropped')
                continue
            line = reader.line_num
            if tuple(raw) in (CSV_FIELDS, OLD_FIELDS, OLD_FIELDS_13) or not any(raw):
                continue
            try:
                row = _typed(raw)
            except (ValueError, TypeError) as error:
                if line == 1 and all(f in ','.join(CSV_FIELDS) for f in raw):
                    problems.append('line 1: a damaged header; rewritten')
                else:
                    problems.append(f'line {line}: not a whole row ({error}); dropped, '
                                    'that run is recomputed')
                continue
            key = (str(row['world']), str(row['method']))
            if key in seen:
                problems.append(f'line {line}: {key[0]} {key[1]} again; kept once')
                continue
            seen.add(key)
            rows.append(row)
    return rows
