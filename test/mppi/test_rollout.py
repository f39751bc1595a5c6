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
"""Rollouts over clones: the kinematic shortcut is exact, clones use beliefs only."""

import math

from conftest import corridor, WORLDS
import numpy as np
import pytest
from svg_mppi_ros.mppi.batch import integrate_kinematic, RobotState
from svg_mppi_ros.mppi.clones import PhysicsRollouts
from svg_mppi_ros.mppi.policy import scene_bodies
from svg_mppi_ros.mppi.rollout import KinematicRollouts
from svg_mppi_ros.mppi.sampling import HaltonSplineSampler
from svg_mppi_ros.mppi.screening import ContactScreen
from svg_mppi_ros.mppi.workers import ParallelRollouts
from svg_mppi_ros.physics.planar import RobotModel
from svg_mppi_ros.world import load_world, Movability, parse_world

T = 12


def box_world(mass=10.0, true_mass=None):
    box = {'name': 'box', 'size': [0.6, 0.6, 0.5], 'pose': [1.4, 1.0, 0.0], 'mass': mass,
           'friction': 0.5}
    if true_mass is not None:
        box['true_mass'] = true_mass
    return parse_world(corridor([box]))


def controls(k, seed=0, forward=0.3):
    noise = HaltonSplineSampler(T, [0.2, 0.2, 0.3]).sample(k, np.random.default_rng(seed))
    return np.clip(np.array([forward, 0.0, 0.0]) + noise, [-0.2, -0.2, -0.4], [0.4, 0.4, 0.4])


def full_physics(engine, start, u, scene):
    """Every rollout in pybullet from step 0: the reference the shortcut must match."""
    near = engine.prepare(start, scene)
    k = len(u)
    states, world = integrate_kinematic(start.pose, u, engine.dt)
    forces = np.zeros((k, T))
    engine.simulate(start, u, states, world, forces, np.arange(k), np.zeros(k, np.intp), near)
    return states, forces


def test_screen_finds_the_first_contact_step():
    world = box_world()
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = np.array([0.7, 1.0, 0.0])
    u = np.zeros((2, T, 3))
    u[0, :, 0] = 0.4           # drives into the box: front at 0.96 m, box face at 1.1 m
    u[1, :, 1] = 0.0           # stands still
    states, _ = integrate_kinematic(start, u, 0.08)
    screen = ContactScreen(RobotModel(), 0.08, 0.4 * np.sqrt(2))
    first, touched = screen.first_contact(states, [b for b in scene if b.spec.name == 'box'])
    # Gap 0.14 m closes at 0.032 m per step; contact distance is one step + 3 cm.
    gap = 1.1 - (0.7 + 0.2585)
    expected = int(np.ceil((gap - screen.contact_distance) / 0.032)) - 1
    assert first.tolist() == [expected, T]
    assert touched[:, 0].tolist() == [True, False]


def test_kinematic_shortcut_equals_full_physics():
    world = box_world()
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = RobotState(np.array([0.7, 1.0, 0.1]), np.array([0.2, 0.0, 0.0]))
    u = controls(16)
    engine = PhysicsRollouts(16, T)
    hybrid = engine.rollout(start, u, scene)
    assert hybrid.physics_steps.mean() < T                 # some steps were skipped
    states, forces = full_physics(engine, start, u, scene)
    assert np.allclose(hybrid.states, states, atol=1e-9)
    assert np.allclose(hybrid.forces, forces, atol=1e-6)
    assert hybrid.forces.max() > 10.0                      # somebody pushed the box
    engine.close()


def test_free_rollouts_match_the_kinematic_engine():
    world = load_world(WORLDS / 'empty.yaml')
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = RobotState.at(0.0, 0.0, 0.4)
    u = controls(8)
    engine = PhysicsRollouts(8, T)
    physics = engine.rollout(start, u, scene)
    kinematic = KinematicRollouts(8, T).rollout(start, u)
    assert np.allclose(physics.states, kinematic.states, atol=1e-12)
    assert np.all(physics.physics_steps == 0)
    engine.close()


