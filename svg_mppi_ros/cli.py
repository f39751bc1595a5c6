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
"""The ``svg-mppi`` command line: plan, make rooms, check worlds, run benchmarks."""

from __future__ import annotations

import argparse
from dataclasses import replace
import logging
import os
from pathlib import Path
import sys
import time
from typing import Sequence

# Before numpy loads: OpenBLAS threads would spin on the core the physics workers need.
os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')

from svg_mppi_ros import __version__  # noqa: E402
from svg_mppi_ros.bench import commands as bench_commands  # noqa: E402
from svg_mppi_ros.nodes.process import NODES as NODE_NAMES  # noqa: E402
from svg_mppi_ros.options import (add_run_settings, add_settings, add_world_source,  # noqa: E402
                                  METHODS, planner_settings, run_settings)
from svg_mppi_ros.planning import make_planner, PLANNER_NAMES, PlannerSettings  # noqa: E402
from svg_mppi_ros.share import resolve_world_file  # noqa: E402
from svg_mppi_ros.simulation.scenario import random_room  # noqa: E402
from svg_mppi_ros.text import json_text  # noqa: E402
from svg_mppi_ros.world import load_world, MASS_THRESHOLD, save_world, WorldFileError  # noqa: E402

__all__ = ['main']


def _cmd_plan(args: argparse.Namespace) -> int:
    world = load_world(resolve_world_file(args.world))
    settings = planner_settings(args)
    planner = make_planner(args.planner, settings, seed=args.seed)
    t0 = time.perf_counter()
    plan = planner.plan(world)
    elapsed = time.perf_counter() - t0
    roadmap = plan.roadmap if plan is not None else planner.build_roadmap(world)
    result = {
        'world': world.name,
        'planner': args.planner,
        'path_found': plan is not None,
        'planner_time_s': elapsed,
        'path_length_m': plan.length_m if plan else None,
        'cost': plan.cost if plan else None,
        'passage_nodes': roadmap.passage_count,
        'passage_nodes_on_path': len(plan.passage_ids) if plan else 0,
        'waypoints': plan.waypoints.round(4).tolist() if plan else [],
        'reason': '' if plan else (roadmap.reason or 'no path in the roadmap'),
    }
    if args.png:
        from svg_mppi_ros.bench.figures import save_plan_figure
        name = plan.planner if plan is not None else args.planner
        through = f', the path through {len(plan.passage_ids)}' if plan is not None else ''
        title = (f'{world.name}: {name.upper()}, {elapsed * 1e3:.1f} ms, '
                 f'{roadmap.passage_count} passage nodes{through}')
        save_plan_figure(args.png, world, roadmap, plan, settings, title)
        print(f'wrote {args.png}', file=sys.stderr)
    if args.json:
        print(json_text(result))
    else:
        if plan:
            print(f'{world.name}: {args.planner} found a path of {plan.length_m:.2f} m, '
                  f'cost {plan.cost:.2f}, {len(plan.waypoints)} waypoints, '
                  f'in {elapsed * 1e3:.1f} ms')
        else:
            print(f'{world.name}: {args.planner} found no path ({result["reason"]}), '
                  f'{elapsed * 1e3:.1f} ms')
    return 0 if plan else 1


def _cmd_scenario(args: argparse.Namespace) -> int:
    world = random_room(args.seed)
    save_world(world, args.out)
    movable = sum(1 for o in world.obstacles if not o.static)
    print(f'wrote {args.out}: {world.name}, {movable} movable and '
          f'{len(world.obstacles) - movable} static boxes (walls included)', file=sys.stderr)
    if args.png:
        from svg_mppi_ros.bench.figures import save_plan_figure
        settings = PlannerSettings()
        planner = make_planner('svg', settings)
        plan = planner.plan(world)
        roadmap = plan.roadmap if plan is not None else planner.build_roadmap(world)
        save_plan_figure(args.png, world, roadmap, plan, settings)
    return 0


def _cmd_check(args: argparse.Namespace) -> int:
    for path in args.worlds:
        world = load_world(resolve_world_file(path))
        movable = sum(1 for o in world.obstacles if not o.static)
        print(f'{path}: ok ({world.name}, {movable} movable, '
              f'{len(world.obstacles) - movable} static obstacles)')
    return 0


