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
The Dingo-O's platform velocity controller, as a model between the command and the base.

Clearpath's Jazzy configuration (``clearpath_control/config/do100/control.yaml``) runs a
mecanum drive controller at 50 Hz with velocity limits of 1.3 m/s and 4.0 rad/s,
acceleration limits of 1.0 m/s^2 on x and y and 2.0 rad/s^2 on yaw, and drops a
reference older than 0.1 s. A command reaches it after a latency (DDS, twist_mux). The
simulated worlds track the velocity this model hands them; the MPPI clones do not model
it (the gap this model measures).
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.settings import check_ranges, setting

__all__ = ['PlatformController', 'PlatformSettings']


@dataclass(frozen=True, slots=True)
class PlatformSettings:
    """The platform controller's numbers: Clearpath's do100 defaults, and the latency."""

    rate: float = setting(50.0, 'Update rate of the platform velocity controller.',
                          unit='Hz', low=1.0, high=1000.0)
    max_linear: float = setting(1.3, 'Velocity limit on x and y.', unit='m/s', low=0.0,
                                above=True, high=10.0)
    max_angular: float = setting(4.0, 'Yaw rate limit.', unit='rad/s', low=0.0, above=True,
                                 high=20.0)
    linear_acceleration: float = setting(1.0, 'Acceleration limit on x and y.',
                                         unit='m/s^2', low=0.0, above=True, high=100.0)
    angular_acceleration: float = setting(2.0, 'Yaw acceleration limit.', unit='rad/s^2',
                                          low=0.0, above=True, high=100.0)
    reference_timeout: float = setting(0.1, 'A reference older than this is dropped: the '
                                       'controller ramps to zero.', unit='s', low=0.0,
                                       above=True, high=10.0)
    latency: float = setting(0.0, 'From the command to the controller (DDS, twist_mux).',
                             unit='s', low=0.0, high=1.0)

    def __post_init__(self) -> None:
        check_ranges(self)


class PlatformController:
    """
    Commands in, the velocity the base is driven at out, on the controller's own ticks.

    :meth:`command` takes a body-frame (vx, vy, wz) sent at time t; it arrives ``latency``
    later. :meth:`advance` runs the controller's ticks up to a time and returns the
    velocity it held over each tick: the latest arrived reference, clipped to the
    velocity limits, zero once older than ``reference_timeout``, reached at no more than
    the acceleration limits (per axis, as the mecanum controller's limiters).
    """

    def __init__(self, settings: PlatformSettings = PlatformSettings()) -> None:
        self.settings = settings
        self.period = 1.0 / settings.rate
        self.t = 0.0                                   # time of the next tick [s]
        self._last = 0.0                               # where the last advance ended [s]
        self.velocity = np.zeros(3)
        self._queue: deque[tuple[float, FloatArray]] = deque()
        self._reference: tuple[float, FloatArray] | None = None    # arrival, twist
        s = settings
        self._v_max = np.array([s.max_linear, s.max_linear, s.max_angular])
        self._a_max = np.array([s.linear_acceleration, s.linear_acceleration,
                                s.angular_acceleration])

    def command(self, t: float, twist: FloatArray) -> None:
        """Send ``twist`` (body frame) at time ``t``; a non-finite one is refused (zero)."""
        twist = np.asarray(twist, float).reshape(3)
        if not np.all(np.isfinite(twist)):
            twist = np.zeros(3)
        self._queue.append((t + self.settings.latency, twist.copy()))

    def advance(self, until: float) -> list[tuple[float, FloatArray]]:
        """
        Run every tick before ``until``; return (duration, velocity) for each.

        The durations cover the time from the last call to ``until``; a tick the interval
        cuts is split, so a world stepped at another period gets the velocity held over
        each of its steps.
        """
        out: list[tuple[float, FloatArray]] = []
        start = self._last
        while start < until - 1e-12:
            if self.t <= start + 1e-12:
                self._tick(self.t)
                self.t += self.period
            end = min(self.t, until)
            out.append((end - start, self.velocity.copy()))
            start = end
        self._last = max(self._last, until)
        return out

    def mean_velocity(self, until: float) -> FloatArray:
        """Return the velocity held from the last call to ``until``, time-averaged."""
        parts = self.advance(until)
        total = sum(d for d, _ in parts)
        if total <= 0.0:
            return self.velocity.copy()
        return sum(d * v for d, v in parts) / total

    def _tick(self, t: float) -> None:
        while self._queue and self._queue[0][0] <= t + 1e-12:
            self._reference = self._queue.popleft()
        target = np.zeros(3)
        if self._reference is not None and \
                t - self._reference[0] <= self.settings.reference_timeout + 1e-12:
            target = np.clip(self._reference[1], -self._v_max, self._v_max)
        step = self._a_max * self.period
        self.velocity = self.velocity + np.clip(target - self.velocity, -step, step)
