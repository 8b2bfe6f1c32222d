"""Shape controllers with activation windows: shape passing, continuity, steady states,
composable forcing for every family, and the nominal adaptation hook."""

import math

import numpy as np
import pytest

from shape_compliance.control.adaptation import NominalAdaptation
from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.shapes import body_arc_length
from shape_compliance.shapes.learned import fit_learned_basis

S = body_arc_length(18)[::2]
THREE = {'shape_family': 'windows', 'window_layout': 'peaks', 'window_count': 3,
         'window_travel': True, 'amplitude': 1.0, 'temporal_frequency': 1.0,
         'joint_velocity_limit': 100.0}


def _run_to(ctl, phase, dt, effort=None):
    out = None
    while ctl.gait.phase + 1e-12 < phase:
        out = ctl.step(min(dt, phase - ctl.gait.phase), effort)
    return out


def test_dent_in_window_one_is_passed_to_windows_two_and_three():
    # No spring (K = 0): a dent stays where the windows carry it.
    ctl = build_controller(dict(THREE, mass=[1.0], damping=[5.0], stiffness=[0.0]))
    effort = np.zeros(18)
    effort[[0, 2, 4]] = -2.0 / ctl.effort_sign     # push window 1's bend in
    for _ in range(40):
        ctl.step(0.005, effort)
    _run_to(ctl, 0.5, 0.005)
    dent = ctl.sigma_d - ctl.sigma_0
    assert dent[0] < -0.05 and abs(dent[1]) < 0.02 * abs(dent[0])
    before = _run_to(ctl, math.pi - 0.01, 0.005)
    after = _run_to(ctl, math.pi + 0.01, 0.005)
    assert before.desired[1] - before.nominal[1] == pytest.approx(dent[1], abs=1e-3)
    assert after.desired[1] - after.nominal[1] == pytest.approx(before.desired[0] - 1.0,
                                                                abs=1e-3)
    before = _run_to(ctl, 2 * math.pi - 0.01, 0.005)
    after = _run_to(ctl, 2 * math.pi + 0.01, 0.005)
    assert after.desired[2] - 1.0 == pytest.approx(before.desired[1] - 1.0, abs=1e-3)
    assert after.desired[2] - 1.0 < 0.5 * dent[0]


@pytest.mark.parametrize('layout,count,width', [('peaks', 3, math.pi / 6),
                                                ('peaks_and_zeros', 6, math.pi / 6),
                                                ('joints', 9, 2 * math.pi / 17)])
def test_command_is_continuous_across_recirculation(layout, count, width):
    ctl = build_controller(dict(THREE, window_layout=layout, window_count=count,
                                window_width=width, mass=[1.0], damping=[6.3],
                                stiffness=[10.0]))
    rng = np.random.default_rng(1)
    effort = np.zeros(18)
    effort[::2] = rng.normal(scale=2.0, size=9)
    wrap = 1.5 * ctl.shape.spacing
    _run_to(ctl, wrap - 2e-4, 0.005, effort)
    dt = 1e-5
    previous = ctl.step(dt, effort).command.copy()
    jumps = []
    for _ in range(40):                              # across the recirculation
        command = ctl.step(dt, effort).command
        jumps.append(np.max(np.abs(command - previous)))
        previous = command.copy()
    assert ctl.gait.phase > wrap
    assert max(jumps) < 1e-4                         # ~ |theta_dot| dt, no jump


def test_reset_mid_run_starts_on_the_nominal_windows():
    ctl = build_controller(dict(THREE, mass=[1.0], damping=[6.3], stiffness=[10.0]))
    _run_to(ctl, 10.0, 0.01, _constant_effort())
    ctl.reset()
    nominal = ctl.nominal_command()[::2]
    phase = ctl.gait.phase
    fresh = build_controller(dict(THREE))
    assert np.allclose(nominal, fresh.shape.evaluate(np.ones(3), phase), atol=1e-12)
    first = ctl.step(0.001, None).command[::2]
    assert np.max(np.abs(first - nominal)) < 0.01


def test_without_ghosts_the_command_jumps():
    ctl = build_controller(dict(THREE, window_ghosts=False, joint_velocity_limit=1e4))
    _run_to(ctl, math.pi - 1e-5, 0.005)
    a = ctl.step(1e-5, None).command.copy()
    b = ctl.step(1e-5, None).command
    assert np.max(np.abs(b - a)) > 0.05


def _constant_effort(seed=3):
    effort = np.zeros(18)
    effort[::2] = np.random.default_rng(seed).normal(scale=1.5, size=9)
    return effort


