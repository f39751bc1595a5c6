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
"""The svg-mppi command as a user runs it."""

from dataclasses import replace
import json
import os
from pathlib import Path
import shutil
import subprocess
import sys

from conftest import REPO, WORLDS
import pytest
from svg_mppi_ros.cli import main
from svg_mppi_ros.world import load_world

PNG_MAGIC = b'\x89PNG\r\n\x1a\n'


def test_command_is_installed_on_path():
    # make test puts the virtual environment's bin/ on PATH, as activating it would.
    search = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get('PATH', '')])
    exe = shutil.which('svg-mppi', path=search)
    assert exe, 'pip install -e . must put svg-mppi in the bin/ of the environment'
    out = subprocess.run([exe, '--help'], capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and 'plan' in out.stdout
    version = subprocess.run([exe, '--version'], capture_output=True, text=True, timeout=60)
    from svg_mppi_ros import __version__
    assert version.returncode == 0 and version.stdout.strip() == f'svg-mppi {__version__}'


def test_commands_print_no_pybullet_banner():
    # pybullet prints its build time to stderr when imported; a command that simulates
    # (run) loads it, and its output must be the command's own.
    code = ('import sys; from svg_mppi_ros.physics import planar; '
            'print("pybullet" in sys.modules)')
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                         timeout=60)
    assert out.returncode == 0 and out.stdout.strip() == 'True'
    assert 'pybullet build time' not in out.stderr + out.stdout


def test_plan_prints_json_and_draws(tmp_path, capsys):
    png = tmp_path / 'plan.png'
    rc = main(['plan', str(WORLDS / 'hallway.yaml'), '--planner', 'svg', '--json',
               '--png', str(png)])
    assert rc == 0
    result = json.loads(capsys.readouterr().out.strip().splitlines()[-1])
    assert result['path_found'] is True
    assert result['planner_time_s'] > 0.0
    assert result['waypoints'][-1] == pytest.approx([4.5, 2.0])
    assert result['path_length_m'] <= result['cost']
    assert png.read_bytes()[:8] == PNG_MAGIC


def test_plan_without_path_exits_1(capsys):
    rc = main(['plan', str(WORLDS / 'lp1.yaml'), '--planner', 'nvg', '--json'])
    assert rc == 1
    assert json.loads(capsys.readouterr().out)['path_found'] is False


def test_bad_world_exits_2_naming_the_field(tmp_path, capsys):
    bad = tmp_path / 'bad.yaml'
    bad.write_text((WORLDS / 'lp1.yaml').read_text().replace('mass: 10.0', 'mass: -10.0'))
    assert main(['plan', str(bad)]) == 2
    err = capsys.readouterr().err
    assert str(bad) in err and 'obstacles[4].mass' in err and 'greater than 0' in err


def test_scenario_writes_a_loadable_world(tmp_path):
    out = tmp_path / 'room.yaml'
    assert main(['scenario', '--seed', '3', '--out', str(out)]) == 0
    assert load_world(out).name == 'random_3'
    assert main(['check', str(out)]) == 0


def test_bench_planners_command(tmp_path, capsys):
    rc = main(['bench', 'planners', '--random', '2', '--seed', '1', '--planners', 'svg,rrt',
               '--out', str(tmp_path)])
    assert rc == 0
    out = capsys.readouterr().out
    assert '| SVG |' in out and '| RRT |' in out
    assert (tmp_path / 'summary.png').read_bytes()[:8] == PNG_MAGIC
    summary = json.loads((tmp_path / 'summary.json').read_text())
    assert set(summary['planners']) == {'svg', 'rrt'}


def test_unknown_planner_in_bench_is_refused(tmp_path):
    with pytest.raises(SystemExit, match='unknown planner'):
        main(['bench', 'planners', '--random', '1', '--planners', 'svg,prm',
              '--out', str(tmp_path)])


def test_readme_names_the_two_commands():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    assert 'make demo' in readme and 'make test' in readme
    assert 'make test' in (REPO / '.ci' / 'run').read_text(encoding='utf-8')