def test_clones_use_the_belief_never_the_true_mass():
    # Believed 5 kg, truly 300 kg: the rollouts push it as if it were light.
    world = box_world(mass=5.0, true_mass=300.0)
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    assert next(b for b in scene if b.spec.name == 'box').spec.mass == 5.0
    start = RobotState(np.array([0.78, 1.0, 0.0]), np.zeros(3))
    u = np.zeros((2, T, 3))
    u[:, :, 0] = 0.3
    engine = PhysicsRollouts(2, T)
    batch = engine.rollout(start, u, scene)
    assert batch.states[0, -1, 0] > 0.78 + 0.3 * 0.08 * T - 0.01       # not stalled
    assert batch.forces[0, -3:].mean() == pytest.approx(0.5 * 5.0 * 9.81, rel=0.05)
    engine.close()


@pytest.mark.parametrize('policy, fixed', [(Movability.CONTINUOUS, False),
                                           (Movability.BINARY, False), (Movability.NONE, True)])
def test_clone_policies(policy, fixed):
    world = load_world(WORLDS / 'lp2.yaml')
    bodies = {b.spec.name: b.spec for b in scene_bodies(world.obstacles, policy)}
    assert bodies['light'].fixed is fixed
    assert bodies['wall_south'].fixed
    if policy == Movability.CONTINUOUS:
        assert (bodies['light'].mass, bodies['heavy'].mass) == (8.0, 28.0)
    if policy == Movability.BINARY:
        assert bodies['light'].mass == bodies['heavy'].mass == 20.0
    heavy = world.with_obstacle_mass('heavy', 1000.0)
    binary = {b.spec.name: b.spec for b in scene_bodies(heavy.obstacles, Movability.BINARY)}
    assert binary['heavy'].fixed


def test_two_workers_give_the_same_rollouts_as_one_process():
    world = box_world()
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = RobotState(np.array([0.7, 1.0, 0.0]), np.zeros(3))
    u = controls(12, seed=2)
    local = PhysicsRollouts(12, T)
    parallel = ParallelRollouts(12, T)
    try:
        a = local.rollout(start, u, scene)
        b = parallel.rollout(start, u, scene)
        assert np.allclose(a.states, b.states, atol=1e-9)
        assert np.allclose(a.forces, b.forces, atol=1e-6)
        assert np.allclose(a.bodies.end, b.bodies.end, atol=1e-9)
        # Fewer rollouts than the engine was built for are fine (sample count lowered).
        c = parallel.rollout(start, u[:6], scene)
        assert c.states.shape == (6, T + 1, 3)
    finally:
        local.close()
        parallel.close()


def test_rollouts_report_where_the_pushed_box_ends():
    # The box (10 kg, 0.6 m) stands 0.7 m ahead of the robot, 0.4 m beyond its front
    # (0.7 - 0.3 - 0.2585 = 0.14 m gap): straight at 0.4 m/s for 12 steps (0.38 m) the
    # robot pushes it about 0.24 m; backing away at 0.2 m/s it never touches it.
    world = box_world()
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = RobotState(np.array([0.7, 1.0, 0.0]), np.zeros(3))
    u = np.zeros((2, T, 3))
    u[0, :, 0] = 0.4
    u[1, :, 0] = -0.2
    engine = PhysicsRollouts(2, T)
    try:
        out = engine.rollout(start, u, scene)
    finally:
        engine.close()
    bodies = out.bodies
    assert bodies.start.tolist() == [[1.4, 1.0, 0.0]]          # the walls are fixed: left out
    assert bodies.half_extents.tolist() == [[0.3, 0.3]]
    assert bodies.radius == pytest.approx([math.hypot(0.3, 0.3)])
    pushed = bodies.end[0, 0, 0] - 1.4
    assert 0.1 < pushed < 0.3
    assert abs(bodies.end[0, 0, 1] - 1.0) < 0.02
    assert bodies.end[1, 0].tolist() == [1.4, 1.0, 0.0]        # untouched: where it was
    assert out.subset(np.array([1])).bodies.end.shape == (1, 1, 3)


