"""The serpenoid as a linear shape function, eqs. (11)-(12).

theta = kappa + A1 sin(eta s) + A2 cos(eta s), sigma = (kappa, A1, A2), with the nominal
A1 = A cos(omega t), A2 = -A sin(omega t), which reproduces kappa + A sin(eta s - omega t).
"""

import numpy as np

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.base import FixedBasisShapeFunction


class Serpenoid(FixedBasisShapeFunction):
    """Whole-body serpenoid, linear in sigma = (kappa, A1, A2) with basis (1, sin, cos)."""

    family = 'serpenoid'
    names = ('kappa', 'A1', 'A2')

    def __init__(self, arc_length: np.ndarray, spatial_frequency: float = 1.5) -> None:
        """Create the shape function over joints at arc lengths `arc_length`.

        :param arc_length: s of each driven joint (see :func:`body_arc_length`).
        :param spatial_frequency: eta of the basis.
        """
        self.s = np.asarray(arc_length, dtype=float)
        self.n_joints = self.s.size
        self._eta = None
        self._set_eta(spatial_frequency)

    def _set_eta(self, eta: float) -> None:
        if eta != self._eta:
            self._eta = eta
            self._set_basis(np.stack([np.ones_like(self.s), np.sin(eta * self.s),
                                      np.cos(eta * self.s)], axis=1))

    def configure(self, gait: GaitParameters) -> None:
        """Rebuild the basis for the gait's spatial frequency."""
        self._set_eta(gait.spatial_frequency)

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """sigma_0 = (kappa, A cos(phase), -A sin(phase))."""
        return np.array([gait.offset, gait.amplitude * np.cos(phase),
                         -gait.amplitude * np.sin(phase)])

    def nominal_phase_derivative(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """d sigma_0 / d phase = (0, -A sin(phase), -A cos(phase))."""
        return np.array([0.0, -gait.amplitude * np.sin(phase), -gait.amplitude * np.cos(phase)])
