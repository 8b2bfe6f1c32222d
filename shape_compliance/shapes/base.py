"""The shape-function abstraction: theta = h(sigma, phase), J = dh/dsigma, dJ/dphase.

Convention used everywhere in this package: arc length s runs from 0 at the first (head)
joint to 2 pi at the last (tail) joint of the robot's whole joint chain, with joints evenly
spaced. The paper's numbers (eta = 1.5, window centres pi/3, pi, 5 pi/3) are in these units.
A shape function that drives only some joints (the in-plane joints of a snake, the distal
joints of hexapod legs) is given the arc length of just those joints.

Time enters every shape function only through the carrier phase (omega t, integrated by the
controller so that it stays continuous when omega changes). The time derivative of the
Jacobian along a trajectory is therefore J_dot = dJ/dsigma . sigma_dot + dJ/dphase . omega.
"""

from abc import ABC, abstractmethod
import math
from typing import Optional, Sequence, Tuple

import numpy as np

from shape_compliance.gait import GaitParameters


def body_arc_length(n_joints: int) -> np.ndarray:
    """Arc length of each joint of an `n_joints` chain, 0 at the head and 2 pi at the tail.

    :param n_joints: number of joints in the chain, at least 2.
    :return: array of shape (n_joints,).
    """
    if n_joints < 2:
        raise ValueError('a chain needs at least two joints to define arc length')
    return np.linspace(0.0, 2.0 * math.pi, n_joints)


