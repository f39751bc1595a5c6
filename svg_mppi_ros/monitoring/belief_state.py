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
What is believed about each box: one record and one status per box, one owner.

The planner's replans (replanning.py) decide the marks; everyone else, the controller's
clones and the monitor's estimator, believes what the owner decided, plus the mark
requests it has sent or heard that the owner has not answered yet. The closed-loop
runner holds one :class:`BeliefState` and is its own owner; in the graph the planner
owns it and publishes its records, the controller and the monitor follow
(:meth:`BeliefState.follow`). The masses each one plans or rolls out with come from
the same two views, :meth:`BeliefState.planner_view` and :meth:`BeliefState.clone_view`,
built by the rules of beliefs.py.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import enum
from typing import Iterable, Mapping, Sequence

from svg_mppi_ros.monitoring.beliefs import apply_estimates, ESTIMATED, with_explored
from svg_mppi_ros.monitoring.estimation import MassEstimate
from svg_mppi_ros.world import World

__all__ = ['BeliefState', 'BoxBelief', 'Mark', 'mark_request', 'parse_mark_request', 'Status']


class Status(enum.Enum):
    """What is believed of one box (its mass follows from it: :meth:`BeliefState.planner_view`)."""

    AS_FILE = 'as the world file'                   # the file's mass, the estimates applied
    OFFERED = 'offered by exploring'                # believed immovable, offered just movable
    MARKED = 'marked immovable'                     # by a condition of the monitor, or by hand
    ESTIMATED = 'estimated immovable'               # the estimator's mark: kept by fallbacks
    RELEASED = 'estimated immovable, given back'    # the planner's last fallback; clones keep it


@dataclass(frozen=True, slots=True)
class Mark:
    """A box believed immovable: why, and the order of marks (oldest first)."""

    reason: str
    order: int

    @property
    def by_estimator(self) -> bool:
        """Tell whether the mass estimator made it (a push it has weighed is no jam)."""
        return self.reason.startswith(ESTIMATED)


@dataclass(frozen=True, slots=True)
class BoxBelief:
    """
    One box's record: its mark, exploring's offer, a mark given back, a mark before.

    An offer that led to a mark is not made again, even once a fallback has undone the
    mark.
    """

    name: str
    mark: Mark | None = None
    offered: bool = False
    released: bool = False
    marked_before: bool = False

    @property
    def status(self) -> Status:
        """Return the one status of the box."""
        if self.mark is not None:
            return Status.ESTIMATED if self.mark.by_estimator else Status.MARKED
        if self.released:
            return Status.RELEASED
        return Status.OFFERED if self.offered and not self.marked_before else Status.AS_FILE


def mark_request(name: str, reason: str) -> str:
    """Return the text of a mark request: the box's name, then the reason on a line of its own."""
    return f'{name}\n{reason}' if reason else name


def parse_mark_request(text: str) -> tuple[str, str]:
    """
    Return (name, reason) of a mark request (a bare name: a mark by hand).

    The reason is kept to one printable line of at most 200 characters.
    """
    name, _, reason = text.partition('\n')
    reason = ''.join(c if c.isprintable() else ' ' for c in reason).strip()[:200]
    return name, reason or 'named by hand'


