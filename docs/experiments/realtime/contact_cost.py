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
"""Engine time per clone-step of 16 robots each pushing one box, at 10 and 20 solver
iterations, with and without cone friction (3 repeats, min and all).

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python docs/experiments/realtime/contact_cost.py
"""
import time, sys
import numpy as np
from svg_mppi_ros.physics.planar import CloneWorld, BodySpec, pb
def make(cone, it=20, push=0.0):
    n = 16
    w = CloneWorld(n, iterations=it)
    pb.setPhysicsEngineParameter(enableConeFriction=cone, physicsClientId=w.client)
    w.sync_bodies([BodySpec('A', (0.3, 0.3, 0.25), 10.0, 0.5, False)])
    w.reset_robots(list(range(n)), np.zeros((n, 3)), np.zeros((n, 3)))
    w.reset_bodies({'A': (0.5585, 0.0, 0.0)})
    w.step(np.tile((push, 0.0, 0.0), (n, 1)))
    return w
def bench(w, steps=400):
    t = time.perf_counter()
    for _ in range(steps):
        pb.stepSimulation(physicsClientId=w.client)
    return 1e6 * (time.perf_counter() - t) / steps / 16
res = {}
for rep in range(3):
    for cone in (1, 0):
        for it in (10, 20):
            res.setdefault((cone, it), []).append(bench(make(cone, it, 0.3)))
for k, v in res.items():
    print('cone', k[0], 'iterations', k[1], 'min', round(min(v), 1), 'all', [round(x, 1) for x in v])
