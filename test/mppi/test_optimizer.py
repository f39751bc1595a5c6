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
"""MPPI on the kinematic model: it follows waypoints, reproducibly, with a warm start."""

from dataclasses import replace

import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import integrate_kinematic, RobotState
from svg_mppi_ros.mppi.optimizer import MPPI, MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts

WAYPOINTS = np.stack([np.linspace(0.0, 2.0, 5), np.zeros(5)], axis=1)


def run(settings, cycles, start=(0.0, 0.5, 0.0)):
    mppi = MPPI(settings, KinematicRollouts(settings.samples, settings.horizon))
    pose = np.array(start, float)
    for _ in range(cycles):
        result = mppi.step(RobotState(pose, np.zeros(3)), WAYPOINTS)
        states, _ = integrate_kinematic(pose, result.command[None, None], settings.dt)
        pose = states[0, -1]
    return pose, result, mppi


def test_mppi_reduces_the_distance_to_the_goal():
    settings = MPPISettings(samples=48, horizon=15)
    pose, _, _ = run(settings, 60)
    assert np.linalg.norm(pose[:2] - WAYPOINTS[-1]) < 0.35


def test_same_seed_same_command():
    settings = MPPISettings(samples=32, horizon=10, seed=3)
    a = run(settings, 3)[1].command
    b = run(settings, 3)[1].command
    c = run(replace(settings, seed=4), 3)[1].command
    assert np.array_equal(a, b)
    assert not np.array_equal(a, c)


def test_weights_are_a_softmax_of_the_cost():
    settings = MPPISettings(samples=32, horizon=10)
    _, result, mppi = run(settings, 2)
    total = result.total_cost
    assert result.weights.sum() == pytest.approx(1.0)
    assert result.best == int(np.argmin(total))
    k = np.argsort(total)[:2]
    ratio = result.weights[k[1]] / result.weights[k[0]]
    assert ratio == pytest.approx(np.exp(-(total[k[1]] - total[k[0]]) / settings.temperature))
    assert result.command == pytest.approx(np.einsum('k,kc->c', result.weights,
                                                     result.batch.controls[:, 0]))


def test_warm_start_is_shifted_and_survives_configure():
    settings = MPPISettings(samples=32, horizon=10)
    _, result, mppi = run(settings, 2)
    assert np.allclose(mppi.mean[:-1], result.plan[1:])
    assert np.allclose(mppi.mean[-1], result.plan[-1])
    before = mppi.mean.copy()
    mppi.configure(replace(settings, samples=16, temperature=0.1))
    assert np.array_equal(mppi.mean, before)
    assert mppi.sample().shape == (16, 10, 3)
    with pytest.raises(ValueError):
        mppi.configure(replace(settings, horizon=12))


def test_engine_and_settings_must_agree():
    with pytest.raises(ValueError, match='horizon'):
        MPPI(MPPISettings(samples=8, horizon=10), KinematicRollouts(8, 12))
