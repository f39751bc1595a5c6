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
"""Messages to core types and back: poses, paths, twists, odometry, markers."""

from __future__ import annotations

import math
from typing import Sequence

from builtin_interfaces.msg import Duration, Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Point, PoseStamped, Quaternion, Twist
from nav_msgs.msg import Odometry, Path
import numpy as np
from std_msgs.msg import ColorRGBA, Header, String
from svg_mppi_ros.geometry import FloatArray, yaw_of_quaternion
from svg_mppi_ros.monitoring.belief_format import BELIEF_PREFIX, BELIEFS_HEADER, \
    ESTIMATE_KEYS, ESTIMATE_PREFIX, estimates_from_message
from svg_mppi_ros.monitoring.belief_state import BeliefState, Status
from svg_mppi_ros.monitoring.estimation import MassEstimate
from svg_mppi_ros.planning import NodeKind, RoadMap
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD
from visualization_msgs.msg import Marker, MarkerArray

__all__ = [
    'beliefs_message', 'command_from_twist', 'estimate_markers', 'estimates_from_message',
    'estimates_message',
    'explored_message', 'explored_names', 'graph_markers', 'obstacle_markers', 'odometry',
    'path_message',
    'pose_from_message', 'pose_message', 'quaternion_from_yaw', 'rollout_markers',
    'stamp_seconds', 'time_message', 'twist', 'waypoints_from_path', 'yaw_from_quaternion',
]


def stamp_seconds(stamp: Time) -> float:
    """Return a ``builtin_interfaces/Time`` in seconds."""
    return stamp.sec + 1e-9 * stamp.nanosec


def time_message(seconds: float) -> Time:
    """Return ``seconds`` as a ``builtin_interfaces/Time``."""
    sec = math.floor(seconds)
    return Time(sec=int(sec), nanosec=min(int(round((seconds - sec) * 1e9)), 999_999_999))


def yaw_from_quaternion(q: Quaternion) -> float:
    """Return the yaw (rotation about z, REP 103) of a quaternion; NaN stays NaN."""
    return yaw_of_quaternion(q.x, q.y, q.z, q.w)


def quaternion_from_yaw(yaw: float) -> Quaternion:
    """Return the quaternion of a rotation by ``yaw`` about z."""
    return Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2.0), w=math.cos(yaw / 2.0))


def pose_from_message(msg: PoseStamped) -> FloatArray:
    """Return (x, y, yaw) of a PoseStamped (NaN where the message has NaN)."""
    p = msg.pose.position
    return np.array([p.x, p.y, yaw_from_quaternion(msg.pose.orientation)], float)


def pose_message(pose: Sequence[float], frame_id: str, stamp: Time, z: float = 0.0
                 ) -> PoseStamped:
    """Return a PoseStamped at (x, y, yaw) in ``frame_id``."""
    msg = PoseStamped(header=Header(frame_id=frame_id, stamp=stamp))
    msg.pose.position = Point(x=float(pose[0]), y=float(pose[1]), z=float(z))
    msg.pose.orientation = quaternion_from_yaw(float(pose[2]))
    return msg


def path_message(waypoints: FloatArray, frame_id: str, stamp: Time) -> Path:
    """
    Return the waypoints (n, 2) as a Path; each pose faces the next waypoint.

    The controller reads only positions; the orientations are for RViz.
    """
    path = Path(header=Header(frame_id=frame_id, stamp=stamp))
    pts = np.asarray(waypoints, float).reshape(-1, 2)
    for k, (x, y) in enumerate(pts):
        if k + 1 < len(pts):
            ahead = pts[k + 1] - pts[k]
        elif k > 0:
            ahead = pts[k] - pts[k - 1]
        else:
            ahead = np.array([1.0, 0.0])
        path.poses.append(pose_message((x, y, math.atan2(ahead[1], ahead[0])), frame_id,
                                       stamp))
    return path


def waypoints_from_path(msg: Path) -> FloatArray:
    """Return the positions (n, 2) of a Path's poses."""
    return np.array([[p.pose.position.x, p.pose.position.y] for p in msg.poses],
                    float).reshape(-1, 2)


def twist(command: Sequence[float]) -> Twist:
    """Return a body-frame (vx, vy, wz) as a Twist."""
    msg = Twist()
    msg.linear.x, msg.linear.y, msg.angular.z = (float(c) for c in command)
    return msg


def command_from_twist(msg: Twist) -> FloatArray:
    """Return the (vx, vy, wz) of a Twist."""
    return np.array([msg.linear.x, msg.linear.y, msg.angular.z], float)


