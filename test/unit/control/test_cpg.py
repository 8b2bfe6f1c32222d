"""CPG baselines of Section VI: convergence to the wave and the forced amplitude dynamics."""

import math

import numpy as np
import pytest

from shape_compliance.control.controller import ControlOutput
from shape_compliance.control.cpg import CPGController
from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.gait import GaitParameters
from shape_compliance.shapes import body_arc_length

S = body_arc_length(18)[::2]
WAVE = {'amplitude': 0.9, 'spatial_frequency': 1.5, 'temporal_frequency': 1.0,
        'joint_velocity_limit': 100.0}
GAINS = {'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0]}


def _cpg(family='cpg', **extra):
    cfg = dict(WAVE, shape_family=family, **extra)
    if family == 'cpg_force':
        cfg.update(GAINS)
    return build_controller(cfg)


def test_interface_matches_the_shape_controller():
    ctl = _cpg()
    assert isinstance(ctl, CPGController)
    assert ctl.names == ctl.shape.names == tuple(f'r{i}' for i in range(1, 10))
    assert ctl.shape.n_params == 9 and ctl.shape.n_windows == 9
    out = ctl.step(0.01, np.zeros(18))
    assert isinstance(out, ControlOutput)
    assert out.command.shape == (18,) and np.allclose(out.command[1::2], 0.0)
    assert ctl.rejected_commands == 0
    # Reset puts the oscillators on the nominal wave at the gait's phase.
    ctl.reset()
    assert np.allclose(ctl.nominal_command()[::2],
                       0.9 * np.sin(1.5 * S - ctl.gait.phase), atol=1e-12)
    ctl.start_from(np.zeros(18))
    ctl.set_goal(GaitParameters(amplitude=0.5, spatial_frequency=1.5, temporal_frequency=1.0))
    for _ in range(400):
        out = ctl.step(0.01, np.zeros(18))
    assert np.allclose(out.nominal, 0.5) and np.allclose(out.desired, 0.5, atol=1e-3)


@pytest.mark.parametrize('seed', range(4))
def test_converges_from_random_states_to_the_wave(seed):
    rng = np.random.default_rng(seed)
    ctl = _cpg()
    ctl.set_state(rng.uniform(0, 2 * np.pi, 9), rng.uniform(0.0, 1.5, 9), rng.normal(size=9))
    dt = 0.01
    for _ in range(3000):
        out = ctl.step(dt, None)
    assert np.max(np.abs(ctl.phase_errors())) < 1e-3       # lag eta * delta_s between neighbours
    assert np.allclose(out.desired, 0.9, atol=1e-4)
    # The output is the travelling wave A sin(eta s - omega t + c) for a common c ...
    theta = out.command[::2]
    # (on the wave phi_i = omega t - eta s_i + pi + c: r sin(phi_i) = r sin(eta s_i - omega t - c))
    c = ctl.phases[0] - math.pi + 1.5 * S[0] - ctl.gait.phase
    assert np.allclose(theta, 0.9 * np.sin(1.5 * S - ctl.gait.phase - c), atol=2e-3)
    # ... at the common frequency omega.
    before = ctl.phases.copy()
    ctl.step(dt, None)
    assert np.allclose((ctl.phases - before) / dt, 1.0, atol=1e-3)


def test_plain_cpg_ignores_torques():
    ctl = _cpg()
    effort = np.full(18, 3.0)
    for _ in range(200):
        out = ctl.step(0.01, effort)
    assert np.allclose(out.desired, 0.9) and np.allclose(out.shape_force, 0.0)
    assert np.any(out.external_force != 0.0)              # still measured, for the record


def test_plain_amplitude_dynamics_are_critically_damped_with_rate_a():
    ctl = _cpg(cpg_amplitude_rate=6.32)
    ctl.set_state(amplitudes=np.full(9, 0.4))
    out = [ctl.step(0.001, None).desired[0] for _ in range(3000)]
    a = 6.32
    t = 0.001 * np.arange(1, 3001)
    expected = 0.9 - 0.5 * (1 + a / 2 * t) * np.exp(-a / 2 * t)
    assert np.allclose(out, expected, atol=5e-3)


def test_forced_cpg_equals_nine_window_dmp_with_windows_fixed():
    """Same M, B, K and the same amplitude force: with the windows held at the joints
    (omega = 0, narrow windows) the CPG's amplitudes follow the nine-window DMP's."""
    cfg = dict(WAVE, temporal_frequency=0.0, **GAINS)
    cpg = build_controller(dict(cfg, shape_family='cpg_force'))
    windows = build_controller(dict(cfg, shape_family='windows', window_layout='joints',
                                    window_width=0.12, window_travel=True))
    rng = np.random.default_rng(5)
    effort = np.zeros(18)
    effort[::2] = rng.normal(scale=2.0, size=9)
    for k in range(600):
        push = effort if k < 400 else np.zeros(18)
        a = cpg.step(0.005, push)
        b = windows.step(0.005, push)
        assert np.allclose(a.shape_force, b.shape_force, atol=1e-5)
        assert np.allclose(a.desired, b.desired, atol=1e-5)
    assert np.max(np.abs(a.desired - 0.9)) > 0.01          # it did move (and relaxes back)


def test_forced_cpg_amplitude_force_is_sin_phi_times_own_torque():
    ctl = _cpg('cpg_force', friction_offset=[0.1])
    effort = np.zeros(18)
    effort[4] = 2.0                                        # the third oscillator's joint
    out = ctl.step(0.01, effort)
    expected = np.zeros(9)
    expected[2] = np.sin(ctl.phases[2]) * (-2.0)           # effort_sign = -1
    assert np.allclose(out.external_force, expected)
    assert np.allclose(out.shape_force, expected - 0.1)


def test_forced_cpg_responds_like_nine_windows_while_travelling():
    """omega = 1: the same push moves both controllers' amplitudes the same way."""
    cpg = _cpg('cpg_force')
    windows = build_controller(dict(WAVE, shape_family='windows', window_layout='joints',
                                    window_width=2 * math.pi / 17, window_travel=True,
                                    **GAINS))
    effort = np.zeros(18)
    effort[::2] = 2.0 * np.sign(np.sin(1.5 * S))            # pushes against the bend
    for _ in range(60):
        a = cpg.step(0.005, effort)
        b = windows.step(0.005, effort)
    da, db = a.desired - a.nominal, b.desired - b.nominal
    inside = np.abs(np.sin(1.5 * S)) > 0.5
    assert np.all(np.sign(da[inside]) == np.sign(db[inside]))
    assert np.all(np.abs(da[inside]) > 0.3 * np.abs(db[inside]))
    assert np.all(np.abs(da[inside]) < 3.0 * np.abs(db[inside]))


def test_config_errors():
    with pytest.raises(ConfigError) as info:
        _cpg(cpg_coupling=0.0)
    assert info.value.parameter == 'cpg_coupling'
    with pytest.raises(ConfigError) as info:
        _cpg(cpg_amplitude_rate=-1.0)
    assert info.value.parameter == 'cpg_amplitude_rate'
    with pytest.raises(ConfigError) as info:
        _cpg('cpg_force', dynamics='admittance')
    assert info.value.parameter == 'dynamics'
    with pytest.raises(ConfigError) as info:
        _cpg('cpg_force', compliant_parameters=['A1'])
    assert info.value.parameter == 'compliant_parameters'


def test_non_finite_command_is_rejected():
    ctl = _cpg()
    ctl.step(0.01, None)
    ctl.set_state(amplitudes=np.full(9, np.nan))
    out = ctl.step(0.01, None)
    assert ctl.rejected_commands == 1 and np.all(np.isfinite(out.command))