def _cmd_run(args: argparse.Namespace) -> int:
    from svg_mppi_ros.simulation.runner import run_closed_loop
    world = load_world(resolve_world_file(args.world))
    settings = replace(run_settings(args, args.seed), method=args.method)
    result = run_closed_loop(world, settings)
    if args.png:
        from svg_mppi_ros.bench.figures import save_run_figure
        save_run_figure(args.png, world, result, PlannerSettings())
        print(f'wrote {args.png}', file=sys.stderr)
    if args.beliefs_png:
        _save_run_beliefs(args.beliefs_png, result, settings)
        print(f'wrote {args.beliefs_png}', file=sys.stderr)
    if args.gif:
        from svg_mppi_ros.bench.figures import save_run_animation
        save_run_animation(args.gif, world, result, PlannerSettings())
        print(f'wrote {args.gif}', file=sys.stderr)
    print(json_text(result.summary()))
    return 0 if result.reached else 1


def _save_run_beliefs(path: str, result, settings) -> None:
    from svg_mppi_ros.bench.charts import save_belief_figure
    if not settings.mass_estimation:
        raise SystemExit('--beliefs-png: there are no beliefs to draw without '
                         '--mass-estimation on')
    histories: dict[str, list] = {}
    for t, name, mass, low, high in result.belief_history:
        histories.setdefault(name, []).append((t, mass, low, high))
    marks = {}
    for e in result.events:
        if e.obstacle is not None:
            marks.setdefault(e.obstacle, e.t)
    true = {name: b[0] for name, b in result.beliefs.items()}
    save_belief_figure(path, histories, true, settings.planner.mass_threshold, marks,
                       title=f'{result.world}: mass beliefs of the boxes pushed')


def _cmd_bag_beliefs(args: argparse.Namespace) -> int:
    from svg_mppi_ros.bench.charts import save_belief_figure
    from svg_mppi_ros.bench.bags import beliefs_from_bag
    world = load_world(resolve_world_file(args.world))
    out = beliefs_from_bag(args.bag, world)
    histories = {n: [(t, e.mass, e.low, e.high) for t, e in h] for n, h in out.replayed.items()}
    recorded: dict[str, list] = {}
    for t, estimates in out.recorded:
        for name, e in estimates.items():
            recorded.setdefault(name, []).append((t, e.mass))
    last = out.recorded[-1][1] if out.recorded else {}
    report = {name: {'replayed': {'mass_kg': h[-1][1].mass,
                                  'interval_kg': [h[-1][1].low, h[-1][1].high],
                                  'p_immovable': h[-1][1].p_immovable,
                                  'marked_at_s': out.marks.get(name)},
                     'recorded': None if name not in last else {
                         'mass_kg': last[name].mass,
                         'interval_kg': [last[name].low, last[name].high],
                         'p_immovable': last[name].p_immovable}}
              for name, h in out.replayed.items()}
    if args.png:
        true = {o.name: o.simulated_mass for o in world.obstacles if o.true_mass is not None}
        save_belief_figure(args.png, histories, true, MASS_THRESHOLD, out.marks,
                           title=f'{Path(args.bag).name}: mass beliefs replayed from the bag',
                           recorded=recorded)
        print(f'wrote {args.png}', file=sys.stderr)
    print(json_text(report))
    return 0


def _cmd_bag_record(args: argparse.Namespace) -> int:
    from svg_mppi_ros.graph.bag import record
    world = load_world(resolve_world_file(args.world)) if args.world else None
    counts = record(args.out, duration=args.duration, topics=args.topics,
                    storage=args.storage, world=world)
    print(json_text({'bag': args.out, 'messages': counts}))
    return 0


def _cmd_bag_play(args: argparse.Namespace) -> int:
    from svg_mppi_ros.graph.bag import play
    count = play(args.bag, rate=args.rate, loop=args.loop, clock=args.clock, topics=args.topics)
    print(json_text({'bag': args.bag, 'published': count}))
    return 0


def _cmd_bag_plot(args: argparse.Namespace) -> int:
    from svg_mppi_ros.bench.figures import save_run_figure
    from svg_mppi_ros.bench.bags import run_from_bag
    world = load_world(resolve_world_file(args.world))
    run = run_from_bag(args.bag, world)
    save_run_figure(args.png, world, run, PlannerSettings())
    print(json_text(run.summary()))
    return 0


