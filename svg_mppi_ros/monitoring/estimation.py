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
Beyond the paper: every movable box's mass, learnt online from the pushes it gets.

The paper changes a belief once, one way: after tau_replan of failed pushing the monitor
marks the box immovable (Sec. III-C), and names online movability estimation as future
work (Sec. V). Here each movable box holds a discrete posterior over its mass on a log
grid (:class:`MassBelief`). Every control cycle in which a box is touched or moves, the
estimator replays the last cycle in pybullet clones, one per candidate mass, from the
observed poses and velocities with the command the robot executed, and weighs each
candidate by how well its prediction matches what the Vicon saw next
(:class:`MassEstimator`). Friction is the world file's and is not estimated: only the
product mu m matters to a box pushed along the floor, so a wrong friction shows up as a
wrong mass.

Only pushes the robot could tell apart inform the posterior: below the mass at which the
robot's 150 N motor saturates, every candidate predicts the same motion, so the
posterior keeps the prior's shape there; a box that does not move under a saturated
push rules out every mass the robot could have moved.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.settings import check_ranges, setting
from svg_mppi_ros.world import MASS_THRESHOLD

__all__ = ['EstimationSettings', 'MassBelief', 'MassEstimate']


@dataclass(frozen=True, slots=True)
class EstimationSettings:
    """
    The mass estimator's numbers.

    The grid and prior of each box's posterior, the noise a replayed cycle is judged
    with, which boxes a cycle replays, and when a box is called immovable
    (docs/experiments/estimation.md measures the noise and the stall test).
    """

    mass_min: float = setting(1.0, 'Lightest candidate mass.', unit='kg', low=0.0, above=True)
    mass_max: float = setting(1000.0, 'Heaviest candidate mass.', unit='kg', low=0.0,
                              above=True)
    points: int = setting(24, "Candidates on the log grid between them (the prior's centre "
                          "is added, so the estimate before a push is the world file's).",
                          low=2, high=1000)
    prior_sigma: float = setting(0.5, "Spread of the world file's mass: standard deviation "
                                 'of log mass (0.5: right to a factor 1.65).', low=0.0,
                                 above=True, high=10.0)
    prior_outlier: float = setting(0.1, 'Chance that the world file is wrong about a box '
                                   'altogether (a log-uniform share of the prior; without '
                                   'it a box that will not move is believed just heavier '
                                   'than the robot can push).', low=0.0, high=1.0)
    position_noise: float = setting(0.005, "One cycle's predicted against measured "
                                    'position, standard deviation (Vicon noise and model '
                                    'error: raise it on a robot whose boxes end outside '
                                    'their intervals).', unit='m', low=0.0, above=True,
                                    high=1.0)
    yaw_noise: float = setting(0.02, 'The same for yaw.', unit='rad', low=0.0, above=True,
                               high=3.0)
    contact_distance: float = setting(0.05, 'A box this close to the robot footprint at '
                                      'the start of a cycle is replayed (so is one that '
                                      'moved by motion_threshold).', unit='m', low=0.0,
                                      above=True)
    motion_threshold: float = setting(0.005, 'Displacement over one cycle that counts as '
                                      'moving.', unit='m', low=0.0, above=True)
    neighbour_distance: float = setting(0.6, 'Obstacles this close to the box or the robot '
                                        'are in the replay too (a box pushed into a wall).',
                                        unit='m', low=0.0, above=True)
    immovable_probability: float = setting(0.95, 'A box whose probability of weighing at '
                                           'least mass_threshold passes this is called '
                                           'immovable, once it is stalled too.', low=0.0,
                                           above=True, high=1.0)
    stall_time: float = setting(2.0, 'Only a stalled box is called immovable (one the robot '
                                'moves is movable, whatever it weighs): the cycles replayed '
                                'in the last this many seconds favour the heaviest '
                                'candidate over the heaviest below mass_threshold by '
                                'stall_evidence.', unit='s', low=0.0, above=True, high=60.0)
    stall_evidence: float = setting(3.0, 'See stall_time: their log likelihood ratio (3: 20 '
                                    'to 1).', low=0.0, above=True, high=100.0)
    interval: float = setting(0.9, 'Probability mass of the reported interval (0.9: 5 % to '
                              '95 %).', low=0.0, above=True, high=1.0)
    max_dt: float = setting(0.25, 'A gap between observations longer than this is not '
                            'replayed.', unit='s', low=0.0, above=True)

    def __post_init__(self) -> None:
        check_ranges(self)
        if self.mass_max <= self.mass_min:
            raise ValueError(f'EstimationSettings.mass_max ({self.mass_max}) must exceed '
                             f'mass_min ({self.mass_min})')
        for name in ('immovable_probability', 'interval'):
            if getattr(self, name) >= 1.0:
                raise ValueError(f'EstimationSettings.{name} must be a probability in '
                                 f'(0, 1), got {getattr(self, name)!r}')


