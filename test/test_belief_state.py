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
"""One belief state: one status per box, the planner's and the clones' views, following."""

from __future__ import annotations

import itertools
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest
from svg_mppi_ros.monitoring.belief_state import BeliefState, mark_request, \
    parse_mark_request, Status
from svg_mppi_ros.monitoring.beliefs import ESTIMATED
from svg_mppi_ros.monitoring.estimation import MassEstimate
from svg_mppi_ros.monitoring.replanning import Replanner, ReplanSettings
from svg_mppi_ros.world import load_world

REPLAN = Path(__file__).resolve().parents[1] / 'config' / 'worlds' / 'replan.yaml'


def state(world=None):
    return BeliefState(world or load_world(REPLAN), 1000.0, 30.0, 0.95)


def corridors(view):
    """Stand in for the planner: a path while one corridor's box is believed movable."""
    open_ = [n for n in ('upper_box', 'lower_box') if view.obstacle(n).mass < 30.0]
    if not open_:
        return None
    y = 1.0 if open_[0] == 'upper_box' else -1.0
    return SimpleNamespace(path=np.array([[-3.5, 0.0], [-3.5, y], [3.5, y], [3.5, 0.0]]),
                           corridor=open_[0])


def replanner(beliefs, explore=0.0, p_light=None):
    return Replanner(beliefs, ReplanSettings(0.25, explore, 0.3), corridors, p_light)


def test_a_mark_makes_the_box_immovable_for_the_planner_and_the_clones():
    b = state()
    assert b.status('upper_box') is Status.AS_FILE
    b.mark('upper_box', 'stalled for 30.0 s')
    assert b.status('upper_box') is Status.MARKED and b.marks() == ['upper_box']
    assert b.planner_view().obstacle('upper_box').mass == 1000.0
    assert b.clone_view().obstacle('upper_box').mass == 1000.0
    assert b.planner_view().obstacle('lower_box').mass == 15.0


def test_estimates_move_a_movable_box_up_to_just_under_the_threshold():
    b = state()
    b.set_estimates({'upper_box': MassEstimate('upper_box', 300.0, 200.0, 400.0, 0.99, 2.0, 5),
                     'lower_box': MassEstimate('lower_box', 12.0, 10.0, 14.0, 0.0, 1.0, 5),
                     'elsewhere': MassEstimate('elsewhere', 1.0, 1.0, 1.0, 0.0, 1.0, 5)})
    view = b.planner_view()
    assert view.obstacle('upper_box').mass == pytest.approx(0.99 * 30.0)    # until called
    assert view.obstacle('lower_box').mass == 12.0
    assert 'elsewhere' not in b.estimates


def test_the_estimators_mark_is_kept_by_fallbacks_and_given_back_last():
    """Both corridors blocked: the estimator's mark outlasts the condition's."""
    b = state()
    r = replanner(b)
    r.take(corridors(b.planner_view()))
    plan = r.after_mark('upper_box', f'{ESTIMATED}: upper_box 300 kg likely', lambda w: w)
    assert plan.corridor == 'lower_box' and b.status('upper_box') is Status.ESTIMATED
    # The condition's mark of the other box leaves no way: it is undone, not the
    # estimator's (beliefs_to_try: "it stays movable").
    plan = r.after_mark('lower_box', 'stalled for 30.0 s', lambda w: w)
    assert plan.corridor == 'lower_box'
    assert b.status('lower_box') is Status.AS_FILE and b.status('upper_box') is Status.ESTIMATED


def test_a_released_box_stays_immovable_in_the_clones_only():
    world = load_world(REPLAN)
    world = world.with_obstacle_mass('lower_box', 1000.0)       # the lower way is shut
    b = state(world)
    r = replanner(b)
    plan = r.after_mark('upper_box', f'{ESTIMATED}: upper_box 300 kg likely', lambda w: w)
    # Every mark forgotten, the estimator's too: the planner goes over upper_box ...
    assert plan.corridor == 'upper_box' and b.status('upper_box') is Status.RELEASED
    assert b.planner_view().obstacle('upper_box').mass == 5.0
    # ... but MPPI is not to push it, and the estimator never calls it again.
    assert b.clone_view().obstacle('upper_box').mass == 1000.0
    assert b.declared() == {'upper_box'}


def test_exploring_offers_a_box_that_may_be_light_and_withdraws_a_failed_offer():
    world = load_world(REPLAN).with_obstacle_mass('upper_box', 35.0) \
        .with_obstacle_mass('lower_box', 60.0)
    b = state(world)
    r = replanner(b, explore=0.2, p_light=lambda: {'upper_box': 0.39, 'lower_box': 0.01})
    plan = r.attempt(b.marked_world())
    assert plan.corridor == 'upper_box' and r.last_offer == {'upper_box': (35.0, 0.39)}
    assert b.status('upper_box') is Status.OFFERED
    assert b.planner_view().obstacle('upper_box').mass == pytest.approx(29.7)
    b.offer(set())
    r = replanner(b, explore=0.2, p_light=lambda: {'upper_box': 0.01, 'lower_box': 0.01})
    assert r.attempt(b.marked_world()) is None and b.offered() == set()


