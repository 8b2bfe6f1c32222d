"""Hexapod legs (eq. 19, Section V): leg basis, gravity feed-forward and anti-compliance."""

import numpy as np
import pytest

from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.hexapod import gravity_feedforward_from_stance, HexapodLegs, \
    sigmoid_leg_basis

DISTAL = [1, 2, 4, 5, 7, 8, 10, 11, 13, 14, 16, 17]
BASE = {'shape_family': 'hexapod_legs', 'active_joints': DISTAL, 'amplitude': 0.6,
        'compliance_sign': -1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
        'joint_velocity_limit': 100.0}


def _stance_effort():
    """A plausible nominal-stance load: both distal joints of every leg carry the body."""
    effort = np.zeros(18)
    rng = np.random.default_rng(0)
    effort[DISTAL] = -np.tile([2.28, 1.47], 6) * rng.uniform(0.8, 1.2, 12)
    effort[0::3] = rng.normal(scale=0.2, size=6)      # yaw joints: not part of the shape
    return effort


def test_symmetric_leg_basis_is_down_then_up():
    assert np.allclose(sigmoid_leg_basis(), [-1.0, 1.0])
    assert np.allclose(sigmoid_leg_basis(steepness=3.0), [-1.0, 1.0])
    beta = sigmoid_leg_basis((0.3, 0.8), 10.0, 0.45)
    assert np.max(np.abs(beta)) == pytest.approx(1.0) and beta[0] < 0 < beta[1]
    with pytest.raises(ValueError):
        sigmoid_leg_basis((0.5, 0.5), 10.0, 0.5)


def test_composite_basis_one_leg_per_parameter():
    legs = HexapodLegs()
    theta = legs.evaluate(np.array([0.6, 0, 0, 0, 0, -0.3]), 0.0)
    assert np.allclose(theta, [-0.6, 0.6] + [0.0] * 8 + [0.3, -0.3])
    assert legs.linear and legs.n_joints == 12 and legs.n_params == 6


def test_controller_drives_distal_joints_and_holds_yaw():
    ctl = build_controller(BASE)
    out = ctl.step(0.01, np.zeros(18))
    assert np.allclose(out.command[0::3], 0.0)
    assert np.allclose(out.command[1::3], -0.6) and np.allclose(out.command[2::3], 0.6)


def test_stance_holds_under_gravity_feedforward():
    """With F_g from the stance, the stance's own torques give no shape force."""
    effort = _stance_effort()
    probe = build_controller(BASE)
    f_g = gravity_feedforward_from_stance(probe.shape, effort, probe.gait.current, DISTAL,
                                          probe.effort_sign, -1.0)
    ctl = build_controller(dict(BASE, gravity_feedforward=f_g.tolist()))
    for _ in range(2000):
        out = ctl.step(0.005, effort)
    assert np.allclose(out.shape_force, 0.0, atol=1e-12)
    assert np.allclose(out.desired, out.nominal, atol=1e-12)
    # Without the feed-forward the weight alone would bend the legs.
    plain = build_controller(BASE)
    for _ in range(2000):
        out = plain.step(0.005, effort)
    assert np.max(np.abs(out.desired - out.nominal)) > 0.05


def test_gravity_feedforward_averages_samples_and_matches_sign_convention():
    legs = HexapodLegs()
    gait = GaitParameters(amplitude=0.6)
    effort = _stance_effort()
    one = gravity_feedforward_from_stance(legs, effort, gait, DISTAL, -1.0, -1.0)
    many = gravity_feedforward_from_stance(legs, np.stack([effort * 0.9, effort * 1.1]),
                                           gait, DISTAL, -1.0, -1.0)
    assert np.allclose(one, many)
    # F = F_g - J^T tau_ext with tau_ext = -effort: F_g = J^T tau_g.
    assert np.allclose(one, legs.basis.T @ (-effort[DISTAL]))


def test_anti_compliance_pushes_back():
    """An extra load moves sigma_d against the compliant direction: e = -K^-1 J^T tau."""
    stance = _stance_effort()
    probe = build_controller(BASE)
    f_g = gravity_feedforward_from_stance(probe.shape, stance, probe.gait.current, DISTAL)
    extra = np.zeros(18)
    extra[[1, 2]] = [-1.0, 2.0]                  # leg 1's distal joints, raw effort
    results = {}
    for sign in (-1.0, 1.0):
        cfg = dict(BASE, compliance_sign=sign, gravity_feedforward=(
            f_g * (1.0 if sign < 0 else -1.0)).tolist())
        ctl = build_controller(cfg)
        for _ in range(4000):
            out = ctl.step(0.005, stance + extra)
        results[sign] = out.desired - out.nominal
    tau_extra = -extra[DISTAL]                   # effort_sign = -1
    expected = -HexapodLegs().basis.T @ tau_extra / 10.0
    assert np.allclose(results[-1.0], expected, atol=1e-6)
    assert np.allclose(results[1.0], -expected, atol=1e-6)
    assert abs(expected[0]) > 0.2 and np.allclose(expected[1:], 0.0)


def test_config_errors():
    with pytest.raises(ConfigError) as info:
        build_controller(dict(BASE, active_joints=[1, 2, 4]))
    assert info.value.parameter == 'active_joints'
    with pytest.raises(ConfigError) as info:
        build_controller(dict(BASE, leg_joint_arc_length=[0.5, 0.5]))
    assert info.value.parameter == 'leg_sigmoid_midpoint'


def test_larger_amplitude_raises_the_body_over_its_toe():
    """Fig. 8 legs in the simulator's geometry: sigma up lowers the toe under the hip."""
    from sim_bridge.plant.hexapod import HexapodParams, leg_foot_position
    params = HexapodParams()
    heights = [-leg_foot_position(params, 0, (0.0, -s, s))[2] for s in (0.3, 0.6, 0.9)]
    assert heights[0] < heights[1] < heights[2]
    # d(height)/d(sigma) = femur cos(sigma): the tibia stays vertical under the knee.
    assert heights[2] - heights[0] == pytest.approx(
        params.femur_length * (np.sin(0.9) - np.sin(0.3)), rel=1e-9)


def test_config_gravity_feedforward_is_the_simulated_stance_load():
    """F_g of config/controllers/fig9_hexapod.yaml cancels the load of a flat open-loop stance."""
    from pathlib import Path
    from sim_bridge.plant.scenarios import load_scenario
    from shape_compliance.experiments.lockstep import run_lockstep
    from shape_compliance.params.files import read_parameter_file
    path = Path(__file__).resolve().parents[3] / 'config' / 'controllers/fig9_hexapod.yaml'
    params = read_parameter_file(path)
    ctl = build_controller(dict(params, compliance_enabled=False))
    # The Fig. 9 scenario is flat ground until the platform starts rising at 2 s.
    with load_scenario('fig9_platform', 0).make_simulator() as sim:
        trace = run_lockstep(ctl, sim, 1.9, 200.0, 0.0)
    measured = trace.external[trace.t > 1.0].mean(axis=0)
    # The weight pushes every leg toward smaller sigma (the body down) ...
    assert np.all(measured < -0.3)
    # ... and the configured F_g = J^T tau_g is that load.
    assert np.allclose(params['gravity_feedforward'], measured, atol=0.05)
