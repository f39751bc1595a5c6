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
"""Table I benchmark: statistics by hand, and resuming after an interruption."""

import json
import math
from pathlib import Path
import re
import subprocess
import sys
import time

from conftest import children, REPO, WORLDS
import pytest
from svg_mppi_ros.bench.closed_loop import benchmark_closed_loop, Job, settings_for
from svg_mppi_ros.bench.results import read_results
from svg_mppi_ros.bench.tables import markdown_tables, summarise

HEADER = ('world,method,path_found,planner_time_s,reached,exec_time_s,cumulative_force_kN,'
          'replans,reason,pushes\n')


def test_summary_against_a_hand_computed_csv(tmp_path):
    csv = tmp_path / 'results.csv'
    csv.write_text(HEADER
                   + 'a,svg-mppi,True,0.01,True,100.0,10.0,0,goal reached,{}\n'
                   + 'b,svg-mppi,True,0.03,True,120.0,30.0,1,goal reached,{}\n'
                   + 'c,svg-mppi,True,0.02,False,300.0,99.0,2,timeout,{}\n'
                   + 'd,svg-mppi,False,0.02,False,0.0,0.0,0,no path,{}\n'
                   + 'a,nvg-mppi,False,0.001,False,0.0,0.0,0,no path,{}\n', encoding='utf-8')
    table = summarise(read_results(csv), ['svg-mppi', 'nvg-mppi'])['methods']
    svg = table['svg-mppi']
    assert svg['n'] == 4
    assert svg['path_success_rate'] == pytest.approx(0.75)
    assert svg['exec_success_rate'] == pytest.approx(0.5)
    # Time and force over the two successful runs: mean 110 s, sd 14.14, se 10.
    assert svg['exec_time_mean_s'] == pytest.approx(110.0)
    assert svg['exec_time_se_s'] == pytest.approx(10.0)
    assert svg['force_kN_mean'] == pytest.approx(20.0)
    assert svg['force_kN_se'] == pytest.approx(10.0)
    assert svg['planner_time_mean_s'] == pytest.approx(0.02)
    assert svg['failures'] == {'timeout': 1, 'no path': 1}
    assert math.isnan(table['nvg-mppi']['exec_time_mean_s'])
    text = markdown_tables({'methods': table})
    assert '| SVG | 75.0 | 0.0200 ± 0.0041 |' in text
    assert '| SVG-MPPI | 50.0 | 110.0 ± 10.0 | 20.0 ± 10.0 | 4 |' in text


def test_interrupted_benchmark_resumes_without_losing_runs(tmp_path):
    empty = str(WORLDS / 'empty.yaml')
    jobs = [Job('empty', 'svg-mppi', path=empty), Job('empty', 'nvg-mppi', path=empty)]
    # A run that finished before the kill (kept as is), and a row cut short by it.
    (tmp_path / 'results.csv').write_text(
        HEADER + 'empty,svg-mppi,True,0.5,True,42.0,1.5,0,goal reached,{}\n'
        + 'empty,nvg-mppi,True,0.0', encoding='utf-8')
    settings = settings_for(samples=8, timeout_s=40.0, tau_replan=30.0)
    summary = benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)
    rows = read_results(tmp_path / 'results.csv')
    assert len(rows) == 2
    kept = next(r for r in rows if r['method'] == 'svg-mppi')
    assert kept['exec_time_s'] == 42.0                      # not recomputed
    redone = next(r for r in rows if r['method'] == 'nvg-mppi')
    assert redone['reached'] and redone['exec_time_s'] < 40.0
    stored = json.loads((tmp_path / 'summary.json').read_text(encoding='utf-8'))
    assert stored == json.loads(json.dumps(summary).replace('NaN', 'null'))
    assert stored['methods']['svg-mppi']['exec_time_mean_s'] == 42.0
    # Started again with everything done, it computes nothing new.
    again = benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)
    assert again == summary


# ---------------------------------------------------------------------------------------
# Results are never lost or corrupted (issue 19).

