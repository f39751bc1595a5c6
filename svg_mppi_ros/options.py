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
"""The svg-mppi command's shared options: planner, MPPI and run settings from the flags."""

from __future__ import annotations

import argparse
from dataclasses import replace
import math
from typing import Sequence

from svg_mppi_ros.planning import FALLBACK_MARGIN, PlannerSettings

__all__ = ['add_run_settings', 'add_settings', 'add_world_source', 'cost_weights', 'METHODS',
           'names_of', 'planner_settings', 'PROTOCOLS', 'run_settings']

# runner.METHODS in Table I's order (the runner loads pybullet: not for plan or check).
METHODS = ('nvg-mppi', 'bvg-mppi', 'rrt-mppi', 'svg-mppi')
# runner.PROTOCOLS, the default first (a test keeps them equal).
PROTOCOLS = ('physical', 'paper')


def planner_settings(args: argparse.Namespace) -> PlannerSettings:
    return PlannerSettings(safety_margin=args.safety_margin, mass_threshold=args.mass_threshold,
                           waypoint_spacing=args.waypoint_spacing,
                           fallback_margin=getattr(args, 'fallback_margin', None) or None,
                           count_backing=args.backing, node_cost_scale=args.node_cost_scale,
                           midpoint_fallback=args.midpoint_fallback,
                           edge_cost=args.edge_cost, eq1_shift=args.eq1_shift,
                           keep_off=args.keep_off, rrt_connect=args.rrt_connect,
                           rrt_time_budget=args.rrt_time_budget)


# What --weights once took, for a hint: NAME=V now uses the parameter names.
OLD_WEIGHT_NAMES = {'distance': 'waypoint_distance.weight', 'force': 'contact_force.weight',
                    'clearance': 'path_clearance.weight', 'force_eps': 'contact_force.eps'}


def cost_weights(text: str):
    """
    Parse ``contact_force.weight=2,progress.weight=3`` into :class:`CostWeights`.

    The names are the controller's parameter names; the others keep their defaults.
    """
    from svg_mppi_ros.mppi.optimizer import CostWeights
    names = CostWeights.parameters()
    values = {}
    for item in (t.strip() for t in text.split(',') if t.strip()):
        name, sep, value = item.partition('=')
        name = name.strip()
        if not sep or name not in names:
            old = OLD_WEIGHT_NAMES.get(name)
            if old is None and f'{name}.weight' in names:
                old = f'{name}.weight'
            hint = f' (did you mean {old}?)' if old else ''
            raise SystemExit(f'--weights: {item!r} is not NAME=VALUE with NAME one of '
                             f'{", ".join(names)}{hint}')
        try:
            number = float(value)
        except ValueError:
            raise SystemExit(f'--weights: {item!r}: {value!r} is not a number') from None
        if not (math.isfinite(number) and number >= 0.0):
            raise SystemExit(f'--weights: {item!r}: expected a finite number >= 0')
        if names[name] == 'contact_force_eps' and number == 0.0:
            raise SystemExit(f'--weights: {item!r}: the epsilon of Eq. 8 must be > 0')
        values[names[name]] = number
    return CostWeights(**values)


def run_settings(args: argparse.Namespace, seed: int):
    """Closed-loop settings from the shared ``run`` / ``bench closed-loop`` options."""
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.simulation.runner import RunSettings, with_tau
    settings = RunSettings(timeout_s=args.timeout, seed=seed, planner=planner_settings(args),
                           replan=not args.no_replan,
                           mppi=MPPISettings(samples=args.samples, seed=seed,
                                             weights=cost_weights(args.weights),
                                             physics_iterations=args.physics_iterations,
                                             clearance_measure=args.clearance_measure,
                                             sampler=args.sampler))
    if not (math.isfinite(args.belief_noise) and args.belief_noise >= 0.0):
        raise SystemExit(f'--belief-noise: expected a number >= 0, got {args.belief_noise}')
    if not (0.0 <= args.explore <= 1.0):
        raise SystemExit(f'--explore: expected a probability in [0, 1], got {args.explore}')
    if not (0.0 <= args.immovable_fraction <= 1.0):
        raise SystemExit('--immovable-fraction: expected a fraction in [0, 1], got '
                         f'{args.immovable_fraction}')
    settings = replace(with_tau(settings, args.tau_replan), clones=args.clones or '',
                       protocol=args.protocol, mass_estimation=args.mass_estimation == 'on',
                       belief_noise=args.belief_noise,
                       immovable_fraction=args.immovable_fraction,
                       believe_truth=args.believe_truth,
                       explore_probability=args.explore)
    return replace(settings, monitor=replace(
        settings.monitor, progress_window=args.progress_window,
        progress_radius=args.progress_radius,
        progress_name_distance=args.progress_name_distance))