def test_dmp_steady_state_is_inverse_stiffness_times_shape_force():
    ctl = build_controller({'shape_family': 'windows',
                            'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
                            'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3],
                            'stiffness': [10.0, 20.0, 5.0], 'joint_velocity_limit': 100.0})
    effort = _constant_effort()
    for _ in range(4000):
        out = ctl.step(0.005, effort)
    jac = ctl.shape.jacobian(out.desired, out.phase)
    expected = jac.T @ (ctl.effort_sign * effort[::2]) / np.array([10.0, 20.0, 5.0])
    assert np.allclose(out.desired - out.nominal, expected, atol=1e-8)
    assert np.allclose(ctl.dynamics.steady_state(out.external_force), expected, atol=1e-8)


@pytest.mark.parametrize('travel', [False, True])
def test_admittance_steady_state_is_inverse_projected_stiffness(travel):
    """For a basis at rest (omega = 0) eq. (9) settles at K'^-1 J^T tau."""
    stiffness = np.linspace(8.0, 16.0, 9)
    ctl = build_controller(dict(THREE, window_travel=travel, temporal_frequency=0.0,
                                dynamics='admittance', mass=[0.5], damping=[5.0],
                                stiffness=stiffness.tolist()))
    effort = _constant_effort(4)
    for _ in range(4000):
        out = ctl.step(0.005, effort)
    jac = ctl.shape.jacobian(out.desired, out.phase)
    k_prime = jac.T @ (stiffness[:, None] * jac)
    expected = np.linalg.solve(k_prime, jac.T @ (ctl.effort_sign * effort[::2]))
    assert np.allclose(out.desired - out.nominal, expected, atol=1e-8)


def _learned_file(tmp_path):
    phases = np.linspace(0, 4 * np.pi, 200)
    angles = 0.8 * np.sin(1.5 * S[None, :] - phases[:, None])
    path = str(tmp_path / 'learned.npz')
    fit_learned_basis(angles, 2, phases, 1).save(path)
    return path


FAMILIES = {
    'serpenoid': {'shape_family': 'serpenoid'},
    'windows': dict(THREE),
    'torsional_windows': {'shape_family': 'torsional_windows', 'shape_joints': 'all',
                          'window_travel': True, 'temporal_frequency': 1.0},
    'hexapod_legs': {'shape_family': 'hexapod_legs',
                     'active_joints': [1, 2, 4, 5, 7, 8, 10, 11, 13, 14, 16, 17]},
    'learned': {'shape_family': 'learned'},
}


@pytest.mark.parametrize('family', sorted(FAMILIES))
@pytest.mark.parametrize('sign', [1.0, -1.0])
def test_forcing_composes_with_every_family(family, sign, tmp_path):
    cfg = dict(FAMILIES[family], compliance_sign=sign, joint_velocity_limit=100.0)
    if family == 'learned':
        cfg['learned_basis_file'] = _learned_file(tmp_path)
    probe = build_controller(cfg)
    p = probe.shape.n_params
    rng = np.random.default_rng(6)
    offset, gravity = rng.normal(size=p), rng.normal(size=p)
    compliant = list(probe.shape.names[::2])
    ctl = build_controller(dict(cfg, friction_offset=offset.tolist(),
                                gravity_feedforward=gravity.tolist(),
                                compliant_parameters=compliant))
    mask = np.array([n in compliant for n in ctl.shape.names], float)
    effort = rng.normal(size=18)
    for _ in range(5):
        sigma_d = ctl.sigma_d.copy()        # J of a nonlinear family is taken here
        out = ctl.step(0.01, effort)
    jac = ctl.shape.jacobian(sigma_d, out.phase)
    measured = jac.T @ (ctl.effort_sign * effort[ctl.active])
    assert np.allclose(out.external_force, measured, atol=1e-12)
    assert np.allclose(out.shape_force, mask * (sign * measured - offset + gravity), atol=1e-12)
    assert np.allclose((out.desired - out.nominal)[mask == 0], 0.0)


