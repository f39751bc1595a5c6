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
"""One visibility-graph machinery for SVG, BVG and NVG (paper Algorithm 1, Sec. IV-B)."""

from __future__ import annotations

from dataclasses import dataclass, replace
import math

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import ConvexSet, FloatArray, inflate_box, obstacle_corners
from svg_mppi_ros.planning.astar import astar
from svg_mppi_ros.planning.passage import backing_masses, edge_push_costs, passage_nodes
from svg_mppi_ros.planning.roadmap import NodeKind, PassageNode, Plan, PlannerSettings, RoadMap
from svg_mppi_ros.planning.waypoints import interpolate_waypoints, path_length
from svg_mppi_ros.world import Movability, World

__all__ = ['Scene', 'VisibilityGraphPlanner', 'plan_on_roadmap', 'shortcut_indices']


@dataclass(frozen=True, slots=True)
class Scene:
    """
    A world reduced to arrays for planning.

    :param corners: obstacle footprints, shape (P, 4, 2).
    :param masses: believed masses, ``inf`` for static obstacles, shape (P,).
    :param movable: belief that the obstacle can be pushed, shape (P,).
    :param robot_half_width: half the robot's footprint width [m]; a pushing robot keeps
        at least this plus 1 cm from immovable obstacles.
    """

    corners: FloatArray
    masses: FloatArray
    movable: NDArray[np.bool_]
    bounds: tuple[float, float, float, float]
    robot_half_width: float = 0.2585

    @classmethod
    def from_world(cls, world: World, mass_threshold: float) -> Scene:
        corners = np.array([obstacle_corners(o) for o in world.obstacles]).reshape(-1, 4, 2)
        masses = np.array([math.inf if o.static or o.mass is None else o.mass
                           for o in world.obstacles], dtype=float)
        movable = np.array([o.is_movable(mass_threshold) for o in world.obstacles], dtype=bool)
        b = world.bounds
        return cls(corners, masses, movable, (b.x_min, b.x_max, b.y_min, b.y_max),
                   0.5 * min(world.robot.size[0], world.robot.size[1]))

    def clear_of(self, points: FloatArray) -> Scene:
        """
        Return the scene without the movable boxes that cover any of ``points``.

        Beyond the paper, used for the goal: a box believed movable that has been pushed
        onto the goal is the controller's to push off, not a reason for "no path"; the
        graph is built as if it were not there. (A start inside a box stays an error: the
        robot cannot be there.)
        """
        if len(self.corners) == 0:
            return self
        covers = ConvexSet(self.corners).contains(np.asarray(points, float).reshape(-1, 2))
        drop = covers.any(axis=0) & self.movable
        if not np.any(drop):
            return self
        keep = ~drop
        return replace(self, corners=self.corners[keep], masses=self.masses[keep],
                       movable=self.movable[keep])

    def in_bounds(self, points: FloatArray, tol: float = 1e-9) -> NDArray[np.bool_]:
        x_min, x_max, y_min, y_max = self.bounds
        return ((points[:, 0] >= x_min - tol) & (points[:, 0] <= x_max + tol)
                & (points[:, 1] >= y_min - tol) & (points[:, 1] <= y_max + tol))


