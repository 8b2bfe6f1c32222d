"""The serpenoid shape function and the shape-space admittance around it (eqs. 9, 11, 12)."""

import numpy as np
import pytest

from shape_compliance.control.controller import ShapeController
from shape_compliance.control.dynamics import ShapeGains, ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, NominalGait
from shape_compliance.shapes import body_arc_length, Serpenoid
from shape_compliance.shapes.base import finite_difference_jacobian

S = body_arc_length(18)[::2]
GAIT = GaitParameters(offset=0.1, amplitude=0.7, spatial_frequency=1.5, temporal_frequency=1.2)


def test_arc_length_convention():
    s = body_arc_length(18)
    assert s[0] == 0.0 and s[-1] == pytest.approx(2 * np.pi)
    assert np.allclose(np.diff(s), 2 * np.pi / 17)


def test_jacobian_matches_finite_differences():
    shape = Serpenoid(S, 1.5)
    rng = np.random.default_rng(1)
    for _ in range(5):
        sigma = rng.normal(size=3)
        assert np.allclose(shape.jacobian(sigma, 0.3),
                           finite_difference_jacobian(shape, sigma, 0.3), atol=1e-8)


@pytest.mark.parametrize('t', np.linspace(0.0, 12.0, 37))
def test_eq12_equals_eq11(t):
    shape = Serpenoid(S, GAIT.spatial_frequency)
    phase = GAIT.temporal_frequency * t
    theta_12 = shape.evaluate(shape.nominal(GAIT, phase), phase)
    theta_11 = GAIT.offset + GAIT.amplitude * np.sin(GAIT.spatial_frequency * S - phase)
    assert np.allclose(theta_12, theta_11, atol=1e-12)


def test_nominal_phase_derivative_is_analytic():
    shape = Serpenoid(S, 1.5)
    h = 1e-6
    fd = (shape.nominal(GAIT, 0.4 + h) - shape.nominal(GAIT, 0.4 - h)) / (2 * h)
    assert np.allclose(shape.nominal_phase_derivative(GAIT, 0.4), fd, atol=1e-8)


def _controller(dynamics='dmp', **extra):
    cfg = {'amplitude': 0.7, 'offset': 0.1, 'temporal_frequency': 1.2, 'dynamics': dynamics,
           'mass': [0.5], 'damping': [5.0], 'stiffness': [10.0],
           'joint_velocity_limit': 100.0}
    cfg.update(extra)
    return build_controller(cfg)


@pytest.mark.parametrize('dynamics', ['dmp', 'admittance'])
def test_no_external_torque_gives_open_loop_serpenoid(dynamics):
    ctl = _controller(dynamics)
    ctl.e[:] = [0.05, -0.2, 0.1]     # start off the nominal shape
    dt = 0.005
    for k in range(1, 1601):
        out = ctl.step(dt, np.zeros(18))
    t = 1600 * dt
    assert np.allclose(out.desired, out.nominal, atol=1e-4)
    open_loop = 0.1 + 0.7 * np.sin(1.5 * S - 1.2 * t)
    assert np.allclose(out.command[::2], open_loop, atol=1e-3)
    assert np.allclose(out.command[1::2], 0.0)


def test_constant_torque_gives_predicted_steady_state_admittance():
    ctl = _controller('admittance', temporal_frequency=0.0)
    rng = np.random.default_rng(3)
    effort = rng.normal(scale=0.5, size=18)
    for _ in range(4000):
        out = ctl.step(0.005, effort)
    jac = ctl.shape.jacobian(out.desired, out.phase)
    tau = -effort[::2]                       # effort_sign = -1
    k_prime = jac.T @ (10.0 * jac)
    expected = np.linalg.solve(k_prime, jac.T @ tau)
    assert np.allclose(out.desired - out.nominal, expected, atol=1e-6)
    assert np.allclose(out.external_force, jac.T @ tau)


def test_constant_torque_gives_predicted_steady_state_dmp():
    ctl = _controller('dmp', temporal_frequency=0.0, compliant_parameters=['A1', 'A2'])
    effort = np.full(18, 0.3)
    for _ in range(4000):
        out = ctl.step(0.005, effort)
    force = ctl.shape.basis.T @ (-effort[::2])
    expected = np.array([0.0, force[1] / 10.0, force[2] / 10.0])   # kappa not compliant
    assert np.allclose(out.desired - out.nominal, expected, atol=1e-6)


