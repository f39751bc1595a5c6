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
"""Anytime MPPI: the number of samples K follows the measured update times."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
import math

import numpy as np

from svg_mppi_ros.settings import check_ranges, setting

__all__ = ['AnytimeSettings', 'SampleBudget']


@dataclass(frozen=True, slots=True)
class AnytimeSettings:
    """
    How K adapts so that an update fits its time.

    K is sized for a quantile of the recent per-sample costs, with headroom for the
    updates slower than it (sized for the 90 % quantile and the whole budget, 5-20 % of
    the updates overran where the robot meets boxes; docs/decisions.md).
    """

    update_budget: float = setting(0.064, 'Wall time an MPPI update may take with '
                                   'adapt_samples (0.8 x the 80 ms period; scale it with '
                                   'control_rate).', unit='s', low=0.0, above=True,
                                   high=10.0)
    min_samples: int = setting(16, 'Least K with adapt_samples.', low=2, high=4096)
    max_samples: int = setting(128, 'Most K with adapt_samples (at most the clones the '
                               'engine holds).', low=2, high=4096)
    window: int = setting(25, 'K is chosen from the per-sample costs of the last this many '
                          'updates.', low=1)
    quantile: float = setting(0.95, 'The cost quantile of the window K is sized for.',
                              low=0.0, above=True, high=1.0)
    headroom: float = setting(0.85, 'The share of the budget that quantile may fill.',
                              low=0.0, above=True, high=1.0)
    growth: float = setting(1.25, 'K grows at most by this factor (or one step) per '
                            'update; it falls at once.', low=1.0)
    step: int = setting(8, 'K is a multiple of this (fewer distinct batch sizes).', low=1)

    def __post_init__(self) -> None:
        check_ranges(self)
        if not self.min_samples <= self.max_samples:
            raise ValueError(f'AnytimeSettings: need 2 <= min_samples ({self.min_samples}) <= '
                             f'max_samples ({self.max_samples})')

    def capped(self, samples: int) -> AnytimeSettings:
        """Return these settings with K at most ``samples`` (min_samples lowered to fit)."""
        top = min(self.max_samples, samples)
        return replace(self, max_samples=top, min_samples=min(self.min_samples, top))


class SampleBudget:
    """
    Chooses K for the next update from the time the last ones took.

    The cost of an update is modelled as proportional to K (the fixed part of an update
    is counted per sample too, which only errs on the safe side at small K). K is sized
    so that the ``quantile`` of the recent per-sample costs, and the latest one, fill
    ``headroom`` of the budget: an update that overran cuts K at once; an update well
    within lets K grow by at most ``growth``. So a dense scene never overruns for more
    than an update or two, and a sparse one gets many samples.
    """

    def __init__(self, settings: AnytimeSettings, start: int) -> None:
        self.settings = settings
        self.samples = self._clamp(start)
        self._costs: deque[float] = deque(maxlen=settings.window)

    def _clamp(self, k: float) -> int:
        s = self.settings
        k = int(k // s.step * s.step) if k >= s.step else int(k)
        return max(s.min_samples, min(s.max_samples, k))

    def record(self, samples: int, seconds: float) -> int:
        """
        Take the time of an update that ran ``samples`` rollouts; return the next K.

        Non-finite or non-positive times are ignored (K stays).
        """
        if not (math.isfinite(seconds) and seconds > 0 and samples > 0):
            return self.samples
        cost = seconds / samples
        self._costs.append(cost)
        sized = max(float(np.quantile(self._costs, self.settings.quantile)), cost)
        target = self.settings.headroom * self.settings.update_budget / sized
        # At least one step of growth, or a small K (16 x 1.25 = 20, rounded down) is stuck.
        grown = max(samples * self.settings.growth, samples + self.settings.step)
        self.samples = self._clamp(min(target, grown))
        return self.samples
