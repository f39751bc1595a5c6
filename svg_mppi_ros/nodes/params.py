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
Every node parameter, declared from one table with a description, unit and range.

A parameter that is a setting of the core (a field of a settings dataclass) is built
from that field (:meth:`Param.of`): its default, range and description are the field's,
written once (svg_mppi_ros/settings.py). The others belong to the nodes alone (rates,
timeouts, topics) and are written here.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any, Callable, Mapping, Sequence

from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                SetParametersResult)
from rclpy.node import Node

from svg_mppi_ros.monitoring.estimation import EstimationSettings
from svg_mppi_ros.monitoring.monitor import MonitorSettings
from svg_mppi_ros.monitoring.replanning import ReplanSettings
from svg_mppi_ros.mppi.anytime import AnytimeSettings
from svg_mppi_ros.mppi.controller import ControllerSettings
from svg_mppi_ros.mppi.critics import CRITICS
from svg_mppi_ros.mppi.critics.base import key_of
from svg_mppi_ros.mppi.optimizer import CostWeights, MPPISettings
from svg_mppi_ros.planning import PLANNER_NAMES, PlannerSettings
from svg_mppi_ros.poses import STAMP_SOURCES
from svg_mppi_ros.settings import default_of, GOAL_TOLERANCE_SPEC, NON_MOVABLE_MASS, \
    NON_MOVABLE_MASS_SPEC, spec_of

__all__ = [
    'COMMAND_TYPES', 'CONTROLLER', 'MOCK_VICON', 'MONITOR', 'PLANNER', 'Param', 'cost_weights',
    'declare', 'estimation_settings', 'monitor_settings', 'mppi_settings', 'planner_settings',
    'read', 'screen',
    'validate',
]

Value = float | int | str | bool
COMMAND_TYPES = ('auto', 'twist', 'twist_stamped')


@dataclass(frozen=True, slots=True)
class Param:
    """
    One declared parameter.

    :param default: its value and, by its Python type, its ROS type (0.3, never 0).
    :param low: inclusive lower bound of a number; ``high`` the upper one.
    :param choices: the allowed values of a string.
    :param read_only: cannot change while the node runs.
    """

    name: str
    default: Value
    description: str
    low: float | None = None
    high: float | None = None
    choices: tuple[str, ...] = ()
    read_only: bool = False
    above: bool = False               # ``low`` itself is refused (a positive number)

    @classmethod
    def of(cls, settings: type, field: str, name: str | None = None, *,
           read_only: bool = False, note: str = '') -> Param:
        """
        Return the parameter of setting ``field`` of the dataclass ``settings``.

        ``name`` defaults to the field's; ``note`` is added to its description (what
        it means on the node).
        """
        spec = spec_of(settings, field)
        default = default_of(settings, field)
        if default is None:
            default = 0.0 if spec.low is not None else ''    # ROS has no None: 0 = off
        low, high = spec.low, spec.high
        if isinstance(default, (int, float)) and not isinstance(default, bool):
            high = high if high is not None else (2 ** 31 - 1 if isinstance(default, int)
                                                  else 1e9)
        text = spec.text() + (f' {note}' if note else '')
        return cls(name or field, default, text, low, high, spec.choices, read_only,
                   spec.above)

    def descriptor(self) -> ParameterDescriptor:
        """Return the ROS descriptor: description, range, read-only flag."""
        text = self.description
        if self.choices:
            text += f' One of: {", ".join(self.choices)}.'
        d = ParameterDescriptor(name=self.name, description=text, read_only=self.read_only)
        if self.low is not None and self.high is not None:
            if isinstance(self.default, bool):
                pass
            elif isinstance(self.default, int):
                d.integer_range = [IntegerRange(from_value=int(self.low),
                                                to_value=int(self.high), step=1)]
            elif isinstance(self.default, float):
                d.floating_point_range = [FloatingPointRange(
                    from_value=float(self.low), to_value=float(self.high), step=0.0)]
        return d

    def check(self, value: Any) -> str | None:
        """Return why ``value`` is not acceptable, or ``None``."""
        if self.choices and value not in self.choices:
            return f'{self.name}: {value!r} is not one of {", ".join(self.choices)}'
        if isinstance(value, (int, float)) and not isinstance(value, bool):
            if self.low is not None and value < self.low:
                return f'{self.name}: {value!r} is below {self.low}'
            if self.above and value == self.low:
                return f'{self.name}: {value!r} must be above {self.low}'
            if self.high is not None and value > self.high:
                return f'{self.name}: {value!r} is above {self.high}'
        return None


