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
One source per setting: a settings dataclass field with its description, unit and range.

The node parameters (nodes/params.py), the ``svg-mppi`` flags (options.py), the checks
in each dataclass's ``__post_init__`` and docs/parameters.md are built from these
fields, so a setting's default, range and meaning are written once, where it is used.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, MISSING
import math
from typing import Any, Callable

__all__ = ['check_ranges', 'default_of', 'GOAL_TOLERANCE_SPEC', 'NON_MOVABLE_MASS',
           'NON_MOVABLE_MASS_SPEC', 'setting', 'Spec', 'spec_of', 'specs_of']


@dataclass(frozen=True, slots=True)
class Spec:
    """
    What a setting means and what it may be.

    :param description: one or two sentences; the unit is added in brackets.
    :param low: the least value (inclusive unless ``above``); ``high`` the most.
    :param above: ``low`` itself is not allowed (a positive number: low 0, above).
    :param choices: the allowed values of a string.
    """

    description: str
    unit: str = ''
    low: float | None = None
    high: float | None = None
    above: bool = False
    choices: tuple[str, ...] = ()

    def text(self) -> str:
        """Return the description with its unit before the last full stop (help texts)."""
        if not self.unit:
            return self.description
        body = self.description[:-1] if self.description.endswith('.') else self.description
        return f'{body} [{self.unit}].'

    def range_text(self) -> str:
        """Return the range as a reader writes it: ``> 0 to 2``, ``0 to 1``, ``>= 1``."""
        if self.choices:
            return ', '.join(f'`{c}`' for c in self.choices)
        low = '' if self.low is None else f'{">" if self.above else ">="} {self.low:g}'
        if self.high is None:
            return low
        if self.low is None:
            return f'<= {self.high:g}'
        return f'{"> " if self.above else ""}{self.low:g} to {self.high:g}'

    def problem(self, value: Any) -> str | None:
        """Return why ``value`` breaks the range or the choices, or ``None``."""
        if self.choices:
            return None if value in self.choices else \
                f'must be one of {", ".join(self.choices)}, got {value!r}'
        if value is None or isinstance(value, (bool, str, tuple)):
            return None
        if math.isnan(value) or (math.isinf(value) and (self.high is not None or value < 0)):
            return f'must be a finite number, got {value!r}'
        if self.low is not None and (value < self.low or (self.above and value == self.low)):
            sign = '>' if self.above else '>='
            return f'must be {sign} {self.low:g}, got {value!r}'
        if self.high is not None and value > self.high:
            return f'must be <= {self.high:g}, got {value!r}'
        return None


def setting(default: Any = MISSING, description: str = '', *, unit: str = '',
            low: float | None = None, high: float | None = None, above: bool = False,
            choices: tuple[str, ...] = (), factory: Callable[[], Any] | None = None,
            spec: Spec | None = None) -> Any:
    """
    Return a dataclass field with its :class:`Spec` in the metadata.

    ``spec``: the spec of a setting two dataclasses share (one written, both read).
    """
    spec = spec or Spec(description, unit, low, high, above, tuple(choices))
    if factory is not None:
        return field(default_factory=factory, metadata={'spec': spec})
    return field(default=default, metadata={'spec': spec})


def spec_of(cls: type, name: str) -> Spec:
    """Return the :class:`Spec` of field ``name`` of the dataclass ``cls``."""
    for f in fields(cls):
        if f.name == name and 'spec' in f.metadata:
            return f.metadata['spec']
    raise KeyError(f'{cls.__name__}.{name} is not a described setting')


def specs_of(cls: type) -> dict[str, Spec]:
    """Return the :class:`Spec` of every described field of ``cls``, in field order."""
    return {f.name: f.metadata['spec'] for f in fields(cls) if 'spec' in f.metadata}


def default_of(cls: type, name: str) -> Any:
    """Return the default of field ``name`` of ``cls``."""
    for f in fields(cls):
        if f.name == name:
            return f.default_factory() if f.default is MISSING else f.default
    raise KeyError(name)


# Settings that two dataclasses hold (the run's and a part's), each written once here.
NON_MOVABLE_MASS = 1000.0
NON_MOVABLE_MASS_SPEC = Spec('Believed mass given to an obstacle marked immovable.', 'kg',
                             30.0, 1e6)
GOAL_TOLERANCE_SPEC = Spec('Distance to the goal that counts as arrived.', 'm', 0.01, 2.0)


def check_ranges(settings: Any) -> None:
    """Raise ``ValueError`` naming the first field of ``settings`` outside its range."""
    cls = type(settings)
    for name, spec in specs_of(cls).items():
        problem = spec.problem(getattr(settings, name))
        if problem is not None:
            raise ValueError(f'{cls.__name__}.{name} {problem}')