def odometry(pose: Sequence[float], body_velocity: Sequence[float], frame_id: str,
             child_frame_id: str, stamp: Time) -> Odometry:
    """Return an Odometry with the pose and the wheels' body-frame twist."""
    msg = Odometry(header=Header(frame_id=frame_id, stamp=stamp), child_frame_id=child_frame_id)
    msg.pose.pose = pose_message(pose, frame_id, stamp).pose
    msg.twist.twist = twist(body_velocity)
    return msg


def _color(r: float, g: float, b: float, a: float = 1.0) -> ColorRGBA:
    return ColorRGBA(r=float(r), g=float(g), b=float(b), a=float(a))


def _marker(kind: int, ns: str, marker_id: int, frame_id: str, stamp: Time, scale: float,
            color: ColorRGBA) -> Marker:
    marker = Marker(header=Header(frame_id=frame_id, stamp=stamp), ns=ns, id=marker_id,
                    type=kind, action=Marker.ADD)
    marker.pose.orientation.w = 1.0
    marker.scale.x = marker.scale.y = marker.scale.z = float(scale)
    marker.color = color
    marker.lifetime = Duration()
    return marker


def _cost_color(cost: float, scale: float) -> ColorRGBA:
    """Green (free) to red (as costly as the dearest passage node)."""
    f = 0.0 if scale <= 0 else min(1.0, cost / scale)
    return _color(f, 1.0 - f, 0.0)


def graph_markers(roadmap: RoadMap, frame_id: str, stamp: Time) -> MarkerArray:
    """
    Return the roadmap as markers: vertices, passage nodes coloured by cost, edges.

    Namespaces ``nodes``, ``passages`` (green free ... red costliest, Eq. 2) and ``edges``.
    """
    nodes = _marker(Marker.SPHERE_LIST, 'nodes', 0, frame_id, stamp, 0.06,
                    _color(0.2, 0.4, 1.0))
    passages = _marker(Marker.SPHERE_LIST, 'passages', 1, frame_id, stamp, 0.09,
                       _color(1.0, 1.0, 1.0))
    edges = _marker(Marker.LINE_LIST, 'edges', 2, frame_id, stamp, 0.01,
                    _color(0.5, 0.5, 0.5, 0.5))
    top = float(np.max(roadmap.costs)) if len(roadmap.costs) else 0.0
    for pos, kind, cost in zip(roadmap.nodes, roadmap.kinds, roadmap.costs):
        point = Point(x=float(pos[0]), y=float(pos[1]), z=0.0)
        if kind == NodeKind.PASSAGE:
            passages.points.append(point)
            passages.colors.append(_cost_color(float(cost), top))
        else:
            nodes.points.append(point)
    for i, j in roadmap.edges:
        for k in (i, j):
            edges.points.append(Point(x=float(roadmap.nodes[k][0]),
                                      y=float(roadmap.nodes[k][1]), z=0.0))
    return MarkerArray(markers=[nodes, passages, edges])


def rollout_markers(rollouts: FloatArray | None, best: FloatArray | None, frame_id: str,
                    stamp: Time, shown: int = 16) -> MarkerArray:
    """
    Return up to ``shown`` sampled rollouts (K, T + 1, 3) and the best one as line strips.

    Namespaces ``sampled`` (thin, grey) and ``best`` (green).
    """
    array = MarkerArray()
    if rollouts is not None and len(rollouts):
        pick = np.linspace(0, len(rollouts) - 1, min(shown, len(rollouts))).astype(int)
        for n, k in enumerate(pick):
            line = _marker(Marker.LINE_STRIP, 'sampled', n, frame_id, stamp, 0.005,
                           _color(0.6, 0.6, 0.6, 0.6))
            line.points = [Point(x=float(x), y=float(y), z=0.02) for x, y, _ in rollouts[k]]
            array.markers.append(line)
    if best is not None:
        line = _marker(Marker.LINE_STRIP, 'best', 0, frame_id, stamp, 0.03,
                       _color(0.0, 0.9, 0.2))
        line.points = [Point(x=float(x), y=float(y), z=0.03) for x, y, _ in best]
        array.markers.append(line)
    return array


def obstacle_markers(obstacles: Sequence[BoxObstacle], frame_id: str, stamp: Time,
                     mass_threshold: float = MASS_THRESHOLD) -> MarkerArray:
    """
    Return every obstacle as a cube at its pose, coloured by believed movability.

    Static: dark grey; immovable (mass >= threshold): red; movable: orange, lighter
    the lighter the box.
    """
    array = MarkerArray()
    for k, o in enumerate(obstacles):
        if o.static or o.mass is None:
            color = _color(0.3, 0.3, 0.3)
        elif o.mass >= mass_threshold:
            color = _color(0.8, 0.1, 0.1)
        else:
            f = o.mass / mass_threshold
            color = _color(1.0, 0.9 - 0.5 * f, 0.4 - 0.4 * f)
        cube = _marker(Marker.CUBE, 'obstacles', k, frame_id, stamp, 1.0, color)
        cube.pose = pose_message((o.pose.x, o.pose.y, o.pose.yaw), frame_id, stamp,
                                 z=o.size[2] / 2).pose
        cube.scale.x, cube.scale.y, cube.scale.z = (float(s) for s in o.size)
        array.markers.append(cube)
    return array


