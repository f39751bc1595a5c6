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
"""World files: YAML in, a checked :class:`~svg_mppi_ros.world.model.World` out, and back."""

from __future__ import annotations

import difflib
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

from svg_mppi_ros.geometry import obstacle_corners, separation
from svg_mppi_ros.text import short as _short
from svg_mppi_ros.world.model import Bounds, BoxObstacle, DEFAULT_FRICTION, DINGO_MASS, \
    DINGO_SIZE, Pose2D, Robot, World
from svg_mppi_ros.world.strict_yaml import count_values, flow_depth, StrictLoader, yaml_error
import yaml

__all__ = ['FORMAT_DOC', 'load_world', 'parse_world', 'save_world', 'valid_ros_name',
           'world_to_dict', 'WorldFileError']

# What a world file may hold. A room is a lab or a building floor, not a continent: the
# limits keep a typo (1e300, a name pasted a million times, a YAML bomb) from reaching the
# planner, the physics engine or the log.
MAX_FILE_BYTES = 1 << 20
MAX_DEPTH = 50             # nesting of YAML flow collections ([ and {)
MAX_VALUES = 100_000        # scalars and containers once YAML aliases are expanded
MAX_COORDINATE = 1.0e4      # |x|, |y| of bounds, poses and goal [m]
MAX_ROOM_SIDE = 1.0e3       # [m]
MAX_HEIGHT = 10.0           # box height [m]
MAX_MASS = 1.0e4            # [kg]
MAX_FRICTION = 10.0
MAX_YAW = 100.0             # [rad]; headings are used modulo 2 pi
MAX_OBSTACLES = 500
MAX_NAME = 100              # characters of a name or frame id
MAX_TOPIC = 256
MAX_DESCRIPTION = 10_000
WALL_REACH = 1.0            # [m] how far outside the bounds an obstacle (a wall) may lie
OVERLAP_DEPTH = 0.02        # [m] boxes this far into each other are touching (or Vicon noise)

# Where every field of a world file is described, for the validator's messages.
FORMAT_DOC = 'docs/world_format.md'


class WorldFileError(ValueError):
    """A world file (or dict) breaks the schema; names file, field and what was expected."""

    def __init__(self, source: str, field_path: str, message: str) -> None:
        self.source = source
        self.field_path = field_path
        self.message = message
        where = f'{source}: {field_path}' if field_path else source
        super().__init__(f'{where}: {message}')


_TOP_KEYS = ('name', 'description', 'frame_id', 'bounds', 'goal', 'robot', 'obstacles')
_ROBOT_KEYS = ('name', 'topic', 'start', 'size', 'mass')
_OBSTACLE_KEYS = ('name', 'topic', 'size', 'pose', 'mass', 'true_mass', 'friction', 'static')
_BOUNDS_KEYS = ('x', 'y')


