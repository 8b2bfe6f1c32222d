"""The simulated modules in PyBullet behave like the real ones (issue: output-position control).

A segment of five modules cantilevered from a welded head is the lab's simplest check: under
the real firmware (strategy 3) it holds its commanded shape up to the torque limit, whereas a
motor-angle servo sags by the springs' deflection; the reported efforts are the statics of the
segment's weight.
"""

from dataclasses import replace

import numpy as np
import pytest

from sim_bridge.plant.hexapod import HexapodConfig, HexapodParams
from sim_bridge.plant.sea import SEAParams
from sim_bridge.plant.simulator import SimConfig, SnakeSimulator
from sim_bridge.plant.snake import SnakeParams

G = 9.81
HEIGHT = 0.5


def cantilever(strategy: str, n_modules: int = 5, seconds: float = 4.0, **sea) -> SnakeSimulator:
    """A straight segment of ``n_modules`` beyond a welded head module, held straight."""
    cfg = SimConfig(sea=SEAParams(control_strategy=strategy, effort_noise_std=0.0, **sea),
                    snake=SnakeParams(n_joints=n_modules + 1), fixed_base=True,
                    base_position=(0.0, 0.0, HEIGHT))
    sim = SnakeSimulator(cfg)
    sim.step(int(round(seconds / sim.dt)))
    return sim


def gravity_torques(sim: SnakeSimulator) -> np.ndarray:
    """Torque of the weight of everything beyond each joint about its axis [N m]."""
    com = sim.link_positions()
    joints, axes = sim.joint_frames()
    weight = np.zeros_like(com)
    weight[:, 2] = -G * sim.masses
    out = np.zeros(sim.n_joints)
    for j in range(sim.n_joints):
        # Joint j (0-based) carries bodies j + 1 .. N.
        moment = np.cross(com[j + 1:] - joints[j], weight[j + 1:]).sum(axis=0)
        out[j] = moment @ axes[j]
    return out


def tip_drop(sim: SnakeSimulator) -> float:
    """How far the tail cap's centre hangs below the head's height [m]."""
    return HEIGHT - float(sim.link_positions()[-1, 2])


def test_strategy3_holds_the_cantilever_where_the_motor_servo_sags():
    held = cantilever('strategy3')
    sagged = cantilever('motor_servo')
    try:
        # The segment reaches 0.36 m beyond the head; the real loop holds it within mm.
        assert tip_drop(held) < 0.005
        assert tip_drop(sagged) > 0.03
        q, _, _ = held.joint_state()
        assert np.all(np.abs(q) < 0.015)
    finally:
        held.close()
        sagged.close()


@pytest.mark.parametrize('strategy', ['strategy3', 'strategy4', 'motor_servo'])
def test_reported_effort_is_the_statics_of_the_segment(strategy):
    sim = cantilever(strategy, seconds=6.0)
    try:
        _, _, effort = sim.joint_state()
        expected = -gravity_torques(sim)
        loaded = np.abs(expected) > 0.05
        assert loaded.sum() >= 2
        assert effort[loaded] == pytest.approx(expected[loaded], rel=0.05)
    finally:
        sim.close()


def test_strategy4_output_stiffness_is_the_position_gain():
    sim = cantilever('strategy4', seconds=8.0)
    try:
        q, _, effort = sim.joint_state()
        loaded = np.abs(effort) > 0.3
        stiffness = -effort[loaded] / q[loaded]
        assert stiffness == pytest.approx(sim.sea.params.strategy4_kp, rel=0.05)
    finally:
        sim.close()


