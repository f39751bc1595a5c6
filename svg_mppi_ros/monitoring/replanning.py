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
When to plan again, and with which beliefs: the one replan policy.

The closed-loop runner and the planner node hold a :class:`Replanner` over their
:class:`~svg_mppi_ros.monitoring.belief_state.BeliefState` and hand it a function that
plans with a belief (each with its own retreat along the robot's trail and its own
clock). It decides:

* after a mark (the monitor's conditions, Sec. III-C, or the estimator's), which
  beliefs to try until one gives a path (:func:`replan_after_mark`);
* with no path, which boxes exploring offers (:func:`~svg_mppi_ros.monitoring.beliefs.explorable`);
* after new estimates, whether the route's Eq. 2 cost moved by the hysteresis
  (:func:`~svg_mppi_ros.monitoring.beliefs.route_cost_change`).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Collection, Mapping, Sequence, TypeVar

from svg_mppi_ros.monitoring.belief_state import BeliefState
from svg_mppi_ros.monitoring.beliefs import explorable, remaining_path, route_cost_change
from svg_mppi_ros.planning import Plan
from svg_mppi_ros.settings import check_ranges, setting
from svg_mppi_ros.world import World

__all__ = ['beliefs_to_try', 'ESTIMATES_CHANGED', 'marks_of', 'ReplanSettings', 'Replanner',
           'replan_after_mark']

T = TypeVar('T')

# The condition of a replan for a route's changed cost (the estimator's mark:
# beliefs.ESTIMATED; the monitor's conditions: monitor.py).
ESTIMATES_CHANGED = 'estimates changed'


@dataclass(frozen=True, slots=True)
class ReplanSettings:
    """What the policy needs: its own two settings, and the planner's margin and scale."""

    hysteresis: float = setting(0.25, 'Beyond the paper: plan again when the mass estimates '
                                'change the Eq. 2 cost of the rest of the route by this '
                                'share of its cost (length plus Eq. 2).', low=0.0, high=100.0)
    explore_probability: float = setting(
        0.2, "Beyond the paper, with the monitor's mass estimation: when no path is found, "
        'offer as movable (just under mass_threshold) the boxes believed immovable whose '
        'probability of weighing less is at least this (the estimates, or the prior for a '
        'box never pushed; 0.2: a box believed up to about 48 kg); 0 = never.', low=0.0,
        high=1.0)
    safety_margin: float = 0.30           # the planner's r [m] (Eq. 2's margin)
    node_cost_scale: float = 1.0          # the planner's metres per kg of Eq. 2

    def __post_init__(self) -> None:
        check_ranges(self)


class Replanner:
    """
    Plans with the beliefs of a :class:`BeliefState`, and again when they change enough.

    :param plan: plans with a belief (the planner's view at the current poses) and
        returns the plan, or ``None`` for no path.
    :param p_light: each box's probability of weighing less than the threshold (the
        estimator's posterior, or its prior for a box never pushed); ``None``: no
        estimator, so no exploring.
    """

    def __init__(self, beliefs: BeliefState, settings: ReplanSettings,
                 plan: Callable[[World], Plan | None],
                 p_light: Callable[[], Mapping[str, float]] | None = None) -> None:
        self.beliefs = beliefs
        self.settings = settings
        self._plan = plan
        self.p_light = p_light
        self.route: Plan | None = None
        self.route_masses: dict[str, float] = {}     # the masses the route was planned with
        self.last_offer: dict[str, tuple[float, float]] = {}

    def attempt(self, marked: World, explore: bool = True) -> Plan | None:
        """
        Plan with ``marked`` (a belief of marks, at the current poses) as the planner sees it.

        With no path and ``explore``: offer the boxes :meth:`offer_for` names, just under
        the threshold, and plan again; they stay offered if that finds a path
        (:attr:`last_offer` then holds them).
        """
        self.last_offer = {}
        plan = self._plan(self.beliefs.planner_view(marked))
        if plan is not None or not explore:
            return plan
        offer = self.offer_for(marked)
        if not offer:
            return None
        before = self.beliefs.offered()
        self.beliefs.offer(before | set(offer))
        plan = self._plan(self.beliefs.planner_view(marked))
        if plan is None:
            self.beliefs.offer(before)
            return None
        self.last_offer = offer
        return plan

    def offer_for(self, marked: World) -> dict[str, tuple[float, float]]:
        """Return what exploring would offer now: believed mass [kg] and p(light), by name."""
        s, b = self.settings, self.beliefs
        if s.explore_probability <= 0.0 or self.p_light is None:
            return {}
        return explorable(marked, b.file_mass, self.p_light(), b.offered() | b.declared(),
                          b.threshold, s.explore_probability)

    def take(self, plan: Plan) -> None:
        """Follow ``plan`` from now on; its masses are those the hysteresis compares with."""
        self.route = plan
        self.route_masses = self.beliefs.movable_masses()

    def after_mark(self, name: str | None, reason: str, at_poses: Callable[[World], World],
                   tell: Callable[[str], None] | None = None,
                   stop: Callable[[], bool] | None = None) -> Plan | None:
        """
        Mark ``name`` (``None``: no box named) and plan again; return the plan or ``None``.

        The beliefs tried, in order, are :func:`replan_after_mark`'s; the state keeps the
        last one tried (:meth:`BeliefState.adopt`). ``at_poses`` puts a belief at the
        current poses; ``tell`` hears why each later belief is tried; ``stop`` ends the
        tries.
        """
        b = self.beliefs
        earlier = b.marks()
        before = b.marked_world()
        marked = before
        if name is not None:
            b.mark(name, reason)
            marked = b.marked_world()
        belief, plan, marks = replan_after_mark(
            marked, before, b.world, name, earlier,
            lambda world, why, last: self.attempt(at_poses(world)), tell=tell, stop=stop,
            kept=b.declared())
        b.adopt(belief, marks)
        if plan is not None:
            self.take(plan)
        return plan

    def cost_change(self, marked: World, robot_xy: Sequence[float]) -> float | None:
        """
        Return how much the estimates moved the rest of the route's Eq. 2 cost, if enough.

        ``marked``: the beliefs of marks at the current poses. ``None`` when there is no
        route or the change is within the hysteresis.
        """
        if self.route is None:
            return None
        s = self.settings
        return route_cost_change(
            remaining_path(self.route.path, robot_xy),
            self.beliefs.planner_view(marked).obstacles, s.safety_margin, self.route_masses,
            self.beliefs.movable_masses(), s.hysteresis, s.node_cost_scale)

    def replan_for_cost(self, marked: World) -> Plan | None:
        """
        Plan again with the estimates (no exploring); keep the route if none is found.

        The masses the hysteresis compares with are today's either way: a route kept
        is not priced again at every estimate.
        """
        self.route_masses = self.beliefs.movable_masses()
        plan = self.attempt(marked, explore=False)
        if plan is not None:
            self.route = plan
        return plan