def add_run_settings(parser: argparse.ArgumentParser) -> None:
    from svg_mppi_ros.monitoring.monitor import MonitorSettings
    from svg_mppi_ros.mppi.optimizer import CLEARANCE_MEASURES, MPPISettings
    from svg_mppi_ros.mppi.sampling import SAMPLERS
    add_settings(parser)
    parser.add_argument('--fallback-margin', type=float, default=FALLBACK_MARGIN,
                        help='plan at this smaller r when r finds no path; 0 = never '
                        '(default %(default)s: half the robot width + 1.5 mm)')
    parser.add_argument('--samples', type=int, default=MPPISettings().samples,
                        help="MPPI samples K (default %(default)s, the controller's)")
    parser.add_argument('--physics-iterations', type=int,
                        default=MPPISettings().physics_iterations,
                        help='solver iterations of the clones of the controller (default '
                        '%(default)s; the simulator uses 20)')
    parser.add_argument('--sampler', choices=SAMPLERS, default=MPPISettings().sampler,
                        help='how control noise is drawn: halton-spline (scrambled, '
                        'moment-matched), halton-spline-shifted (the sampler before '
                        '2026-12-17) or gaussian (default %(default)s)')
    parser.add_argument('--clearance-measure', choices=CLEARANCE_MEASURES,
                        default=MPPISettings().clearance_measure,
                        help="how the path-clearance term measures a box's reach towards "
                        'the path: footprint (its extent along the direction to the path) or '
                        'circle (its circumscribed radius) (default %(default)s)')
    parser.add_argument('--timeout', type=float, default=300.0,
                        help='simulated seconds per run (default %(default)s)')
    parser.add_argument('--protocol', choices=PROTOCOLS, default=PROTOCOLS[0],
                        help='physical: every method replans, force on the robot, never '
                        "reset; paper: the authors' released benchmark (BVG by fewest "
                        'hops on the SVG graph with the true masses, B-RRT clones at 1 kg, '
                        'only SVG-MPPI replans, force over all bodies reset at each '
                        'replan) (default %(default)s)')
    parser.add_argument('--clones', choices=('continuous', 'binary', 'none'), default=None,
                        help="ablation: the controller's clones see masses so (continuous: "
                        "SVG-MPPI's, binary: BVG/B-RRT-MPPI's, none: NVG-MPPI's) whatever the "
                        "method; default: the method's own")
    parser.add_argument('--no-replan', action='store_true',
                        help="ignore the movability monitor: plan once (as the paper's "
                        'baselines may have run)')
    parser.add_argument('--tau-replan', type=float, default=30.0,
                        help='seconds a condition must hold before replanning (default 30)')
    parser.add_argument('--progress-window', type=float,
                        default=MonitorSettings().progress_window,
                        help='replan when the robot gets nowhere (stays within '
                        '--progress-radius) for this many seconds; 0 = off, the paper '
                        '(default %(default)s)')
    parser.add_argument('--progress-radius', type=float,
                        default=MonitorSettings().progress_radius,
                        help='see --progress-window [m] (default %(default)s)')
    parser.add_argument('--progress-name-distance', type=float,
                        default=MonitorSettings().progress_name_distance,
                        help='a no-progress replan marks the nearest movable obstacle '
                        'within this distance of the robot [m] (default %(default)s)')
    parser.add_argument('--mass-estimation', choices=('on', 'off'), default='on',
                        help='beyond the paper: learn each box mass from the pushes, use '
                        'the estimates in the clones and the planner, mark a box immovable '
                        "when it probably is (default %(default)s; off: the paper's "
                        'monitor alone, as Table I)')
    parser.add_argument('--belief-noise', type=float, default=0.0, metavar='S',
                        help='wrong beliefs: each movable box believed at its true mass '
                        'times lognormal(0, S) (default %(default)s: the world file)')
    parser.add_argument('--immovable-fraction', type=float, default=0.0, metavar='F',
                        help='wrong beliefs: this fraction of the boxes believed movable '
                        'truly weigh 400 kg (default %(default)s)')
    parser.add_argument('--explore', type=float, default=0.2, metavar='P',
                        help='with --mass-estimation on: when no path is found, offer the '
                        'planner the boxes believed immovable that are light with '
                        'probability >= P, and plan again (default %(default)s; 0: never)')
    parser.add_argument('--believe-truth', action='store_true',
                        help='an oracle: after --belief-noise and --immovable-fraction, the '
                        'planner and the clones are told the true masses (what a perfect '
                        'mass estimator could reach)')
    from svg_mppi_ros.mppi.optimizer import CostWeights
    parser.add_argument('--weights', default='',
                        help="MPPI cost weights NAME=VALUE,... with the controller's "
                        f'parameter names: {", ".join(CostWeights.parameters())} (the '
                        'defaults: docs/parameters.md)')