ROW_A = 'a,svg-mppi,True,0.5,True,42.0,1.5,0,goal reached,{}\n'
ROW_B = 'b,svg-mppi,True,0.5,False,60.0,2.5,1,stuck,"{""box"": 0.3}"\n'


def test_a_cut_header_loses_no_finished_row(tmp_path):
    path = tmp_path / 'results.csv'
    path.write_text('world,method,path_fou\n' + ROW_A + ROW_B, encoding='utf-8')
    problems = []
    rows = read_results(path, problems)
    assert [r['world'] for r in rows] == ['a', 'b']
    assert rows[1]['pushes'] == '{"box": 0.3}'
    assert problems == ['line 1: a damaged header; rewritten']


@pytest.mark.parametrize('cut', [
    'b,svg-mppi,True,0.5,False,60.0,2.5,1,stuck,"{""box"": 0.',       # inside the JSON
    'b,svg-mppi,True,0.5,False,60.0,2.5,1,stu',                         # a field short
    'b,svg-mppi,True,0.5,Fa',                                           # inside a flag
    'b,svg-mppi,True,0.5,False,60.0,2.5,1,stuck,{}garbage\x00',         # garbage
])
def test_a_row_cut_by_a_kill_is_dropped_and_reported(tmp_path, cut):
    path = tmp_path / 'results.csv'
    path.write_text(HEADER + ROW_A + cut, encoding='utf-8')
    problems = []
    rows = read_results(path, problems)
    assert [r['world'] for r in rows] == ['a']
    assert len(problems) == 1 and problems[0].startswith('line 3: not a whole row')


def test_a_duplicated_row_counts_once(tmp_path):
    path = tmp_path / 'results.csv'
    path.write_text(HEADER + ROW_A + ROW_B + ROW_A, encoding='utf-8')
    problems = []
    rows = read_results(path, problems)
    assert len(rows) == 2
    assert problems == ['line 4: a svg-mppi again; kept once']
    table = summarise(rows, ['svg-mppi'])['methods']['svg-mppi']
    assert table['n'] == 2 and table['exec_success_rate'] == 0.5


def test_two_benchmarks_on_one_folder_refuse_instead_of_interleaving(tmp_path):
    from svg_mppi_ros.bench.closed_loop import FolderLock
    jobs = [Job('empty', 'svg-mppi', path=str(WORLDS / 'empty.yaml'))]
    settings = settings_for(samples=8, timeout_s=40.0, tau_replan=30.0)
    with FolderLock(tmp_path):
        with pytest.raises(RuntimeError, match='another benchmark .* is writing'):
            benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)
    # Released: it runs now.
    assert benchmark_closed_loop(jobs, settings, tmp_path, workers=1, show_progress=False)


def _alive(pid):
    try:
        state = Path(f'/proc/{pid}/stat').read_text().rsplit(')', 1)[1].split()[0]
    except OSError:
        return False
    return state != 'Z'


