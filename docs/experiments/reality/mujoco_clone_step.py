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
What a clone-step would cost in MuJoCo: measured, not switched.

    python docs/experiments/reality/mujoco_clone_step.py [--samples 128] [--threads 2]

bench mppi's dense rooms (random rooms 0-2), K rollouts of T = 25 control steps of
0.08 s, each held over its substeps, stepped by ``mujoco.rollout`` on two threads, at
several substep lengths; per length: the wall time per clone-step (one rollout's 0.08 s),
whether the boxes stay on the floor, and the final robot and box position error against
a 1 ms reference. The base is a velocity actuator (no Python in the loop).
"""

from __future__ import annotations

import argparse
import re
import time

import mujoco
from mujoco import rollout
import numpy as np
from svg_mppi_ros.physics.bodies import RobotModel
from svg_mppi_ros.simulation.mujoco_world import world_xml
from svg_mppi_ros.simulation.scenario import random_room

STEP = 0.08
HORIZON = 25


def model(world, timestep: float) -> mujoco.MjModel:
    """Return the room with velocity actuators and the given timestep."""
    robot = RobotModel(mass=world.robot.mass, size=world.robot.size)
    xml = world_xml(world, robot)
    xml = re.sub(r'timestep="[0-9.]+"', f'timestep="{timestep}"', xml)
    gains = (robot.mass / 0.004, robot.mass / 0.004, robot.inertia / 0.004)
    limits = (robot.max_force, robot.max_force, robot.max_torque)
    motors = ''.join(f'<velocity joint="{j}" kv="{g}" forcelimited="true" '
                     f'forcerange="{-lim} {lim}"/>'
                     for j, g, lim in zip(('rx', 'ry', 'rw'), gains, limits))
    xml = re.sub(r'<actuator>.*</actuator>', f'<actuator>{motors}</actuator>', xml,
                 flags=re.S)
    return mujoco.MjModel.from_xml_string(xml)


def start_state(m: mujoco.MjModel, world) -> np.ndarray:
    d = mujoco.MjData(m)
    start = world.robot.start
    d.qpos[[m.joint(n).qposadr[0] for n in ('rx', 'ry', 'rw')]] = (start.x, start.y,
                                                                   start.yaw)
    mujoco.mj_forward(m, d)
    for _ in range(int(0.2 / m.opt.timestep)):
        mujoco.mj_step(m, d)
    state = np.empty(mujoco.mj_stateSize(m, mujoco.mjtState.mjSTATE_FULLPHYSICS))
    mujoco.mj_getState(m, d, state, mujoco.mjtState.mjSTATE_FULLPHYSICS)
    return state


def run(world, timestep: float, controls: np.ndarray, threads: int):
    """Return (seconds, final qpos (K, nq)) of K rollouts at ``timestep``."""
    m = model(world, timestep)
    substeps = int(round(STEP / timestep))
    k = len(controls)
    held = np.repeat(controls, substeps, axis=1)                   # (K, T * sub, 3)
    state = np.tile(start_state(m, world), (k, 1))
    datas = [mujoco.MjData(m) for _ in range(threads)]
    t0 = time.perf_counter()
    states, _ = rollout.rollout(m, datas, state, held)
    seconds = time.perf_counter() - t0
    qpos = states[:, -1, 1:1 + m.nq]                                # after the time
    return seconds, qpos, m


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split('\n')[1])
    parser.add_argument('--samples', type=int, default=128)
    parser.add_argument('--threads', type=int, default=2)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    print('| substep (ms) | us per clone-step | boxes on the floor | robot error mean / p95 '
          '(cm) | box error mean / p95 (cm) |')
    print('| --- | --- | --- | --- | --- |')
    rows = {}
    for seed in (0, 1, 2):
        world = random_room(seed)
        # World-frame velocities about the start heading: vx, vy in [-0.2, 0.4], wz.
        controls = rng.uniform([-0.2, -0.2, -0.4], [0.4, 0.4, 0.4],
                               (args.samples, HORIZON, 3))
        _, reference, m = run(world, 0.001, controls, args.threads)
        boxes = [m.body(b).id for b in range(m.nbody)
                 if m.body_jntnum[b] and m.jnt_type[m.body_jntadr[b]] == 0]
        adr = [m.jnt_qposadr[m.body_jntadr[b]] for b in boxes]
        for timestep in (0.002, 0.005, 0.01, 0.02):
            seconds, qpos, _ = run(world, timestep, controls, args.threads)
            robot = np.hypot(qpos[:, 0] - reference[:, 0], qpos[:, 1] - reference[:, 1])
            box = np.concatenate([np.hypot(qpos[:, a] - reference[:, a],
                                           qpos[:, a + 1] - reference[:, a + 1])
                                  for a in adr]) if adr else np.zeros(1)
            floor = all(np.all(np.abs(qpos[:, a + 2] - reference[:, a + 2]) < 0.05)
                        for a in adr) and np.all(np.isfinite(qpos))
            r = rows.setdefault(timestep, [[], [], [], True])
            r[0].append(1e6 * seconds / (args.samples * HORIZON))
            r[1].append(robot)
            r[2].append(box)
            r[3] = r[3] and bool(floor)
    for timestep, (us, robot, box, floor) in rows.items():
        robot, box = np.concatenate(robot), np.concatenate(box)
        print(f'| {timestep * 1e3:g} | {np.mean(us):.0f} | {"yes" if floor else "no"} | '
              f'{100 * robot.mean():.2f} / {100 * np.percentile(robot, 95):.2f} | '
              f'{100 * box.mean():.2f} / {100 * np.percentile(box, 95):.2f} |')
    return 0


if __name__ == '__main__':
    raise SystemExit(main())
