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
"""
How much of each first plan runs closer to a wall or pillar than the robot's half-width.

Run from the repository: ``.venv/bin/python docs/bench/plan_wall_clearance.py``. Plans
rooms 0-49 (``svg-mppi scenario --seed N``) with SVG and BVG as the closed loop does
(fallback margin 0.26 m), samples each path every 2 cm and measures the distance of
each sample to the nearest static obstacle's footprint with shapely.
"""

import json

import numpy as np
from shapely.geometry import LineString, Polygon
from svg_mppi_ros.geometry import obstacle_corners
from svg_mppi_ros.planning import make_planner, PlannerSettings
from svg_mppi_ros.simulation.scenario import random_room

HALF_WIDTH = 0.2585
STEP = 0.02

summary = {}
for name in ('svg', 'bvg'):
    planner = make_planner(name, PlannerSettings(fallback_margin=0.26))
    rooms = {}
    for seed in range(50):
        world = random_room(seed)
        plan = planner.plan(world)
        if plan is None:
            continue
        statics = [Polygon(obstacle_corners(o)) for o in world.obstacles if o.static]
        line = LineString(plan.path)
        samples = [line.interpolate(s) for s in np.arange(0.0, line.length, STEP)]
        d = np.array([min(p.distance(s) for s in statics) for p in samples])
        rooms[f'random_{seed}'] = {'planner': plan.planner, 'min_m': round(float(d.min()), 3),
                                   'closer_m': round(float((d < HALF_WIDTH - 0.01).sum() * STEP),
                                                     2)}
    closer = np.array([r['closer_m'] for r in rooms.values()])
    summary[name] = {'plans': len(rooms), 'mean_closer_m': round(float(closer.mean()), 2),
                     'plans_over_0.2_m': int((closer > 0.2).sum()), 'rooms': rooms}
    print(name, {k: v for k, v in summary[name].items() if k != 'rooms'})
with open('docs/bench/plan_wall_clearance.json', 'w') as f:
    json.dump(summary, f, indent=2)
    f.write('\n')
