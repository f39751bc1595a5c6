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
Beyond the paper: every movable box's mass, learnt online from the pushes it gets.

The paper changes a belief once, one way: after tau_replan of failed pushing the monitor
marks the box immovable (Sec. III-C), and names online movability estimation as future
work (Sec. V). Here each movable box holds a discrete posterior over its mass on a log
grid (:class:`MassBelief`). Every control cycle in which a box is touched or moves, the
estimator replays the last cycle in pybullet clones, one per candidate mass, from the
observed poses and velocities with the command the robot executed, and weighs each
candidate by how well its prediction matches what the Vicon saw next
(:class:`MassEstimator`). Friction is the world file's and is not estimated: only the
product mu m matters to a box pushed along the floor, so a wrong friction shows up as a
wrong mass.

Only pushes the robot could tell apart inform the posterior: below the mass at which the
robot's 150 N motor saturates, every candidate predicts the same motion, so the
posterior keeps the prior's shape there; a box that does not move under a saturated
push rules out every mass the robot could have moved.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass, replace
import math
import time
from typing import Collection, Mapping, Sequence

import numpy as np
from shapely.geometry import Polygon

from svg_mppi_ros.geometry import box_corners, FloatArray, obstacle_corners
from svg_mppi_ros.physics.planar import BodySpec, CloneWorld, RobotModel
from svg_mppi_ros.planning.passage import segment_box_distance
from svg_mppi_ros.planning.waypoints import path_length
from svg_mppi_ros.world import BoxObstacle, MASS_THRESHOLD, World

__all__ = ['apply_estimates', 'EstimationSettings', 'explorable', 'MassBelief', 'MassEstimate',
           'MassEstimator', 'remaining_path', 'route_cost_change', 'route_push_cost',
           'with_explored']


