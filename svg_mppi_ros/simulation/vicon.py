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
Motion capture as the controller sees it: late, noisy, and now and then not at all.

The simulated world's poses are exact and current; a Vicon's are neither. This model
turns the world's history into what a node would hold at a time: the frame of
``latency`` ago, with Gaussian noise on position and yaw, frames lost at random, and a
box hidden while the robot touches it (a pushing robot hides the markers), for at most
``occlusion_s``. A body whose frame is lost keeps its last pose seen, as the nodes'
pose book holds it. Seeded: the same room and seed give the same frames.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
import math

import numpy as np

from svg_mppi_ros.geometry import FloatArray
from svg_mppi_ros.settings import check_ranges, setting

__all__ = ['ViconModel', 'ViconSettings']


@dataclass(frozen=True, slots=True)
class ViconSettings:
    """A motion-capture system's numbers (the default: exact and instant)."""

    latency: float = setting(0.0, 'From the exposure to the pose in a node.', unit='s',
                             low=0.0, high=1.0)
    position_noise: float = setting(0.0, 'Standard deviation of each position axis.',
                                    unit='m', low=0.0, high=0.1)
    yaw_noise: float = setting(0.0, 'Standard deviation of yaw.', unit='rad', low=0.0,
                               high=0.5)
    frame_loss: float = setting(0.0, "Chance that a body's frame is lost (its last pose "
                                'stands in).', low=0.0, high=0.99)
    occlusion_s: float = setting(0.0, 'A box the robot touches is hidden for up to this '
                                 'long, each time it is touched; 0: never.', unit='s',
                                 low=0.0, high=10.0)

    def __post_init__(self) -> None:
        check_ranges(self)

    @property
    def exact(self) -> bool:
        """Tell whether the poses seen are the world's own."""
        return (self.latency == 0.0 and self.position_noise == 0.0 and self.yaw_noise == 0.0
                and self.frame_loss == 0.0 and self.occlusion_s == 0.0)


class ViconModel:
    """
    The poses a node holds, from the world's: feed each step, read what is seen.

    :param bodies: how many bodies besides the robot (the obstacles, world order).
    :param seed: the seed of the noise, the lost frames and the occlusions.
    """

    def __init__(self, settings: ViconSettings, bodies: int, seed: int = 0) -> None:
        self.settings = settings
        self.rng = np.random.default_rng(seed)
        self._history: deque[tuple[float, FloatArray]] = deque()
        self._seen: FloatArray | None = None              # (1 + bodies, 3), last seen
        self._hidden_until = np.full(bodies, -math.inf)
        self._touching = np.zeros(bodies, dtype=bool)
        self.lost = 0                                      # frames lost, counted
        self.frames = 0

    def observe(self, t: float, robot: FloatArray, obstacles: FloatArray,
                touching: FloatArray | None = None) -> tuple[FloatArray, FloatArray]:
        """
        Take the world's state at ``t``; return the robot and obstacle poses seen then.

        :param touching: per obstacle, whether the robot touches it now (occlusions).
        """
        s = self.settings
        robot = np.asarray(robot, float).reshape(3)
        obstacles = np.asarray(obstacles, float).reshape(-1, 3)
        if s.exact:
            return robot.copy(), obstacles.copy()
        self._history.append((t, np.vstack([robot[None], obstacles])))
        frame = self._at(t - s.latency)
        noise = np.zeros_like(frame)
        noise[:, :2] = s.position_noise * self.rng.standard_normal((len(frame), 2))
        noise[:, 2] = s.yaw_noise * self.rng.standard_normal(len(frame))
        frame = frame + noise
        if self._seen is None:
            self._seen = frame.copy()
        visible = self.rng.random(len(frame)) >= s.frame_loss
        if touching is not None and s.occlusion_s > 0.0:
            touching = np.asarray(touching, bool).reshape(-1)
            start = touching & ~self._touching
            self._hidden_until[start] = t + s.occlusion_s * self.rng.random(int(start.sum()))
            self._touching = touching
            visible[1:] &= ~(touching & (t < self._hidden_until))
        self.frames += len(frame)
        self.lost += int((~visible).sum())
        self._seen[visible] = frame[visible]
        return self._seen[0].copy(), self._seen[1:].copy()

    def _at(self, when: float) -> FloatArray:
        """Return every pose at ``when``, between the two frames around it (yaw wrapped)."""
        history = self._history
        while len(history) > 2 and history[1][0] <= when:
            history.popleft()
        (t0, a), (t1, b) = history[0], history[min(1, len(history) - 1)]
        if when <= t0 or t1 <= t0:
            return a.copy()
        if when >= t1:
            return b.copy()
        w = (when - t0) / (t1 - t0)
        out = a + w * (b - a)
        dyaw = (b[:, 2] - a[:, 2] + math.pi) % (2 * math.pi) - math.pi
        out[:, 2] = a[:, 2] + w * dyaw
        return out
