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
"""Rollout engines: kinematic (tests), pybullet clones, and clones on two worker processes."""

from __future__ import annotations

from dataclasses import dataclass
import math
import multiprocessing as mp
from multiprocessing import shared_memory
import os
import signal
import threading
import time
from typing import Protocol, Sequence

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import box_corners, ConvexSet, FloatArray, inflate_box
from svg_mppi_ros.mppi.batch import (BodyOutcome, integrate_kinematic, PhysicsBudget,
                                     RobotState, RolloutBatch, select_for_physics)
from svg_mppi_ros.physics.planar import BodySpec, CloneGroups, RobotModel, SOLVER_ITERATIONS

__all__ = ['BodySelector', 'ContactScreen', 'KinematicRollouts', 'ParallelRollouts',
           'PhysicsRollouts', 'RolloutEngine', 'SceneBody', 'near_bodies']


@dataclass(frozen=True, slots=True)
class SceneBody:
    """An obstacle as the rollouts see it: physics description and current pose."""

    spec: BodySpec
    pose: tuple[float, float, float]


class RolloutEngine(Protocol):
    """Predicts K rollouts from the robot's state (dynamics are injected into MPPI)."""

    samples: int
    horizon: int
    dt: float

    def rollout(self, start: RobotState, controls: FloatArray, scene: Sequence[SceneBody],
                budget: PhysicsBudget | None = None) -> RolloutBatch: ...

    def close(self) -> None: ...


def _kinematic(start: RobotState, controls: FloatArray, dt: float,
               budget: PhysicsBudget | None) -> tuple[FloatArray, FloatArray]:
    """Return the contact-free prediction: the budget's if it brought one, else a new one."""
    if budget is not None and budget.free is not None and \
            budget.free[0].shape[:2] == (controls.shape[0], controls.shape[1] + 1):
        return budget.free
    return integrate_kinematic(start.pose, controls, dt)


@dataclass(frozen=True, slots=True)
class _Screened:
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
           scene: Sequence[SceneBody], budget: PhysicsBudget | None) -> _Screened:
        """Screen a batch for ``engine`` (its reach, dt, horizon, screen and selector)."""
        near = near_bodies(scene, start.pose, engine.reach)
        states, world = _kinematic(start, controls, engine.dt, budget)
        first, touched = engine.screen.first_contact(states, near)
        contact, valid = select_for_physics(first, engine.horizon, budget)
        held = engine.selector.select(near, touched[contact])
        return cls(near, states, world, first, touched, contact, valid, held)

    def placement(self) -> NDArray[np.bool_]:
        """Which held bodies each physics rollout's clone places."""
        return placement(self.held, self.near, self.touched, self.contact)

    def batch(self, controls: FloatArray, states: FloatArray, world: FloatArray,
              forces: FloatArray, ends: FloatArray, horizon: int) -> RolloutBatch:
        """Assemble the batch from the physical states (``ends``: held bodies' poses)."""
        n = len(controls)
        velocities = _world_to_body(states[:, :-1], world)
        steps = np.where(np.isin(np.arange(n), self.contact), horizon - self.first, 0)
        return RolloutBatch(controls, states, velocities, forces, steps.astype(float),
                            self.valid, body_outcome(self.near, self.held, self.contact, ends,
                                                     n))


def _world_to_body(poses: FloatArray, world: FloatArray) -> FloatArray:
    yaw = poses[..., 2]
    c, s = np.cos(yaw), np.sin(yaw)
    return np.stack([c * world[..., 0] + s * world[..., 1], -s * world[..., 0] + c * world[..., 1],
                     world[..., 2]], axis=-1)


class KinematicRollouts:
    """Contact-free rollouts in numpy: the model for tests and for an empty scene."""

    def __init__(self, samples: int, horizon: int, dt: float = 0.08) -> None:
        self.samples, self.horizon, self.dt = samples, horizon, dt

    def rollout(self, start: RobotState, controls: FloatArray,
                scene: Sequence[SceneBody] = (), budget: PhysicsBudget | None = None
                ) -> RolloutBatch:
        states, world = integrate_kinematic(start.pose, controls, self.dt)
        velocities = _world_to_body(states[:, :-1], world)
        k, t, _ = controls.shape
        return RolloutBatch(controls, states, velocities, np.zeros((k, t)), np.zeros(k))

    def close(self) -> None:
        """Nothing to release."""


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


