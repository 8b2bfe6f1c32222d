"""The written interfaces of the core: the Controller protocol, the one command limiter, the
capabilities a shape function declares, and the nominal pose read from a configuration."""

import inspect
from pathlib import Path

import numpy as np
import pytest

from shape_compliance.params.configuration import DEFAULTS
from shape_compliance.control.interface import Controller
from shape_compliance.control.controller import ShapeController
from shape_compliance.control.cpg import CPGController, OscillatorAmplitudes
from shape_compliance.control.factory import build_controller
from shape_compliance.control.families import nominal_joint_positions
from shape_compliance.control.limits import CommandLimiter, CommandLimits
from shape_compliance.params.files import read_parameter_file
from shape_compliance.shapes.base import ShapeFunction
from shape_compliance.shapes.hexapod import HexapodLegs
from shape_compliance.shapes.serpenoid import Serpenoid
from shape_compliance.shapes.windows import ActivationWindows

CONFIG = Path(__file__).resolve().parents[3] / 'config'
CONFIG_FILES = sorted(CONFIG.glob('controllers/fig*.yaml'))


def _params(path: Path) -> dict:
    params = read_parameter_file(path)
    return {k: v for k, v in params.items() if k in DEFAULTS}


# ------------------------------------------------------------------------ Controller protocol
PROTOCOL_METHODS = ('step', 'start_from', 'reset', 'set_goal', 'nominal_command')


@pytest.mark.parametrize('path', CONFIG_FILES, ids=lambda p: p.stem)
def test_every_shipped_controller_is_a_controller(path):
    ctl = build_controller(_params(path))
    assert isinstance(ctl, Controller)
    assert isinstance(ctl.rejected_commands, int) and ctl.rejected_commands == 0
    assert ctl.adaptation is None or ctl.adaptation.offset.shape == ctl.sigma_0.shape


@pytest.mark.parametrize('cls', [ShapeController, CPGController])
@pytest.mark.parametrize('name', PROTOCOL_METHODS)
def test_both_controllers_have_the_protocols_signatures(cls, name):
    expected = inspect.signature(getattr(Controller, name))
    got = inspect.signature(getattr(cls, name))
    assert list(got.parameters) == list(expected.parameters), f'{cls.__name__}.{name}'
    assert got.return_annotation == expected.return_annotation, f'{cls.__name__}.{name}'


def test_a_controller_missing_a_member_is_not_one():
    class NoGoal:
        shape = gait = dynamics = forcing = limits = adaptation = None
        n_joints = rejected_commands = 0
        sigma_0 = sigma_d = np.zeros(1)

        def step(self, dt, effort):
            return None

        def start_from(self, positions):
            pass

        def reset(self):
            pass

        def nominal_command(self):
            return np.zeros(1)

    assert not isinstance(NoGoal(), Controller)


# ------------------------------------------------------------------------ command limiter
def test_limiter_bounds_rate_then_position_and_remembers():
    lim = CommandLimiter(CommandLimits(-1.0, 1.0, velocity=2.0))
    assert lim.limit(np.array([5.0, -0.3]), 0.1) is not None
    np.testing.assert_array_equal(lim.previous, [1.0, -0.3])     # position only: no previous
    out = lim.limit(np.array([0.0, 0.5]), 0.1)                   # at most 0.2 per tick
    np.testing.assert_allclose(out, [0.8, -0.1])
    assert lim.previous is out and lim.rejected == 0


def test_limiter_refuses_non_finite_commands_and_keeps_the_previous():
    lim = CommandLimiter(CommandLimits(-1.0, 1.0, velocity=2.0))
    assert lim.held(lambda: np.array([0.25, 0.25])).tolist() == [0.25, 0.25]
    first = lim.limit(np.array([0.1, 0.2]), 0.1).copy()
    with np.errstate(invalid='ignore'):          # inf - inf in the guard's sum
        for bad in ([np.nan, 0.0], [np.inf, 0.0], [-np.inf, np.inf]):
            assert lim.limit(np.array(bad), 0.1) is None
    assert lim.rejected == 3
    np.testing.assert_array_equal(lim.previous, first)
    held = lim.held(lambda: pytest.fail('the previous command exists'))
    np.testing.assert_array_equal(held, first)
    assert held is not lim.previous


def test_limiter_starts_from_a_measured_pose_only_when_it_is_well_formed():
    lim = CommandLimiter(CommandLimits(-1.0, 1.0))
    lim.start_from([0.5, 3.0], 2)
    np.testing.assert_array_equal(lim.previous, [0.5, 1.0])
    for bad in ([0.1], [np.nan, 0.0], [[0.1, 0.2]]):
        lim.start_from(bad, 2)
        np.testing.assert_array_equal(lim.previous, [0.5, 1.0])
    lim.forget()
    assert lim.previous is None


