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
"""World files: loading, saving and the errors a bad file gives."""

import copy
import math

from conftest import corridor, WORLDS
import pytest
from svg_mppi_ros.world import load_world, parse_world, save_world, WorldFileError

SHIPPED = sorted(WORLDS.glob('*.yaml'))


def base_doc():
    return corridor([{'name': 'box', 'size': [0.6, 1.2, 0.5], 'pose': [3.0, 1.0, 0.3],
                      'mass': 10.0, 'true_mass': 12.0, 'friction': 0.5}])


def test_shipped_worlds_exist():
    names = {p.stem for p in SHIPPED}
    assert {'empty', 'hallway', 'lp1', 'lp2', 'replan'} <= names


@pytest.mark.parametrize('path', SHIPPED, ids=lambda p: p.stem)
def test_shipped_worlds_load_and_round_trip(path, tmp_path):
    world = load_world(path)
    out = tmp_path / 'copy.yaml'
    save_world(world, out)
    assert load_world(out) == world


def test_hallway_has_the_papers_three_boxes():
    world = load_world(WORLDS / 'hallway.yaml')
    movable = sorted(o.mass for o in world.obstacles if not o.static)
    assert movable == [5.0, 20.0, 25.0]


def test_replan_world_hides_an_immovable_box():
    world = load_world(WORLDS / 'replan.yaml')
    box = world.obstacle('upper_box')
    assert box.mass < 30.0 <= box.true_mass
    assert box.simulated_mass == box.true_mass


def test_defaults_are_filled_in(write_world):
    world = load_world(write_world(base_doc()))
    assert world.frame_id == 'map'
    assert world.robot.topic == '/vicon/dingo'
    assert world.robot.size == (0.517, 0.517, 0.3)
    assert world.robot.mass == 17.5
    box = world.obstacle('box')
    assert box.topic == '/vicon/box'
    assert box.pose.yaw == pytest.approx(0.3)
    assert box.true_mass == 12.0 and box.mass == 10.0
    wall = world.obstacle('wall_south')
    assert wall.static and wall.mass is None and wall.friction == 0.3


def test_with_obstacle_mass_gives_a_new_world(write_world):
    world = load_world(write_world(base_doc()))
    heavy = world.with_obstacle_mass('box', 1000.0)
    assert heavy.obstacle('box').mass == 1000.0
    assert world.obstacle('box').mass == 10.0
    assert not heavy.obstacle('box').is_movable(30.0)
    with pytest.raises(KeyError):
        world.with_obstacle_mass('nope', 1.0)


def mutate(path, value):
    doc = base_doc()
    target = doc
    for key in path[:-1]:
        target = target[key]
    if value is KeyError:
        del target[path[-1]]
    else:
        target[path[-1]] = value
    return doc


BOX = ('obstacles', 4)
BAD = [
    # (mutation path, value, field named in the message, words of the message)
    (('name',), KeyError, 'name', 'missing required field'),
    (('bounds',), KeyError, 'bounds', 'missing required field'),
    (('robot', 'start'), KeyError, 'robot.start', 'missing required field'),
    (BOX + ('mass',), KeyError, 'obstacles[4].mass', 'missing required field'),
    (BOX + ('size',), 'big', 'obstacles[4].size', 'expected 3 positive numbers'),
    (BOX + ('size',), [0.6, 1.2], 'obstacles[4].size', 'expected 3 positive numbers'),
    (BOX + ('size',), [0.6, 0.0, 0.5], 'obstacles[4].size[1]', 'greater than 0'),
    (BOX + ('size',), [0.6, -1.0, 0.5], 'obstacles[4].size[1]', 'greater than 0'),
    (BOX + ('mass',), -3.0, 'obstacles[4].mass', 'greater than 0'),
    (BOX + ('mass',), 'ten', 'obstacles[4].mass', 'expected a mass in kg'),
    (BOX + ('mass',), float('nan'), 'obstacles[4].mass', 'finite'),
    (BOX + ('true_mass',), float('inf'), 'obstacles[4].true_mass', 'finite'),
    (BOX + ('pose',), [3.0, float('nan'), 0.0], 'obstacles[4].pose[1]', 'finite'),
    (BOX + ('friction',), -0.1, 'obstacles[4].friction', 'at least 0'),
    (BOX + ('static',), 'yes', 'obstacles[4].static', 'expected true or false'),
    (BOX + ('name',), 'wall_north', 'obstacles[4].name', 'duplicate name'),
    (BOX + ('name',), 'dingo', 'obstacles[4].name', 'duplicate name'),
    (BOX + ('topic',), '/vicon/dingo', 'obstacles[4].topic', 'duplicate topic'),
    (BOX + ('tru_mass',), 5.0, 'obstacles[4].tru_mass', "did you mean 'true_mass'"),
    (('robot', 'strat'), [1, 1, 0], 'robot.strat', "did you mean 'start'"),
    (('goall',), [1, 1], 'goall', "did you mean 'goal'"),
    (('goal',), [9.0, 1.0], 'goal', 'inside bounds'),
    (('robot', 'start'), [0.7, -3.0, 0.0], 'robot.start', 'inside bounds'),
    (('bounds', 'x'), [6.0, 0.0], 'bounds.x', 'min < max'),
    (('obstacles',), {'a': 1}, 'obstacles', 'expected a list'),
    (('robot', 'start'), [0.7, True, 0.0], 'robot.start[1]', 'expected a number'),
]


@pytest.mark.parametrize('path, value, field, words', BAD, ids=[b[2] + ':' + b[3] for b in BAD])
def test_bad_world_names_file_field_and_expectation(write_world, path, value, field, words):
    file = write_world(mutate(path, value), 'bad.yaml')
    with pytest.raises(WorldFileError) as info:
        load_world(file)
    message = str(info.value)
    assert message.startswith(str(file))
    assert info.value.field_path == field
    assert words in message


def test_not_yaml_and_missing_file(tmp_path):
    bad = tmp_path / 'broken.yaml'
    bad.write_text('name: [unclosed\n', encoding='utf-8')
    with pytest.raises(WorldFileError, match='not valid YAML'):
        load_world(bad)
    with pytest.raises(WorldFileError, match='cannot read'):
        load_world(tmp_path / 'absent.yaml')
    with pytest.raises(WorldFileError, match='expected a mapping'):
        parse_world([1, 2, 3], 'list.yaml')


def test_no_partial_load_keeps_input_untouched(write_world):
    doc = mutate(BOX + ('mass',), -1.0)
    before = copy.deepcopy(doc)
    with pytest.raises(WorldFileError):
        parse_world(doc, 'x.yaml')
    assert doc == before


def test_static_obstacle_may_omit_mass_but_movable_may_not():
    doc = base_doc()
    doc['obstacles'][4]['static'] = True
    del doc['obstacles'][4]['mass']
    world = parse_world(doc)
    assert world.obstacle('box').mass is None
    assert not world.obstacle('box').is_movable(30.0)
    assert math.isclose(world.obstacle('box').true_mass, 12.0)
