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
"""``mock_vicon``: the simulated Dingo and motion-capture system, driven by cmd_vel."""

from __future__ import annotations

from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Odometry
import numpy as np
from rclpy.clock import Clock, ClockType
from rclpy.node import Node
from rosgraph_msgs.msg import Clock as ClockMessage
from shapely.geometry import Polygon

from svg_mppi_ros.geometry import box_corners
from svg_mppi_ros.nodes import params, qos, topics
from svg_mppi_ros.nodes.commands import CommandSubscriber
from svg_mppi_ros.nodes.common import load_world_parameter, NodeStartError, now_seconds, \
    run_node
from svg_mppi_ros.nodes.conversions import odometry, pose_message, time_message
from svg_mppi_ros.simulation.reality import perturbed_world, reality, room_seed
from svg_mppi_ros.simulation.simulator import SimSettings
from svg_mppi_ros.simulation.worlds import make_simulator
from svg_mppi_ros.world import World

__all__ = ['MockVicon', 'main']


class MockVicon(Node):
    """
    The world file as a pybullet world (true masses) publishing what Vicon and the base would.

    Every ``sim_dt`` it applies the latest ``cmd_vel`` (Twist or TwistStamped, whichever
    the controller sends; zero once it is older than ``cmd_timeout``, like a real base's
    watchdog) and steps the physics; at ``rate`` it publishes every body's PoseStamped
    (frame of the world file, stamped with the time of the physics state); ``odom``
    carries the wheels' twist after every step. With ``publish_clock`` it also publishes
    ``/clock`` (simulated time from 0) for nodes run with ``use_sim_time``, and runs its
    own timers on the steady clock. Faults to test with: ``occluded`` bodies and, with
    ``occlude_in_contact``, the box a robot pushes publish nothing, or (``occluded_as``
    ``origin``) a pose at the origin with a zero quaternion, as Vicon bridges do. With
    ``reality`` ``lab`` or ``harsh`` the world is not the controller's model: MuJoCo
    (``world_engine``), the platform controller model, the preset's friction and mass
    perturbations, and its Vicon noise and lost frames (its Vicon latency is left to
    DDS's own).
    """

    def __init__(self) -> None:
        super().__init__('mock_vicon')
        params.declare(self, params.MOCK_VICON)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.MOCK_VICON)
        self.add_post_set_parameters_callback(self._apply_parameters)
        # The world that is not the model (simulation.reality): the perturbed world
        # behind the platform model, seen through the preset's motion capture.
        preset = reality(str(self.values['reality']))
        truth = perturbed_world(self.world, preset, 0)
        engine = str(self.values['world_engine']) or preset.engine
        try:
            self.sim = make_simulator(truth, SimSettings(
                dt=float(self.values['sim_dt']), iterations=int(self.values['iterations']),
                platform=preset.platform, engine=engine))
        except RuntimeError as missing:             # mujoco not installed
            raise NodeStartError(str(missing)) from None
        self.vicon = preset.vicon
        self.rng = np.random.default_rng(room_seed(self.world, 0, 'vicon'))
        self.publish_clock = bool(self.values['publish_clock'])
        self.command = np.zeros(3)
        self.command_time: float | None = None
        self.watchdog_tripped = True
        self.state_time = self._now()
        self.state_stamp = self._stamp()
        self.bodies = [(self.world.robot.name, self.world.robot.topic,
                        self.world.robot.size)]
        self.bodies += [(o.name, o.topic, o.size) for o in self.world.obstacles]
        self.pose_pubs = [self.create_publisher(PoseStamped, topic, qos.POSES_PUBLISHER)
                          for _, topic, _ in self.bodies]
        self.odom_pub = self.create_publisher(Odometry, topics.ODOM, 10)
        self.clock_pub = (self.create_publisher(ClockMessage, topics.CLOCK, 10)
                          if self.publish_clock else None)
        self.commands = CommandSubscriber(self, topics.CMD_VEL, qos.COMMAND, self._on_cmd)
        steady = Clock(clock_type=ClockType.STEADY_TIME) if self.publish_clock else None
        self.create_timer(float(self.values['sim_dt']), self._step, clock=steady)
        self.create_timer(1.0 / float(self.values['rate']), self._publish_poses, clock=steady)
        self._publish_poses()
        self.get_logger().info(
            f'world {self.world.name}: {len(self.pose_pubs)} PoseStamped topics at '
            f'{self.values["rate"]} Hz, physics every {self.values["sim_dt"]} s'
            + (', /clock from 0' if self.publish_clock else ''))

    def _apply_parameters(self, changes) -> None:
        self.values = params.read(self, params.MOCK_VICON)

    def _now(self) -> float:
        return self.sim.t if self.publish_clock else now_seconds(self)

    def _stamp(self):
        if self.publish_clock:
            return time_message(self.sim.t)
        return self.get_clock().now().to_msg()

    def _on_cmd(self, command: np.ndarray, stamp: float | None) -> None:
        self.command = command
        self.command_time = self._now()

    def _step(self) -> None:
        now = self._now()
        fresh = (self.command_time is not None
                 and now - self.command_time <= float(self.values['cmd_timeout']))
        if not fresh and not self.watchdog_tripped:
            self.get_logger().warning(f'cmd_vel silent for {self.values["cmd_timeout"]} s: '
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

    def occluded(self) -> set[str]:
        """Return the bodies whose poses are withheld now."""
        names = {n.strip() for n in str(self.values['occluded']).split(',') if n.strip()}
        reach = float(self.values['occlude_in_contact'])
        if reach > 0.0:
            state = self.sim.state
            robot = Polygon(box_corners(*state.robot, *self.world.robot.size[:2]))
            for obstacle, pose in zip(self.world.obstacles, state.obstacles):
                if not obstacle.static and robot.distance(
                        Polygon(box_corners(*pose, *obstacle.size[:2]))) <= reach:
                    names.add(obstacle.name)
        return names

    def _publish_poses(self) -> None:
        state = self.sim.state
        frame = self.world.frame_id
        poses = [state.robot] + list(state.obstacles)
        hidden = self.occluded()
        v = self.vicon
        for (name, _, size), pub, pose in zip(self.bodies, self.pose_pubs, poses):
            if not v.exact:
                # The preset's noise; a lost frame is not published (the nodes hold the
                # last pose, as they do for a Vicon).
                if self.rng.random() < v.frame_loss:
                    continue
                pose = np.asarray(pose, float) + np.array(
                    [v.position_noise, v.position_noise, v.yaw_noise]) * \
                    self.rng.standard_normal(3)
            if name not in hidden:
                pub.publish(pose_message(pose, frame, self.state_stamp, z=size[2] / 2))
            elif self.values['occluded_as'] == 'origin':
                msg = pose_message((0.0, 0.0, 0.0), frame, self.state_stamp)
                msg.pose.orientation.w = 0.0
                pub.publish(msg)

    def close(self) -> None:
        """Release the physics client."""
        self.sim.close()


def main() -> int:
    """Run the simulated world (``ros2 run svg_mppi_ros mock_vicon``)."""
    return run_node(MockVicon)


if __name__ == '__main__':
    raise SystemExit(main())