class _Reader:
    """Validates one document; every error names the source and the field path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> WorldFileError:
        # A field that breaks the schema: the reference of every field is one page away.
        return WorldFileError(self.source, path, f'{message} (fields: {FORMAT_DOC})')

    def mapping(self, value: Any, path: str, allowed: Sequence[str],
                required: Sequence[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path or '<top level>',
                            f'expected a mapping with keys {list(allowed)}, '
                            f'got {type(value).__name__} {_short(value)}')
        for key in value:
            if key not in allowed:
                close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else ''
                raise self.fail(_join(path, str(key)[:40]),
                                f'unknown key {_short(key, 40)}{hint} '
                                f'(expected one of {list(allowed)})')
        for key in required:
            if key not in value:
                raise self.fail(_join(path, key), 'missing required field')
        return value

    def string(self, value: Any, path: str, limit: int | None = None) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f'expected a non-empty string, got {_short(value)}')
        if limit is not None and len(value) > limit:
            raise self.fail(path, f'expected at most {limit} characters, got {len(value)}: '
                                  f'{_short(value)}')
        return value

    def name(self, value: Any, path: str) -> str:
        name = self.string(value, path, MAX_NAME)
        if not name.isprintable():
            raise self.fail(path, f'expected printable characters, got {_short(name)}')
        return name

    def topic(self, value: Any, path: str) -> str:
        topic = self.string(value, path, MAX_TOPIC)
        problem = valid_ros_name(topic)
        if problem is not None:
            raise self.fail(path, f'not a valid ROS topic name ({problem}): {_short(topic)}')
        return topic

    def number(self, value: Any, path: str, *, minimum: float | None = None,
               positive: bool = False, maximum: float | None = None,
               what: str = 'a number') -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(path, f'expected {what}, got {type(value).__name__} {_short(value)}')
        try:
            number = float(value)
        except OverflowError:            # an integer too large for a float
            number = math.inf
        if not math.isfinite(number):
            raise self.fail(path, f'expected {what} (finite), got {_short(value)}')
        if positive and number <= 0.0:
            raise self.fail(path, f'expected {what} greater than 0, got {_short(value)}')
        if minimum is not None and number < minimum:
            raise self.fail(path, f'expected {what} of at least {minimum:g}, got {_short(value)}')
        if maximum is not None and abs(number) > maximum:
            bound = f'at most {maximum:g}' if positive or minimum is not None \
                else f'within +-{maximum:g}'
            raise self.fail(path, f'expected {what} {bound}, got {_short(value)}')
        return number

    def vector(self, value: Any, path: str, length: int, what: str, *,
               positive: bool = False,
               maxima: Sequence[float | None] | None = None) -> tuple[float, ...]:
        expected = f'{length} {"positive " if positive else ""}numbers {what}'
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise self.fail(path, f'expected {expected}, got {_short(value)}')
        maxima = maxima or (None,) * length
        return tuple(self.number(v, f'{path}[{k}]', positive=positive, maximum=maxima[k],
                                 what=f'a {"positive " if positive else ""}number')
                     for k, v in enumerate(value))

    def boolean(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(path, f'expected true or false, got {_short(value)}')
        return value


def _join(path: str, key: str) -> str:
    return f'{path}.{key}' if path else key


def valid_ros_name(name: str) -> str | None:
    """
    Return why ``name`` is not a valid ROS 2 topic name, or ``None``.

    The rules of rcl's topic name validation for absolute and relative names: characters
    ``[A-Za-z0-9_/]``, no ``//``, no trailing ``/``, no token that starts with a digit.

    >>> valid_ros_name('/vicon/box_1/box_1') is None
    True
    >>> valid_ros_name('not a topic!!')
    "character ' ' is not allowed (only letters, digits, '_' and '/')"
    """
    if not name:
        return 'empty'
    if len(name) > MAX_TOPIC:
        return f'{len(name)} characters, at most {MAX_TOPIC} expected'
    for char in name:
        if not (char.isascii() and (char.isalnum() or char in '_/')):
            return f"character {char!r} is not allowed (only letters, digits, '_' and '/')"
    if '//' in name:
        return "contains '//'"
    if name != '/' and name.endswith('/'):
        return "ends with '/'"
    for token in name.split('/'):
        if token and token[0].isdigit():
            return f'token {token!r} starts with a digit'
    return None


def parse_world(data: Any, source: str = '<memory>') -> World:
    """
    Validate a world document (as loaded from YAML) and build the :class:`World`.

    :param data: the decoded YAML document.
    :param source: file name used in error messages.
    :return: the world; nothing is returned half-built.
    :raises WorldFileError: naming the file, the field and what was expected.
    """
    reader = _Reader(source)
    top = reader.mapping(data, '', _TOP_KEYS, ('name', 'bounds', 'goal', 'robot'))
    name = reader.name(top['name'], 'name')
    description = top.get('description', '')
    if not isinstance(description, str):
        raise reader.fail('description', f'expected a string, got {_short(description)}')
    if len(description) > MAX_DESCRIPTION:
        raise reader.fail('description', f'expected at most {MAX_DESCRIPTION} characters, '
                                         f'got {len(description)}')
    frame_id = reader.name(top.get('frame_id', 'map'), 'frame_id')
    if any(c.isspace() for c in frame_id):
        raise reader.fail('frame_id', f'expected a frame id without spaces, got {frame_id!r}')

    bounds_map = reader.mapping(top['bounds'], 'bounds', _BOUNDS_KEYS, _BOUNDS_KEYS)
    x_min, x_max = reader.vector(bounds_map['x'], 'bounds.x', 2, '[min, max] in metres',
                                 maxima=(MAX_COORDINATE,) * 2)
    y_min, y_max = reader.vector(bounds_map['y'], 'bounds.y', 2, '[min, max] in metres',
                                 maxima=(MAX_COORDINATE,) * 2)
    for axis, low, high in (('x', x_min, x_max), ('y', y_min, y_max)):
        if high <= low:
            raise reader.fail(f'bounds.{axis}', f'expected min < max, got [{low}, {high}]')
        if high - low > MAX_ROOM_SIDE:
            raise reader.fail(f'bounds.{axis}', f'expected a room at most {MAX_ROOM_SIDE:g} m '
                                                f'across, got {high - low:g} m')
    bounds = Bounds(x_min, x_max, y_min, y_max)

    goal = reader.vector(top['goal'], 'goal', 2, '[x, y] in metres')
    if not bounds.contains(*goal):
        raise reader.fail('goal', f'expected a point inside bounds x [{x_min}, {x_max}], '
                                  f'y [{y_min}, {y_max}], got [{goal[0]}, {goal[1]}]')

    robot = _parse_robot(reader, top['robot'], bounds)
    obstacles_raw = top.get('obstacles', [])
    if obstacles_raw is None:
        obstacles_raw = []
    if not isinstance(obstacles_raw, list):
        raise reader.fail('obstacles', f'expected a list of obstacles, got '
                                       f'{_short(obstacles_raw)}')
    if len(obstacles_raw) > MAX_OBSTACLES:
        raise reader.fail('obstacles', f'expected at most {MAX_OBSTACLES} obstacles, '
                                       f'got {len(obstacles_raw)}')
    side = max(bounds.width, bounds.height)
    obstacles = tuple(_parse_obstacle(reader, item, f'obstacles[{k}]', 2.0 * side)
                      for k, item in enumerate(obstacles_raw))

    seen: dict[str, str] = {robot.name: 'robot.name'}
    topics: dict[str, str] = {robot.topic: 'robot.topic'}
    for k, obstacle in enumerate(obstacles):
        if obstacle.name in seen:
            raise reader.fail(f'obstacles[{k}].name',
                              f'duplicate name {obstacle.name!r} (already used by '
                              f'{seen[obstacle.name]}); names must be unique')
        seen[obstacle.name] = f'obstacles[{k}].name'
        if obstacle.topic in topics:
            raise reader.fail(f'obstacles[{k}].topic',
                              f'duplicate topic {obstacle.topic!r} (already used by '
                              f'{topics[obstacle.topic]}); every body needs its own topic')
        topics[obstacle.topic] = f'obstacles[{k}].topic'

    _check_layout(reader, bounds, goal, robot, obstacles)
    return World(name=name, bounds=bounds, goal=(goal[0], goal[1]), robot=robot,
                 obstacles=obstacles, frame_id=frame_id, description=description,
                 source=source)


def _depth(a: BoxObstacle, b: BoxObstacle | Robot) -> float:
    """How far two footprints are in each other [m] (the shortest move that parts them)."""
    pose_b = b.pose if isinstance(b, BoxObstacle) else b.start
    move = separation((a.pose.x, a.pose.y, a.pose.yaw), a.size[:2],
                      (pose_b.x, pose_b.y, pose_b.yaw), b.size[:2])
    return float(math.hypot(move[0], move[1]))


def _check_layout(reader: _Reader, bounds: Bounds, goal: Sequence[float], robot: Robot,
                  obstacles: Sequence[BoxObstacle]) -> None:
    """
    Refuse a layout the robot could not start in or end in, or physics would explode.

    Every obstacle must reach to within ``WALL_REACH`` of the room (walls lie just
    outside it). No box may stand more than ``OVERLAP_DEPTH`` into the robot at its
    start, no movable box that far into another box (static boxes may overlap each
    other: walls meet at corners), and the goal may not lie inside a box (the robot
    could never stand there).
    """
    from shapely.geometry import Point, Polygon, box as rectangle
    from shapely.strtree import STRtree

    room = rectangle(bounds.x_min - WALL_REACH, bounds.y_min - WALL_REACH,
                     bounds.x_max + WALL_REACH, bounds.y_max + WALL_REACH)
    shapes = [Polygon(obstacle_corners(o)) for o in obstacles]
    for k, (obstacle, shape) in enumerate(zip(obstacles, shapes)):
        if not shape.intersects(room):
            raise reader.fail(f'obstacles[{k}].pose',
                              f'{obstacle.name} lies more than {WALL_REACH:g} m outside '
                              f'the room (bounds x '
                              f'[{bounds.x_min:g}, {bounds.x_max:g}], y [{bounds.y_min:g}, '
                              f'{bounds.y_max:g}])')
    goal_point = Point(goal[0], goal[1])
    tree = STRtree(shapes) if shapes else None
    for k, (obstacle, shape) in enumerate(zip(obstacles, shapes)):
        if _depth(obstacle, robot) > OVERLAP_DEPTH:
            raise reader.fail('robot.start', f'the robot at its start overlaps '
                                             f'obstacles[{k}] ({obstacle.name})')
        if shape.contains(goal_point):
            kind = 'static' if obstacle.static else 'movable'
            raise reader.fail('goal', f'goal ({goal[0]:g}, {goal[1]:g}) is inside {kind} '
                                      f'obstacles[{k}] ({obstacle.name}); the robot could '
                                      f'never stand there')
        if obstacle.static:
            continue
        for j in tree.query(shape):
            j = int(j)
            if j == k or (j < k and not obstacles[j].static):
                continue           # itself, or a movable pair already checked
            depth = _depth(obstacle, obstacles[j])
            if depth > OVERLAP_DEPTH:
                late, early = max(j, k), min(j, k)       # named at the one listed later
                raise reader.fail(f'obstacles[{late}].pose',
                                  f'{obstacles[late].name} overlaps obstacles[{early}] '
                                  f'({obstacles[early].name}) by {100 * depth:.0f} cm; a '
                                  f'movable box may touch another box, not stand in it')


def _default_topic(name: str) -> str:
    return '/vicon/' + ''.join(c if c.isalnum() or c == '_' else '_' for c in name)


def _parse_robot(reader: _Reader, value: Any, bounds: Bounds) -> Robot:
    robot = reader.mapping(value, 'robot', _ROBOT_KEYS, ('start',))
    name = reader.name(robot.get('name', 'dingo'), 'robot.name')
    topic = reader.topic(robot.get('topic', _default_topic(name)), 'robot.topic')
    start = reader.vector(robot['start'], 'robot.start', 3, '[x, y, yaw] (metres, radians)',
                          maxima=(MAX_COORDINATE, MAX_COORDINATE, MAX_YAW))
    if not bounds.contains(start[0], start[1]):
        raise reader.fail('robot.start',
                          f'expected a position inside bounds x [{bounds.x_min}, {bounds.x_max}],'
                          f' y [{bounds.y_min}, {bounds.y_max}], got [{start[0]}, {start[1]}]')
    size = reader.vector(robot.get('size', list(DINGO_SIZE)), 'robot.size', 3,
                         '[x, y, z] in metres', positive=True, maxima=(5.0, 5.0, 5.0))
    mass = reader.number(robot.get('mass', DINGO_MASS), 'robot.mass', positive=True,
                         maximum=1000.0, what='a mass in kg')
    return Robot(name=name, topic=topic, start=Pose2D(*start), size=size, mass=mass)


def _parse_obstacle(reader: _Reader, value: Any, path: str, max_side: float) -> BoxObstacle:
    item = reader.mapping(value, path, _OBSTACLE_KEYS, ('name', 'size', 'pose'))
    name = reader.name(item['name'], f'{path}.name')
    topic = reader.topic(item.get('topic', _default_topic(name)), f'{path}.topic')
    size = reader.vector(item['size'], f'{path}.size', 3, '[x, y, z] in metres', positive=True,
                         maxima=(max_side, max_side, MAX_HEIGHT))
    pose = reader.vector(item['pose'], f'{path}.pose', 3, '[x, y, yaw] (metres, radians)',
                         maxima=(MAX_COORDINATE, MAX_COORDINATE, MAX_YAW))
    static = reader.boolean(item.get('static', False), f'{path}.static')
    if 'mass' not in item and not static:
        raise reader.fail(f'{path}.mass', 'missing required field (a movable obstacle needs '
                                          'a mass in kg; walls may omit it with static: true)')
    mass = None
    if item.get('mass') is not None or not static:
        mass = reader.number(item.get('mass'), f'{path}.mass', positive=True,
                             maximum=MAX_MASS, what='a mass in kg')
    true_mass = None
    if item.get('true_mass') is not None:
        true_mass = reader.number(item['true_mass'], f'{path}.true_mass', positive=True,
                                  maximum=MAX_MASS, what='a mass in kg')
    friction = reader.number(item.get('friction', DEFAULT_FRICTION), f'{path}.friction',
                             minimum=0.0, maximum=MAX_FRICTION, what='a friction coefficient')
    return BoxObstacle(name=name, size=size, pose=Pose2D(*pose), mass=mass, topic=topic,
                       true_mass=true_mass, friction=friction, static=static)


def load_world(path: str | Path) -> World:
    """
    Load and validate a world file.

    Refused with :class:`WorldFileError` (and never a traceback or a hang): a file that
    cannot be read, larger than ``MAX_FILE_BYTES``, not UTF-8, not YAML, with a duplicate
    key, expanding (by YAML aliases) to more than ``MAX_VALUES`` values or nested too
    deeply, or breaking the schema.

    :param path: a YAML file following the world-file schema (docs/world_format.md).
    :raises WorldFileError: naming the file, the field and what was expected.
    """
    source = str(path)
    try:
        with open(path, 'rb') as stream:
            raw = stream.read(MAX_FILE_BYTES + 1)
    except OSError as error:
        raise WorldFileError(source, '', f'cannot read the file: {error.strerror}') from error
    if len(raw) > MAX_FILE_BYTES:
        raise WorldFileError(source, '', f'larger than {MAX_FILE_BYTES >> 10} KiB; a world '
                                         f'file is a few KiB of YAML')
    try:
        text = raw.decode('utf-8')
    except UnicodeDecodeError as error:
        raise WorldFileError(source, '', f'not UTF-8 text (byte {error.start}: '
                                         f'{raw[error.start:error.start + 1]!r}); a world '
                                         f'file is YAML') from None
    if '\x00' in text:
        raise WorldFileError(source, '', 'holds a NUL character; a world file is YAML text')
    if flow_depth(text) > MAX_DEPTH:
        raise WorldFileError(source, '', f'nested more than {MAX_DEPTH} levels deep')
    try:
        data = yaml.load(text, Loader=StrictLoader)  # noqa: S506 (a SafeLoader)
        count_values(data, MAX_VALUES)
    except yaml.YAMLError as error:
        raise WorldFileError(source, '', yaml_error(error)) from None
    except ValueError:
        raise WorldFileError(source, '', f'expands to more than {MAX_VALUES} values (YAML '
                                         f'aliases?); a world file is far smaller') from None
    except RecursionError:
        raise WorldFileError(source, '', 'nested too deeply') from None
    return parse_world(data, source)


def world_to_dict(world: World) -> dict[str, Any]:
    """Return the world as a plain document in the schema's key order."""
    doc: dict[str, Any] = {'name': world.name}
    if world.description:
        doc['description'] = world.description
    doc['frame_id'] = world.frame_id
    b = world.bounds
    doc['bounds'] = {'x': [b.x_min, b.x_max], 'y': [b.y_min, b.y_max]}
    doc['goal'] = [world.goal[0], world.goal[1]]
    r = world.robot
    doc['robot'] = {'name': r.name, 'topic': r.topic,
                    'start': [r.start.x, r.start.y, r.start.yaw],
                    'size': list(r.size), 'mass': r.mass}
    doc['obstacles'] = [_obstacle_to_dict(o) for o in world.obstacles]
    return doc


def _obstacle_to_dict(obstacle: BoxObstacle) -> dict[str, Any]:
    item: dict[str, Any] = {'name': obstacle.name, 'topic': obstacle.topic,
                            'size': list(obstacle.size),
                            'pose': [obstacle.pose.x, obstacle.pose.y, obstacle.pose.yaw]}
    if obstacle.mass is not None:
        item['mass'] = obstacle.mass
    if obstacle.true_mass is not None:
        item['true_mass'] = obstacle.true_mass
    item['friction'] = obstacle.friction
    item['static'] = obstacle.static
    return item


def save_world(world: World, path: str | Path) -> None:
    """
    Write the world as YAML; :func:`load_world` reads back an equal world.

    The file is written to a temporary name and renamed, so a crash never leaves a
    half-written world behind.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    tmp = target.with_name(target.name + '.tmp')
    tmp.write_text(yaml.safe_dump(world_to_dict(world), sort_keys=False,
                                  default_flow_style=None), encoding='utf-8')
    tmp.replace(target)
