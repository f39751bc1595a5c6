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
Fuzzed world files: every damaged file is refused with one line naming file and field.

Structure-aware: a valid world document is damaged where a person or a tool would damage
it (a field deleted, added, retyped, made NaN, infinite, negative or huge; names and
topics duplicated or mangled; the goal moved into a box; boxes moved onto each other),
written as YAML and loaded. Also raw bytes and text, and hand-made YAML bombs. Whatever
comes in, `load_world` returns a World or raises WorldFileError (never anything else,
never for long), and `svg-mppi check` / `plan` exit with 0, 1 or 2 and, on 2, print one
line that names the file.

The suite runs FUZZ_EXAMPLES (default 150) examples per strategy, derandomised so that
every machine runs the same ones; docs/reliability.md gives the command that runs 10 000.
"""

from contextlib import redirect_stderr, redirect_stdout
import copy
import io
import math
import os
import time

from conftest import corridor
from hypothesis import event, given, HealthCheck, settings, strategies as st
import pytest
from svg_mppi_ros import cli
from svg_mppi_ros.world import load_world, World, WorldFileError
import yaml

EXAMPLES = int(os.environ.get('FUZZ_EXAMPLES', '150'))
FUZZ = settings(max_examples=EXAMPLES, deadline=None, database=None,
                derandomize=os.environ.get('FUZZ_SEED') is None,
                suppress_health_check=[HealthCheck.function_scoped_fixture,
                                       HealthCheck.too_slow])
SECONDS = 5.0          # the most a load (or a check) of one file may take
SLOWEST = {'load': 0.0, 'check': 0.0, 'plan': 0.0}   # printed at the end of the module


@pytest.fixture(scope='module', autouse=True)
def print_the_slowest():
    yield
    print('slowest: ' + ', '.join(f'{k} {v:.3f} s' for k, v in SLOWEST.items()))


WEIRD = st.one_of(
    st.none(), st.booleans(), st.integers(-10, 10), st.integers(10 ** 20, 10 ** 400),
    st.floats(allow_nan=True, allow_infinity=True),
    st.sampled_from([0, -1, 1e300, -1e300, 1e-300, math.nan, math.inf, -math.inf, 1e12]),
    st.text(max_size=20), st.sampled_from(['', ' ', 'x' * 100_000, 'not a topic!!', '/a//b',
                                           '/1abc', '\u00e9\u00e8', '\x07bell', '~/x']),
    st.lists(st.floats(allow_nan=True), max_size=5), st.just({}), st.just([]),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
)


def base_doc():
    return corridor([
        {'name': 'light', 'size': [0.6, 0.8, 0.5], 'pose': [3.0, 0.5, 0.0], 'mass': 8.0,
         'friction': 0.5},
        {'name': 'heavy', 'size': [0.6, 0.8, 0.5], 'pose': [3.0, 1.5, 0.2], 'mass': 40.0,
         'topic': '/vicon/heavy/heavy'},
    ])


def paths(doc, prefix=()):
    """Every (path, value) in the document, containers included."""
    yield prefix, doc
    if isinstance(doc, dict):
        for key, value in doc.items():
            yield from paths(value, prefix + (key,))
    elif isinstance(doc, list):
        for k, value in enumerate(doc):
            yield from paths(value, prefix + (k,))


def put(doc, path, value):
    target = doc
    for key in path[:-1]:
        target = target[key]
    target[path[-1]] = value


def delete(doc, path):
    target = doc
    for key in path[:-1]:
        target = target[key]
    del target[path[-1]]


@st.composite
def damaged_docs(draw):
    """Draw a valid document with one to three damages of the kinds people and tools make."""
    doc = base_doc()
    for _ in range(draw(st.integers(1, 3))):
        spots = [p for p, _ in paths(doc) if p]
        if not spots:
            break
        path = draw(st.sampled_from(spots))
        kind = draw(st.sampled_from(['replace'] * 4 + ['delete'] * 2 + [
            'add', 'duplicate', 'goal_in_box', 'overlap', 'scale', 'top']))
        try:
            if kind == 'replace':
                put(doc, path, draw(WEIRD))
            elif kind == 'delete':
                delete(doc, path)
            elif kind == 'add':
                container = doc
                for key in path[:-1]:
                    container = container[key]
                if isinstance(container, dict):
                    container[draw(st.sampled_from(['extra', 'mas', 'Pose', 'true_mass']))] = \
                        draw(WEIRD)
                elif isinstance(container, list):
                    container.append(draw(WEIRD))
            elif kind == 'duplicate':
                boxes = doc.get('obstacles')
                if isinstance(boxes, list) and boxes:
                    boxes.append(copy.deepcopy(draw(st.sampled_from(boxes))))
            elif kind == 'goal_in_box':
                doc['goal'] = [3.0, draw(st.sampled_from([0.5, 1.5, -0.05, 2.05]))]
            elif kind == 'overlap':
                boxes = doc.get('obstacles')
                if isinstance(boxes, list) and len(boxes) > 5 and isinstance(boxes[5], dict):
                    boxes[5]['pose'] = [3.0, draw(st.floats(0.4, 1.6)), 0.0]
            elif kind == 'scale':
                value = draw(st.sampled_from([-1.0, 0.0, 1e6, 1e300, -1e-9]))
                old = dict(paths(doc)).get(path)
                if isinstance(old, (int, float)) and not isinstance(old, bool):
                    put(doc, path, old * value)
            else:
                doc = draw(WEIRD)
        except (KeyError, IndexError, TypeError, AttributeError, OverflowError):
            pass
    return doc


def assert_refused_in_one_line(path, load=load_world, tell=lambda outcome: None):
    """
    Load ``path``: a World, or WorldFileError naming the file; bounded time.

    :param tell: told the outcome (hypothesis's ``event`` in the fuzzed tests).
    """
    t0 = time.perf_counter()
    try:
        world = load(path)
    except WorldFileError as error:
        message = str(error)
        assert message.startswith(str(path) + ':'), message
        assert '\n' not in message and len(message) < 400, message[:500]
        tell('refused: ' + (error.field_path.split('.')[0].split('[')[0] or 'the file'))
        world = None
    else:
        tell('loaded')
    seconds = time.perf_counter() - t0
    SLOWEST['load'] = max(SLOWEST['load'], seconds)
    assert seconds < SECONDS
    return world


def run_cli(*argv):
    out, err = io.StringIO(), io.StringIO()
    t0 = time.perf_counter()
    with redirect_stdout(out), redirect_stderr(err):
        code = cli.main(list(argv))
    return code, out.getvalue(), err.getvalue(), time.perf_counter() - t0


@FUZZ
@given(doc=damaged_docs())
def test_a_damaged_world_document_loads_or_is_refused_naming_file_and_field(doc, tmp_path):
    path = tmp_path / 'damaged.yaml'
    path.write_text(yaml.safe_dump(doc, allow_unicode=True), encoding='utf-8')
    world = assert_refused_in_one_line(path, tell=event)
    if world is not None:                  # what loads is a world the planner can take
        assert isinstance(world, World)
        assert all(math.isfinite(v) for o in world.obstacles for v in (*o.size, o.pose.x))


@FUZZ
@given(raw=st.one_of(st.binary(max_size=300), st.text(max_size=300).map(str.encode)))
def test_raw_bytes_are_refused_in_one_line(raw, tmp_path):
    path = tmp_path / 'raw.yaml'
    path.write_bytes(raw)
    assert assert_refused_in_one_line(path, tell=event) is None


@settings(max_examples=max(10, EXAMPLES // 10), deadline=None, database=None,
          derandomize=os.environ.get('FUZZ_SEED') is None,
          suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
@given(doc=damaged_docs())
def test_check_and_plan_exit_2_with_one_line_naming_the_file(doc, tmp_path):
    path = tmp_path / 'damaged.yaml'
    path.write_text(yaml.safe_dump(doc, allow_unicode=True), encoding='utf-8')
    for command in ('check', 'plan'):
        code, out, err, seconds = run_cli(command, str(path))
        SLOWEST[command] = max(SLOWEST[command], seconds)
        assert code in (0, 1, 2), (command, code)
        assert seconds < 30.0, (command, seconds)
        assert 'Traceback' not in err
        if code == 2:
            lines = err.strip().splitlines()
            assert len(lines) == 1 and str(path) in lines[0], err[:500]


# ---------------------------------------------------------------------------------------
# Every failure the adversarial probe found (issue 19), each a regression test.

def write(tmp_path, doc=None, text=None, raw=None):
    path = tmp_path / 'world.yaml'
    if raw is not None:
        path.write_bytes(raw)
    else:
        path.write_text(text if text is not None else yaml.safe_dump(doc), encoding='utf-8')
    return path


def refused(path):
    with pytest.raises(WorldFileError) as info:
        load_world(path)
    return info.value


def test_a_box_of_size_1e300_is_refused(tmp_path):
    doc = base_doc()
    doc['obstacles'][4]['size'] = [1e300, 0.8, 0.5]
    error = refused(write(tmp_path, doc))
    assert error.field_path == 'obstacles[4].size[0]'
    assert 'at most 12' in error.message        # twice the room's longer side (6 m)


def test_an_invalid_topic_name_is_refused(tmp_path):
    doc = base_doc()
    doc['obstacles'][5]['topic'] = 'not a topic!!'
    error = refused(write(tmp_path, doc))
    assert error.field_path == 'obstacles[5].topic'
    assert 'not a valid ROS topic name' in error.message


@pytest.mark.parametrize('topic', ['/vicon//x', '/vicon/x/', '/vicon/1box', 'a b', ''])
def test_topic_names_follow_the_ros_rules(tmp_path, topic):
    doc = base_doc()
    doc['robot']['topic'] = topic
    assert refused(write(tmp_path, doc)).field_path == 'robot.topic'


def test_a_non_utf8_file_is_refused_naming_the_file(tmp_path):
    path = write(tmp_path, raw=yaml.safe_dump(base_doc()).encode() + b'\xff\xfe name: x\n')
    error = refused(path)
    assert str(error).startswith(str(path)) and 'not UTF-8' in str(error)


def test_a_yaml_bomb_is_refused_quickly_in_a_short_line(tmp_path):
    lines = ['a0: &a0 [x, x, x, x, x, x, x, x, x, x]']
    for k in range(1, 9):
        lines.append(f'a{k}: &a{k} [' + ', '.join([f'*a{k - 1}'] * 10) + ']')
    lines.append('name: *a8')
    t0 = time.perf_counter()
    error = refused(write(tmp_path, text='\n'.join(lines) + '\n'))
    print(f'YAML bomb refused in {time.perf_counter() - t0:.3f} s')
    assert time.perf_counter() - t0 < 2.0
    assert 'expands to more than' in str(error) and len(str(error)) < 300


def test_anchors_that_do_not_explode_are_fine(tmp_path):
    doc = base_doc()
    doc['obstacles'][5]['size'] = doc['obstacles'][4]['size']       # one list, twice
    text = yaml.safe_dump(doc)
    assert '&id001' in text and '*id001' in text                     # an anchor and an alias
    world = load_world(write(tmp_path, text=text))
    assert world.obstacle('heavy').size == world.obstacle('light').size == (0.6, 0.8, 0.5)


def test_a_goal_inside_a_movable_box_is_refused(tmp_path):
    doc = base_doc()
    doc['goal'] = [3.0, 0.5]
    error = refused(write(tmp_path, doc))
    assert error.field_path == 'goal' and 'inside movable obstacles[4] (light)' in error.message


def test_a_duplicate_key_is_refused_with_its_line(tmp_path):
    text = yaml.safe_dump(base_doc(), sort_keys=False)
    text = text.replace('name: corridor\n', 'name: corridor\nname: other\n', 1)
    error = refused(write(tmp_path, text=text))
    assert "duplicate key 'name'" in str(error) and 'line 2' in str(error)


def test_overlapping_boxes_and_a_start_inside_a_box_are_refused(tmp_path):
    doc = base_doc()
    doc['obstacles'][5]['pose'] = [3.2, 0.9, 0.0]           # heavy onto light
    error = refused(write(tmp_path, doc))
    assert 'overlaps' in error.message and '(light)' in error.message
    doc = base_doc()
    doc['robot']['start'] = [3.0, 0.6, 0.0]
    assert refused(write(tmp_path, doc)).field_path == 'robot.start'


def test_a_huge_name_is_refused_and_not_echoed_whole(tmp_path):
    doc = base_doc()
    doc['obstacles'][4]['name'] = 'n' * 1_000_000
    error = refused(write(tmp_path, doc))
    assert error.field_path == 'obstacles[4].name' and len(str(error)) < 300


@pytest.mark.parametrize('field, value', [
    (('bounds', 'x'), [0.0, 1e12]), (('goal',), [1e12, 1.0]), (('robot', 'mass'), 1e9),
    (('obstacles', 4, 'mass'), 1e30), (('obstacles', 4, 'friction'), 1e6),
    (('obstacles', 4, 'pose'), [1e12, 0.5, 0.0]), (('obstacles', 4, 'pose'), [3.0, 0.5, 1e30]),
    (('robot', 'start'), [0.7, 1.0, 10 ** 400]),
])
def test_absurd_numbers_are_refused(tmp_path, field, value):
    doc = base_doc()
    put(doc, field, value)
    assert assert_refused_in_one_line(write(tmp_path, doc)) is None


@pytest.mark.parametrize('text', ['', '[[[[' * 20000, '\x00', 'a: b: c', '- 1\n- 2\n',
                                  'name: x\n---\nname: y\n'])
def test_empty_deep_and_broken_yaml_are_refused_in_one_line(tmp_path, text):
    assert assert_refused_in_one_line(write(tmp_path, text=text)) is None


def test_check_names_the_file_on_a_binary_world(tmp_path):
    path = write(tmp_path, raw=bytes(range(256)))
    code, _, err, _ = run_cli('check', str(path))
    assert code == 2 and err.count('\n') == 1 and str(path) in err
