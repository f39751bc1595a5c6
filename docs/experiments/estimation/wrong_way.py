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
Count the boxes whose belief is on the wrong side of the threshold, in the wrong rooms.

    .venv/bin/python docs/experiments/estimation/wrong_way.py --rooms 50

With the beliefs of ``bench closed-loop --belief-noise 0.5 --immovable-fraction 0.2``
(the same draws: :func:`svg_mppi_ros.simulation.runner.believed_world`): boxes believed at least
the threshold that truly weigh less (no push ever teaches the estimator those: the
planner never sends the robot to them), and boxes believed lighter that weigh more.
"""

import argparse

from svg_mppi_ros.simulation.runner import believed_world, RunSettings
from svg_mppi_ros.simulation.scenario import random_room


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--rooms', type=int, default=50)
    parser.add_argument('--threshold', type=float, default=30.0)
    args = parser.parse_args()
    settings = RunSettings(belief_noise=0.5, immovable_fraction=0.2)
    heavy_light = light_heavy = 0
    for seed in range(args.rooms):
        boxes = [o for o in believed_world(random_room(seed), settings).obstacles
                 if not o.static and o.mass is not None]
        heavy_light += sum(o.mass >= args.threshold > o.simulated_mass for o in boxes)
        light_heavy += sum(o.mass < args.threshold <= o.simulated_mass for o in boxes)
    print(f'{args.rooms} rooms: {heavy_light} boxes believed >= {args.threshold:g} kg are '
          f'lighter; {light_heavy} believed lighter are not')


if __name__ == '__main__':
    main()