def test_a_sigkilled_benchmark_leaves_no_worker_and_resumes_with_each_row_once(tmp_path):
    # Two quick runs (an empty room) to finish before the kill, then two dense rooms
    # (about 10 s each) the workers are in when it comes.
    worlds = tmp_path / 'worlds'
    worlds.mkdir()
    dense = REPO / 'docs' / 'bench' / 'graph' / 'random_3.yaml'
    quick = WORLDS / 'empty.yaml'
    for k, (source, name) in enumerate([(quick, 'empty'), (quick, 'empty'),
                                        (dense, 'random_3'), (dense, 'random_3')]):
        text = source.read_text(encoding='utf-8')
        text = re.sub(r'^name: .*$', f'name: {name}_{k}', text, count=1, flags=re.M)
        (worlds / f'{k}.yaml').write_text(text, encoding='utf-8')
    out = tmp_path / 'out'
    cmd = [sys.executable, '-m', 'svg_mppi_ros.cli', 'bench', 'closed-loop', '--worlds',
           str(worlds), '--methods', 'svg-mppi', '--workers', '2', '--samples', '8',
           '--timeout', '30', '--out', str(out)]
    proc = subprocess.Popen(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                            start_new_session=True)
    results = out / 'results.csv'
    deadline = time.monotonic() + 300
    while time.monotonic() < deadline and proc.poll() is None:
        if results.exists() and len(read_results(results)) >= 2:
            break
        time.sleep(0.2)
    assert proc.poll() is None, 'the benchmark ended before it could be killed'
    workers = children(proc.pid)
    assert workers, 'no workers seen'
    before = read_results(results)
    proc.kill()                                              # SIGKILL, mid-run
    proc.wait(10)
    gone_by = time.monotonic() + 5.0
    while time.monotonic() < gone_by and any(_alive(w) for w in workers):
        time.sleep(0.1)
    assert not any(_alive(w) for w in workers), 'workers outlived the benchmark by 5 s'
    done = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    rows = read_results(results)
    keys = [(r['world'], r['method']) for r in rows]
    assert len(keys) == 4 and len(set(keys)) == 4
    for row in before:                                       # finished rows kept as they were
        assert row in rows


def test_every_benchmark_folder_records_command_commit_and_versions(tmp_path, capsys):
    import numpy
    import pybullet  # noqa: F401
    from importlib import metadata
    from svg_mppi_ros import cli
    out = tmp_path / 'out'
    argv = ['bench', 'closed-loop', '--worlds', str(tmp_path / 'worlds'), '--methods',
            'svg-mppi', '--workers', '1', '--samples', '8', '--timeout', '20', '--out', str(out)]
    (tmp_path / 'worlds').mkdir()
    (tmp_path / 'worlds' / 'empty.yaml').write_text(
        (WORLDS / 'empty.yaml').read_text(encoding='utf-8'), encoding='utf-8')
    assert cli.main(argv) == 0
    assert cli.main(argv) == 0                                  # resumed: a second entry
    runs = json.loads((out / 'provenance.json').read_text(encoding='utf-8'))['runs']
    assert len(runs) == 2
    assert runs[0]['command'] == 'svg-mppi ' + ' '.join(argv)
    assert re.fullmatch(r'[0-9a-f]{40}(-dirty)?', runs[0]['commit'])
    assert runs[0]['versions']['numpy'] == numpy.__version__
    assert runs[0]['versions']['pybullet'] == metadata.version('pybullet')


def test_estimation_summary_counts_marks_and_calibration_by_hand():
    from svg_mppi_ros.bench.tables import estimation_table, summarise
    base = {'method': 'svg-mppi', 'path_found': True, 'planner_time_s': 0.01,
            'exec_time_s': 10.0, 'cumulative_force_kN': 1.0, 'replans': 1, 'reason': 'x',
            'pushes': '{}', 'force_all_kN': 1.0, 'force_paper_kN': 1.0,
            'box_displacement_m': 1.0}
    rows = [
        dict(base, world='a', reached=True, update_ms_p95=50.0, estimation_ms_p95=5.0,
             recognised_s=json.dumps({'b1': 0.5, 'b2': None}),
             # pushed 1 s, 400 kg inside [80, 900]; pushed 0.5 s, 10 kg outside [12, 20];
             # only brushed (0.08 s), 400 kg outside [4, 40]: not a pushed box.
             beliefs=json.dumps({'b1': [400.0, 300.0, 80.0, 900.0, 1.0, 1.0],
                                 'b3': [10.0, 15.0, 12.0, 20.0, 0.0, 0.5],
                                 'b4': [400.0, 10.0, 4.0, 40.0, 0.0, 0.08]})),
        dict(base, world='b', reached=False, replans=3, update_ms_p95=70.0,
             estimation_ms_p95=9.0, recognised_s=json.dumps({'b5': 7.5}),
             beliefs=json.dumps({'b6': [20.0, 18.0, 10.0, 25.0, 0.0, 2.0]})),
    ]
    r = summarise(rows, ['svg-mppi'])['methods']['svg-mppi']
    assert r['heavy_touched'] == 3 and r['heavy_unrecognised'] == 1
    assert r['recognised_median_s'] == pytest.approx(4.0)       # median of 0.5 and 7.5
    assert r['recognised_within_5s'] == 1
    assert r['pushed_boxes'] == 3 and r['coverage'] == pytest.approx(2 / 3)
    assert r['replayed_boxes'] == 4 and r['coverage_replayed'] == pytest.approx(2 / 4)
    assert r['replans_mean'] == pytest.approx(2.0)
    assert r['update_ms_p95'] == pytest.approx(60.0) and r['estimation_ms_p95'] == 7.0
    table = estimation_table({'on': summarise(rows, ['svg-mppi'])})
    assert '| on | 50.0 |' in table and '66.7 (3 boxes)' in table


