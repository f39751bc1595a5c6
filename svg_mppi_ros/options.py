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

from svg_mppi_ros.planning import PlannerSettings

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
                           count_backing=args.count_backing, node_cost_scale=args.node_cost_scale,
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
    from svg_mppi_ros.simulation.runs import preset, with_tau
    settings = preset(args.preset, timeout_s=args.timeout, seed=seed,
                      planner=planner_settings(args), replan=not args.no_replan,
                      mppi=MPPISettings(samples=args.samples, seed=seed,
                                        weights=cost_weights(args.weights),
                                        physics_iterations=args.physics_iterations,
                                        clearance_measure=args.clearance_measure,
                                        sampler=args.sampler))
    if args.mass_estimation is not None:
        settings = replace(settings, mass_estimation=args.mass_estimation == 'on')
    if args.explore is not None:
        settings = replace(settings, explore_probability=args.explore)
    if not (math.isfinite(args.belief_noise) and args.belief_noise >= 0.0):
        raise SystemExit(f'--belief-noise: expected a number >= 0, got {args.belief_noise}')
    if not (0.0 <= settings.explore_probability <= 1.0):
        raise SystemExit('--explore: expected a probability in [0, 1], got '
                         f'{settings.explore_probability}')
    if not (0.0 <= args.immovable_fraction <= 1.0):
        raise SystemExit('--immovable-fraction: expected a fraction in [0, 1], got '
                         f'{args.immovable_fraction}')
    settings = replace(with_tau(settings, args.tau_replan), clones=args.clones or '',
                       world_engine=args.world_engine,
                       protocol=args.protocol, reality=args.reality,
                       belief_noise=args.belief_noise,
                       immovable_fraction=args.immovable_fraction,
                       believe_truth=args.believe_truth)
    return replace(settings, monitor=replace(
        settings.monitor, progress_window=args.progress_window,
        progress_radius=args.progress_radius,
        progress_name_distance=args.progress_name_distance))


def flag(parser: argparse.ArgumentParser, settings: type, field: str, name: str | None = None,
         note: str = '', **extra) -> None:
    """
    Add the flag of setting ``field`` of the dataclass ``settings``.

    Its default, choices and help are the field's (svg_mppi_ros/settings.py); ``note``
    is added to the help. A bool becomes ``--x/--no-x``; ``name`` defaults to the
    field's, dashed.
    """
    from svg_mppi_ros.settings import default_of, spec_of
    spec, default = spec_of(settings, field), default_of(settings, field)
    text = (spec.text() + (f' {note}' if note else '')).replace('%', '%%')
    text += ' (default %(default)s)'
    option = '--' + (name or field.replace('_', '-'))
    if isinstance(default, bool):
        parser.add_argument(option, action=argparse.BooleanOptionalAction, default=default,
                            help=text, **extra)
        return
    kind = str if spec.choices or isinstance(default, str) else type(default or 0.0)
    parser.add_argument(option, type=kind, default=default, choices=spec.choices or None,
                        help=text, **extra)


def add_run_settings(parser: argparse.ArgumentParser) -> None:
    from svg_mppi_ros.monitoring.monitor import MonitorSettings
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.simulation.runs import PRESETS, RunSettings
    from svg_mppi_ros.simulation.simulator import WORLD_ENGINES
    add_settings(parser)
    flag(parser, PlannerSettings, 'fallback_margin')
    flag(parser, MPPISettings, 'samples', note="(the controller's)")
    flag(parser, MPPISettings, 'physics_iterations', note='(the simulator uses 20)')
    flag(parser, MPPISettings, 'sampler')
    flag(parser, MPPISettings, 'clearance_measure')
    flag(parser, RunSettings, 'timeout_s', 'timeout')
    flag(parser, RunSettings, 'reality')
    parser.add_argument('--world-engine', choices=('', *WORLD_ENGINES), default='',
                        help="the simulated world: pybullet (the clones' own planar model) "
                        'or mujoco (free boxes on a floor with Coulomb friction, 2 ms '
                        "steps; needs the 'sim' extra) (default: the --reality preset's: "
                        'pybullet for twin, mujoco for lab and harsh)')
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
    for name in ('tau_replan', 'progress_window', 'progress_radius', 'progress_name_distance'):
        flag(parser, MonitorSettings, name)
    parser.add_argument('--preset', choices=tuple(PRESETS), default='robot',
                        help="robot: the robot's defaults (the nodes'); paper: the paper's "
                        'method, the monitor alone (--mass-estimation off --explore 0), as '
                        'the Table I commands run it (default %(default)s)')
    parser.add_argument('--mass-estimation', choices=('on', 'off'), default=None,
                        help='beyond the paper: learn each box mass from the pushes, use '
                        'the estimates in the clones and the planner, mark a box immovable '
                        "when it probably is (default: the preset's; robot: on)")
    flag(parser, RunSettings, 'belief_noise', metavar='S')
    flag(parser, RunSettings, 'immovable_fraction', metavar='F')
    parser.add_argument('--explore', type=float, default=None, metavar='P',
                        help='with --mass-estimation on: when no path is found, offer the '
                        'planner the boxes believed immovable that are light with '
                        "probability >= P, and plan again (default: the preset's; robot: "
                        f'{RunSettings().explore_probability:g}; 0: never)')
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
    for name in ('safety_margin', 'mass_threshold', 'waypoint_spacing', 'node_cost_scale'):
        flag(parser, PlannerSettings, name)
    parser.add_argument('--backing', action='store_true', dest='count_backing',
                        help='SVG, beyond the paper: weigh a pushed box with what lies in '
                        'the way it must move (default: its own mass, Eq. 2 as published)')
    flag(parser, PlannerSettings, 'rrt_time_budget')
    for name in ('midpoint_fallback', 'eq1_shift', 'edge_cost', 'keep_off', 'rrt_connect'):
        flag(parser, PlannerSettings, name)