WORLD_FILE = Param('world_file', '', 'World YAML file (docs/world_format.md): robot, obstacles, '
                   'topics, goal, frame.', read_only=True)
POSE_TIMEOUT = Param('pose_timeout', 0.5, "The robot's pose older than this counts as "
                     'missing and stops it; an obstacle older than this is held at its last '
                     'valid pose [s].', 0.01, 10.0)
OBSTACLE_POSE_TIMEOUT = Param('obstacle_pose_timeout', 10.0, 'An obstacle with no valid pose '
                              'for this long is unknown: kept at its last pose, believed '
                              'immovable [s].', 0.01, 3600.0)
STAMP_SOURCE = Param('stamp_source', 'header', 'When a pose counts as measured: its '
                     'header.stamp (needs the motion-capture clock synchronised, e.g. '
                     'chrony) or its arrival here.', choices=STAMP_SOURCES, read_only=True)
POSE_RATE = Param('pose_rate', 50.0, 'How often the latest pose of every tracked body is '
                  'taken in, whatever rate motion capture publishes at [Hz].', 1.0, 500.0,
                  read_only=True)
POSES = (POSE_TIMEOUT, OBSTACLE_POSE_TIMEOUT, STAMP_SOURCE, POSE_RATE)
NON_MOVABLE = Param('non_movable_mass', NON_MOVABLE_MASS, NON_MOVABLE_MASS_SPEC.text(),
                    NON_MOVABLE_MASS_SPEC.low, NON_MOVABLE_MASS_SPEC.high)
MASS_THRESHOLD = Param.of(PlannerSettings, 'mass_threshold', note='The monitor, the '
                          "estimator and the clones' binary policy take the planner's.")
GOAL_TOLERANCE = Param('goal_tolerance', default_of(ControllerSettings, 'goal_tolerance'),
                       GOAL_TOLERANCE_SPEC.text(), GOAL_TOLERANCE_SPEC.low,
                       GOAL_TOLERANCE_SPEC.high)

# The mass estimator's prior: the monitor's (mass_estimation), and the planner's for
# exploring (explore_probability) a box never pushed; give both nodes the same values.
PRIOR = (
    Param.of(EstimationSettings, 'prior_sigma', 'estimation_prior_sigma', read_only=True),
    Param.of(EstimationSettings, 'prior_outlier', 'estimation_prior_outlier', read_only=True),
)

_P = PlannerSettings()
PLANNER: tuple[Param, ...] = (
    WORLD_FILE, *POSES, NON_MOVABLE, MASS_THRESHOLD,
    Param('plan_on_start', False, "Plan to the world file's goal once every pose has "
          'arrived (true in simulation); false: wait for a goal on goal_pose.',
          read_only=True),
    Param('planner', 'svg', 'Global planner (Sec. III-A; baselines Sec. IV-B).',
          choices=PLANNER_NAMES),
    *(Param.of(PlannerSettings, f) for f in (
        'safety_margin', 'fallback_margin', 'waypoint_spacing', 'count_backing',
        'node_cost_scale', 'midpoint_fallback', 'edge_cost')),
    Param('rrt_seed', 0, 'Seed of the B-RRT sampler.', 0, 2**31 - 1),
    Param('markers_period', 1.0, 'Obstacle markers are republished this often [s].',
          0.05, 60.0),
    Param.of(ReplanSettings, 'hysteresis', 'replan_hysteresis',
             note='The estimates come on svg_mppi/mass_beliefs.'),
    Param.of(ReplanSettings, 'explore_probability',
             note='The boxes offered are in the records on svg_mppi/beliefs and on '
             'svg_mppi/explored.'),
    *PRIOR,
)

