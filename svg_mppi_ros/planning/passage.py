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
"""Passage nodes between two obstacles: the three-stage construction of paper Sec. III-A."""

from __future__ import annotations

import math
from typing import Sequence, TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from shapely import STRtree
from shapely.geometry import MultiPoint, Polygon

from svg_mppi_ros.geometry import ConvexSet, FloatArray, obstacle_corners
from svg_mppi_ros.planning.roadmap import PassageNode

if TYPE_CHECKING:
    from svg_mppi_ros.world import BoxObstacle

__all__ = ['backing_masses', 'boundary_gamma', 'edge_push_costs', 'node_cost',
           'passage_boundaries', 'passage_nodes', 'polygons_overlap', 'route_push_cost',
           'segment_box_distance']


def boundary_gamma(mass_i: float, mass_j: float) -> float:
    """
    Return gamma = m_j / (m_i + m_j) of paper Eq. 1.

    The node is v_z = v_j + gamma (v_i - v_j) with v_i on obstacle i and v_j on
    obstacle j: the heavier j is, the closer the node moves to i. This is the reading
    the paper's text asks for (the node shifts towards the lighter obstacle); Eq. 1
    read with v_i as the origin would shift it towards the heavier one.
    An immovable side counts as infinitely heavy.

    >>> boundary_gamma(5.0, 20.0)
    0.8
    """
    if math.isinf(mass_j) and math.isinf(mass_i):
        return 0.5
    if math.isinf(mass_j):
        return 1.0
    if math.isinf(mass_i):
        return 0.0
    total = mass_i + mass_j
    return 0.5 if total <= 0.0 else mass_j / total


def node_cost(d_i: float, d_j: float, cost_mass_i: float, cost_mass_j: float,
              margin: float) -> float:
    """
    Return the passage node cost of paper Eq. 2.

    C_z = max(0, 1 - d_i / r) m_i + max(0, 1 - d_j / r) m_j, where a neighbour that will
    not be pushed (static, or at or above the mass threshold) enters with mass 0.

    >>> round(node_cost(0.1, 0.25, 5.0, 20.0, 0.3), 6)
    6.666667
    """
    return (max(0.0, 1.0 - d_i / margin) * cost_mass_i
            + max(0.0, 1.0 - d_j / margin) * cost_mass_j)


def _nearest_on_polygons(points: FloatArray, corners: FloatArray
                         ) -> tuple[FloatArray, FloatArray]:
    """
    Nearest boundary points of a batch of polygons.

    :param points: shape (M, K, 2): K query points per polygon.
    :param corners: shape (M, V, 2).
    :return: nearest points (M, K, 2) and their distances (M, K).
    """
    a = corners[:, None, :, :]                                   # (M, 1, V, 2)
    d = np.roll(corners, -1, axis=1)[:, None] - a                # (M, 1, V, 2)
    rel = points[:, :, None, :] - a                              # (M, K, V, 2)
    t = np.clip(np.sum(rel * d, axis=3) / np.sum(d * d, axis=3), 0.0, 1.0)
    proj = a + t[..., None] * d                                  # (M, K, V, 2)
    dist = np.linalg.norm(proj - points[:, :, None, :], axis=3)  # (M, K, V)
    best = np.argmin(dist, axis=2)[..., None]                    # (M, K, 1)
    nearest = np.take_along_axis(proj, best[..., None], axis=2)[:, :, 0]
    return nearest, np.take_along_axis(dist, best, axis=2)[..., 0]


