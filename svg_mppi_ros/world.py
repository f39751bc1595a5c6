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
"""World model: robot, box obstacles and room, loaded from and saved to YAML."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import difflib
import math
from pathlib import Path
from typing import Any, Mapping, Sequence

import yaml

__all__ = [
    'Bounds', 'BoxObstacle', 'DEFAULT_FRICTION', 'Pose2D', 'Robot', 'World', 'WorldFileError',
    'load_world', 'parse_world', 'save_world', 'world_to_dict',
]

DEFAULT_FRICTION = 0.3
DINGO_SIZE = (0.517, 0.517, 0.3)
DINGO_MASS = 17.5


class WorldFileError(ValueError):
    """A world file (or dict) breaks the schema; names file, field and what was expected."""

    def __init__(self, source: str, field_path: str, message: str) -> None:
        self.source = source
        self.field_path = field_path
        self.message = message
        where = f'{source}: {field_path}' if field_path else source
        super().__init__(f'{where}: {message}')


@dataclass(frozen=True, slots=True)
class Pose2D:
    """Planar pose: position x, y [m] and heading yaw [rad] (REP 103)."""

    x: float
    y: float
    yaw: float = 0.0

    @property
    def xy(self) -> tuple[float, float]:
        return (self.x, self.y)


@dataclass(frozen=True, slots=True)
class Bounds:
    """Axis-aligned room extent [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def contains(self, x: float, y: float, tol: float = 1e-9) -> bool:
        """
        Tell whether (x, y) lies inside the room (boundary included).

        :param tol: slack in metres.
        """
        return (self.x_min - tol <= x <= self.x_max + tol
                and self.y_min - tol <= y <= self.y_max + tol)

    @property
    def width(self) -> float:
        return self.x_max - self.x_min

    @property
    def height(self) -> float:
        return self.y_max - self.y_min


@dataclass(frozen=True, slots=True)
class Robot:
    """The holonomic base (a Dingo-O by default)."""

    name: str = 'dingo'
    topic: str = '/vicon/dingo'
    start: Pose2D = Pose2D(0.0, 0.0, 0.0)
    size: tuple[float, float, float] = DINGO_SIZE
    mass: float = DINGO_MASS


@dataclass(frozen=True, slots=True)
class BoxObstacle:
    """
    An oriented box obstacle.

    ``mass`` is the planner's belief, ``true_mass`` what the simulator uses. A static
    obstacle (a wall, fixed furniture) never moves; its mass may be ``None``.
    """

    name: str
    size: tuple[float, float, float]
    pose: Pose2D
    mass: float | None
    topic: str = ''
    true_mass: float | None = None
    friction: float = DEFAULT_FRICTION
    static: bool = False

    def is_movable(self, mass_threshold: float) -> bool:
        """
        Tell whether the planner believes the box can be pushed.

        Movable means not static and believed mass strictly below the threshold
        (paper Sec. III-A: at or above the max pushable mass it is not pushed).
        """
        return (not self.static) and self.mass is not None and self.mass < mass_threshold

    @property
    def simulated_mass(self) -> float | None:
        """Mass the simulator uses: ``true_mass`` if given, else the belief."""
        return self.true_mass if self.true_mass is not None else self.mass


@dataclass(frozen=True, slots=True)
class World:
    """A room with a robot, a goal and box obstacles; every pose in ``frame_id``."""

    name: str
    bounds: Bounds
    goal: tuple[float, float]
    robot: Robot
    obstacles: tuple[BoxObstacle, ...] = ()
    frame_id: str = 'map'
    description: str = ''
    source: str = field(default='<memory>', compare=False)

    def obstacle(self, name: str) -> BoxObstacle:
        """
        Return the obstacle called ``name``.

        :raises KeyError: if there is none.
        """
        for obstacle in self.obstacles:
            if obstacle.name == name:
                return obstacle
        raise KeyError(f'no obstacle named {name!r} in world {self.name!r}')

    def with_obstacle_mass(self, name: str, mass: float) -> World:
        """
        Return a copy in which the planner believes ``name`` has ``mass`` kg.

        Used when the movability monitor marks an obstacle non-movable.
        """
        self.obstacle(name)
        obstacles = tuple(replace(o, mass=mass) if o.name == name else o for o in self.obstacles)
        return replace(self, obstacles=obstacles)

    def goal_problem(self, x: float, y: float) -> str | None:
        """
        Return why (x, y) cannot be a goal, or ``None``.

        A goal must be finite, inside the bounds and outside every static obstacle's
        footprint (movable ones may be pushed off it).
        """
        if not (math.isfinite(x) and math.isfinite(y)):
            return f'goal ({x}, {y}) is not finite'
        if not self.bounds.contains(x, y):
            b = self.bounds
            return (f'goal ({x:.2f}, {y:.2f}) is outside the room: x in [{b.x_min:g}, '
                    f'{b.x_max:g}], y in [{b.y_min:g}, {b.y_max:g}]')
        for o in self.obstacles:
            if not o.static:
                continue
            c, s = math.cos(o.pose.yaw), math.sin(o.pose.yaw)
            dx, dy = x - o.pose.x, y - o.pose.y
            if (abs(c * dx + s * dy) < o.size[0] / 2
                    and abs(-s * dx + c * dy) < o.size[1] / 2):
                return f'goal ({x:.2f}, {y:.2f}) is inside static obstacle {o.name}'
        return None

    def with_obstacle_poses(self, poses: Mapping[str, Pose2D]) -> World:
        """Return a copy with some obstacles moved to new poses (e.g. from Vicon)."""
        obstacles = tuple(replace(o, pose=poses[o.name]) if o.name in poses else o
                          for o in self.obstacles)
        return replace(self, obstacles=obstacles)


# ---------------------------------------------------------------------------------------
# Parsing and validation

_TOP_KEYS = ('name', 'description', 'frame_id', 'bounds', 'goal', 'robot', 'obstacles')
_ROBOT_KEYS = ('name', 'topic', 'start', 'size', 'mass')
_OBSTACLE_KEYS = ('name', 'topic', 'size', 'pose', 'mass', 'true_mass', 'friction', 'static')
_BOUNDS_KEYS = ('x', 'y')


class _Reader:
    """Validates one document; every error names the source and the field path."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, path: str, message: str) -> WorldFileError:
        return WorldFileError(self.source, path, message)

    def mapping(self, value: Any, path: str, allowed: Sequence[str],
                required: Sequence[str]) -> Mapping[str, Any]:
        if not isinstance(value, Mapping):
            raise self.fail(path or '<top level>',
                            f'expected a mapping with keys {list(allowed)}, '
                            f'got {type(value).__name__} {value!r}')
        for key in value:
            if key not in allowed:
                close = difflib.get_close_matches(str(key), allowed, n=1, cutoff=0.6)
                hint = f"; did you mean '{close[0]}'?" if close else ''
                raise self.fail(_join(path, str(key)),
                                f'unknown key {key!r}{hint} (expected one of {list(allowed)})')
        for key in required:
            if key not in value:
                raise self.fail(_join(path, key), 'missing required field')
        return value

    def string(self, value: Any, path: str) -> str:
        if not isinstance(value, str) or not value.strip():
            raise self.fail(path, f'expected a non-empty string, got {value!r}')
        return value

    def number(self, value: Any, path: str, *, minimum: float | None = None,
               positive: bool = False, what: str = 'a number') -> float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise self.fail(path, f'expected {what}, got {type(value).__name__} {value!r}')
        number = float(value)
        if not math.isfinite(number):
            raise self.fail(path, f'expected {what} (finite), got {value!r}')
        if positive and number <= 0.0:
            raise self.fail(path, f'expected {what} greater than 0, got {value!r}')
        if minimum is not None and number < minimum:
            raise self.fail(path, f'expected {what} of at least {minimum}, got {value!r}')
        return number

    def vector(self, value: Any, path: str, length: int, what: str, *,
               positive: bool = False) -> tuple[float, ...]:
        expected = f'{length} {"positive " if positive else ""}numbers {what}'
        if not isinstance(value, (list, tuple)) or len(value) != length:
            raise self.fail(path, f'expected {expected}, got {value!r}')
        return tuple(self.number(v, f'{path}[{k}]', positive=positive,
                                 what=f'a {"positive " if positive else ""}number')
                     for k, v in enumerate(value))

    def boolean(self, value: Any, path: str) -> bool:
        if not isinstance(value, bool):
            raise self.fail(path, f'expected true or false, got {value!r}')
        return value


def _join(path: str, key: str) -> str:
    return f'{path}.{key}' if path else key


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
    name = reader.string(top['name'], 'name')
    description = top.get('description', '')
    if not isinstance(description, str):
        raise reader.fail('description', f'expected a string, got {description!r}')
    frame_id = reader.string(top.get('frame_id', 'map'), 'frame_id')

    bounds_map = reader.mapping(top['bounds'], 'bounds', _BOUNDS_KEYS, _BOUNDS_KEYS)
    x_min, x_max = reader.vector(bounds_map['x'], 'bounds.x', 2, '[min, max] in metres')
    y_min, y_max = reader.vector(bounds_map['y'], 'bounds.y', 2, '[min, max] in metres')
    if x_max <= x_min:
        raise reader.fail('bounds.x', f'expected min < max, got [{x_min}, {x_max}]')
    if y_max <= y_min:
        raise reader.fail('bounds.y', f'expected min < max, got [{y_min}, {y_max}]')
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
        raise reader.fail('obstacles', f'expected a list of obstacles, got {obstacles_raw!r}')
    obstacles = tuple(_parse_obstacle(reader, item, f'obstacles[{k}]')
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

    return World(name=name, bounds=bounds, goal=(goal[0], goal[1]), robot=robot,
                 obstacles=obstacles, frame_id=frame_id, description=description,
                 source=source)


def _default_topic(name: str) -> str:
    return '/vicon/' + ''.join(c if c.isalnum() or c == '_' else '_' for c in name)


def _parse_robot(reader: _Reader, value: Any, bounds: Bounds) -> Robot:
    robot = reader.mapping(value, 'robot', _ROBOT_KEYS, ('start',))
    name = reader.string(robot.get('name', 'dingo'), 'robot.name')
    topic = reader.string(robot.get('topic', _default_topic(name)), 'robot.topic')
    start = reader.vector(robot['start'], 'robot.start', 3, '[x, y, yaw] (metres, radians)')
    if not bounds.contains(start[0], start[1]):
        raise reader.fail('robot.start',
                          f'expected a position inside bounds x [{bounds.x_min}, {bounds.x_max}],'
                          f' y [{bounds.y_min}, {bounds.y_max}], got [{start[0]}, {start[1]}]')
    size = reader.vector(robot.get('size', list(DINGO_SIZE)), 'robot.size', 3,
                         '[x, y, z] in metres', positive=True)
    mass = reader.number(robot.get('mass', DINGO_MASS), 'robot.mass', positive=True,
                         what='a mass in kg')
    return Robot(name=name, topic=topic, start=Pose2D(*start), size=size, mass=mass)


def _parse_obstacle(reader: _Reader, value: Any, path: str) -> BoxObstacle:
    item = reader.mapping(value, path, _OBSTACLE_KEYS, ('name', 'size', 'pose'))
    name = reader.string(item['name'], f'{path}.name')
    topic = reader.string(item.get('topic', _default_topic(name)), f'{path}.topic')
    size = reader.vector(item['size'], f'{path}.size', 3, '[x, y, z] in metres', positive=True)
    pose = reader.vector(item['pose'], f'{path}.pose', 3, '[x, y, yaw] (metres, radians)')
    static = reader.boolean(item.get('static', False), f'{path}.static')
    if 'mass' not in item and not static:
        raise reader.fail(f'{path}.mass', 'missing required field (a movable obstacle needs '
                                          'a mass in kg; walls may omit it with static: true)')
    mass = None
    if item.get('mass') is not None or not static:
        mass = reader.number(item.get('mass'), f'{path}.mass', positive=True,
                             what='a mass in kg')
    true_mass = None
    if item.get('true_mass') is not None:
        true_mass = reader.number(item['true_mass'], f'{path}.true_mass', positive=True,
                                  what='a mass in kg')
    friction = reader.number(item.get('friction', DEFAULT_FRICTION), f'{path}.friction',
                             minimum=0.0, what='a friction coefficient')
    return BoxObstacle(name=name, size=size, pose=Pose2D(*pose), mass=mass, topic=topic,
                       true_mass=true_mass, friction=friction, static=static)


def load_world(path: str | Path) -> World:
    """
    Load and validate a world file.

    :param path: a YAML file following the schema of DESIGN.md.
    :raises WorldFileError: if the file cannot be read or breaks the schema.
    """
    source = str(path)
    try:
        text = Path(path).read_text(encoding='utf-8')
    except OSError as error:
        raise WorldFileError(source, '', f'cannot read the file: {error.strerror}') from error
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as error:
        raise WorldFileError(source, '', f'not valid YAML: {error}') from error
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