class PhysicsRollouts:
    """
    Rollouts over pybullet clones of the scene near the robot, in this process.

    Each rollout is integrated kinematically (exact in free space); only rollouts that
    come within contact distance of a body are handed to a clone, from the step where
    that happens. The clones hold only bodies within ``reach`` of the robot (a 2 s
    horizon cannot touch the others); they are added and removed as the robot moves.
    """

    def __init__(self, samples: int, horizon: int, dt: float = 0.08,
                 robot: RobotModel = RobotModel(), iterations: int = SOLVER_ITERATIONS,
                 max_speed: float = 0.4 * math.sqrt(2.0), reach: float | None = None) -> None:
        self.samples, self.horizon, self.dt = samples, horizon, dt
        self.robot = robot
        self.world = CloneGroups(samples, robot, dt, iterations)
        self.screen = ContactScreen(robot, dt, max_speed)
        self.reach = reach if reach is not None else (
            max_speed * horizon * dt + self.screen.inflation + 0.2)
        self.selector = BodySelector()
        # The last batch's physics: (seconds in stepSimulation, seconds simulating).
        self.timing = (0.0, 0.0)
        self._dirty: set[int] = set(range(samples))
        self._park(sorted(self._dirty))

    def _park(self, clones: Sequence[int], bodies: bool = True) -> None:
        """Move the robots (and, with ``bodies``, the movable boxes) of ``clones`` away."""
        if not clones:
            return
        poses = np.tile([*self.world.robot_parking, 0.0], (len(clones), 1))
        self.world.reset_robots(clones, poses, np.zeros((len(clones), 3)))
        self.world.hold(clones)
        # Boxes a finished rollout pushed may still be awake and touching: park them too.
        movable = [n for n, s in self.world.specs.items() if not s.fixed]
        if movable and bodies:
            self.world.place_bodies(clones, movable, np.zeros((len(movable), 3)),
                                    np.zeros((len(clones), len(movable)), dtype=bool))
        self._dirty.difference_update(clones)

    def prepare(self, start: RobotState, scene: Sequence[SceneBody]) -> list[SceneBody]:
        """Sync the clones with every body near the robot; return those bodies."""
        near = near_bodies(scene, start.pose, self.reach)
        self.world.sync_bodies([b.spec for b in near])
        return near

    def rollout(self, start: RobotState, controls: FloatArray, scene: Sequence[SceneBody],
                budget: PhysicsBudget | None = None) -> RolloutBatch:
        screened = _Screened.of(self, start, controls, scene, budget)
        self.world.sync_bodies([b.spec for b in screened.held])
        states, world = screened.states, screened.world        # continued in place
        forces = np.zeros(controls.shape[:2])
        ends = np.zeros((len(screened.contact), len(screened.held), 3))
        self.simulate(start, controls, states, world, forces, screened.contact,
                      screened.first[screened.contact], screened.held, screened.placement(),
                      ends)
        return screened.batch(controls, states, world, forces, ends, self.horizon)

    def simulate(self, start: RobotState, controls: FloatArray, states: FloatArray,
                 world: FloatArray, forces: FloatArray, rollouts: NDArray[np.intp],
                 first: NDArray[np.intp], bodies: Sequence[SceneBody],
                 placed: NDArray[np.bool_] | None = None,
                 ends: FloatArray | None = None) -> None:
        """
        Continue ``rollouts`` in pybullet from step ``first``, writing into the arrays.

        ``states`` and ``world`` hold the kinematic prediction on entry and the physical
        one on exit for these rollouts; ``forces`` gets their contact force magnitudes.
        ``placed`` (rollouts x bodies) says which bodies each clone holds (default: all);
        ``ends`` (rollouts x bodies x 3), if given, gets each body's final pose.
        """
        engine0, t0 = self.world.engine_seconds, time.perf_counter()
        try:
            self._simulate(start, controls, states, world, forces, rollouts, first, bodies,
                           placed, ends)
        finally:
            self.timing = (self.world.engine_seconds - engine0, time.perf_counter() - t0)

    def _simulate(self, start: RobotState, controls: FloatArray, states: FloatArray,
                  world: FloatArray, forces: FloatArray, rollouts: NDArray[np.intp],
                  first: NDArray[np.intp], bodies: Sequence[SceneBody],
                  placed: NDArray[np.bool_] | None, ends: FloatArray | None) -> None:
        m = len(rollouts)
        if self.world.set_anchor(float(start.pose[0]), float(start.pose[1])):
            self._dirty = set(range(self.samples))       # every parked body moves along
        self._park(sorted(self._dirty - set(range(m))))
        if m == 0:
            return
        if m > self.samples:
            raise ValueError(f'{m} rollouts for {self.samples} clones')
        clones = np.arange(m)
        if placed is None:
            placed = np.ones((m, len(bodies)), dtype=bool)
        names = [b.spec.name for b in bodies]
        starts = np.array([b.pose for b in bodies], dtype=float).reshape(-1, 3)
        self.world.place_bodies(clones.tolist(), names, starts, placed)
        self._park(clones.tolist(), bodies=False)
        self._dirty.update(clones.tolist())
        for s in range(int(first.min()), self.horizon):
            starting = np.nonzero(first == s)[0]
            if len(starting):
                r = rollouts[starting]
                vel = world[r, s - 1] if s > 0 else np.tile(start.velocity, (len(r), 1))
                self.world.reset_robots(clones[starting].tolist(), states[r, s], vel)
            active = np.nonzero(first <= s)[0]
            r = rollouts[active]
            poses, vel, force, _ = self.world.step(controls[r, s], clones[active].tolist())
            states[r, s + 1] = poses
            world[r, s] = vel
            forces[r, s] = np.hypot(force[:, 0], force[:, 1])
        if ends is not None:
            for i in range(m):
                final = self.world.body_poses(i)
                for j, name in enumerate(names):
                    ends[i, j] = final[name] if placed[i, j] else starts[j]

    def raw_rollout(self, start: RobotState, controls: FloatArray,
                    scene: Sequence[SceneBody]) -> None:
        """
        Step every rollout in pybullet from step 0 with nothing else.

        The benchmark's reference for the cost of the physics alone: reset, then K x T
        clone-steps with commands in and states out, no screening, no costs. It uses the
        bodies the clones hold now (those the last :meth:`rollout` chose), every one placed.
        """
        poses = {b.spec.name: b.pose for b in scene}
        n = min(len(controls), self.samples)
        clones = list(range(n))
        self.world.reset_bodies({name: poses[name] for name in self.world.names}, clones)
        self.world.reset_robots(clones, np.tile(start.pose, (n, 1)),
                                np.tile(start.velocity, (n, 1)))
        self._dirty.update(clones)
        for s in range(self.horizon):
            self.world.step(controls[:n, s], clones)

    def close(self) -> None:
        """Release the pybullet client."""
        self.world.close()


