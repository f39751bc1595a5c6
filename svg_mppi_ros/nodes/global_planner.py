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
"""``global_planner``: SVG (or a baseline) from the live poses to the goal, as a Path."""

from __future__ import annotations

import collections
import math
import time

from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import PoseStamped
from nav_msgs.msg import Path
import numpy as np
from rcl_interfaces.msg import SetParametersResult
from rclpy.node import Node
from std_msgs.msg import String
from std_srvs.srv import Trigger
from svg_mppi_ros.monitoring.belief_state import parse_mark_request, Status
from svg_mppi_ros.monitoring.estimation import EstimationSettings, MassBelief
from svg_mppi_ros.monitoring.replanning import Replanner, ReplanSettings
from svg_mppi_ros.nodes import params, qos, topics
from svg_mppi_ros.nodes.common import BeliefInput, load_world_parameter, now_seconds, \
    PoseInput, Repeats, run_node
from svg_mppi_ros.nodes.conversions import explored_message, graph_markers, \
    obstacle_markers, path_message, pose_from_message
from svg_mppi_ros.planning import make_planner, Planner
from svg_mppi_ros.planning.retreat import plan_with_retreat
from svg_mppi_ros.poses import BodyState
from svg_mppi_ros.text import short
from svg_mppi_ros.world import World
from visualization_msgs.msg import MarkerArray

__all__ = ['GlobalPlanner', 'main']


