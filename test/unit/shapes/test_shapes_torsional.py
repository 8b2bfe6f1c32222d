"""Torsional activation windows (eqs. 17-18) over all joints of the snake."""

import math

import numpy as np
import pytest

from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.gait import GaitParameters
from shape_compliance.shapes import body_arc_length
from shape_compliance.shapes.windows import ActivationWindows, TorsionalWindows

S = body_arc_length(18)
CENTERS = [math.pi / 3, math.pi, 5 * math.pi / 3]
PSI = math.pi / 6


def _pair(travel=False):
    gait = GaitParameters(amplitude=1.0, window_amplitudes=(1.0, 0.7, 1.3))
    tors = TorsionalWindows(S, CENTERS, PSI, 1.5, travel, 2 * math.pi / 3)
    tors.configure(gait)
    tors.reset()
    # The planar windows over the same arc length, as the reference in each plane.
    planar = ActivationWindows(S, CENTERS, PSI, 1.5, travel, 2 * math.pi / 3)
    planar.configure(gait)
    planar.reset()
    return tors, planar, np.array(gait.window_amplitudes)


@pytest.mark.parametrize('travel', [False, True])
def test_zero_twist_is_the_planar_wave(travel):
    tors, planar, amps = _pair(travel)
    for phase in (0.0, 0.8, 2.5):
        theta = tors.evaluate(np.zeros(3), phase)
        assert np.allclose(theta[1::2], 0.0)                   # even joints (1-based) at zero
        assert np.allclose(theta[0::2], planar.evaluate(amps, phase)[0::2], atol=1e-12)


def test_quarter_turn_moves_the_wave_into_the_other_plane():
    tors, planar, amps = _pair()
    theta = tors.evaluate(np.full(3, math.pi / 2), 0.4)
    assert np.allclose(theta[0::2], 0.0, atol=1e-12)
    assert np.allclose(theta[1::2], planar.evaluate(amps, 0.4)[1::2], atol=1e-12)


def test_one_window_twists_alone():
    tors, planar, amps = _pair()
    theta = tors.evaluate(np.array([0.0, 0.6, 0.0]), 0.0)
    near_2 = np.abs(S - math.pi) < 0.5
    far = np.abs(S - math.pi) > 2.0
    assert np.all(np.abs(theta[1::2][near_2[1::2]]) > 0.1)   # twisted out of plane in window 2
    assert np.allclose(theta[1::2][far[1::2]], 0.0, atol=1e-3)


def test_torsional_is_nonlinear_and_needs_the_dmp():
    assert not TorsionalWindows.linear
    cfg = {'shape_family': 'torsional_windows', 'shape_joints': 'all',
           'window_centers': CENTERS, 'dynamics': 'admittance'}
    with pytest.raises(ConfigError) as info:
        build_controller(cfg)
    assert info.value.parameter == 'dynamics'
    cfg['dynamics'] = 'dmp'
    ctl = build_controller(cfg)
    assert ctl.shape.names == ('phi1', 'phi2', 'phi3')
    assert np.allclose(ctl.sigma_0, 0.0)


def test_torsional_dmp_steady_state_is_a_fixed_point():
    """M e_dd + B e_d + K e = J(sigma)^T tau at rest: K e = J(sigma_ss)^T tau_ext."""
    cfg = {'shape_family': 'torsional_windows', 'shape_joints': 'all',
           'window_centers': CENTERS, 'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3],
           'stiffness': [10.0], 'joint_velocity_limit': 100.0}
    ctl = build_controller(cfg)
    effort = np.random.default_rng(2).normal(scale=1.5, size=18)
    for _ in range(3000):
        out = ctl.step(0.005, effort)
    jac = ctl.shape.jacobian(out.desired, out.phase)
    tau_ext = ctl.effort_sign * effort
    assert np.allclose(10.0 * (out.desired - out.nominal), jac.T @ tau_ext, atol=1e-6)
    assert np.max(np.abs(out.desired)) > 0.05


def test_twist_count_checked():
    with pytest.raises(ValueError):
        TorsionalWindows(S, CENTERS, PSI, twists=[0.0, 0.0])
    cfg = {'shape_family': 'torsional_windows', 'shape_joints': 'all',
           'window_centers': CENTERS, 'window_twists': [0.1]}
    with pytest.raises(ConfigError) as info:
        build_controller(cfg)
    assert info.value.parameter == 'window_twists'
