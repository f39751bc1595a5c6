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
"""Screening: which rollouts reach which bodies, and which bodies each clone must hold."""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Sequence

import numpy as np
from numpy.typing import NDArray
from svg_mppi_ros.geometry import box_corners, ConvexSet, FloatArray, inflate_box
from svg_mppi_ros.mppi.batch import BodyOutcome, integrate_kinematic, PhysicsBudget, RobotState, \
    RolloutBatch, select_for_physics
from svg_mppi_ros.mppi.rollout import SceneBody, world_to_body
from svg_mppi_ros.physics.planar import RobotModel

__all__ = ['body_outcome', 'BodySelector', 'ContactScreen', 'near_bodies', 'placement',
           'Screened']


@dataclass(frozen=True, slots=True)
class Screened:
    """
    The engine-independent part of one batch: kinematics, screening, bodies to hold.

    Both engines (in this process, on workers) run the same pipeline: integrate every
    rollout kinematically, find where each first comes within contact distance, choose
    the rollouts the budget sends to physics and the bodies their clones hold; then the
    engine continues those rollouts in pybullet; then :meth:`batch` assembles the result.
    """

    near: list[SceneBody]
    states: FloatArray
    world: FloatArray
    first: NDArray[np.intp]
    touched: NDArray[np.bool_]
    contact: NDArray[np.intp]
    valid: NDArray[np.bool_]
    held: list[SceneBody]

    @classmethod
    def of(cls, engine, start: RobotState, controls: FloatArray,
           scene: Sequence[SceneBody], budget: PhysicsBudget | None) -> Screened:
        """Screen a batch for ``engine`` (its reach, dt, horizon, screen and selector)."""
        near = near_bodies(scene, start.pose, engine.reach)
        states, world = integrate_kinematic(start.pose, controls, engine.dt)
        first, touched = engine.screen.first_contact(states, near)
        contact, valid = select_for_physics(
            first, engine.horizon, budget,
            lambda: budget.price(controls, states.copy(), world.copy()))
        held = engine.selector.select(near, touched[contact])
        return cls(near, states, world, first, touched, contact, valid, held)

    def placement(self) -> NDArray[np.bool_]:
        """Which held bodies each physics rollout's clone places."""
        return placement(self.held, self.near, self.touched, self.contact)

    def batch(self, controls: FloatArray, states: FloatArray, world: FloatArray,
              forces: FloatArray, ends: FloatArray, horizon: int) -> RolloutBatch:
        """Assemble the batch from the physical states (``ends``: held bodies' poses)."""
        n = len(controls)
        velocities = world_to_body(states[:, :-1], world)
        steps = np.where(np.isin(np.arange(n), self.contact), horizon - self.first, 0)
        return RolloutBatch(controls, states, velocities, forces, steps.astype(float),
                            self.valid, body_outcome(self.near, self.held, self.contact, ends,
                                                     n))


def _footprint_distance(body: SceneBody, position: FloatArray) -> float:
    """Distance from ``position`` to the body's footprint (0 inside it) [m]."""
    hx, hy, _ = body.spec.half_extents
    x, y, yaw = body.pose
    dx, dy = position[0] - x, position[1] - y
    c, s = math.cos(yaw), math.sin(yaw)
    u, v = abs(c * dx + s * dy) - hx, abs(-s * dx + c * dy) - hy
    return math.hypot(max(u, 0.0), max(v, 0.0))


def near_bodies(scene: Sequence[SceneBody], position: FloatArray, reach: float
                ) -> list[SceneBody]:
    """
    Return the bodies within ``reach`` of ``position``, and those a box could be pushed into.

    The distance is to the footprint itself (an 8 m wall is near only where the robot is
    near it, not wherever its 4 m circumscribed circle reaches). A box within reach may
    be pushed up to ``reach`` and meet what lies a box-length beyond: bodies within
    ``reach`` plus the largest diagonal of the movable bodies within reach come too.
    """
    distance = [_footprint_distance(body, position) for body in scene]
    diagonal = max((2.0 * math.hypot(*body.spec.half_extents[:2])
                    for body, d in zip(scene, distance) if d <= reach and not body.spec.fixed),
                   default=0.0)
    return [body for body, d in zip(scene, distance) if d <= reach + diagonal]