class VisibilityGraphPlanner:
    """
    Visibility graph over obstacles inflated by r, plus passage nodes (Algorithm 1).

    Free-space nodes are the vertices of the inflated obstacles that lie in free space and
    in the room; an edge joins two nodes that see each other past every inflated
    obstacle.
    Only edges tangent to the obstacle at both vertex ends are kept (the reduced
    visibility graph): a shortest path never bends at a convex vertex otherwise.

    Passage nodes (policy CONTINUOUS or BINARY) are added for every pair of obstacles
    closer than 2r of which at least one is believed movable. A passage node lies inside
    some obstacles' margins. Its edges may cross the margin of any box believed movable
    (the robot is pushing there), never a footprint; and they keep from immovable
    obstacles only the room the robot's footprint needs (half its width + 1 cm), so a
    push path never squeezes between immovable obstacles the robot does not fit
    between. A start or goal inside a margin may leave it, never go deeper.

    ``midpoints`` (CONTINUOUS only, beyond the paper): every passage node at the middle
    of its boundary instead of shifted by Eq. 1, still weighed by Eq. 2 there (see
    :class:`svg_mppi_ros.planning.MidpointFallback`).
    """

    def __init__(self, name: str, movability: Movability,
                 settings: PlannerSettings = PlannerSettings(), midpoints: bool = False) -> None:
        self.name = name
        self.movability = movability
        self.settings = settings
        self.midpoints = midpoints

    # -- public ---------------------------------------------------------------------------

    def plan(self, world: World, start: tuple[float, float] | None = None,
             goal: tuple[float, float] | None = None) -> Plan | None:
        """
        Plan from ``start`` (default: the robot's start) to ``goal`` (default: the world's).

        :return: the plan, or ``None`` if no path exists.
        """
        start_xy = np.asarray(start if start is not None else world.robot.start.xy, float)
        goal_xy = np.asarray(goal if goal is not None else world.goal, float)
        scene = self._scene(world, goal_xy)
        plan = plan_on_roadmap(self.build_scene_roadmap(scene, start_xy, goal_xy),
                               self.settings.waypoint_spacing)
        return None if plan is None else self._shortcut(plan, scene)

    def _shortcut(self, plan: Plan, scene: Scene) -> Plan:
        """
        Skip path vertices where a straight segment through free space joins the ends.

        Beyond the paper. The reduced graph keeps an edge into a free-space vertex only if
        it is tangent there, which is right between free-space vertices but not where the
        path goes on through a passage: a path could go out to a passage node, double
        back to a vertex the start could not reach directly, and on through the clutter.
        A segment in no margin (every obstacle kept r away) is never worse: shorter, and
        it skips node costs. Greedy, from the start: each vertex joins the farthest later
        one it sees so.
        """
        path = plan.path
        if len(path) < 3 or len(scene.corners) == 0:
            return plan
        margins = ConvexSet(inflate_box(scene.corners, self.settings.safety_margin
                                        ).reshape(-1, 8, 2))
        keep = shortcut_indices(path, margins)
        if len(keep) == len(path):
            return plan
        ids = tuple(plan.node_ids[k] for k in keep)
        new_path = path[keep]
        return replace(plan, path=new_path, node_ids=ids, length_m=path_length(new_path),
                       cost=plan.roadmap.path_cost(ids, new_path),
                       waypoints=interpolate_waypoints(new_path,
                                                       self.settings.waypoint_spacing))

    def build_roadmap(self, world: World, start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None) -> RoadMap:
        """Build the graph with start and goal connected to it."""
        start_xy = np.asarray(start if start is not None else world.robot.start.xy, float)
        goal_xy = np.asarray(goal if goal is not None else world.goal, float)
        return self.build_scene_roadmap(self._scene(world, goal_xy), start_xy, goal_xy)

    def _scene(self, world: World, goal: FloatArray) -> Scene:
        scene = Scene.from_world(world, self.settings.mass_threshold)
        if self.movability == Movability.NONE:
            return scene
        return scene.clear_of(goal)

    def build_scene_roadmap(self, scene: Scene, start: FloatArray, goal: FloatArray) -> RoadMap:
        r = self.settings.safety_margin
        footprints = ConvexSet(scene.corners)
        margins = ConvexSet(inflate_box(scene.corners, r).reshape(-1, 8, 2))

        if self.movability == Movability.NONE:
            scene = replace(scene, movable=np.zeros_like(scene.movable))
        free, prev_v, next_v, owner = self._free_nodes(scene, margins)
        passages = self._passages(scene, footprints) if self.movability != Movability.NONE \
            else []
        special = np.array([start, goal])

        nodes = np.vstack([special, free, np.array([p.position for p in passages]).reshape(-1, 2)])
        kinds = np.concatenate([[NodeKind.START, NodeKind.GOAL],
                                np.full(len(free), NodeKind.FREE),
                                np.full(len(passages), NodeKind.PASSAGE)]).astype(np.int8)
        costs = np.concatenate([[0.0, 0.0], np.zeros(len(free)),
                                [self.settings.node_cost_scale * p.cost for p in passages]])

        reason = ''
        inside = footprints.contains(special)
        outside = ~scene.in_bounds(special)
        for k, label in enumerate(('start', 'goal')):
            if outside[k]:
                reason = f'{label} {special[k].tolist()} is outside the room'
            elif inside[k].any():
                obstacle = int(np.argmax(inside[k]))
                reason = f'{label} {special[k].tolist()} is inside obstacle #{obstacle}'
        if reason:
            return RoadMap(self.name, nodes, kinds, costs, np.zeros((0, 2), np.intp), 0, 1,
                           tuple(passages), reason)

        # Which margins of movable boxes an edge from each node may cross (their
        # footprints always block): a start or goal leaves the margins it lies in; an edge
        # of a passage node is a push manoeuvre and may cross any movable box's margin.
        # Edges between free-space nodes respect every margin.
        n_free = len(free)
        within = np.zeros((len(nodes), len(scene.corners)), dtype=bool)   # free: in none
        within[:2] = margins.contains(special)
        if passages:
            within[2 + n_free:] = margins.contains(nodes[2 + n_free:])
        relaxed = within.copy()
        if passages:
            relaxed[2 + n_free:] |= scene.movable
        relaxed &= scene.movable
        # How close an edge may come to each immovable obstacle: r between free-space
        # nodes; from a start or goal already closer, that distance (it may leave, never
        # squeeze in deeper); from a passage node, where the robot is pushing, just the
        # room its footprint needs (half-width + 1 cm), or the node's own distance if less.
        # Distances are measured as the inflated polygons measure them (an octagon grows
        # by d for margin d), so a node lies exactly on the boundary of its own clearance.
        clearance = np.full((len(nodes), len(scene.corners)), r)
        if len(scene.corners):
            clearance[:2] = np.clip(r + margins.excess(special), 0.0, r)
        pair_of = np.full((len(nodes), 2), -1, dtype=np.intp)
        if passages:
            pair_of[2 + n_free:] = [p.pair for p in passages]
            if len(scene.corners):
                # Every immovable obstacle but the node's own gap's is kept half the width
                # + 1 cm away, or the robot would run into it (a node that lies closer leads
                # nowhere but across its gap); its own, placed that far (``keep_off``),
                # is kept the node's distance if that is less (the boundary may be oblique).
                pushing = min(r, scene.robot_half_width + 0.01)
                own = np.clip(r + margins.excess(nodes[2 + n_free:]), 0.0, pushing)
                rows = np.arange(len(passages))[:, None]
                in_pair = np.zeros_like(own, dtype=bool)
                in_pair[rows, pair_of[2 + n_free:]] = True
                clearance[2 + n_free:] = np.where(in_pair | (not self.settings.keep_off), own,
                                                  pushing)
        # Where a node stands only once its movable box has given way (``keep_off``), that
        # box blocks the node's edges where it then lies.
        pushed = np.full(len(nodes), -1, dtype=np.intp)
        push = np.zeros((len(nodes), 2))
        for k, p in enumerate(passages):
            if p.push != (0.0, 0.0):
                pushed[2 + n_free + k] = p.pair[0] if scene.movable[p.pair[0]] else p.pair[1]
                push[2 + n_free + k] = p.push
        edges = self._visible_edges(nodes, n_free, prev_v, next_v, owner, within, relaxed,
                                    clearance, pair_of, scene.movable, margins, footprints,
                                    pushed, push, scene.corners)
        edge_costs = None
        if self.movability == Movability.CONTINUOUS and self.settings.edge_cost:
            edge_costs = self.settings.node_cost_scale * self._edge_costs(
                nodes, edges, pair_of, scene)
        return RoadMap(self.name, nodes, kinds, costs, edges, 0, 1, tuple(passages), reason,
                       edge_costs)

    # -- stages ---------------------------------------------------------------------------

    def _free_nodes(self, scene: Scene, margins: ConvexSet
                    ) -> tuple[FloatArray, FloatArray, FloatArray, NDArray[np.intp]]:
        """
        Vertices of the inflated obstacles usable as nodes (Algorithm 1, lines 4-11).

        A vertex in free space (in no margin) and in the room is a node. Returns the
        positions, each node's neighbouring vertices on its own polygon, and the index of
        that polygon.
        """
        empty = np.zeros((0, 2))
        if len(margins) == 0:
            return empty, empty, empty, np.zeros(0, dtype=np.intp)
        verts = margins.vertices                         # (P, 8, 2)
        prev_v = np.roll(verts, 1, axis=1).reshape(-1, 2)
        next_v = np.roll(verts, -1, axis=1).reshape(-1, 2)
        flat = verts.reshape(-1, 2)
        owner = np.repeat(np.arange(verts.shape[0]), verts.shape[1])
        keep = scene.in_bounds(flat) & ~margins.contains(flat).any(axis=1)
        return flat[keep], prev_v[keep], next_v[keep], owner[keep]

    def _passages(self, scene: Scene, footprints: ConvexSet) -> list[PassageNode]:
        """Passage nodes for every close pair with a movable member (lines 12-19)."""
        r = self.settings.safety_margin
        count = len(scene.corners)
        if count < 2:
            return []
        iu, ju = np.triu_indices(count, k=1)
        lo, hi = footprints.lo, footprints.hi
        # A pair needs a movable member; bounding boxes 2r apart cannot hold a narrow gap.
        near = ~np.any((lo[ju] - hi[iu] >= 2 * r) | (lo[iu] - hi[ju] >= 2 * r), axis=1)
        take = (scene.movable[iu] | scene.movable[ju]) & near
        iu, ju = iu[take], ju[take]
        if len(iu) == 0:
            return []
        if self.movability == Movability.BINARY:
            shift = np.ones((len(iu), 2))
            cost = np.zeros((len(iu), 2))
        else:
            # An obstacle that will not be pushed counts as infinitely heavy for the shift
            # (the node sits on the movable side) and adds no mass term to Eq. 2.
            pushable = np.stack([scene.movable[iu], scene.movable[ju]], axis=1)
            masses = np.stack([scene.masses[iu], scene.masses[ju]], axis=1)
            shift = np.where(pushable, masses, math.inf)
            cost = np.where(pushable, masses, 0.0)
            if self.midpoints:
                shift = np.ones_like(shift)
        pairs = list(zip(iu.tolist(), ju.tolist()))
        fixed = ~np.stack([scene.movable[iu], scene.movable[ju]], axis=1)
        keep_off = (np.where(fixed, min(r, scene.robot_half_width + 0.01), 0.0)
                    if self.settings.keep_off else None)
        walls = scene.corners[~scene.movable]
        out = passage_nodes(pairs, scene.corners[iu], scene.corners[ju], shift, cost, r,
                            keep_off=keep_off, fixed_corners=walls)
        if out and self.movability == Movability.CONTINUOUS and self.settings.count_backing:
            # Place again with each pushed side weighing what it must push along.
            extra = backing_masses(out, scene.corners, scene.masses, scene.movable, r,
                                   self.settings.mass_threshold)
            if extra:
                # (Only pushable sides are swept, so the others get nothing.)
                behind = np.array([extra.get(p, (0.0, 0.0)) for p in pairs])
                out = passage_nodes(pairs, scene.corners[iu], scene.corners[ju],
                                    shift if self.midpoints else shift + behind,
                                    cost + behind, r, behind, keep_off, walls)
        if not out:
            return out
        positions = np.array([p.position for p in out])
        # A node may lie in its own movable box (pushed out of the way), in no other.
        inside = footprints.contains(positions)
        rows = np.arange(len(out))[:, None]
        pair = np.array([p.pair for p in out])
        inside[rows, pair] &= ~scene.movable[pair]
        valid = scene.in_bounds(positions) & ~inside.any(axis=1)
        return [p for p, ok in zip(out, valid) if ok]

    def _edge_costs(self, nodes: FloatArray, edges: NDArray[np.intp],
                    pair_of: NDArray[np.intp], scene: Scene) -> FloatArray:
        """Eq. 2 along every edge (:func:`edge_push_costs`); a gap's own edge skips its pair."""
        masses = np.where(scene.movable, scene.masses, 0.0)
        u, v = edges[:, 0], edges[:, 1]
        skip = np.zeros((len(edges), len(scene.corners)), dtype=bool)
        same = (pair_of[u, 0] >= 0) & np.all(pair_of[u] == pair_of[v], axis=1)
        rows = np.nonzero(same)[0]
        skip[rows, pair_of[u[rows], 0]] = True
        skip[rows, pair_of[u[rows], 1]] = True
        return edge_push_costs(nodes[u], nodes[v], scene.corners, masses,
                               self.settings.safety_margin, skip)

    def _visible_edges(self, nodes: FloatArray, n_free: int, prev_v: FloatArray,
                       next_v: FloatArray, owner: NDArray[np.intp], within: NDArray[np.bool_],
                       relaxed: NDArray[np.bool_], clearance: FloatArray,
                       pair_of: NDArray[np.intp], movable: NDArray[np.bool_],
                       margins: ConvexSet, footprints: ConvexSet, pushed: NDArray[np.intp],
                       push: FloatArray, corners: FloatArray) -> NDArray[np.intp]:
        n = len(nodes)
        iu, ju = np.triu_indices(n, k=1)
        a, b = nodes[iu], nodes[ju]
        keep = np.linalg.norm(b - a, axis=1) > 1e-9
        # Tangency at free-space vertex ends (indices 2 .. 2 + n_free - 1), except from
        # inside the vertex's own margin (``within``): from inside a convex margin no line
        # to its own vertices is tangent, and those vertices are the way out. Passage nodes
        # lie within r of their boxes by construction (refusing them sent paths metres out
        # to another vertex and back); a start or goal
        # inside any margin skips the test for every vertex.
        free_lo, free_hi = 2, 2 + n_free
        r = self.settings.safety_margin
        in_margin = np.zeros(n, dtype=bool)
        if clearance.shape[1]:
            in_margin[:2] = np.any(clearance[:2] < r, axis=1)
        for end, other in ((iu, ju), (ju, iu)):
            k = np.nonzero((end >= free_lo) & (end < free_hi) & keep)[0]
            idx = end[k] - free_lo
            d = nodes[other[k]] - nodes[end[k]]
            s1 = _cross(d, prev_v[idx] - nodes[end[k]])
            s2 = _cross(d, next_v[idx] - nodes[end[k]])
            keep[k] &= (s1 * s2 >= -1e-12) | in_margin[other[k]] | within[other[k], owner[idx]]
        iu, ju, a, b = iu[keep], ju[keep], a[keep], b[keep]
        if len(margins) == 0 or len(iu) == 0:
            return np.stack([iu, ju], axis=1).astype(np.intp)

        # Movable box: its margin blocks unless relaxed at an end, its footprint always.
        # Immovable obstacle: the box inflated by the ends' clearance blocks.
        ei, pi = margins.candidate_pairs(a, b)
        # The edge between the entry and exit nodes of one gap is the passage itself: the
        # pair's movable obstacles do not block it (the robot pushes through between them);
        # an immovable one still keeps the nodes' distance from it.
        same_gap = (pair_of[iu[ei], 0] >= 0) & np.all(pair_of[iu[ei]] == pair_of[ju[ei]], axis=1)
        own = same_gap & np.any(pair_of[iu[ei]] == pi[:, None], axis=1)
        if self.settings.keep_off:
            own &= movable[pi]
        ei, pi = ei[~own], pi[~own]
        blocked = np.zeros(len(iu), dtype=bool)
        is_movable = movable[pi]
        free_pass = is_movable & (relaxed[iu[ei], pi] | relaxed[ju[ei], pi])
        strict = is_movable & ~free_pass
        blocked[ei[strict][margins.clip(a, b, ei[strict], pi[strict])]] = True
        fixed = ~is_movable
        allowed = np.minimum(clearance[iu[ei[fixed]], pi[fixed]],
                             clearance[ju[ei[fixed]], pi[fixed]])
        # Below r, allow 1 cm of slack: the octagon measure differs slightly along an edge.
        shrink = r - allowed + np.where(allowed < r, 0.01, 1e-7)
        blocked[ei[fixed][margins.clip(a, b, ei[fixed], pi[fixed], shrink)]] = True
        moved_u = pushed[iu[ei]] == pi
        moved_v = pushed[ju[ei]] == pi
        loose = free_pass & ~blocked[ei] & ~moved_u & ~moved_v
        if np.any(loose):
            blocked[ei[loose][footprints.clip(a, b, ei[loose], pi[loose])]] = True
        for moved, end in ((moved_u, iu), (moved_v, ju)):
            take = np.nonzero(free_pass & moved)[0]
            if len(take) == 0:
                continue
            shifted = ConvexSet(corners[pi[take]] + push[end[ei[take]]][:, None, :])
            rows = np.arange(len(take))
            hit = shifted.clip(a[ei[take]], b[ei[take]], rows, rows)
            blocked[ei[take][hit]] = True
        ok = ~blocked
        return np.stack([iu[ok], ju[ok]], axis=1).astype(np.intp)


