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
"""The movability monitor against scripted signal sequences (paper Sec. III-C)."""

import numpy as np
import pytest
from svg_mppi_ros.monitoring.monitor import MonitorSettings, MovabilityMonitor, obstacle_in_contact
from svg_mppi_ros.world import BoxObstacle, Pose2D

DT = 0.08
FORWARD = np.array([0.3, 0.0, 0.0])


def box(name, x, y=0.0, static=False, mass=10.0):
    return BoxObstacle(name=name, size=(0.6, 0.6, 0.5), pose=Pose2D(x, y, 0.0),
                       mass=None if static else mass, static=static)


def run(monitor, samples, obstacles=(), start=0.0):
    """Feed (desired, wheels, speed) per step; the pose advances by the given speed."""
    pose = np.zeros(3)
    events = []
    for k, (desired, wheels, speed) in enumerate(samples):
        pose = pose + np.array([speed * DT, 0.0, 0.0])
        event = monitor.update(start + k * DT, desired, wheels, pose, obstacles)
        if event is not None:
            events.append(event)
    return events


def steps(seconds):
    return int(round(seconds / DT))


@pytest.mark.parametrize('wheels, speed, condition', [
    (np.zeros(3), 0.0, 'stalled'),                 # asked to move, wheels stopped
    (FORWARD, 0.05, 'deviating'),                  # wheels turn, robot crawls at 0.05
    (np.array([0.3, 0.0, 0.0]), 0.0, 'deviating'),  # slipping also deviates
])
def test_each_condition_fires_after_tau(wheels, speed, condition):
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=2.0))
    events = run(monitor, [(FORWARD, wheels, speed)] * steps(2.5))
    assert len(events) == 1
    assert events[0].condition == condition
    assert events[0].held_s == pytest.approx(2.0, abs=DT + 1e-9)
    # It fired between 2.0 and 2.0 + one step after the condition began (t = 0.08).
    assert 2.0 <= events[0].t - DT <= 2.0 + DT + 1e-9


def test_slipping_alone_is_detected():
    monitor = MovabilityMonitor()
    # Wheels spin at 0.2 m/s, the robot does not move, the command asks for nothing.
    held = monitor.conditions(np.zeros(3), np.array([0.2, 0.0, 0.0]), np.zeros(3))
    assert held == ['slipping']
    assert monitor.conditions(FORWARD, FORWARD, FORWARD) == []


def test_deviation_threshold_is_three_quarters_of_the_command():
    monitor = MovabilityMonitor()
    fast = np.array([0.5, 0.0, 0.0])
    # |0.5 - 0.13| = 0.37 < 0.375 = 0.75 * 0.5; |0.5 - 0.12| = 0.38 > 0.375 (and 0.12 m/s
    # is still above mu, so it is not slipping).
    assert monitor.conditions(fast, fast, np.array([0.13, 0.0, 0.0])) == []
    assert monitor.conditions(fast, fast, np.array([0.12, 0.0, 0.0])) == ['deviating']


def test_timer_resets_when_the_condition_clears():
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=2.0))
    stuck = (FORWARD, np.zeros(3), 0.0)
    free = (FORWARD, FORWARD, 0.3)
    # 1.5 s stuck, one good step, 1.5 s stuck: never 2 s in a row, no event.
    events = run(monitor, [stuck] * steps(1.5) + [free] * 2 + [stuck] * steps(1.5))
    assert events == []
    assert monitor.timer_s == pytest.approx(1.5 - DT, abs=DT + 1e-9)


def test_no_firing_while_following_the_path_or_at_the_goal():
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=1.0))
    assert run(monitor, [(FORWARD, FORWARD, 0.3)] * steps(5.0)) == []
    # A standing robot told to stand (the goal) is not stalled either.
    assert run(monitor, [(np.zeros(3), np.zeros(3), 0.0)] * steps(5.0), start=10.0) == []
    at_goal = MovabilityMonitor(MonitorSettings(tau_replan=1.0))
    pose = np.zeros(3)
    fired = [at_goal.update(k * DT, FORWARD, np.zeros(3), pose, [], goal_reached=True)
             for k in range(steps(3.0))]
    assert fired == [None] * len(fired)


