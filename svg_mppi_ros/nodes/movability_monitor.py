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
from geometry_msgs.msg import Twist
from nav_msgs.msg import Odometry, Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger

from svg_mppi_ros.monitor import MonitorEvent, MovabilityMonitor
from svg_mppi_ros.nodes import params, qos
from svg_mppi_ros.nodes.common import load_world_parameter, mark_non_movable, measured_world, \
    now_seconds, pose_book, run_node, subscribe_poses
from svg_mppi_ros.nodes.conversions import command_from_twist, waypoints_from_path
from svg_mppi_ros.world import World

__all__ = ['MovabilityMonitorNode', 'main']


class MovabilityMonitorNode(Node):
    """
    Judges the three conditions of Sec. III-C at a fixed rate on the latest signals.

    Desired velocity from ``/cmd_vel``, wheel velocity from ``/odom``, measured motion from
    the robot's pose stamps. When a condition has held for ``tau_replan``, or the robot
    has got nowhere for ``progress_window`` (beyond the paper), it publishes the
    obstacle in contact on ``/svg_mppi/non_movable`` and calls ``/svg_mppi/replan``
    asynchronously, retrying every ``retry_period`` while the planner is absent.
    """

    def __init__(self) -> None:
        super().__init__('movability_monitor')
        params.declare(self, params.MONITOR)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.MONITOR)
        self.core = MovabilityMonitor(params.monitor_settings(self.values))
        self.book = pose_book(self.world)
        self.beliefs = self.world
        self.desired: tuple[float, np.ndarray] | None = None
        self.wheels: tuple[float, np.ndarray] | None = None
        self.goal: tuple[float, float] | None = None
        self.last_stamp: float | None = None
        self.replan_pending: str | None = None
        self.replan_sent: float | None = None
        self.events: list[MonitorEvent] = []
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.name_pub = self.create_publisher(String, '/svg_mppi/non_movable',
                                              qos.LATCHED_NAMES)
        self.diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', 10)
        self.replan = self.create_client(Trigger, '/svg_mppi/replan')
        subscribe_poses(self, self.world, self.book)
        self.create_subscription(Twist, '/cmd_vel', self._on_cmd, qos.COMMAND)
        self.create_subscription(Odometry, '/odom', self._on_odom, 10)
        self.create_subscription(Path, '/svg_mppi/path', self._on_path, qos.LATCHED_PATH)
        self.create_subscription(String, '/svg_mppi/non_movable', self._on_non_movable,
                                 qos.LATCHED_NAMES)
        self.create_timer(1.0 / float(self.values['rate']), self._judge)
        self.create_timer(float(self.values['retry_period']), self._call_replan)
        self.get_logger().info(f'world {self.world.name}; tau_replan '
                               f'{self.core.settings.tau_replan:g} s, no-progress window '
                               f'{self.core.settings.progress_window:g} s')

    def _check_parameters(self, changes) -> SetParametersResult:
        return params.screen(params.MONITOR, self.values, changes, params.monitor_settings)

    def _apply_parameters(self, changes) -> None:
        self.values = params.read(self, params.MONITOR)
        self.core.settings = params.monitor_settings(self.values)

    # -- inputs -------------------------------------------------------------------------

    def _on_cmd(self, msg: Twist) -> None:
        self.desired = (now_seconds(self), command_from_twist(msg))

    def _on_odom(self, msg: Odometry) -> None:
        t = msg.twist.twist
        self.wheels = (now_seconds(self), np.array([t.linear.x, t.linear.y, t.angular.z]))

    def _on_path(self, msg: Path) -> None:
        waypoints = waypoints_from_path(msg)
        self.goal = tuple(map(float, waypoints[-1])) if len(waypoints) else None
        self.core.reset()

    def _on_non_movable(self, msg: String) -> None:
        marked = mark_non_movable(self.beliefs, msg.data, float(self.values['non_movable_mass']))
        if marked is not None:
            self.beliefs = marked[0]

    # -- judging ------------------------------------------------------------------------

    def _fresh(self, sample: tuple[float, np.ndarray] | None, now: float) -> np.ndarray | None:
        if sample is None or now - sample[0] > float(self.values['pose_timeout']):
            return None
        return sample[1]

    def _judge(self) -> None:
        now = now_seconds(self)
        robot = self.book.latest(self.world.robot.name)
        if robot is None or robot.stamp == self.last_stamp:
            return
        if self.book.problem(now, float(self.values['pose_timeout']),
                             [self.world.robot.name]) is not None:
            return
        wheels = self._fresh(self.wheels, now)
        if wheels is None:
            self.get_logger().warning('no fresh /odom: conditions not judged',
                                      throttle_duration_sec=5.0)
            return
        self.last_stamp = robot.stamp
        desired = self._fresh(self.desired, now)
        desired = np.zeros(3) if desired is None else desired
        at_goal = self.goal is not None and float(np.hypot(
            robot.pose[0] - self.goal[0], robot.pose[1] - self.goal[1])) <= float(
            self.values['goal_tolerance'])
        obstacles = measured_world(self.beliefs, self.book).obstacles
        event = self.core.update(robot.stamp, desired, wheels, robot.pose, obstacles,
                                 self.world.robot.size[:2], goal_reached=at_goal)
        if event is not None:
            self._fire(event)

    def _fire(self, event: MonitorEvent) -> None:
        self.events.append(event)
        if event.obstacle is None:
            text = (f'{event.condition} for {event.held_s:.1f} s but no movable obstacle '
                    f'within {self.core.settings.contact_distance:g} m: replanning from '
                    'the current poses')
            before = after = None
        else:
            after = float(self.values['non_movable_mass'])
            self.beliefs, before = mark_non_movable(self.beliefs, event.obstacle, after)
            text = (f'{event.condition} for {event.held_s:.1f} s while touching '
                    f'{event.obstacle} ({event.distance_m:.3f} m away): not movable, '
                    f'believed mass {before} -> {after} kg; replanning')
            self.name_pub.publish(String(data=event.obstacle))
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
        self.replan_pending = text
        self._call_replan()

    def _call_replan(self) -> None:
        """Call /svg_mppi/replan if a replan is owed; never wait for the answer."""
        if self.replan_pending is None:
            return
        now = now_seconds(self)
        if self.replan_sent is not None:
            if now - self.replan_sent < 5 * float(self.values['retry_period']):
                return
            self.get_logger().warning('/svg_mppi/replan did not answer; calling again')
        if not self.replan.service_is_ready():
            self.get_logger().warning('/svg_mppi/replan is not available; retrying every '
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
            self.get_logger().warning(f'/svg_mppi/replan failed ({error}); retrying')
            return
        self.replan_pending = None
        # One call site per severity: rclpy refuses to change a call site's severity.
        if response.success:
            self.get_logger().info(f'planner answered: {response.message}')
        else:
            self.get_logger().error(f'planner answered: {response.message}')


def main() -> int:
    """Run the monitor (``ros2 run svg_mppi_ros movability_monitor``)."""
    return run_node(MovabilityMonitorNode)


if __name__ == '__main__':
    raise SystemExit(main())