def shortcut_indices(path: FloatArray, blocking: ConvexSet) -> list[int]:
    """
    Return the path vertices a greedy shortcut keeps: each joins the farthest later one.

    From the start, each kept vertex is joined to the farthest later vertex whose
    straight segment crosses none of ``blocking``'s polygons (the next one if none is).
    """
    iu, ju = np.triu_indices(len(path), k=2)
    a, b = path[iu], path[ju]
    ei, pi = blocking.candidate_pairs(a, b)
    blocked = np.zeros(len(iu), dtype=bool)
    blocked[ei[blocking.clip(a, b, ei, pi)]] = True
    sees = np.zeros((len(path), len(path)), dtype=bool)
    sees[iu[~blocked], ju[~blocked]] = True
    keep = [0]
    while keep[-1] != len(path) - 1:
        later = np.nonzero(sees[keep[-1]])[0]
        keep.append(int(later.max()) if len(later) else keep[-1] + 1)
    return keep


def _cross(u: FloatArray, v: FloatArray) -> FloatArray:
    return u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]


def plan_on_roadmap(roadmap: RoadMap, spacing: float) -> Plan | None:
    """
    Search a roadmap with A* and resample the path into waypoints.

    :return: the plan, or ``None`` if the goal cannot be reached.
    """
    if roadmap.reason:
        return None
    ids = astar(roadmap)
    if ids is None:
        return None
    path = roadmap.nodes[ids]
    return Plan(planner=roadmap.planner, path=path, waypoints=interpolate_waypoints(path, spacing),
                node_ids=tuple(ids), length_m=path_length(path),
                cost=roadmap.path_cost(ids, path), roadmap=roadmap)
