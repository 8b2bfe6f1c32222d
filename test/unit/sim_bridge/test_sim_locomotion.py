"""Open-loop locomotion checks of the simulated snake and the hexapod stance (no ROS)."""

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from shape_compliance.experiments.configs import controller_dict
from shape_compliance.experiments.lockstep import run_lockstep
from shape_compliance.control.factory import build_controller
from shape_compliance.params.files import read_parameter_file
from sim_bridge.plant.hexapod import (HexapodConfig, HexapodParams, HexapodSimulator, joint_names,
                                      leg_foot_position, Platform)
from sim_bridge.plant.scenarios import load_scenario, serpenoid_joint_positions
from sim_bridge.plant.simulator import SimConfig, SnakeSimulator
from sim_bridge.plant.snake import centred_base_pose, planar_body_positions, SnakeParams

CONFIG = Path(__file__).resolve().parents[3] / 'config'
CYCLE = 2.0 * math.pi  # s: one wave cycle at omega = 1


def fig10_wave(t: float) -> np.ndarray:
    """The open-loop serpenoid of Fig. 10: eta = 1.5, A = 1, omega = 1, in-plane joints."""
    return serpenoid_joint_positions(18, 1.0, 1.5, phase=t)


def forward_progress_per_cycle(sim, cycles: int) -> np.ndarray:
    """Centroid displacement along +x (the head's side) in each wave cycle [m]."""
    m = sim.masses
    out, x0 = [], m @ sim.link_positions()[:, 0] / m.sum()
    for c in range(cycles):
        while sim.time < (c + 1) * CYCLE - 1e-9:
            sim.set_command(fig10_wave(sim.time))
            sim.step(5)
        x1 = m @ sim.link_positions()[:, 0] / m.sum()
        out.append(x1 - x0)
        x0 = x1
    return np.array(out)


def test_planar_start_pose_matches_the_built_snake():
    params = SnakeParams()
    q = fig10_wave(0.3)
    head, yaw = centred_base_pose(params, q, (0.2, -0.1), 0.4)
    cfg = SimConfig(initial_joint_positions=q, base_position=(head[0], head[1], 0.0255),
                    base_yaw=yaw)
    with SnakeSimulator(cfg) as sim:
        xy = sim.link_positions()[:, :2]
    assert np.allclose(xy, planar_body_positions(params, q, head, yaw), atol=1e-9)
    m = params.body_masses
    assert np.allclose(m @ xy / m.sum(), [0.2, -0.1], atol=1e-9)


def test_isotropic_friction_no_pegs_no_progress_but_a_peg_channel_gives_progress():
    channel = load_scenario(CONFIG / 'scenarios' / 'peg_channel.yaml')
    open_ground = load_scenario({**yaml.safe_load(
        (CONFIG / 'scenarios' / 'peg_channel.yaml').read_text()), 'terrain': []})
    assert open_ground.config.snake.friction_mode == 'isotropic' and not open_ground.pegs
    assert open_ground.config.initial_joint_positions == channel.config.initial_joint_positions
    with open_ground.make_simulator() as sim:
        free = forward_progress_per_cycle(sim, 2)
    # The braided sleeve of Section VI: no net progress without pegs.
    assert np.all(np.abs(free) < 0.05), free
    # In the channel the compliant snake pushes off the pegs (Section VI's nine windows); the
    # rigid open-loop wave of the real modules jams against them instead.
    with channel.make_simulator() as sim:
        m = sim.masses
        x0 = m @ sim.link_positions()[:, 0] / m.sum()
        run_lockstep(build_controller(controller_dict('fig10_nine_windows')), sim, 2 * CYCLE)
        pegged = m @ sim.link_positions()[:, 0] / m.sum() - x0
    assert pegged > 0.15 and pegged > 2 * np.abs(free).sum(), (pegged, free)


