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
The beliefs as the nodes publish them, read without ROS.

The monitor's mass estimates: one ``diagnostic_msgs/DiagnosticStatus`` per box on
``svg_mppi/mass_beliefs``, named ``ESTIMATE_PREFIX + box`` with the key-values
:data:`ESTIMATE_KEYS`. The planner's records (what is believed of each box, and the
marks it has answered): one status per box on ``svg_mppi/beliefs``, named
``BELIEF_PREFIX + box`` with the key-values of
:meth:`~svg_mppi_ros.monitoring.belief_state.BeliefState.records`, after one status
named :data:`BELIEFS_HEADER` that holds the ``epoch`` and ``version``. The readers take
any object shaped so: a ``DiagnosticArray`` from rclpy, or its twin decoded from a bag.
"""

from __future__ import annotations

import math

from svg_mppi_ros.monitoring.estimation import MassEstimate

__all__ = ['BELIEF_PREFIX', 'BELIEFS_HEADER', 'ESTIMATE_KEYS', 'ESTIMATE_PREFIX',
           'estimates_from_message', 'records_from_message']

BELIEF_PREFIX = 'svg_mppi: belief of '
BELIEFS_HEADER = 'svg_mppi: beliefs'

ESTIMATE_KEYS = ('mass_kg', 'low_kg', 'high_kg', 'p_immovable', 'pushed_s', 'updates')
ESTIMATE_PREFIX = 'svg_mppi: mass of '


def estimates_from_message(msg) -> tuple[dict[str, MassEstimate], list[str]]:
    """
    Return the mass beliefs of a :func:`estimates_message`, and what was refused, and why.

    Statuses of other publishers (other names) are skipped; one with a key missing or a
    value that is no finite number is refused, naming the box and the key.
    """
    out: dict[str, MassEstimate] = {}
    problems = []
    for status in msg.status:
        if not status.name.startswith(ESTIMATE_PREFIX):
            continue
        name = status.name[len(ESTIMATE_PREFIX):]
        values = {kv.key: kv.value for kv in status.values}
        try:
            numbers = [float(values[k]) for k in ESTIMATE_KEYS]
        except KeyError as missing:
            problems.append(f'{name}: no {missing.args[0]}')
            continue
        except ValueError:
            problems.append(f'{name}: a value that is not a number')
            continue
        if not all(math.isfinite(v) for v in numbers):
            problems.append(f'{name}: a value that is not finite')
            continue
        mass, low, high, p, pushed, updates = numbers
        out[name] = MassEstimate(name, mass, low, high, p, pushed, int(updates))
    return out, problems


def records_from_message(msg) -> tuple[list[dict[str, str]], str, int, str] | None:
    """
    Return the records, epoch, version and last answer of a ``svg_mppi/beliefs`` message.

    ``None`` for a message without the header status or with a version that is no
    integer (not the planner's).
    """
    header = next((s for s in msg.status if s.name == BELIEFS_HEADER), None)
    if header is None:
        return None
    values = {kv.key: kv.value for kv in header.values}
    try:
        version = int(values.get('version', ''))
    except ValueError:
        return None
    records = []
    for status in msg.status:
        if status.name.startswith(BELIEF_PREFIX):
            record = {kv.key: kv.value for kv in status.values}
            record['box'] = status.name[len(BELIEF_PREFIX):]
            records.append(record)
    return records, values.get('epoch', ''), version, header.message