def beliefs_to_try(marked: World, before: World, original: World,
                   earlier: Sequence[str] = ()) -> list[tuple[World, str]]:
    """
    Return the beliefs to plan with after a mark, in order, each with why it is tried.

    First with the obstacle marked immovable. If that leaves no path, with the mark
    kept and one earlier mark undone, oldest first (beyond the paper: the robot has
    given up on every way through, and the box it gave up on first may have been
    jammed rather than immovable; without this a robot could hover in front of one gap
    for minutes while the new mark was undone again and again). Then without this mark
    (the obstacle may be jammed rather than immovable); if still none, with every earlier
    mark forgotten (``original``). A belief identical to the one before it is not tried twice.

    :param earlier: the obstacles marked before this one, oldest first.
    """
    tries = [(marked, 'marked immovable')]
    for name in earlier:
        mass = original.obstacle(name).mass
        if marked.obstacle(name).mass != mass:
            tries.append((marked.with_obstacle_mass(name, mass),
                          f'marked immovable, {name} movable again'))
    tries += [(before, 'it stays movable'), (original, 'every mark forgotten')]
    out: list[tuple[World, str]] = []
    for belief, why in tries:
        if not out or belief is not out[-1][0]:
            out.append((belief, why))
    return out


def marks_of(belief: World, original: World, order: Sequence[str]) -> list[str]:
    """
    Return the obstacles ``belief`` holds heavier than ``original`` does, in ``order``.

    :param order: names in the order they were marked (names not marked are skipped).
    """
    return [n for n in dict.fromkeys(order)
            if belief.obstacle(n).mass != original.obstacle(n).mass]


def replan_after_mark(marked: World, before: World, original: World, name: str | None,
                      marks: Sequence[str],
                      attempt: Callable[[World, str, bool], T | None],
                      tell: Callable[[str], None] | None = None,
                      stop: Callable[[], bool] | None = None,
                      kept: Collection[str] = ()
                      ) -> tuple[World, T | None, list[str]]:
    """
    Plan again after the monitor named ``name``: try each belief until one gives a plan.

    The beliefs come from :func:`beliefs_to_try` (the mark; then earlier marks undone one
    at a time; then the mark undone; then every mark forgotten), and
    ``attempt(belief, why, last)`` plans with one (``last``: no other try follows) and
    returns its result, or ``None`` for no path. ``tell`` hears why each later belief is
    tried; ``stop`` ends the tries (shutting down).

    :param marked: the beliefs with ``name`` marked immovable (``before`` if no name).
    :param marks: the obstacles marked before, oldest first.
    :param kept: marks given back last (beyond the paper: boxes the mass estimator
        found probably immovable; a push it has weighed is no jam). They are left out
        of ``marks`` and of the result, and stay marked in every belief tried, ``name``
        too if it is one of them, but the last: every mark forgotten, theirs too (the
        planner keeps more room from an immovable box than the robot may need, so a way
        the planner does not see may still exist).
    :return: the belief last tried, the result (``None``: no belief gave a path) and the
        obstacles marked now, oldest first (``kept`` ones left out).
    """
    earlier = [n for n in marks if n != name and n not in kept]
    everything = original
    for n in kept:
        original = original.with_obstacle_mass(n, marked.obstacle(n).mass)
    if name is not None and name in kept:
        before = marked
    tries = beliefs_to_try(marked, before, original, earlier)
    if kept:
        tries.append((everything, "every mark forgotten, the estimator's too"))
    belief, result = marked, None
    for k, (belief, why) in enumerate(tries):
        if k and tell is not None:
            tell(why)
        if stop is not None and stop():
            break
        result = attempt(belief, why, k == len(tries) - 1)
        if result is not None:
            break
    named = [name] if name and name not in kept else []
    return belief, result, marks_of(belief, original,
                                    [*(n for n in marks if n not in kept), *named])