def test_event_names_the_nearest_movable_obstacle_in_contact():
    # Robot at the origin (0.517 m square), boxes 0.6 m: faces at 0.2585 and x - 0.3.
    obstacles = [box('wall', -0.6, static=True), box('far', 0.0, 2.0),
                 box('touching', 0.6 + 0.02), box('near', 0.0, -0.6 - 0.05)]
    name, distance = obstacle_in_contact(np.zeros(3), (0.517, 0.517), obstacles, 0.1)
    assert name == 'touching'
    assert distance == pytest.approx(0.6 + 0.02 - 0.3 - 0.2585)
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=1.0))
    events = run(monitor, [(FORWARD, np.zeros(3), 0.0)] * steps(1.5), obstacles)
    assert events[0].obstacle == 'touching'
    nothing = obstacle_in_contact(np.zeros(3), (0.517, 0.517), [box('wall', 0.6, static=True)],
                                  0.1)
    assert nothing == (None, None)


def test_bad_settings_are_refused():
    with pytest.raises(ValueError, match='tau_replan'):
        MonitorSettings(tau_replan=0.0)
    with pytest.raises(ValueError, match='progress_window'):
        MonitorSettings(progress_window=-1.0)


def rocking(seconds):
    """Rock in front of a jammed box: 0.05 m forward, 0.05 m back, and again."""
    samples = []
    for k in range(steps(seconds)):
        # It moves as it is told each step, so none of the paper's conditions holds.
        velocity = np.array([(0.05 if k % 2 == 0 else -0.05) / DT, 0.0, 0.0])
        samples.append((velocity, velocity, velocity[0]))
    return samples


def test_rocking_in_place_fires_no_progress_after_its_window():
    obstacles = [box('jammed', 0.6 + 0.02)]
    paper_only = MovabilityMonitor(MonitorSettings(tau_replan=2.0, progress_window=0.0))
    assert run(paper_only, rocking(20.0), obstacles) == []
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0,
                                                progress_radius=0.25))
    events = run(monitor, rocking(25.0), obstacles)
    # Fires once the window is full (its first sample is the second update, t = 0.08),
    # then again only after a whole new window.
    assert [e.condition for e in events] == ['no progress', 'no progress']
    assert 10.0 <= events[0].t <= 10.0 + 3 * DT
    assert events[0].held_s == pytest.approx(10.0, abs=DT + 1e-9)
    assert events[1].t - events[0].t == pytest.approx(10.0, abs=2 * DT + 1e-9)
    assert events[0].obstacle == 'jammed'


def test_no_progress_can_name_a_box_the_robot_hovers_in_front_of():
    # The box is some 0.3 m ahead, out of contact: naming only within contact distance
    # (0.1 m) no one is named (a replan without a mark); with progress_name_distance 0.5
    # (the default) it is named, the paper's three conditions still name only what is
    # within contact_distance.
    obstacles = [box('ahead', 0.6 + 0.3)]
    near = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0,
                                             progress_name_distance=0.1))
    assert [e.obstacle for e in run(near, rocking(12.0), obstacles)] == [None]
    wide = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0))
    events = run(wide, rocking(12.0), obstacles)
    assert [e.obstacle for e in events] == ['ahead']
    assert 0.1 < events[0].distance_m < 0.5
    with pytest.raises(ValueError, match='progress_name_distance'):
        MonitorSettings(progress_name_distance=0.0)


