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
from svg_mppi_ros.monitoring.replanning import ReplanSettings
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.planning import PlannerSettings
from svg_mppi_ros.settings import check_ranges, default_of, GOAL_TOLERANCE_SPEC, \
    NON_MOVABLE_MASS, NON_MOVABLE_MASS_SPEC, setting, spec_of
from svg_mppi_ros.simulation.reality import REALITIES
from svg_mppi_ros.simulation.simulator import SimSettings
from svg_mppi_ros.world import GOAL_TOLERANCE, Movability

__all__ = ['METHODS', 'PAPER_BINARY_MASS', 'PAPER_METHODS', 'preset', 'PRESETS', 'PROTOCOLS',
           'RunResult', 'RunSettings', 'with_tau']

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
    One closed-loop run: the method, its parts' settings, the protocol and the room's beliefs.

    The defaults are the robot's (the nodes' parameters, config/svg_mppi.yaml): mass
    estimation and exploring on. :func:`preset` gives the paper's method, the monitor
    alone, as Table I ran it. ``protocol`` ``paper`` applies the authors' released
    benchmark's rules (tests/setup_1 of tud-amr/SVG-MPPI): BVG-MPPI plans with the fewest
    hops on SVG's graph and its clones see every box's mass, B-RRT-MPPI's clones push
    1 kg boxes, only SVG-MPPI replans, and the force reported is ``force_paper_kN``.
    """

    method: str = setting('svg-mppi', 'The method of Table I: ' + ', '.join(METHODS) + '.')
    replan: bool = setting(True, 'Act on the movability monitor: mark the obstacle, plan '
                           'again.')
    monitor: MonitorSettings = field(default_factory=MonitorSettings)
    timeout_s: float = setting(300.0, 'Simulated time limit.', unit='s', low=0.0, above=True)
    stuck_s: float = setting(90.0, 'End early, failed and labelled stuck, when the distance '
                             'to the goal has not shrunk by 0.1 m for this long.', unit='s',
                             low=0.0, above=True)
    seed: int = setting(0, 'Seed of the run (its MPPI seed is set apart).', low=0)
    mppi: MPPISettings = field(default_factory=MPPISettings)
    sim: SimSettings = field(default_factory=SimSettings)
    non_movable_mass: float = setting(NON_MOVABLE_MASS, spec=NON_MOVABLE_MASS_SPEC)
    goal_tolerance: float = setting(GOAL_TOLERANCE, spec=GOAL_TOLERANCE_SPEC)
    planner: PlannerSettings = field(default_factory=PlannerSettings)
    clones: str = setting('', "Ablation: the clones' movability whatever the method "
                          "(continuous, binary, none); '': the method's own.")
    world_engine: str = setting('', "The simulated world's engine: pybullet, mujoco; '': "
                                "the reality preset's (twin: pybullet, lab and harsh: "
                                'mujoco).', choices=('', 'pybullet', 'mujoco'))
    reality: str = setting('twin', "How far the simulated world is from the controller's "
                           'model: twin (its own model), lab, harsh (simulation.reality).',
                           choices=tuple(REALITIES))
    protocol: str = setting('physical', 'physical: every method replans, the force on the '
                            "robot, never reset; paper: the released benchmark's rules.")
    mass_estimation: bool = setting(True, "Beyond the paper: learn every movable box's mass "
                                    'from the pushes, use the estimates in the clones and '
                                    'the planner, mark a box immovable when it probably '
                                    'is.')
    estimation: EstimationSettings = field(default_factory=EstimationSettings)
    vicon_noise: tuple[float, float] = (0.001, 0.004)     # on the estimator's poses [m, rad]
    replan_hysteresis: float = setting(default_of(ReplanSettings, 'hysteresis'),
                                       spec=spec_of(ReplanSettings, 'hysteresis'))
    belief_noise: float = setting(0.0, 'Wrong beliefs: each movable box believed at its '
                                  'true mass times lognormal(0, S).', low=0.0, high=10.0)
    immovable_fraction: float = setting(0.0, 'Wrong beliefs: this fraction of the boxes '
                                        'believed movable truly weigh 400 kg.', low=0.0,
                                        high=1.0)
    believe_truth: bool = setting(False, 'An oracle: the planner and the clones are told the '
                                  'true masses (the ceiling of a perfect estimator).')
    explore_probability: float = setting(default_of(ReplanSettings, 'explore_probability'),
                                         spec=spec_of(ReplanSettings, 'explore_probability'))

    def __post_init__(self) -> None:
        check_ranges(self)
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


# The named presets: the robot's defaults, and the paper's method (the monitor alone,
# no mass estimation and no exploring) that the Table I commands use.
PRESETS: dict[str, dict[str, object]] = {
    'robot': {},
    'paper': {'mass_estimation': False, 'explore_probability': 0.0},
}


def preset(name: str = 'robot', **changes: object) -> RunSettings:
    """Return the run settings of preset ``name``, with ``changes`` on top."""
    if name not in PRESETS:
        raise ValueError(f'unknown preset {name!r}; expected one of {", ".join(PRESETS)}')
    return RunSettings(**{**PRESETS[name], **changes})


def with_tau(settings: RunSettings, tau_replan: float) -> RunSettings:
    """Return ``settings`` with another replan timer."""
    return replace(settings, monitor=replace(settings.monitor, tau_replan=tau_replan))