_M = MPPISettings()
_W = CostWeights()
CONTROLLER: tuple[Param, ...] = (
    WORLD_FILE, *POSES, NON_MOVABLE, MASS_THRESHOLD, GOAL_TOLERANCE,
    Param('control_rate', 12.5, 'Rate of the MPPI updates; its period is the MPPI step dt '
          '[Hz].', 1.0, 100.0, read_only=True),
    Param('command_rate', 12.5, 'Rate of cmd_vel, at least control_rate: each tick sends '
          'the element of the latest MPPI plan due then (25 keeps a base with a 0.1 s '
          'command timeout fed) [Hz].', 1.0, 200.0, read_only=True),
    Param('command_type', 'auto', 'Message type of cmd_vel: auto takes the type of the '
          'subscribers already on the topic (Twist if none; Clearpath Jazzy takes '
          'TwistStamped).', choices=COMMAND_TYPES, read_only=True),
    Param('base_frame', 'base_link', 'header.frame_id of a TwistStamped command.',
          read_only=True),
    Param.of(MPPISettings, 'samples', note='Up to max_samples: fixed K with adapt_samples '
             'off, the K it starts from with it on.'),
    Param('adapt_samples', True, 'Anytime MPPI: K follows the measured update times, '
          'between min_samples and max_samples, so an update fits update_budget whatever '
          'the scene.'),
    Param.of(AnytimeSettings, 'update_budget'),
    Param.of(AnytimeSettings, 'min_samples'),
    Param.of(AnytimeSettings, 'max_samples', read_only=True,
             note='The clones built at start: K can be raised to it while running.'),
    Param.of(MPPISettings, 'horizon', read_only=True),
    Param.of(MPPISettings, 'temperature'),
    Param('vx_min', _M.u_min[0], 'Lowest forward velocity MPPI may command [m/s] '
          '(negative: backwards).', -2.0, 0.0),
    Param('vx_max', _M.u_max[0], 'Highest forward velocity MPPI may command [m/s] (0.2 '
          'for a cautious first run).', 0.0, 2.0),
    Param('vy_min', _M.u_min[1], 'Lowest sideways velocity [m/s].', -2.0, 0.0),
    Param('vy_max', _M.u_max[1], 'Highest sideways velocity [m/s].', 0.0, 2.0),
    Param('wz_min', _M.u_min[2], 'Lowest yaw rate [rad/s].', -4.0, 0.0),
    Param('wz_max', _M.u_max[2], 'Highest yaw rate [rad/s].', 0.0, 4.0),
    Param('noise_sigma_vx', _M.noise_sigma[0], 'Sampling std of vx [m/s].', 0.0, 2.0),
    Param('noise_sigma_vy', _M.noise_sigma[1], 'Sampling std of vy [m/s].', 0.0, 2.0),
    Param('noise_sigma_wz', _M.noise_sigma[2], 'Sampling std of wz [rad/s].', 0.0, 4.0),
    Param.of(MPPISettings, 'sampler'),
    Param.of(MPPISettings, 'physics_margin'),
    Param.of(MPPISettings, 'physics_max'),
    Param.of(MPPISettings, 'physics_iterations', read_only=True),
    *(Param(CostWeights.parameter(key_of(critic)), getattr(_W, key_of(critic)),
            f'Weight of {critic.SUMMARY}.', 0.0, 1e6) for critic in CRITICS),
    *(Param(CostWeights.parameter(f'{key_of(critic)}_{name}'),
            getattr(_W, f'{key_of(critic)}_{name}'), option.description, option.low,
            option.high) for critic in CRITICS for name, option in critic.OPTIONS.items()),
    Param.of(MPPISettings, 'clearance_measure', 'path_clearance.measure'),
    Param('movability', 'continuous', 'Masses in the clones: continuous (SVG-MPPI), binary '
          '(BVG/B-RRT-MPPI), none (NVG-MPPI).', choices=('continuous', 'binary', 'none')),
    Param.of(ControllerSettings, 'nominal_mass'),
    Param('workers', 2, 'Processes stepping the pybullet clones (1: in the node).', 1, 64,
          read_only=True),
    Param('rollouts_period', 0.5, '/svg_mppi/rollouts is published at most this often [s].',
          0.05, 60.0),
    Param('rollouts_shown', 16, 'Sampled rollouts drawn on /svg_mppi/rollouts.', 0, 4096),
    Param('diagnostics_period', 1.0, 'Loop-time figures on /diagnostics this often [s].',
          0.1, 60.0),
    Param.of(MPPISettings, 'seed', read_only=True),
)