def test_readme_table_command_resumes_the_stored_table(tmp_path):
    # The README's Table I command must find its stored settings equal to what it would
    # run now: a setting added later has to be recorded there at the value it had. Table I
    # ran the paper's monitor alone (--preset paper): the robot's default is refused.
    from svg_mppi_ros.bench.closed_loop import _check_settings
    from svg_mppi_ros.cli import build_parser
    from svg_mppi_ros.options import run_settings
    stored = REPO / 'docs' / 'bench' / 'table1_50' / 'settings.json'
    shutil.copy(stored, tmp_path / 'settings.json')
    args = build_parser().parse_args(['bench', 'closed-loop', '--random', '50', '--seed', '0',
                                      '--workers', '2', '--no-rrt-connect',
                                      '--preset', 'paper', '--out', str(tmp_path)])
    _check_settings(tmp_path / 'settings.json', run_settings(args, 0))
    changed = build_parser().parse_args(['bench', 'closed-loop', '--random', '50',
                                         '--weights', 'contact_force.eps=1000',
                                         '--mass-estimation', 'off', '--out', str(tmp_path)])
    with pytest.raises(ValueError, match='other settings'):
        _check_settings(tmp_path / 'settings.json', run_settings(changed, 0))
    default = build_parser().parse_args(['bench', 'closed-loop', '--random', '50', '--seed',
                                         '0', '--workers', '2', '--no-rrt-connect', '--out',
                                         str(tmp_path)])
    with pytest.raises(ValueError, match='other settings'):
        _check_settings(tmp_path / 'settings.json', run_settings(default, 0))


@pytest.mark.parametrize('text, message', [
    ('contact_force.weight=-1', '>= 0'), ('speed=2', 'NAME=VALUE'),
    ('contact_force.eps=0', 'must be > 0'),
    ('force=2', 'did you mean contact_force.weight'),      # the old short names: a hint
    ('progress=2', 'did you mean progress.weight')])
def test_bad_weights_are_refused_naming_the_item(text, message, capsys):
    with pytest.raises(SystemExit) as stop:
        main(['run', str(WORLDS / 'empty.yaml'), '--weights', text])
    assert message in str(stop.value) and text in str(stop.value)


def test_weights_parse_into_cost_weights():
    from svg_mppi_ros.options import cost_weights
    weights = cost_weights('contact_force.weight=2, contact_force.eps=1000')
    assert (weights.contact_force, weights.contact_force_eps) == (2.0, 1000.0)
    assert weights.path_clearance == 1.0                        # the others at defaults


def test_no_replan_reaches_the_benchmark_settings(tmp_path):
    # The paper's baselines may have planned once (it says so of Fig. 4); the benchmark
    # can do the same, and a folder computed so records it (and refuses to resume with
    # replanning on).
    from svg_mppi_ros.bench.closed_loop import _check_settings
    from svg_mppi_ros.cli import build_parser
    from svg_mppi_ros.options import run_settings
    from svg_mppi_ros.simulation.runner import RunSettings
    parse = build_parser().parse_args
    assert RunSettings().replan is True
    plain = parse(['bench', 'closed-loop', '--random', '1', '--out', 'o'])
    once = parse(['bench', 'closed-loop', '--random', '1', '--no-replan', '--out', 'o'])
    assert run_settings(plain, 0).replan is True
    assert run_settings(once, 0).replan is False
    assert run_settings(parse(['run', 'w.yaml', '--no-replan']), 0).replan is False
    stored = tmp_path / 'settings.json'
    _check_settings(stored, run_settings(once, 0))
    assert json.loads(stored.read_text())['replan'] is False
    with pytest.raises(ValueError, match='other settings'):
        _check_settings(stored, run_settings(plain, 0))


def test_clearance_measure_reaches_the_controller_settings():
    from svg_mppi_ros.cli import build_parser
    from svg_mppi_ros.options import run_settings
    from svg_mppi_ros.mppi.optimizer import MPPI, MPPISettings
    from svg_mppi_ros.mppi.rollout import KinematicRollouts
    args = build_parser().parse_args(['run', str(WORLDS / 'empty.yaml'),
                                      '--clearance-measure', 'footprint'])
    settings = run_settings(args, 0).mppi
    assert settings.clearance_measure == 'footprint'
    critic = MPPI(settings, KinematicRollouts(settings.samples, settings.horizon)).critics[-1]
    assert critic.name == 'path_clearance' and critic.circle is False
    with pytest.raises(ValueError, match='clearance_measure'):
        MPPISettings(clearance_measure='square')
    with pytest.raises(SystemExit):
        build_parser().parse_args(['run', 'w.yaml', '--clearance-measure', 'square'])


