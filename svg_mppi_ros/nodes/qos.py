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
"""QoS profiles, one per kind of topic, used by publishers and subscribers alike."""

from __future__ import annotations

from rclpy.qos import (DurabilityPolicy, HistoryPolicy, qos_profile_sensor_data, QoSProfile,
                       ReliabilityPolicy)

__all__ = ['COMMAND', 'LATCHED_NAMES', 'LATCHED_PATH', 'LATEST_POSE', 'MARKERS', 'POSES',
           'POSES_PUBLISHER', 'latched']


def latched(depth: int) -> QoSProfile:
    """
    Return RELIABLE + TRANSIENT_LOCAL with ``depth``: a late joiner gets the last ``depth``.

    Both ends must use it: a volatile publisher and a transient-local subscription are
    incompatible and deliver nothing.
    """
    return QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=depth,
                      reliability=ReliabilityPolicy.RELIABLE,
                      durability=DurabilityPolicy.TRANSIENT_LOCAL)


# /svg_mppi/path: the latest plan, for a controller that starts after the planner.
LATCHED_PATH = latched(1)
# /svg_mppi/non_movable: every name so far (more than any room has obstacles).
LATCHED_NAMES = latched(100)
# Vicon poses: best effort subscriptions accept reliable and best-effort publishers.
POSES = qos_profile_sensor_data
# The same, keeping only the latest pose: the nodes poll it at their own rate.
LATEST_POSE = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.VOLATILE)
POSES_PUBLISHER = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                             reliability=ReliabilityPolicy.RELIABLE)
COMMAND = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=10,
                     reliability=ReliabilityPolicy.RELIABLE)
MARKERS = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=1,
                     reliability=ReliabilityPolicy.RELIABLE)