def test_folders_stored_before_the_estimator_still_resume_and_refuse_it(tmp_path):
    from dataclasses import asdict, replace
    from svg_mppi_ros.bench.closed_loop import _check_settings
    from svg_mppi_ros.simulation.runs import preset
    from svg_mppi_ros.text import finite_json
    paper = preset('paper')                            # what ran before the estimator
    old = finite_json(asdict(paper))
    for key in ('mass_estimation', 'estimation', 'vicon_noise', 'replan_hysteresis',
                'belief_noise', 'immovable_fraction', 'explore_probability'):
        del old[key]                                   # as settings.json was written then
    old['monitor']['mass_threshold'] = 30.0            # a field then, the planner's now
    path = tmp_path / 'settings.json'
    path.write_text(json.dumps(old), encoding='utf-8')
    _check_settings(path, paper)                       # resumes
    _check_settings(path, replace(paper, estimation=replace(paper.estimation,
                                                            points=8)))   # idle without it
    for other in (replace(paper, mass_estimation=True), replace(paper, belief_noise=0.5),
                  preset('robot')):
        with pytest.raises(ValueError, match='other settings'):
            _check_settings(path, other)


def test_protocol_table_and_the_paired_force_by_hand(tmp_path):
    from svg_mppi_ros.bench.tables import folder_summary, paired, protocols_table
    base = {'path_found': True, 'planner_time_s': 0.01, 'replans': 0, 'reason': 'goal reached',
            'pushes': '{}', 'force_all_kN': 1.0}
    rows = [
        # a: both reach; SVG 20 kN on the robot against BVG 40 (ratio 0.5).
        dict(base, world='a', method='svg-mppi', reached=True, exec_time_s=10.0,
             cumulative_force_kN=20.0, force_paper_kN=5.0, box_displacement_m=2.0),
        dict(base, world='a', method='bvg-mppi', reached=True, exec_time_s=30.0,
             cumulative_force_kN=40.0, force_paper_kN=8.0, box_displacement_m=1.0),
        # b: both reach; SVG 30 against BVG 20 (ratio 1.5).
        dict(base, world='b', method='svg-mppi', reached=True, exec_time_s=20.0,
             cumulative_force_kN=30.0, force_paper_kN=4.0, box_displacement_m=3.0),
        dict(base, world='b', method='bvg-mppi', reached=True, exec_time_s=50.0,
             cumulative_force_kN=20.0, force_paper_kN=9.0, box_displacement_m=1.0),
        # c: only SVG reaches; d: only SVG has finished (not a pair).
        dict(base, world='c', method='svg-mppi', reached=True, exec_time_s=40.0,
             cumulative_force_kN=10.0, force_paper_kN=3.0, box_displacement_m=5.0),
        dict(base, world='c', method='bvg-mppi', reached=False, exec_time_s=300.0,
             cumulative_force_kN=90.0, force_paper_kN=9.0, box_displacement_m=1.0,
             reason='timeout'),
        dict(base, world='d', method='svg-mppi', reached=True, exec_time_s=5.0,
             cumulative_force_kN=1.0, force_paper_kN=1.0, box_displacement_m=1.0),
    ]
    pair = paired(rows, 'svg-mppi', 'bvg-mppi')
    assert pair['rooms_finished'] == 3 and pair['rooms_both_reached'] == 2
    assert pair['first_reached'] == 3 and pair['second_reached'] == 2
    assert pair['first_time_mean_s'] == pytest.approx(15.0)
    assert pair['second_time_mean_s'] == pytest.approx(40.0)
    assert pair['first_force_mean_kN'] == pytest.approx(25.0)
    assert pair['second_force_mean_kN'] == pytest.approx(30.0)
    assert pair['force_ratio_median'] == pytest.approx(1.0)      # median of 0.5 and 1.5
    assert pair['first_less_force'] == 1
    # The authors' measure: 5 against 8 and 4 against 9.
    assert paired(rows, 'svg-mppi', 'bvg-mppi', 'force_paper_kN')['first_less_force'] == 2

    fields = ('world,method,path_found,planner_time_s,reached,exec_time_s,'
              'cumulative_force_kN,replans,reason,pushes,force_all_kN,force_paper_kN,'
              'box_displacement_m')
    folder = tmp_path / 'paper'
    folder.mkdir()
    lines = [fields] + [','.join(str(r[f]) for f in fields.split(',')) for r in rows]
    (folder / 'results.csv').write_text('\n'.join(lines) + '\n', encoding='utf-8')
    (folder / 'settings.json').write_text(json.dumps({'protocol': 'paper'}))
    summary = folder_summary(folder)
    assert summary['protocol'] == 'paper' and summary['rooms'] == 4
    assert list(summary['methods']) == ['bvg-mppi', 'svg-mppi']     # Table I's order
    svg = summary['methods']['svg-mppi']
    # Under the authors' protocol the force is theirs: (5 + 4 + 3 + 1) / 4.
    assert svg['force_kN_mean'] == pytest.approx(3.25)
    # On the robot over box-metres: (20 + 30 + 10 + 1) / (2 + 3 + 5 + 1).
    assert svg['force_per_box_metre_kN'] == pytest.approx(61 / 11)
    table = protocols_table([summary])
    assert ("| SVG-MPPI | ours, the authors' protocol | 100.0 | 0.010 | 100.0 | 18.8 | 3.2 | "
            '15.2 | 1.0 | 5.5 | 4 |') in table
    assert '| SVG-MPPI | paper, Table I (GPU) | 98.2 | 0.196 | 54.5 | 120.0 | 97.0 |' in table
    with pytest.raises(ValueError, match='no finished runs'):
        folder_summary(tmp_path)