class GlobalPlanner(Node):
    """
    Plans once every pose has arrived, again on a new goal, a replan call or new beliefs.

    The goal is the world file's (``plan_on_start``) or the latest on ``goal_pose``;
    ``svg_mppi/cancel`` forgets it and publishes an empty path (the robot stops).
    Publishes ``svg_mppi/path`` (latched), ``svg_mppi/graph`` (the roadmap: nodes,
    passage nodes coloured by their Eq. 2 cost, edges) and ``svg_mppi/obstacles``.
    """

    def __init__(self) -> None:
        super().__init__('global_planner')
        params.declare(self, params.PLANNER)
        self.world: World = load_world_parameter(self)
        self.values = params.read(self, params.PLANNER)
        self.planner: Planner = self._make_planner()
        self.goal: tuple[float, float] | None = (
            tuple(self.world.goal) if self.values['plan_on_start'] else None)
        self.poses = PoseInput(self, self.world)
        self.refusals = Repeats()
        self.unknown: tuple[str, ...] = ()
        self.waiting = True
        self.planned_once = False
        self.add_on_set_parameters_callback(self._check_parameters)
        self.add_post_set_parameters_callback(self._apply_parameters)
        self.path_pub = self.create_publisher(Path, topics.PATH, qos.LATCHED_PATH)
        self.graph_pub = self.create_publisher(MarkerArray, topics.GRAPH, qos.latched(1))
        self.obstacles_pub = self.create_publisher(MarkerArray, topics.OBSTACLES, qos.MARKERS)
        self.create_subscription(PoseStamped, topics.GOAL, self._on_goal, 10)
        # A mark request: one plan, its answer in the records on svg_mppi/beliefs.
        self.create_subscription(String, topics.NON_MOVABLE, self._on_non_movable,
                                 qos.LATCHED_NAMES)
        # The beliefs this node owns, with the movability monitor's mass estimates
        # (mass_estimation): planned with, and a replan when they change the route's
        # cost by replan_hysteresis.
        self.beliefs = BeliefInput(self, self.world, float(self.values['non_movable_mass']),
                                   float(self.values['mass_threshold']), owner=True,
                                   on_estimates=self._on_estimates)
        self.replanner = Replanner(self.beliefs.state, self._replan_settings(),
                                   self._plan_with, self._p_light)
        self.trail_now = np.zeros((1, 2))
        # Exploring (explore_probability): the boxes offered, for the controller's clones
        # and the monitor's estimator; the estimator's prior for a box never pushed.
        self.explored_pub = self.create_publisher(String, topics.EXPLORED, qos.latched(1))
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.priors: dict[str, MassBelief] = {}
        self.explore_warned = False
        self.planned_failed_unexplored = False   # no path, and no estimator to explore yet
        self.route_kept_said = False                  # 'route kept' logged for this route
        self.create_service(Trigger, topics.REPLAN, self._on_replan)
        self.create_service(Trigger, topics.CANCEL, self._on_cancel)
        self.create_timer(0.1, self._wait_for_poses)
        self.create_timer(1.0, self._watch_unknown)
        # The robot's own trail, for a replan with no path from where it stands
        # (planning.retreat): a point every 5 cm, the last 100 m.
        self.trail: collections.deque = collections.deque(maxlen=2000)
        self.create_timer(0.1, self._record_trail)
        self.create_timer(float(self.values['markers_period']), self._publish_obstacles)
        goal = (f'goal {self.goal} from the world file' if self.goal is not None
                else f'waiting for a goal on {self.resolve_topic_name(topics.GOAL)}')
        self.get_logger().info(
            f'world {self.world.name} ({self.world.source}); planner {self.planner.name}; '
            f'{goal}; waiting for the first pose of {len(self.poses.book.names)} bodies')

    # -- parameters ---------------------------------------------------------------------

    def _make_planner(self) -> Planner:
        return make_planner(str(self.values['planner']), params.planner_settings(self.values),
                            seed=int(self.values['rrt_seed']))

    def _check_parameters(self, changes) -> SetParametersResult:
        return params.screen(params.PLANNER, self.values, changes, params.planner_settings)

    def _replan_settings(self) -> ReplanSettings:
        v = self.values
        return ReplanSettings(float(v['replan_hysteresis']), float(v['explore_probability']),
                              float(v['safety_margin']), float(v['node_cost_scale']))

    def _apply_parameters(self, changes) -> None:
        self.values = params.read(self, params.PLANNER)
        self.planner = self._make_planner()
        self.beliefs.configure(float(self.values['non_movable_mass']),
                               float(self.values['mass_threshold']))
        self.replanner.settings = self._replan_settings()
        self.get_logger().info('parameters changed: ' + ', '.join(
            f'{p.name}={p.value}' for p in changes) + '; planning again')
        self.plan('parameters changed')

    # -- inputs -------------------------------------------------------------------------

    def _wait_for_poses(self) -> None:
        if not self.waiting:
            return
        values = self.poses.values
        now = now_seconds(self)
        book = self.poses.book
        waiting = [n for n in book.missing()
                   if n == self.world.robot.name or book.state(
                       n, now, float(values['pose_timeout']),
                       float(values['obstacle_pose_timeout'])) == BodyState.WAITING]
        if waiting:
            self.get_logger().info(f'waiting for poses of {", ".join(waiting)}',
                                   throttle_duration_sec=5.0)
            return
        self.waiting = False
        never = book.missing()
        if never:
            self.get_logger().warning(
                f'no pose of {", ".join(never)} in {values["obstacle_pose_timeout"]} s: '
                "planning with them unknown (immovable, at the world file's poses)")
        if self.goal is not None:
            self.plan('all poses arrived')

    def _watch_unknown(self) -> None:
        """Plan again when an obstacle goes unknown (it may be the box the path pushes)."""
        if self.waiting:
            return
        unknown = self.current().unknown
        new = [n for n in unknown if n not in self.unknown]
        self.unknown = unknown
        if new and self.goal is not None and self.planned_once:
            self.plan(f'{", ".join(new)} unknown (no pose)')

    def _record_trail(self) -> None:
        robot = self.poses.book.latest(self.world.robot.name)
        if robot is None or not np.all(np.isfinite(robot.pose[:2])):
            return
        here = np.array(robot.pose[:2], float)
        if not self.trail or np.linalg.norm(here - self.trail[-1]) >= 0.05:
            self.trail.append(here)

    def _on_goal(self, msg: PoseStamped) -> None:
        x, y, _ = pose_from_message(msg)
        if msg.header.frame_id != self.world.frame_id:
            text = (f'goal refused: frame {short(msg.header.frame_id, 40)}, expected '
                    f'{self.world.frame_id!r}; the previous path stays')
            if self.refusals.fresh(text):
                self.get_logger().error(text)
            return
        problem = self.world.goal_problem(float(x), float(y))
        if problem:
            text = f'goal refused: {problem}; the previous path stays'
            if self.refusals.fresh(text):
                self.get_logger().error(text)
            return
        self.goal = (float(x), float(y))
        self.get_logger().info(f'new goal ({x:.2f}, {y:.2f})')
        self.plan('new goal')

    def _on_non_movable(self, msg: String) -> None:
        """Mark the box of a request and plan once (the fallbacks of replanning.py)."""
        name, reason = parse_mark_request(msg.data)
        state = self.beliefs.state
        if name not in state.boxes:
            text = f'non_movable: no obstacle named {short(name)}; ignored'
            if self.refusals.fresh(text):
                self.get_logger().warning(text)
            return
        mass = float(self.values['non_movable_mass'])
        before = state.marked_world().obstacle(name).mass
        already = state.status(name) in (Status.MARKED, Status.ESTIMATED)
        state.answer(name)
        if already:
            self.beliefs.publish(f'{name} was marked already ({reason})')
            return
        self.get_logger().info(f'{name} is not movable: believed mass {before} -> {mass} kg '
                               f'({reason})')
        if self.waiting or self.goal is None:
            state.mark(name, reason)          # planned with once there is a plan to make
            self.beliefs.publish(f'{name} marked ({reason}); not planned: no poses or goal yet')
            return
        _, message = self.plan(f'{name}: {reason}', after_event=True, mark=name, reason=reason)
        self.beliefs.publish(message)

    def _on_estimates(self) -> None:
        """
        Plan again if the estimates changed the rest of the route's cost enough.

        Or, with no route and ``explore_probability`` set, at the estimator's first
        message: the plan that found no path could not explore without it.
        """
        if self.waiting or self.goal is None:
            return
        if self.replanner.route is None:
            if (self.planned_failed_unexplored and
                    float(self.values['explore_probability']) > 0.0):
                self.planned_failed_unexplored = False
                self.plan('the mass estimator is up, exploring is possible')
            return
        robot = self.poses.book.latest(self.world.robot.name)
        if robot is None:
            return
        change = self.replanner.cost_change(self.current().world, robot.pose[:2])
        if change is not None:
            # With no other path the route stays.
            self.plan(f"mass estimates changed the route's push cost by {change:+.1f}",
                      publish_failure=False, for_cost=True)
        elif (self.beliefs.state.movable_masses() != self.replanner.route_masses
              and not self.route_kept_said):
            self.route_kept_said = True             # once per route: estimates stream
            self.get_logger().info(
                "mass estimates changed the route's push cost by at most replan_hysteresis "
                f"({float(self.values['replan_hysteresis']):g} of its cost): route kept")

    def _on_replan(self, request: Trigger.Request, response: Trigger.Response
                   ) -> Trigger.Response:
        ok, message = self.plan('replan requested', after_event=True, reason='replan requested')
        response.success = ok
        response.message = message
        return response

    def _on_cancel(self, request: Trigger.Request, response: Trigger.Response
                   ) -> Trigger.Response:
        self.goal = None
        self.path_pub.publish(path_message(np.zeros((0, 2)), self.world.frame_id,
                                           self.get_clock().now().to_msg()))
        response.success = True
        response.message = 'cancelled: goal forgotten, empty path published, the robot stops'
        self.get_logger().warning(response.message)
        return response

    # -- planning -----------------------------------------------------------------------

    def current(self):
        """Return the marked beliefs at the latest measured poses (:class:`ObservedWorld`)."""
        return self.poses.observe(self.beliefs.state.marked_world(), now_seconds(self),
                                  float(self.values['non_movable_mass']))

    def current_world(self) -> World:
        """Return what the planner believes (estimates, offers) at the latest poses."""
        return self.beliefs.state.planner_view(self.current().world)

    def _at_poses(self, marked: World) -> World:
        return self.poses.observe(marked, now_seconds(self),
                                  float(self.values['non_movable_mass'])).world

    def _plan_with(self, world: World):
        return plan_with_retreat(self.planner, world, self.trail_now, goal=self.goal,
                                 cancelled=lambda: not self.context.ok())

    def plan(self, why: str, publish_failure: bool = True, explore: bool = True,
             for_cost: bool = False, after_event: bool = False, mark: str | None = None,
             reason: str = '') -> tuple[bool, str]:
        """
        Plan from the robot's latest pose; publish the path, and the beliefs.

        ``after_event``: a mark request (``mark``, ``reason``) or a replan call, with the
        fallbacks of :meth:`Replanner.after_mark`; ``for_cost``: the estimates changed
        the route's cost (no exploring, the route stays if no other is found). Otherwise
        one plan, exploring if ``explore``. With no path, publish an empty path (the
        controller stops), unless ``publish_failure`` is false (the route stays).
        """
        if self.waiting:
            missing = ', '.join(self.poses.book.missing())
            return False, f'not planned: waiting for poses of {missing}'
        if self.goal is None:
            return False, (f'not planned: no goal (send one on '
                           f'{self.resolve_topic_name(topics.GOAL)}; plan_on_start is false, '
                           'or the goal was cancelled)')
        # Planning moves nothing: any valid robot pose will do, however old (a replayed
        # bag); the controller will not drive on a stale one.
        problem = self.poses.book.robot_problem(now_seconds(self), math.inf)
        robot = self.poses.book.latest(self.world.robot.name)
        if problem is not None or robot is None:
            return False, f'not planned: {problem}'
        t0 = time.perf_counter()
        self.trail_now = np.array([*self.trail, np.array(robot.pose[:2], float)])
        replanner = self.replanner
        if after_event:
            plan = replanner.after_mark(
                mark, reason, self._at_poses,
                tell=lambda text: self.get_logger().warning(
                    f'no path with {mark or "the current beliefs"} non-movable: {text}'),
                stop=lambda: not self.context.ok())
        elif for_cost:
            plan = replanner.replan_for_cost(self.current().world)
        else:
            plan = replanner.attempt(self.current().world, explore and self.context.ok())
            if plan is not None:
                replanner.take(plan)
        elapsed = time.perf_counter() - t0
        if not self.context.ok():
            return False, 'not planned: shutting down'
        if replanner.last_offer:
            self._tell_offer(replanner.last_offer)
        stamp = self.get_clock().now().to_msg()
        if plan is None:
            message = (f'{why}: no path from ({robot.pose[0]:.2f}, {robot.pose[1]:.2f}) to '
                       f'({self.goal[0]:.2f}, {self.goal[1]:.2f}) ({elapsed * 1e3:.0f} ms)')
            if not publish_failure:
                self.get_logger().info(message)
                return False, message
            self.path_pub.publish(path_message(np.zeros((0, 2)), self.world.frame_id, stamp))
            replanner.route = None          # no route for the estimates to reprice
            message += '; published an empty path, the robot stops'
            self.get_logger().error(message)
            self.beliefs.publish(message)
            return False, message
        self.path_pub.publish(path_message(plan.waypoints, self.world.frame_id, stamp))
        self.graph_pub.publish(graph_markers(plan.roadmap, self.world.frame_id, stamp))
        self.route_kept_said = False
        self.planned_once = True
        if plan.lead_in:
            why += f' (no path from here: back along the trail first, {plan.lead_in} points)'
        message = (f'{why}: {plan.planner} path of {plan.length_m:.2f} m, '
                   f'{len(plan.waypoints)} waypoints, through {len(plan.passage_ids)} of the '
                   f"graph's {plan.roadmap.passage_count} passage nodes, "
                   f'{elapsed * 1e3:.0f} ms')
        self.get_logger().info(message)
        self.beliefs.publish(message)
        return True, message

    def _p_light(self) -> dict[str, float]:
        """
        Return each box's probability of being light, for exploring (``explore_probability``).

        Beyond the paper: from the monitor's estimates or, for a box never pushed, the
        estimator's prior. Only with an estimator publishing (``mass_estimation`` on the
        monitor): otherwise the 30 s monitor alone would find a heavy box out, and
        nothing is offered.
        """
        if not self.beliefs.heard:
            self.planned_failed_unexplored = True      # plan again when they come
            if not self.explore_warned:
                self.explore_warned = True
                self.get_logger().warning(
                    f'explore_probability is {self.values["explore_probability"]:g} but no '
                    f'estimates have come on {self.resolve_topic_name(topics.MASS_BELIEFS)} '
                    '(mass_estimation on the monitor): not exploring until they do')
            return {}
        threshold = float(self.values['mass_threshold'])
        estimates = self.beliefs.state.estimates
        p_light = {}
        for o in self.world.obstacles:
            if o.static or o.mass is None:
                continue
            e = estimates.get(o.name)
            if e is not None and e.updates:
                p_light[o.name] = 1.0 - e.p_immovable
            else:
                p_light[o.name] = 1.0 - self._prior(o.name, o.mass).p_above(threshold)
        return p_light

    def _tell_offer(self, offer: dict[str, tuple[float, float]]) -> None:
        """Say which boxes exploring offers: the log, ``svg_mppi/explored``, /diagnostics."""
        threshold = float(self.values['mass_threshold'])
        offered = self.beliefs.state.offered()
        self.explored_pub.publish(explored_message(offered))
        text = ('no path with these beliefs; trying boxes that may be light: '
                + ', '.join(f'{n} ({mass:.0f} kg, p = {light:.2f} of under {threshold:.0f} kg)'
                            for n, (mass, light) in sorted(offer.items())))
        self.get_logger().info(text)
        # An operator should know the robot is sent to push what the world file calls
        # immovable.
        status = DiagnosticStatus(level=DiagnosticStatus.WARN, name='svg_mppi: global planner',
                                  message=text, hardware_id=self.world.robot.name)
        status.values = [KeyValue(key='exploring', value=','.join(sorted(offer))),
                         KeyValue(key='explored', value=','.join(sorted(offered)))]
        diag = DiagnosticArray(status=[status])
        diag.header.stamp = self.get_clock().now().to_msg()
        self.diag_pub.publish(diag)

    def _prior(self, name: str, mass: float) -> MassBelief:
        """Return the estimator's prior for ``name`` (the monitor's, by the same params)."""
        if name not in self.priors:
            settings = EstimationSettings(
                prior_sigma=float(self.values['estimation_prior_sigma']),
                prior_outlier=float(self.values['estimation_prior_outlier']))
            self.priors[name] = MassBelief(name, mass, settings,
                                           float(self.values['mass_threshold']))
        return self.priors[name]

    def _publish_obstacles(self) -> None:
        if self.obstacles_pub.get_subscription_count() == 0 or self.waiting:
            return
        self.obstacles_pub.publish(obstacle_markers(
            self.current_world().obstacles, self.world.frame_id,
            self.get_clock().now().to_msg(), float(self.values['mass_threshold'])))

    def close(self) -> None:
        """Leave the graph with the pose intake's helper node."""
        self.poses.destroy()


def main() -> int:
    """Run the global planner (``ros2 run svg_mppi_ros global_planner``)."""
    return run_node(GlobalPlanner)


if __name__ == '__main__':
    raise SystemExit(main())