def test_the_route_cost_hysteresis_reprices_only_a_real_change():
    b = state()
    r = replanner(b)
    r.take(corridors(b.planner_view()))                        # over upper_box, 5 kg
    assert r.cost_change(b.marked_world(), (-3.5, 0.0)) is None
    b.set_estimates({'upper_box': MassEstimate('upper_box', 29.0, 25.0, 33.0, 0.3, 2.0, 5)})
    change = r.cost_change(b.marked_world(), (-3.5, 0.0))
    assert change == pytest.approx(24.0)           # Eq. 2 over the route: 29 - 5 kg, one box


def test_a_mark_request_carries_the_box_and_the_reason():
    assert parse_mark_request(mark_request('box a', 'stalled for 30.0 s')) == (
        'box a', 'stalled for 30.0 s')
    assert parse_mark_request('upper_box') == ('upper_box', 'named by hand')


def owner_history():
    """Return the planner's side: mark upper, mark lower (no way: upper undone), mark upper."""
    owner = state()
    r = replanner(owner)
    r.take(corridors(owner.planner_view()))
    requests, records = [], []
    for name, why in (('upper_box', 'stalled for 30.0 s'), ('lower_box', 'no progress'),
                      ('upper_box', 'stalled for 30.0 s')):
        requests.append(mark_request(name, why))
        owner.answer(name)
        if owner.status(name) not in (Status.MARKED, Status.ESTIMATED):
            r.after_mark(name, why, lambda w: w)
        records.append((owner.records(), 'epoch', owner.version))
    return owner, requests, records


def test_followers_believe_what_the_owner_decided_whatever_the_arrival_order():
    """
    A mark, an undo (the fallback) and a second mark reach a follower in any order.

    The owner's marks: upper_box; then lower_box, which leaves no way, so upper_box is
    undone; then upper_box again, which leaves no way, so lower_box is undone. Every
    follower ends with the owner's statuses, and while a request is unanswered the
    follower believes it (MPPI stops pushing at once).
    """
    owner, requests, records = owner_history()
    assert owner.status('upper_box') is Status.MARKED
    assert owner.status('lower_box') is Status.AS_FILE
    expected = {n: owner.status(n) for n in owner.boxes}
    events = [('request', r) for r in requests] + [('records', r) for r in records]
    seen = 0
    for order in itertools.permutations(range(len(events))):
        follower = state()
        for k in order:
            kind, payload = events[k]
            if kind == 'request':
                name, why = parse_mark_request(payload)
                follower.request(name, why, own=False)
                assert follower.status(name) in (Status.MARKED, Status.AS_FILE)
            else:
                follower.follow(*payload)
        assert {n: follower.status(n) for n in follower.boxes} == expected, order
        assert follower.pending() == []
        assert follower.clone_view().obstacle('lower_box').mass == 15.0
        seen += 1
    assert seen == 720


def test_an_unanswered_request_is_believed_and_an_older_record_is_ignored():
    owner, requests, records = owner_history()
    follower = state()
    follower.request('lower_box', 'no progress', own=True)
    assert follower.status('lower_box') is Status.MARKED               # at once
    assert follower.clone_view().obstacle('lower_box').mass == 1000.0
    follower.follow(*records[1])                     # the owner has answered one request
    assert follower.status('lower_box') is Status.MARKED and follower.pending() == []
    assert not follower.follow(*records[0])          # older: ignored
    assert follower.follow(records[0][0], 'restarted', 0)   # a new owner: taken


def test_an_offer_that_led_to_a_mark_is_not_made_again():
    world = load_world(REPLAN).with_obstacle_mass('upper_box', 35.0) \
        .with_obstacle_mass('lower_box', 60.0)
    b = state(world)
    r = replanner(b, explore=0.2, p_light=lambda: {'upper_box': 0.39, 'lower_box': 0.01})
    r.take(r.attempt(b.marked_world()))
    assert b.status('upper_box') is Status.OFFERED
    # The robot stalls on it: marked; no way is left, so the fallback undoes the mark,
    # but the box is not offered again: the robot is not sent back to it.
    assert r.after_mark('upper_box', 'stalled for 30.0 s', lambda w: w) is None
    assert b.status('upper_box') is Status.AS_FILE
    assert b.planner_view().obstacle('upper_box').mass == 35.0
    assert r.offer_for(b.marked_world()) == {}


def test_a_record_that_is_not_the_owners_is_refused_whole():
    owner, _, records = owner_history()
    follower = state()
    bad = [dict(r) for r in records[-1][0]]
    bad[-1]['order'] = 'x'
    with pytest.raises(ValueError, match='not an integer'):
        follower.follow(bad, 'epoch', 9)
    bad[-1].update(order='0', status='GONE')
    with pytest.raises(ValueError, match='status'):
        follower.follow(bad, 'epoch', 9)
    assert follower.version == 0 and follower.marks() == []          # nothing taken
