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
"""The closed loop on worlds whose outcome is known."""

from dataclasses import replace
import json

from conftest import seeds, TEST_SEED, WORLDS
import numpy as np
import pytest
from svg_mppi_ros.cli import main
from svg_mppi_ros.mppi.optimizer import MPPISettings
from svg_mppi_ros.simulation.runner import run_closed_loop, RunSettings, with_tau
from svg_mppi_ros.simulation.runs import preset
from svg_mppi_ros.world import load_world

# The MPPI seed comes from conftest (SVG_MPPI_TEST_SEED): each closed loop must hold for
# any seed; the spreads in the comments are over seeds 0-5, 100-102 and 200-202.
# The paper's method (the monitor alone), as Table I ran it.
QUICK = preset('paper', timeout_s=80.0, stuck_s=20.0, mppi=MPPISettings(seed=TEST_SEED))


def test_empty_room_is_crossed_without_contact():
    result = run_closed_loop(load_world(WORLDS / 'empty.yaml'), QUICK)
    assert result.reached and result.reason == 'goal reached'
    assert result.cumulative_force_kN == pytest.approx(0.0, abs=1e-6)
    assert result.replans == 0
    # 6.7 m to within 0.3 m of the goal; per-axis limits of 0.4 m/s allow 0.57 m/s
    # diagonally in the body frame, so at least 11.8 s of simulated time. (Spread: 13.0-
    # 18.2 s.)
    assert 11.8 <= result.exec_time_s <= 30.0


def test_lp1_is_solved_by_pushing_the_box():
    result = run_closed_loop(load_world(WORLDS / 'lp1.yaml'), QUICK)
    assert result.reached
    # Spread: pushed 0.69-2.63 m with 2.7-7.0 kN, reached every time.
    assert result.pushes['box'] > 0.2
    assert result.cumulative_force_kN > 0.5
    # One force per control step; they add up to the cumulative force.
    assert len(result.forces) == len(result.trajectory) - 1
    assert result.forces.sum() / 1000.0 == pytest.approx(result.cumulative_force_kN)
    assert result.forces.max() <= 150.0 * 2 ** 0.5 + 1.0   # two axes at the 150 N limit


@pytest.mark.slow
def test_path_clearance_pushes_the_box_aside_instead_of_down_the_path():
    # LP1: a 10 kg box stands across the corridor, the path bends through it to the goal
    # 2.5 m beyond. Without the clearance term MPPI shoves the box ahead of itself along
    # the path; with it the box is mostly pushed aside. Spread over seeds 0-5, 100-102,
    # 200-202: without the term 2.58-2.70 m every time; with it 0.69-2.63 m (median
    # 0.89; on seed 3 it too went down the path), the median of any three consecutive
    # seeds at most 0.51 of the push without. Judged so: one run without, the median of
    # three with, under 0.7 of it.
    from svg_mppi_ros.mppi.optimizer import CostWeights
    world = load_world(WORLDS / 'lp1.yaml')

    def push(weight, seed):
        settings = replace(QUICK, stuck_s=60.0, mppi=MPPISettings(
            weights=CostWeights(path_clearance=weight), seed=seed))
        result = run_closed_loop(world, settings)
        assert result.reached or weight == 0.0, (weight, seed, result.reason)
        return result.pushes['box']

    off = push(0.0, TEST_SEED * 100)
    on = [push(1.0, seed) for seed in seeds(3)]
    assert off > 2.0
    assert np.median(on) < 0.7 * off, (on, off)


@pytest.mark.slow
def test_replan_world_needs_the_replan():
    # The run may last longer than the monitor's no-progress window (25 s): a robot that
    # hovers before the heavy box instead of pressing on it is replanned by that condition
    # alone. Spread with stuck_s 40 over seeds 0-4, 100, 101, 201: one replan naming
    # upper_box and the goal reached every time, in 35-57 s; with stuck_s 20 seed 1 was
    # declared stuck before the window ran out.
    world = load_world(WORLDS / 'replan.yaml')
    settings = with_tau(replace(QUICK, stuck_s=40.0), 3.0)
    result = run_closed_loop(world, settings)
    assert result.reached and result.replans >= 1
    assert result.events[0].obstacle == 'upper_box'
    assert result.pushes['upper_box'] < 0.05            # 300 kg: it never moved
    # It went round below the divider (lower edge y = -0.3, the robot's half width 0.26;
    # the lowest point over the eight seeds: -0.77 to -0.96).
    assert result.trajectory[:, 1].min() < -0.56
    stubborn = run_closed_loop(world, replace(settings, replan=False, stuck_s=20.0))
    assert not stubborn.reached and stubborn.replans == 0
    assert stubborn.reason in ('stuck', 'timeout')


