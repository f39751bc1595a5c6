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
"""All-in time per clone-step of 16 robots with 1-8 boxes each that nothing touches (in
the scene or parked), statics, and one pushed box.

Run: OPENBLAS_NUM_THREADS=1 .venv/bin/python docs/experiments/realtime/boxes_idle.py
"""
import time, sys
import numpy as np
from svg_mppi_ros.physics.planar import CloneWorld, BodySpec, pb

def timeit(w, steps=200, cmd=(0.3, 0.0, 0.0)):
    commands = np.tile(cmd, (w.count, 1))
    w.step(commands)
    t = time.perf_counter()
    acc = 0.0
    for _ in range(steps):
        t0 = time.perf_counter(); w.step(commands); acc += time.perf_counter() - t0
    return 1e6 * acc / steps / w.count

def make(nbox, where, statics=0):
    w = CloneWorld(16)
    specs = [BodySpec(f'b{i}', (0.3, 0.3, 0.25), 10.0, 0.5, False) for i in range(nbox)]
    specs += [BodySpec(f's{i}', (0.3, 0.3, 0.25), 10.0, 0.5, True) for i in range(statics)]
    w.sync_bodies(specs)
    poses = {f'b{i}': (-3.0 + 1.0 * (i % 4), -3.0 - 1.0 * (i // 4), 0.0) for i in range(nbox)}
    poses.update({f's{i}': (3.0 + 1.0 * (i % 4), -3.0 - 1.0 * (i // 4), 0.0) for i in range(statics)})
    w.reset_robots(list(range(16)), np.zeros((16, 3)), np.zeros((16, 3)))
    if where == 'scene':
        w.reset_bodies(poses)
    elif where == 'parked':
        names = [f'b{i}' for i in range(nbox)]
        w.place_bodies(list(range(16)), names, np.zeros((nbox, 3)), np.zeros((16, nbox), bool))
    return w

print('robots only', round(timeit(make(0, 'none')), 1))
for n in (1, 4, 8):
    print(n, 'boxes in scene, untouched', round(timeit(make(n, 'scene')), 1),
          '| parked', round(timeit(make(n, 'parked')), 1))
print('8 statics', round(timeit(make(0, 'none', 8)), 1))
# push: one box in front of each robot
w = make(1, 'none')
w.reset_bodies({'b0': (0.6, 0.0, 0.0)})
print('1 box pushed', round(timeit(w), 1))
w = make(8, 'scene')
w.reset_bodies({'b0': (0.6, 0.0, 0.0)})
print('1 pushed + 7 untouched', round(timeit(w), 1))