# ---------------------------------------------------------------------------------------
# Two worker processes, one per core (pybullet holds the GIL, so threads would not help).

_MAX_BODIES = 128


class _Shared:
    """Named shared-memory arrays for one engine: controls in, trajectories out."""

    def __init__(self, samples: int, horizon: int, create: bool, names: dict | None = None
                 ) -> None:
        shapes = {'controls': (samples, horizon, 3), 'states': (samples, horizon + 1, 3),
                  'world': (samples, horizon, 3), 'forces': (samples, horizon),
                  'first': (samples,), 'start': (6,), 'poses': (_MAX_BODIES, 3),
                  'placed': (samples, _MAX_BODIES), 'ends': (samples, _MAX_BODIES, 3)}
        self.blocks = {}
        self.arrays = {}
        for key, shape in shapes.items():
            size = int(np.prod(shape)) * 8
            if create:
                block = shared_memory.SharedMemory(create=True, size=size)
            else:
                # A spawned worker shares its parent's resource tracker, so attaching
                # registers nothing new; the parent unlinks the block.
                block = shared_memory.SharedMemory(name=names[key])
            self.blocks[key] = block
            self.arrays[key] = np.ndarray(shape, dtype=np.float64, buffer=block.buf)

    @property
    def names(self) -> dict[str, str]:
        return {k: b.name for k, b in self.blocks.items()}

    def close(self, unlink: bool) -> None:
        self.arrays.clear()
        for block in self.blocks.values():
            if unlink:
                try:
                    block.unlink()
                except FileNotFoundError:
                    pass
            try:
                block.close()
            except BufferError:
                pass    # an array still maps it (a rollout cut short): freed at exit


def _watch_parent(parent: int) -> None:
    """End this worker when its parent is gone (killed before it could stop us)."""
    while True:
        time.sleep(0.5)
        if os.getppid() != parent:
            os._exit(0)