class ContactScreen:
    """
    Finds, per rollout, the first step at which the robot may touch a body.

    Until the robot's footprint comes within ``contact_distance`` of a body's footprint,
    a rollout is exactly kinematic (the base reaches its command in one step and nothing
    touches it). The test is exact for the oriented rectangles: a cheap circle-zone
    filter first, then the separating-axis test on the flagged (rollout, step, body)
    triples. The contact distance covers one step of travel plus Bullet's contact margin,
    so a contact that begins between two poses is caught at the first of them.
    """

    def __init__(self, robot: RobotModel, dt: float, max_speed: float, margin: float = 0.03
                 ) -> None:
        self.half = np.array([robot.size[0] / 2, robot.size[1] / 2])
        self.contact_distance = max_speed * dt + margin
        self.inflation = float(np.hypot(*self.half)) + self.contact_distance

    def first_contact(self, states: FloatArray, bodies: Sequence[SceneBody]
                      ) -> tuple[NDArray[np.intp], NDArray[np.bool_]]:
        """
        Find the step index (0..T-1) from which each rollout needs physics, T if never.

        :param states: kinematic poses, shape (K, T + 1, 3).
        :return: the first step per rollout (K,), and which bodies each rollout touches
            (K, N).
        """
        k, t1, _ = states.shape
        horizon = t1 - 1
        if not bodies:
            return np.full(k, horizon, dtype=np.intp), np.zeros((k, 0), dtype=bool)
        size = np.array([[2 * b.spec.half_extents[0], 2 * b.spec.half_extents[1]]
                         for b in bodies])
        pose = np.array([b.pose for b in bodies], dtype=float)
        corners = np.array([box_corners(p[0], p[1], p[2], s[0], s[1])
                            for p, s in zip(pose, size)])
        zones = ConvexSet(inflate_box(corners, self.inflation))
        flat = states.reshape(-1, 3)
        candidate = zones.contains(flat[:, :2], eps=0.0)              # (K (T + 1), N)
        touch = np.zeros(candidate.shape, dtype=bool)
        point, body = np.nonzero(candidate)
        if len(point):
            touch[point, body] = _rectangles_within(
                flat[point], self.half, pose[body], 0.5 * size[body], self.contact_distance)
        inside = touch.any(axis=1).reshape(k, t1)
        # The step from pose t to t + 1 needs physics if pose t or t + 1 is in contact.
        need = inside[:, :-1] | inside[:, 1:]
        first = np.where(need.any(axis=1), np.argmax(need, axis=1), horizon)
        return first.astype(np.intp), touch.reshape(k, t1, -1).any(axis=1)


def _rectangles_within(pose_a: FloatArray, half_a: FloatArray, pose_b: FloatArray,
                       half_b: FloatArray, distance: float) -> NDArray[np.bool_]:
    """
    Tell whether oriented rectangles come within ``distance`` of each other (SAT).

    Each is inflated by ``distance`` / 2 along its own axes (a slightly conservative
    test at corners). Rectangle a has half sizes ``half_a`` (2,) for every pose (M, 3);
    rectangle b its own half sizes (M, 2).
    """
    ha = half_a + 0.5 * distance
    hb = half_b + 0.5 * distance
    ca, sa = np.cos(pose_a[:, 2]), np.sin(pose_a[:, 2])
    cb, sb = np.cos(pose_b[:, 2]), np.sin(pose_b[:, 2])
    axes = np.stack([np.stack([ca, sa], 1), np.stack([-sa, ca], 1),
                     np.stack([cb, sb], 1), np.stack([-sb, cb], 1)], axis=1)   # (M, 4, 2)
    ua = np.stack([ca, sa], 1)
    va = np.stack([-sa, ca], 1)
    ub = np.stack([cb, sb], 1)
    vb = np.stack([-sb, cb], 1)
    d = pose_b[:, :2] - pose_a[:, :2]
    dist = np.abs(np.einsum('mki,mi->mk', axes, d))
    ra = ha[0] * np.abs(np.einsum('mki,mi->mk', axes, ua)) + \
        ha[1] * np.abs(np.einsum('mki,mi->mk', axes, va))
    rb = hb[:, :1] * np.abs(np.einsum('mki,mi->mk', axes, ub)) + \
        hb[:, 1:] * np.abs(np.einsum('mki,mi->mk', axes, vb))
    return np.all(dist <= ra + rb, axis=1)


