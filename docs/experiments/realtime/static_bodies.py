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
"""Engine time per clone-step of 16 moving robots with 0, 8 or 16 static boxes each, as
fixed-base multibodies and as static rigid bodies.

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python docs/experiments/realtime/static_bodies.py
"""
import time, sys
import numpy as np
from svg_mppi_ros.physics.planar import CloneWorld, BodySpec, pb

def run(w, steps=150):
    commands = np.tile((0.3, 0.0, 0.0), (w.count, 1))
    w.step(commands)
    orig = pb.stepSimulation
    acc = [0.0]
    def timed(*a, **k):
        t = time.perf_counter(); orig(*a, **k); acc[0] += time.perf_counter() - t
    pb.stepSimulation = timed
    for _ in range(steps):
        w.step(commands)
    pb.stepSimulation = orig
    return 1e6 * acc[0] / steps / w.count

def world(n_static, maximal, n=16):
    w = CloneWorld(n)
    for k in range(n):
        ox, oy = w.offsets[k]
        for i in range(n_static):
            shape = pb.createCollisionShape(pb.GEOM_BOX, halfExtents=[0.3, 0.3, 0.25], physicsClientId=w.client)
            pb.createMultiBody(baseMass=0, baseCollisionShapeIndex=shape,
                               basePosition=[ox + 3 + i, oy - 3, 0.25], useMaximalCoordinates=maximal,
                               physicsClientId=w.client)
    w.reset_robots(list(range(n)), np.zeros((n, 3)), np.zeros((n, 3)))
    return w

for rep in range(2):
    for ns in (0, 8, 16):
        print(ns, 'statics: multibody', round(run(world(ns, False)), 1), ' maximal', round(run(world(ns, True)), 1))
