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
"""Model Predictive Path Integral control with the paper's cost (Sec. II-C, III-B)."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import Sequence

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import MARGIN_ALL, PhysicsBudget, RobotState, RolloutBatch
from svg_mppi_ros.mppi.critics import (ContactForceCritic, ControlCritic, Critic, CriticData,
                                       CRITICS, PathClearanceCritic, ProgressCritic,
                                       RotationCritic, WaypointDistanceCritic)
from svg_mppi_ros.mppi.critics.base import default_of, key_of
from svg_mppi_ros.mppi.rollout import RolloutEngine, SceneBody
from svg_mppi_ros.mppi.sampling import make_sampler, SAMPLERS
from svg_mppi_ros.physics.planar import SOLVER_ITERATIONS
from svg_mppi_ros.settings import check_ranges, setting

__all__ = ['CLEARANCE_MEASURES', 'CostWeights', 'MPPI', 'MPPIResult', 'MPPISettings']

CLEARANCE_MEASURES = ('footprint', 'circle')


def _weight(critic: type, option: str = 'weight') -> float:
    return field(default=float(default_of(critic, option)))


@dataclass(frozen=True, slots=True)
class CostWeights:
    """
    Weights of the cost terms (Eq. 4-8 and the path clearance), and their options.

    One field per critic, ``<name>``, then one per option, ``<name>_<option>``; each
    default is the critic's own (its class is the one source). Chosen so that, at the
    batch scale, following the path outweighs facing the waypoint and a full-batch push
    costs about as much as one waypoint of lag: the robot detours around a box when the
    detour is short and pushes the lightest one when it must. ``contact_force_eps`` is
    Eq. 8's epsilon [N over the horizon], not a weight (see :class:`ContactForceCritic`).
    """

    control: float = _weight(ControlCritic)
    waypoint_distance: float = _weight(WaypointDistanceCritic)
    progress: float = _weight(ProgressCritic)
    rotation: float = _weight(RotationCritic)
    contact_force: float = _weight(ContactForceCritic)
    path_clearance: float = _weight(PathClearanceCritic)
    contact_force_eps: float = _weight(ContactForceCritic, 'eps')

    @classmethod
    def parameter(cls, field_name: str) -> str:
        """
        Return the one name of a weight outside Python: node parameter and ``--weights``.

        ``<critic>.weight`` for a weight, ``<critic>.<option>`` for an option such as
        Eq. 8's epsilon (ROS parameters group by the dot: ``contact_force: {weight: 1.0,
        eps: 1.0e-06}``).

        >>> CostWeights.parameter('path_clearance'), CostWeights.parameter('contact_force_eps')
        ('path_clearance.weight', 'contact_force.eps')
        """
        return check_weights(cls)[field_name]

    @classmethod
    def parameters(cls) -> dict[str, str]:
        """Return every parameter name with its field, in the fields' order."""
        return {name: f for f, name in check_weights(cls).items()}


def check_weights(weights_type: type) -> dict[str, str]:
    """
    Map each field of ``weights_type`` to its parameter name, checked against CRITICS.

    A critic registered (critics.base.register) without its fields in the weights, or a
    field without its critic, is an error naming them: the weights are a plain dataclass
    that a reader sees, and the registry keeps it whole.
    """
    names = {key_of(c): f'{key_of(c)}.weight' for c in CRITICS}
    names.update({f'{key_of(c)}_{o}': f'{key_of(c)}.{o}' for c in CRITICS for o in c.OPTIONS})
    have = [f.name for f in fields(weights_type)]
    missing, extra = [n for n in names if n not in have], [n for n in have if n not in names]
    if missing or extra:
        raise RuntimeError(f'{weights_type.__name__} does not match the registered critics: '
                           f'fields missing {missing}, fields without a critic {extra}')
    return {n: names[n] for n in have}


check_weights(CostWeights)