MONITOR: tuple[Param, ...] = (
    WORLD_FILE, *POSES, NON_MOVABLE, GOAL_TOLERANCE, MASS_THRESHOLD,
    Param('odom_timeout', 2.0, 'No odometry for this long: said once, and the conditions '
          'that need wheel velocities (stalled, slipping) are off until it returns [s].',
          0.1, 60.0),
    Param('diagnostics_period', 1.0, 'Status on /diagnostics this often [s].', 0.1, 60.0),
    *(Param.of(MonitorSettings, f) for f in (
        'epsilon', 'deviation', 'slip', 'tau_replan', 'contact_distance', 'progress_window',
        'progress_radius', 'progress_name_distance', 'progress_needs_command')),
    Param('rate', 12.5, 'Rate at which the conditions are judged [Hz].', 0.5, 200.0,
          read_only=True),
    Param('retry_period', 1.0, 'An unanswered or absent /svg_mppi/replan is retried this '
          'often [s].', 0.05, 60.0),
    Param('mass_estimation', True, "Beyond the paper: learn every movable box's mass "
          'from the pushes (pybullet replays of each cycle), publish the beliefs on '
          'svg_mppi/mass_beliefs for the planner and the controller, and mark a box '
          'immovable as soon as it probably is; the conditions above stay as they are '
          "(false: the paper's monitor alone).", read_only=True),
    *PRIOR,
    *(Param.of(EstimationSettings, f, f'estimation_{f}', read_only=True) for f in (
        'position_noise', 'yaw_noise', 'immovable_probability', 'stall_time',
        'stall_evidence')),
    Param('beliefs_period', 0.5, 'Mass beliefs go out on svg_mppi/mass_beliefs, '
          '/diagnostics and svg_mppi/mass_markers this often [s].', 0.05, 60.0),
)


def estimation_settings(values: Mapping[str, Value]) -> EstimationSettings:
    """Return the mass estimator's settings from the monitor's parameter values."""
    return EstimationSettings(prior_sigma=float(values['estimation_prior_sigma']),
                              prior_outlier=float(values['estimation_prior_outlier']),
                              position_noise=float(values['estimation_position_noise']),
                              yaw_noise=float(values['estimation_yaw_noise']),
                              immovable_probability=float(
                                  values['estimation_immovable_probability']),
                              stall_time=float(values['estimation_stall_time']),
                              stall_evidence=float(values['estimation_stall_evidence']))