def test_no_progress_needs_a_small_spread_and_a_command():
    settings = MonitorSettings(tau_replan=30.0, progress_window=10.0, progress_radius=0.25)
    # 0.06 m/s covers 0.6 m in 10 s: 0.3 m from the window's mean at the ends.
    slow = MovabilityMonitor(settings)
    assert run(slow, [(FORWARD, FORWARD, 0.06)] * steps(20.0)) == []
    # 0.04 m/s covers 0.4 m: within 0.25 m of the mean, it gets nowhere.
    crawl = MovabilityMonitor(settings)
    events = run(crawl, [(FORWARD, FORWARD, 0.04)] * steps(12.0))
    assert [e.condition for e in events] == ['no progress']
    # Standing still, even when told to stand, is getting nowhere (MPPI standing in
    # front of a box it will not push), unless the window asks for a command.
    idle = MovabilityMonitor(settings)
    assert [e.condition for e in run(idle, [(np.zeros(3), np.zeros(3), 0.0)] * steps(12.0))
            ] == ['no progress']
    told = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0,
                                             progress_needs_command=True))
    assert run(told, [(np.zeros(3), np.zeros(3), 0.0)] * steps(20.0)) == []
    # At the goal it never fires.
    done = MovabilityMonitor(settings)
    assert all(done.update(k * DT, np.zeros(3), np.zeros(3), np.zeros(3), [],
                           goal_reached=True) is None for k in range(steps(20.0)))


def test_a_mark_that_leaves_no_way_undoes_earlier_marks_oldest_first():
    from conftest import WORLDS
    from svg_mppi_ros.monitoring.replanning import beliefs_to_try, marks_of
    from svg_mppi_ros.world import load_world
    original = load_world(WORLDS / 'hallway.yaml')
    masses = {n: original.obstacle(n).mass for n in ('box_a', 'box_b', 'box_c')}
    # box_c was marked first, box_a second; now box_b is named.
    before = original.with_obstacle_mass('box_c', 1000.0).with_obstacle_mass('box_a', 1000.0)
    marked = before.with_obstacle_mass('box_b', 1000.0)
    tries = beliefs_to_try(marked, before, original, ['box_c', 'box_a'])
    assert [why for _, why in tries] == [
        'marked immovable', 'marked immovable, box_c movable again',
        'marked immovable, box_a movable again', 'it stays movable', 'every mark forgotten']
    believed = [{n: w.obstacle(n).mass for n in masses} for w, _ in tries]
    assert believed[0] == {'box_a': 1000.0, 'box_b': 1000.0, 'box_c': 1000.0}
    assert believed[1] == {'box_a': 1000.0, 'box_b': 1000.0, 'box_c': masses['box_c']}
    assert believed[2] == {'box_a': masses['box_a'], 'box_b': 1000.0, 'box_c': 1000.0}
    assert believed[3] == {'box_a': 1000.0, 'box_b': masses['box_b'], 'box_c': 1000.0}
    assert believed[4] == masses
    # What stays marked after each try, in the order of marking.
    order = ['box_c', 'box_a', 'box_b']
    assert [marks_of(w, original, order) for w, _ in tries] == [
        order, ['box_a', 'box_b'], ['box_c', 'box_b'], ['box_c', 'box_a'], []]
    # With nothing marked before, the paper's order is unchanged.
    first = original.with_obstacle_mass('box_b', 1000.0)
    assert [why for _, why in beliefs_to_try(first, original, original)] == [
        'marked immovable', 'it stays movable']


