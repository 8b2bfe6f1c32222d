"""The paper's experiment configurations (config/fig5 ... fig10) load and run."""

import pathlib

import numpy as np
import pytest

from shape_compliance.experiments.controlled import serpenoid_deviation
from shape_compliance.control.factory import build_controller, DEFAULTS
from shape_compliance.params.files import read_parameter_file

CONFIG = pathlib.Path(__file__).resolve().parents[3] / 'config' / 'controllers'
FILES = {
    'fig5_windows.yaml': ('windows', 3),
    'fig6_torsional.yaml': ('torsional_windows', 3),
    'fig7_torsional_rocks.yaml': ('torsional_windows', 3),
    'fig9_hexapod.yaml': ('hexapod_legs', 6),
    'fig10_single_amplitude.yaml': ('serpenoid', 3),
    'fig10_single_amplitude_a.yaml': ('windows', 1),
    'fig10_three_windows.yaml': ('windows', 3),
    'fig10_three_windows_pulses.yaml': ('windows', 3),
    'fig10_six_windows.yaml': ('windows', 6),
    'fig10_nine_windows.yaml': ('windows', 9),
    'fig10_cpg.yaml': ('cpg', 9),
    'fig10_cpg_force.yaml': ('cpg_force', 9),
    'fig10_cpg_force_windows.yaml': ('windows', 9),
}
#: The named variants of Fig. 10 that do not play the nominal gait.
OFF_GAIT = ('fig10_three_windows_pulses.yaml',)


def _parameters(name):
    return read_parameter_file(CONFIG / name)


@pytest.mark.parametrize('name', sorted(FILES))
def test_config_loads_and_runs(name):
    params = _parameters(name)
    assert set(params) <= set(DEFAULTS), set(params) - set(DEFAULTS)
    # ROS parameter files cannot type an empty list: leave such keys out.
    assert all(value != [] for value in params.values())
    family, n_params = FILES[name]
    assert params['shape_family'] == family
    ctl = build_controller(params)
    assert ctl.shape.n_params == n_params
    limit = params['joint_position_limit']
    for _ in range(300):
        out = ctl.step(0.01, np.zeros(18))
        assert np.all(np.isfinite(out.command)) and np.all(np.abs(out.command) <= limit)
    assert ctl.rejected_commands == 0


@pytest.mark.parametrize('name', [n for n in FILES if n.startswith('fig10')])
def test_fig10_controllers_share_the_wave(name):
    """eta = 1.5, A0 = 1, omega = 1 for all; the nominal peak amplitude is A0."""
    params = _parameters(name)
    assert (params['spatial_frequency'], params['amplitude'],
            params['temporal_frequency']) == (1.5, 1.0, 1.0)
    ctl = build_controller(params)
    peak = 0.0
    for _ in range(700):                      # a wave cycle and more, through recirculations
        peak = max(peak, np.max(np.abs(ctl.step(0.01, None).command)))
    assert peak == pytest.approx(1.0, abs=0.03)


@pytest.mark.parametrize('name', [n for n in FILES if n.startswith('fig10')])
def test_fig10_controllers_play_the_serpenoid_within_3_percent(name):
    """One nominal gait: open loop, every joint within 3 % of A0 of A0 sin(eta s - omega t).

    The rule for the windows: psi = half the window spacing, a travelling lattice normalized
    by its sum at a centre (between centres it sums up to 2.8 % less), a static one joint by
    joint. Three windows with Fig. 5's psi = pi / 6 is the named variant that does not.
    """
    deviation = serpenoid_deviation(_parameters(name))
    if name in OFF_GAIT:
        assert deviation > 0.2
    else:
        assert deviation <= 0.03
        # Single amplitude and the CPGs reproduce it exactly, the lattices to their ripple.
        if _parameters(name)['shape_family'] != 'windows' or \
                _parameters(name).get('window_normalize_static'):
            assert deviation < 1e-9


def test_the_paper_cpg_with_force_is_nine_windows_fixed_at_the_joints():
    nine, forced = (_parameters(f'fig10_{n}.yaml') for n in ('nine_windows', 'cpg_force_windows'))
    assert nine['window_travel'] and not forced['window_travel']
    differ = {k for k in set(nine) | set(forced) if nine.get(k) != forced.get(k)}
    assert differ == {'window_travel', 'window_ghosts', 'window_normalize',
                      'window_normalize_static'}


def test_fig10_dmp_gains_match_the_cpg_amplitude_dynamics():
    nine, cpg, forced = (_parameters(f'fig10_{n}.yaml') for n in ('nine_windows', 'cpg',
                                                                  'cpg_force'))
    a = cpg['cpg_amplitude_rate']
    assert (forced['mass'], forced['damping'], forced['stiffness']) == \
        (nine['mass'], nine['damping'], nine['stiffness'])
    assert nine['damping'][0] == pytest.approx(a, rel=0.01)
    assert nine['stiffness'][0] == pytest.approx(a * a / 4, rel=0.01)


@pytest.mark.parametrize('name', ['fig9_hexapod.yaml',
                                  'fig10_nine_windows.yaml',
                                  'fig10_cpg_force.yaml'])
def test_compliance_disabled_holds_the_nominal_shape_and_still_measures(name):
    params = dict(_parameters(name), compliance_enabled=False)
    rigid, compliant = build_controller(params), build_controller(_parameters(name))
    tau = np.linspace(-1.0, 1.0, 18)
    for _ in range(200):
        out = rigid.step(0.01, tau)
        moved = compliant.step(0.01, tau)
    # F_sigma = 0 (F_g and F_offset included), so sigma_d = sigma_0; J^T tau is reported.
    assert np.allclose(out.shape_force, 0.0)
    assert np.allclose(out.desired, out.nominal)
    assert np.allclose(out.external_force, moved.external_force)
    assert np.abs(out.external_force).max() > 0.01
    assert not np.allclose(moved.desired, moved.nominal)
