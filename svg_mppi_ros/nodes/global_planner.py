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
from svg_mppi_ros.monitoring.beliefs import explorable, remaining_path, route_cost_change
from svg_mppi_ros.monitoring.estimation import EstimationSettings, MassBelief
from svg_mppi_ros.monitoring.monitor import replan_after_mark
from svg_mppi_ros.nodes import params, qos, topics
from svg_mppi_ros.nodes.common import EstimateInput, load_world_parameter, mark_non_movable, \
    now_seconds, PoseInput, Repeats, run_node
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
        self.beliefs = self.world
        self.marks: list[str] = []     # obstacles believed non-movable, oldest mark first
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
        self.create_subscription(String, topics.NON_MOVABLE, self._on_non_movable,
                                 qos.LATCHED_NAMES)
        # The movability monitor's mass estimates (mass_estimation): planned with, and a
        # replan when they change the route's cost by replan_hysteresis.
        self.estimates = EstimateInput(self, self.world,
                                       lambda: float(self.values['mass_threshold']),
                                       on_change=self._on_estimates, explored_topic=False)
        # Exploring (explore_probability): the boxes offered, for the controller's clones
        # and the monitor's estimator; the estimator's prior for a box never pushed.
        self.explored_pub = self.create_publisher(String, topics.EXPLORED, qos.latched(1))
        self.diag_pub = self.create_publisher(DiagnosticArray, topics.DIAGNOSTICS, 10)
        self.priors: dict[str, MassBelief] = {}
        self.explore_warned = False
        self.planned_failed_unexplored = False   # no path, and no estimator to explore yet
        self.route: np.ndarray | None = None          # the path last published
        self.route_masses: dict[str, float] = {}      # the masses it was planned with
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

    def _apply_parameters(self, changes) -> None:
        self.values = params.read(self, params.PLANNER)
        self.planner = self._make_planner()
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
        name = msg.data
        mass = float(self.values['non_movable_mass'])
        marked = mark_non_movable(self.beliefs, name, mass)
        if marked is None:
            text = f'non_movable: no obstacle named {short(name)}; ignored'
            if self.refusals.fresh(text):
                self.get_logger().warning(text)
            return
        self.estimates.note_named(name)
        if marked[1] == mass:
            return
        previous = self.beliefs
        self.beliefs, before = marked
        self.get_logger().info(f'{name} is not movable: believed mass {before} -> {mass} kg')
        # As the closed-loop runner does (monitor.replan_after_mark): a mark that leaves no
        # way first undoes one earlier mark at a time, oldest first, then itself, then
        # every earlier one; only the last try publishes a failure.

        def attempt(beliefs: World, why: str, last: bool) -> bool | None:
            self.beliefs = beliefs
            ok, _ = self.plan(f'{name}: {why}', publish_failure=last)
            return True if ok or self.waiting else None

        self.beliefs, _, self.marks = replan_after_mark(
            self.beliefs, previous, self.world, name, self.marks, attempt,
            tell=lambda why: self.get_logger().warning(f'no path with {name} non-movable: '
                                                       f'{why}'),
            stop=lambda: not self.context.ok(), kept=self.estimates.probably_immovable())

    def _on_estimates(self, estimates) -> None:
        """
        Plan again if the estimates changed the rest of the route's cost enough.

        Or, with no route and ``explore_probability`` set, at the estimator's first
        message: the plan that found no path could not explore without it.
        """
        if self.waiting or self.goal is None:
            return
        if self.route is None:
            if (self.planned_failed_unexplored and
                    float(self.values['explore_probability']) > 0.0):
                self.planned_failed_unexplored = False
                self.plan('the mass estimator is up, exploring is possible')
            return
        robot = self.poses.book.latest(self.world.robot.name)
        if robot is None:
            return
        world = self.current_world()
        threshold = float(self.values['mass_threshold'])
        now = {o.name: float(o.mass) for o in world.obstacles if o.is_movable(threshold)}
        change = route_cost_change(remaining_path(self.route, robot.pose[:2]), world.obstacles,
                                   float(self.values['safety_margin']), self.route_masses, now,
                                   float(self.values['replan_hysteresis']),
                                   float(self.values['node_cost_scale']))
        if change is not None:
            # As the closed-loop runner does: with no other path the route stays.
            self.plan(f"mass estimates changed the route's push cost by {change:+.1f}",
                      publish_failure=False, explore=False)
        elif now != self.route_masses and not self.route_kept_said:
            self.route_kept_said = True             # once per route: estimates stream
            self.get_logger().info(
                "mass estimates changed the route's push cost by at most replan_hysteresis "
                f"({float(self.values['replan_hysteresis']):g} of its cost): route kept")

    def _on_replan(self, request: Trigger.Request, response: Trigger.Response
                   ) -> Trigger.Response:
        ok, message = self.plan('replan requested')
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
        """Return the beliefs at the latest measured poses (:class:`ObservedWorld`)."""
        return self.poses.observe(self.beliefs, now_seconds(self),
                                  float(self.values['non_movable_mass']))

    def current_world(self) -> World:
        """Return the beliefs (mass estimates applied) at the latest measured poses."""
        return self.estimates.apply(self.current().world)

    def plan(self, why: str, publish_failure: bool = True,
             explore: bool = True) -> tuple[bool, str]:
        """
        Plan from the robot's latest pose; publish the path.

        With no path, explore (:meth:`_explore`) if ``explore``; then, with none still,
        publish an empty path (the controller stops), unless ``publish_failure`` is false
        (the caller has another try, or keeps the route it has).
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
        world = self.current_world()
        t0 = time.perf_counter()
        trail = np.array([*self.trail, np.array(robot.pose[:2], float)])
        plan = plan_with_retreat(self.planner, world, trail, goal=self.goal,
                                 cancelled=lambda: not self.context.ok())
        if plan is None and explore and self.context.ok():
            explored, explored_world = self._explore(trail)
            if explored is not None:
                plan, world = explored, explored_world
        elapsed = time.perf_counter() - t0
        if not self.context.ok():
            return False, 'not planned: shutting down'
        stamp = self.get_clock().now().to_msg()
        if plan is None:
            message = (f'{why}: no path from ({robot.pose[0]:.2f}, {robot.pose[1]:.2f}) to '
                       f'({self.goal[0]:.2f}, {self.goal[1]:.2f}) ({elapsed * 1e3:.0f} ms)')
            if not publish_failure:
                self.get_logger().info(message)
                return False, message
            self.path_pub.publish(path_message(np.zeros((0, 2)), self.world.frame_id, stamp))
            self.route = None               # no route for the estimates to reprice
            message += '; published an empty path, the robot stops'
            self.get_logger().error(message)
            return False, message
        self.path_pub.publish(path_message(plan.waypoints, self.world.frame_id, stamp))
        self.graph_pub.publish(graph_markers(plan.roadmap, self.world.frame_id, stamp))
        threshold = float(self.values['mass_threshold'])
        self.route = plan.path
        self.route_masses = {o.name: float(o.mass) for o in world.obstacles
                             if o.is_movable(threshold)}
        self.route_kept_said = False
        self.planned_once = True
        if plan.lead_in:
            why += f' (no path from here: back along the trail first, {plan.lead_in} points)'
        message = (f'{why}: {plan.planner} path of {plan.length_m:.2f} m, '
                   f'{len(plan.waypoints)} waypoints, through {len(plan.passage_ids)} of the '
                   f"graph's {plan.roadmap.passage_count} passage nodes, "
                   f'{elapsed * 1e3:.0f} ms')
        self.get_logger().info(message)
        return True, message

    def _explore(self, trail: np.ndarray):
        """
        With no path: offer the boxes that may be light as movable, and plan again.

        Beyond the paper (``explore_probability``), as the closed-loop runner's
        ``--explore``: :func:`svg_mppi_ros.monitoring.beliefs.explorable` names the boxes, from the
        monitor's estimates or, for a box never pushed, the estimator's prior. They stay
        offered (on ``svg_mppi/explored``) if that finds a path; a truly heavy one is then
        marked by the estimator. Only with an estimator publishing (``mass_estimation`` on
        the monitor): otherwise the 30 s monitor alone would find it out.

        :return: the plan or ``None``, and the beliefs planned with.
        """
        probability = float(self.values['explore_probability'])
        if probability <= 0.0:
            return None, None
        if not self.estimates.heard:
            self.planned_failed_unexplored = True      # plan again when they come
            if not self.explore_warned:
                self.explore_warned = True
                self.get_logger().warning(
                    f'explore_probability is {probability:g} but no estimates have come on '
                    f'{self.resolve_topic_name(topics.MASS_BELIEFS)} (mass_estimation on the '
                    'monitor): not exploring until they do')
            return None, None
        threshold = float(self.values['mass_threshold'])
        estimates, named, explored = self.estimates.snapshot()
        p_light = {}
        for o in self.world.obstacles:
            if o.static or o.mass is None:
                continue
            e = estimates.get(o.name)
            if e is not None and e.updates:
                p_light[o.name] = 1.0 - e.p_immovable
            else:
                p_light[o.name] = 1.0 - self._prior(o.name, o.mass).p_above(threshold)
        offer = explorable(self.current().world, self.estimates.original, p_light,
                           explored | named, threshold, probability)
        if not offer:
            return None, None
        offered = explored | set(offer)
        self.estimates.set_explored(offered)
        world = self.current_world()
        plan = plan_with_retreat(self.planner, world, trail, goal=self.goal,
                                 cancelled=lambda: not self.context.ok())
        if plan is None:
            self.estimates.set_explored(explored)
            return None, None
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
        return plan, world

    def _prior(self, name: str, mass: float) -> MassBelief:
        """Return the estimator's prior for ``name`` (the monitor's, by the same params)."""
        if name not in self.priors:
            settings = EstimationSettings(
                prior_sigma=float(self.values['estimation_prior_sigma']),
                prior_outlier=float(self.values['estimation_prior_outlier']),
                mass_threshold=float(self.values['mass_threshold']))
            self.priors[name] = MassBelief(name, mass, settings)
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