def _parsers(parser):
    import argparse
    yield parser
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                yield from _parsers(child)


def test_every_option_says_what_it_does_and_its_default():
    from svg_mppi_ros.cli import build_parser
    for parser in _parsers(build_parser()):
        text = parser.format_help()
        for action in parser._actions:
            if not action.option_strings or action.dest in ('help', 'version'):
                continue
            assert action.help, f'{parser.prog} {action.option_strings[0]}: no help'
            if not (action.default is None or action.default is False
                    or action.default in ('', [])):
                assert 'default' in parser._get_formatter()._get_help_string(action), \
                    f'{parser.prog} {action.option_strings[0]}: no default shown'
            if action.choices:
                assert '{' + ','.join(map(str, action.choices)) + '}' in text
    from svg_mppi_ros.options import METHODS
    from svg_mppi_ros.simulation.runner import METHODS as RUNNER_METHODS
    assert set(METHODS) == set(RUNNER_METHODS)


def test_mppi_seed_and_oracle_reach_the_benchmark_settings(tmp_path, monkeypatch):
    # --mppi-seed reseeds the MPPI sampler only (the rooms and their wrong beliefs stay);
    # a folder computed with it or the oracle records them and refuses to resume without.
    import svg_mppi_ros.bench.closed_loop as closed_loop
    from svg_mppi_ros.bench.closed_loop import _check_settings
    from svg_mppi_ros.simulation.runner import believed_world
    from svg_mppi_ros.simulation.scenario import random_room
    seen = {}

    def record(jobs, settings, out, workers):
        seen['settings'] = settings
        raise SystemExit(0)
    monkeypatch.setattr(closed_loop, 'benchmark_closed_loop', record)
    with pytest.raises(SystemExit):
        main(['bench', 'closed-loop', '--random', '2', '--seed', '5', '--mppi-seed', '3',
              '--belief-noise', '0.5', '--believe-truth', '--out', str(tmp_path / 'o')])
    settings = seen['settings']
    assert (settings.seed, settings.mppi.seed, settings.believe_truth) == (0, 3, True)
    plain = replace(settings, mppi=replace(settings.mppi, seed=0), believe_truth=False)
    world = random_room(5)
    assert believed_world(world, plain) == believed_world(
        world, replace(plain, mppi=settings.mppi))           # the same wrong beliefs
    stored = tmp_path / 'settings.json'
    _check_settings(stored, settings)
    assert json.loads(stored.read_text())['believe_truth'] is True
    with pytest.raises(ValueError, match='other settings'):
        _check_settings(stored, plain)


def test_run_and_bench_learn_masses_and_explore_unless_told_off():
    # Measured better (docs/experiments/estimation.md): on by default, as on the robot;
    # the paper preset is the monitor alone, as Table I ran.
    from svg_mppi_ros.cli import build_parser
    from svg_mppi_ros.options import run_settings
    from svg_mppi_ros.simulation.runner import RunSettings
    parse = build_parser().parse_args
    for argv in (['run', 'w.yaml'], ['bench', 'closed-loop', '--random', '1', '--out', 'o']):
        on = run_settings(parse(argv), 0)
        assert (on.mass_estimation, on.explore_probability) == (True, 0.2)
        off = run_settings(parse([*argv, '--mass-estimation', 'off', '--explore', '0']), 0)
        assert (off.mass_estimation, off.explore_probability) == (False, 0.0)
    assert (RunSettings().mass_estimation, RunSettings().explore_probability) == (True, 0.2)
    paper = run_settings(parse(['run', 'w.yaml', '--preset', 'paper']), 0)
    assert (paper.mass_estimation, paper.explore_probability) == (False, 0.0)
    assert paper == replace(run_settings(parse(['run', 'w.yaml']), 0), mass_estimation=False,
                            explore_probability=0.0)
