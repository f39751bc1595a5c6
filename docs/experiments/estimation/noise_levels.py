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
How noisy one replayed cycle is, and which likelihood noise keeps the posteriors honest.

Pushes a 0.6 m box with jittered commands in the simulator (the Dingo's model, the box
on a floor with mu = 0.5) and feeds the estimator the poses with a Vicon's noise (1 mm,
4 mrad). Prints (1) the RMS residual of the replay at the true mass, per position axis
and in yaw, and (2) for several likelihood noise levels, per true mass and seed: whether
the true mass ends in the 90 % interval, and whether (and how soon after the first
touch) the box was called immovable. The numbers are in docs/experiments/estimation.md.

    .venv/bin/python docs/experiments/estimation/noise_levels.py
"""

from pathlib import Path
import sys

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[3] / 'test'))
from test_estimation import push, push_world, VICON  # noqa: E402

from svg_mppi_ros.monitoring.estimation import EstimationSettings  # noqa: E402


def residuals(true_masses=(5.0, 12.0, 20.0, 28.0, 400.0)):
    """RMS of the true mass's residual per position axis and in yaw, over every cycle."""
    pos, yaw = [], []
    for true in true_masses:
        for which, settings in (('pos', EstimationSettings(position_noise=1.0, yaw_noise=1e9)),
                                ('yaw', EstimationSettings(position_noise=1e9, yaw_noise=1.0))):
            world = push_world(true, true)
            captured = []
            from svg_mppi_ros.monitoring import estimation
            original = estimation.MassBelief.update

            def update(self, ll, captured=captured, true=true, original=original):
                k = int(np.argmin(abs(self.masses - true)))
                captured.append(-2.0 * ll[k])
                original(self, ll)
            estimation.MassBelief.update = update
            try:
                push(world, settings, cycles=80, seed=1)
            finally:
                estimation.MassBelief.update = original
            (pos if which == 'pos' else yaw).extend(
                np.asarray(captured) / (4.0 if which == 'pos' else 2.0))
    return float(np.sqrt(np.mean(pos))), float(np.sqrt(np.mean(yaw)))


def sweep():
    for sp, sy in [(0.003, 0.007), (0.003, 0.02), (0.005, 0.02), (0.005, 0.05),
                   (0.008, 0.05)]:
        out = []
        for true in (10.0, 15.0, 5.0, 400.0, 25.0):
            for seed in (0, 1):
                belief, times = push(push_world(true, 10.0),
                                     EstimationSettings(position_noise=sp, yaw_noise=sy),
                                     seed=seed)
                lo, hi = belief.interval()
                first = next((t for t, p in times if p >= 0.95), None)
                called = '' if first is None else f' immovable@{first - belief.first_contact:.1f}s'
                out.append(f'{true:g}:{"in" if lo <= true <= hi else "OUT"}'
                           f'[{lo:.0f}-{hi:.0f}]{called}')
        print(f'position_noise {sp} yaw_noise {sy}: ' + ' '.join(out))


if __name__ == '__main__':
    p, y = residuals()
    print(f'Vicon noise {VICON[0] * 1e3:g} mm, {VICON[2] * 1e3:g} mrad: residual at the true '
          f'mass {p * 1e3:.1f} mm RMS per axis, {y * 1e3:.1f} mrad in yaw')
    sweep()
