"""A linear shape basis learned from recorded joint angles."""

import numpy as np
import pytest

from shape_compliance.control.factory import build_controller, ConfigError
from shape_compliance.shapes import body_arc_length
from shape_compliance.shapes.learned import fit_learned_basis, LearnedBasis, load_learned_basis

S = body_arc_length(18)[::2]


def _recording(n=400):
    phases = np.linspace(0.0, 6 * np.pi, n)
    angles = 0.1 + 0.8 * np.sin(1.5 * S[None, :] - phases[:, None])
    return angles, phases


def test_pca_of_a_serpenoid_recording_is_exact_with_two_components():
    angles, phases = _recording()
    basis = fit_learned_basis(angles, 2, phases, harmonics=1)
    assert basis.linear and basis.n_params == 2 and basis.n_joints == 9
    assert np.allclose(basis.components @ basis.components.T, np.eye(2), atol=1e-12)
    for phase, theta in zip(phases[::37], angles[::37]):
        assert np.allclose(basis.evaluate(basis.nominal(None, phase), phase), theta, atol=1e-9)


def test_without_phases_the_nominal_is_the_mean():
    angles, _ = _recording()
    basis = fit_learned_basis(angles, 2)
    assert np.allclose(basis.nominal(None, 1.0), 0.0)
    assert np.allclose(basis.evaluate(np.zeros(2), 0.0), angles.mean(axis=0))


def test_save_load_and_factory(tmp_path):
    angles, phases = _recording()
    basis = fit_learned_basis(angles, 2, phases, harmonics=1)
    path = str(tmp_path / 'basis.npz')
    basis.save(path)
    again = load_learned_basis(path)
    assert np.allclose(again.components, basis.components)
    ctl = build_controller({'shape_family': 'learned', 'learned_basis_file': path,
                            'temporal_frequency': 1.0, 'dynamics': 'admittance',
                            'mass': [0.5], 'damping': [5.0], 'stiffness': [10.0],
                            'joint_position_limit': 1.57})
    out = ctl.step(0.01, np.zeros(18))
    assert np.allclose(out.command[::2], 0.1 + 0.8 * np.sin(1.5 * S - out.phase), atol=1e-9)
    # Constant-only nominal scores and arrays straight from a recording also load.
    np.savez(str(tmp_path / 'flat.npz'), components=basis.components, mean=basis.mean)
    assert np.allclose(load_learned_basis(str(tmp_path / 'flat.npz')).nominal(None, 2.0), 0)


def test_bad_files_are_config_errors(tmp_path):
    with pytest.raises(ConfigError) as info:
        build_controller({'shape_family': 'learned'})
    assert info.value.parameter == 'learned_basis_file'
    np.savez(str(tmp_path / 'small.npz'), components=np.eye(4), mean=np.zeros(4))
    with pytest.raises(ConfigError) as info:
        build_controller({'shape_family': 'learned',
                          'learned_basis_file': str(tmp_path / 'small.npz')})
    assert info.value.parameter == 'learned_basis_file'
    with pytest.raises(ConfigError):
        build_controller({'shape_family': 'learned',
                          'learned_basis_file': str(tmp_path / 'missing.npz')})


def test_validation():
    with pytest.raises(ValueError):
        LearnedBasis(np.eye(3), np.zeros(2))
    with pytest.raises(ValueError):
        LearnedBasis(np.eye(3), np.zeros(3), np.zeros((3, 2)))
    with pytest.raises(ValueError):
        fit_learned_basis(np.zeros((5, 3)), 4)
