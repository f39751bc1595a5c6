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
"""Noise samplers: Halton points, scrambling, inverse normal CDF, smooth splines in limits."""

import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.optimizer import MPPI, MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts
from svg_mppi_ros.mppi.sampling import (GaussianSampler, halton, HaltonSplineSampler,
                                        make_sampler, moment_match, normal_ppf,
                                        SAMPLERS, scrambled_halton)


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


@pytest.mark.parametrize('name', SAMPLERS)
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


def max_correlation(z):
    corr = np.corrcoef(z.T)
    return np.max(np.abs(corr[np.triu_indices(len(corr), 1)]))


@pytest.mark.parametrize('base_index, count', [(0, 32), (1, 27), (2, 25), (6, 17)])
def test_scrambled_halton_keeps_one_point_per_stratum(base_index, count):
    # count = base^m points of a dimension of base b: one point in each of the b^m
    # intervals [i / b^m, (i + 1) / b^m), whatever the permutations (they map the m
    # leading digits of 0 .. b^m - 1 onto themselves), and a different set per draw.
    rng = np.random.default_rng(3)
    first = scrambled_halton(count, 7, rng)[:, base_index]
    again = scrambled_halton(count, 7, rng)[:, base_index]
    for points in (first, again):
        cells = np.floor(points * count).astype(int)
        assert sorted(cells) == list(range(count))
    assert not np.allclose(np.sort(first), np.sort(again))


def test_scrambled_halton_is_as_even_as_scipys():
    qmc = pytest.importorskip('scipy.stats.qmc')
    rng = np.random.default_rng(0)
    draws = 60
    ours = np.mean([qmc.discrepancy(scrambled_halton(32, 18, rng)) for _ in range(draws)])
    scipys = np.mean([qmc.discrepancy(qmc.Halton(18, scramble=True, seed=rng).random(32))
                      for _ in range(draws)])
    shifted = np.mean([qmc.discrepancy((halton(32, 18) + rng.random(18)) % 1.0)
                       for _ in range(draws)])
    # Measured: ours 1.30, scipy's 1.30, the shifted sequence 2.78 (centred discrepancy).
    assert ours == pytest.approx(scipys, rel=0.05)
    assert shifted > 1.8 * ours


def test_moment_match_by_hand():
    z = np.array([[1.0, 2.0], [3.0, 2.0], [2.0, 5.0], [6.0, 3.0]])
    out = moment_match(z)
    assert out.mean(axis=0) == pytest.approx([0.0, 0.0], abs=1e-12)
    assert np.cov(out.T) == pytest.approx(np.eye(2), abs=1e-12)
    # The first column is only centred and scaled: its order survives.
    assert np.argsort(out[:, 0]).tolist() == [0, 2, 1, 3]
    few = moment_match(z[:2])                       # 2 rows, 2 dimensions: centred only
    assert few.tolist() == [[-1.0, 0.0], [1.0, 0.0]]


@pytest.mark.parametrize('count', [30, 32, 64])
def test_no_two_knot_values_correlate_above_one_half(count):
    # The 18 control values (6 knots x 3 axes) of the controller's batch. The sampler
    # before the scrambling correlated dimensions 15 and 16 (bases 53, 59) at +1.0.
    rng = np.random.default_rng(5)
    sampler = HaltonSplineSampler(25, np.array([0.25, 0.25, 0.35]))
    worst = max(max_correlation(sampler.knot_values(count, rng)) for _ in range(50))
    assert worst < 0.5
    shifted = HaltonSplineSampler(25, np.array([0.25, 0.25, 0.35]), scramble=False)
    assert max_correlation(shifted.knot_values(32, rng)) > 0.99


def test_spline_noise_axes_do_not_correlate_at_any_step():
    rng = np.random.default_rng(2)
    noise = HaltonSplineSampler(25, np.array([0.25, 0.25, 0.35])).sample(30, rng)
    for t in range(25):
        assert max_correlation(noise[:, t, :]) < 1e-9


def test_the_null_action_and_the_warm_start_are_not_drawn():
    # The sampled rows alone make the balanced batch: with the null action on, 2 fewer.
    settings = MPPISettings(samples=32, horizon=25, u_min=(-9.0, -9.0, -9.0),
                            u_max=(9.0, 9.0, 9.0))          # limits far: nothing is clipped
    mppi = MPPI(settings, KinematicRollouts(32, 25))
    mppi.mean[:] = [0.1, 0.0, 0.0]
    controls = mppi.sample()
    assert controls[0].tolist() == [[0.0, 0.0, 0.0]] * 25
    sampled = (controls[2:] - mppi.mean) / np.asarray(settings.noise_sigma)
    assert np.abs(sampled.mean(axis=0)).max() < 1e-9      # centred per step and axis
    assert max_correlation(sampled[:, 0, :]) < 1e-9       # and the axes uncorrelated
