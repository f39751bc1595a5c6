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
"""B-RRT: an RRT with binary movability (paper Sec. IV-B)."""

from __future__ import annotations

from dataclasses import replace
import time

import numpy as np
from numpy.typing import NDArray

from svg_mppi_ros.geometry import ConvexSet, FloatArray, inflate_box
from svg_mppi_ros.planning.roadmap import NodeKind, Plan, PlannerSettings, RoadMap
from svg_mppi_ros.planning.visibility import plan_on_roadmap, Scene, shortcut_indices
from svg_mppi_ros.planning.waypoints import interpolate_waypoints, path_length
from svg_mppi_ros.world import World

__all__ = ['BinaryRRTPlanner']


class BinaryRRTPlanner:
    """
    Rapidly-exploring random tree (LaValle 1998) with binary movability.

    Obstacles believed movable (below the mass threshold) are inflated by a small
    ``rrt_margin`` only, so the tree may grow through their safety margin; the others are
    inflated by the full safety margin r. There are no node costs: the plan's cost is its
    length. Samples come from the generator given (seeded).

    With ``settings.rrt_connect`` (the default) it is RRT-Connect (Kuffner and LaValle
    2000): a tree from the start and one from the goal take turns to EXTEND one step
    towards a uniform sample and to CONNECT the other tree to the new node, step by step,
    until it is reached or blocked; the joined path is then shortcut greedily (each
    vertex to the farthest later one it sees). It stops at ``rrt_time_budget`` seconds
    or ``rrt_max_iterations`` samples. Otherwise one tree grows with goal bias and the
    goal is tried after each extension.
    """

    def __init__(self, settings: PlannerSettings = PlannerSettings(), seed: int = 0,
                 name: str = 'rrt') -> None:
        self.name = name
        self.settings = settings
        self.seed = seed

    def plan(self, world: World, start: tuple[float, float] | None = None,
             goal: tuple[float, float] | None = None,
             rng: np.random.Generator | None = None) -> Plan | None:
        """
        Grow a tree from ``start`` towards ``goal``.

        :return: the plan, or ``None`` if the goal was not reached within the budget.
        """
        roadmap = self.build_roadmap(world, start, goal, rng)
        plan = plan_on_roadmap(roadmap, self.settings.waypoint_spacing)
        if plan is None or not self.settings.rrt_connect:
            return plan
        goal_xy = np.asarray(goal if goal is not None else world.goal, float)
        scene = Scene.from_world(world, self.settings.mass_threshold).clear_of(goal_xy)
        if len(scene.corners) == 0 or len(plan.path) < 3:
            return plan
        path = plan.path[shortcut_indices(plan.path, self._cspace(scene))]
        if len(path) == len(plan.path):
            return plan
        return replace(plan, path=path, node_ids=(plan.node_ids[0], plan.node_ids[-1]),
                       length_m=path_length(path), cost=path_length(path),
                       waypoints=interpolate_waypoints(path, self.settings.waypoint_spacing))

    def build_roadmap(self, world: World, start: tuple[float, float] | None = None,
                      goal: tuple[float, float] | None = None,
                      rng: np.random.Generator | None = None) -> RoadMap:
        """Grow the tree(s); the goal index is -1 if the goal was never connected."""
        s = self.settings
        rng = rng if rng is not None else np.random.default_rng(self.seed)
        start_xy = np.asarray(start if start is not None else world.robot.start.xy, float)
        goal_xy = np.asarray(goal if goal is not None else world.goal, float)
        scene = Scene.from_world(world, s.mass_threshold).clear_of(goal_xy)
        footprints = ConvexSet(scene.corners)
        cspace = self._cspace(scene)

        special = np.array([start_xy, goal_xy])
        empty_edges = np.zeros((0, 2), np.intp)
        if len(cspace) == 0:
            edges = np.array([[0, 1]], np.intp)
            return RoadMap(self.name, special, np.array([NodeKind.START, NodeKind.GOAL], np.int8),
                           np.zeros(2), edges, 0, 1)
        kinds_start = np.array([NodeKind.START], np.int8)
        inside = footprints.contains(special).any(axis=1)
        outside = ~scene.in_bounds(special)
        for k, label in enumerate(('start', 'goal')):
            if outside[k] or inside[k]:
                where = 'outside the room' if outside[k] else 'inside an obstacle'
                return RoadMap(self.name, start_xy[None], kinds_start, np.zeros(1), empty_edges,
                               0, -1, (), f'{label} {special[k].tolist()} is {where}')
        relaxed = cspace.contains(special)         # margins start/goal already lie in
        if s.rrt_connect:
            return self._connect(scene, cspace, footprints, relaxed, start_xy, goal_xy, rng)

        cap = s.rrt_max_iterations + 2
        tree = np.empty((cap, 2))
        parent = np.full(cap, -1, dtype=np.intp)
        tree[0] = start_xy
        size = 1
        goal_index = -1
        x_min, x_max, y_min, y_max = scene.bounds
        lows, highs = np.array([x_min, y_min]), np.array([x_max, y_max])
        samples = rng.uniform(lows, highs, size=(s.rrt_max_iterations, 2))
        use_goal = rng.random(s.rrt_max_iterations) < s.rrt_goal_bias

        if self._free(cspace, footprints, start_xy, goal_xy, relaxed[0] | relaxed[1]):
            tree[1], parent[1], size, goal_index = goal_xy, 0, 2, 1
        for it in range(s.rrt_max_iterations if goal_index < 0 else 0):
            target = goal_xy if use_goal[it] else samples[it]
            dists = np.linalg.norm(tree[:size] - target, axis=1)
            near = int(np.argmin(dists))
            step = target - tree[near]
            if dists[near] <= 1e-9:
                continue
            if dists[near] > s.rrt_step:
                step *= s.rrt_step / dists[near]
            new = tree[near] + step
            side = cspace.normals[..., 0] * new[0] + cspace.normals[..., 1] * new[1]
            if np.any(np.all(side < cspace.offsets - 1e-9, axis=1)):
                continue
            if not self._free(cspace, footprints, tree[near], new,
                              relaxed[0] if near == 0 else None):
                continue
            tree[size], parent[size] = new, near
            size += 1
            if np.linalg.norm(new - goal_xy) <= 1e-9:
                goal_index = size - 1
                break
            if self._free(cspace, footprints, new, goal_xy, relaxed[1]):
                tree[size], parent[size] = goal_xy, size - 1
                goal_index = size
                size += 1
                break

        kinds = np.full(size, NodeKind.FREE, dtype=np.int8)
        kinds[0] = NodeKind.START
        if goal_index >= 0:
            kinds[goal_index] = NodeKind.GOAL
        edges = np.stack([parent[1:size], np.arange(1, size)], axis=1).astype(np.intp)
        reason = '' if goal_index >= 0 else (
            f'the tree did not reach the goal in {s.rrt_max_iterations} samples')
        return RoadMap(self.name, tree[:size].copy(), kinds, np.zeros(size), edges, 0,
                       goal_index, (), reason)

    def _cspace(self, scene: Scene) -> ConvexSet:
        """Obstacles as the tree sees them: movable ones by ``rrt_margin``, the rest by r."""
        s = self.settings
        light = inflate_box(scene.corners, max(s.rrt_margin, 1e-6)).reshape(-1, 8, 2)
        heavy = inflate_box(scene.corners, s.safety_margin).reshape(-1, 8, 2)
        return ConvexSet(np.where(scene.movable[:, None, None], light, heavy))

    def _connect(self, scene: Scene, cspace: ConvexSet, footprints: ConvexSet,
                 relaxed: NDArray[np.bool_], start_xy: FloatArray, goal_xy: FloatArray,
                 rng: np.random.Generator) -> RoadMap:
        """RRT-Connect from start and goal; the roadmap holds both trees and the join."""
        s = self.settings
        cap = min(8 * s.rrt_max_iterations, 400_000) + 2     # CONNECT adds several per sample
        nodes = np.empty((cap, 2))
        parent = np.full(cap, -1, dtype=np.intp)
        tree_of = np.zeros(cap, dtype=np.int8)         # 0: the start's tree, 1: the goal's
        nodes[0], nodes[1], tree_of[1] = start_xy, goal_xy, 1
        size = 2
        x_min, x_max, y_min, y_max = scene.bounds
        samples = rng.uniform((x_min, y_min), (x_max, y_max), size=(s.rrt_max_iterations, 2))
        deadline = time.perf_counter() + s.rrt_time_budget
        # Segments from start or goal may leave the margins those lie in (see ``_free``).
        ends_relaxed = {0: relaxed[0], 1: relaxed[1]}

        def free(a_index: int, b: FloatArray) -> bool:
            rel = ends_relaxed.get(a_index) if a_index < 2 else None
            return self._free(cspace, footprints, nodes[a_index], b, rel)

        def extend(tree: int, target: FloatArray) -> tuple[int, bool]:
            """One step of ``tree`` towards ``target``: (new node or -1, reached)."""
            nonlocal size
            mine = np.nonzero(tree_of[:size] == tree)[0]
            dists = np.linalg.norm(nodes[mine] - target, axis=1)
            k = int(np.argmin(dists))
            near, dist = int(mine[k]), float(dists[k])
            if dist <= 1e-9:
                return near, True
            new = target if dist <= s.rrt_step else nodes[near] + (target - nodes[near]) * (
                s.rrt_step / dist)
            if not scene.in_bounds(new[None])[0] or not free(near, new):
                return -1, False
            nodes[size], parent[size], tree_of[size] = new, near, tree
            size += 1
            return size - 1, dist <= s.rrt_step

        join: tuple[int, int] | None = None
        if free(0, goal_xy):
            join = (0, 1)
        grow = 0
        for it in range(s.rrt_max_iterations if join is None else 0):
            if size + 64 >= cap or time.perf_counter() > deadline:
                break
            new, _ = extend(grow, samples[it])
            if new >= 0:
                # CONNECT: the other tree steps towards the new node until blocked.
                while size + 1 < cap:
                    other, reached = extend(1 - grow, nodes[new])
                    if other < 0:
                        break
                    if reached:
                        join = (new, other) if grow == 0 else (other, new)
                        break
                if join is not None:
                    break
            grow = 1 - grow

        kinds = np.full(size, NodeKind.FREE, dtype=np.int8)
        kinds[0], kinds[1] = NodeKind.START, NodeKind.GOAL
        links = [(int(parent[k]), k) for k in range(2, size)]
        if join is not None and join[0] != join[1]:
            links.append(join)
        edges = np.array(links, dtype=np.intp).reshape(-1, 2)
        reason = '' if join is not None else (
            f'the trees did not meet in {s.rrt_max_iterations} samples or '
            f'{s.rrt_time_budget:g} s')
        return RoadMap(self.name, nodes[:size].copy(), kinds, np.zeros(size), edges, 0,
                       1 if join is not None else -1, (), reason)

    @staticmethod
    def _free(cspace: ConvexSet, footprints: ConvexSet, a: FloatArray, b: FloatArray,
              relaxed: NDArray[np.bool_] | None) -> bool:
        """Tell whether segment a-b is clear; ``relaxed`` margins only block by footprint."""
        a, b = a[None], b[None]
        poly = np.arange(len(cspace))
        seg = np.zeros(len(cspace), dtype=np.intp)
        hit = cspace.clip(a, b, seg, poly)
        if not hit.any():
            return True
        if relaxed is None or not relaxed[poly[hit]].all():
            return False
        return not footprints.clip(a, b, seg[hit], poly[hit]).any()
