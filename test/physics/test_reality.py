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
"""A world that is not the model: the platform controller, the motion capture, the presets."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from svg_mppi_ros.simulation.base_controller import PlatformController, PlatformSettings
from svg_mppi_ros.simulation.reality import perturbed_world, reality
from svg_mppi_ros.simulation.simulator import SimSettings, Simulator
from svg_mppi_ros.simulation.vicon import ViconModel, ViconSettings
from svg_mppi_ros.world import load_world

WORLDS = Path(__file__).resolve().parents[2] / 'config' / 'worlds'


def ramp(settings, command, steps, dt=0.08):
    p = PlatformController(settings)
    out = []
    for k in range(steps):
        p.command(k * dt, command)
        p.advance((k + 1) * dt)
        out.append(p.velocity.copy())
    return np.array(out)


def test_the_platform_ramps_at_its_acceleration_limits_after_the_latency():
    # Clearpath's do100: 1.0 m/s^2 on x and y, 2.0 rad/s^2 on yaw, at 50 Hz; 30 ms late.
    p = PlatformController(PlatformSettings(latency=0.03))
    held = []
    for k in range(50):                                    # commands every 20 ms, 1 s
        p.command(0.02 * k, [0.4, -0.4, 1.0])
        held += p.advance(0.02 * (k + 1))
    t = np.cumsum([d for d, _ in held])
    v = np.array([v for _, v in held])
    assert np.all(v[t <= 0.04 + 1e-9] == 0.0)           # ticks at 0, 0.02: nothing yet
    # From the first tick after 30 ms (0.04 s): 0.02 m/s per 20 ms tick, 0.04 rad/s.
    moving = t > 0.04 + 1e-9
    k = np.arange(1, moving.sum() + 1)
    assert v[moving, 0] == pytest.approx(np.minimum(0.02 * k, 0.4))
    assert v[moving, 1] == pytest.approx(-np.minimum(0.02 * k, 0.4))
    assert v[moving, 2] == pytest.approx(np.minimum(0.04 * k, 1.0))
    first = t[moving][np.argmax(v[moving, 0] >= 0.4 - 1e-9)]
    assert first == pytest.approx(0.04 + 0.4, abs=1e-9)  # 0.4 s of ramp after arriving


def test_the_platform_clips_to_its_limits_and_drops_a_stale_reference():
    v = ramp(PlatformSettings(), [5.0, 0.0, 9.0], 40)
    assert v[-1, 0] == pytest.approx(1.3) and v[-1, 2] == pytest.approx(4.0)
    p = PlatformController(PlatformSettings())
    p.command(0.0, [0.4, 0.0, 0.0])                         # one command, then silence
    p.advance(0.11)
    assert p.velocity[0] == pytest.approx(0.12, abs=1e-9)   # ticks 0-0.1 s: 6 x 0.02
    p.advance(0.13)
    assert p.velocity[0] == pytest.approx(0.10, abs=1e-9)   # stale: ramping down
    p.advance(0.5)
    assert p.velocity[0] == 0.0


def test_the_simulated_base_follows_the_platform_model():
    world = load_world(WORLDS / 'empty.yaml')
    twin = Simulator(world, SimSettings())
    lab = Simulator(world, SimSettings(platform=PlatformSettings(latency=0.03)))
    fast = [twin.step([0.4, 0.0, 0.0]).body_velocity[0] for _ in range(8)]
    slow = [lab.step([0.4, 0.0, 0.0]).body_velocity[0] for _ in range(8)]
    assert fast[0] == pytest.approx(0.4, abs=0.01)          # the clones' model: at once
    # The platform's: the mean of the held velocity over each 80 ms step, up to 0.4.
    assert slow[:3] == pytest.approx([0.015, 0.09, 0.17], abs=0.01)
    assert slow[-1] == pytest.approx(0.4, abs=0.01)
    twin.close()
    lab.close()


def measured(settings, seconds=400.0, dt=0.01, speed=0.5, seed=1):
    """Feed a robot moving at ``speed`` on x; return (noise std, lag, share lost)."""
    model = ViconModel(settings, 1, seed)
    errors, lags = [], []
    for k in range(int(seconds / dt)):
        t = k * dt
        robot, _ = model.observe(t, [speed * t, 0.0, 0.3], [[2.0, 2.0, 0.0]])
        if k > 10:
            errors.append(robot[1])
            lags.append((speed * t - robot[0]) / speed)
    return float(np.std(errors)), float(np.mean(lags)), model.lost / max(model.frames, 1)


def test_the_motion_capture_has_the_presets_noise_and_latency_measured_back():
    for name in ('lab', 'harsh'):
        s = reality(name).vicon
        noise, lag, lost = measured(s)
        assert noise == pytest.approx(s.position_noise, rel=0.1), name
        if s.frame_loss == 0.0:
            assert lag == pytest.approx(s.latency, rel=0.1), name
        assert lost == pytest.approx(s.frame_loss, abs=0.01), name
    assert measured(ViconSettings())[:2] == (0.0, 0.0)      # exact: the world's own


def test_a_touched_box_is_hidden_for_at_most_the_occlusion_and_then_seen():
    model = ViconModel(ViconSettings(occlusion_s=0.5), 1, seed=3)
    hidden = []
    for k in range(200):
        t = 0.01 * k
        box = [1.0 + 0.001 * k, 0.0, 0.0]
        _, seen = model.observe(t, [0.0, 0.0, 0.0], [box], touching=[True])
        hidden.append(seen[0, 0] != box[0])
    assert any(hidden)                                      # occluded after the touch
    assert sum(hidden) * 0.01 <= 0.5 + 1e-9                 # for at most 0.5 s
    assert not hidden[-1]                                   # then seen again


def test_a_preset_perturbs_each_room_alike_for_every_method_and_not_the_beliefs():
    world = load_world(WORLDS / 'replan.yaml')
    harsh = reality('harsh')
    a, b = perturbed_world(world, harsh, 0), perturbed_world(world, harsh, 0)
    assert a == b and perturbed_world(world, harsh, 1) != a
    assert perturbed_world(world, reality('twin'), 0) is world
    boxes = [(o, p) for o, p in zip(world.obstacles, a.obstacles) if not o.static]
    assert all(p.mass == o.mass for o, p in boxes)           # beliefs are the file's
    assert all(p.friction != o.friction for o, p in boxes)
    ratios = [math.log(p.simulated_mass / o.simulated_mass) for o, p in boxes]
    assert all(abs(r) < 4 * 0.3 for r in ratios) and any(r != 0.0 for r in ratios)
