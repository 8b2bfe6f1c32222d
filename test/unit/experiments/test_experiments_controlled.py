"""Fig. 10 as a controlled comparison: compliance per controller, matching, twins, flips."""

import numpy as np
import pytest

from shape_compliance.experiments import controlled
from shape_compliance.experiments.figures import fig10
from shape_compliance.experiments.configs import controller_dict, experiment_config
from shape_compliance.experiments.trace import Trace
from shape_compliance.shapes import body_arc_length

FORCE_DRIVEN = ('fig10_single_amplitude', 'fig10_single_amplitude_a', 'fig10_three_windows',
                'fig10_three_windows_pulses', 'fig10_six_windows', 'fig10_nine_windows',
                'fig10_cpg_force', 'fig10_cpg_force_windows')


def _params(name, **changes):
    params = controller_dict(name, changes)
    params.pop('rate', None)
    return params


def test_flattening_compliance_of_the_oscillator_cpg_is_half_its_inverse_stiffness():
    # J = diag(sin phi_i): each joint flattens sin^2(phi_i) / K, 1 / (2 K) over a period.
    assert controlled.flattening_compliance(_params('fig10_cpg_force')) == \
        pytest.approx(0.05, rel=1e-6)
    assert controlled.flattening_compliance(_params('fig10_cpg')) == 0.0


def test_flattening_compliance_of_one_amplitude_is_the_squared_mean_lever():
    # theta = A sin(eta s - t): J^T sign(theta) = sum |sin|, so each joint flattens
    # |sin_i| sum_k |sin_k| / K; the mean over joints is (sum |sin|)^2 / (n K).
    params = _params('fig10_single_amplitude_a')
    s = body_arc_length(18)[::2]
    t = 2 * np.pi / controlled.SAMPLES * np.arange(1, controlled.SAMPLES + 1)
    lever = np.abs(np.sin(1.5 * s[None, :] - t[:, None])).sum(axis=1)
    expected = float(np.mean(lever ** 2)) / (9 * params['stiffness'][0])
    # The window of psi = 1000 is flat over the body to 1e-6.
    assert controlled.flattening_compliance(params) == pytest.approx(expected, rel=1e-5)
    assert expected == pytest.approx(0.12, abs=0.005)     # the audit


def test_only_the_compliant_parameters_count():
    both = controlled.flattening_compliance(_params('fig10_single_amplitude'))
    one = controlled.flattening_compliance(_params('fig10_single_amplitude',
                                                   compliant_parameters=['A1']))
    rigid = controlled.flattening_compliance(_params('fig10_single_amplitude',
                                                     compliance_enabled=False))
    assert 0.0 < one < both and rigid == 0.0


@pytest.mark.parametrize('name', FORCE_DRIVEN)
def test_matched_compliance_is_the_target_with_the_same_time_constant(name):
    target = controlled.flattening_compliance(_params('fig10_nine_windows'))
    params = _params(name)
    same = controlled.matched(params, target)
    assert controlled.flattening_compliance(same) == pytest.approx(target, rel=1e-9)
    m, b, k = (np.asarray(same[key]) for key in ('mass', 'damping', 'stiffness'))
    m0, b0, k0 = (np.asarray(params[key]) for key in ('mass', 'damping', 'stiffness'))
    assert np.allclose(k / m, k0 / m0) and np.allclose(b / np.sqrt(m * k),
                                                       b0 / np.sqrt(m0 * k0))
    # Matching does not touch the gait.
    assert controlled.serpenoid_deviation(same) == \
        pytest.approx(controlled.serpenoid_deviation(params), abs=1e-12)


def test_the_literal_constants_are_not_matched():
    values = {n: controlled.flattening_compliance(_params(n)) for n in FORCE_DRIVEN}
    # Same M, B, K, compliance from 0.045 (nine windows) to 0.38 (one amplitude in A1, A2).
    assert values['fig10_nine_windows'] == pytest.approx(0.045, abs=0.001)
    assert values['fig10_cpg_force_windows'] == pytest.approx(values['fig10_nine_windows'],
                                                              rel=0.02)
    assert max(values.values()) / min(values.values()) > 5