def test_effort_never_exceeds_what_the_gear_holds_under_overload():
    """A 17-module cantilever weighs far more than the modules lift: the root modules give way.

    Driven back, the gear's losses (efficiency η) resist with the motor: the spring holds at
    most τ_max/η² (the motor's lossless stall torque τ_max/η, over η once more), and the
    segment's weight is above that too.
    """
    cfg = SimConfig(sea=SEAParams(effort_noise_std=0.0), snake=SnakeParams(n_joints=18),
                    fixed_base=True, base_position=(0.0, 0.0, 2.0))
    sim = SnakeSimulator(cfg)
    try:
        held = cfg.sea.torque_limit / cfg.sea.gear_efficiency ** 2
        assert -gravity_torques(sim)[1] > 1.1 * held
        worst = 0.0
        for _ in range(300):
            sim.step(10)
            worst = max(worst, float(np.abs(sim.joint_state()[2]).max()))
        assert cfg.sea.torque_limit < worst <= held * 1.03
        assert abs(sim.joint_state()[0][1]) > 0.1
    finally:
        sim.close()


def test_robot_geometry_is_the_lab_robots():
    snake = SnakeParams(n_joints=16)
    # The 16-module SEA snake: 1.174 m and 3.657 kg.
    assert snake.length == pytest.approx(1.174, abs=1e-3)
    assert snake.body_masses.sum() == pytest.approx(3.657, abs=0.01)
    hexapod = HexapodParams()
    assert 8.0 <= hexapod.total_mass <= 9.0 + 1e-9
    assert HexapodConfig().sea.control_strategy == 'strategy4'
    assert SimConfig().sea.control_strategy == 'strategy3'


# 500 Hz physics with the firmware sub-stepped at 1 kHz against 1 kHz physics: tolerances
# chosen before the first run (docs/simulator.md), a few times what the step changes in
# Bullet's own contact and joint integration, far below what a controller acts on.
ANGLE_TOLERANCE = 2e-3  # rad, every joint
EFFORT_TOLERANCE = 0.05  # N m, every joint
TIP_TOLERANCE = 1e-3  # m
SERPENOID_ANGLE_RMS = 0.01  # rad, over the run
SERPENOID_COM_TOLERANCE = 0.02  # m, after the run


def test_500hz_physics_holds_the_cantilever_as_1khz_does():
    fine = cantilever('strategy3')
    coarse_cfg = replace(fine.config, physics_rate=500.0)
    coarse = SnakeSimulator(coarse_cfg)
    try:
        assert coarse.sea.substeps == 2
        coarse.step(int(round(4.0 / coarse.dt)))
        q_f, _, e_f = fine.joint_state()
        q_c, _, e_c = coarse.joint_state()
        assert np.abs(q_f - q_c).max() < ANGLE_TOLERANCE
        assert np.abs(e_f - e_c).max() < EFFORT_TOLERANCE
        assert abs(tip_drop(fine) - tip_drop(coarse)) < TIP_TOLERANCE
    finally:
        fine.close()
        coarse.close()


def serpenoid_run(physics_rate: float, seconds: float = 4.0):
    """A free serpenoid (anisotropic ground, so it moves), commanded at 100 Hz as in the logs.

    (200 Hz, the experiments' rate, is not a whole number of 500 Hz physics steps.)
    """
    cfg = SimConfig(physics_rate=physics_rate, sea=SEAParams(effort_noise_std=0.0),
                    snake=SnakeParams(friction_mode='anisotropic'))
    sim = SnakeSimulator(cfg)
    n = sim.n_joints
    s = np.arange(n) * 0.5
    per_tick = int(round(physics_rate / 100.0))
    angles = []
    try:
        for tick in range(int(seconds * 100)):
            t = tick / 100.0
            command = np.where(np.arange(n) % 2 == 0, 0.6 * np.sin(s - 2.0 * t), 0.0)
            sim.set_command(command)
            sim.step(per_tick)
            angles.append(sim.joint_state()[0])
        return np.array(angles), sim.link_positions().mean(axis=0)
    finally:
        sim.close()


def test_500hz_physics_moves_a_free_serpenoid_as_1khz_does():
    q_f, com_f = serpenoid_run(1000.0)
    q_c, com_c = serpenoid_run(500.0)
    assert np.linalg.norm(com_f[:2]) > 0.02  # it moved
    assert np.sqrt(np.mean((q_f - q_c) ** 2)) < SERPENOID_ANGLE_RMS
    assert np.linalg.norm(com_f[:2] - com_c[:2]) < SERPENOID_COM_TOLERANCE