# svg_mppi/mass_beliefs: one DiagnosticStatus per box, these keys (values as text).


def estimates_message(estimates: Sequence[MassEstimate], stamp: Time,
                      mass_threshold: float = MASS_THRESHOLD) -> DiagnosticArray:
    """
    Return the mass beliefs as a DiagnosticArray: one status per box, named for it.

    The status ``name`` is ``svg_mppi: mass of <box>``, ``hardware_id`` the box, the
    message a sentence (``12 kg, 90 % in 9-17 kg; p(>= 30 kg) = 0.00``), the values the
    numbers (:data:`ESTIMATE_KEYS`). WARN for a box probably immovable (p >= 0.95).
    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    for e in estimates:
        status = DiagnosticStatus(name=ESTIMATE_PREFIX + e.name, hardware_id=e.name)
        status.level = DiagnosticStatus.WARN if e.p_immovable >= 0.95 else DiagnosticStatus.OK
        status.message = (f'{e.mass:.1f} kg, 90 % in {e.low:.1f}-{e.high:.1f} kg; '
                          f'p(>= {mass_threshold:g} kg) = {e.p_immovable:.2f} after '
                          f'{e.pushed_s:.1f} s of pushing')
        values = (e.mass, e.low, e.high, e.p_immovable, e.pushed_s, e.updates)
        status.values = [KeyValue(key=k, value=repr(float(v)) if k != 'updates' else str(v))
                         for k, v in zip(ESTIMATE_KEYS, values)]
        msg.status.append(status)
    return msg


def beliefs_message(state: BeliefState, epoch: str, answer: str, stamp: Time
                    ) -> DiagnosticArray:
    """
    Return the planner's records as ``svg_mppi/beliefs``: a header, then one status a box.

    The header (``svg_mppi: beliefs``) holds the ``epoch`` (the planner's start) and the
    ``version``, its message the planner's last answer; each box's status is named
    ``svg_mppi: belief of <box>``, its message the status, WARN while marked.
    """
    msg = DiagnosticArray()
    msg.header.stamp = stamp
    marks = ', '.join(state.marks() + sorted(state.declared())) or 'none'
    header = DiagnosticStatus(name=BELIEFS_HEADER, message=answer,
                              hardware_id=state.world.robot.name)
    header.values = [KeyValue(key='epoch', value=epoch),
                     KeyValue(key='version', value=str(state.version)),
                     KeyValue(key='immovable', value=marks)]
    msg.status.append(header)
    for record in state.records():
        box = record['box']
        status = DiagnosticStatus(name=BELIEF_PREFIX + box, hardware_id=box)
        kind = Status[record['status']]
        status.level = (DiagnosticStatus.WARN if kind in (Status.MARKED, Status.ESTIMATED)
                        else DiagnosticStatus.OK)
        status.message = kind.value + (f": {record['reason']}" if record['reason'] else '')
        status.values = [KeyValue(key=k, value=v) for k, v in record.items() if k != 'box']
        msg.status.append(status)
    return msg


def explored_message(names) -> String:
    """Return the boxes exploring offers as ``svg_mppi/explored``: names, one a line."""
    return String(data='\n'.join(sorted(names)))


def explored_names(msg: String) -> set[str]:
    """Return the names of an :func:`explored_message` (world file names are printable)."""
    return {line for line in msg.data.split('\n') if line}


def estimate_markers(estimates: Sequence[MassEstimate], obstacles: Sequence[BoxObstacle],
                     frame_id: str, stamp: Time, mass_threshold: float = MASS_THRESHOLD
                     ) -> MarkerArray:
    """
    Return one text over every box with a belief: its name, MAP mass and 90 % interval.

    Red when the box is probably immovable (p >= 0.95), white otherwise.
    """
    where = {o.name: o for o in obstacles}
    array = MarkerArray()
    for k, e in enumerate(estimates):
        o = where.get(e.name)
        if o is None:
            continue
        color = _color(1.0, 0.2, 0.2) if e.p_immovable >= 0.95 else _color(1.0, 1.0, 1.0)
        text = _marker(Marker.TEXT_VIEW_FACING, 'mass_beliefs', k, frame_id, stamp, 0.15,
                       color)
        text.pose = pose_message((o.pose.x, o.pose.y, 0.0), frame_id, stamp,
                                 z=o.size[2] + 0.2).pose
        text.text = f'{e.name}: {e.mass:.0f} kg [{e.low:.0f}-{e.high:.0f}]'
        array.markers.append(text)
    return array