def test_default_clones_predict_a_stalled_box_chain_as_the_simulator_does():
    # The robot drives at 0.4 m/s into a 10 kg box resting against a 25 kg one turned by
    # 0.3 rad: mu (10 + 25) g = 172 N is more than its 150 N, so the chain stalls after
    # about 8 cm. With the solver iterations the controller uses (20, the simulator's) the
    # clone's robot follows the simulator's to within a millimetre; with 10 it gets
    # several centimetres further, the error that let MPPI press on against a wedged box.
    from svg_mppi_ros.mppi.optimizer import MPPISettings
    from svg_mppi_ros.simulation.simulator import Simulator
    world = parse_world(corridor([
        {'name': 'a', 'size': [0.4, 0.4, 0.5], 'pose': [1.2, 1.05, 0.0], 'mass': 10.0,
         'friction': 0.5},
        {'name': 'b', 'size': [0.4, 0.4, 0.5], 'pose': [1.62, 1.15, 0.3], 'mass': 25.0,
         'friction': 0.5},
    ], start=[0.7, 1.0, 0.0]))
    steps = 25
    u = np.zeros((1, steps, 3))
    u[0, :, 0] = 0.4
    sim = Simulator(world)
    truth = np.array([sim.step(u[0, t]).robot[:2] for t in range(steps)])
    sim.close()
    assert truth[-1, 0] - 0.7 < 0.1                   # stalled well short of 1 m
    scene = scene_bodies(world.obstacles, Movability.CONTINUOUS)
    start = RobotState(np.array([0.7, 1.0, 0.0]), np.zeros(3))
    error = {}
    for iterations in (MPPISettings().physics_iterations, 10):
        engine = PhysicsRollouts(1, steps, iterations=iterations)
        batch = engine.rollout(start, u, scene)
        engine.close()
        error[iterations] = np.linalg.norm(batch.states[0, 1:, :2] - truth, axis=1).max()
    assert MPPISettings().physics_iterations == 20
    assert error[20] < 1e-3
    assert error[10] > 0.01


def test_near_bodies_measure_to_the_footprint_and_keep_what_a_push_can_reach():
    from svg_mppi_ros.mppi.rollout import SceneBody
    from svg_mppi_ros.mppi.screening import near_bodies
    from svg_mppi_ros.physics.planar import BodySpec

    def body(name, size, pose, fixed):
        return SceneBody(BodySpec(name, (size[0] / 2, size[1] / 2, 0.25), 10.0, 0.5, fixed),
                         pose)
    # An 8 m wall 3.5 m to the side, though its circumscribed circle (radius 4 m about a
    # centre 3.8 m away) once made it near from anywhere in the room.
    wall = body('wall', (8.0, 0.1), (1.5, 3.55, 0.0), True)
    pillar = body('pillar', (0.4, 0.4), (2.6, 0.0, 0.0), True)
    box = body('box', (1.0, 1.0), (1.0, 0.0, 0.0), False)
    origin = np.zeros(3)
    assert near_bodies([wall], origin, 1.8) == []
    assert near_bodies([wall], np.array([0.0, 2.0, 0.0]), 1.8) == [wall]
    # The pillar is 2.4 m away, beyond reach; with a 1 m box within reach that the robot
    # may push into it (a diagonal of 1.41 m), it is kept; the wall, 3.5 m away, is not.
    assert near_bodies([pillar], origin, 1.8) == []
    assert near_bodies([wall, pillar, box], origin, 1.8) == [pillar, box]
    # A rotated footprint: the same 8 m wall turned 90 degrees, its face 1.8 m ahead.
    turned = body('turned', (8.0, 0.1), (1.85, 0.0, math.pi / 2), True)
    assert near_bodies([turned], origin, 1.8) == [turned]
    assert near_bodies([turned], origin, 1.9) == [turned]
    assert near_bodies([turned], np.array([-0.2, 0.0, 0.0]), 1.8) == []