def names_of(text: str, allowed: Sequence[str], command: str, what: str) -> list[str]:
    """Split a comma-separated list and refuse names not in ``allowed``."""
    names = [n.strip() for n in text.split(',') if n.strip()]
    for name in names:
        if name not in allowed:
            raise SystemExit(f'svg-mppi {command}: unknown {what} {name!r}; '
                             f'expected some of {",".join(allowed)}')
    return names


def add_world_source(parser: argparse.ArgumentParser) -> None:
    """Add the benchmarks' world arguments: ``--random N --seed S`` or ``--worlds DIR``."""
    source = parser.add_mutually_exclusive_group(required=True)
    source.add_argument('--random', type=int, help='number of random rooms')
    source.add_argument('--worlds', help='folder of world YAML files')
    parser.add_argument('--seed', type=int, default=0, help='first room seed')


def add_settings(parser: argparse.ArgumentParser) -> None:
    defaults = PlannerSettings()
    parser.add_argument('--safety-margin', type=float, default=defaults.safety_margin,
                        help='obstacle inflation r [m] (default %(default)s)')
    parser.add_argument('--mass-threshold', type=float, default=defaults.mass_threshold,
                        help='max pushable mass [kg] (default %(default)s)')
    parser.add_argument('--waypoint-spacing', type=float, default=defaults.waypoint_spacing,
                        help='waypoint interval [m] (default %(default)s)')
    parser.add_argument('--node-cost-scale', type=float, default=defaults.node_cost_scale,
                        help='SVG: metres of path one kg of Eq. 2 node cost is worth '
                        '(default %(default)s, the paper)')
    parser.add_argument('--backing', action='store_true',
                        help='SVG, beyond the paper: weigh a pushed box with what lies in '
                        'the way it must move (default: its own mass, Eq. 2 as published)')
    parser.add_argument('--rrt-time-budget', type=float, default=defaults.rrt_time_budget,
                        help='B-RRT (connect) wall-time budget [s] (default %(default)s; '
                        'the paper: 1.12 s)')
    for name, text in (
            ('midpoint_fallback', 'SVG, beyond the paper: with no path through Eq. 1 nodes, '
             'plan again with passage nodes at the gap midpoints'),
            ('eq1_shift', 'SVG: place passage nodes by Eq. 1; --no-eq1-shift, an ablation: '
             'at the gap midpoints, weighed by Eq. 2'),
            ('edge_cost', 'SVG, beyond the paper: an edge pays Eq. 2 for every box it passes '
             'deeper into the margin of than its ends'),
            ('keep_off', "SVG and BVG, beyond the paper: passage nodes keep the robot's "
             'half-width + 1 cm from immovable obstacles; not yet measured in Table I'),
            ('rrt_connect', 'B-RRT: two trees joined by CONNECT, then shortcut '
             '(--no-rrt-connect: one tree with goal bias, as earlier versions)')):
        parser.add_argument('--' + name.replace('_', '-'), action=argparse.BooleanOptionalAction,
                            default=getattr(defaults, name),
                            help=text + ' (default %(default)s)')