def test_rigid_twin_changes_compliance_only():
    params = _params('fig10_six_windows', friction_offset=[0.1] * 6, sigma_lower=[0.0])
    twin = controlled.rigid_twin(params)
    assert twin.pop('compliance_enabled') is False
    assert twin == params


def _trace(names, desired, nominal):
    n = len(desired)
    z = np.zeros((n, len(names)))
    return Trace(names=list(names), t=np.arange(n, dtype=float), nominal=np.asarray(nominal),
                 desired=np.asarray(desired), external=z, shape_force=z, phase=np.zeros(n),
                 pose_t=np.zeros(0), positions=np.zeros((0, 0, 3)),
                 orientations=np.zeros((0, 0, 4)))


def test_sign_flips_count_the_turns_against_the_nominal():
    desired = [[1.0, 1.0], [-0.1, 1.0], [-0.2, 0.5], [0.3, -0.1], [-0.1, -0.2]]
    trace = _trace(['A1', 'A2'], desired, np.ones((5, 2)))
    assert controlled.sign_flips(trace) == 3
    # The serpenoid's (A1, A2) are one amplitude: a rotating nominal is no flip.
    t = np.linspace(0, 6, 50)
    nominal = np.stack([np.zeros_like(t), np.cos(t), -np.sin(t)], axis=1)
    serp = _trace(['kappa', 'A1', 'A2'], 0.8 * nominal, nominal)
    assert controlled.sign_flips(serp) == 0
    assert controlled.sign_flips(_trace(['kappa', 'A1', 'A2'], -0.5 * nominal, nominal)) == 0
    flipped = 0.8 * nominal
    flipped[20:30, 1:] *= -1
    assert controlled.sign_flips(_trace(['kappa', 'A1', 'A2'], flipped, nominal)) == 1


def test_the_experiment_runs_each_controller_matched_and_beside_its_rigid_twin():
    cfg = dict(experiment_config('fig10'), amplitude_floor=0.0)
    entries = fig10.controller_entries(cfg)
    names = [fig10.entry_name(e) for e in entries]
    assert names == ['fig10_single_amplitude', 'fig10_single_amplitude_rigid',
                     'fig10_three_windows', 'fig10_three_windows_rigid', 'fig10_six_windows',
                     'fig10_six_windows_rigid', 'fig10_nine_windows', 'fig10_nine_windows_rigid',
                     'fig10_cpg', 'fig10_cpg_force_windows', 'fig10_cpg_force_windows_rigid']
    base = fig10.base_controllers(cfg, entries)
    target = controlled.flattening_compliance(_params('fig10_nine_windows'))
    for e in entries:
        params = base[fig10.entry_name(e)]
        if 'twin_of' in e:
            assert params == controlled.rigid_twin(base[e['twin_of']])
        elif params['shape_family'] != 'cpg':
            assert controlled.flattening_compliance(params) == pytest.approx(target, rel=1e-9)
        if params['shape_family'] == 'windows':
            assert params['sigma_lower'] == [0.0]
    # The twin flies with its controller's F_offset.
    twin = entries[names.index('fig10_six_windows_rigid')]
    assert fig10.with_offset(twin, base['fig10_six_windows_rigid'],
                             {'fig10_six_windows': [0.2] * 6})['friction_offset'] == [0.2] * 6
    assert not fig10.needs_offset(base['fig10_six_windows_rigid'], cfg)
    literal = fig10.base_controllers(dict(cfg, compliance_rule='literal'), entries[:1])
    assert literal['fig10_single_amplitude']['stiffness'] == [10.0]
    assert base['fig10_single_amplitude']['stiffness'][0] == pytest.approx(
        10.0 * controlled.flattening_compliance(_params('fig10_single_amplitude')) / target)
