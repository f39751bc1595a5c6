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
"""The physics budget: which rollouts that reach a body get physics, priced only if need be."""

from dataclasses import replace

import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import integrate_kinematic, MARGIN_ALL, PhysicsBudget, \
    RobotState, RolloutBatch, select_for_physics
from svg_mppi_ros.mppi.optimizer import MPPI, MPPISettings
from svg_mppi_ros.mppi.rollout import KinematicRollouts

T = 10
FIRST = np.array([T, 2, 5, 1])           # rollout 0 never reaches a body
COST = np.array([0.0, 5.0, 1.0, 3.0])    # contact-free costs


def never() -> np.ndarray:
    raise AssertionError('priced although nothing could be turned away')


def test_every_contact_rollout_gets_physics_at_the_defaults_without_pricing():
    budget = PhysicsBudget(MARGIN_ALL, 4, lambda *a: never())
    chosen, valid = select_for_physics(FIRST, T, budget, never)
    assert chosen.tolist() == [1, 2, 3] and valid.all()


def test_at_most_the_cheapest_contact_rollouts_get_physics():
    budget = PhysicsBudget(MARGIN_ALL, 1, lambda *a: COST)
    chosen, valid = select_for_physics(FIRST, T, budget, lambda: COST)
    assert chosen.tolist() == [2]                       # cost 1, the cheapest of 1-3
    assert valid.tolist() == [True, False, True, False]  # contact-free 0 stays valid


def test_a_finite_margin_turns_away_the_expensive_ones():
    chosen, valid = select_for_physics(FIRST, T, PhysicsBudget(2.5, 4, lambda *a: COST),
                                       lambda: COST)
    assert chosen.tolist() == [2]                       # 5 and 3 exceed the best (0) + 2.5


class Spy(KinematicRollouts):
    """The kinematic model, keeping the budget MPPI handed it."""

    def rollout(self, start, controls, scene=(), budget=None):
        self.budget, self.controls = budget, controls
        return super().rollout(start, controls, scene, budget)


def test_mppi_prices_a_batch_as_it_scores_a_contact_free_one():
    settings = replace(MPPISettings(samples=8, horizon=5), physics_max=0.25)
    engine = Spy(settings.samples, settings.horizon)
    mppi = MPPI(settings, engine)
    waypoints = np.stack([np.linspace(0.0, 2.0, 5), np.zeros(5)], axis=1)
    start = RobotState(np.array([0.0, 0.5, 0.0]), np.zeros(3))
    mppi.step(start, waypoints)
    budget = engine.budget
    assert budget.most == 2 and budget.margin == settings.physics_margin
    states, world = integrate_kinematic(start.pose, engine.controls, settings.dt)
    k = settings.samples
    expected = sum(mppi.score(RolloutBatch(engine.controls, states, engine.controls.copy(),
                                           np.zeros((k, settings.horizon)), np.zeros(k)),
                              waypoints).values())
    assert budget.price(engine.controls, states, world) == pytest.approx(expected)
    assert MPPI(replace(settings, physics_margin=np.inf), engine).physics_budget(
        waypoints) is None
