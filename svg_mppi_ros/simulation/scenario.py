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
"""Random cluttered rooms by the paper's benchmark protocol (Sec. IV-A)."""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np
from shapely.geometry import Point, Polygon

from svg_mppi_ros.geometry import obstacle_corners
from svg_mppi_ros.world import Bounds, BoxObstacle, MASS_THRESHOLD, Pose2D, Robot, World

__all__ = ['RoomSpec', 'TRULY_IMMOVABLE_MASS', 'random_room', 'room_walls', 'with_wrong_beliefs']

# What a box believed movable truly weighs under --immovable-fraction [kg].
TRULY_IMMOVABLE_MASS = 400.0


@dataclass(frozen=True, slots=True)
class RoomSpec:
    """
    The benchmark room (paper Sec. IV-A), with our choices where the paper is silent.

    :param length: room extent along x [m] (start and goal at its ends).
    :param width: room extent along y [m].
    :param movable_fraction: floor area covered by movable boxes.
    :param stationary_fraction: floor area covered by stationary (static) boxes.
    :param side_range: box side lengths, drawn uniformly per side [m] (the reference
        uses 0.75 m +- 50 %).
    :param mass_range: movable masses, uniform [kg].
    :param friction: floor friction coefficient of every box.
    :param clear_radius: radius of the obstacle-free disc around start and goal [m]; the
        default covers the Dingo's half-diagonal, hence also the safety margin r = 0.3.
    :param min_gap: least distance between two boxes, and between a box and a wall [m]
        (the reference implementation keeps boxes about 0.1-0.2 m apart).
    :param end_offset: distance of start and goal from the short walls [m].
    :param wall_thickness: thickness of the four walls, placed outside the bounds [m].
    """

    length: float = 8.0
    width: float = 4.0
    movable_fraction: float = 0.20
    stationary_fraction: float = 0.05
    side_range: tuple[float, float] = (0.375, 1.125)
    height: float = 0.5
    mass_range: tuple[float, float] = (4.0, 36.0)
    friction: float = 0.5
    clear_radius: float = 0.37
    min_gap: float = 0.1
    end_offset: float = 0.5
    wall_thickness: float = 0.1
    max_attempts: int = 100000


def room_walls(bounds: Bounds, thickness: float, height: float = 0.5) -> tuple[BoxObstacle, ...]:
    """Four static walls just outside ``bounds``."""
    cx, cy = 0.5 * (bounds.x_min + bounds.x_max), 0.5 * (bounds.y_min + bounds.y_max)
    t = thickness
    long_x = bounds.width + 2 * t
    walls = (
        ('wall_south', (long_x, t, height), Pose2D(cx, bounds.y_min - t / 2)),
        ('wall_north', (long_x, t, height), Pose2D(cx, bounds.y_max + t / 2)),
        ('wall_west', (t, bounds.height, height), Pose2D(bounds.x_min - t / 2, cy)),
        ('wall_east', (t, bounds.height, height), Pose2D(bounds.x_max + t / 2, cy)),
    )
    return tuple(BoxObstacle(name=n, size=s, pose=p, mass=None, topic=f'/vicon/{n}',
                             friction=1.0, static=True) for n, s, p in walls)