@dataclass(frozen=True, slots=True)
class EstimationSettings:
    """
    The mass estimator's numbers.

    :param mass_min: lightest candidate mass [kg]; ``mass_max`` the heaviest.
    :param points: candidates on the log grid between them (the prior's centre is added
        when it is not on the grid, so the estimate before any push is the world file's).
    :param prior_sigma: standard deviation of log mass about the world file's mass (0.5:
        the believed mass is right to a factor 1.65, one sigma).
    :param prior_outlier: weight of a log-uniform component over the whole grid: the
        chance that the world file is wrong about this box altogether (a box believed
        10 kg that is full of books). Without it a box that will not move is believed
        just heavier than the robot can push, whatever it weighs.
    :param position_noise: standard deviation of one cycle's predicted position against
        the observed one [m]: the Vicon's noise plus how far the replay is from the world.
        The replay is the simulator's own model (at the true mass it predicts to 1e-15 m),
        so in simulation only the noise is left: with 1 mm and 4 mrad on every pose the
        residual at the true mass is 3.5 mm RMS per axis and 6.0 mrad in yaw, heavy-tailed
        at contacts (a corner rotated into a face). At 3 mm and 7 mrad a 25 kg box was
        called immovable after 0.2 s of pushing; at 5 mm and 0.02 rad none was, and every
        true mass ended in its interval (docs/experiments/estimation.md). A real base is
        farther from its clone: raise both if the masses of boxes that move end up
        outside their intervals.
    :param yaw_noise: the same for yaw [rad].
    :param contact_distance: a box within this distance of the robot's footprint at the
        start of a cycle is replayed [m]; so is one that moved by ``motion_threshold``.
    :param motion_threshold: displacement over one cycle that counts as moving [m].
    :param neighbour_distance: obstacles within this distance of the box or the robot
        are in the replay too (a box pushed into a wall, or into another box) [m].
    :param immovable_probability: a box whose probability of weighing at least
        ``mass_threshold`` passes this is reported immovable, if it is stalled too.
    :param stall_time: a box is stalled when, over the cycles replayed in the last
        ``stall_time`` seconds, it behaved more like the heaviest candidate than like the
        heaviest candidate below ``mass_threshold`` by ``stall_evidence`` (the log
        likelihood ratio of the two, summed over those cycles). Only a stalled box is
        called immovable: a box the robot moves is movable, whatever the posterior says
        it weighs. The random rooms hold boxes of 30-35 kg, over the planner's 30 kg
        threshold and light enough for the Dingo's 150 N to push, and calling them
        immovable closed the ways the robot was pushing open (rooms random_1 and
        random_21 with wrong beliefs, docs/experiments/estimation.md). A robot resting
        against a box without pushing it tells the two apart no more than it does
        against a wall, so the ratio stays near 0 [s].
    :param stall_evidence: see ``stall_time`` (3.0: 20 to 1).
    :param mass_threshold: the planner's movability threshold [kg].
    :param interval: probability mass of the reported interval (0.9: 5 % to 95 %).
    :param max_dt: a gap between observations longer than this is not replayed [s].
    """

    mass_min: float = 1.0
    mass_max: float = 1000.0
    points: int = 24
    prior_sigma: float = 0.5
    prior_outlier: float = 0.1
    position_noise: float = 0.005
    yaw_noise: float = 0.02
    contact_distance: float = 0.05
    motion_threshold: float = 0.005
    neighbour_distance: float = 0.6
    immovable_probability: float = 0.95
    stall_time: float = 2.0
    stall_evidence: float = 3.0
    mass_threshold: float = MASS_THRESHOLD
    interval: float = 0.9
    max_dt: float = 0.25

    def __post_init__(self) -> None:
        for name in ('mass_min', 'mass_max', 'prior_sigma', 'position_noise', 'yaw_noise',
                     'contact_distance', 'motion_threshold', 'neighbour_distance',
                     'stall_time', 'stall_evidence', 'mass_threshold', 'max_dt'):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f'EstimationSettings.{name} must be a positive number, '
                                 f'got {value!r}')
        if self.mass_max <= self.mass_min:
            raise ValueError(f'EstimationSettings.mass_max ({self.mass_max}) must exceed '
                             f'mass_min ({self.mass_min})')
        if self.points < 2:
            raise ValueError(f'EstimationSettings.points must be at least 2, got {self.points}')
        if not (0.0 <= self.prior_outlier <= 1.0):
            raise ValueError('EstimationSettings.prior_outlier must be a probability in '
                             f'[0, 1], got {self.prior_outlier!r}')
        for name in ('immovable_probability', 'interval'):
            value = getattr(self, name)
            if not (0.0 < value < 1.0):
                raise ValueError(f'EstimationSettings.{name} must be a probability in '
                                 f'(0, 1), got {value!r}')


@dataclass(frozen=True, slots=True)
class MassEstimate:
    """
    What a belief says, as the nodes pass it on (``svg_mppi/mass_beliefs``).

    :param mass: the MAP mass [kg]; ``low`` and ``high`` the 90 % interval.
    :param p_immovable: probability of weighing at least the threshold.
    :param pushed_s: time the robot has been in contact with it [s].
    :param updates: cycles replayed (0: the world file's belief, untouched).
    """

    name: str
    mass: float
    low: float
    high: float
    p_immovable: float
    pushed_s: float = 0.0
    updates: int = 0