def test_adaptation_is_off_by_default_and_moves_the_nominal_slowly():
    cfg = {'shape_family': 'windows', 'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
           'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
           'joint_velocity_limit': 100.0}
    effort = _constant_effort(8)
    plain = build_controller(cfg)
    assert plain.adaptation is None
    ctl = build_controller(cfg)
    ctl.adaptation = NominalAdaptation.for_dynamics(ctl.dynamics, time_constant=10.0,
                                                    max_deviation=0.05)
    for _ in range(200):                                  # 1 s: barely adapted
        a, b = plain.step(0.005, effort), ctl.step(0.005, effort)
    target = b.shape_force / 10.0
    assert np.all(np.abs(b.nominal - a.nominal) <= 0.11 * np.abs(target) + 1e-12)
    for _ in range(20000):                                # 100 s: at the bound or the target
        b = ctl.step(0.005, effort)
    expected = np.clip(b.shape_force / 10.0, -0.05, 0.05)
    assert np.allclose(b.nominal - a.nominal, expected, atol=1e-3)
    assert np.max(np.abs(b.nominal - a.nominal)) <= 0.05 + 1e-12
    with pytest.raises(ValueError):
        NominalAdaptation(10.0, time_constant=5.0, n_params=3)


def test_one_non_finite_effort_does_not_stop_an_adapting_controller_for_good():
    cfg = {'shape_family': 'windows', 'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
           'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
           'joint_velocity_limit': 100.0, 'adaptation_time_constant': 10.0}
    ctl = build_controller(cfg)
    effort = _constant_effort(8)
    for _ in range(100):
        ctl.step(0.005, effort)
    before = ctl.adaptation.offset.copy()
    bad = effort.copy()
    bad[:] = math.nan
    ctl.step(0.005, bad)
    refused = ctl.rejected_commands
    assert np.array_equal(ctl.adaptation.offset, before)
    for _ in range(100):
        out = ctl.step(0.005, effort)
    assert ctl.rejected_commands == refused
    assert np.all(np.isfinite(out.command)) and np.all(np.isfinite(ctl.adaptation.offset))


@pytest.mark.parametrize('family', ['windows', 'cpg_force'])
def test_live_swap_of_dynamics_forcing_and_limits(family):
    """The node tunes gains and limits by swapping these objects; the hot path follows."""
    cfg = {'shape_family': family, 'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
           'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
           'joint_velocity_limit': 100.0}
    if family == 'cpg_force':
        del cfg['window_centers']
    ctl = build_controller(cfg)
    effort = _constant_effort(9)
    for _ in range(3000):
        out = ctl.step(0.005, effort)
    soft = out.desired - out.nominal
    stiff = build_controller(dict(cfg, stiffness=[20.0], sigma_upper=[1.0 + 0.25 * soft.max()]))
    ctl.dynamics, ctl.forcing, ctl.limits = stiff.dynamics, stiff.forcing, stiff.limits
    for _ in range(3000):
        out = ctl.step(0.005, effort)
    hard = out.desired - out.nominal
    assert np.allclose(hard, np.minimum(soft / 2.0, 0.25 * soft.max()), atol=1e-6)


def test_adaptation_from_parameters():
    cfg = {'shape_family': 'windows', 'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
           'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
           'adaptation_time_constant': 20.0, 'adaptation_max_deviation': 0.05}
    ctl = build_controller(cfg)
    assert ctl.adaptation.time_constant == 20.0
    assert np.allclose(ctl.adaptation.max_deviation, 0.05)
    for bad, key in (({'adaptation_time_constant': 5.0}, 'adaptation_time_constant'),
                     ({'adaptation_max_deviation': -1.0}, 'adaptation_max_deviation'),
                     ({'dynamics': 'admittance', 'mass': [0.1], 'damping': [1.0],
                       'stiffness': [1.0]}, 'adaptation_time_constant')):
        with pytest.raises(ConfigError) as err:
            build_controller(dict(cfg, **bad))
        assert err.value.parameter == key


def test_live_stiffness_change_reaches_the_adaptation():
    from shape_compliance.control.tuning import TuningRamp
    cfg = {'shape_family': 'windows', 'window_centers': [math.pi / 3, math.pi, 5 * math.pi / 3],
           'amplitude': 1.0, 'mass': [1.0], 'damping': [6.3], 'stiffness': [10.0],
           'adaptation_time_constant': 20.0}
    ctl = build_controller(cfg)
    effort = _constant_effort(8)
    for _ in range(100):
        ctl.step(0.005, effort)
    delta = ctl.adaptation.delta.copy()
    ramp = TuningRamp(ctl, build_controller(dict(cfg, stiffness=[20.0])), 0.1)
    assert np.allclose(ctl.adaptation.compliance, 0.1)
    while not ramp.step(0.005):
        pass
    # K^-1 F now uses the new stiffness; what was adapted so far is kept.
    assert np.allclose(ctl.adaptation.compliance, 1.0 / 20.0)
    assert np.allclose(ctl.adaptation.delta, delta)