class BodySelector:
    """
    Chooses which nearby bodies the clones hold this cycle.

    A clone needs the bodies some rollout touches, and the bodies a pushed one could hit
    (within ``chain`` metres of a touched body); every body a clone holds costs step time
    even when untouched. A body stays ``keep`` cycles after its last use, so the set
    changes rarely (adding a body to every clone is what costs).
    """

    def __init__(self, chain: float = 0.6, keep: int = 25) -> None:
        self.chain = chain
        self.keep = keep
        self.cycle = 0
        self._last: dict[str, int] = {}

    def select(self, near: Sequence[SceneBody], touched: NDArray[np.bool_]) -> list[SceneBody]:
        """
        Return the bodies the clones must hold, in ``near`` order.

        :param touched: which body each rollout touches kinematically, shape (K, N).
        """
        self.cycle += 1
        hit = [b for b, t in zip(near, touched.any(axis=0)) if t]
        for body in hit:
            self._last[body.spec.name] = self.cycle
        for body in near:
            if body in hit:
                continue
            for other in hit:
                gap = math.hypot(body.pose[0] - other.pose[0], body.pose[1] - other.pose[1])
                reach = (math.hypot(*body.spec.half_extents[:2])
                         + math.hypot(*other.spec.half_extents[:2]) + self.chain)
                if gap <= reach:
                    self._last[body.spec.name] = self.cycle
                    break
        return [b for b in near
                if self.cycle - self._last.get(b.spec.name, -10 ** 9) <= self.keep]


def body_outcome(near: Sequence[SceneBody], held: Sequence[SceneBody],
                 contact: NDArray[np.intp], ends: FloatArray, samples: int) -> BodyOutcome:
    """
    Gather where the movable bodies near the robot end up in every rollout.

    :param ends: final poses in the physics rollouts ``contact`` of the ``held`` bodies,
        shape (len(contact), len(held), 3); every other rollout leaves them in place.
    """
    movable = [b for b in near if not b.spec.fixed]
    start = np.array([b.pose for b in movable], float).reshape(-1, 3)
    end = np.repeat(start[None], samples, axis=0)
    column = {b.spec.name: j for j, b in enumerate(held)}
    for i, body in enumerate(movable):
        j = column.get(body.spec.name)
        if j is not None and len(contact):
            end[contact, i] = ends[:, j]
    half = np.array([b.spec.half_extents[:2] for b in movable], float).reshape(-1, 2)
    return BodyOutcome(start, end, half)


def placement(bodies: Sequence[SceneBody], near: Sequence[SceneBody], touched: NDArray[np.bool_],
              rollouts: NDArray[np.intp], chain: float = 0.3) -> NDArray[np.bool_]:
    """
    Decide per physics rollout which of ``bodies`` its clone places (the rest are parked).

    A clone holds the fixed obstacles, the movable bodies its own rollout touches
    kinematically, and the movable bodies within ``chain`` metres of those (a pushed box
    may hit them). Every body a clone holds costs step time, touched or not.

    :param touched: per rollout and body of ``near``, shape (K, len(near)).
    :return: shape (len(rollouts), len(bodies)).
    """
    index = {b.spec.name: j for j, b in enumerate(near)}
    m = len(bodies)
    own = np.zeros((len(rollouts), m), dtype=bool)
    for j, body in enumerate(bodies):
        if body.spec.name in index:
            own[:, j] = touched[rollouts, index[body.spec.name]]
    centre = np.array([b.pose[:2] for b in bodies], dtype=float).reshape(m, 2)
    radius = np.array([math.hypot(*b.spec.half_extents[:2]) for b in bodies])
    gap = np.linalg.norm(centre[:, None] - centre[None], axis=2) - radius[:, None] - radius[None]
    adjacent = gap <= chain
    placed = (own.astype(np.int32) @ adjacent.astype(np.int32)) > 0
    fixed = np.array([b.spec.fixed for b in bodies], dtype=bool)
    return placed | fixed[None, :]