def segment_box_distance(a: FloatArray, b: FloatArray, corners: FloatArray) -> FloatArray:
    """
    Euclidean distance from segments to convex polygons, pair by pair (0 if they meet).

    :param a: segment starts, shape (M, 2); ``b`` the ends.
    :param corners: one polygon per segment, shape (M, V, 2), counter-clockwise.
    :return: shape (M,).

    >>> box = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    >>> float(segment_box_distance(np.array([[-1.0, 1.5]]), np.array([[2.0, 1.5]]), box)[0])
    0.5
    """
    if len(a) == 0:
        return np.zeros(0)
    ab = b - a                                                   # (M, 2)
    _, d_ends = _nearest_on_polygons(np.stack([a, b], axis=1), corners)   # (M, 2)
    rel = corners - a[:, None]                                   # (M, V, 2)
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-18)[:, None]
    t = np.clip(np.einsum('mvi,mi->mv', rel, ab) / length2, 0.0, 1.0)
    d_vertices = np.linalg.norm(rel - t[..., None] * ab[:, None], axis=2)   # (M, V)
    dist = np.minimum(d_ends.min(axis=1), d_vertices.min(axis=1))
    # Zero where the segment (or the point, if a = b) enters the polygon.
    rows = np.arange(len(a))
    meets = ConvexSet(corners).clip(a, b, rows, rows)
    return np.where(meets, 0.0, dist)


def edge_push_costs(a: FloatArray, b: FloatArray, corners: FloatArray, cost_masses: FloatArray,
                    margin: float, skip: NDArray[np.bool_] | None = None) -> FloatArray:
    """
    Charge every edge, by Eq. 2, for the boxes it passes closer to than its ends do.

    Beyond the paper. Eq. 2 weighs a passage node by how deep into each neighbour's
    margin it lies, max(0, 1 - d / r) m; an edge that runs on past other boxes inside
    their margins (the robot is 0.52 m wide, r is 0.3 m) pushes them too but paid
    nothing, so SVG's search, which pays for mass at nodes only, preferred such edges
    (a plan could slide metres along a wall past boxes lying just off it, because no
    node there cost anything). Per edge and box
    the charge is m (max(0, 1 - d_edge / r) - max(0, 1 - d_end / r)) where it is
    positive: d_edge the edge's least distance to the box, d_end the nearer end's, so
    the depth a node already has (and pays for, if the box is its pair's) is not paid
    again, and an edge that only leaves a margin pays nothing.

    :param a: edge starts, shape (E, 2); ``b`` the ends.
    :param corners: the obstacles' footprints, shape (P, 4, 2).
    :param cost_masses: mass charged per obstacle [kg], 0 for those not pushed, (P,).
    :param margin: the safety margin r [m].
    :param skip: (E, P) pairs to leave out (an edge through its own gap), or ``None``.
    :return: cost per edge, shape (E,).

    >>> box = np.array([[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]])
    >>> round(float(edge_push_costs(np.array([[-1.0, 1.1]]), np.array([[2.0, 1.1]]), box,
    ...                             np.array([12.0]), 0.3)[0]), 6)
    8.0
    """
    out = np.zeros(len(a))
    heavy = np.nonzero(cost_masses > 0.0)[0]
    if len(a) == 0 or len(heavy) == 0:
        return out
    lo = corners[heavy].min(axis=1) - margin
    hi = corners[heavy].max(axis=1) + margin
    seg_lo, seg_hi = np.minimum(a, b), np.maximum(a, b)
    near = ((seg_lo[:, None] < hi[None]) & (seg_hi[:, None] > lo[None])).all(axis=2)
    ei, k = np.nonzero(near)
    pi = heavy[k]
    if skip is not None:
        keep = ~skip[ei, pi]
        ei, pi = ei[keep], pi[keep]
    if len(ei) == 0:
        return out
    poly = corners[pi]
    d_edge = segment_box_distance(a[ei], b[ei], poly)
    d_end = np.minimum(segment_box_distance(a[ei], a[ei], poly),
                       segment_box_distance(b[ei], b[ei], poly))
    depth = np.maximum(0.0, 1.0 - d_edge / margin) - np.maximum(0.0, 1.0 - d_end / margin)
    np.add.at(out, ei, cost_masses[pi] * np.maximum(0.0, depth))
    return out