@dataclass(frozen=True, slots=True)
class MPPISettings:
    """
    MPPI parameters (defaults: paper Sec. IV-A, K = 32 on two cores).

    The defaults simulate every rollout that reaches a body (a tighter physics budget
    kept only the rollouts that drive hardest into the boxes, docs/experiments/
    closed_loop.md), and give the clones the simulator's 20 solver iterations (at 10 a
    wedged box gives way in the clones and not in the world, docs/physics.md).
    """

    samples: int = setting(32, 'MPPI rollouts K per update.', low=2, high=4096)
    horizon: int = setting(25, 'MPPI steps T per rollout.', low=1, high=200)
    dt: float = setting(0.08, 'MPPI step; the control period (12.5 Hz).', unit='s', low=0.0,
                        above=True, high=1.0)
    temperature: float = setting(0.05, 'Softmax temperature lambda of the MPPI weights.',
                                 low=0.0, above=True, high=100.0)
    noise_sigma: tuple[float, float, float] = (0.25, 0.25, 0.35)   # per axis [m/s, m/s, rad/s]
    sampler: str = setting('halton-spline', 'How control noise is drawn: smooth splines '
                           'through scrambled, moment-matched Halton points; the same '
                           'through one shifted Halton sequence (kept to reproduce stored '
                           'figures); or white Gaussian noise.', choices=SAMPLERS)
    u_min: tuple[float, float, float] = (-0.2, -0.2, -0.4)     # lower limits (vx, vy, wz)
    u_max: tuple[float, float, float] = (0.4, 0.4, 0.4)        # upper limits
    null_action: bool = setting(True, 'Include a zero-command and an unperturbed '
                                'warm-start sample.')
    physics_margin: float = setting(MARGIN_ALL, 'Rollouts that reach a body and whose '
                                    'contact-free cost is within this of the best are '
                                    'simulated in pybullet (1e9: all; inf: no budget).',
                                    low=0.0)
    physics_max: float = setting(1.0, 'At most this fraction of the batch is simulated.',
                                 low=0.0, high=1.0)
    waypoint_window: int | None = setting(4, 'Waypoints ahead of the robot the critics '
                                          'search for the nearest (4 x 0.5 m covers a 2 s '
                                          'horizon); None: the whole rest of the path.',
                                          low=1)
    seed: int = setting(0, 'Seed of the MPPI sampler.', low=0, high=2 ** 31 - 1)
    weights: CostWeights = field(default_factory=CostWeights)
    physics_iterations: int = setting(SOLVER_ITERATIONS, 'Solver iterations of the clones '
                                      '(20: box chains right to a few mm; 10: 16 % faster, '
                                      'centimetres off).', low=1, high=200)
    clearance_measure: str = setting('circle', "How the path-clearance cost measures a box's "
                                     'reach towards the path: footprint (its extent towards '
                                     'the path) or circle (its circumscribed radius, as '
                                     'Table I ran).', choices=CLEARANCE_MEASURES)

    def __post_init__(self) -> None:
        check_ranges(self)
        if any(lo > hi for lo, hi in zip(self.u_min, self.u_max)):
            raise ValueError('MPPISettings: u_min must not exceed u_max')


@dataclass(frozen=True, slots=True)
class MPPIResult:
    """
    One update.

    :param command: the body-frame velocity to apply now.
    :param plan: the updated control sequence (T, 3), before the shift.
    :param batch: the rollouts simulated in physics (M <= K after pruning).
    :param weights: softmax weight per simulated rollout (M,).
    :param costs: weighted cost per critic name, each (M,).
    :param controls: every sampled control sequence (K, T, 3).
    :param simulated: index into ``controls`` of each rollout of ``batch`` (M,).
    :param states: poses of every sampled rollout (K, T + 1, 3): physical for the
        simulated ones, contact-free for the pruned ones (for visualisation).
    """

    command: FloatArray
    plan: FloatArray
    batch: RolloutBatch
    weights: FloatArray
    costs: dict[str, FloatArray]
    controls: FloatArray
    simulated: NDArray[np.intp]
    states: FloatArray

    @property
    def best(self) -> int:
        """Index of the rollout with the highest weight."""
        return int(np.argmax(self.weights))

    @property
    def total_cost(self) -> FloatArray:
        return sum(self.costs.values())


def make_critics(weights: CostWeights, settings: MPPISettings) -> list[Critic]:
    """Return every registered cost term, in its equation's order, with its weight."""
    return [critic.create(weights, settings) for critic in CRITICS]


