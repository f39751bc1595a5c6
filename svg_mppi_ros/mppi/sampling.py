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
"""Control-noise samplers: Gaussian, and smooth low-discrepancy Halton splines."""

from __future__ import annotations

from typing import Protocol

import numpy as np

from svg_mppi_ros.geometry import FloatArray

__all__ = ['GaussianSampler', 'HaltonSplineSampler', 'NoiseSampler', 'SAMPLERS', 'halton',
           'make_sampler', 'moment_match', 'normal_ppf', 'scrambled_halton']

# The noise samplers by name; the first is the default.
SAMPLERS = ('halton-spline', 'halton-spline-shifted', 'gaussian')

_PRIMES = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61, 67, 71, 73, 79,
           83, 89, 97, 101, 103, 107, 109, 113, 127, 131, 137, 139, 149, 151, 157, 163)


class NoiseSampler(Protocol):
    """Draws K noise sequences of shape (T, 3), scaled by ``sigma`` per control axis."""

    def sample(self, count: int, rng: np.random.Generator) -> FloatArray: ...


class GaussianSampler:
    """Independent Gaussian noise per step and axis: eps ~ N(0, diag(sigma^2))."""

    def __init__(self, horizon: int, sigma: FloatArray) -> None:
        self.horizon = horizon
        self.sigma = np.asarray(sigma, float)

    def sample(self, count: int, rng: np.random.Generator) -> FloatArray:
        """Return noise of shape (count, T, 3)."""
        return rng.standard_normal((count, self.horizon, 3)) * self.sigma


def halton(count: int, dims: int, skip: int = 20) -> FloatArray:
    """
    Return the first ``count`` points of the ``dims``-dimensional Halton sequence.

    :return: shape (count, dims), in (0, 1).
    """
    if dims > len(_PRIMES):
        raise ValueError(f'at most {len(_PRIMES)} Halton dimensions, asked for {dims}')
    out = np.empty((count, dims))
    index = np.arange(skip + 1, skip + count + 1)
    for d in range(dims):
        base = _PRIMES[d]
        n = index.copy()
        f = np.ones(count)
        value = np.zeros(count)
        while np.any(n > 0):
            f = f / base
            value += f * (n % base)
            n //= base
        out[:, d] = value
    return out


# The index digits per (count, base), computed once: batches keep their size.
_DIGITS: dict[tuple[int, int], FloatArray] = {}


def _digits(count: int, base: int, places: int) -> FloatArray:
    """Base-``base`` digits of 0 .. count-1, least significant first: shape (places, count)."""
    n = np.arange(count)
    out = np.empty((places, count), dtype=np.intp)
    for j in range(places):
        out[j] = n % base
        n //= base
    return out


def scrambled_halton(count: int, dims: int, rng: np.random.Generator) -> FloatArray:
    """
    Return ``count`` points of a randomly scrambled ``dims``-dimensional Halton sequence.

    Random-permutation scrambling (Owen, "A randomized Halton algorithm in R", 2017, as
    ``scipy.stats.qmc.Halton(scramble=True)``): in dimension d of prime base b, digit j of
    the index n goes through its own random permutation of 0 .. b-1 before the radical
    inverse, for every digit down to 2^-52, the zero digits above n's leading one
    included. Each point is uniform on (0, 1)^dims and the set keeps Halton's stratification
    per dimension; unlike one random shift shared by all points, it breaks the linear
    dependence of neighbouring high bases (bases 53 and 59 correlate at +1.0 over the first
    32 unscrambled points).

    :return: shape (count, dims), in [0, 1).
    """
    if dims > len(_PRIMES):
        raise ValueError(f'at most {len(_PRIMES)} Halton dimensions, asked for {dims}')
    out = np.zeros((count, dims))
    for d in range(dims):
        base = _PRIMES[d]
        places = int(np.ceil(52 / np.log2(base)))
        key = (count, base)
        if key not in _DIGITS:
            _DIGITS[key] = _digits(count, base, places)
        digits = _DIGITS[key]
        perms = np.argsort(rng.random((places, base)), axis=1)
        scale = float(base) ** -np.arange(1, places + 1)
        out[:, d] = scale @ np.take_along_axis(perms, digits, axis=1)
    return out


def moment_match(z: FloatArray) -> FloatArray:
    """
    Return the rows of ``z`` (count, dims) with sample mean 0 and sample covariance I.

    Moment matching: centre, then whiten with the Cholesky factor of the sample
    covariance, so the batch explores every noise direction with exactly the intended
    variance and no two dimensions correlate. Needs count > dims (a full-rank
    covariance); with fewer rows, or a singular covariance, the rows are only centred.
    """
    z = z - z.mean(axis=0)
    if len(z) <= z.shape[1]:
        return z
    cov = z.T @ z / (len(z) - 1)
    try:
        factor = np.linalg.cholesky(cov)
    except np.linalg.LinAlgError:
        return z
    return np.linalg.solve(factor, z.T).T