def _cmd_bringup(args: argparse.Namespace) -> int:
    from svg_mppi_ros.graph.bringup import run_bringup
    extra = list(args.set)
    if args.reality or args.world_engine:
        if not args.sim:
            raise SystemExit("svg-mppi bringup: --reality and --world-engine are mock_vicon's: "
                             'they need --sim')
        extra = [f'mock_vicon:reality:={args.reality or "twin"}', *extra]
        if args.world_engine:
            extra.insert(1, f'mock_vicon:world_engine:={args.world_engine}')
    return run_bringup(args.sim, args.world, args.params_file, extra, args.record,
                       args.until_goal, args.timeout, args.png)


class _Help(argparse.HelpFormatter):
    """Help that ends every option's line with its default (choices show in its name)."""

    def _get_help_string(self, action: argparse.Action) -> str:
        text = action.help or ''
        default = action.default
        if ('%(default)' in text or not action.option_strings or default is None
                or default is False or default == '' or default == []
                or default == argparse.SUPPRESS):
            return text
        return f'{text} (default: %(default)s)'


def _with_help_formatter(parser: argparse.ArgumentParser) -> None:
    parser.formatter_class = _Help
    for action in parser._actions:
        if isinstance(action, argparse._SubParsersAction):
            for child in action.choices.values():
                _with_help_formatter(child)


