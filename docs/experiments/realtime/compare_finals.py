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
"""Final robot and box position errors of replayed batches against a reference replay.

Run: .venv/bin/python docs/experiments/realtime/compare_finals.py out/fin20.pkl out/fin100.pkl
(the files replay.py writes; the same recorded batches in both).
"""
import pickle
import sys

import numpy as np

test = pickle.load(open(sys.argv[1], 'rb'))
ref = pickle.load(open(sys.argv[2], 'rb'))
robot, boxes = [], []
for (s, b, sim), (s0, b0, _) in zip(test, ref):
    robot += list(np.linalg.norm(s[sim, :2] - s0[sim, :2], axis=1))
    if b is not None and b.size:
        boxes += list(np.linalg.norm(b[sim, :, :2] - b0[sim, :, :2], axis=2).ravel())
robot, boxes = 100 * np.array(robot), 100 * np.array(boxes)
print(f'robot: mean {robot.mean():.2f} cm, p95 {np.percentile(robot, 95):.2f}, max {robot.max():.1f}; '
      f'boxes: mean {boxes.mean():.2f} cm, p95 {np.percentile(boxes, 95):.2f}, max {boxes.max():.1f} '
      f'({len(robot)} rollouts)')
