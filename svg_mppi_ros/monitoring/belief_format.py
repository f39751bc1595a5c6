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
The mass beliefs as the movability monitor publishes them, read without ROS.

One ``diagnostic_msgs/DiagnosticStatus`` per box on ``svg_mppi/mass_beliefs``, named
``ESTIMATE_PREFIX + box`` with the key-values :data:`ESTIMATE_KEYS`. The reader takes any
object shaped so: a ``DiagnosticArray`` from rclpy, or its twin decoded from a bag.
"""

from __future__ import annotations

import math

from svg_mppi_ros.monitoring.estimation import MassEstimate

__all__ = ['ESTIMATE_KEYS', 'ESTIMATE_PREFIX', 'estimates_from_message']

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