class MPPI:
    """
    Sampling-based MPC: sample around the warm start, roll out, score, weight, update.

    The dynamics are injected (``engine``): pybullet clones on the robot, a kinematic
    model in tests. The control sequence is kept between updates and shifted by one step
    (warm start); changing settings keeps it.
    """

    def __init__(self, settings: MPPISettings, engine: RolloutEngine,
                 critics: Sequence[Critic] | None = None) -> None:
        if engine.horizon != settings.horizon or abs(engine.dt - settings.dt) > 1e-12:
            raise ValueError(f'MPPI: engine horizon/dt {engine.horizon}/{engine.dt} differ from '
                             f'the settings {settings.horizon}/{settings.dt}')
        self.engine = engine
        self.settings = settings
        self.critics = (list(critics) if critics is not None
                        else make_critics(settings.weights, settings))
        self.rng = np.random.default_rng(settings.seed)
        self.sampler = make_sampler(settings.sampler, settings.horizon, settings.noise_sigma)
        self.u_min = np.asarray(settings.u_min, float)
        self.u_max = np.asarray(settings.u_max, float)
        self.mean = np.zeros((settings.horizon, 3))

    def reset(self) -> None:
        """Forget the warm start."""
        self.mean = np.zeros((self.settings.horizon, 3))

    def configure(self, settings: MPPISettings) -> None:
        """Adopt new settings from the next update on, keeping the warm start."""
        if settings.horizon != self.settings.horizon or settings.samples > self.engine.samples:
            raise ValueError('MPPI.configure: a new horizon, or more samples than the engine '
                             'has, need a new engine')
        self.settings = settings
        self.critics = make_critics(settings.weights, settings)
        self.sampler = make_sampler(settings.sampler, settings.horizon, settings.noise_sigma)
        self.u_min = np.asarray(settings.u_min, float)
        self.u_max = np.asarray(settings.u_max, float)

    def set_samples(self, samples: int) -> None:
        """Use ``samples`` rollouts from the next update on (at most the engine's clones)."""
        if not 2 <= samples <= self.engine.samples:
            raise ValueError(f'MPPI.set_samples: {samples} outside 2..{self.engine.samples}')
        if samples != self.settings.samples:
            self.settings = replace(self.settings, samples=samples)

    def sample(self) -> FloatArray:
        """Control sequences around the warm start, clamped to the limits: (K, T, 3)."""
        k = self.settings.samples
        fixed = 2 if self.settings.null_action and k > 2 else 0
        controls = np.empty((k, self.settings.horizon, 3))
        # The noise is drawn for the sampled rows only, so their batch is the balanced one.
        controls[fixed:] = self.mean + self.sampler.sample(k - fixed, self.rng)
        if fixed:
            controls[0] = 0.0                        # the null action
            controls[1] = self.mean                  # the warm start itself
        return np.clip(controls, self.u_min, self.u_max)

    def score(self, batch: RolloutBatch, waypoints: FloatArray) -> dict[str, FloatArray]:
        """Weighted cost per critic (stage + terminal, no discount)."""
        u_abs = np.maximum(np.abs(self.u_min), np.abs(self.u_max))
        data = CriticData.build(batch, waypoints, u_abs, self.settings.waypoint_window)
        return {critic.name: critic(data) for critic in self.critics}

    def weigh(self, total: FloatArray) -> FloatArray:
        """Softmax weights exp(-(C - min C) / lambda), normalised."""
        shifted = total - np.min(total)
        w = np.exp(-shifted / self.settings.temperature)
        return w / np.sum(w)

    def physics_budget(self, waypoints: FloatArray) -> PhysicsBudget | None:
        """
        Return the engine's physics budget: how many contact rollouts it may simulate.

        Contact-free rollouts are exact without physics. Of those that reach a body, only
        the ones within ``physics_margin`` of the best contact-free cost are worth
        simulating (contact only slows the robot and adds force), at most
        ``physics_max`` of the batch; ``None`` when the margin is infinite. The budget
        says how to price a rollout, and the engine prices the batch only when the
        budget can turn one away (never at the defaults).
        """
        s = self.settings
        if not np.isfinite(s.physics_margin):
            return None

        def price(controls: FloatArray, states: FloatArray, world: FloatArray) -> FloatArray:
            k = len(controls)
            free = RolloutBatch(controls, states, controls.copy(),
                                np.zeros(controls.shape[:2]), np.zeros(k))
            return sum(self.score(free, waypoints).values())
        return PhysicsBudget(s.physics_margin, max(1, int(s.physics_max * s.samples)), price)

    def step(self, state: RobotState, waypoints: FloatArray,
             scene: Sequence[SceneBody] = ()) -> MPPIResult:
        """
        Run one update from ``state`` along ``waypoints``; return the command.

        Sample around the warm start; roll out (the engine decides which rollouts need
        physics); score every critic once; weigh (softmax); shift the plan by a step.
        """
        controls = self.sample()
        full = self.engine.rollout(state, controls, scene, self.physics_budget(waypoints))
        chosen = (np.arange(len(controls)) if full.valid is None
                  else np.nonzero(full.valid)[0])
        batch = full.subset(chosen)
        costs = self.score(batch, waypoints)
        weights = self.weigh(sum(costs.values()))
        plan = np.einsum('k,ktc->tc', weights, batch.controls)
        command = plan[0].copy()
        self.mean = np.concatenate([plan[1:], plan[-1:]], axis=0)
        return MPPIResult(command, plan, batch, weights, costs, controls, chosen, full.states)