def route_push_cost(path: FloatArray, obstacles: Sequence[BoxObstacle], margin: float,
                    masses: dict[str, float], scale: float = 1.0) -> float:
    """
    Eq. 2 over a whole route: sum over boxes of max(0, 1 - d / r) m, d the route's distance.

    What the route's cost owes to the masses it pushes: each movable box in ``masses``
    the path comes within ``margin`` of is charged its mass times the depth of that
    approach, as a passage node is (paper Eq. 2). Used to tell whether a new belief
    changes the route's cost enough to plan again.

    :param path: the route's vertices (n, 2).
    :param masses: mass per box name [kg]; boxes not named cost nothing.
    :param scale: the planner's ``node_cost_scale``.
    """
    path = np.asarray(path, float).reshape(-1, 2)
    named = [o for o in obstacles if o.name in masses]
    if len(path) == 0 or not named:
        return 0.0
    a, b = (path[:-1], path[1:]) if len(path) > 1 else (path, path)
    corners = np.array([obstacle_corners(o) for o in named])              # (B, 4, 2)
    # Only segments that come within the margin of a box's bounding box are measured.
    lo, hi = corners.min(axis=1) - margin, corners.max(axis=1) + margin
    seg_lo, seg_hi = np.minimum(a, b), np.maximum(a, b)
    near = ((seg_lo[:, None] < hi[None]) & (seg_hi[:, None] > lo[None])).all(axis=2)
    seg, box = np.nonzero(near)
    if len(seg) == 0:
        return 0.0
    d = segment_box_distance(a[seg], b[seg], corners[box])
    nearest = np.full(len(named), np.inf)
    np.minimum.at(nearest, box, d)
    weights = np.array([masses[o.name] for o in named])
    return scale * float(np.sum(np.maximum(0.0, 1.0 - nearest / margin) * weights))


def polygons_overlap(a: FloatArray, b: FloatArray, eps: float = 1e-12) -> NDArray[np.bool_]:
    """
    Tell which pairs of convex polygons overlap or touch (separating axis theorem).

    :param a: shape (M, V, 2), counter-clockwise.
    :param b: shape (M, W, 2), counter-clockwise.
    :return: shape (M,).
    """
    def axes(poly: FloatArray) -> FloatArray:
        d = np.roll(poly, -1, axis=1) - poly
        return np.stack([d[..., 1], -d[..., 0]], axis=-1)

    normals = np.concatenate([axes(a), axes(b)], axis=1)          # (M, V + W, 2)
    pa = np.einsum('mki,mvi->mkv', normals, a)
    pb = np.einsum('mki,mvi->mkv', normals, b)
    separated = (pa.max(axis=2) < pb.min(axis=2) - eps) | (pb.max(axis=2) < pa.min(axis=2) - eps)
    return ~np.any(separated, axis=1)