def _worker(conn, names: dict, samples: int, horizon: int, dt: float, robot: RobotModel,
            iterations: int, count: int, parent: int) -> None:
    """
    Worker loop: owns ``count`` clones; simulates the rollouts it is sent.

    Ctrl-C in a terminal reaches the whole process group: the worker ignores it and is
    stopped by its parent, which frees the shared memory (a node starts it with SIGINT
    blocked, so one that came while it was importing is dropped here, never raised).
    If the parent dies without stopping it (SIGKILL), the worker notices within a second
    and ends.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})
    threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()
    shared = _Shared(samples, horizon, create=False, names=names)
    engine = PhysicsRollouts(count, horizon, dt, robot, iterations)
    specs: list[BodySpec] = []
    try:
        conn.send(('ready',))
        while True:
            try:
                message = conn.recv()
            except (EOFError, OSError):
                break                      # the parent has gone
            if message[0] == 'stop':
                break
            if message[0] == 'scene':
                specs = message[1]
                engine.world.sync_bodies(specs)
                conn.send(('ok',))
                continue
            a = shared.arrays
            if message[0] == 'raw':
                start = RobotState(a['start'][:3].copy(), a['start'][3:].copy())
                near = [SceneBody(spec, tuple(a['poses'][j])) for j, spec in enumerate(specs)]
                lo, n = message[1], message[2]
                engine.raw_rollout(start, a['controls'][lo:lo + n], near)
                conn.send(('done',))
                continue
            _, rollouts = message
            start = RobotState(a['start'][:3].copy(), a['start'][3:].copy())
            near = [SceneBody(spec, tuple(a['poses'][j])) for j, spec in enumerate(specs)]
            idx = np.asarray(rollouts, dtype=np.intp)
            states = a['states'][idx]
            world = a['world'][idx]
            forces = np.zeros((len(idx), horizon))
            first = a['first'][idx].astype(np.intp)
            local = np.arange(len(idx))
            placed = a['placed'][idx, :len(specs)] > 0.5
            ends = np.zeros((len(idx), len(specs), 3))
            engine.simulate(start, a['controls'][idx], states, world, forces, local, first,
                            near, placed, ends)
            a['states'][idx] = states
            a['world'][idx] = world
            a['forces'][idx] = forces
            a['ends'][idx, :len(specs)] = ends
            conn.send(('done', *engine.timing))
    finally:
        engine.close()
        shared.close(unlink=False)
        conn.close()


class ParallelRollouts:
    """
    Physics rollouts split over two worker processes (one per core).

    The parent integrates every rollout kinematically and screens for contact (cheap
    numpy); the rollouts that need physics are dealt out evenly to the workers, each of
    which owns half of the clones. Arrays travel through shared memory; the pipes carry
    only small messages.
    """

    def __init__(self, samples: int, horizon: int, dt: float = 0.08,
                 robot: RobotModel = RobotModel(), iterations: int = SOLVER_ITERATIONS,
                 workers: int = 2,
                 max_speed: float = 0.4 * math.sqrt(2.0)) -> None:
        self.samples, self.horizon, self.dt = samples, horizon, dt
        self.screen = ContactScreen(robot, dt, max_speed)
        self.reach = max_speed * horizon * dt + self.screen.inflation + 0.2
        self.selector = BodySelector()
        self.shared = _Shared(samples, horizon, create=True)
        context = mp.get_context('spawn')
        per = int(math.ceil(samples / workers))
        self._per = per
        self._conns = []
        self._procs = []
        # A worker must not start OpenBLAS threads: they spin on the other core (docs/physics.md).
        saved = os.environ.get('OPENBLAS_NUM_THREADS')
        os.environ['OPENBLAS_NUM_THREADS'] = '1'
        try:
            for w in range(workers):
                parent, child = context.Pipe()
                proc = context.Process(target=_worker, daemon=True,
                                       args=(child, self.shared.names, samples, horizon, dt,
                                             robot, iterations, per, os.getpid()))
                proc.start()
                child.close()
                self._conns.append(parent)
                self._procs.append(proc)
        finally:
            if saved is None:
                os.environ.pop('OPENBLAS_NUM_THREADS', None)
            else:
                os.environ['OPENBLAS_NUM_THREADS'] = saved
        self._specs: list[BodySpec] = []
        self._ready = [False] * workers
        # The last batch's physics, summed over the workers: (seconds in stepSimulation,
        # seconds simulating); CPU seconds, not wall time.
        self.timing = (0.0, 0.0)

    def _await_workers(self) -> None:
        """Wait, the first time only, until every worker has built its clones."""
        for w, conn in enumerate(self._conns):
            if not self._ready[w]:
                message = conn.recv()
                if message[0] != 'ready':
                    raise RuntimeError(f'physics worker {w} sent {message[0]!r} at start')
                self._ready[w] = True

    def _sync(self, near: Sequence[SceneBody]) -> None:
        self._await_workers()
        specs = [b.spec for b in near]
        if len(specs) > _MAX_BODIES:
            raise ValueError(f'{len(specs)} bodies near the robot; at most {_MAX_BODIES}')
        if specs != self._specs:
            for conn in self._conns:
                conn.send(('scene', specs))
            for conn in self._conns:
                conn.recv()
            self._specs = specs
        for j, body in enumerate(near):
            self.shared.arrays['poses'][j] = body.pose

    def rollout(self, start: RobotState, controls: FloatArray, scene: Sequence[SceneBody],
                budget: PhysicsBudget | None = None) -> RolloutBatch:
        a = self.shared.arrays
        n = len(controls)
        if n > self.samples:
            raise ValueError(f'{n} rollouts for an engine of {self.samples}')
        screened = _Screened.of(self, start, controls, scene, budget)
        contact, first, held = screened.contact, screened.first, screened.held
        self._sync(held)
        a['controls'][:n] = controls
        a['states'][:n] = screened.states
        a['world'][:n] = screened.world
        a['forces'][:n] = 0.0
        a['first'][:n] = first
        a['start'][:3] = start.pose
        a['start'][3:] = start.velocity
        if len(contact):
            a['placed'][contact, :len(held)] = screened.placement()
        # Deal the physics rollouts out round-robin, latest-starting first, to balance.
        order = contact[np.argsort(first[contact], kind='stable')]
        jobs = [order[w::len(self._conns)].tolist() for w in range(len(self._conns))]
        busy = []
        for conn, job in zip(self._conns, jobs):
            if job:
                conn.send(('go', job))
                busy.append(conn)
        engine, simulating = 0.0, 0.0
        for conn in busy:
            reply = conn.recv()
            engine, simulating = engine + reply[1], simulating + reply[2]
        self.timing = (engine, simulating)
        return screened.batch(controls.copy(), a['states'][:n].copy(), a['world'][:n].copy(),
                              a['forces'][:n].copy(), a['ends'][contact, :len(held)].copy(),
                              self.horizon)

    def raw_rollout(self, start: RobotState, controls: FloatArray,
                    scene: Sequence[SceneBody]) -> None:
        """
        Step all K clones from step 0 on both workers with nothing else (the benchmark).

        Uses the bodies the clones hold now (chosen by the last :meth:`rollout`).
        """
        self._await_workers()
        a = self.shared.arrays
        poses = {b.spec.name: b.pose for b in scene}
        for j, spec in enumerate(self._specs):
            a['poses'][j] = poses[spec.name]
        n = len(controls)
        a['controls'][:n] = controls
        a['start'][:3] = start.pose
        a['start'][3:] = start.velocity
        busy = []
        for w, conn in enumerate(self._conns):
            lo = w * self._per
            count = min(self._per, n - lo)
            if count > 0:
                conn.send(('raw', lo, count))
                busy.append(conn)
        for conn in busy:
            conn.recv()

    def close(self) -> None:
        """
        Stop the workers and free the shared memory (within about 1 s).

        A worker still starting (importing, building its clones) holds nothing yet and
        is killed at once; one that is running is asked to stop, and killed if it has
        not after 0.8 s (stuck in a step).
        """
        conns, procs = getattr(self, '_conns', []), getattr(self, '_procs', [])
        ready = getattr(self, '_ready', [True] * len(conns))
        for w, conn in enumerate(conns):
            try:
                if not ready[w] and conn.poll(0):
                    ready[w] = conn.recv()[0] == 'ready'
                if ready[w]:
                    conn.send(('stop',))
                else:
                    procs[w].kill()
            except (BrokenPipeError, EOFError, OSError):
                pass
        deadline = time.monotonic() + 0.8
        for proc in procs:
            proc.join(timeout=max(0.0, deadline - time.monotonic()))
            if proc.is_alive():
                proc.kill()               # stuck in a step
                proc.join(timeout=0.5)
        for conn in getattr(self, '_conns', []):
            conn.close()
        if hasattr(self, 'shared'):
            self.shared.close(unlink=True)
            del self.shared
        self._conns, self._procs = [], []

    def __del__(self) -> None:
        self.close()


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