class MassBelief:
    """
    A posterior over one box's mass on a log grid, each candidate the centre of a cell.

    Cells split log mass halfway between candidates; within a cell the density is
    uniform in log mass, which is how quantiles, intervals and the probability of
    exceeding a threshold are read. The prior is a log-normal about the world file's
    mass mixed with a log-uniform (``prior_outlier``) over the grid.
    """

    def __init__(self, name: str, prior_mass: float,
                 settings: EstimationSettings = EstimationSettings()) -> None:
        if not (math.isfinite(prior_mass) and prior_mass > 0):
            raise ValueError(f'{name}: the prior mass must be a positive number, '
                             f'got {prior_mass!r}')
        s = settings
        self.name = name
        self.prior_mass = float(prior_mass)
        self.settings = s
        lo, hi = min(s.mass_min, prior_mass), max(s.mass_max, prior_mass)
        logs = np.log(np.geomspace(lo, hi, s.points))
        centre = math.log(prior_mass)
        if np.min(np.abs(logs - centre)) > 1e-9:
            logs = np.sort(np.append(logs, centre))
        self.log_masses = logs
        self.edges = np.concatenate([[logs[0]], 0.5 * (logs[1:] + logs[:-1]), [logs[-1]]])
        self.widths = np.diff(self.edges)
        span = self.edges[-1] - self.edges[0]
        normal = np.exp(-0.5 * ((logs - centre) / s.prior_sigma) ** 2) / (
            s.prior_sigma * math.sqrt(2 * math.pi))
        density = (1.0 - s.prior_outlier) * normal + s.prior_outlier / span
        weights = density * self.widths
        self.log_weights = np.log(weights / weights.sum())
        self.updates = 0            # cycles replayed
        self.contact_s = 0.0        # time in contact with the robot [s]
        self.first_contact: float | None = None
        # (t, log likelihood ratio heaviest : threshold) of the cycles replayed lately,
        # against the heaviest candidate below the threshold (-1: none, no stall test)
        self._stall: deque[tuple[float, float]] = deque()
        below = int(np.searchsorted(logs, math.log(s.mass_threshold))) - 1
        self.threshold_index = below if below < len(logs) - 1 else -1

    @property
    def masses(self) -> FloatArray:
        """Return the candidate masses [kg], increasing."""
        return np.exp(self.log_masses)

    @property
    def probabilities(self) -> FloatArray:
        """Return the posterior probability of each candidate."""
        return np.exp(self.log_weights)

    def update(self, log_likelihood: FloatArray) -> None:
        """Multiply in one observation's likelihood (given as logs, one per candidate)."""
        ll = np.asarray(log_likelihood, float)
        if ll.shape != self.log_weights.shape or not np.all(np.isfinite(ll)):
            raise ValueError(f'{self.name}: a log-likelihood needs {len(self.log_weights)} '
                             f'finite values, got shape {ll.shape}')
        w = self.log_weights + ll
        self.log_weights = w - _logsumexp(w)
        self.updates += 1

    def weigh_stall(self, t: float, ratio: float) -> None:
        """
        Add one replayed cycle's evidence that the box stands up to the robot.

        :param t: time of the cycle [s].
        :param ratio: its log likelihood of the heaviest candidate minus that of the
            heaviest candidate below the threshold.
        """
        stall = self._stall
        stall.append((t, ratio))
        while stall and stall[0][0] <= t - self.settings.stall_time:
            stall.popleft()

    def stall_evidence(self) -> float:
        """Return the log likelihood ratio heaviest : threshold over the stall window."""
        return float(sum(r for _, r in self._stall))

    def stalled(self) -> bool:
        """Tell whether the last ``stall_time`` of replays favour immovable enough."""
        return self.stall_evidence() >= self.settings.stall_evidence

    def most_probable(self) -> float:
        """Return the MAP mass [kg] (the highest density in log mass)."""
        return float(np.exp(self.log_masses[np.argmax(self.log_weights - np.log(self.widths))]))

    def mean(self) -> float:
        """Return the posterior mean of the mass [kg]."""
        return float(np.sum(self.probabilities * self.masses))

    def quantile(self, q: float) -> float:
        """Return the mass below which the posterior holds ``q`` [kg]."""
        p = self.probabilities
        cdf = np.concatenate([[0.0], np.cumsum(p)])
        q = min(max(q, 0.0), 1.0) * cdf[-1]
        k = int(np.clip(np.searchsorted(cdf, q, side='right') - 1, 0, len(p) - 1))
        frac = 0.0 if p[k] <= 0.0 else (q - cdf[k]) / p[k]
        return float(np.exp(self.edges[k] + min(max(frac, 0.0), 1.0) * self.widths[k]))

    def median(self) -> float:
        """Return the posterior median [kg]."""
        return self.quantile(0.5)

    def interval(self, level: float | None = None) -> tuple[float, float]:
        """Return the central interval holding ``level`` (default the settings') [kg]."""
        level = self.settings.interval if level is None else level
        return self.quantile(0.5 - level / 2), self.quantile(0.5 + level / 2)

    def p_above(self, mass: float) -> float:
        """Return the probability that the box weighs at least ``mass`` kg."""
        cut = math.log(mass)
        inside = np.clip((self.edges[1:] - cut) / self.widths, 0.0, 1.0)
        return float(np.sum(self.probabilities * inside))

    def summary(self) -> MassEstimate:
        """Return the MAP, interval and probability of immovability as one record."""
        low, high = self.interval()
        return MassEstimate(self.name, self.most_probable(), low, high,
                            self.p_above(self.settings.mass_threshold), self.contact_s,
                            self.updates)

    def describe(self) -> str:
        """Say it in one line: ``box_3: 400 kg likely (p = 0.97 ...) after 2.4 s of pushing``."""
        p = self.p_above(self.settings.mass_threshold)
        lo, hi = self.interval()
        return (f'{self.name}: {self.median():.0f} kg likely (p = {p:.2f} of at least '
                f'{self.settings.mass_threshold:g} kg; 90 % in {lo:.0f}-{hi:.0f} kg) after '
                f'{self.contact_s:.1f} s of pushing')