def test_no_path_is_reported():
    heavy = load_world(WORLDS / 'lp1.yaml').with_obstacle_mass('box', 100.0)
    result = run_closed_loop(heavy, QUICK)
    assert not result.path_found and result.reason == 'no path'


def test_run_command_prints_json_last(tmp_path, capsys):
    png, gif = tmp_path / 'run.png', tmp_path / 'run.gif'
    rc = main(['run', str(WORLDS / 'empty.yaml'), '--timeout', '60', '--png', str(png),
               '--gif', str(gif)])
    assert rc == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result['reached'] is True and result['method'] == 'svg-mppi'
    assert {'path_found', 'planner_time_s', 'exec_time_s', 'cumulative_force_kN', 'replans',
            'pushes'} <= set(result)
    assert png.read_bytes()[:4] == b'\x89PNG'
    assert gif.read_bytes()[:6] == b'GIF89a'


def test_unknown_method_is_refused():
    with pytest.raises(ValueError, match='unknown method'):
        RunSettings(method='prm-mppi')
    with pytest.raises(ValueError, match='unknown clone policy .mass.; expected one of '
                       'continuous, binary, none'):
        RunSettings(clones='mass')


@pytest.mark.slow
def test_no_path_with_the_box_immovable_keeps_it_movable():
    # Both corridors' boxes are truly 300 kg. The monitor names the upper box, the robot
    # goes below and is stopped again; with the lower box immovable too there is no path,
    # so the lower box stays movable and the run goes on (it cannot reach the goal, and
    # ends stuck or at the timeout, not for want of a path). The way round to the lower
    # corridor backs away from the goal for some 20 s, hence the longer stuck limit.
    world = load_world(WORLDS / 'replan.yaml')
    lower = world.obstacle('lower_box')
    world = replace(world, obstacles=tuple(replace(o, true_mass=300.0) if o is lower else o
                                           for o in world.obstacles))
    result = run_closed_loop(world, replace(with_tau(QUICK, 3.0), stuck_s=60.0))
    assert not result.reached
    assert result.reason in ('stuck', 'timeout')
    assert [e.obstacle for e in result.events[:2]] == ['upper_box', 'lower_box']
    assert result.replans >= 2


@pytest.mark.slow
def test_paper_protocol_replans_svg_only_and_resets_its_force():
    # The released benchmark (tests/setup_1): only SVG-MPPI replans, and its force
    # counter over all bodies starts again at every replan.
    world = load_world(WORLDS / 'replan.yaml')
    settings = with_tau(replace(QUICK, stuck_s=40.0, protocol='paper'), 3.0)
    svg = run_closed_loop(world, settings)
    assert svg.reached and svg.replans >= 1
    assert 0.0 < svg.force_paper_kN < svg.force_all_kN     # reset at the replan
    assert svg.force_all_kN > svg.cumulative_force_kN      # the robot's and the boxes'
    assert svg.box_displacement_m == pytest.approx(sum(svg.pushes.values()))
    bvg = run_closed_loop(world, replace(settings, method='bvg-mppi', timeout_s=20.0))
    assert bvg.replans == 0 and bvg.force_paper_kN == pytest.approx(bvg.force_all_kN)
    with pytest.raises(ValueError, match='unknown protocol'):
        RunSettings(protocol='gpu')


def test_cli_protocols_are_the_runners():
    from svg_mppi_ros import options
    from svg_mppi_ros.simulation.runner import PROTOCOLS
    assert options.PROTOCOLS == PROTOCOLS and RunSettings().protocol == PROTOCOLS[0]
