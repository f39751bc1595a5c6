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
"""``movability_monitor``: names the obstacle a failed push is stuck on and asks to replan."""

from __future__ import annotations

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger
from svg_mppi_ros.monitoring.belief_state import mark_request
from svg_mppi_ros.monitoring.beliefs import ESTIMATED, estimated_mark
from svg_mppi_ros.monitoring.estimator import MassEstimator
from svg_mppi_ros.monitoring.monitor import MonitorEvent, MovabilityMonitor
from svg_mppi_ros.nodes import params, qos, topics
from svg_mppi_ros.nodes.commands import CommandSubscriber
from svg_mppi_ros.nodes.common import BeliefInput, checked_waypoints, \
    load_world_parameter, now_seconds, PATH_BYTES, PoseInput, run_node, subscribe_bounded
from svg_mppi_ros.nodes.conversions import estimate_markers, estimates_message
from svg_mppi_ros.world import World
from visualization_msgs.msg import MarkerArray

__all__ = ['MovabilityMonitorNode', 'main']


class MovabilityMonitorNode(Node):
    """
    Judges the three conditions of Sec. III-C at a fixed rate on the latest signals.

    Desired velocity from ``cmd_vel`` (Twist or TwistStamped, whichever the controller
    publishes), wheel velocity from ``odom``, measured motion from the robot's pose
    stamps. When a condition has held for ``tau_replan``, or the robot has got nowhere
    for ``progress_window`` (beyond the paper), it requests the mark of the obstacle in
    contact on ``svg_mppi/non_movable`` (the box, then the reason; latched, so a planner
    that starts late takes it), which the planner answers with one plan and its records
    on ``svg_mppi/beliefs``; with no obstacle to name it calls ``svg_mppi/replan``
    asynchronously, retrying every ``retry_period`` while the planner is absent. It
    judges with the beliefs the controller's clones use. Without odometry it says so
    once and judges what needs no wheel velocities: deviating (from pose differences)
    and no progress.

    With ``mass_estimation`` (beyond the paper) it also runs the mass estimator
    (:class:`svg_mppi_ros.monitoring.estimator.MassEstimator`) on every judged cycle: the latest
    poses and the command in force since the last cycle. The beliefs go out every
    ``beliefs_period`` on ``svg_mppi/mass_beliefs`` (for the planner and the controller),
    ``/diagnostics`` and ``svg_mppi/mass_markers`` (RViz text); a box that probably
    weighs at least ``mass_threshold`` is marked as the conditions mark one, at once.
    The estimator lives here because this node already sees what it needs (poses and
    commands) and requests the marks, and its replays then cost the controller's MPPI
    thread nothing.
    """

    def __init__(self) -> None:
        super().__init__('movability_monitor')
        params.declare(self, params.MONITOR)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.MONITOR)
        self.core = MovabilityMonitor(params.monitor_settings(self.values),
                                      float(self.values['mass_threshold']))
        self.poses = PoseInput(self, self.world)
        # The planner's beliefs and the mark requests it has not answered yet; the
        # estimates are this node's own.
        self.beliefs = BeliefInput(self, self.world, float(self.values['non_movable_mass']),
                                   float(self.values['mass_threshold']), estimates=False,
                                   on_answer=self._answered)
        self.mark_sent: float | None = None     # a mark request the planner has not answered
        self.started: float | None = None    # first judged (the clock may start late)
        self.desired: tuple[float, np.ndarray] | None = None
        self.wheels: tuple[float, np.ndarray] | None = None
        self.odom_missing = False
        self.goal: tuple[float, float] | None = None
        self.last_stamp: float | None = None
        self.replan_pending: str | None = None
        self.replan_sent: float | None = None
        self.events: list[MonitorEvent] = []
        self.estimator: MassEstimator | None = None
        if self.values['mass_estimation']:
            self.estimator = MassEstimator(self.world, params.estimation_settings(self.values),
                                           mass_threshold=float(self.values['mass_threshold']))
        self.command_since: np.ndarray = np.zeros(3)      # in force since the last cycle
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.name_pub = self.create_publisher(String, topics.NON_MOVABLE, qos.LATCHED_NAMES)
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.replan = self.create_client(Trigger, topics.REPLAN)
        self.commands = CommandSubscriber(self, topics.CMD_VEL, qos.COMMAND, self._on_cmd)
        self.odom_sub = self.create_subscription(Odometry, topics.ODOM, self._on_odom, 10)
        subscribe_bounded(self, Path, topics.PATH, self._on_path, qos.LATCHED_PATH,
                          PATH_BYTES, self._path_refused)
        self.create_timer(1.0 / float(self.values['rate']), self._judge)
        self.create_timer(float(self.values['retry_period']), self._call_replan)
        self.create_timer(float(self.values['diagnostics_period']), self._diagnose)
        if self.estimator is not None:
            self.beliefs_pub = self.create_publisher(DiagnosticArray, topics.MASS_BELIEFS,
                                                     qos.latched(1))
            self.markers_pub = self.create_publisher(MarkerArray, topics.MASS_MARKERS,
                                                     qos.MARKERS)
            self.create_timer(float(self.values['beliefs_period']), self._publish_beliefs)
        self.get_logger().info(f'world {self.world.name}; tau_replan '
                               f'{self.core.settings.tau_replan:g} s, no-progress window '
                               f'{self.core.settings.progress_window:g} s; wheel odometry '
                               f'from {self.odom_sub.topic_name}')

    def _check_parameters(self, changes) -> SetParametersResult:
        return params.screen(params.MONITOR, self.values, changes, params.monitor_settings)

    def _apply_parameters(self, changes) -> None:
        self.values = params.read(self, params.MONITOR)
        self.core.settings = params.monitor_settings(self.values)
        self.core.mass_threshold = float(self.values['mass_threshold'])
        self.beliefs.configure(float(self.values['non_movable_mass']),
                               float(self.values['mass_threshold']))

    # -- inputs -------------------------------------------------------------------------

    def _on_cmd(self, command: np.ndarray, stamp: float | None) -> None:
        self.desired = (now_seconds(self), command)

    def _on_odom(self, msg: Odometry) -> None:
        t = msg.twist.twist
        wheels = np.array([t.linear.x, t.linear.y, t.angular.z], float)
        if np.all(np.isfinite(wheels)):
            self.wheels = (now_seconds(self), wheels)

    def _on_path(self, msg: Path) -> None:
        waypoints, _ = checked_waypoints(msg, self.world)     # the controller tells why
        self.goal = tuple(map(float, waypoints[-1])) if len(waypoints) else None
        self.core.reset()

    def _path_refused(self, why: str) -> None:
        self.goal = None
        self.core.reset()

    # -- judging ------------------------------------------------------------------------

    def _wheels(self, now: float) -> np.ndarray | None:
        """Return the latest wheel velocities if fresh; say once when odometry is gone."""
        if self.started is None:
            self.started = now
        last = self.started if self.wheels is None else self.wheels[0]
        missing = now - last > float(self.values['odom_timeout'])
        if missing and not self.odom_missing:
            self.get_logger().warning(
                f'no odometry on {self.odom_sub.topic_name} for '
                f'{self.values["odom_timeout"]} s: judging without wheel velocities '
                '(deviating and no progress only; stalled and slipping are off)')
        elif not missing and self.odom_missing:
            self.get_logger().info(f'odometry on {self.odom_sub.topic_name} is back')
        self.odom_missing = missing
        if self.wheels is None or now - self.wheels[0] > float(self.values['pose_timeout']):
            return None
        return self.wheels[1]

    def _judge(self) -> None:
        now = now_seconds(self)
        wheels = self._wheels(now)
        robot = self.poses.book.latest(self.world.robot.name)
        if robot is None or robot.stamp == self.last_stamp:
            return
        if self.poses.robot_problem(now) is not None:
            return
        self.last_stamp = robot.stamp
        desired = None
        if self.desired is not None and now - self.desired[0] <= float(
                self.values['pose_timeout']):
            desired = self.desired[1]
        desired = np.zeros(3) if desired is None else desired
        at_goal = self.goal is not None and float(np.hypot(
            robot.pose[0] - self.goal[0], robot.pose[1] - self.goal[1])) <= float(
            self.values['goal_tolerance'])
        marked, _, _ = self.beliefs.snapshot()
        observed = self.poses.observe(marked, now, float(self.values['non_movable_mass']))
        believed = self.beliefs.clone_view(observed.world)     # as the controller's clones
        event = self.core.update(robot.stamp, desired, wheels, robot.pose, believed.obstacles,
                                 self.world.robot.size[:2], goal_reached=at_goal)
        if event is not None:
            self._fire(event)
        if self.estimator is not None:
            self._estimate(robot.stamp, robot.pose, observed.world, desired)

    def _estimate(self, t: float, robot: np.ndarray, observed: World,
                  desired: np.ndarray) -> None:
        """Replay the last cycle; mark a box that now probably is immovable."""
        poses = np.array([[o.pose.x, o.pose.y, o.pose.yaw] for o in observed.obstacles])
        changed = self.estimator.observe(t, robot, poses, self.command_since)
        self.command_since = np.asarray(desired, float).copy()
        if not changed:
            return
        self.beliefs.set_estimates(self.estimator.summaries())
        with self.beliefs.lock:
            believed = self.beliefs.state.planner_view()
            declared = self.beliefs.state.declared()
        mark = estimated_mark(t, self.estimator, believed, declared,
                              float(self.values['mass_threshold']))
        if mark is not None:
            self._fire(mark[0], why=mark[1])

    def _publish_beliefs(self) -> None:
        stamp = self.get_clock().now().to_msg()
        estimates = list(self.estimator.summaries().values())
        threshold = float(self.values['mass_threshold'])
        msg = estimates_message(estimates, stamp, threshold)
        self.beliefs_pub.publish(msg)
        if estimates:
            self.diag_pub.publish(msg)
        if estimates and self.markers_pub.get_subscription_count():
            marked, _, _ = self.beliefs.snapshot()
            observed = self.poses.observe(marked, now_seconds(self),
                                          float(self.values['non_movable_mass']))
            self.markers_pub.publish(estimate_markers(estimates, observed.world.obstacles,
                                                      self.world.frame_id, stamp, threshold))

    def _diagnose(self) -> None:
        status = DiagnosticStatus(name='svg_mppi: movability monitor',
                                  hardware_id=self.world.robot.name)
        odometry = 'missing' if self.odom_missing else (
            'ok' if self.wheels is not None else 'waiting')
        status.level = DiagnosticStatus.WARN if self.odom_missing else DiagnosticStatus.OK
        status.message = (f'judging; a condition has held {self.core.timer_s:.1f} s of '
                          f'tau_replan {self.core.settings.tau_replan:g} s')
        if self.odom_missing:
            status.message += (f'; no odometry on {self.odom_sub.topic_name}: stalled and '
                               'slipping are off')
        status.values = [KeyValue(key='odometry', value=odometry),
                         KeyValue(key='odometry_topic', value=self.odom_sub.topic_name),
                         KeyValue(key='command_topic', value=self.commands.topic),
                         KeyValue(key='command_type', value=self.commands.kind),
                         KeyValue(key='timer_s', value=f'{self.core.timer_s:.2f}'),
                         KeyValue(key='replans', value=str(len(self.events))),
                         KeyValue(key='beliefs', value=self.beliefs.summary())]
        msg = DiagnosticArray(status=[status])
        msg.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(msg)

    def _fire(self, event: MonitorEvent, why: str | None = None) -> None:
        """
        Explain the event; request the mark of the box it names, or a replan if none.

        A mark request (``svg_mppi/non_movable``: the box, then the reason) is itself the
        request to plan again: the planner answers it with one plan and its records.
        """
        self.events.append(event)
        after = float(self.values['non_movable_mass'])
        before = None
        if event.obstacle is not None:
            marked, _, _ = self.beliefs.snapshot()
            before = marked.obstacle(event.obstacle).mass
        if why is not None:
            reason = f'{ESTIMATED}: {why}'
            text = f'{why}: not movable, believed mass {before} -> {after} kg; replanning'
        elif event.obstacle is None:
            reason = ''
            text = (f'{event.condition} for {event.held_s:.1f} s but no movable obstacle '
                    f'within {self.core.settings.contact_distance:g} m: replanning from '
                    'the current poses')
            after = None
        else:
            reason = (f'{event.condition} for {event.held_s:.1f} s, '
                      f'{event.distance_m:.3f} m away')
            text = (f'{event.condition} for {event.held_s:.1f} s while touching '
                    f'{event.obstacle} ({event.distance_m:.3f} m away): not movable, '
                    f'believed mass {before} -> {after} kg; replanning')
        self.get_logger().warning(text)
        status = DiagnosticStatus(level=DiagnosticStatus.WARN,
                                  name='svg_mppi: movability monitor', message=text,
                                  hardware_id=self.world.robot.name)
        status.values = [KeyValue(key='condition', value=event.condition),
                         KeyValue(key='held_s', value=f'{event.held_s:.2f}'),
                         KeyValue(key='obstacle', value=event.obstacle or ''),
                         KeyValue(key='mass_before_kg', value=str(before)),
                         KeyValue(key='mass_after_kg', value=str(after))]
        diag = DiagnosticArray(status=[status])
        diag.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(diag)
        if event.obstacle is None:
            self.replan_pending = text
            self._call_replan()
            return
        request = mark_request(event.obstacle, reason)
        self.beliefs.request(request, own=True)
        self.mark_sent = now_seconds(self)
        self.name_pub.publish(String(data=request))

    def _answered(self, answer: str) -> None:
        """Log the planner's answer to this node's mark requests (its records give it)."""
        self.mark_sent = None
        self.get_logger().info(f'planner answered: {answer}')

    def _call_replan(self) -> None:
        """Call svg_mppi/replan if a replan is owed; never wait for the answer."""
        now = now_seconds(self)
        if self.mark_sent is not None and \
                now - self.mark_sent > 5 * float(self.values['retry_period']):
            self.get_logger().warning(
                f'no answer on {self.resolve_topic_name(topics.BELIEFS)} to the mark of '
                f'{", ".join(self.beliefs.state.pending())} yet: the request stays latched on '
                f'{self.name_pub.topic_name} for the planner', throttle_duration_sec=5.0)
        if self.replan_pending is None:
            return
        service = self.replan.service_name
        if self.replan_sent is not None:
            if now - self.replan_sent < 5 * float(self.values['retry_period']):
                return
            self.get_logger().warning(f'{service} did not answer; calling again')
        if not self.replan.service_is_ready():
            self.get_logger().warning(f'{service} is not available; retrying every '
                                      f'{self.values["retry_period"]} s',
                                      throttle_duration_sec=5.0)
            return
        self.replan_sent = now
        self.replan.call_async(Trigger.Request()).add_done_callback(self._replanned)

    def _replanned(self, future) -> None:
        self.replan_sent = None
        try:
            response = future.result()
        except Exception as error:  # noqa: B902 - any transport failure means: retry
            self.get_logger().warning(f'{self.replan.service_name} failed ({error}); retrying')
            return
        self.replan_pending = None
        # One call site per severity: rclpy refuses to change a call site's severity.
        if response.success:
            self.get_logger().info(f'planner answered: {response.message}')
        else:
            self.get_logger().error(f'planner answered: {response.message}')

    def close(self) -> None:
        """Leave the graph with the pose intake's helper node; stop the replays."""
        if self.estimator is not None:
            self.estimator.close()
        self.poses.destroy()


def main() -> int:
    """Run the monitor (``ros2 run svg_mppi_ros movability_monitor``)."""
    return run_node(MovabilityMonitorNode)


if __name__ == '__main__':
    raise SystemExit(main())