def _logsumexp(x: FloatArray) -> float:
    top = float(np.max(x))
    return top + math.log(float(np.sum(np.exp(x - top))))


def _wrap(angle: FloatArray) -> FloatArray:
    return (np.asarray(angle) + math.pi) % (2 * math.pi) - math.pi


def _spec(o: BoxObstacle, mass: float) -> BodySpec:
    return BodySpec(o.name, (o.size[0] / 2, o.size[1] / 2, o.size[2] / 2), mass, o.friction,
                    o.static or o.mass is None)


class MassEstimator:
    """
    One :class:`MassBelief` per movable box of ``world``, fed by observed cycles.

    Call :meth:`observe` once per control cycle with the time, the robot's pose, every
    obstacle's pose (the world's order) and the command executed since the last call.
    Velocities come from pose differences, as the Vicon gives them. Each box that touched
    the robot, or moved, over the last cycle is replayed: its clones start from the poses
    and velocities of the cycle's start, step once with the executed command, and each
    candidate mass is weighed by the Gaussian likelihood of the observed end poses of
    robot and box (``position_noise``, ``yaw_noise``). Other obstacles near the box or
    the robot are in the replay, movable ones at their current estimate.

    :param world: the boxes' sizes, frictions and believed masses (the priors' centres).
    """

    def __init__(self, world: World, settings: EstimationSettings = EstimationSettings(),
                 robot: RobotModel | None = None) -> None:
        self.world = world
        self.settings = settings
        self.robot = robot or RobotModel(mass=world.robot.mass, size=world.robot.size)
        self.obstacles = world.obstacles
        self.beliefs = {o.name: MassBelief(o.name, o.mass, settings) for o in world.obstacles
                        if not o.static and o.mass is not None}
        self._count = max((len(b.log_masses) for b in self.beliefs.values()), default=1)
        self._clones: CloneWorld | None = None
        self._kept: dict[str, BodySpec] = {}     # every body the clones hold
        self._staged: set[str] = set()           # the ones in the scene now
        self._history: deque[tuple[float, FloatArray, FloatArray]] = deque(maxlen=2)
        self.seconds = 0.0              # wall time of the replays [s]
        self.replays = 0                # boxes replayed, over all cycles
        self.cycles = 0                 # cycles with at least one replay

    def estimate(self, name: str) -> float:
        """Return the mass the clones use for ``name``: the posterior MAP [kg]."""
        return self.beliefs[name].most_probable()

    def estimates(self) -> dict[str, float]:
        """Return the MAP mass of every box with a belief [kg]."""
        return {n: b.most_probable() for n, b in self.beliefs.items()}

    def summaries(self) -> dict[str, MassEstimate]:
        """Return every replayed box's :class:`MassEstimate` (untouched ones are left out)."""
        return {n: b.summary() for n, b in self.beliefs.items() if b.updates}

    def immovable(self) -> list[str]:
        """
        Return the boxes probably at or above the threshold that the robot cannot move.

        Probably: ``immovable_probability``; cannot move: :meth:`MassBelief.stalled`.
        """
        s = self.settings
        return [n for n, b in self.beliefs.items()
                if b.updates and b.p_above(s.mass_threshold) >= s.immovable_probability
                and b.stalled()]

    def reset_history(self) -> None:
        """Forget the last observations (after a gap, or a jump in the poses)."""
        self._history.clear()

    def observe(self, t: float, robot_pose: FloatArray, poses: FloatArray,
                command: FloatArray) -> list[str]:
        """
        Feed one cycle; return the boxes whose belief it changed.

        :param t: time of the observation [s].
        :param robot_pose: robot (x, y, yaw) at ``t``.
        :param poses: every obstacle's (x, y, yaw) at ``t``, shape (M, 3), world order.
        :param command: body-frame (vx, vy, wz) executed from the last observation to ``t``.
        """
        robot_pose = np.asarray(robot_pose, float).reshape(3)
        poses = np.asarray(poses, float).reshape(len(self.obstacles), 3)
        command = np.asarray(command, float).reshape(3)
        history = self._history
        if not (np.all(np.isfinite(robot_pose)) and np.all(np.isfinite(poses))):
            history.clear()
            return []
        updated: list[str] = []
        if len(history) == 2 and np.all(np.isfinite(command)):
            (t0, r0, p0), (t1, r1, p1) = history
            dt, dt_before = t - t1, t1 - t0
            if 0.0 < dt <= self.settings.max_dt and 0.0 < dt_before <= self.settings.max_dt:
                updated = self._replay(dt, (r1 - r0, p1 - p0, dt_before),
                                       (r1, p1), (robot_pose, poses), command, t1)
        history.append((float(t), robot_pose.copy(), poses.copy()))
        return updated

    # -- the replay -----------------------------------------------------------------------

    def _candidates(self, robot: FloatArray, poses: FloatArray, after: FloatArray,
                    velocities: FloatArray, dt: float
                    ) -> tuple[list[int], Polygon, list[Polygon]]:
        s = self.settings
        size = self.world.robot.size
        footprint = Polygon(box_corners(robot[0], robot[1], robot[2], size[0], size[1]))
        shapes = [Polygon(obstacle_corners(replace(o, pose=type(o.pose)(*poses[j]))))
                  for j, o in enumerate(self.obstacles)]
        moved = np.linalg.norm(after[:, :2] - poses[:, :2], axis=1)
        moving = np.linalg.norm(velocities[:, :2], axis=1) * dt
        out = []
        for j, o in enumerate(self.obstacles):
            if o.name not in self.beliefs:
                continue
            if (moved[j] > s.motion_threshold or moving[j] > s.motion_threshold
                    or footprint.distance(shapes[j]) <= s.contact_distance):
                out.append(j)
        return out, footprint, shapes

    def _replay(self, dt: float, deltas: tuple[FloatArray, FloatArray, float],
                start: tuple[FloatArray, FloatArray], end: tuple[FloatArray, FloatArray],
                command: FloatArray, t_start: float) -> list[str]:
        s = self.settings
        robot0, poses0 = start
        robot1, poses1 = end
        d_robot, d_poses, dt_before = deltas
        robot_velocity = np.array([d_robot[0], d_robot[1], _wrap(d_robot[2])]) / dt_before
        velocities = np.column_stack([d_poses[:, :2], _wrap(d_poses[:, 2])]) / dt_before
        candidates, footprint, shapes = self._candidates(robot0, poses0, poses1, velocities, dt)
        if not candidates:
            return []
        t_wall = time.perf_counter()
        clones = self._world()
        clones.set_dt(dt)
        n = self._count
        robots = list(range(n))
        updated = []
        for j in candidates:
            box = self.obstacles[j]
            belief = self.beliefs[box.name]
            near = [k for k in range(len(self.obstacles)) if k != j and (
                shapes[k].distance(shapes[j]) <= s.neighbour_distance
                or shapes[k].distance(footprint) <= s.neighbour_distance)]
            rows = [j] + near
            self._stage(clones, box, near)
            masses = belief.masses
            clones.set_clone_masses(box.name, np.concatenate(
                [masses, np.full(n - len(masses), masses[-1])]))
            fixed = {}
            for r in rows:
                o = self.obstacles[r]
                if clones.specs[o.name].fixed:
                    fixed[o.name] = tuple(poses0[r])
                else:
                    clones.reset_moving(o.name, poses0[r], velocities[r])
            clones.reset_bodies(fixed)
            clones.reset_robots(robots, np.repeat(robot0[None], n, axis=0),
                                np.repeat(robot_velocity[None], n, axis=0))
            predicted, _, _, _ = clones.step(np.repeat(command[None], n, axis=0))
            m = len(masses)
            box_predicted = clones.poses_of(box.name)[:m]
            err_pos = (np.sum((predicted[:m, :2] - robot1[:2]) ** 2, axis=1)
                       + np.sum((box_predicted[:, :2] - poses1[j, :2]) ** 2, axis=1))
            err_yaw = (_wrap(predicted[:m, 2] - robot1[2]) ** 2
                       + _wrap(box_predicted[:, 2] - poses1[j, 2]) ** 2)
            ll = -0.5 * (err_pos / s.position_noise ** 2 + err_yaw / s.yaw_noise ** 2)
            belief.update(ll)
            if belief.threshold_index >= 0:
                belief.weigh_stall(t_start, float(ll[-1] - ll[belief.threshold_index]))
            if footprint.distance(shapes[j]) <= s.contact_distance:
                belief.contact_s += dt
                if belief.first_contact is None:
                    belief.first_contact = t_start
            updated.append(box.name)
            self.replays += 1
        self.cycles += 1
        self.seconds += time.perf_counter() - t_wall
        return updated

    def _stage(self, clones: CloneWorld, box: BoxObstacle, near: list[int]) -> None:
        """
        Make the clones hold ``box`` and its ``near`` neighbours, and park the rest.

        Bodies are added once and kept (adding one to every clone costs milliseconds):
        a movable body not needed now waits in its parking slot, a static one where it
        is (it costs no solver rows), so the set of bodies only grows.
        """
        wanted = {box.name: _spec(box, float(self.beliefs[box.name].masses[0]))}
        for k in near:
            o = self.obstacles[k]
            wanted[o.name] = _spec(o, self._neighbour_mass(o))
        specs = dict(self._kept)
        specs.update(wanted)
        clones.sync_bodies(list(specs.values()))
        self._kept = specs
        # In the order the bodies were added, not a set's: a set of names iterates in an
        # order that changes with every process (string hashing), and so would the
        # clones' physics, by the last bit, and a run with it.
        for name in [n for n in specs if n in self._staged and n not in wanted]:
            if not clones.specs[name].fixed:
                clones.park(name)
        self._staged = set(wanted)

    def _neighbour_mass(self, o: BoxObstacle) -> float:
        belief = self.beliefs.get(o.name)
        return belief.most_probable() if belief is not None else (o.mass or 1.0)

    def _world(self) -> CloneWorld:
        if self._clones is None:
            self._clones = CloneWorld(self._count, self.robot, 0.08)
        return self._clones

    def close(self) -> None:
        """Release the replay's physics client."""
        if self._clones is not None:
            self._clones.close()
            self._clones = None