class ShapeFunction(ABC):
    """A map from a few shape parameters sigma to the joints it drives.

    Subclasses set `family`, `names` (one per shape parameter) and `n_joints`, implement
    :meth:`evaluate` and :meth:`nominal`, and override :meth:`jacobian`,
    :meth:`jacobian_phase_derivative` and :meth:`jacobian_phase_second_derivative` with
    analytic forms where they have them. The finite-difference fallbacks here are what the
    analytic forms are tested against.

    The optional capabilities are declared here with the defaults of a shape function that
    has none of them, so that callers read them instead of probing: `linear`,
    `nominal_depends_on_phase`, `n_windows`, the keys a planner's goal may set
    (:meth:`goal_keys`), and recirculation (:meth:`advance`).
    """

    family: str = ''
    names: Tuple[str, ...] = ()
    n_joints: int = 0
    #: True when h is linear in sigma, so eq. (9) (shape-space admittance) applies exactly.
    linear: bool = False
    #: False when sigma_0 never depends on the carrier phase (its rate is then zero).
    nominal_depends_on_phase: bool = True
    #: Number of activation windows, one nominal amplitude each (the gait's
    #: `window_amplitudes`); 0 for a shape function without windows.
    n_windows: int = 0

    @property
    def n_params(self) -> int:
        """Number of shape parameters."""
        return len(self.names)

    def goal_keys(self) -> Tuple[Tuple[str, ...], Tuple[str, ...]]:
        """The names under which a keyed goal sets this shape's nominal parameters.

        Beside the gait's four parameters, which every shape takes: the per-window nominal
        amplitudes and the per-window twists, head first. By default the shape parameters
        when they are one nominal amplitude per window (`n_windows` of them), else none: a
        serpenoid's kappa, A1, A2 follow from the gait.

        :return: (amplitude names, twist names).
        """
        if self.n_windows and self.n_windows == len(self.names):
            return self.names, ()
        return (), ()

    def configure(self, gait: GaitParameters) -> None:
        """Rebuild whatever depends on the gait's basis parameters (e.g. eta).

        :param gait: the nominal gait in force.
        """

    @abstractmethod
    def evaluate(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """Joint angles theta = h(sigma) at carrier phase `phase`.

        :param sigma: shape parameters, shape (n_params,).
        :param phase: carrier phase omega t [rad].
        :return: joint angles [rad], shape (n_joints,).
        """

    @abstractmethod
    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """The nominal shape sigma_0 for `gait` at `phase`.

        :param gait: the nominal gait in force.
        :param phase: carrier phase [rad].
        :return: shape (n_params,).
        """

    def nominal_phase_derivative(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """d sigma_0 / d phase (multiply by omega for d sigma_0 / dt).

        :param gait: the nominal gait in force.
        :param phase: carrier phase [rad].
        :return: shape (n_params,).
        """
        h = 1e-6
        return (self.nominal(gait, phase + h) - self.nominal(gait, phase - h)) / (2.0 * h)

    def jacobian(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """J = dh/dsigma by central differences (subclasses override with analytic forms).

        :param sigma: shape parameters, shape (n_params,).
        :param phase: carrier phase [rad].
        :return: shape (n_joints, n_params).
        """
        return finite_difference_jacobian(self, sigma, phase)

    def jacobian_phase_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """dJ/dphase by central differences; zero for bases that do not move.

        :param sigma: shape parameters, shape (n_params,).
        :param phase: carrier phase [rad].
        :return: shape (n_joints, n_params).
        """
        h = 1e-5
        return (self.jacobian(sigma, phase + h) - self.jacobian(sigma, phase - h)) / (2.0 * h)

    def jacobian_phase_second_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """d^2J/dphase^2 by central differences of :meth:`jacobian_phase_derivative`.

        Eq. (9) on a basis that moves in time needs it (J_dd); zero for bases that do not.

        :param sigma: shape parameters, shape (n_params,).
        :param phase: carrier phase [rad].
        :return: shape (n_joints, n_params).
        """
        h = 1e-4
        return (self.jacobian_phase_derivative(sigma, phase + h) -
                self.jacobian_phase_derivative(sigma, phase - h)) / (2.0 * h)

    def advance(self, phase_before: float, phase_after: float,
                sigma_d: np.ndarray) -> Optional[np.ndarray]:
        """Update internal state when the carrier phase moves; report recirculation.

        Travelling activation windows recirculate and hand their amplitudes on (eq. 16):
        the returned index map `m` says that parameter k now carries what parameter m[k]
        carried before. Static shape functions return None.

        :param phase_before: phase at the start of the step [rad].
        :param phase_after: phase at the end of the step [rad].
        :param sigma_d: desired shape parameters at the start of the step.
        :return: index map of shape (n_params,), or None when nothing recirculated.
        """
        return None

    def reset(self) -> None:
        """Forget internal state (recirculation history)."""


class FixedBasisShapeFunction(ShapeFunction):
    """A linear shape function whose basis does not move in time: theta = c + B sigma.

    J = B for every sigma and phase, so dJ/dphase and d^2J/dphase^2 are zero. Subclasses call
    :meth:`_set_basis` (again whenever the gait changes the basis).
    """

    linear = True

    def _set_basis(self, basis: np.ndarray, offset: Optional[np.ndarray] = None) -> None:
        self._basis = basis
        self._offset = offset
        self._zeros = np.zeros_like(basis)

    @property
    def basis(self) -> np.ndarray:
        """The shape basis functions as columns, shape (n_joints, n_params)."""
        return self._basis

    def evaluate(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """theta = c + B sigma."""
        theta = self._basis @ sigma
        return theta if self._offset is None else self._offset + theta

    def jacobian(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """J is the basis itself."""
        return self._basis

    def jacobian_phase_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """Zero: the basis does not move with the phase."""
        return self._zeros

    def jacobian_phase_second_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """Zero."""
        return self._zeros


def finite_difference_jacobian(shape: ShapeFunction, sigma: Sequence[float], phase: float,
                               step: float = 1e-6) -> np.ndarray:
    """Central-difference Jacobian of `shape` at (`sigma`, `phase`).

    :param shape: any shape function.
    :param sigma: shape parameters.
    :param phase: carrier phase [rad].
    :param step: difference step in each parameter.
    :return: shape (n_joints, n_params).
    """
    sigma = np.asarray(sigma, dtype=float)
    steps = np.eye(sigma.size) * step
    columns = [(shape.evaluate(sigma + d, phase) - shape.evaluate(sigma - d, phase)) / (2 * step)
               for d in steps]
    return np.stack(columns, axis=1)