def nominal_fig9() -> np.ndarray:
    from shape_compliance.control.factory import build_controller
    params = read_parameter_file(CONFIG / 'controllers' / 'fig9_hexapod.yaml')
    return build_controller(params).nominal_command()


def test_hexapod_layout_and_names():
    with HexapodSimulator() as sim:
        assert sim.n_joints == 18 and sim.n_bodies == 19
        assert sim.joint_names == joint_names()
        assert sim.joint_names[:3] == ['leg1_yaw', 'leg1_pitch1', 'leg1_pitch2']
        assert sim.joint_names[-1] == 'leg6_pitch2'
        _, axes = sim.joint_frames()
        assert np.allclose(axes[0::3], [0, 0, 1])
        assert np.allclose(np.abs(axes[1::3, 2]), 0.0) and np.allclose(np.abs(axes[2::3, 2]), 0)
        feet = sim.foot_positions()
        # Legs 1, 3, 5 left (+y), 2, 4, 6 right; 1-2 front.
        assert np.all(feet[0::2, 1] > 0.2) and np.all(feet[1::2, 1] < -0.2)
        assert feet[0, 0] > 0.09 and feet[4, 0] < -0.09
        # Forward kinematics for placing the robot agrees with PyBullet's.
        base = sim.base_pose()[0]
        for leg in range(6):
            assert np.allclose(leg_foot_position(sim.params, leg, [0, 0, 0], base), feet[leg],
                               atol=1e-8)
    assert HexapodParams().total_mass == pytest.approx(9.0)


def test_hexapod_stands_level_under_the_open_loop_nominal_shape():
    q0 = nominal_fig9()
    assert q0[1] == pytest.approx(-0.6) and q0[2] == pytest.approx(0.6)
    with HexapodSimulator(HexapodConfig(initial_joint_positions=q0)) as sim:
        sim.set_command(q0)
        start = sim.base_pose()[0]
        for _ in range(4):
            sim.step(500)
            roll, pitch = sim.body_roll_pitch()
            assert abs(math.degrees(roll)) < 2.0 and abs(math.degrees(pitch)) < 2.0
        pos = sim.base_pose()[0]
        q, _, effort = sim.joint_state()
        feet = sim.foot_positions()
    # Standing, not lying: the body high above the ground, barely sagged, feet down.
    assert pos[2] > 0.2 and start[2] - pos[2] < 0.01
    assert np.linalg.norm(pos[:2]) < 0.005
    assert np.allclose(feet[:, 2], HexapodParams().foot_radius, atol=2e-3)
    assert np.all(np.abs(q - q0) < 0.1)
    # The weight loads the first pitch joint toe-up: its spring pulls toe-down (effort < 0).
    assert np.all(effort[1::3] < -0.05)


def test_platform_raises_the_left_feet_and_rolls_the_body():
    plat = Platform(start=0.5, end=1.0, height=0.04)
    q0 = nominal_fig9()
    assert plat.top(0.75) == pytest.approx(0.02) and plat.velocity(0.75) == pytest.approx(0.08)
    with HexapodSimulator(HexapodConfig(initial_joint_positions=q0, platform=plat)) as sim:
        sim.set_command(q0)
        sim.step(500)
        assert abs(sim.body_roll_pitch()[0]) < math.radians(0.5)
        sim.step(1000)
        roll, _ = sim.body_roll_pitch()
        feet = sim.foot_positions()
        assert sim.platform_height() == pytest.approx(0.04, abs=1e-6)
    assert np.allclose(feet[0::2, 2], 0.04 + 0.02, atol=3e-3)  # left feet on the platform
    assert np.allclose(feet[1::2, 2], 0.02, atol=3e-3)
    # Open loop the body tilts with the platform: left side up by ~atan(0.04 / track width).
    track = feet[0::2, 1].mean() - feet[1::2, 1].mean()
    assert math.degrees(roll) == pytest.approx(math.degrees(math.atan2(0.04, track)), abs=1.5)