def test_a_commit_is_dirty_only_for_changes_outside_docs(tmp_path):
    # A resumed benchmark rewrites its own tracked results.csv: that is no local change
    # to what it computes. A change to the code is.
    if subprocess.run(['git', '-C', str(REPO), 'rev-parse', 'HEAD'],
                      capture_output=True).returncode != 0:
        pytest.skip('not a git checkout')
    clone = tmp_path / 'clone'
    subprocess.run(['git', 'clone', '-q', '--depth', '1', f'file://{REPO}', str(clone)],
                   check=True)
    probe = ('import sys; sys.path.insert(0, "."); '
             'from svg_mppi_ros.bench.provenance import provenance; '
             'print(provenance(["x"])["commit"])')

    def commit():
        return subprocess.run([sys.executable, '-c', probe], cwd=clone, check=True,
                              capture_output=True, text=True).stdout.strip()
    assert not commit().endswith('-dirty')
    with open(clone / 'docs' / 'benchmarks.md', 'a', encoding='utf-8') as stream:
        stream.write('\nrows written by a running benchmark\n')
    assert not commit().endswith('-dirty')
    with open(clone / 'svg_mppi_ros' / 'text.py', 'a', encoding='utf-8') as stream:
        stream.write('\n# a local change to the code\n')
    assert commit().endswith('-dirty')