def remaining_path(path: FloatArray, xy: Sequence[float]) -> FloatArray:
    """Return the path from the point on it nearest ``xy`` to its end, shape (n, 2)."""
    path = np.asarray(path, float).reshape(-1, 2)
    if len(path) < 2:
        return path
    a, b = path[:-1], path[1:]
    ab = b - a
    xy = np.asarray(xy, float)[:2]
    t = np.clip(np.sum((xy - a) * ab, axis=1) / np.maximum(np.sum(ab * ab, axis=1), 1e-12),
                0.0, 1.0)
    foot = a + t[:, None] * ab
    k = int(np.argmin(np.linalg.norm(foot - xy, axis=1)))
    return np.vstack([foot[k], path[k + 1:]])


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


def apply_estimates(belief: World, original: Mapping[str, float | None],
                    estimates: Mapping[str, MassEstimate], declared: Collection[str],
                    threshold: float, immovable_probability: float) -> World:
    """
    Return ``belief`` with the estimated masses of the boxes the estimator has replayed.

    A box marked (its belief differs from ``original``, the world file's), or called
    immovable by the estimator once (``declared``), keeps the belief's mass. A box the
    world file believed movable stays just under ``threshold`` until the estimator calls
    it immovable: that call, made when its probability of weighing at least
    ``threshold`` passes ``immovable_probability``, is what makes it immovable, with a
    reason in the log. A box believed immovable takes its estimate only once it is
    probably light.
    """
    obstacles = []
    for o in belief.obstacles:
        e = estimates.get(o.name)
        if (e is None or not e.updates or o.name in declared or o.mass is None
                or o.mass != original.get(o.name)):
            obstacles.append(o)
            continue
        if o.mass < threshold:
            obstacles.append(replace(o, mass=min(e.mass, 0.99 * threshold)))
        elif e.p_immovable <= 1.0 - immovable_probability:
            obstacles.append(replace(o, mass=e.mass))
        else:
            obstacles.append(o)
    return replace(belief, obstacles=tuple(obstacles))