def passage_boundaries(corners_i: FloatArray, corners_j: FloatArray, reach: float
                       ) -> tuple[list[list[FloatArray]], FloatArray]:
    """
    Find the entry and exit boundaries of the gaps between pairs of convex obstacles.

    Stage I: from every vertex of one obstacle, the nearest point on the other; the pairs
    closer than ``reach`` (2r), and always the closest pair, mark the passage area.
    Stage II: the convex hull of those points; its edges that join a point on obstacle i
    to a point on obstacle j are the entry and exit boundaries (one if the hull is flat).
    The hull's bridge edges are found directly: a segment from a point on i to a point on
    j is a hull edge when every point lies on one side of it.

    :param corners_i: footprints of the pairs' first obstacles, shape (M, V, 2).
    :param corners_j: footprints of the pairs' second obstacles, shape (M, W, 2).
    :return: per pair, its boundaries (each of shape (2, 2): point on i, then point on
        j); and the distance between the obstacles, shape (M,) (0 if they overlap).
    """
    m = len(corners_i)
    if m == 0:
        return [], np.zeros(0)
    near_on_j, dist_i = _nearest_on_polygons(corners_i, corners_j)   # i's vertices -> j
    near_on_i, dist_j = _nearest_on_polygons(corners_j, corners_i)   # j's vertices -> i
    gap = np.minimum(dist_i.min(axis=1), dist_j.min(axis=1))
    gap[polygons_overlap(corners_i, corners_j)] = 0.0

    keep_i = dist_i <= reach
    keep_j = dist_j <= reach
    closest_from_i = dist_i.min(axis=1) <= dist_j.min(axis=1)
    rows = np.arange(m)
    keep_i[rows[closest_from_i], np.argmin(dist_i, axis=1)[closest_from_i]] = True
    keep_j[rows[~closest_from_i], np.argmin(dist_j, axis=1)[~closest_from_i]] = True

    # Points on i: i's kept vertices and the feet of j's kept vertices; same for j.
    on_i = np.concatenate([corners_i, near_on_i], axis=1)             # (M, V + W, 2)
    on_j = np.concatenate([near_on_j, corners_j], axis=1)
    valid_i = np.concatenate([keep_i, keep_j], axis=1)
    valid_j = valid_i
    points = np.concatenate([on_i, on_j], axis=1)                     # (M, 2(V + W), 2)
    valid = np.concatenate([valid_i, valid_j], axis=1)

    p = on_i[:, :, None, :]                                           # (M, A, 1, 2)
    q = on_j[:, None, :, :]                                           # (M, 1, B, 2)
    direction = q - p                                                 # (M, A, B, 2)
    length = np.linalg.norm(direction, axis=3)
    rel = points[:, None, None, :, :] - p[:, :, :, None, :]           # (M, A, B, K, 2)
    cross = direction[..., None, 0] * rel[..., 1] - direction[..., None, 1] * rel[..., 0]
    tol = 1e-9 * np.maximum(length, 1e-9)[..., None]
    ignore = ~valid[:, None, None, :]
    left = np.all((cross >= -tol) | ignore, axis=3)
    right = np.all((cross <= tol) | ignore, axis=3)
    candidate = valid_i[:, :, None] & valid_j[:, None, :] & (length > 1e-9)

    out: list[list[FloatArray]] = []
    for k in range(m):
        boundaries: list[FloatArray] = []
        if gap[k] > 0.0:
            flat = False
            for side in (left[k], right[k]):
                options = np.where(candidate[k] & side, length[k], -1.0)
                a, b = np.unravel_index(int(np.argmax(options)), options.shape)
                if options[a, b] < 0.0:
                    continue
                if left[k][a, b] and right[k][a, b]:
                    flat = True
                segment = np.array([on_i[k, a], on_j[k, b]])
                if not any(np.abs(segment - s).max() < 1e-9 for s in boundaries):
                    boundaries.append(segment)
            if flat:
                boundaries = boundaries[:1]
        out.append(boundaries)
    return out, gap


def point_polygons_distance(points: FloatArray, corners: FloatArray) -> FloatArray:
    """
    Distance from each point to its polygon (0 inside).

    :param points: shape (M, 2).
    :param corners: shape (M, V, 2), counter-clockwise, convex.
    """
    _, dist = _nearest_on_polygons(points[:, None, :], corners)
    d = np.roll(corners, -1, axis=1) - corners
    side = d[..., 0] * (points[:, None, 1] - corners[..., 1]) \
        - d[..., 1] * (points[:, None, 0] - corners[..., 0])
    inside = np.all(side > 0.0, axis=1)
    return np.where(inside, 0.0, dist[:, 0])