def build_parser() -> argparse.ArgumentParser:
    """Return the argument parser of ``svg-mppi``."""
    from svg_mppi_ros.mppi.anytime import AnytimeSettings
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    parser = argparse.ArgumentParser(prog='svg-mppi', description=__doc__)
    parser.add_argument('-v', '--verbose', action='store_true', help='debug logging')
    parser.add_argument('--version', action='version', version=f'%(prog)s {__version__}')
    sub = parser.add_subparsers(dest='command', required=True)

    plan = sub.add_parser('plan', help='plan a path on a world file')
    plan.add_argument('world', help='world YAML file')
    plan.add_argument('--planner', choices=PLANNER_NAMES, default='svg',
                      help='global planner: SVG or a baseline of the paper')
    plan.add_argument('--png', help='write a picture of the graph and path here')
    plan.add_argument('--json', action='store_true', help='print the result as JSON')
    plan.add_argument('--seed', type=int, default=0, help='B-RRT sampler seed')
    add_settings(plan)
    plan.set_defaults(func=_cmd_plan)

    scenario = sub.add_parser('scenario', help='write a random paper-protocol room')
    scenario.add_argument('--seed', type=int, required=True,
                          help='room seed (Table I uses 0-49)')
    scenario.add_argument('--out', required=True, help='world YAML file to write')
    scenario.add_argument('--png', help='also draw it, with the SVG plan')
    scenario.set_defaults(func=_cmd_scenario)

    run = sub.add_parser('run', help='closed loop: plan, control, simulate, replan')
    run.add_argument('world', help='world YAML file')
    run.add_argument('--method', default='svg-mppi',
                     choices=METHODS, help="planner and clone policy, as the paper's Table I")
    run.add_argument('--seed', type=int, default=0, help='MPPI sampler and B-RRT seed')
    add_run_settings(run)
    run.add_argument('--png', help='picture of the run')
    run.add_argument('--gif', help='animation of the run')
    run.add_argument('--beliefs-png', help='with --mass-estimation on: picture of the mass '
                     'belief of every box pushed, against time')
    run.set_defaults(func=_cmd_run)

    check = sub.add_parser('check', help='validate world files')
    check.add_argument('worlds', nargs='+',
                       help='world files (paths, or names under config/worlds)')
    check.set_defaults(func=_cmd_check)

    bench = sub.add_parser('bench', help='benchmarks')
    bench_sub = bench.add_subparsers(dest='bench', required=True)
    planners = bench_sub.add_parser('planners', help="the paper's planner table")
    add_world_source(planners)
    planners.add_argument('--planners', default=','.join(PLANNER_NAMES),
                          help=f'comma separated, of {",".join(PLANNER_NAMES)}')
    planners.add_argument('--out', required=True, help='output folder')
    add_settings(planners)
    planners.set_defaults(func=bench_commands.planners)

    loop = bench_sub.add_parser('closed-loop', help="the paper's Table I in closed loop")
    add_world_source(loop)
    loop.add_argument('--methods', default=','.join(METHODS),
                      help=f'comma separated, of {",".join(METHODS)}')
    loop.add_argument('--workers', type=int, default=2, help='runs in parallel')
    loop.add_argument('--mppi-seed', type=int, default=0,
                      help="seed of every run's MPPI sampler (the rooms, --seed, and their "
                      'wrong beliefs stay); another value measures how much the results '
                      'owe to chance (default %(default)s)')
    add_run_settings(loop)
    loop.add_argument('--out', required=True, help='output folder (resumable)')
    loop.set_defaults(func=bench_commands.closed_loop)

    compare = bench_sub.add_parser('compare', help='Table I of stored closed-loop folders '
                                   "(one per protocol) beside the paper's")
    compare.add_argument('folders', nargs='+', help='closed-loop output folders')
    compare.add_argument('--png', help='also write the table as a bar chart here')
    compare.set_defaults(func=bench_commands.compare)

    mppi = bench_sub.add_parser('mppi', help='time MPPI updates in closed-loop runs')
    add_world_source(mppi)
    mppi.add_argument('--samples', default=str(MPPISettings().samples),
                      help='sample counts K, comma separated')
    mppi.add_argument('--cycles', type=int, default=100, help='control cycles per world')
    mppi.add_argument('--workers', type=int, default=2, help='physics worker processes')
    mppi.add_argument('--anytime', action='store_true',
                      help='let K follow the update times (each --samples value is the most '
                      'K may reach), as the controller node does by default')
    mppi.add_argument('--update-budget', type=float, default=AnytimeSettings().update_budget,
                      help='with --anytime: wall time an update may take [s] (default '
                      '%(default)s)')
    mppi.add_argument('--min-samples', type=int, default=AnytimeSettings().min_samples,
                      help='with --anytime: the least K (default %(default)s)')
    mppi.add_argument('--accuracy', action='store_true',
                      help='also roll every batch out at 100 solver iterations and report '
                      'the final robot and box pose errors against it (slower)')
    mppi.add_argument('--out', required=True, help='output folder')
    mppi.set_defaults(func=bench_commands.mppi)

    graph = bench_sub.add_parser('graph', help='the node graph over DDS: cmd_vel gaps while '
                                 'MPPI runs')
    graph.add_argument('--worlds', nargs='+', default=['hallway.yaml'],
                       help='world files (paths or names in config/worlds)')
    graph.add_argument('--command-rates', type=float, nargs='+', default=[12.5, 25.0],
                       help='controller command_rate values to time [Hz]')
    graph.add_argument('--command-type', choices=('auto', 'twist', 'twist_stamped'),
                       default='auto', help="the controller's command_type")
    graph.add_argument('--duration', type=float, default=60.0,
                       help='longest timing window per run, from the first command [s]')
    graph.add_argument('--busy', type=int, default=0,
                       help='processes spinning a core each while the commands are timed '
                            '(CPU starvation)')
    graph.add_argument('--mass-estimation', choices=('on', 'off'), default='on',
                       help='the monitor runs the mass estimator (default %(default)s, as '
                       'the node does)')
    graph.add_argument('--out', default='out/bench_graph', help='folder for graph.json')
    graph.set_defaults(func=bench_commands.graph)

    stop = bench_sub.add_parser('shutdown', help='Ctrl-C each node at random moments (start-up '
                                'included); judge every exit: code, time, tracebacks, leaks')
    stop.add_argument('--nodes', nargs='+', choices=NODE_NAMES, default=list(NODE_NAMES),
                      help='nodes to interrupt')
    stop.add_argument('--cycles', type=int, default=50, help='start/Ctrl-C cycles per node')
    stop.add_argument('--world', default='hallway.yaml',
                      help='world file (a path or a name in config/worlds)')
    stop.add_argument('--seed', type=int, default=0, help='seed of the random moments')
    stop.add_argument('--busy', type=int, default=0,
                      help='`yes > /dev/null` processes running beside it')
    stop.add_argument('--start', choices=('launch', 'direct'), default='launch',
                      help='start each node as the launch files do (through env, its stop '
                      'signals held until it takes them) or directly, as ros2 run does')
    stop.add_argument('--out', default='out/bench_shutdown', help='folder for shutdown.json')
    stop.set_defaults(func=bench_commands.shutdown)

    bag = sub.add_parser('bag', help='record and replay topics (rosbag2: MCAP or sqlite3)')
    bag_sub = bag.add_subparsers(dest='bag', required=True)
    rec = bag_sub.add_parser('record', help='record topics into a new bag folder')
    rec.add_argument('out', help='bag folder to create (never overwritten)')
    rec.add_argument('--duration', type=float, help='seconds to record (none: until Ctrl-C)')
    rec.add_argument('--topics', nargs='*', default=[], help='only these (none: all)')
    rec.add_argument('--storage', choices=('mcap', 'sqlite3'), default='mcap',
                     help='rosbag2 storage plugin')
    rec.add_argument('--world', help="subscribe to this world's topics from the start")
    rec.set_defaults(func=_cmd_bag_record)
    ply = bag_sub.add_parser('play', help='publish a bag with its original timing')
    ply.add_argument('bag', help='bag folder')
    ply.add_argument('--rate', type=float, default=1.0, help='speed factor')
    ply.add_argument('--loop', action='store_true', help='start again at the end')
    ply.add_argument('--clock', action='store_true', help='publish /clock from the bag time')
    ply.add_argument('--topics', nargs='*', default=[], help='only these (none: all)')
    ply.set_defaults(func=_cmd_bag_play)
    beliefs = bag_sub.add_parser('beliefs', help="replay a recorded run's poses and "
                                 'commands into the mass estimator; compare with the '
                                 'beliefs the monitor published')
    beliefs.add_argument('bag', help='bag folder')
    beliefs.add_argument('--world', required=True, help='the world file of the run')
    beliefs.add_argument('--png', help='picture of the beliefs against time')
    beliefs.set_defaults(func=_cmd_bag_beliefs)
    plot = bag_sub.add_parser('plot', help='picture of a recorded run')
    plot.add_argument('bag', help='bag folder')
    plot.add_argument('--world', required=True, help='the world file of the run')
    plot.add_argument('--png', required=True, help='picture to write')
    plot.set_defaults(func=_cmd_bag_plot)

    bringup = sub.add_parser('bringup', help='start the nodes, as ros2 launch would')
    bringup.add_argument('--sim', action='store_true', help='also start mock_vicon')
    bringup.add_argument('--world', help="world file (none: the params file's)")
    bringup.add_argument('--params-file', help='parameters of every node (none: the '
                         "package's config/svg_mppi.yaml)")
    bringup.add_argument('--set', action='append', default=[], metavar='[NODE:]NAME:=VALUE',
                         help='override a parameter (of one node, or of all)')
    bringup.add_argument('--record', help='record every topic into this new bag folder')
    bringup.add_argument('--until-goal', action='store_true',
                         help='stop when the robot reaches the goal (exit 1 if it does not)')
    bringup.add_argument('--timeout', type=float, default=170.0,
                         help='with --until-goal: give up after this many seconds')
    bringup.add_argument('--png', help='with --record: picture of the executed trajectory')
    bringup.add_argument('--reality', choices=('twin', 'lab', 'harsh'), default='',
                         help="with --sim: mock_vicon's world (simulation.reality; default "
                         'twin)')
    bringup.add_argument('--world-engine', choices=('', 'pybullet', 'mujoco'), default='',
                         help="with --sim: mock_vicon's engine (default: the reality's)")
    bringup.set_defaults(func=_cmd_bringup)
    _with_help_formatter(parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``svg-mppi``; world file errors end with exit code 2 and one clear line."""
    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format='%(levelname)s %(name)s: %(message)s')
    try:
        if args.func.__module__ == bench_commands.__name__ and getattr(args, 'out', None):
            from svg_mppi_ros.bench.provenance import record_provenance
            record_provenance(args.out, sys.argv[1:] if argv is None else list(argv))
        return args.func(args)
    except WorldFileError as error:
        print(f'svg-mppi: invalid world file: {error}', file=sys.stderr)
        return 2
    except (OSError, RuntimeError) as error:
        print(f'svg-mppi: {error}', file=sys.stderr)
        return 2
    except ValueError as error:
        print(f'svg-mppi: {error}', file=sys.stderr)
        return 2


if __name__ == '__main__':
    sys.exit(main())
