"""Spatial activation windows (eqs. 13-16): layout, travel, recirculation, ghosts."""

import math

import numpy as np
import pytest

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes import body_arc_length
from shape_compliance.shapes.windows import ActivationWindows, window_layout

S = body_arc_length(18)[::2]
ETA = 1.5
PSI = math.pi / 6


def _three(ghosts=True, travel=True):
    centers, spacing = window_layout('peaks', ETA, 3, S)
    return ActivationWindows(S, centers, PSI, ETA, travel, spacing, ghosts)


def test_fig5_static_windows_are_eq_13_14():
    shape = ActivationWindows(S, [math.pi / 3, math.pi, 5 * math.pi / 3], PSI, ETA)
    sigma = np.array([1.0, 0.6, 1.3])
    env = sum(a * np.exp(-(S - mu) ** 2 / (2 * PSI ** 2))
              for a, mu in zip(sigma, [math.pi / 3, math.pi, 5 * math.pi / 3]))
    for phase in (0.0, 1.0):
        assert np.allclose(shape.evaluate(sigma, phase), env * np.sin(ETA * S - phase))
    assert shape.advance(0.0, 10.0, sigma) is None     # static windows never recirculate


def test_three_window_centres_sit_on_highest_curvature_at_phase_zero():
    shape = _three()
    assert np.allclose(shape.centers(0.0), [math.pi / 3, math.pi, 5 * math.pi / 3])
    assert np.allclose(np.abs(np.sin(ETA * shape.centers(0.0))), 1.0)
    # ... and stay on the carrier's peaks as they travel with it (eq. 15).
    for phase in (0.4, 1.7, 3.0):
        assert np.allclose(np.abs(np.sin(ETA * shape.centers(phase) - phase)), 1.0)


def test_six_and_nine_window_layouts():
    centers, spacing = window_layout('peaks_and_zeros', ETA, 6, S)
    assert spacing == pytest.approx(math.pi / (2 * ETA))
    assert centers[0] == 0.0       # starting from the head, a zero-curvature point
    curvature = np.abs(np.sin(ETA * centers))
    assert np.allclose(curvature[0::2], 0.0, atol=1e-12)
    assert np.allclose(curvature[1::2], 1.0)
    centers, spacing = window_layout('joints', ETA, 0, S)
    assert np.allclose(centers, S) and spacing == pytest.approx(S[1] - S[0])


def test_ghosts_cover_the_body():
    shape = _three()
    lattice = shape.lattice0
    assert lattice.min() <= S.min() - 6 * PSI + shape.spacing
    assert lattice.max() + shape.spacing >= S.max() + 6 * PSI
    assert shape.n_head >= 1 and shape.n_tail >= 1
    assert _three(travel=False).n_head == 0


def test_normalised_lattice_reproduces_the_serpenoid_peak_amplitude():
    centers, spacing = window_layout('joints', ETA, 0, S)
    shape = ActivationWindows(S, centers, spacing / 2, ETA, True, spacing)
    theta = shape.evaluate(np.ones(9), 0.3)
    # Windows one spacing = 2 psi apart sum to 1 within a 1.5 % ripple.
    assert np.allclose(theta, np.sin(ETA * S - 0.3), atol=0.02)
    wide = ActivationWindows(S, centers, spacing / 1.5, ETA, True, spacing)
    assert np.allclose(wide.evaluate(np.ones(9), 0.3), np.sin(ETA * S - 0.3), atol=1e-3)


def test_static_windows_normalized_joint_by_joint_are_a_partition_of_unity():
    centers, spacing = window_layout('joints', ETA, 0, S)
    shape = ActivationWindows(S, centers, spacing / 2, ETA, normalize_static=True)
    sigma = np.linspace(0.5, 1.5, 9)
    raw = np.exp(-(S[:, None] - centers[None, :]) ** 2 / (2 * (spacing / 2) ** 2))
    weights = raw / raw.sum(axis=1, keepdims=True)
    for phase in (0.0, 2.0):
        assert np.allclose(shape.evaluate(np.ones(9), phase), np.sin(ETA * S - phase))
        assert np.allclose(shape.evaluate(sigma, phase), (weights @ sigma) *
                           np.sin(ETA * S - phase))
        assert np.allclose(shape.jacobian(sigma, phase),
                           np.sin(ETA * S - phase)[:, None] * weights)
    assert np.allclose(shape.amplitude_envelope(sigma, 0.0), weights @ sigma)
    # Without it the end joints have one neighbour less: 11 % short of A.
    plain = ActivationWindows(S, centers, spacing / 2, ETA)
    assert plain.amplitude_envelope(np.ones(9), 0.0)[0] == pytest.approx(1.135, abs=0.01)
    with pytest.raises(ValueError, match='normalize_static'):
        ActivationWindows(S, centers, spacing / 2, ETA, True, spacing, normalize_static=True)


def test_recirculation_remap_and_amplitude_passing():
    shape = _three()
    sigma = np.array([0.4, 1.0, 1.6])
    assert shape.advance(0.0, math.pi - 1e-9, sigma) is None
    remap = shape.advance(math.pi - 1e-9, math.pi + 1e-9, sigma)
    assert remap.tolist() == [0, 0, 1]            # A_{k+1} <- A_k, A_1 keeps its value
    assert np.allclose(shape.centers(math.pi + 1e-9), [math.pi / 3, math.pi, 5 * math.pi / 3])
    # Several recirculations in one (long) step compose.
    shape.reset()
    remap = shape.advance(0.0, 2.5 * math.pi, sigma)
    assert remap.tolist() == [0, 0, 0]


