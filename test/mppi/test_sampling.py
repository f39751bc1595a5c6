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
"""Noise samplers: Halton points, inverse normal CDF, smooth splines inside limits."""

import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.optimizer import MPPI, MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts
from svg_mppi_ros.mppi.sampling import (GaussianSampler, halton, HaltonSplineSampler,
                                        make_sampler, normal_ppf)


def test_halton_first_points_by_hand():
    # Base 2: 1/2, 1/4, 3/4; base 3: 1/3, 2/3, 1/9.
    points = halton(3, 2, skip=0)
    assert points[:, 0] == pytest.approx([0.5, 0.25, 0.75])
    assert points[:, 1] == pytest.approx([1 / 3, 2 / 3, 1 / 9])


def test_halton_covers_evenly():
    points = halton(512, 6)
    assert np.all((points > 0) & (points < 1))
    # Low discrepancy: every decile of every axis holds 10 % of the points, +-1.5 %.
    for d in range(6):
        counts = np.histogram(points[:, d], bins=10, range=(0, 1))[0] / 512
        assert np.all(np.abs(counts - 0.1) < 0.015)


def test_normal_ppf_matches_known_quantiles():
    p = np.array([0.001, 0.025, 0.5, 0.8413447460685429, 0.999])
    expected = [-3.090232306167813, -1.959963984540054, 0.0, 1.0, 3.090232306167813]
    assert normal_ppf(p) == pytest.approx(expected, abs=1e-8)


def test_spline_noise_is_smooth_and_scaled():
    sigma = np.array([0.2, 0.2, 0.3])
    rng = np.random.default_rng(1)
    spline = HaltonSplineSampler(25, sigma).sample(256, rng)
    white = GaussianSampler(25, sigma).sample(256, rng)
    assert spline.shape == (256, 25, 3)
    assert spline.std(axis=0).mean(axis=0) == pytest.approx(sigma, rel=0.15)
    rough = np.abs(np.diff(white, axis=1)).mean()
    smooth = np.abs(np.diff(spline, axis=1)).mean()
    assert smooth < rough / 5


@pytest.mark.parametrize('name', ['gaussian', 'halton-spline'])
def test_sampled_controls_stay_inside_limits(name):
    settings = MPPISettings(samples=64, horizon=10, sampler=name, noise_sigma=(1.0, 1.0, 1.0))
    mppi = MPPI(settings, KinematicRollouts(64, 10))
    mppi.mean[:] = [0.35, -0.15, 0.3]
    controls = mppi.sample()
    assert np.all(controls >= np.array(settings.u_min) - 1e-12)
    assert np.all(controls <= np.array(settings.u_max) + 1e-12)
    assert controls[0].tolist() == [[0.0, 0.0, 0.0]] * 10       # the null action
    assert np.allclose(controls[1], mppi.mean)                  # the warm start itself
    state = RobotState.at(0.0, 0.0)
    result = mppi.step(state, np.array([[0.0, 0.0], [1.0, 0.0]]))
    assert np.all(result.command <= np.array(settings.u_max) + 1e-12)


def test_unknown_sampler():
    with pytest.raises(ValueError, match='unknown sampler'):
        make_sampler('sobol', 5, [0.1, 0.1, 0.1])
