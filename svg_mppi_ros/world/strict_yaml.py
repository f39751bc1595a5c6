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
"""Strict YAML reading: no duplicate keys, no alias bombs, no deep nesting, one-line errors."""

from __future__ import annotations

import re
from typing import Any

from svg_mppi_ros.text import short as _short
import yaml

__all__ = ['count_values', 'flow_depth', 'StrictLoader', 'yaml_error']


class StrictLoader(yaml.SafeLoader):
    """A safe YAML loader that refuses duplicate keys (YAML would keep the last one)."""


def _construct_mapping(loader: StrictLoader, node: yaml.MappingNode,
                       deep: bool = False) -> dict:
    loader.flatten_mapping(node)
    mapping: dict = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=deep)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                None, None, f'a mapping key must be a plain value, got {_short(key)}',
                key_node.start_mark) from None
        if key in mapping:
            raise yaml.constructor.ConstructorError(
                None, None, f'duplicate key {_short(key, 40)} (YAML would silently keep the '
                            f'last value)', key_node.start_mark)
        mapping[key] = loader.construct_object(value_node, deep=deep)
    return mapping


StrictLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                             _construct_mapping)


def count_values(data: Any, budget: int) -> None:
    """Walk the document as YAML aliases expand it; raise ``ValueError`` past ``budget``."""
    stack = [data]
    count = 0
    while stack:
        item = stack.pop()
        count += 1
        if count > budget:
            raise ValueError(budget)
        if isinstance(item, dict):
            stack.extend(item.keys())
            stack.extend(item.values())
        elif isinstance(item, (list, tuple)):
            stack.extend(item)


def flow_depth(text: str) -> int:
    """Return the deepest nesting of ``[`` and ``{`` (PyYAML scans deep flow nesting slowly)."""
    depth = deepest = 0
    for match in re.finditer(r'[][{}]', text):
        depth = depth + 1 if match.group() in '[{' else max(0, depth - 1)
        deepest = max(deepest, depth)
    return deepest


def yaml_error(error: yaml.YAMLError) -> str:
    """One line for a YAML error: what is wrong and where (PyYAML's text spans lines)."""
    mark = getattr(error, 'problem_mark', None) or getattr(error, 'context_mark', None)
    problem = getattr(error, 'problem', None) or str(error).splitlines()[0]
    where = f' at line {mark.line + 1}, column {mark.column + 1}' if mark is not None else ''
    return f'not valid YAML{where}: {_short(str(problem), 120)}'
