"""Analytic Jacobians and their phase derivatives of every shape family against differences."""

import math

import numpy as np
import pytest

from shape_compliance.control.cpg import OscillatorAmplitudes
from shape_compliance.gait import GaitParameters
from shape_compliance.shapes import body_arc_length, Serpenoid
from shape_compliance.shapes.base import finite_difference_jacobian
from shape_compliance.shapes.hexapod import HexapodLegs
from shape_compliance.shapes.learned import LearnedBasis
from shape_compliance.shapes.windows import ActivationWindows, TorsionalWindows, window_layout

S_ALL = body_arc_length(18)
S_PLANE = S_ALL[::2]
ETA = 1.5
PSI = math.pi / 6


def _windows(layout, count=3, travel=True, width=PSI, ghosts=True):
    centers, spacing = window_layout(layout, ETA, count, S_PLANE)
    return ActivationWindows(S_PLANE, centers, width, ETA, travel, spacing, ghosts)


def _torsional(travel):
    centers, spacing = window_layout('peaks', ETA, 3, S_ALL)
    shape = TorsionalWindows(S_ALL, centers, PSI, ETA, travel, spacing)
    shape.configure(GaitParameters(amplitude=1.0, window_amplitudes=(1.0, 0.8, 1.2)))
    shape.reset()
    return shape


def _learned():
    rng = np.random.default_rng(7)
    comps = np.linalg.qr(rng.normal(size=(9, 3)))[0].T
    return LearnedBasis(comps, rng.normal(scale=0.1, size=9), rng.normal(size=(3, 5)))


def _cpg():
    shape = OscillatorAmplitudes(9)
    shape.phases = np.random.default_rng(3).uniform(0, 2 * np.pi, 9)
    return shape


FAMILIES = {
    'serpenoid': lambda: Serpenoid(S_PLANE, ETA),
    'windows_static_fig5': lambda: ActivationWindows(
        S_PLANE, [math.pi / 3, math.pi, 5 * math.pi / 3], PSI, ETA),
    'single_wide_window': lambda: ActivationWindows(S_PLANE, [math.pi], 1000.0, ETA),
    'three_travelling': lambda: _windows('peaks'),
    'three_travelling_no_ghosts': lambda: _windows('peaks', ghosts=False),
    'six_travelling': lambda: _windows('peaks_and_zeros', 6, width=PSI),
    'nine_travelling': lambda: _windows('joints', width=2 * math.pi / 17),
    'torsional_static': lambda: _torsional(False),
    'torsional_travelling': lambda: _torsional(True),
    'hexapod': lambda: HexapodLegs(6, (0.3, 0.75), 8.0, 0.45),
    'learned': _learned,
    'cpg': _cpg,
}


@pytest.fixture(params=sorted(FAMILIES))
def shape(request):
    return FAMILIES[request.param]()


def _sigmas(shape, rng, n=3):
    return [rng.normal(scale=0.6, size=shape.n_params) + 0.5 for _ in range(n)]


def test_jacobian_matches_finite_differences(shape):
    rng = np.random.default_rng(0)
    for phase in (0.0, 0.7, 2.9, -1.3):
        for sigma in _sigmas(shape, rng):
            analytic = shape.jacobian(sigma, phase)
            assert analytic.shape == (shape.n_joints, shape.n_params)
            assert np.allclose(analytic, finite_difference_jacobian(shape, sigma, phase),
                               atol=1e-7, rtol=1e-6)


def test_phase_derivative_matches_time_derivative_of_jacobian(shape):
    rng = np.random.default_rng(1)
    h = 1e-5
    for phase in (0.2, 1.9, 3.0):
        for sigma in _sigmas(shape, rng, 2):
            fd = (shape.jacobian(sigma, phase + h) - shape.jacobian(sigma, phase - h)) / (2 * h)
            if isinstance(shape, OscillatorAmplitudes):
                # Its J follows the oscillator phases, which move with the carrier on the wave.
                base = shape.phases.copy()
                shape.phases = base + h
                plus = shape.jacobian(sigma, phase)
                shape.phases = base - h
                minus = shape.jacobian(sigma, phase)
                shape.phases = base
                fd = (plus - minus) / (2 * h)
            assert np.allclose(shape.jacobian_phase_derivative(sigma, phase), fd,
                               atol=1e-7, rtol=1e-5)


def test_second_phase_derivative_matches_differences(shape):
    # Every shape function has one (declared on the base class, analytic where known).
    rng = np.random.default_rng(2)
    h = 1e-5
    for phase in (0.4, 2.2):
        sigma = _sigmas(shape, rng, 1)[0]
        fd = (shape.jacobian_phase_derivative(sigma, phase + h) -
              shape.jacobian_phase_derivative(sigma, phase - h)) / (2 * h)
        if isinstance(shape, OscillatorAmplitudes):
            # As for the first derivative: the oscillator phases move with the carrier.
            base = shape.phases.copy()
            shape.phases = base + h
            plus = shape.jacobian_phase_derivative(sigma, phase)
            shape.phases = base - h
            minus = shape.jacobian_phase_derivative(sigma, phase)
            shape.phases = base
            fd = (plus - minus) / (2 * h)
        assert np.allclose(shape.jacobian_phase_second_derivative(sigma, phase), fd,
                           atol=1e-6, rtol=1e-5)


def test_linear_families_are_linear(shape):
    if not shape.linear:
        pytest.skip('nonlinear family')
    rng = np.random.default_rng(4)
    a, b = _sigmas(shape, rng, 2)
    phase = 0.9
    zero = np.zeros(shape.n_params)
    lhs = shape.evaluate(a + 2.0 * b, phase) - shape.evaluate(zero, phase)
    rhs = shape.jacobian(zero, phase) @ (a + 2.0 * b)
    assert np.allclose(lhs, rhs, atol=1e-12)


def test_nominal_phase_derivative_matches_differences(shape):
    gait = GaitParameters(amplitude=0.8, temporal_frequency=1.0)
    h = 1e-6
    fd = (shape.nominal(gait, 0.5 + h) - shape.nominal(gait, 0.5 - h)) / (2 * h)
    assert np.allclose(shape.nominal_phase_derivative(gait, 0.5), fd, atol=1e-7)