def test_limiter_follows_swapped_limits_and_sigma_bounds():
    lim = CommandLimiter(CommandLimits(sigma_upper=np.inf))
    assert lim.bound_shape(np.array([5.0, -5.0])) is None
    lim.limits = CommandLimits(sigma_lower=np.array([-1.0, -1.0]), sigma_upper=1.0)
    bounded, clipped = lim.bound_shape(np.array([0.5, -5.0]))
    np.testing.assert_array_equal(bounded, [0.5, -1.0])
    np.testing.assert_array_equal(clipped, [False, True])
    assert lim.bound_shape(np.array([0.5, 0.5])) is None
    lim.limits.sigma_upper = 0.25                       # a field replaced on the same object
    assert lim.bound_shape(np.array([0.5, 0.0]))[0].tolist() == [0.25, 0.0]


@pytest.mark.parametrize('family', ['serpenoid', 'windows', 'cpg_force'])
def test_no_controller_lets_a_non_finite_or_out_of_limit_command_out(family):
    ctl = build_controller({'shape_family': family, 'temporal_frequency': 1.0,
                            'joint_position_limit': 0.5, 'joint_velocity_limit': 3.0})
    rng = np.random.default_rng(4)
    ctl.start_from(np.full(ctl.n_joints, 2.0))
    previous = None
    for k in range(200):
        effort = rng.normal(scale=50.0, size=ctl.n_joints)
        if k % 17 == 0:
            effort[::2] = np.nan
        out = ctl.step(0.01, effort)
        assert np.all(np.isfinite(out.command))
        assert np.all(np.abs(out.command) <= 0.5)
        if previous is not None:
            assert np.all(np.abs(out.command - previous) <= 3.0 * 0.01 + 1e-12)
        previous = out.command.copy()
    assert ctl.rejected_commands > 0


# ------------------------------------------------------------------------ shape capabilities
def test_capabilities_are_declared_on_the_base_class():
    for name, default in (('linear', False), ('nominal_depends_on_phase', True),
                          ('n_windows', 0)):
        assert getattr(ShapeFunction, name) == default
    assert callable(ShapeFunction.jacobian_phase_second_derivative)


def test_shapes_declare_their_capabilities():
    s = np.linspace(0.0, 2.0 * np.pi, 9)
    serpenoid = Serpenoid(s, 1.5)
    windows = ActivationWindows(s, [1.0, 3.0, 5.0], 0.5, 1.5)
    legs = HexapodLegs(6)
    cpg = OscillatorAmplitudes(9)
    assert (serpenoid.n_windows, windows.n_windows, legs.n_windows, cpg.n_windows) == \
        (0, 3, 6, 9)
    assert serpenoid.nominal_depends_on_phase
    assert not (windows.nominal_depends_on_phase or legs.nominal_depends_on_phase or
                cpg.nominal_depends_on_phase)
    sigma = np.ones(serpenoid.n_params)
    np.testing.assert_array_equal(serpenoid.jacobian_phase_second_derivative(sigma, 0.3),
                                  np.zeros_like(serpenoid.jacobian(sigma, 0.3)))


def test_the_base_second_derivative_matches_an_analytic_one():
    class Fallback(ActivationWindows):
        jacobian_phase_second_derivative = ShapeFunction.jacobian_phase_second_derivative

    s = np.linspace(0.0, 2.0 * np.pi, 18)[::2]
    args = (s, [np.pi / 3, np.pi, 5 * np.pi / 3], np.pi / 6, 1.5, True)
    analytic, fallback = ActivationWindows(*args), Fallback(*args)
    sigma = np.array([0.9, 1.1, 1.0])
    for phase in (0.3, 2.0):
        np.testing.assert_allclose(fallback.jacobian_phase_second_derivative(sigma, phase),
                                   analytic.jacobian_phase_second_derivative(sigma, phase),
                                   atol=1e-5)


# ------------------------------------------------------------------------ nominal pose
VARIANTS = [
    {'shape_family': 'cpg', 'offset': 0.2, 'window_amplitudes': [0.1 * i for i in range(9)]},
    {'shape_family': 'windows', 'window_travel': True, 'window_layout': 'peaks',
     'spatial_frequency': 2.0, 'joint_position_limit': 0.6},
    {'shape_family': 'torsional_windows', 'shape_joints': 'all',
     'window_centers': [1.0, 3.0, 5.0], 'window_twists': [0.2, -0.1, 0.3]},
    {},
]


@pytest.mark.parametrize('params', [_params(p) for p in CONFIG_FILES] + VARIANTS,
                         ids=[p.stem for p in CONFIG_FILES] + [f'variant{i}' for i in
                                                               range(len(VARIANTS))])
def test_nominal_joint_positions_are_the_controllers_nominal_command(params):
    expected = build_controller(params).nominal_command()
    got = nominal_joint_positions(params)
    assert got.tobytes() == expected.tobytes()