@pytest.mark.parametrize('layout,count,width', [('peaks', 3, PSI),
                                                ('peaks_and_zeros', 6, PSI),
                                                ('joints', 9, 2 * math.pi / 17)])
def test_no_jump_at_recirculation(layout, count, width):
    centers, spacing = window_layout(layout, ETA, count, S)
    shape = ActivationWindows(S, centers, width, ETA, True, spacing)
    wrap = ETA * spacing
    rng = np.random.default_rng(5)
    sigma = rng.uniform(0.3, 1.5, count)
    eps = 1e-9
    phase = 0.0
    for k in range(1, 4):                          # three recirculations in a row
        before = k * wrap - eps
        assert shape.advance(phase, before, sigma) is None
        phase = before + 2 * eps
        theta_before = shape.evaluate(sigma, before)
        remap = shape.advance(before, before + 2 * eps, sigma)
        assert remap is not None
        sigma = sigma[remap]
        theta_after = shape.evaluate(sigma, before + 2 * eps)
        assert np.max(np.abs(theta_after - theta_before)) < 1e-7
        sigma = sigma + rng.normal(scale=0.05, size=count)   # the shape changes meanwhile


def test_without_ghosts_recirculation_jumps():
    shape = _three(ghosts=False)
    sigma = np.array([0.5, 1.0, 1.5])
    eps = 1e-9
    shape.advance(0.0, math.pi - eps, sigma)
    theta_before = shape.evaluate(sigma, math.pi - eps)
    remap = shape.advance(math.pi - eps, math.pi + eps, sigma)
    theta_after = shape.evaluate(sigma[remap], math.pi + eps)
    assert np.max(np.abs(theta_after - theta_before)) > 0.05


def test_envelope_dent_travels_to_the_tail():
    """A dent in window 1 is carried by the windows and handed on at recirculation."""
    dented, plain = _three(), _three()
    sigma, ones = np.array([0.4, 1.0, 1.0]), np.ones(3)
    grid = np.linspace(0.0, 2 * math.pi, 400)
    positions = []
    phase = 0.0
    for k in range(1, 340):
        new = k * 0.02
        remap = dented.advance(phase, new, sigma)
        plain.advance(phase, new, ones)
        if remap is not None:
            sigma = sigma[remap]
            sigma[0] = 1.0                      # the head relaxes: only the dent travels
        phase = new
        dent = dented.amplitude_envelope(sigma, phase, grid) - \
            plain.amplitude_envelope(ones, phase, grid)
        # Ahead of window 1 the head ghosts carry sigma_1 too (the value eq. 16 gives the
        # window entering the body): follow the dent behind the head window only.
        behind = grid >= dented.centers(phase)[0] - 0.5 * dented.spacing
        positions.append(grid[behind][np.argmin(dent[behind])])
    positions = np.array(positions)
    assert np.all(np.diff(positions) > -0.05)    # moves monotonically toward the tail
    # ... at the wave's speed, 1 / eta per radian of phase, across two recirculations.
    assert positions[-1] - positions[0] == pytest.approx((phase - 0.02) / ETA, abs=0.05)
    assert sigma[2] == pytest.approx(0.4)          # window 3 carries it after two handovers


def test_labelling_after_reset_follows_eq_15_at_any_phase():
    shape = _three()
    shape.advance(0.0, 7.0, np.ones(3))
    shape.reset()                                  # e.g. the controller reset mid-run
    phase = 11.3
    expected = np.array([math.pi / 3, math.pi, 5 * math.pi / 3]) + \
        math.fmod(phase / ETA, shape.spacing)
    assert np.allclose(shape.centers(phase), expected)
    assert shape.advance(phase, phase + 0.01, np.ones(3)) is None


def test_backward_travel_uses_the_mirrored_rule():
    shape = _three()
    sigma = np.array([0.4, 1.0, 1.6])
    remap = shape.advance(0.0, -1e-9, sigma)
    assert remap.tolist() == [1, 2, 2]


def test_configure_follows_eta_and_nominal():
    shape = _three()
    gait = GaitParameters(amplitude=0.9, spatial_frequency=1.2, window_amplitudes=(1, 2, 3))
    shape.configure(gait)
    assert np.allclose(shape.nominal(gait, 0.0), [1, 2, 3])
    assert shape.nominal(gait, 0.0) is shape.nominal(gait, 5.0)     # cached, read-only
    with pytest.raises(ValueError):
        shape.nominal(gait, 0.0)[0] = 5.0
    assert np.allclose(shape.evaluate(np.ones(3), 0.0)[0], 0.0, atol=1e-12)


def test_bad_windows_are_refused():
    with pytest.raises(ValueError):
        ActivationWindows(S, [1.0, 2.0, 4.0], PSI, ETA, travel=True)   # uneven spacing
    with pytest.raises(ValueError):
        ActivationWindows(S, [1.0], PSI, ETA, travel=True)             # no spacing
    with pytest.raises(ValueError):
        ActivationWindows(S, [1.0, 2.0], 0.0, ETA)
    with pytest.raises(ValueError):
        window_layout('spiral', ETA, 3, S)
