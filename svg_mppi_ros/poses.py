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
"""The latest pose of every tracked body, and whether they are fit to act on."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math
import threading
from typing import Sequence

import numpy as np

from svg_mppi_ros.geometry import FloatArray

__all__ = ['PoseBook', 'StampedPose']


@dataclass(frozen=True, slots=True)
class StampedPose:
    """A pose (x, y, yaw) with the time it was measured [s] and its frame."""

    pose: FloatArray
    stamp: float
    frame_id: str


class PoseBook:
    """
    Latest pose per body name, with freshness, NaN and frame checks (thread-safe).

    Motion-capture poses arrive on their own threads; the nodes act on a consistent
    snapshot. A body's velocity is estimated from its poses over ``velocity_window``.
    """

    def __init__(self, names: Sequence[str], frame_id: str,
                 velocity_window: float = 0.16) -> None:
        self.names = tuple(names)
        self.frame_id = frame_id
        self.velocity_window = velocity_window
        self._lock = threading.Lock()
        self._latest: dict[str, StampedPose] = {}
        self._history: dict[str, deque[tuple[float, FloatArray]]] = {
            n: deque(maxlen=64) for n in self.names}

    def update(self, name: str, pose: FloatArray, stamp: float, frame_id: str) -> None:
        """Record a measurement of ``name`` (names not tracked are ignored)."""
        if name not in self._history:
            return
        entry = StampedPose(np.asarray(pose, float).copy(), float(stamp), frame_id)
        with self._lock:
            self._latest[name] = entry
            history = self._history[name]
            if np.all(np.isfinite(entry.pose)) and frame_id == self.frame_id and (
                    not history or stamp > history[-1][0]):
                history.append((entry.stamp, entry.pose))

    def missing(self) -> list[str]:
        """Return the names never measured."""
        with self._lock:
            return [n for n in self.names if n not in self._latest]

    def latest(self, name: str) -> StampedPose | None:
        """Return the latest measurement of ``name``, or ``None``."""
        with self._lock:
            return self._latest.get(name)

    def problem(self, now: float, timeout: float, names: Sequence[str] | None = None
                ) -> str | None:
        """
        Return why the poses must not be acted on, or ``None`` if all are fit.

        A pose is unfit when it never arrived, is older than ``timeout`` at ``now`` (by
        its stamp), has a NaN or infinity, or is in a frame other than ``frame_id``.
        """
        with self._lock:
            for name in (self.names if names is None else names):
                entry = self._latest.get(name)
                if entry is None:
                    return f'no pose of {name} yet'
                if entry.frame_id != self.frame_id:
                    return (f'pose of {name} is in frame {entry.frame_id!r}, '
                            f'expected {self.frame_id!r}')
                if not np.all(np.isfinite(entry.pose)):
                    return f'pose of {name} is not finite: {entry.pose.tolist()}'
                age = now - entry.stamp
                if age > timeout:
                    return f'pose of {name} is {age:.2f} s old (pose_timeout {timeout:g} s)'
        return None

    def poses(self) -> dict[str, FloatArray]:
        """Return the latest pose of every measured body."""
        with self._lock:
            return {n: e.pose.copy() for n, e in self._latest.items()}

    def velocity(self, name: str) -> FloatArray:
        """
        Estimate the world-frame motion (vx, vy, wz) of ``name`` from its recent poses.

        Differences the newest pose with the oldest within ``velocity_window`` of it;
        zero with fewer than two poses.
        """
        with self._lock:
            history = list(self._history.get(name, ()))
        if len(history) < 2:
            return np.zeros(3)
        t1, p1 = history[-1]
        t0, p0 = history[-2]
        for t, p in reversed(history[:-1]):
            if t1 - t > self.velocity_window:
                break
            t0, p0 = t, p
        dt = t1 - t0
        if dt <= 0:
            return np.zeros(3)
        dyaw = (p1[2] - p0[2] + math.pi) % (2 * math.pi) - math.pi
        return np.array([(p1[0] - p0[0]) / dt, (p1[1] - p0[1]) / dt, dyaw / dt])
