"""Hexapod leg shapes, eq. (19) and Section V: one shape parameter per leg.

Each leg's two distal (pitch) joints follow a sigmoid leg curve

    alpha(s) = A / (1 + exp(lambda (s - mu)))

with s measured along the leg from its base (s = 0, the proximal yaw joint) to the toe
(s = 1): this per-leg s is unrelated to the snake's 0..2 pi body arc length. Joint angles
approximate the curve's curvature (Section V), so the leg's shape basis is the curvature of
the unit sigmoid, alpha''/A = lambda^2 f (1 - f)(1 - 2 f) with f = 1 / (1 + exp(lambda (s - mu))),
sampled at the two distal joints and scaled to a largest magnitude of 1. With the default
joints at s = 1/3, 2/3 and mu = 1/2 (the bend midway between them) this is beta = (-1, +1)
for every lambda: the leg bends down at the first distal joint and back up at the second, the
Fig. 8 shape, with sigma_i the largest joint angle of leg i [rad]. Angles are positive
counter-clockwise in the leg's vertical plane (x out from the body, z up); a robot whose
pitch axes point the other way takes negative amplitudes.

The composite shape function over the 12 distal joints (legs in order, two joints each) is
linear, h(sigma) = sum_i sigma_i beta~_i, so J is constant. The nominal sigma_0 is the gait's
window amplitudes (one per leg) or its `amplitude` for all legs.

Gravity feed-forward (Section V): standing still in the nominal stance, the joints measure the
robot's weight; F_g is chosen so that this load gives no shape force. See
:func:`gravity_feedforward_from_stance`.
"""

from typing import Optional, Sequence

import numpy as np

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.base import FixedBasisShapeFunction, ShapeFunction


def sigmoid_leg_basis(leg_arc_length: Sequence[float] = (1.0 / 3.0, 2.0 / 3.0),
                      steepness: float = 10.0, midpoint: float = 0.5) -> np.ndarray:
    """One leg's shape basis beta: the unit sigmoid's curvature at the distal joints.

    :param leg_arc_length: s of the distal joints along the leg (base 0, toe 1).
    :param steepness: lambda of eq. (19).
    :param midpoint: mu of eq. (19), where the leg bends from down to up.
    :return: beta, one entry per distal joint, largest magnitude 1.
    :raises ValueError: if the curvature vanishes at every joint.
    """
    s = np.asarray(leg_arc_length, dtype=float)
    f = 1.0 / (1.0 + np.exp(steepness * (s - midpoint)))
    curvature = steepness ** 2 * f * (1.0 - f) * (1.0 - 2.0 * f)
    peak = np.max(np.abs(curvature))
    if not peak > 1e-12:
        raise ValueError('the sigmoid has no curvature at the distal joints: move mu')
    return curvature / peak


class HexapodLegs(FixedBasisShapeFunction):
    """sigma_i scales leg i's basis beta over its distal joints; linear, constant J."""

    family = 'hexapod_legs'
    nominal_depends_on_phase = False

    def __init__(self, n_legs: int = 6, leg_arc_length: Sequence[float] = (1.0 / 3.0, 2.0 / 3.0),
                 steepness: float = 10.0, midpoint: float = 0.5) -> None:
        """Create the shape function over `n_legs` x len(leg_arc_length) distal joints.

        :param n_legs: number of legs.
        :param leg_arc_length: per-leg s of the distal joints (base 0, toe 1).
        :param steepness: lambda of eq. (19).
        :param midpoint: mu of eq. (19).
        """
        if n_legs < 1:
            raise ValueError('at least one leg is needed')
        self.beta = sigmoid_leg_basis(leg_arc_length, steepness, midpoint)
        per_leg = self.beta.size
        self.n_legs = n_legs
        # Per-leg nominal amplitudes travel as the gait's window_amplitudes.
        self.n_windows = n_legs
        self.n_joints = n_legs * per_leg
        self.names = tuple(f'leg{i + 1}' for i in range(n_legs))
        basis = np.zeros((self.n_joints, n_legs))
        for leg in range(n_legs):
            basis[leg * per_leg:(leg + 1) * per_leg, leg] = self.beta
        basis.flags.writeable = False
        self._set_basis(basis)
        self._zeros_p = np.zeros(n_legs)
        self._nominal_gait = None

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """sigma_0: the gait's per-leg amplitudes (window_amplitudes) or `amplitude`."""
        if gait is not self._nominal_gait:
            nominal = gait.window_amplitude_array(self.n_legs).copy()
            nominal.flags.writeable = False
            self._nominal, self._nominal_gait = nominal, gait
        return self._nominal

    def nominal_phase_derivative(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """Zero."""
        return self._zeros_p


def gravity_feedforward_from_stance(shape: ShapeFunction, stance_effort: np.ndarray,
                                    gait: GaitParameters,
                                    active_joints: Optional[Sequence[int]] = None,
                                    effort_sign: float = -1.0, compliance_sign: float = -1.0,
                                    phase: float = 0.0) -> np.ndarray:
    """F_g that cancels the shape force of the nominal stance's gravity load.

    The controller's shape force is F = sign J^T tau_ext + F_g with tau_ext = effort_sign *
    effort (see :class:`ShapeForcing`). Requiring F = 0 for the stance effort gives
    F_g = -sign J^T (effort_sign * effort_stance); for the anti-compliant hexapod (sign = -1)
    this is F_g = J^T tau_g, so F = F_g - J^T tau_ext vanishes standing still.

    :param shape: the shape function (usually :class:`HexapodLegs`).
    :param stance_effort: measured effort of every joint standing in the nominal stance [N m],
        one sample (n,) or several (T, n), averaged.
    :param gait: the nominal gait (gives sigma_0, where J is taken).
    :param active_joints: indices of the joints the shape function drives (default all).
    :param effort_sign: the controller's effort_sign.
    :param compliance_sign: the controller's compliance_sign.
    :param phase: carrier phase of the stance.
    :return: F_g, one value per shape parameter.
    """
    effort = np.asarray(stance_effort, dtype=float)
    if effort.ndim == 2:
        effort = effort.mean(axis=0)
    if active_joints is not None:
        effort = effort[np.asarray(active_joints, dtype=int)]
    if effort.shape != (shape.n_joints,):
        raise ValueError(f'stance effort must cover the {shape.n_joints} driven joints')
    jac = shape.jacobian(shape.nominal(gait, phase), phase)
    return -float(compliance_sign) * (jac.T @ (float(effort_sign) * effort))
