"""Shape dynamics: the shape-space admittance of eq. (9) and the shape-space DMP of eq. (10).

Both are integrated in deviation form, e = sigma_d - sigma_0, so a nominal shape that moves
in time (the serpenoid's A1, A2 rotate with omega t) needs no nominal derivatives:

    M e_dd + B e_d + K e = F

The step is backward (implicit) Euler,

    (M + dt B + dt^2 K) e_d[n+1] = M e_d[n] + dt (F - K e[n]),    e[n+1] = e[n] + dt e_d[n+1],

which is unconditionally stable for every M > 0, B >= 0, K >= 0 and every dt, and has the
exact steady state K e = F. Its numerical damping is of order dt / (time constant), small at
the control rates used here (>= 100 Hz against time constants of a tenth of a second and up).
"""

from dataclasses import dataclass
from typing import Optional, Tuple

import numpy as np


@dataclass
class ShapeGains:
    """Mass, damping and stiffness, one value per shape parameter (eq. 10) or per joint (eq. 2)."""

    mass: np.ndarray
    damping: np.ndarray
    stiffness: np.ndarray

    @classmethod
    def uniform(cls, n: int, mass: float, damping: float, stiffness: float) -> 'ShapeGains':
        """All `n` entries equal.

        :param n: number of parameters or joints.
        :param mass: M [N m s^2 per unit].
        :param damping: B [N m s per unit].
        :param stiffness: K [N m per unit].
        :return: the gains.
        """
        return cls(np.full(n, float(mass)), np.full(n, float(damping)),
                   np.full(n, float(stiffness)))

    def validate(self) -> None:
        """Raise ValueError unless M > 0, B >= 0, K >= 0, all finite and of one length."""
        arrays = (self.mass, self.damping, self.stiffness)
        if len({np.shape(a) for a in arrays}) != 1:
            raise ValueError('mass, damping and stiffness must have the same length')
        for name, a in zip(('mass', 'damping', 'stiffness'), arrays):
            if not np.all(np.isfinite(a)):
                raise ValueError(f'{name} must be finite')
        if np.any(self.mass <= 0.0):
            raise ValueError('mass must be > 0')
        if np.any(self.damping < 0.0) or np.any(self.stiffness < 0.0):
            raise ValueError('damping and stiffness must be >= 0')


def implicit_euler_step(mass, damping, stiffness, e: np.ndarray, e_dot: np.ndarray,
                        force: np.ndarray, dt: float) -> Tuple[np.ndarray, np.ndarray]:
    """One backward-Euler step of M e_dd + B e_d + K e = F.

    :param mass: M, either per-parameter (1-D, diagonal) or a full square matrix.
    :param damping: B, same form as `mass`.
    :param stiffness: K, same form as `mass`.
    :param e: deviation at the start of the step.
    :param e_dot: its rate at the start of the step.
    :param force: forcing F held over the step.
    :param dt: step [s].
    :return: (e, e_dot) at the end of the step.
    """
    if np.ndim(mass) == 1:
        e_dot_next = (mass * e_dot + dt * (force - stiffness * e)) / \
            (mass + dt * damping + dt * dt * stiffness)
    else:
        e_dot_next = np.linalg.solve(mass + dt * damping + dt * dt * stiffness,
                                     mass @ e_dot + dt * (force - stiffness @ e))
    return e + dt * e_dot_next, e_dot_next


