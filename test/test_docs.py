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
"""Every command in the README and docs parses, the fast ones run; links lead somewhere."""

import glob
import json
from pathlib import Path
import re
import shlex

from conftest import REPO
import pytest
from svg_mppi_ros.cli import build_parser, main

PAGES = [REPO / 'README.md', *sorted((REPO / 'docs').rglob('*.md'))]
FENCE = re.compile(r'```(?:bash|sh)\n(.*?)```', re.S)
LAUNCH_ARGUMENT = re.compile(r"^\s+\('(\w+)', ", re.M)


def shell_commands(page: Path) -> list[tuple[int, str]]:
    """Return (line, command) for every command in the page's bash blocks."""
    text = page.read_text(encoding='utf-8')
    found = []
    for block in FENCE.finditer(text):
        first = text.count('\n', 0, block.start(1)) + 1
        joined = block.group(1).replace('\\\n', ' ')
        for k, line in enumerate(joined.splitlines()):
            line = line.split(' #')[0].strip()
            if line and not line.startswith('#'):
                found.append((first + k, line))
    return found


def commands(tool: str) -> list[tuple[str, int, str]]:
    out = []
    for page in PAGES:
        for line, command in shell_commands(page):
            for part in re.split(r'&&|;|\|', command):
                words = part.split()
                # `PIP_...=1 rosdep ...`, `sudo ...`: the tool is the first other word.
                while words and ('=' in words[0] or words[0] == 'sudo'):
                    words.pop(0)
                if words and words[0] == tool:
                    out.append((f'{page.relative_to(REPO)}:{line}', line, ' '.join(words)))
    return out


def _id(case):
    return case[0]


def test_the_pages_hold_commands():
    assert len(commands('svg-mppi')) >= 15
    assert commands('ros2') and commands('make')


@pytest.mark.parametrize('case', commands('svg-mppi'), ids=_id)
def test_every_svg_mppi_command_parses(case):
    where, _, command = case
    args = shlex.split(command)[1:]
    try:
        build_parser().parse_args(args)
    except SystemExit as error:
        pytest.fail(f'{where}: `{command}` does not parse (exit {error.code})')


#: The commands that take seconds on the shipped worlds: they run, not only parse.
FAST = ('check', 'plan')


def fast_commands() -> list[tuple[str, int, str]]:
    return [c for c in commands('svg-mppi') if shlex.split(c[2])[1] in FAST]


def test_the_pages_hold_fast_commands_to_run():
    assert {shlex.split(c[2])[1] for c in fast_commands()} == set(FAST)


@pytest.mark.parametrize('case', fast_commands(), ids=_id)
def test_every_check_and_plan_command_runs_as_written(case, tmp_path, monkeypatch, capsys):
    # Run from a scratch folder, the paths in the command read from the repository (as a
    # user's shell in a clone would) and its output files (--png) written here.
    where, _, command = case
    args = []
    for word in shlex.split(command)[1:]:
        matches = sorted(glob.glob(str(REPO / word)))
        args += matches if matches and not word.startswith('-') else [word]
    monkeypatch.chdir(tmp_path)
    code = main(args)
    out = capsys.readouterr().out
    assert code == 0, f'{where}: `{command}` exited {code}'
    if '--json' in args:
        assert json.loads(out), f'{where}: --json printed no JSON'
    if '--png' in args:
        png = tmp_path / args[args.index('--png') + 1]
        assert png.read_bytes()[:8] == b'\x89PNG\r\n\x1a\n', f'{where}: no PNG written'


@pytest.mark.parametrize('case', commands('make'), ids=_id)
def test_every_make_target_exists(case):
    where, _, command = case
    makefile = (REPO / 'Makefile').read_text(encoding='utf-8')
    for target in shlex.split(command)[1:]:
        if '=' not in target and not target.startswith('-'):
            assert re.search(rf'^{re.escape(target)}:', makefile, re.M), \
                f'{where}: no make target {target}'


@pytest.mark.parametrize('case', commands('ros2'), ids=_id)
def test_every_ros2_command_names_what_the_package_has(case):
    where, _, command = case
    words = command.split()
    declared = set(LAUNCH_ARGUMENT.findall(
        (REPO / 'launch' / 'svg_mppi.launch.py').read_text(encoding='utf-8')))
    setup = (REPO / 'setup.py').read_text(encoding='utf-8')
    if words[1] == 'launch':
        assert words[2] == 'svg_mppi_ros', where
        assert (REPO / 'launch' / words[3]).is_file(), f'{where}: no launch/{words[3]}'
        for word in words[4:]:
            name = word.split(':=')[0]
            assert ':=' in word and name in declared, \
                f'{where}: launch argument {name} is not declared'
    elif words[1] == 'run':
        assert words[2] == 'svg_mppi_ros', where
        assert f"'{words[3]} = svg_mppi_ros." in setup, f'{where}: no executable {words[3]}'


def test_relative_links_lead_to_files():
    link = re.compile(r'\]\(([^)#\s]+)(?:#[^)]*)?\)')
    for page in PAGES:
        for target in link.findall(page.read_text(encoding='utf-8')):
            if '://' in target:
                continue
            assert (page.parent / target).exists(), f'{page.relative_to(REPO)}: {target}'


def test_no_page_points_where_users_cannot_follow():
    # Users have the repository, not the folders around it where it was developed.
    for page in [*PAGES, *(REPO / 'svg_mppi_ros').rglob('*.py'), *(REPO / 'config').rglob('*')]:
        if page.is_file():
            text = page.read_text(encoding='utf-8', errors='replace')
            for banned in ('../shared', 'PHYSICS.md', 'DESIGN.md', 'STYLE.md'):
                assert banned not in text, f'{page.relative_to(REPO)} mentions {banned}'


def test_the_readme_is_a_manual():
    readme = (REPO / 'README.md').read_text(encoding='utf-8')
    assert len(readme.splitlines()) <= 250
    assert not re.search(r'\b[Ii]ssue \d', readme)
    for section in ('Quick start', 'real Dingo', 'parameters', 'World files', 'Python API',
                    'Results', 'Layout', 'Development'):
        assert section in readme, section


def test_the_readme_table_is_generated_from_its_folders():
    # The README's Table I is protocols_table() of the two stored 55-room folders,
    # recomputed from their rows, and each folder records the commits and versions it
    # came from.
    import json
    from svg_mppi_ros.bench.tables import folder_summary, protocols_table
    folders = [REPO / 'docs' / 'bench' / name
               for name in ('table1_55_physical', 'table1_55_paper')]
    summaries = [folder_summary(folder) for folder in folders]
    assert [s['protocol'] for s in summaries] == ['physical', 'paper']
    assert all(s['rooms'] == 55 for s in summaries)
    assert protocols_table(summaries) in (REPO / 'README.md').read_text(encoding='utf-8')
    for folder in folders:
        provenance = json.loads((folder / 'provenance.json').read_text())
        assert provenance['runs']
        assert all(r['commit'] and r['versions'].get('pybullet') for r in provenance['runs'])