class BeliefState:
    """
    Per box of a world: the world file's mass, the estimator's summary, a mark, an offer.

    :param world: the world as its file believes it (poses do not matter here).
    :param non_movable_mass: the mass a mark gives a box [kg].
    :param threshold: the heaviest box believed movable [kg] (``mass_threshold``).
    :param immovable_probability: the estimator's call of immovable
        (:class:`~svg_mppi_ros.monitoring.estimation.EstimationSettings`).
    """

    def __init__(self, world: World, non_movable_mass: float, threshold: float,
                 immovable_probability: float) -> None:
        self.world = world
        self.non_movable_mass = float(non_movable_mass)
        self.threshold = float(threshold)
        self.immovable_probability = float(immovable_probability)
        self.file_mass = {o.name: o.mass for o in world.obstacles}
        self.boxes = {o.name: BoxBelief(o.name) for o in world.obstacles}
        self.estimates: dict[str, MassEstimate] = {}
        self.version = 0                      # owner: one more on each change
        self.answered: dict[str, int] = {}    # owner: mark requests handled, per box
        self.epoch = ''                       # the owner's start, as it publishes it
        self._sent: dict[str, int] = {}       # follower: mark requests sent, per box
        self._heard: dict[str, int] = {}      # follower: mark requests heard, per box
        self._reasons: dict[str, str] = {}    # follower: the latest request's reason
        self._order = 0

    # -- what is believed ---------------------------------------------------------------

    def status(self, name: str) -> Status:
        """Return the status of box ``name``."""
        return self._record(name).status

    def marks(self) -> list[str]:
        """Return the boxes marked by a condition (or by hand), oldest first."""
        marked = [(b.mark.order, n) for n, b in self._records().items()
                  if b.status is Status.MARKED]
        return [n for _, n in sorted(marked)]

    def declared(self) -> set[str]:
        """Return the boxes the estimator called immovable (marked, or given back since)."""
        return {n for n, b in self._records().items()
                if b.status in (Status.ESTIMATED, Status.RELEASED)}

    def offered(self) -> set[str]:
        """Return the boxes exploring has offered; a mark may have ended the offer since."""
        return {n for n, b in self._records().items() if b.offered}

    def offer_ended(self) -> set[str]:
        """Return the boxes whose offer a mark ended: never offered again."""
        return {n for n, b in self._records().items() if b.offered and b.marked_before}

    def marked_world(self) -> World:
        """Return the world file's beliefs with every marked box at the non-movable mass."""
        world = self.world
        for name, b in self._records().items():
            if b.mark is not None and world.obstacle(name).mass != self.non_movable_mass:
                world = world.with_obstacle_mass(name, self.non_movable_mass)
        return world

    def planner_view(self, marked: World | None = None) -> World:
        """
        Return what the planner believes: ``marked`` with the estimates and the offers.

        ``marked`` (default :meth:`marked_world`) is a belief of marks, with any poses;
        a replan tries several (replanning.py). The rules are those of beliefs.py: the
        estimates move a box the file believes movable up to just under the threshold,
        and one it believes immovable down once it is probably light; a marked box and
        one the estimator called immovable keep their mass; an offered box weighs just
        under the threshold unless the estimates make it lighter.
        """
        marked = self.marked_world() if marked is None else marked
        declared, offered = self.declared(), self.offered() - self.offer_ended()
        world = marked
        if self.estimates:
            world = apply_estimates(marked, self.file_mass, self.estimates, declared,
                                    self.threshold, self.immovable_probability)
        if offered:
            world = with_explored(world, marked, self.file_mass, offered, declared,
                                  self.threshold)
        return world

    def clone_view(self, marked: World | None = None) -> World:
        """
        Return what the controller's clones believe: the planner's view, no box given back.

        A box the estimator called immovable stays immovable when a fallback gave it
        back to the planner. The planner may need a way past such a box that its margins
        do not see; MPPI should go past it, not push it.
        """
        world = self.planner_view(marked)
        for name in sorted(self.declared()):
            if world.obstacle(name).mass != self.non_movable_mass:
                world = world.with_obstacle_mass(name, self.non_movable_mass)
        return world

    def movable_masses(self, marked: World | None = None) -> dict[str, float]:
        """Return the planner's mass of every box it believes movable [kg]."""
        return {o.name: float(o.mass) for o in self.planner_view(marked).obstacles
                if o.is_movable(self.threshold)}

    # -- changes, by the owner ------------------------------------------------------------

    def set_estimates(self, estimates: Mapping[str, MassEstimate]) -> None:
        """Take the estimator's summaries (boxes of other worlds are left out)."""
        self.estimates = {n: e for n, e in estimates.items() if n in self.boxes}

    def mark(self, name: str, reason: str) -> None:
        """Mark ``name`` immovable (kept in the order of the first mark)."""
        b = self.boxes[name]
        order = b.mark.order if b.mark is not None else self._next_order()
        if b.mark is not None and b.mark.by_estimator:
            reason = b.mark.reason             # the estimator's mark stays the estimator's
        elif b.released:                       # called immovable once: it stays declared
            reason = f'{ESTIMATED} before, given back; then {reason}'
        self.boxes[name] = replace(b, mark=Mark(reason, order), released=False,
                                   marked_before=True)
        self.version += 1

    def answer(self, name: str) -> None:
        """Count one mark request of ``name`` as handled (followers stop holding it)."""
        self.answered[name] = self.answered.get(name, 0) + 1
        self.version += 1

    def offer(self, names: Iterable[str]) -> None:
        """Take ``names`` as the boxes exploring offers."""
        names = set(names)
        for n, b in self.boxes.items():
            if b.offered != (n in names):
                self.boxes[n] = replace(b, offered=n in names)
        self.version += 1

    def adopt(self, marked: World, marks: Sequence[str]) -> None:
        """
        Take a replan's outcome: ``marked`` the belief it kept, ``marks`` its marks.

        A condition's mark not in ``marks`` is undone; an estimator's mark whose box
        ``marked`` holds at the world file's mass is given back (released).
        """
        keep = set(marks)
        for n, b in self.boxes.items():
            if b.mark is None:
                continue
            if b.mark.by_estimator:
                if marked.obstacle(n).mass == self.file_mass[n]:
                    self.boxes[n] = replace(b, mark=None, released=True)
            elif n not in keep:
                self.boxes[n] = replace(b, mark=None)
        self.version += 1

    def _next_order(self) -> int:
        self._order += 1
        return self._order

    # -- the graph: the owner's records, and following them ------------------------------

    def records(self) -> list[dict[str, str]]:
        """Return one record per box, as the owner publishes them (strings only)."""
        out = []
        for n, b in self.boxes.items():
            out.append({'box': n, 'status': b.status.name,
                        'reason': b.mark.reason if b.mark is not None else '',
                        'order': str(b.mark.order if b.mark is not None else 0),
                        'offered': str(b.offered).lower(),
                        'released': str(b.released).lower(),
                        'marked_before': str(b.marked_before).lower(),
                        'answered': str(self.answered.get(n, 0))})
        return out

    def follow(self, records: Sequence[Mapping[str, str]], epoch: str, version: int) -> bool:
        """
        Take the owner's records; return whether they were taken.

        Records older than the ones held (a lower ``version`` of the same ``epoch``, the
        owner's start) are ignored; a record of a box of another world is skipped.

        :raises ValueError: a record whose status, order or count is not what the owner
            writes (nothing is taken then).
        """
        if epoch == self.epoch and version < self.version:
            return False
        taken = {}
        for r in records:
            name = r.get('box', '')
            if name not in self.boxes:
                continue
            status = r.get('status', '')
            if status not in Status.__members__:
                raise ValueError(f'{name}: status {status[:40]!r} is none of '
                                 f'{", ".join(Status.__members__)}')
            try:
                order, answered = int(r.get('order', '0')), int(r.get('answered', '0'))
            except ValueError:
                raise ValueError(f'{name}: order or answered is not an integer') from None
            mark = None
            if status in (Status.MARKED.name, Status.ESTIMATED.name):
                mark = Mark(r.get('reason', ''), order)
            taken[name] = (BoxBelief(name, mark, r.get('offered') == 'true',
                                     r.get('released') == 'true',
                                     r.get('marked_before') == 'true'), max(answered, 0))
        for name, (box, answered) in taken.items():
            self.boxes[name] = box
            self.answered[name] = answered
        self.epoch, self.version = epoch, version
        return True

    def request(self, name: str, reason: str, own: bool) -> None:
        """
        Note a follower's mark request: it is believed until the owner has answered it.

        ``own``: this node sent it (it also hears it back on the topic). A box's requests
        are the more of those sent and those heard.
        """
        counts = self._sent if own else self._heard
        counts[name] = counts.get(name, 0) + 1
        self._reasons[name] = reason

    def pending(self) -> list[str]:
        """Return the boxes of requests the owner has not answered yet (a follower)."""
        return sorted(n for n in {*self._sent, *self._heard}
                      if max(self._sent.get(n, 0), self._heard.get(n, 0))
                      > self.answered.get(n, 0))

    def _record(self, name: str) -> BoxBelief:
        return self._records()[name]

    def _records(self) -> dict[str, BoxBelief]:
        """Return the records, with a follower's unanswered requests believed as marks."""
        pending = self.pending()
        if not pending:
            return self.boxes
        boxes = dict(self.boxes)
        for n in pending:
            b = boxes[n]
            if b.mark is None:
                boxes[n] = replace(b, mark=Mark(self._reasons.get(n, ''), 10 ** 9),
                                   released=False, marked_before=True)
        return boxes
