"""Eq. (9) with a basis that moves in time reproduces eq. (2) restricted to that basis.

Travelling activation windows are linear in sigma but their Jacobian J(t) moves with the wave.
Substituting theta_d - theta_0 = J(t) e into eq. (2) and projecting with J^T gives
M' = J^T M J, B' = J^T B J + 2 J^T M J_dot, K' = J^T K J + J^T B J_dot + J^T M J_dd. Two checks:

- a joint-space reference: eq. (2) integrated in joint coordinates (RK4, fine step) under an
  ideal constraint keeping theta_d - theta_0 in span J(t) (accelerations projected by the KKT
  conditions), with J's time derivatives taken by finite differences, not the analytic ones;
- the residual of eq. (2) along the shape-space solution is a pure constraint force: it is
  orthogonal to span J(t).
"""

import math

import numpy as np
import pytest

from shape_compliance.control.dynamics import ShapeGains, ShapeSpaceAdmittance
from shape_compliance.control.factory import build_controller
from shape_compliance.shapes import body_arc_length
from shape_compliance.shapes.windows import ActivationWindows, window_layout

S = body_arc_length(18)[::2]
N = S.size
OMEGA = 1.0
T_END = 1.6                      # windows well inside the body, before recirculating
RNG = np.random.default_rng(11)
MASS = RNG.uniform(0.3, 0.8, N)
DAMPING = RNG.uniform(2.0, 5.0, N)
STIFFNESS = RNG.uniform(5.0, 15.0, N)


def _shape():
    centers, spacing = window_layout('peaks', 1.5, 3, S)
    return ActivationWindows(S, centers, math.pi / 6, 1.5, True, spacing)


def _torque(t):
    return 1.5 * np.sin(0.8 * t + 0.7 * np.arange(N))


def _joint_space_reference(shape, dt=1e-3):
    """RK4 of M x_dd + B x_d + K x = tau + lambda, lambda ⟂ span J(t), x in span J(t)."""
    sigma = np.ones(3)
    h = 1e-4

    def jac(t):
        return shape.jacobian(sigma, OMEGA * t)

    def accel(t, x, v):
        j, jp, jm = jac(t), jac(t + h), jac(t - h)
        j_dot = (jp - jm) / (2 * h)
        j_dd = (jp - 2 * j + jm) / (h * h)
        e = np.linalg.lstsq(j, x, rcond=None)[0]
        e_dot = np.linalg.lstsq(j, v - j_dot @ e, rcond=None)[0]
        bias = j_dd @ e + 2 * j_dot @ e_dot           # acceleration of x at e_dd = 0
        rhs = j.T @ (_torque(t) - DAMPING * v - STIFFNESS * x - MASS * bias)
        e_dd = np.linalg.solve(j.T @ (MASS[:, None] * j), rhs)
        return bias + j @ e_dd

    x, v, t = np.zeros(N), np.zeros(N), 0.0
    for _ in range(int(round(T_END / dt))):
        k1x, k1v = v, accel(t, x, v)
        k2x, k2v = v + 0.5 * dt * k1v, accel(t + 0.5 * dt, x + 0.5 * dt * k1x, v + 0.5 * dt * k1v)
        k3x, k3v = v + 0.5 * dt * k2v, accel(t + 0.5 * dt, x + 0.5 * dt * k2x, v + 0.5 * dt * k2v)
        k4x, k4v = v + dt * k3v, accel(t + dt, x + dt * k3x, v + dt * k3v)
        x = x + dt / 6 * (k1x + 2 * k2x + 2 * k3x + k4x)
        v = v + dt / 6 * (k1v + 2 * k2v + 2 * k3v + k4v)
        t += dt
    return x


def _shape_space(shape, dt, with_accel=True, record=False):
    dyn = ShapeSpaceAdmittance(ShapeGains(MASS, DAMPING, STIFFNESS))
    sigma = np.ones(3)
    e, e_dot = np.zeros(3), np.zeros(3)
    history = []
    steps = int(round(T_END / dt))
    for k in range(steps):
        t = (k + 1) * dt                         # backward Euler: everything at the step's end
        phase = OMEGA * t
        j = shape.jacobian(sigma, phase)
        j_dot = shape.jacobian_phase_derivative(sigma, phase) * OMEGA
        j_dd = shape.jacobian_phase_second_derivative(sigma, phase) * OMEGA ** 2 \
            if with_accel else None
        e, e_dot = dyn.step(e, e_dot, j.T @ _torque(t), dt, j, j_dot, j_dd)
        if record:
            history.append(j @ e)
    return (j @ e, np.array(history)) if record else j @ e


@pytest.fixture(scope='module')
def reference():
    return _joint_space_reference(_shape())


def test_shape_space_admittance_matches_constrained_joint_space(reference):
    x = _shape_space(_shape(), 2e-4)
    scale = np.max(np.abs(reference))
    assert scale > 0.05
    error = np.max(np.abs(x - reference)) / scale
    assert error < 1e-3                     # backward Euler at 2e-4 s: first-order error
    # Dropping J_dd from K' (a basis fixed in time) is measurably wrong here.
    x_no_accel = _shape_space(_shape(), 2e-4, with_accel=False)
    assert np.max(np.abs(x_no_accel - reference)) / scale > 10 * error


def test_residual_of_eq2_is_a_pure_constraint_force():
    dt = 2e-4
    shape = _shape()
    _, xs = _shape_space(shape, dt, record=True)
    k = np.arange(1000, xs.shape[0] - 1, 600)
    x_dot = (xs[k + 1] - xs[k - 1]) / (2 * dt)
    x_dd = (xs[k + 1] - 2 * xs[k] + xs[k - 1]) / dt ** 2
    for i, step in enumerate(k):
        t = (step + 1) * dt
        residual = MASS * x_dd[i] + DAMPING * x_dot[i] + STIFFNESS * xs[step] - _torque(t)
        j = shape.jacobian(np.ones(3), OMEGA * t)
        projected = j.T @ residual
        assert np.linalg.norm(projected) < 2e-3 * np.linalg.norm(j.T @ _torque(t))
        assert np.linalg.norm(residual) > 0.01   # the constraint does carry force


def test_controller_passes_the_moving_basis_terms(reference):
    """ShapeController with eq. (9) and travelling windows follows the same reference."""
    dt = 2e-4
    ctl = build_controller({
        'shape_family': 'windows', 'window_layout': 'peaks', 'window_count': 3,
        'window_travel': True, 'window_normalize': False, 'amplitude': 1.0,
        'temporal_frequency': OMEGA, 'dynamics': 'admittance', 'mass': MASS.tolist(),
        'damping': DAMPING.tolist(), 'stiffness': STIFFNESS.tolist(),
        'joint_velocity_limit': 1e3, 'joint_position_limit': 3.0})
    effort = np.zeros(18)
    for k in range(int(round(T_END / dt))):
        t = (k + 1) * dt
        effort[::2] = _torque(t) / ctl.effort_sign
        out = ctl.step(dt, effort)
    x = ctl.shape.jacobian(out.desired, out.phase) @ (out.desired - out.nominal)
    assert np.max(np.abs(x - reference)) / np.max(np.abs(reference)) < 1e-3
