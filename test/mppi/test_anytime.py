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
"""Anytime MPPI: K follows the measured update times, within the budget and the limits."""

import numpy as np
import pytest
from svg_mppi_ros.mppi import controller as controller_module
from svg_mppi_ros.mppi.anytime import AnytimeSettings, SampleBudget
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.controller import Controller, ControllerSettings
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts

BUDGET = AnytimeSettings(update_budget=0.064, min_samples=16, max_samples=128)


def test_an_overrun_cuts_k_at_once_to_what_fits():
    budget = SampleBudget(BUDGET, 128)
    # 128 samples took 200 ms: 1.5625 ms a sample; 85 % of 64 ms fits 34.8, a multiple of
    # 8: 32.
    assert budget.record(128, 0.200) == 32


def test_k_grows_by_at_most_a_quarter_per_update():
    budget = SampleBudget(BUDGET, 32)
    # 32 samples in 8 ms would let 256 fit, but K grows to 32 x 1.25 = 40 only.
    assert budget.record(32, 0.008) == 40
    assert budget.record(40, 0.010) == 48          # 50, down to a multiple of 8


def test_k_stays_within_its_limits():
    budget = SampleBudget(BUDGET, 64)
    assert budget.record(64, 10.0) == 16           # far too slow: min_samples
    k = 16
    for _ in range(30):
        k = budget.record(k, 1e-5 * k)             # far too fast: up to max_samples
    assert k == 128
    assert SampleBudget(BUDGET, 1000).samples == 128
    assert budget.record(64, float('nan')) == 128  # a broken time changes nothing


def test_k_is_sized_for_the_slow_updates_of_the_window():
    budget = SampleBudget(BUDGET, 64)
    # Eight updates at 0.5 ms a sample, two at 1.6 ms: the 95 % quantile of the window
    # (1.6 ms) sizes K, not the median, so the slow scene, when it comes back, fits.
    for _ in range(8):
        budget.record(64, 0.032)
    budget.record(64, 0.1024)
    assert budget.record(64, 0.1024) == 32            # 0.85 x 64 ms / 1.6 ms = 34
    assert budget.record(32, 0.016) == 32             # a fast update: still 1.6 ms
    for _ in range(40):                   # the slow ones leave the window, K grows back
        k = budget.record(budget.samples, 0.0005 * budget.samples)
    assert k == 104                       # 0.85 x 64 ms / 0.5 ms = 108.8


def test_a_small_k_still_grows():
    budget = SampleBudget(BUDGET, 16)
    # 16 x 1.25 = 20 would round down to 16 again: K grows by a step at least.
    assert budget.record(16, 0.001) == 24


def test_settings_refuse_nonsense():
    with pytest.raises(ValueError, match='update_budget'):
        AnytimeSettings(update_budget=0.0)
    with pytest.raises(ValueError, match='min_samples'):
        AnytimeSettings(min_samples=64, max_samples=32)
    with pytest.raises(ValueError, match='headroom'):
        AnytimeSettings(headroom=1.5)


class _PricedRollouts(KinematicRollouts):
    """Kinematic rollouts that advance a fake clock by 1 ms per sample (+ 4 ms each)."""

    def __init__(self, samples, horizon, clock):
        super().__init__(samples, horizon)
        self.clock = clock

    def rollout(self, start, controls, scene=(), budget=None):
        self.clock[0] += 0.004 + 0.001 * len(controls)
        return super().rollout(start, controls, scene, budget)


def test_the_controller_settles_at_the_k_that_fits_its_budget(monkeypatch):
    clock = [0.0]
    monkeypatch.setattr(controller_module.time, 'perf_counter', lambda: clock[0])
    engine = _PricedRollouts(128, 25, clock)
    settings = ControllerSettings(mppi=MPPISettings(samples=32, horizon=25),
                                  anytime=BUDGET)
    ctl = Controller(settings, engine)
    path = np.array([[0.0, 0.0], [5.0, 0.0]])
    used, took = [], []
    for _ in range(20):
        ctl.update(RobotState.at(0.0, 0.0), [], path)
        used.append(ctl.last.samples)
        took.append(ctl.last.seconds)
    # An update takes 4 ms + 1 ms x K: K = 48 takes 52 ms, 56 would take 60 ms, so the
    # largest multiple of 8 within 85 % of the 64 ms budget (54.4 ms) is 48.
    assert used[0] == 32
    assert used[-1] == 48
    assert all(t <= 0.85 * 0.064 + 1e-12 for t in took[5:])
    assert max(used) <= 48


def test_without_anytime_k_stays_what_the_settings_say(monkeypatch):
    clock = [0.0]
    monkeypatch.setattr(controller_module.time, 'perf_counter', lambda: clock[0])
    ctl = Controller(ControllerSettings(mppi=MPPISettings(samples=32, horizon=25)),
                     _PricedRollouts(128, 25, clock))
    for _ in range(5):
        ctl.update(RobotState.at(0.0, 0.0), [], np.array([[0.0, 0.0], [5.0, 0.0]]))
        assert ctl.last.samples == 32
    assert ctl.budget is None