def passage_nodes(pairs: list[tuple[int, int]], corners_i: FloatArray, corners_j: FloatArray,
                  shift_masses: FloatArray, cost_masses: FloatArray, margin: float,
                  behind: FloatArray | None = None,
                  keep_off: FloatArray | None = None,
                  fixed_corners: FloatArray | None = None) -> list[PassageNode]:
    """
    Place the passage nodes of obstacle pairs (Stage III, paper Eq. 1-2).

    One node per entry/exit boundary, at v_z = v_j + gamma (v_i - v_j). Pairs that are
    2r or more apart, or that touch or overlap, get none.

    :param pairs: obstacle indices (i, j) of each pair.
    :param corners_i: shape (M, V, 2); ``corners_j`` likewise.
    :param shift_masses: masses used for gamma, shape (M, 2) (``inf`` for a side that
        never moves; equal values give the midpoint, as BVG does).
    :param cost_masses: masses used in Eq. 2, shape (M, 2) (0 for a side that will not
        be pushed, and for both sides when the policy has no node costs).
    :param margin: the safety margin r [m].
    :param behind: shape (M, 2): the part of the masses that is what lies behind each
        side (:func:`backing_masses`), recorded on the nodes; ``None``: nothing.
    :param keep_off: shape (M, 2): the least distance of the node from each side along
        its boundary [m], 0 for none. Beyond the paper: an immovable side gets the room
        the robot's footprint needs (half its width + 1 cm), so where the gap is narrower
        the node moves on into the movable box, which the robot pushes out of its way
        (Eq. 1 alone would put it on the box's face, where the robot does not fit).
    :param fixed_corners: with ``keep_off``, every immovable footprint, shape (F, V, 2):
        a node with an immovable side slides along its boundary line, from Eq. 1's place
        towards the immovable side or on into the movable box, to the nearest place that
        keeps that room from all of them (a wall beside the gap too), if there is one.
    """
    boundaries, gap = passage_boundaries(corners_i, corners_j, 2.0 * margin)
    rows, segs, gammas = [], [], []
    for k, found in enumerate(boundaries):
        if not 0.0 < gap[k] < 2.0 * margin:
            continue
        gamma = boundary_gamma(float(shift_masses[k, 0]), float(shift_masses[k, 1]))
        for segment in found:
            rows.append(k)
            segs.append(segment)
            gammas.append(gamma)
    if not rows:
        return []
    idx = np.array(rows)
    seg = np.array(segs)                                          # (Z, 2, 2)
    gamma_arr = np.array(gammas)
    positions = seg[:, 1] + gamma_arr[:, None] * (seg[:, 0] - seg[:, 1])
    pushes = np.zeros_like(positions)
    fits = np.ones(len(positions), dtype=bool)
    if keep_off is not None:
        for side in (0, 1):
            need = keep_off[idx, side]
            if not np.any(need > 0.0):
                continue
            origin, towards = seg[:, side], seg[:, 1 - side]
            span = np.maximum(np.linalg.norm(towards - origin, axis=1), 1e-12)
            unit = (towards - origin) / span[:, None]
            along = np.maximum(np.linalg.norm(positions - origin, axis=1), need)
            if fixed_corners is not None and len(fixed_corners):
                along = _roomiest(origin, unit, along, need, span, fixed_corners)
            fix = need > 0.0
            positions[fix] = origin[fix] + along[fix, None] * unit[fix]
            # Past the other side's face, that box must give way by the difference.
            deep = fix & (along > span)
            pushes[deep] = ((along - span)[deep, None] + 1e-6) * unit[deep]
            fits &= ~np.isnan(along)
    d_i = point_polygons_distance(positions, corners_i[idx])
    d_j = point_polygons_distance(positions, corners_j[idx])
    nodes = []
    for z, k in enumerate(rows):
        if not fits[z]:
            continue
        cost = node_cost(float(d_i[z]), float(d_j[z]), float(cost_masses[k, 0]),
                         float(cost_masses[k, 1]), margin)
        extra = (0.0, 0.0) if behind is None else (float(behind[k, 0]), float(behind[k, 1]))
        nodes.append(PassageNode(position=positions[z], pair=pairs[k], boundary=seg[z],
                                 gamma=float(gamma_arr[z]),
                                 distances=(float(d_i[z]), float(d_j[z])), cost=cost,
                                 behind=extra, push=(float(pushes[z, 0]), float(pushes[z, 1]))))
    return nodes