def explorable(belief: World, original: Mapping[str, float | None],
               p_light: Mapping[str, float], skip: Collection[str], threshold: float,
               probability: float) -> dict[str, tuple[float, float]]:
    """
    Return the boxes exploring offers the planner: believed mass [kg] and p(light), by name.

    Beyond the paper (``explore_probability``), for when no path is found: a box the
    world file believes immovable (its belief is still the world file's: no mark has
    touched it), not in ``skip`` (offered already, or called immovable), whose
    probability ``p_light`` of weighing less than ``threshold`` (the estimator's
    posterior, or its prior for a box never pushed) is at least ``probability``.
    """
    offer = {}
    for o in belief.obstacles:
        if (o.static or o.mass is None or o.name in skip or o.mass < threshold
                or o.mass != original.get(o.name) or o.name not in p_light):
            continue
        light = float(p_light[o.name])
        if light >= probability:
            offer[o.name] = (float(o.mass), light)
    return offer


def with_explored(world: World, belief: World, original: Mapping[str, float | None],
                  explored: Collection[str], declared: Collection[str],
                  threshold: float) -> World:
    """
    Return ``world`` with the boxes exploring offered (:func:`explorable`) just movable.

    ``world`` is ``belief`` with the estimates applied (:func:`apply_estimates`). An
    offered box weighs just under ``threshold`` (0.99 of it) unless it has been called
    immovable since (``declared``), marked (its ``belief`` is no longer the world
    file's), or the estimates already make it lighter.
    """
    for name in sorted(explored):
        o = world.obstacle(name)
        if name not in declared and o.mass is not None and o.mass >= threshold \
                and belief.obstacle(name).mass == original.get(name):
            world = world.with_obstacle_mass(name, 0.99 * threshold)
    return world