MOCK_VICON: tuple[Param, ...] = (
    WORLD_FILE,
    Param('occluded', '', 'Bodies whose poses are withheld, comma-separated names (a '
          'fault to test with).'),
    Param('occlude_in_contact', 0.0, "Withhold a box's pose while the robot's footprint "
          'is within this distance of it, as a pushing robot hides it; 0 = never [m].',
          0.0, 2.0),
    Param('occluded_as', 'silence', 'What an occluded body publishes: nothing, or a pose at '
          'the origin with a zero quaternion (what Vicon bridges send).',
          choices=('silence', 'origin')),
    Param('rate', 100.0, 'Rate of the PoseStamped topics [Hz].', 1.0, 1000.0, read_only=True),
    Param('sim_dt', 0.08, 'Physics step of the simulated world [s] (the box-pushing set-up '
          'of docs/physics.md is measured at 0.08).', 0.001, 0.2, read_only=True),
    Param('iterations', 20, 'Solver iterations of the simulated world.', 1, 500,
          read_only=True),
    Param('cmd_timeout', 0.5, 'Watchdog: zero velocity when /cmd_vel is silent this long '
          '[s].', 0.01, 10.0),
    Param('publish_clock', False, 'Publish /clock with the simulated time (for '
          'use_sim_time).', read_only=True),
    Param('reality', 'twin', "How far the simulated world is from the controller's model "
          '(simulation.reality): twin (its own model), lab (MuJoCo, the platform model '
          'with 30 ms latency, 0.5 mm Vicon noise, friction off by lognormal(0, 0.2)), '
          'harsh (100 ms, 3 mm, 10 % of frames lost, friction and true masses off).',
          choices=('twin', 'lab', 'harsh'), read_only=True),
    Param('world_engine', '', "The simulated world's engine; '': the reality preset's "
          '(mujoco needs the sim extra).', choices=('', 'pybullet', 'mujoco'),
          read_only=True),
    Param('odom_frame', 'odom', 'frame_id of /odom.', read_only=True),
    Param('base_frame', 'base_link', 'child_frame_id of /odom.', read_only=True),
)


def declare(node: Node, params: Sequence[Param]) -> None:
    """Declare every parameter of the table on ``node``."""
    for p in params:
        node.declare_parameter(p.name, p.default, p.descriptor())


def read(node: Node, params: Sequence[Param]) -> dict[str, Value]:
    """Return the current value of every parameter of the table."""
    return {p.name: node.get_parameter(p.name).value for p in params}


def validate(params: Sequence[Param], changes: Mapping[str, Any]) -> str | None:
    """Return why a set of changes must be refused (first problem), or ``None``."""
    table = {p.name: p for p in params}
    for name, value in changes.items():
        if name in table:
            problem = table[name].check(value)
            if problem:
                return problem
    return None


def screen(params: Sequence[Param], values: Mapping[str, Value], changes,
           build: Callable[[dict[str, Value]], object]) -> SetParametersResult:
    """
    Decide on a set of parameter changes (an on-set-parameters callback's answer).

    Refused, with the reason, when a value breaks its range or choices, or when ``build``
    (the node's settings from the would-be values) raises ``ValueError``.
    """
    proposed = {p.name: p.value for p in changes}
    problem = validate(params, proposed)
    if problem is None:
        try:
            build(dict(values, **proposed))
        except ValueError as error:
            problem = str(error)
    return SetParametersResult(successful=problem is None, reason=problem or '')


def planner_settings(values: Mapping[str, Value]) -> PlannerSettings:
    """Return the planner's settings from its parameter values."""
    return PlannerSettings(safety_margin=float(values['safety_margin']),
                           mass_threshold=float(values['mass_threshold']),
                           waypoint_spacing=float(values['waypoint_spacing']),
                           fallback_margin=float(values['fallback_margin']) or None,
                           count_backing=bool(values['count_backing']),
                           node_cost_scale=float(values['node_cost_scale']),
                           midpoint_fallback=bool(values['midpoint_fallback']),
                           edge_cost=bool(values['edge_cost']))


def cost_weights(values: Mapping[str, Value]) -> CostWeights:
    """Return the MPPI cost weights from their parameters (:meth:`CostWeights.parameter`)."""
    return CostWeights(**{field: float(values[name])
                          for name, field in CostWeights.parameters().items()})


