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
"""Every topic and service name of the graph: relative, so a namespace moves them all."""

__all__ = ['BELIEFS', 'CANCEL', 'CLOCK', 'CMD_VEL', 'DIAGNOSTICS', 'EXPLORED', 'GOAL', 'GRAPH',
           'MASS_BELIEFS', 'MASS_MARKERS', 'NON_MOVABLE', 'OBSTACLES', 'ODOM', 'PATH', 'REPLAN',
           'ROLLOUTS']

# Relative: resolved in the node's namespace (-r __ns:=/r1, launch argument namespace:=r1).
CMD_VEL = 'cmd_vel'                        # Clearpath: twist_mux's external input
ODOM = 'odom'                              # Clearpath: remapped to platform/odom
GOAL = 'goal_pose'                         # RViz's 2D Goal Pose
PATH = 'svg_mppi/path'
GRAPH = 'svg_mppi/graph'
OBSTACLES = 'svg_mppi/obstacles'
ROLLOUTS = 'svg_mppi/rollouts'
NON_MOVABLE = 'svg_mppi/non_movable'        # std_msgs/String, latched: a mark request
BELIEFS = 'svg_mppi/beliefs'               # diagnostic_msgs/DiagnosticArray, latched
MASS_BELIEFS = 'svg_mppi/mass_beliefs'      # diagnostic_msgs/DiagnosticArray, latched
MASS_MARKERS = 'svg_mppi/mass_markers'      # visualization_msgs/MarkerArray, text per box
EXPLORED = 'svg_mppi/explored'              # std_msgs/String, latched: names, one a line
REPLAN = 'svg_mppi/replan'                 # service, std_srvs/Trigger
CANCEL = 'svg_mppi/cancel'                 # service, std_srvs/Trigger
# Absolute: one per ROS graph, whatever the namespace.
DIAGNOSTICS = '/diagnostics'
CLOCK = '/clock'