class ShapeSpaceDMP:
    """Eq. (10): M e_dd + B e_d + K e = F_sigma with diagonal gains per shape parameter."""

    def __init__(self, gains: ShapeGains) -> None:
        """Create the dynamics.

        :param gains: one M, B, K per shape parameter (never edited in place: a live change
            makes new dynamics).
        """
        gains.validate()
        self.gains = gains
        self._dt: Optional[float] = None

    def step(self, e: np.ndarray, e_dot: np.ndarray, force: np.ndarray, dt: float,
             jacobian: Optional[np.ndarray] = None, jacobian_rate: Optional[np.ndarray] = None,
             jacobian_accel: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
        """Advance one backward-Euler step; the Jacobian arguments are unused (one interface).

        With diagonal gains the step is linear in (e, e_dot, F): e_dot' = k1 e_dot +
        k2 (F - K e) and e' = e + dt e_dot', with k1 = M / D, k2 = dt / D and
        D = M + dt B + dt^2 K, so one product with a matrix kept for the last dt replaces the
        seven element-wise operations of :func:`implicit_euler_step`.
        """
        if dt != self._dt:
            self._prepare(dt)
        x = self._map @ np.concatenate((e, e_dot, force))
        p = self._p
        return x[:p], x[p:]

    def _prepare(self, dt: float) -> None:
        g = self.gains
        den = g.mass + dt * g.damping + dt * dt * g.stiffness
        keep, gain = g.mass / den, dt / den
        p = keep.size
        rate = np.hstack([np.diag(-gain * g.stiffness), np.diag(keep), np.diag(gain)])
        position = rate * dt
        position[:, :p] += np.eye(p)
        self._map = np.vstack([position, rate])
        self._p = p
        self._dt = dt

    def steady_state(self, force: np.ndarray, jacobian: Optional[np.ndarray] = None
                     ) -> np.ndarray:
        """Deviation at rest under a constant `force`: K^-1 F."""
        return force / self.gains.stiffness


class ShapeSpaceAdmittance:
    """Eq. (9): the joint-space admittance of eq. (2) restricted to a linear shape basis.

    With theta_d - theta_0 = J e and a basis that may move in time, substituting into eq. (2)
    and projecting with J^T gives

        M' = J^T M J,  B' = J^T B J + 2 J^T M J_dot,  K' = J^T K J + J^T B J_dot + J^T M J_dd.

    For a basis that is fixed in time (the serpenoid) this is the paper's eq. (9) with
    J_dot = 0; the paper's B' = J^T B J + J^T M J_dot is the same first-order term for a J
    that changes through sigma. The extra terms are what keeps the restriction exact once
    activation windows travel.
    """

    def __init__(self, joint_gains: ShapeGains) -> None:
        """Create the dynamics from joint-space gains.

        :param joint_gains: M_d, B_d, K_d of eq. (2), one value per driven joint.
        """
        joint_gains.validate()
        self.gains = joint_gains

    def matrices(self, jacobian: np.ndarray, jacobian_rate: Optional[np.ndarray] = None,
                 jacobian_accel: Optional[np.ndarray] = None
                 ) -> Tuple[np.ndarray, np.ndarray, np.ndarray]:
        """M', B', K' for the Jacobian and its first two time derivatives.

        :param jacobian: J, shape (n_joints, n_params).
        :param jacobian_rate: dJ/dt, or None for a basis fixed in time.
        :param jacobian_accel: d^2J/dt^2, or None.
        :return: (M', B', K'), each (n_params, n_params).
        """
        g = self.gains
        jt = jacobian.T
        m_j = g.mass[:, None] * jacobian
        mass = jt @ m_j
        damping = jt @ (g.damping[:, None] * jacobian)
        stiffness = jt @ (g.stiffness[:, None] * jacobian)
        if jacobian_rate is not None:
            damping = damping + 2.0 * jt @ (g.mass[:, None] * jacobian_rate)
            stiffness = stiffness + jt @ (g.damping[:, None] * jacobian_rate)
        if jacobian_accel is not None:
            stiffness = stiffness + jt @ (g.mass[:, None] * jacobian_accel)
        return mass, damping, stiffness

    def step(self, e: np.ndarray, e_dot: np.ndarray, force: np.ndarray, dt: float,
             jacobian: Optional[np.ndarray] = None, jacobian_rate: Optional[np.ndarray] = None,
             jacobian_accel: Optional[np.ndarray] = None) -> Tuple[np.ndarray, np.ndarray]:
        """Advance one step with the matrices of the current Jacobian."""
        if jacobian is None:
            raise ValueError('the shape-space admittance needs the Jacobian')
        mass, damping, stiffness = self.matrices(jacobian, jacobian_rate, jacobian_accel)
        return implicit_euler_step(mass, damping, stiffness, e, e_dot, force, dt)

    def steady_state(self, force: np.ndarray, jacobian: Optional[np.ndarray] = None
                     ) -> np.ndarray:
        """Deviation at rest under a constant shape force for a fixed basis: K'^-1 F."""
        _, _, stiffness = self.matrices(jacobian)
        return np.linalg.solve(stiffness, force)
