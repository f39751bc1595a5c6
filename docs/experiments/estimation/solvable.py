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
How many wrong-belief rooms can any method solve: plan on the truth, not the beliefs.

    .venv/bin/python docs/experiments/estimation/solvable.py --rooms 55

For rooms 0..N-1 with the beliefs of ``bench closed-loop --belief-noise S
--immovable-fraction F`` (the same draws: :func:`svg_mppi_ros.simulation.runner.believed_world`), SVG plans once with every box at
its true mass (a 400 kg box is then immovable), with the margin fallback ``run`` uses;
and the ceiling oracle of test/oracle.py (every truly movable box removed, the robot's
half-width + 1 cm from the rest) says whether the robot fits at all. A room neither
passes cannot be solved by pushing only what can be pushed. Prints one line per room
that SVG cannot pass on the truth, then the counts.
"""

import argparse
from dataclasses import replace
from pathlib import Path
import sys

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / 'test'))

from oracle import robot_fits_without_movables  # noqa: E402
from svg_mppi_ros.planning import FALLBACK_MARGIN, make_planner, PlannerSettings  # noqa: E402
from svg_mppi_ros.simulation.runner import believed_world, RunSettings  # noqa: E402
from svg_mppi_ros.simulation.scenario import random_room  # noqa: E402


def truth(world):
    """Return ``world`` with every belief replaced by the box's true mass."""
    return replace(world, obstacles=tuple(
        replace(o, mass=o.simulated_mass) if o.mass is not None and not o.static else o
        for o in world.obstacles))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[1])
    parser.add_argument('--rooms', type=int, default=55)
    parser.add_argument('--belief-noise', type=float, default=0.5)
    parser.add_argument('--immovable-fraction', type=float, default=0.2)
    args = parser.parse_args()
    planner = make_planner('svg', PlannerSettings(fallback_margin=FALLBACK_MARGIN))
    settings = RunSettings(belief_noise=args.belief_noise,
                           immovable_fraction=args.immovable_fraction)
    counts = {'believed': 0, 'truth': 0, 'fits': 0}
    for k in range(args.rooms):
        room = random_room(k)
        wrong = believed_world(room, settings)
        real = truth(wrong)
        believed = planner.plan(wrong) is not None
        on_truth = planner.plan(real) is not None
        fits = robot_fits_without_movables(real)
        counts['believed'] += believed
        counts['truth'] += on_truth
        counts['fits'] += fits
        if not on_truth:
            print(f'{room.name}: a path on the beliefs {believed}, on the truth {on_truth}, '
                  f'the robot fits {fits}')
    print(f'{args.rooms} rooms: SVG finds a path on the beliefs in {counts["believed"]}, on '
          f'the truth in {counts["truth"]}; the robot fits (ceiling) in {counts["fits"]}')


if __name__ == '__main__':
    main()
