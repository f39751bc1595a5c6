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
"""Renderings for output: short one-line values for errors and logs, strict JSON."""

from __future__ import annotations

import json
import math
from typing import Any

__all__ = ['finite_json', 'json_text', 'short']


def short(value: Any, limit: int = 60) -> str:
    """
    Return ``repr(value)`` cut to ``limit`` characters, on one line.

    A name pasted a million times or a list of a hundred thousand items must not become
    a log line of megabytes.

    >>> short('n' * 1000, 12)
    "'nnnnnnnn..."
    >>> short(list(range(100)))
    'list of 100 items'
    """
    if isinstance(value, (list, tuple, dict)) and len(value) > 20:
        return f'{type(value).__name__} of {len(value)} items'
    if isinstance(value, str) and len(value) > 4 * limit:
        value = value[:limit]
    text = repr(value).replace('\n', ' ')
    return text if len(text) <= limit else text[:limit - 3] + '...'


def finite_json(value: object) -> object:
    """Replace NaN and infinities by None in nested dicts and lists (strict JSON)."""
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [finite_json(v) for v in value]
    return value


def json_text(value: object, **options: Any) -> str:
    """
    Return ``value`` as strict JSON: NaN and infinities become ``null``.

    >>> json_text({'time_s': float('nan'), 'n': [1, float('inf')]})
    '{"time_s": null, "n": [1, null]}'
    """
    return json.dumps(finite_json(value), allow_nan=False, **options)
