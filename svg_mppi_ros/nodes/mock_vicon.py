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
"""``mock_vicon``: the simulated Dingo and motion-capture system, driven by /cmd_vel."""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped, Twist
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage

from svg_mppi_ros.nodes import params, qos
from svg_mppi_ros.nodes.common import load_world_parameter, now_seconds, run_node
from svg_mppi_ros.nodes.conversions import command_from_twist, odometry, pose_message, \
    time_message
from svg_mppi_ros.sim import SimSettings, Simulator
from svg_mppi_ros.world import World

__all__ = ['MockVicon', 'main']


class MockVicon(Node):
    """
    The world file as a pybullet world (true masses) publishing what Vicon and the base would.

    Every ``sim_dt`` it applies the latest ``/cmd_vel`` (zero once it is older than
    ``cmd_timeout``, like a real base's watchdog) and steps the physics; at ``rate`` it
    publishes every body's PoseStamped (frame of the world file, stamped with the time of
    the physics state); ``/odom`` carries the wheels' twist after every step. With
    ``publish_clock`` it also publishes ``/clock`` (simulated time from 0) for nodes run
    with ``use_sim_time``, and runs its own timers on the steady clock.
    """

    def __init__(self) -> None:
        super().__init__('mock_vicon')
        params.declare(self, params.MOCK_VICON)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.MOCK_VICON)
        self.sim = Simulator(self.world, SimSettings(dt=float(self.values['sim_dt']),
                                                     iterations=int(self.values['iterations'])))
        self.publish_clock = bool(self.values['publish_clock'])
        self.command = np.zeros(3)
        self.command_time: float | None = None
        self.watchdog_tripped = True
        self.state_time = self._now()
        self.state_stamp = self._stamp()
        self.pose_pubs = [(self.world.robot.name,
                           self.create_publisher(PoseStamped, self.world.robot.topic,
                                                 qos.POSES_PUBLISHER))]
        self.pose_pubs += [(o.name, self.create_publisher(PoseStamped, o.topic,
                                                          qos.POSES_PUBLISHER))
                           for o in self.world.obstacles]
        self.odom_pub = self.create_publisher(Odometry, '/odom', 10)
        self.clock_pub = (self.create_publisher(ClockMessage, '/clock', 10)
                          if self.publish_clock else None)
        self.create_subscription(Twist, '/cmd_vel', self._on_cmd, qos.COMMAND)
        steady = Clock(clock_type=ClockType.STEADY_TIME) if self.publish_clock else None
        self.create_timer(float(self.values['sim_dt']), self._step, clock=steady)
        self.create_timer(1.0 / float(self.values['rate']), self._publish_poses, clock=steady)
        self._publish_poses()
        self.get_logger().info(
            f'world {self.world.name}: {len(self.pose_pubs)} PoseStamped topics at '
            f'{self.values["rate"]} Hz, physics every {self.values["sim_dt"]} s')

    def _now(self) -> float:
        return self.sim.t if self.publish_clock else now_seconds(self)

    def _stamp(self):
        if self.publish_clock:
            return time_message(self.sim.t)
        return self.get_clock().now().to_msg()

    def _on_cmd(self, msg: Twist) -> None:
        self.command = command_from_twist(msg)
        self.command_time = self._now()

    def _step(self) -> None:
        now = self._now()
        fresh = (self.command_time is not None
                 and now - self.command_time <= float(self.values['cmd_timeout']))
        if not fresh and not self.watchdog_tripped:
            self.get_logger().warning(f'/cmd_vel silent for {self.values["cmd_timeout"]} s: '
                                      'stopping the base')
        self.watchdog_tripped = not fresh
        state = self.sim.step(self.command if fresh else np.zeros(3))
        self.state_time = self._now()
        self.state_stamp = self._stamp()
        if self.clock_pub is not None:
            self.clock_pub.publish(ClockMessage(clock=self.state_stamp))
        self.odom_pub.publish(odometry(state.robot, state.wheel_velocity,
                                       str(self.values['odom_frame']),
                                       str(self.values['base_frame']), self.state_stamp))

    def _publish_poses(self) -> None:
        state = self.sim.state
        frame = self.world.frame_id
        poses = [state.robot] + list(state.obstacles)
        heights = [self.world.robot.size[2]] + [o.size[2] for o in self.world.obstacles]
        for (_, pub), pose, height in zip(self.pose_pubs, poses, heights):
            pub.publish(pose_message(pose, frame, self.state_stamp, z=height / 2))

    def close(self) -> None:
        """Release the physics client."""
        self.sim.close()


def main() -> int:
    """Run the simulated world (``ros2 run svg_mppi_ros mock_vicon``)."""
    return run_node(MockVicon)


if __name__ == '__main__':
    raise SystemExit(main())
