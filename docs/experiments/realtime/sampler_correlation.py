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
"""Knot-value correlation and centred discrepancy of the samplers at K = 32, 18 dimensions.

Run: .venv/bin/python docs/experiments/realtime/sampler_correlation.py (200 draws each).
"""
import numpy as np
from scipy.stats import qmc
from svg_mppi_ros.mppi.sampling import halton, normal_ppf

PR = (2, 3, 5, 7, 11, 13, 17, 19, 23, 29, 31, 37, 41, 43, 47, 53, 59, 61)

def scrambled_halton(n, d, rng):
    out = np.zeros((n, d))
    idx = np.arange(n)
    for k in range(d):
        b = PR[k]
        J = int(np.ceil(52 / np.log2(b)))
        perms = rng.random((J, b)).argsort(axis=1)
        m = idx.copy()
        f = 1.0
        v = np.zeros(n)
        for j in range(J):
            f /= b
            v += f * perms[j][m % b]
            m //= b
        out[:, k] = v
    return out

def stats(z):
    c = np.corrcoef(z.T)
    iu = np.triu_indices(z.shape[1], 1)
    a = np.abs(c[iu])
    return a.mean(), a.max()

def whiten(z):
    z = z - z.mean(0)
    c = np.cov(z.T)
    L = np.linalg.cholesky(c)
    return np.linalg.solve(L, z.T).T

K, D = 32, 18
rng = np.random.default_rng(0)
base = halton(K, D)
meth = {
 'halton+shift (today)': lambda: (base + rng.random(D)) % 1,
 'own scrambled': lambda: scrambled_halton(K, D, rng),
 'scipy halton scr': lambda: qmc.Halton(D, scramble=True, seed=rng).random(K),
 'scipy sobol scr': lambda: qmc.Sobol(D, scramble=True, seed=rng).random(K),
 'random': lambda: rng.random((K, D)),
 'lhs': lambda: qmc.LatinHypercube(D, seed=rng).random(K),
 'lhs strength? optimized': lambda: qmc.LatinHypercube(D, optimization='random-cd', seed=rng).random(K),
}
for name, f in meth.items():
    ms, mx, disc = [], [], []
    for _ in range(200):
        u = f()
        z = normal_ppf(u)
        m, x = stats(z)
        ms.append(m); mx.append(x); disc.append(qmc.discrepancy(u))
    print(f'{name:28s} mean|c| {np.mean(ms):.3f}  max|c| med {np.median(mx):.2f} p95 {np.quantile(mx,.95):.2f} max {np.max(mx):.2f}  CD {np.mean(disc):.4f}')
from scipy.stats import norm
import time
for name, f in [('own scr + whiten', lambda: whiten(normal_ppf(scrambled_halton(K, D, rng)))),
                ('random + whiten', lambda: whiten(rng.standard_normal((K, D))))]:
    ms, mx, disc, ks = [], [], [], []
    for _ in range(200):
        z = f()
        m, x = stats(z); ms.append(m); mx.append(x)
        disc.append(qmc.discrepancy(np.clip(norm.cdf(z), 0, 1)))
    print(f'{name:28s} mean|c| {np.mean(ms):.3f}  max|c| {np.max(mx):.2e}  CD {np.mean(disc):.4f}')
t = time.perf_counter()
for _ in range(100): scrambled_halton(32, 18, rng)
print('scr K32 ms', (time.perf_counter()-t)*10)
t = time.perf_counter()
for _ in range(100): scrambled_halton(256, 18, rng)
print('scr K256 ms', (time.perf_counter()-t)*10)
t = time.perf_counter()
for _ in range(20): qmc.LatinHypercube(D, optimization='random-cd', seed=rng).random(K)
print('lhs-cd K32 ms', (time.perf_counter()-t)*50)
