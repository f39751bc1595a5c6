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
"""Record MPPI batches of closed-loop runs, then replay them through PhysicsRollouts.

Record (K = 128, rooms 1, 3, 5, 20 cycles each):
  .venv/bin/python docs/experiments/realtime/replay.py record out/rec.pkl 128 1,3,5 20
Replay at N solver iterations (prints engine and all-in us per clone-step; saves the
final robot and box poses for comparison against another N):
  OPENBLAS_NUM_THREADS=1 .venv/bin/python docs/experiments/realtime/replay.py replay out/rec.pkl 20 out/fin20.pkl
OLD=<checkout> runs another checkout of the package instead of this one.
"""
"""Record MPPI batches from closed-loop runs, then replay them through an engine."""
import os, sys
if os.environ.get("OLD"):
    sys.meta_path = [f for f in sys.meta_path if "editable" not in repr(f).lower()]
    sys.path.insert(0, os.environ["OLD"])
import pickle, time
import numpy as np
import svg_mppi_ros.physics.planar as planar
from svg_mppi_ros.mppi.clones import PhysicsRollouts

pb = planar.pb
mode = sys.argv[1]
if mode == 'record':
    from svg_mppi_ros.bench.mppi import obstacles_now
    from svg_mppi_ros.mppi.controller import Controller, ControllerSettings, make_engine
    from svg_mppi_ros.mppi.batch import RobotState
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.planning import make_planner
    from svg_mppi_ros.simulation.scenario import random_room
    from svg_mppi_ros.simulation.simulator import Simulator
    K = int(sys.argv[3]); seeds = [int(s) for s in sys.argv[4].split(',')]; cycles = int(sys.argv[5])
    settings = ControllerSettings(mppi=MPPISettings(samples=K, horizon=25))
    rec = []
    for seed in seeds:
        world = random_room(seed)
        engine = make_engine(settings.mppi, world.robot, 1)
        calls = []
        inner = engine.rollout
        def capture(start, controls, scene, budget=None):
            calls.append((start, controls.copy(), list(scene)))
            return inner(start, controls, scene, budget)
        engine.rollout = capture
        plan = make_planner('svg').plan(world)
        ctl = Controller(settings, engine); sim = Simulator(world); state = sim.state
        for c in range(cycles):
            obstacles = obstacles_now(world, state.obstacles)
            cmd = ctl.update(RobotState(state.robot, state.velocity), obstacles, plan.waypoints)
            state = sim.step(cmd)
        rec.append((seed, calls))
        sim.close(); engine.close()
    pickle.dump(rec, open(sys.argv[2], 'wb'))
    print('recorded', sum(len(c) for _, c in rec), 'batches')
else:
    rec = pickle.load(open(sys.argv[2], 'rb'))
    iterations = int(sys.argv[3]); out = sys.argv[4]
    acc = [0.0]
    orig = pb.stepSimulation
    def timed(*a, **k):
        t = time.perf_counter(); orig(*a, **k); acc[0] += time.perf_counter() - t
    pb.stepSimulation = timed
    total = 0.0; steps = 0.0; finals = []
    for seed, calls in rec:
        K = calls[0][1].shape[0]
        engine = PhysicsRollouts(K, 25, iterations=iterations)
        for start, controls, scene in calls:
            t = time.perf_counter()
            b = engine.rollout(start, controls, scene, None)
            total += time.perf_counter() - t
            steps += float(b.physics_steps.sum())
            finals.append((b.states[:, -1].copy(), b.bodies.end.copy() if b.bodies is not None else None,
                           b.physics_steps > 0))
        engine.close()
    pickle.dump(finals, open(out, 'wb'))
    print(f'iterations {iterations}: engine {1e6*acc[0]/steps:.1f} us, all-in {1e6*total/steps:.1f} us per clone-step, '
          f'{steps/len(finals):.0f} clone-steps per batch, engine share {acc[0]/total:.2f}')
