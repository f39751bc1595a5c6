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
On the robot: global_planner, controller and movability_monitor with one params file.

    ros2 launch svg_mppi_ros svg_mppi.launch.py world_file:=lab.yaml namespace:=r1

The Vicon bridge and the base come from the robot; every relative topic and service
(cmd_vel, odom, goal_pose, svg_mppi/...) moves under ``namespace``. For a Clearpath
Dingo-O use dingo.launch.py, for simulation sim.launch.py.
"""

import os
import shlex
import signal

from ament_index_python.packages import get_package_share_directory
from launch import LaunchDescription
from launch.actions import DeclareLaunchArgument, EmitEvent, GroupAction, \
    RegisterEventHandler
from launch.conditions import IfCondition
from launch.event_handlers import OnProcessExit, OnProcessStart, OnShutdown
from launch.events.process import SignalProcess
from launch.substitutions import LaunchConfiguration
from launch_ros.actions import Node, PushROSNamespace
from launch_ros.parameter_descriptions import ParameterValue

NODES = ('global_planner', 'controller', 'movability_monitor')
BOOLEAN = ('true', 'false')


def arguments(**defaults):
    """Return the launch arguments, with ``defaults`` replacing the robot's defaults."""
    share = get_package_share_directory('svg_mppi_ros')
    table = [
        ('namespace', '', None, 'Namespace of every node, topic and service of the package '
         '(e.g. r1); /diagnostics, /clock and the Vicon topics of the world file stay '
         'absolute. Empty: none.'),
        ('world_file', 'hallway.yaml', None, 'World YAML (robot, obstacles, Vicon topics, '
         "goal): a path, or a name under the package's config/worlds."),
        ('params_file', os.path.join(share, 'config', 'svg_mppi.yaml'), None,
         'Parameters of every node (keys /**/<node>: any namespace).'),
        ('use_sim_time', 'false', BOOLEAN, 'Follow /clock (mock_vicon with use_sim_time, or '
         'a bag played with --clock).'),
        ('command_type', 'auto', ('auto', 'twist', 'twist_stamped'), 'Message type of '
         'cmd_vel: auto takes the type of its subscribers (Clearpath Jazzy: TwistStamped).'),
        ('command_rate', '12.5', None, 'Rate of cmd_vel [Hz], at least the MPPI rate 12.5; '
         '25 for a base that stops after 0.1 s without a command.'),
        ('odom_topic', 'odom', None, 'Wheel odometry for the movability monitor, relative '
         'to the namespace (Clearpath: platform/odom).'),
        ('plan_on_start', 'false', BOOLEAN, "Plan to the world file's goal at start (true) "
         'or wait for a goal on goal_pose, e.g. RViz 2D Goal Pose (false).'),
        ('rviz', 'false', BOOLEAN, "Start RViz with the package's config."),
    ]
    return [DeclareLaunchArgument(name, default_value=defaults.get(name, default),
                                  choices=choices, description=description)
            for name, default, choices, description in table]


def held_start(name):
    """
    Node options that start ``name`` with SIGINT and SIGTERM held until it can take them.

    Through ``env`` (svg_mppi_ros.nodes.process.held_start_prefix): a stop that comes
    while the node is still starting (a Ctrl-C, or the interrupt below for a node that
    starts during the shutdown) then waits for the node's handlers instead of killing it
    or raising inside its imports. The process keeps its node's name in the log.
    """
    from svg_mppi_ros.nodes.process import held_start_prefix
    prefix = held_start_prefix()
    return {'prefix': shlex.join(prefix), 'exec_name': name} if prefix else {}


def nodes():
    """Return the package's robot-side nodes, in the namespace, and RViz if asked for."""
    share = get_package_share_directory('svg_mppi_ros')
    config = LaunchConfiguration
    common = {'world_file': config('world_file'),
              'use_sim_time': ParameterValue(config('use_sim_time'), value_type=bool)}
    own = {
        'global_planner': {'plan_on_start': ParameterValue(config('plan_on_start'),
                                                           value_type=bool)},
        'controller': {'command_type': config('command_type'),
                       'command_rate': ParameterValue(config('command_rate'),
                                                      value_type=float)},
        'movability_monitor': {},
    }
    remaps = {'movability_monitor': [('odom', config('odom_topic'))]}
    actions = [PushROSNamespace(config('namespace'))]
    actions += [Node(package='svg_mppi_ros', executable=name, name=name, output='screen',
                     emulate_tty=True, remappings=remaps.get(name, []),
                     parameters=[config('params_file'), common, own[name]],
                     **held_start(name))
                for name in NODES]
    actions.append(Node(package='rviz2', executable='rviz2', name='rviz2', output='log',
                        arguments=['-d', os.path.join(share, 'config', 'svg_mppi.rviz')],
                        parameters=[common], condition=IfCondition(config('rviz'))))
    return actions


class InterruptOnShutdown:
    """
    Send SIGINT to every running process of ``actions`` when the launch shuts down.

    The launch service, when SIGINT reaches it alone (``kill -INT`` of its PID, a
    supervisor, a robot service), assumes a terminal sent the signal to the whole
    process group and sends none itself: each node would only get SIGTERM 5 s later.
    Here every node is interrupted at once, however the shutdown came (a node already
    interrupted by the terminal takes the second signal as the same request). A
    process not yet started when the shutdown comes is interrupted as it starts.
    """

    def __init__(self, actions) -> None:
        self.actions = list(actions)
        self.running = set()
        self.shutting_down = False

    def entities(self):
        """Return the event handlers to put in the launch description."""
        handlers = []
        for action in self.actions:
            handlers.append(RegisterEventHandler(OnProcessStart(
                target_action=action, on_start=self._started)))
            handlers.append(RegisterEventHandler(OnProcessExit(
                target_action=action, on_exit=self._exited)))
        handlers.append(RegisterEventHandler(OnShutdown(on_shutdown=self._shutdown)))
        return handlers

    @staticmethod
    def _interrupt(action):
        return EmitEvent(event=SignalProcess(signal_number=signal.SIGINT,
                                             process_matcher=lambda p: p is action))

    def _started(self, event, context):
        self.running.add(event.action)
        if self.shutting_down:
            return [self._interrupt(event.action)]
        return None

    def _exited(self, event, context):
        self.running.discard(event.action)

    def _shutdown(self, event, context):
        self.shutting_down = True
        return [self._interrupt(a) for a in self.actions if a in self.running]


def generate_launch_description():
    """Planner, controller, monitor: the Vicon bridge and the base come from the robot."""
    actions = nodes()
    return LaunchDescription(arguments() + [GroupAction(actions)]
                             + InterruptOnShutdown(
                                 [a for a in actions if isinstance(a, Node)]).entities())
