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
"""The worker engine: pybullet clones split over worker processes, fed through shared memory."""

from __future__ import annotations

import math
import multiprocessing as mp
from multiprocessing import shared_memory
import os
import signal
import threading
import time
from typing import Sequence

import numpy as np
from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import PhysicsBudget, RobotState, RolloutBatch
from svg_mppi_ros.mppi.clones import PhysicsRollouts
from svg_mppi_ros.mppi.rollout import SceneBody
from svg_mppi_ros.mppi.screening import BodySelector, ContactScreen, Screened
from svg_mppi_ros.physics.planar import BodySpec, RobotModel, SOLVER_ITERATIONS

__all__ = ['ParallelRollouts']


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
        screened = Screened.of(self, start, controls, scene, budget)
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