def test_eq9_is_the_projection_of_eq2_for_a_fixed_basis():
    # With a fixed linear basis, theta_d - theta_0 = J e obeys eq. (2) projected on J.
    jg = ShapeGains(np.linspace(0.5, 1.0, 9), np.linspace(2.0, 4.0, 9), np.linspace(5, 15, 9))
    dyn = ShapeSpaceAdmittance(jg)
    jac = Serpenoid(S, 1.5).basis
    m, b, k = dyn.matrices(jac)
    assert np.allclose(m, jac.T @ np.diag(jg.mass) @ jac)
    assert np.allclose(b, jac.T @ np.diag(jg.damping) @ jac)
    assert np.allclose(k, jac.T @ np.diag(jg.stiffness) @ jac)


@pytest.mark.parametrize('dt', [1e-4, 1e-3, 1e-2, 0.1])
@pytest.mark.parametrize('gains', [(1e-3, 0.0, 1e4), (10.0, 1e3, 1e-3), (1.0, 0.0, 0.0)])
def test_integrator_stays_bounded(dt, gains):
    dmp = ShapeSpaceDMP(ShapeGains.uniform(3, *gains))
    e, v = np.array([1.0, -1.0, 0.5]), np.zeros(3)
    energy0 = None
    for _ in range(2000):
        e, v = dmp.step(e, v, np.zeros(3), dt)
        energy = 0.5 * gains[0] * v @ v + 0.5 * gains[2] * e @ e
        energy0 = energy if energy0 is None else energy0
        assert np.all(np.isfinite(e)) and energy <= energy0 * (1 + 1e-9) + 1e-12


def test_non_finite_effort_never_reaches_the_command():
    ctl = _controller()
    ctl.step(0.005, np.zeros(18))
    bad = np.zeros(18)
    bad[4] = np.nan
    out = ctl.step(0.005, bad)
    assert np.all(np.isfinite(out.command))
    assert ctl.rejected_commands == 1
    out = ctl.step(0.005, np.zeros(18))
    assert np.all(np.isfinite(out.command)) and np.all(np.isfinite(ctl.e))


def test_command_limits_hold():
    ctl = _controller(joint_position_limit=0.3, joint_velocity_limit=1.0)
    ctl.start_from(np.zeros(18))
    prev = np.zeros(18)
    for _ in range(500):
        out = ctl.step(0.01, np.full(18, -50.0))
        assert np.all(np.abs(out.command) <= 0.3 + 1e-12)
        assert np.all(np.abs(out.command - prev) <= 1.0 * 0.01 + 1e-12)
        prev = out.command


def test_gait_goal_ramps_without_command_jump():
    ctl = _controller(temporal_frequency=1.0, ramp_amplitude_rate=0.2,
                      ramp_temporal_frequency_rate=0.5)
    prev = ctl.step(0.005, np.zeros(18)).command
    ctl.set_goal(GaitParameters(0.0, 0.3, 1.5, 2.0))
    worst = 0.0
    for _ in range(2000):
        out = ctl.step(0.005, np.zeros(18))
        worst = max(worst, np.max(np.abs(out.command - prev)))
        prev = out.command
    assert ctl.gait.current == GaitParameters(0.0, 0.3, 1.5, 2.0)
    # The open-loop wave moves at most (A omega + ramps) * dt per step; no jump on top.
    assert worst < (0.7 * 2.0 + 0.2 + 0.1) * 0.005 * 1.5


@pytest.mark.parametrize('bad, parameter', [
    ({'shape_family': 'nope'}, 'shape_family'),
    ({'stiffness': [1.0, 2.0]}, 'stiffness'),
    ({'mass': [0.0]}, 'mass'),
    ({'compliant_parameters': ['A9']}, 'compliant_parameters'),
    ({'dynamics': 'magic'}, 'dynamics'),
    ({'joint_names': ['a']}, 'joint_names'),
    ({'friction_offset': [1.0, 2.0]}, 'friction_offset'),
    ({'not_a_key': 1}, 'not_a_key'),
])
def test_misconfiguration_names_the_parameter(bad, parameter):
    with pytest.raises(ConfigError) as err:
        build_controller(bad)
    assert err.value.parameter == parameter
    assert parameter in str(err.value)


def test_controller_needs_matching_joint_count():
    shape = Serpenoid(S, 1.5)
    with pytest.raises(ValueError):
        ShapeController(shape, ShapeSpaceDMP(ShapeGains.uniform(3, 1, 1, 1)),
                        ShapeForcing(3), NominalGait(), 18, active_joints=range(8))
