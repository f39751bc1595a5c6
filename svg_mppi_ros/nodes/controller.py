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
"""``controller``: MPPI over pybullet clones; cmd_vel from a fixed-rate timer."""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
import re
import threading
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
import rclpy
from rclpy.node import Node
from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.mppi.batch import RobotState
from svg_mppi_ros.mppi.controller import Controller, ControllerSettings, make_engine
from svg_mppi_ros.nodes import params, qos, topics
from svg_mppi_ros.nodes.commands import CommandPublisher, KINDS
from svg_mppi_ros.nodes.common import BeliefInput, block_sigint, checked_waypoints, \
    load_world_parameter, NodeStartError, now_seconds, PATH_BYTES, PoseInput, Repeats, \
    run_node, subscribe_bounded
from svg_mppi_ros.nodes.conversions import rollout_markers
from svg_mppi_ros.world import Movability, World
from visualization_msgs.msg import MarkerArray

__all__ = ['ControllerNode', 'main']

_NUMBERS = re.compile(r'\d+(\.\d+)?')


@dataclass(frozen=True, slots=True)
class Decision:
    """The latest MPPI update: its control sequence from ``stamp`` on, every ``dt``."""

    stamp: float
    plan: FloatArray
    reason: str


class ControllerNode(Node):
    """
    Publishes ``cmd_vel`` every command period; MPPI runs beside it on the latest snapshot.

    The publishing timer runs in the executor, the MPPI update on its own thread, so a
    slow update never delays a command: the timer sends the element of the latest MPPI
    plan that is due now, or zero when the path is missing, the robot's pose is stale
    or refused, the goal is reached, or the plan has run out. Obstacles whose poses
    drop out are held at their last valid pose (:class:`~svg_mppi_ros.poses.PoseBook`).
    """

    def __init__(self) -> None:
        super().__init__('controller')
        params.declare(self, params.CONTROLLER)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.CONTROLLER)
        self.settings = self._settings(self.values)
        self.dt = 1.0 / float(self.values['control_rate'])
        self.command_period = 1.0 / float(self.values['command_rate'])
        if self.command_period > self.dt + 1e-9:
            raise NodeStartError(f'command_rate {self.values["command_rate"]} Hz is below '
                                 f'control_rate {self.values["control_rate"]} Hz: every MPPI '
                                 'step needs a command')
        self.poses = PoseInput(self, self.world)
        self.refusals = Repeats()
        self.lock = threading.Lock()
        self.waypoints: FloatArray | None = None
        self.decision: Decision | None = None
        self.pending: ControllerSettings | None = None
        self.loop_times: deque[float] = deque(maxlen=500)
        self.loop_samples: deque[int] = deque(maxlen=500)
        self.last_reason = ''
        self.last_kind = ''
        self.last_rollouts = 0.0
        self.held: tuple[str, ...] = ()
        self.unknown: tuple[str, ...] = ()
        self.command_why = ''
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)

        self.command = CommandPublisher(self, topics.CMD_VEL, str(self.values['command_type']),
                                        str(self.values['base_frame']), qos.COMMAND,
                                        self._command_type_chosen)
        self.rollouts_pub = self.create_publisher(MarkerArray, topics.ROLLOUTS, qos.MARKERS)
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        subscribe_bounded(self, Path, topics.PATH, self._on_path, qos.LATCHED_PATH,
                          PATH_BYTES, self._path_refused)
        # The planner's beliefs, the mark requests it has not answered yet and the
        # monitor's mass estimates: what the clones believe.
        self.beliefs = BeliefInput(self, self.world, float(self.values['non_movable_mass']),
                                   float(self.values['mass_threshold']))
        capacity = max(int(self.values['max_samples']), self.settings.mppi.samples)
        with block_sigint():
            engine = make_engine(replace(self.settings.mppi, samples=capacity),
                                 self.world.robot, workers=int(self.values['workers']))
        self.core = Controller(self.settings, engine, float(self.values['mass_threshold']))
        self.create_timer(self.command_period, self._publish)
        self.create_timer(float(self.values['diagnostics_period']), self._diagnose)
        # MPPI runs on its own thread, started by a timer on the node's clock (so
        # use_sim_time works) through an event it can also be woken from to stop: the
        # executor thread only stores messages and publishes, so a slow update never
        # delays a command (rclpy's multi-threaded executor busy-waits while a callback
        # group is occupied, which starved both on two cores).
        self.stopping = threading.Event()
        self.tick = threading.Event()
        self.create_timer(self.dt, self.tick.set)
        self.mppi_thread = threading.Thread(target=self._mppi_loop, name='mppi', daemon=True)
        self.mppi_thread.start()
        self.get_logger().info(
            f'world {self.world.name}; MPPI K={self.settings.mppi.samples} '
            f'(clones for {capacity}; '
            + ('fixed' if self.core.budget is None else
               f'adapting between {self.core.budget.settings.min_samples} and '
               f'{self.core.budget.settings.max_samples} to a '
               f'{1e3 * self.core.budget.settings.update_budget:.0f} ms budget')
            + f'), T={self.settings.mppi.horizon}, '
            f'{self.values["control_rate"]} Hz; {self.command.topic} at '
            f'{self.values["command_rate"]} Hz; {self.values["workers"]} workers')

    # -- parameters ---------------------------------------------------------------------

    def _settings(self, values) -> ControllerSettings:
        mppi = params.mppi_settings(values)
        return ControllerSettings(mppi=mppi, goal_tolerance=float(values['goal_tolerance']),
                                  policy=Movability(values['movability']),
                                  nominal_mass=float(values['nominal_mass']),
                                  anytime=params.anytime_settings(values))

    def _check_parameters(self, changes) -> SetParametersResult:
        def build(values):
            if int(values['samples']) > self.core.engine.samples:
                raise ValueError(f'samples {values["samples"]} exceeds the '
                                 f'{self.core.engine.samples} clones built at start '
                                 '(max_samples)')
            return self._settings(values)
        return params.screen(params.CONTROLLER, self.values, changes, build)

    def _apply_parameters(self, changes) -> None:
        values = params.read(self, params.CONTROLLER)
        with self.lock:
            self.values = values
            self.pending = self._settings(values)
        self.beliefs.configure(float(values['non_movable_mass']), float(values['mass_threshold']))
        self.get_logger().info('parameters changed: ' + ', '.join(
            f'{p.name}={p.value}' for p in changes) + '; used from the next cycle')

    def _command_type_chosen(self, topic: str, kind: str, why: str) -> None:
        self.command_why = why
        self.get_logger().info(f'{topic}: publishing '
                               f'geometry_msgs/{KINDS[kind].__name__} ({why})')

    # -- inputs -------------------------------------------------------------------------

    def _on_path(self, msg: Path) -> None:
        waypoints, problem = checked_waypoints(msg, self.world)
        if problem:
            self._path_refused(problem)
        with self.lock:
            self.waypoints = waypoints
        if not problem:
            self.get_logger().info(f'new path: {len(waypoints)} waypoints')

    def _path_refused(self, why: str) -> None:
        """Stop: a path that cannot be followed replaces the one being followed."""
        with self.lock:
            self.waypoints = np.zeros((0, 2))
        text = f'path refused: {why}; stopped until a valid path comes'
        if self.refusals.fresh(text):
            self.get_logger().error(text)

    # -- the two loops ------------------------------------------------------------------

    def _problem(self, now: float) -> str | None:
        """Return why no command may be sent now, or ``None``."""
        if self.waypoints is None:
            return 'no path yet'
        if len(self.waypoints) == 0:
            return 'the path is empty (no path found, or cancelled)'
        # The command sent now stays in force for a period: the robot's pose may not
        # outgrow pose_timeout before the next one.
        return self.poses.robot_problem(now, self.command_period)

    def _publish(self) -> None:
        now = now_seconds(self)
        with self.lock:
            problem = self._problem(now)
            decision = self.decision
        command = np.zeros(3)
        if problem is None and decision is not None:
            step = int((now - decision.stamp) / self.dt + 1e-6)
            if decision.reason != 'tracking':
                problem = decision.reason
            elif 0 <= step < len(decision.plan) // 2:
                command = decision.plan[step]
            else:
                problem = 'the latest MPPI plan has run out (MPPI is late or stopped)'
        elif problem is None:
            problem = 'MPPI has not run yet'
        self.command.publish(command)
        reason = problem or 'tracking'
        # Logged once per kind of reason: "pose of dingo is 0.70 s old" and "... 0.71 s
        # old" are one reason, not a line every tick.
        kind = _NUMBERS.sub('#', reason)
        if kind != self.last_kind:
            self.get_logger().info(f'{self.command.topic}: {reason}')
            self.last_kind = kind
        self.last_reason = reason

    def _mppi_loop(self) -> None:
        while not self.stopping.is_set():
            self.tick.wait(1.0)
            self.tick.clear()
            if self.stopping.is_set() or not rclpy.ok(context=self.context):
                return
            try:
                self._update()
            except Exception as error:  # noqa: B902 - log, stop driving, keep the node up
                if self.stopping.is_set():
                    return
                self.get_logger().error(f'MPPI update failed: {error!r}',
                                        throttle_duration_sec=5.0)
                with self.lock:
                    self.decision = None
                self.core.mppi.reset()

    def _update(self) -> None:
        now = now_seconds(self)
        with self.lock:
            if self._problem(now) is not None:
                return
            waypoints = self.waypoints
            pending, self.pending = self.pending, None
        if pending is not None:
            self.core.configure(pending)
            self.core.mass_threshold = float(self.values['mass_threshold'])
        marked, _, _ = self.beliefs.snapshot()
        observed = self.poses.observe(marked, now, float(self.values['non_movable_mass']))
        observed = replace(observed, world=self.beliefs.clone_view(observed.world))
        self.held, self.unknown = observed.held, observed.unknown
        robot = self.poses.book.latest(self.world.robot.name)
        state = RobotState(robot.pose.copy(), self.poses.book.velocity(self.world.robot.name))
        t0 = time.perf_counter()
        self.core.update(state, observed.world.obstacles, waypoints)
        self.loop_times.append(time.perf_counter() - t0)
        out = self.core.last
        if out.samples:
            self.loop_samples.append(out.samples)
        plan = out.result.plan if out.result is not None else np.zeros((1, 3))
        with self.lock:
            self.decision = Decision(now, plan, out.reason)
        self._publish_rollouts(now, out)

    def _publish_rollouts(self, now: float, out) -> None:
        if (out.result is None or self.rollouts_pub.get_subscription_count() == 0
                or now - self.last_rollouts < float(self.values['rollouts_period'])):
            return
        self.last_rollouts = now
        self.rollouts_pub.publish(rollout_markers(
            out.sampled_rollouts, out.best_rollout, self.world.frame_id,
            self.get_clock().now().to_msg(), int(self.values['rollouts_shown'])))

    def _diagnose(self) -> None:
        times = np.array(self.loop_times, float) * 1e3
        status = DiagnosticStatus(name='svg_mppi: controller', hardware_id=self.world.robot.name)
        command = [KeyValue(key='command', value=self.last_reason),
                   KeyValue(key='command_topic', value=self.command.topic),
                   KeyValue(key='command_type', value=self.command.kind),
                   KeyValue(key='command_type_reason', value=self.command_why),
                   KeyValue(key='command_subscribers', value=str(self.command.subscribers)),
                   KeyValue(key='held_obstacles', value=','.join(self.held)),
                   KeyValue(key='unknown_obstacles', value=','.join(self.unknown)),
                   KeyValue(key='beliefs', value=self.beliefs.summary())]
        late = False
        if len(times) == 0:
            status.message = f'MPPI idle: {self.last_reason or "waiting"}'
        else:
            median, p95 = float(np.median(times)), float(np.percentile(times, 95))
            late = median > 1e3 * self.dt
            ks = np.array(self.loop_samples or [self.core.mppi.settings.samples])
            status.message = (f'MPPI loop {median:.1f} ms median, {p95:.1f} ms p95 over '
                              f'{len(times)} updates, K {int(np.median(ks))} median '
                              f'({int(ks.min())}-{int(ks.max())}); '
                              f'{self.command.topic}: {self.last_reason}')
            budget = self.core.budget
            command = [KeyValue(key='loop_ms_median', value=f'{median:.2f}'),
                       KeyValue(key='loop_ms_p95', value=f'{p95:.2f}'),
                       KeyValue(key='loop_ms_max', value=f'{float(times.max()):.2f}'),
                       KeyValue(key='updates', value=str(len(times))),
                       KeyValue(key='samples', value=str(self.core.mppi.settings.samples)),
                       KeyValue(key='samples_median', value=str(int(np.median(ks)))),
                       KeyValue(key='samples_min', value=str(int(ks.min()))),
                       KeyValue(key='samples_max', value=str(int(ks.max()))),
                       KeyValue(key='update_budget_ms', value='off' if budget is None else
                                f'{1e3 * budget.settings.update_budget:.1f}')
                       ] + command
        if self.unknown:
            status.message += '; unknown (no pose): ' + ', '.join(self.unknown)
        warn = late or len(times) == 0 or bool(self.unknown) or self.command.subscribers == 0
        status.level = DiagnosticStatus.WARN if warn else DiagnosticStatus.OK
        if self.command.subscribers == 0:
            status.message += f'; nobody takes {self.command.topic} ({self.command.kind})'
        status.values = command
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    def close(self) -> None:
        """Stop the MPPI thread, then the rollout workers (within about 2 s in all)."""
        self.stopping.set()
        self.tick.set()
        self.mppi_thread.join(0.5)
        # An update still waiting on a worker ends when the workers do (its pipe closes).
        self.core.close()
        self.mppi_thread.join(0.5)
        self.poses.destroy()


def main() -> int:
    """Run the controller (``ros2 run svg_mppi_ros controller``)."""
    return run_node(ControllerNode)


if __name__ == '__main__':
    raise SystemExit(main())