def _roomiest(origin: FloatArray, unit: FloatArray, along: FloatArray, need: FloatArray,
              span: FloatArray, fixed_corners: FloatArray, step: float = 0.01) -> FloatArray:
    """
    Move each node along its boundary line to the nearest place with ``need`` of room.

    Candidates lie ``need`` to ``span + need`` from the immovable side, ``step`` apart;
    the one nearest ``along`` whose distance from every immovable footprint is at least
    ``need`` (less a millimetre) wins. Where there is none, NaN: the node is left out.
    """
    out = along.copy()
    lo_f, hi_f = fixed_corners.min(axis=1), fixed_corners.max(axis=1)

    def room(points: FloatArray, reach: float) -> FloatArray:
        """Least distance of each point to the immovable footprints (up to ``reach``)."""
        near = np.all((points[:, None] >= lo_f[None] - reach)
                      & (points[:, None] <= hi_f[None] + reach), axis=2)     # (N, F)
        pi, fi = np.nonzero(near)
        best = np.full(len(points), np.inf)
        if len(pi):
            np.minimum.at(best, pi, point_polygons_distance(points[pi], fixed_corners[fi]))
        return best

    todo = np.nonzero(need > 0.0)[0]
    if len(todo) == 0:
        return out
    reach = float(need.max())
    here = origin[todo] + along[todo, None] * unit[todo]
    todo = todo[room(here, reach) < need[todo] - 1e-3]    # Eq. 1's place has no room
    if len(todo) == 0:
        return out
    count = int(np.ceil(span[todo].max() / step)) + 1
    t = need[todo, None] + step * np.arange(count)[None]  # (Z, K)
    valid = t <= (span[todo] + need[todo])[:, None] + 1e-12
    points = origin[todo, None] + t[..., None] * unit[todo, None]
    ok = valid & (room(points.reshape(-1, 2), reach).reshape(t.shape)
                  >= need[todo, None] - 1e-3)
    gap = np.where(ok, np.abs(t - along[todo, None]), np.inf)
    best = np.argmin(gap, axis=1)
    rows = np.arange(len(todo))
    out[todo] = np.where(ok.any(axis=1), t[rows, best], np.nan)
    return out


def backing_masses(nodes: list[PassageNode], corners: FloatArray, masses: FloatArray,
                   pushable: NDArray[np.bool_], margin: float, blocked_mass: float
                   ) -> dict[tuple[int, int], tuple[float, float]]:
    """
    Mass in the way of each pushed side of each passage, beyond the paper.

    Eq. 2 weighs a side by its own mass, but to open the gap the robot must move the
    box away from the node, straight across the gap (the boundary's direction), by
    ``r - d`` less whatever room beyond r the other side leaves, and whatever lies in
    that sweep moves with it (one level: what lies behind that is not looked at). Each
    box the sweep reaches adds its mass if it is pushable, else ``blocked_mass`` (the
    threshold: a box pressed against a wall or a heavy box does not give way, and the
    robot pushing it stands at its 150 N limit until the monitor fires).

    :param nodes: the passage nodes as first placed (Eq. 1).
    :param corners: every obstacle's footprint, shape (P, 4, 2).
    :param masses: believed masses, shape (P,).
    :param pushable: which obstacles the planner may push, shape (P,).
    :param margin: the safety margin r [m].
    :param blocked_mass: what an immovable obstacle in the way counts as [kg].
    :return: per pair (i, j), the extra mass behind i and behind j (the largest over the
        pair's entry and exit nodes); pairs with nothing in the way are left out.
    """
    sweeps, owners = [], []
    for node in nodes:
        across = node.boundary[0] - node.boundary[1]          # from j's point to i's
        length = float(np.linalg.norm(across))
        if length < 1e-9:
            continue
        across = across / length
        for side, sign in ((0, 1.0), (1, -1.0)):
            obstacle = node.pair[side]
            # What the robot cannot find on the other side (beyond r there) this side gives.
            slack = max(0.0, node.distances[1 - side] - margin)
            shift = margin - node.distances[side] - slack
            if not pushable[obstacle] or shift <= 0.0:
                continue
            box = corners[obstacle]
            sweeps.append(np.concatenate([box, box + sign * shift * across]))
            owners.append((node.pair, side))
    if not sweeps:
        return {}
    tree = STRtree([Polygon(c) for c in corners])
    sweep_idx, hit_idx = tree.query([MultiPoint(s).convex_hull for s in sweeps],
                                    predicate='intersects')
    # Each (sweep, obstacle) pair comes once; the pair's own two obstacles do not count.
    per_sweep = np.zeros(len(sweeps))
    for s, k in zip(sweep_idx.tolist(), hit_idx.tolist()):
        if k not in owners[s][0]:
            per_sweep[s] += float(masses[k]) if pushable[k] else blocked_mass
    extra: dict[tuple[int, int], list[float]] = {}
    for (pair, side), mass in zip(owners, per_sweep):
        if mass > 0.0:
            row = extra.setdefault(pair, [0.0, 0.0])
            row[side] = max(row[side], float(mass))
    return {pair: (v[0], v[1]) for pair, v in extra.items()}