def test_a_box_believed_immovable_is_not_named_again():
    # Ahead, a box already marked (1000 kg) 0.2 m away and a movable one 0.35 m away,
    # both within the 0.5 m naming distance: the movable one is named. With both
    # marked, no one is (a replan without a mark), nor a box at the 30 kg threshold.
    ahead = [box('marked', 0.6 + 0.2, mass=1000.0), box('movable', 0.6 + 0.35, y=0.3)]
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0))
    assert [e.obstacle for e in run(monitor, rocking(12.0), ahead)] == ['movable']
    both = [ahead[0], box('threshold', 0.6 + 0.35, y=0.3, mass=30.0)]
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=30.0, progress_window=10.0))
    assert [e.obstacle for e in run(monitor, rocking(12.0), both)] == [None]
    # The paper's conditions skip it too: stalled against the marked box, no one named.
    touching = [box('marked', 0.6 + 0.05, mass=1000.0)]
    stalled = MovabilityMonitor(MonitorSettings(tau_replan=2.0, progress_window=0.0))
    events = run(stalled, [(FORWARD, np.zeros(3), 0.0)] * steps(3.0), touching)
    assert [(e.condition, e.obstacle) for e in events] == [('stalled', None)]
    name, distance = obstacle_in_contact(np.zeros(3), (0.6, 0.6), touching, 0.1)
    assert name == 'marked' and distance == pytest.approx(0.05)


def test_without_odometry_it_judges_deviation_from_the_poses_alone():
    # No wheel velocities: stalled (wheels vs command) and slipping (wheels vs motion)
    # cannot be judged; a robot asked for 0.3 m/s that crawls at 0.05 m/s still deviates
    # (|0.05 - 0.3| = 0.25 > 0.75 * 0.3 = 0.225) and fires after tau.
    monitor = MovabilityMonitor(MonitorSettings(tau_replan=2.0))
    assert monitor.conditions(FORWARD, None, np.array([0.05, 0.0, 0.0])) == ['deviating']
    assert monitor.conditions(FORWARD, None, np.array([0.3, 0.0, 0.0])) == []
    assert monitor.conditions(np.zeros(3), None, np.zeros(3)) == []      # no slipping
    events = run(monitor, [(FORWARD, None, 0.05)] * steps(2.5))
    assert [e.condition for e in events] == ['deviating']
    # Following the command without odometry: nothing.
    assert run(MovabilityMonitor(MonitorSettings(tau_replan=2.0)),
               [(FORWARD, None, 0.3)] * steps(5.0)) == []


def test_kept_marks_are_given_back_only_when_nothing_else_gives_a_path():
    from svg_mppi_ros.monitoring.replanning import replan_after_mark
    from svg_mppi_ros.world import Bounds, Robot, World
    world = World('w', Bounds(-5, 5, -5, 5), (4.0, 0.0), Robot(),
                  (box('a', 1.0), box('b', 2.0), box('c', 3.0)))
    marked = (world.with_obstacle_mass('a', 1000.0).with_obstacle_mass('c', 1000.0)
              .with_obstacle_mass('b', 1000.0))
    before = marked.with_obstacle_mass('b', 10.0)
    tried = []

    def attempt(belief, why, last):
        tried.append((why, tuple(belief.obstacle(n).mass for n in 'abc')))
        return None
    # a was marked by the monitor, c by the estimator (kept); the monitor now marks b.
    belief, result, marks = replan_after_mark(marked, before, world, 'b', ['a', 'c'], attempt,
                                              kept={'c'})
    assert result is None
    assert tried == [('marked immovable', (1000.0, 1000.0, 1000.0)),
                     ('marked immovable, a movable again', (10.0, 1000.0, 1000.0)),
                     ('it stays movable', (1000.0, 10.0, 1000.0)),
                     ('every mark forgotten', (10.0, 10.0, 1000.0)),
                     ("every mark forgotten, the estimator's too", (10.0, 10.0, 10.0))]
    assert 'c' not in marks
    # The estimator's own mark that leaves no path is not given back either.
    tried.clear()
    replan_after_mark(marked, before.with_obstacle_mass('b', 1000.0).with_obstacle_mass(
        'c', 10.0), world, 'c', ['a', 'b'], attempt, kept={'c'})
    assert all(masses[2] == 1000.0 for _, masses in tried[:-1])
    assert ('it stays movable', (1000.0, 1000.0, 10.0)) not in tried
    assert tried[-1] == ("every mark forgotten, the estimator's too", (10.0, 10.0, 10.0))
