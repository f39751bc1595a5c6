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
"""The world model: the room, the robot and its box obstacles, with their beliefs."""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import enum
import math
from typing import Mapping

__all__ = ['Bounds', 'BoxObstacle', 'DEFAULT_FRICTION', 'DINGO_MASS', 'DINGO_SIZE',
           'GOAL_TOLERANCE', 'MASS_THRESHOLD', 'Movability', 'Pose2D', 'Robot', 'World']

DEFAULT_FRICTION = 0.3
DINGO_SIZE = (0.517, 0.517, 0.3)
DINGO_MASS = 17.5
# The paper's maximum pushable mass [kg]: an obstacle believed at or above it is never
# pushed, by any planner, clone policy or the monitor (each settings object's default).
MASS_THRESHOLD = 30.0
# The robot counts as arrived within this distance of the goal [m].
GOAL_TOLERANCE = 0.30


class Movability(enum.Enum):
    """
    How a method reads obstacle masses, in its planner and in its clones alike.

    ``CONTINUOUS`` (SVG, SVG-MPPI): every box its believed mass; passage nodes weighed by
    mass (Eq. 1-2). ``BINARY`` (BVG, B-RRT and their MPPI): movable or not; passage nodes
    at the gap midpoints at no cost, movable boxes one nominal mass in the clones.
    ``NONE`` (NVG, NVG-MPPI): everything fixed.
    """

    CONTINUOUS = 'continuous'
    BINARY = 'binary'
    NONE = 'none'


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
