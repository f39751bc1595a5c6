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
"""What a closed-loop run is asked (RunSettings, the methods of Table I) and what it gives."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import math

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.monitoring.estimation import EstimationSettings
from svg_mppi_ros.monitoring.monitor import MonitorEvent, MonitorSettings
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.planning import FALLBACK_MARGIN, PlannerSettings
from svg_mppi_ros.simulation.simulator import SimSettings
from svg_mppi_ros.world import GOAL_TOLERANCE, Movability

__all__ = ['METHODS', 'PAPER_BINARY_MASS', 'PAPER_METHODS', 'PROTOCOLS', 'RunResult',
           'RunSettings', 'with_tau']

PROTOCOLS = ('physical', 'paper')

# --protocol paper: each method's planner and clone movability as the authors ran them.
PAPER_METHODS = {
    'svg-mppi': ('svg', Movability.CONTINUOUS),
    'nvg-mppi': ('nvg', Movability.NONE),
    'bvg-mppi': ('svg-hops', Movability.CONTINUOUS),
    'rrt-mppi': ('rrt', Movability.BINARY),
}
PAPER_BINARY_MASS = 1.0     # B-RRT-MPPI's clones: every movable box at 1 kg (setup_1)

# Each method of the paper's Table I: its planner and the movability its clones see.
METHODS = {
    'svg-mppi': ('svg', Movability.CONTINUOUS),
    'nvg-mppi': ('nvg', Movability.NONE),
    'bvg-mppi': ('bvg', Movability.BINARY),
    'rrt-mppi': ('rrt', Movability.BINARY),
}


@dataclass(frozen=True, slots=True)
class RunSettings:
    """
    One closed-loop run.

    :param replan: act on the movability monitor (mark the obstacle, plan again).
    :param timeout_s: simulated time limit [s].
    :param stuck_s: end early when the distance to the goal has not shrunk by 0.1 m for
        this long [s] (the run counts as failed, labelled ``stuck``).
    :param non_movable_mass: believed mass given to an obstacle the monitor names [kg].
    :param planner: the global planner's numbers (r, threshold, and the fallback margin
        tried where r finds no path, ``FALLBACK_MARGIN`` (0.26 m) by default).
    :param clones: how the controller's clones see masses, a :class:`Movability` value,
        for ablations (a method's planner with another method's controller); ``''``: the
        method's own.
    :param protocol: ``physical`` (the default): every method replans, and the force is
        the contact force on the robot, never reset. ``paper``: the released benchmark's
        rules (tests/setup_1 of tud-amr/SVG-MPPI): BVG-MPPI plans with the fewest hops on
        SVG's graph (:class:`svg_mppi_ros.planning.FewestHops`) and its clones see every
        box's mass; B-RRT-MPPI's clones see movable boxes at 1 kg; only SVG-MPPI
        replans; the force is ``force_paper_kN``. Both forces are recorded either way.
    :param mass_estimation: beyond the paper: learn every movable box's mass from the
        pushes (:class:`svg_mppi_ros.monitoring.estimator.MassEstimator`); the clones and the
        planner use the estimates, a box probably at or above the threshold is marked
        immovable at once, and the planner replans when the estimates change the route's
        push cost by ``replan_hysteresis`` of its cost. The monitor stays as it is.
    :param estimation: the estimator's numbers (its ``mass_threshold`` is the planner's).
    :param vicon_noise: standard deviation of the position [m] and yaw [rad] noise on the
        poses the estimator sees (the simulator's poses are exact; a Vicon's are not).
    :param replan_hysteresis: see ``mass_estimation``: the share of the route's cost
        (length plus Eq. 2 over the route) the push cost must change by.
    :param belief_noise: the rooms' beliefs wrong: each movable box believed at its true
        mass times lognormal(0, S) (:func:`svg_mppi_ros.simulation.scenario.with_wrong_beliefs`).
    :param immovable_fraction: and this fraction of the boxes believed movable truly
        weigh 400 kg.
    :param explore_probability: beyond the paper, with ``mass_estimation``: when no path
        is found (at the start, or after a mark), offer the planner the boxes the world
        file believes immovable whose posterior probability of weighing less than the
        threshold is at least this, priced just under the threshold, and plan again (0:
        off). A box offered so that the estimator then finds stalling is marked like any
        other.
    :param believe_truth: after the beliefs are made wrong, tell the planner and the
        clones the true masses: the ceiling a perfect estimator could reach (an oracle for
        benchmarks; the monitor still runs, for boxes that jam).
    """

    method: str = 'svg-mppi'
    replan: bool = True
    monitor: MonitorSettings = field(default_factory=MonitorSettings)
    timeout_s: float = 300.0
    stuck_s: float = 90.0
    seed: int = 0
    mppi: MPPISettings = field(default_factory=MPPISettings)
    sim: SimSettings = field(default_factory=SimSettings)
    non_movable_mass: float = 1000.0
    goal_tolerance: float = GOAL_TOLERANCE
    planner: PlannerSettings = field(
        default_factory=lambda: PlannerSettings(fallback_margin=FALLBACK_MARGIN))
    clones: str = ''
    protocol: str = 'physical'
    mass_estimation: bool = False
    estimation: EstimationSettings = field(default_factory=EstimationSettings)
    vicon_noise: tuple[float, float] = (0.001, 0.004)
    replan_hysteresis: float = 0.25
    belief_noise: float = 0.0
    immovable_fraction: float = 0.0
    believe_truth: bool = False
    explore_probability: float = 0.0

    def __post_init__(self) -> None:
        if not (0.0 <= self.explore_probability <= 1.0):
            raise ValueError('RunSettings.explore_probability must be in [0, 1], got '
                             f'{self.explore_probability!r}')
        if not (math.isfinite(self.replan_hysteresis) and self.replan_hysteresis >= 0):
            raise ValueError('RunSettings.replan_hysteresis must be a number >= 0, got '
                             f'{self.replan_hysteresis!r}')
        if not (math.isfinite(self.belief_noise) and self.belief_noise >= 0):
            raise ValueError(f'RunSettings.belief_noise must be a number >= 0, got '
                             f'{self.belief_noise!r}')
        if not (0.0 <= self.immovable_fraction <= 1.0):
            raise ValueError('RunSettings.immovable_fraction must be in [0, 1], got '
                             f'{self.immovable_fraction!r}')
        if self.protocol not in PROTOCOLS:
            raise ValueError(f'unknown protocol {self.protocol!r}; expected one of '
                             f'{", ".join(PROTOCOLS)}')
        if self.method not in METHODS:
            raise ValueError(f'unknown method {self.method!r}; expected one of '
                             f'{", ".join(METHODS)}')
        policies = [p.value for p in Movability]
        if self.clones and self.clones not in policies:
            raise ValueError(f'unknown clone policy {self.clones!r}; expected one of '
                             f'{", ".join(policies)} (or empty: the method\'s own)')


@dataclass(frozen=True, slots=True, kw_only=True)
class RunResult:
    """
    What a run did (JSON-friendly via :meth:`summary`).

    :param trajectory: robot poses (N, 3), one per control step, start included.
    :param obstacles_start: obstacle poses at the start (M, 3); ``obstacles_end`` at the end.
    :param obstacle_trajectory: obstacle poses at every step (N, M, 3), for animations.
    :param forces: contact force magnitude on the robot after each control step [N],
        shape (N - 1,); their sum / 1000 is ``cumulative_force_kN``.
    :param paths: every path planned (the first, then one per replan).
    :param force_all_kN: the sum over steps of |Fx| + |Fy| of the net contact force of
        every body (:attr:`svg_mppi_ros.simulation.simulator.SimState.all_bodies_force`),
        never reset.
    :param force_paper_kN: the same, reset to zero at every replan, as the released
        benchmark counts it (what ``--protocol paper`` reports).
    :param box_displacement_m: how far the movable boxes moved, summed (start to end).
    :param recognised_s: every box believed movable that truly weighs at least the
        threshold and that the robot touched: seconds from the first touch to its mark
        (by the estimator or the monitor), ``None`` if it was never marked.
    :param beliefs: every box the estimator replayed: its true mass, MAP, 90 % interval,
        probability of reaching the threshold at the end, and time in contact with the
        robot [kg, kg, kg, kg, 1, s].
    :param belief_history: (t, box, MAP, low, high) whenever a belief changed.
    :param update_ms_p95: 95th percentile of the controller's update time [ms];
        ``estimation_ms_p95`` of the estimator's, over the cycles it replayed anything.
    """

    world: str
    method: str
    path_found: bool
    planner_time_s: float
    reached: bool
    exec_time_s: float
    cumulative_force_kN: float
    replans: int
    pushes: dict[str, float]
    reason: str
    trajectory: FloatArray
    obstacles_start: FloatArray
    obstacles_end: FloatArray
    paths: tuple[FloatArray, ...] = ()
    events: tuple[MonitorEvent, ...] = ()
    obstacle_trajectory: FloatArray | None = None
    forces: FloatArray | None = None
    force_all_kN: float = 0.0
    force_paper_kN: float = 0.0
    box_displacement_m: float = 0.0
    recognised_s: dict[str, float | None] = field(default_factory=dict)
    beliefs: dict[str, list[float]] = field(default_factory=dict)
    belief_history: tuple[tuple[float, str, float, float, float], ...] = ()
    update_ms_p95: float = math.nan
    estimation_ms_p95: float = math.nan

    def summary(self) -> dict[str, object]:
        """Return the result without its arrays (for JSON)."""
        return {'world': self.world, 'method': self.method, 'path_found': self.path_found,
                'planner_time_s': self.planner_time_s, 'reached': self.reached,
                'exec_time_s': self.exec_time_s,
                'cumulative_force_kN': self.cumulative_force_kN, 'replans': self.replans,
                'force_all_kN': self.force_all_kN, 'force_paper_kN': self.force_paper_kN,
                'box_displacement_m': self.box_displacement_m,
                'recognised_s': self.recognised_s, 'beliefs': self.beliefs,
                'update_ms_p95': self.update_ms_p95,
                'estimation_ms_p95': self.estimation_ms_p95,
                'pushes': self.pushes, 'reason': self.reason,
                'events': [{'t': e.t, 'condition': e.condition, 'held_s': e.held_s,
                            'obstacle': e.obstacle} for e in self.events]}


def with_tau(settings: RunSettings, tau_replan: float) -> RunSettings:
    """Return ``settings`` with another replan timer."""
    return replace(settings, monitor=replace(settings.monitor, tau_replan=tau_replan))