def normal_ppf(p: FloatArray) -> FloatArray:
    """
    Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).

    >>> round(float(normal_ppf(np.array([0.975]))[0]), 4)
    1.96
    """
    p = np.clip(np.asarray(p, float), 1e-12, 1 - 1e-12)
    a = (-3.969683028665376e+01, 2.209460984245205e+02, -2.759285104469687e+02,
         1.383577518672690e+02, -3.066479806614716e+01, 2.506628277459239e+00)
    b = (-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
         6.680131188771972e+01, -1.328068155288572e+01)
    c = (-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
         -2.549732539343734e+00, 4.374664141464968e+00, 2.938163982698783e+00)
    d = (7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
         3.754408661907416e+00)
    low, high = 0.02425, 1 - 0.02425
    out = np.empty_like(p)
    q = np.sqrt(-2 * np.log(p))
    tail = (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) / \
        ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1)
    qh = np.sqrt(-2 * np.log(1 - p))
    tail_high = -(((((c[0] * qh + c[1]) * qh + c[2]) * qh + c[3]) * qh + c[4]) * qh + c[5]) / \
        ((((d[0] * qh + d[1]) * qh + d[2]) * qh + d[3]) * qh + 1)
    m = p - 0.5
    r = m * m
    mid = (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * m / \
        (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1)
    out = np.where(p < low, tail, np.where(p > high, tail_high, mid))
    return out


def _bspline_basis(horizon: int, knots: int) -> FloatArray:
    """Uniform cubic B-spline basis, shape (T, knots): smooth curves through knot values."""
    # Knot values sit at uniformly spaced control points spanning the horizon.
    t = np.linspace(0.0, knots - 3.0, horizon)          # parameter over the knot intervals
    basis = np.zeros((horizon, knots))
    seg = np.minimum(np.floor(t).astype(int), knots - 4)
    u = t - seg
    blend = np.stack([(1 - u) ** 3, 3 * u ** 3 - 6 * u ** 2 + 4,
                      -3 * u ** 3 + 3 * u ** 2 + 3 * u + 1, u ** 3], axis=1) / 6.0
    for j in range(4):
        basis[np.arange(horizon), seg + j] = blend[:, j]
    return basis


class HaltonSplineSampler:
    """
    Smooth low-discrepancy noise, as the reference's ``halton-spline`` mode.

    Each sample is a cubic B-spline through ``knots`` control values per axis. The
    control values come from a scrambled Halton sequence (:func:`scrambled_halton`)
    mapped through the inverse normal CDF and moment-matched (:func:`moment_match`), so
    the batch covers the noise space evenly, no two control values correlate, and each
    sequence is smooth in time. Rows of the basis are scaled to unit norm, so the per-step
    standard deviation is ``sigma``.

    ``scramble=False`` is the unscrambled sequence with one random shift shared by all
    points, not moment-matched, kept to reproduce the figures stored with it: at K = 32
    two of its 18 dimensions correlate at +1.0.
    """

    def __init__(self, horizon: int, sigma: FloatArray, knots: int = 6,
                 scramble: bool = True) -> None:
        if knots < 4:
            raise ValueError(f'a cubic spline needs at least 4 knots, got {knots}')
        self.horizon = horizon
        self.knots = knots
        self.scramble = scramble
        self.sigma = np.asarray(sigma, float)
        basis = _bspline_basis(horizon, knots)
        self.basis = basis / np.linalg.norm(basis, axis=1, keepdims=True)
        self._cache: dict[int, FloatArray] = {}

    def knot_values(self, count: int, rng: np.random.Generator) -> FloatArray:
        """Return the standard-normal control values of ``count`` splines: (count, knots * 3)."""
        dims = 3 * self.knots
        if self.scramble:
            return moment_match(normal_ppf(scrambled_halton(count, dims, rng)))
        if count not in self._cache:
            self._cache[count] = halton(count, dims)
        return normal_ppf((self._cache[count] + rng.random(dims)) % 1.0)

    def sample(self, count: int, rng: np.random.Generator) -> FloatArray:
        """Return noise of shape (count, T, 3)."""
        z = self.knot_values(count, rng).reshape(count, self.knots, 3)
        noise = np.einsum('tk,nka->nta', self.basis, z)
        return noise * self.sigma


def make_sampler(name: str, horizon: int, sigma: FloatArray) -> NoiseSampler:
    """
    Return the sampler called ``name``, one of :data:`SAMPLERS`.

    :raises ValueError: for an unknown name.
    """
    if name == 'gaussian':
        return GaussianSampler(horizon, sigma)
    if name == 'halton-spline':
        return HaltonSplineSampler(horizon, sigma)
    if name == 'halton-spline-shifted':
        return HaltonSplineSampler(horizon, sigma, scramble=False)
    raise ValueError(f'unknown sampler {name!r}; expected one of {", ".join(SAMPLERS)}')