def random_room(seed: int, spec: RoomSpec = RoomSpec()) -> World:
    """
    Draw a random cluttered room; the same seed always gives the same room.

    Stationary boxes are placed first until they cover ``stationary_fraction`` of the
    floor, then movable boxes until ``movable_fraction``; each box has a random
    position, side lengths and yaw, lies inside the room, overlaps no other box and
    keeps ``min_gap`` from every other box and the walls, and stays out of the free
    discs around start and goal.

    :raises RuntimeError: if the boxes cannot be placed within ``max_attempts`` draws.
    """
    rng = np.random.default_rng(seed)
    bounds = Bounds(-spec.length / 2, spec.length / 2, -spec.width / 2, spec.width / 2)
    start = Pose2D(bounds.x_min + spec.end_offset, 0.0, 0.0)
    goal = (bounds.x_max - spec.end_offset, 0.0)
    g = spec.min_gap
    room = Polygon([(bounds.x_min + g, bounds.y_min + g), (bounds.x_max - g, bounds.y_min + g),
                    (bounds.x_max - g, bounds.y_max - g), (bounds.x_min + g, bounds.y_max - g)])
    keep_out = [Point(start.x, start.y).buffer(spec.clear_radius),
                Point(*goal).buffer(spec.clear_radius)]
    placed: list[Polygon] = []
    obstacles: list[BoxObstacle] = []
    area = bounds.width * bounds.height
    attempts = 0

    for kind, fraction in (('static', spec.stationary_fraction),
                           ('movable', spec.movable_fraction)):
        covered = 0.0
        while covered < fraction * area:
            attempts += 1
            if attempts > spec.max_attempts:
                raise RuntimeError(f'random_room(seed={seed}): could not place {kind} boxes '
                                   f'after {spec.max_attempts} attempts ({covered:.2f} of '
                                   f'{fraction * area:.2f} m2 covered)')
            sx, sy = rng.uniform(*spec.side_range, size=2)
            x = rng.uniform(bounds.x_min, bounds.x_max)
            y = rng.uniform(bounds.y_min, bounds.y_max)
            yaw = rng.uniform(-math.pi, math.pi)
            mass = float(rng.uniform(*spec.mass_range))
            index = len(obstacles)
            name = f'{kind}_{index:02d}'
            box = BoxObstacle(name=name, size=(float(sx), float(sy), spec.height),
                              pose=Pose2D(float(x), float(y), float(yaw)),
                              mass=None if kind == 'static' else round(mass, 2),
                              topic=f'/vicon/{name}', friction=spec.friction,
                              static=kind == 'static')
            shape = Polygon(obstacle_corners(box))
            if not room.contains(shape):
                continue
            if any(shape.intersects(k) for k in keep_out):
                continue
            if any(shape.distance(p) < g for p in placed):
                continue
            placed.append(shape)
            obstacles.append(box)
            covered += sx * sy

    walls = room_walls(bounds, spec.wall_thickness, spec.height)
    robot = Robot(start=start)
    return World(name=f'random_{seed}', bounds=bounds, goal=goal, robot=robot,
                 obstacles=walls + tuple(obstacles),
                 description=f'paper-protocol random room, seed {seed}',
                 source=f'<random_room seed={seed}>')


def with_wrong_beliefs(world: World, noise: float, immovable_fraction: float,
                       seed: int, mass_threshold: float = MASS_THRESHOLD,
                       heavy_mass: float = TRULY_IMMOVABLE_MASS) -> World:
    """
    Return ``world`` with its beliefs wrong as a world file's can be; the truth unchanged.

    Every movable box's believed mass becomes its true mass times lognormal(0, ``noise``);
    then ``round(immovable_fraction * n)`` of the ``n`` boxes believed movable (below
    ``mass_threshold``), drawn at random, truly weigh ``heavy_mass`` (400 kg) while the
    belief stays. The same world, numbers and seed give the same beliefs.

    :param seed: seed of the draws (the closed loop uses the run's seed and the room's name).
    """
    if not (math.isfinite(noise) and noise >= 0.0):
        raise ValueError(f'belief noise must be a number >= 0, got {noise!r}')
    if not (0.0 <= immovable_fraction <= 1.0):
        raise ValueError(f'immovable fraction must be in [0, 1], got {immovable_fraction!r}')
    rng = np.random.default_rng(seed)
    obstacles = []
    for o in world.obstacles:
        if o.static or o.mass is None:
            obstacles.append(o)
            continue
        true = o.simulated_mass
        believed = round(float(true * math.exp(noise * rng.standard_normal())), 2)
        obstacles.append(replace(o, mass=believed, true_mass=true))
    movable = [k for k, o in enumerate(obstacles) if o.is_movable(mass_threshold)]
    count = int(round(immovable_fraction * len(movable)))
    for k in sorted(rng.choice(movable, size=count, replace=False)) if count else ():
        obstacles[k] = replace(obstacles[k], true_mass=heavy_mass)
    return replace(world, obstacles=tuple(obstacles))