def mppi_settings(values: Mapping[str, Value], base: MPPISettings = MPPISettings()
                  ) -> MPPISettings:
    """Return MPPI settings from the controller's parameter values."""
    return replace(base, samples=int(values['samples']), horizon=int(values['horizon']),
                   dt=1.0 / float(values['control_rate']),
                   temperature=float(values['temperature']),
                   u_min=(float(values['vx_min']), float(values['vy_min']),
                          float(values['wz_min'])),
                   u_max=(float(values['vx_max']), float(values['vy_max']),
                          float(values['wz_max'])),
                   noise_sigma=(float(values['noise_sigma_vx']),
                                float(values['noise_sigma_vy']),
                                float(values['noise_sigma_wz'])),
                   sampler=str(values['sampler']),
                   physics_margin=float(values['physics_margin']),
                   physics_max=float(values['physics_max']),
                   physics_iterations=int(values['physics_iterations']),
                   clearance_measure=str(values['path_clearance.measure']),
                   seed=int(values['seed']),
                   weights=cost_weights(values))


def anytime_settings(values: Mapping[str, Value]) -> AnytimeSettings | None:
    """Return the controller's anytime settings, ``None`` with adapt_samples off."""
    if not bool(values['adapt_samples']):
        return None
    return AnytimeSettings(update_budget=float(values['update_budget']),
                           min_samples=min(int(values['min_samples']),
                                           int(values['max_samples'])),
                           max_samples=int(values['max_samples']))


def monitor_settings(values: Mapping[str, Value]) -> MonitorSettings:
    """Return the movability monitor's settings from its parameter values."""
    return MonitorSettings(epsilon=float(values['epsilon']),
                           deviation=float(values['deviation']), slip=float(values['slip']),
                           tau_replan=float(values['tau_replan']),
                           contact_distance=max(1e-6, float(values['contact_distance'])),
                           progress_window=float(values['progress_window']),
                           progress_radius=float(values['progress_radius']),
                           progress_name_distance=float(values['progress_name_distance']),
                           progress_needs_command=bool(values['progress_needs_command']))


NODES: dict[str, tuple[Param, ...]] = {'global_planner': PLANNER, 'controller': CONTROLLER,
                                       'movability_monitor': MONITOR, 'mock_vicon': MOCK_VICON}


def _cell(value: Value | float | None) -> str:
    if value is None:
        return ''
    if isinstance(value, bool):
        return 'true' if value else 'false'
    if isinstance(value, str):
        return f'`{value}`' if value else "`''`"
    return f'{value:g}' if isinstance(value, float) else str(value)


def markdown() -> str:
    """
    Return docs/parameters.md: every node's parameters, from the tables above.

    ``python -m svg_mppi_ros.nodes.params > docs/parameters.md`` writes it; a test fails
    when the file and the tables differ.
    """
    lines = ['# Node parameters', '',
             'Generated from `svg_mppi_ros/nodes/params.py` (`python -m '
             'svg_mppi_ros.nodes.params > docs/parameters.md`); `config/svg_mppi.yaml` '
             'holds every one at its default. A parameter marked read-only is set at '
             'start; the others can be changed while the node runs (`ros2 param set`), '
             'and a value out of range is refused with the reason. `ros2 param describe '
             '<node> <name>` gives the same description and range.', '']
    for node, table in NODES.items():
        lines += [f'## {node}', '', '| name | default | range or choices | read-only | '
                  'meaning |', '| --- | --- | --- | --- | --- |']
        for p in table:
            if p.choices:
                allowed = ', '.join(f'`{c}`' for c in p.choices)
            elif p.low is not None and p.high is not None:
                allowed = f'{"> " if p.above else ""}{_cell(p.low)} to {_cell(p.high)}'
            else:
                allowed = ''
            meaning = p.description.replace('|', '\\|')
            lines.append(f'| `{p.name}` | {_cell(p.default)} | {allowed} | '
                         f'{"yes" if p.read_only else ""} | {meaning} |')
        lines.append('')
    return '\n'.join(lines)


if __name__ == '__main__':
    print(markdown(), end='')