@dataclass(frozen=True, slots=True)
class MassEstimate:
    """
    What a belief says, as the nodes pass it on (``svg_mppi/mass_beliefs``).

    :param mass: the MAP mass [kg]; ``low`` and ``high`` the 90 % interval.
    :param p_immovable: probability of weighing at least the threshold.
    :param pushed_s: time the robot has been in contact with it [s].
    :param updates: cycles replayed (0: the world file's belief, untouched).
    """

    name: str
    mass: float
    low: float
    high: float
    p_immovable: float
    pushed_s: float = 0.0
    updates: int = 0


class MassBelief:
    """
    A posterior over one box's mass on a log grid, each candidate the centre of a cell.

    Cells split log mass halfway between candidates; within a cell the density is
    uniform in log mass, which is how quantiles, intervals and the probability of
    exceeding a threshold are read. The prior is a log-normal about the world file's
    mass mixed with a log-uniform (``prior_outlier``) over the grid.
    """

    def __init__(self, name: str, prior_mass: float,
                 settings: EstimationSettings = EstimationSettings(),
                 mass_threshold: float = MASS_THRESHOLD) -> None:
        if not (math.isfinite(prior_mass) and prior_mass > 0):
            raise ValueError(f'{name}: the prior mass must be a positive number, '
                             f'got {prior_mass!r}')
        s = settings
        self.name = name
        self.prior_mass = float(prior_mass)
        self.settings = s
        self.mass_threshold = float(mass_threshold)
        lo, hi = min(s.mass_min, prior_mass), max(s.mass_max, prior_mass)
        logs = np.log(np.geomspace(lo, hi, s.points))
        centre = math.log(prior_mass)
        if np.min(np.abs(logs - centre)) > 1e-9:
            logs = np.sort(np.append(logs, centre))
        self.log_masses = logs
        self.edges = np.concatenate([[logs[0]], 0.5 * (logs[1:] + logs[:-1]), [logs[-1]]])
        self.widths = np.diff(self.edges)
        span = self.edges[-1] - self.edges[0]
        normal = np.exp(-0.5 * ((logs - centre) / s.prior_sigma) ** 2) / (
            s.prior_sigma * math.sqrt(2 * math.pi))
        density = (1.0 - s.prior_outlier) * normal + s.prior_outlier / span
        weights = density * self.widths
        self.log_weights = np.log(weights / weights.sum())
        self.updates = 0            # cycles replayed
        self.contact_s = 0.0        # time in contact with the robot [s]
        self.first_contact: float | None = None
        # (t, log likelihood ratio heaviest : threshold) of the cycles replayed lately,
        # against the heaviest candidate below the threshold (-1: none, no stall test)
        self._stall: deque[tuple[float, float]] = deque()
        below = int(np.searchsorted(logs, math.log(self.mass_threshold))) - 1
        self.threshold_index = below if below < len(logs) - 1 else -1

    @property
    def masses(self) -> FloatArray:
        """Return the candidate masses [kg], increasing."""
        return np.exp(self.log_masses)

    @property
    def probabilities(self) -> FloatArray:
        """Return the posterior probability of each candidate."""
        return np.exp(self.log_weights)

    def update(self, log_likelihood: FloatArray) -> None:
        """Multiply in one observation's likelihood (given as logs, one per candidate)."""
        ll = np.asarray(log_likelihood, float)
        if ll.shape != self.log_weights.shape or not np.all(np.isfinite(ll)):
            raise ValueError(f'{self.name}: a log-likelihood needs {len(self.log_weights)} '
                             f'finite values, got shape {ll.shape}')
        w = self.log_weights + ll
        self.log_weights = w - _logsumexp(w)
        self.updates += 1

    def weigh_stall(self, t: float, ratio: float) -> None:
        """
        Add one replayed cycle's evidence that the box stands up to the robot.

        :param t: time of the cycle [s].
        :param ratio: its log likelihood of the heaviest candidate minus that of the
            heaviest candidate below the threshold.
        """
        stall = self._stall
        stall.append((t, ratio))
        while stall and stall[0][0] <= t - self.settings.stall_time:
            stall.popleft()

    def stall_evidence(self) -> float:
        """Return the log likelihood ratio heaviest : threshold over the stall window."""
        return float(sum(r for _, r in self._stall))

    def stalled(self) -> bool:
        """Tell whether the last ``stall_time`` of replays favour immovable enough."""
        return self.stall_evidence() >= self.settings.stall_evidence

    def most_probable(self) -> float:
        """Return the MAP mass [kg] (the highest density in log mass)."""
        return float(np.exp(self.log_masses[np.argmax(self.log_weights - np.log(self.widths))]))

    def mean(self) -> float:
        """Return the posterior mean of the mass [kg]."""
        return float(np.sum(self.probabilities * self.masses))

    def quantile(self, q: float) -> float:
        """Return the mass below which the posterior holds ``q`` [kg]."""
        p = self.probabilities
        cdf = np.concatenate([[0.0], np.cumsum(p)])
        q = min(max(q, 0.0), 1.0) * cdf[-1]
        k = int(np.clip(np.searchsorted(cdf, q, side='right') - 1, 0, len(p) - 1))
        frac = 0.0 if p[k] <= 0.0 else (q - cdf[k]) / p[k]
        return float(np.exp(self.edges[k] + min(max(frac, 0.0), 1.0) * self.widths[k]))

    def median(self) -> float:
        """Return the posterior median [kg]."""
        return self.quantile(0.5)

    def interval(self, level: float | None = None) -> tuple[float, float]:
        """Return the central interval holding ``level`` (default the settings') [kg]."""
        level = self.settings.interval if level is None else level
        return self.quantile(0.5 - level / 2), self.quantile(0.5 + level / 2)

    def p_above(self, mass: float) -> float:
        """Return the probability that the box weighs at least ``mass`` kg."""
        cut = math.log(mass)
        inside = np.clip((self.edges[1:] - cut) / self.widths, 0.0, 1.0)
        return float(np.sum(self.probabilities * inside))

    def summary(self) -> MassEstimate:
        """Return the MAP, interval and probability of immovability as one record."""
        low, high = self.interval()
        return MassEstimate(self.name, self.most_probable(), low, high,
                            self.p_above(self.mass_threshold), self.contact_s,
                            self.updates)

    def describe(self) -> str:
        """Say it in one line: ``box_3: 400 kg likely (p = 0.97 ...) after 2.4 s of pushing``."""
        p = self.p_above(self.mass_threshold)
        lo, hi = self.interval()
        return (f'{self.name}: {self.median():.0f} kg likely (p = {p:.2f} of at least '
                f'{self.mass_threshold:g} kg; 90 % in {lo:.0f}-{hi:.0f} kg) after '
                f'{self.contact_s:.1f} s of pushing')


def _logsumexp(x: FloatArray) -> float:
    top = float(np.max(x))
    return top + math.log(float(np.sum(np.exp(x - top))))