def route_cost_change(path: FloatArray, obstacles: Sequence[BoxObstacle], margin: float,
                      before: Mapping[str, float], after: Mapping[str, float],
                      hysteresis: float, scale: float = 1.0) -> float | None:
    """
    Return how much new masses change a route's cost, if by more than ``hysteresis``.

    The cost is the route's length plus :func:`route_push_cost` with the ``before``
    masses; the change is :func:`route_push_cost` of the mass differences (only the
    boxes whose mass changed are measured: the others cancel). ``None`` when the change
    is at most ``hysteresis`` times the cost (no reason to plan again).

    :param before: mass per movable box name the route was planned with [kg].
    :param after: the same now (a box missing from one side weighs 0 there).
    """
    moved = {n: after.get(n, 0.0) - before.get(n, 0.0) for n in sorted({*before, *after})
             if after.get(n, 0.0) != before.get(n, 0.0)}
    if not moved:
        return None
    change = route_push_cost(path, obstacles, margin, moved, scale)
    length = path_length(np.asarray(path, float).reshape(-1, 2))
    if abs(change) <= hysteresis * length:
        return None                 # the cheap test first: the cost is at least the length
    cost = length + route_push_cost(path, obstacles, margin, before, scale)
    return change if abs(change) > hysteresis * cost else None
