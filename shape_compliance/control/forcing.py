"""The terms of the shape force F_sigma (Sections IV-VI).

    F_sigma = mask * (sign * J^T tau_ext - F_offset + F_g)

- J^T tau_ext, the measured external torques mapped into shape forces (eq. 9's tau'_ext);
- F_offset, the "feed-forward frictional model" of Section VI: the shape force that free
  locomotion produces on its own, subtracted so that the nominal shape holds when nothing
  but ground friction acts (see :class:`OffsetEstimator` for how it is measured);
- F_g, the gravity feed-forward of Section V (the shape force the robot's own weight
  produces in its nominal stance);
- sign = -1 gives the hexapod's anti-compliance, F_sigma = F_g - J^T tau_ext;
- mask selects the compliant parameters (Fig. 2 makes only the amplitudes compliant).
"""

from dataclasses import dataclass, field
from typing import Optional

import numpy as np


@dataclass
class ShapeForcing:
    """Composes the shape force from the measured one."""

    n_params: int
    # +1 or -1 only: a live change swaps it at once (see shape_compliance.control.tuning).
    compliance_sign: float = field(default=1.0, metadata={'tuning': 'switch'})
    friction_offset: Optional[np.ndarray] = None
    gravity_feedforward: Optional[np.ndarray] = None
    compliant: Optional[np.ndarray] = None
    _constant: np.ndarray = field(init=False, repr=False)
    _mask: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        if self.compliance_sign not in (1.0, -1.0):
            raise ValueError('compliance_sign must be +1 (compliant) or -1 (anti-compliant)')
        for name in ('friction_offset', 'gravity_feedforward'):
            value = getattr(self, name)
            # None is no term: kept as zeros, so that every forcing has the same fields.
            value = np.zeros(self.n_params) if value is None else np.asarray(value, dtype=float)
            if value.shape != (self.n_params,) or not np.all(np.isfinite(value)):
                raise ValueError(f'{name} must be {self.n_params} finite values')
            setattr(self, name, value)
        self._constant = self.gravity_feedforward - self.friction_offset
        mask = np.ones(self.n_params, bool) if self.compliant is None else \
            np.asarray(self.compliant, dtype=bool)
        if mask.shape != (self.n_params,):
            raise ValueError(f'compliant must have {self.n_params} entries')
        self.compliant = mask
        self._mask = mask.astype(float)

    def __call__(self, external: np.ndarray) -> np.ndarray:
        """Shape force from the measured shape force J^T tau_ext.

        :param external: J^T tau_ext, shape (n_params,).
        :return: F_sigma, zero on non-compliant parameters.
        """
        return self._mask * (self.compliance_sign * external + self._constant)


class OffsetEstimator:
    """Running mean of the measured shape force during free locomotion.

    Section VI chooses F_offset "so that the mechanism maintained its nominal shape during
    unconstrained locomotion": run the gait open-loop on open ground (no pegs) for a few
    wave cycles, feed every J^T tau_ext here, and use the mean as F_offset. The mean of a
    whole number of cycles removes the periodic part and keeps the persistent bias.
    """

    def __init__(self, n_params: int) -> None:
        """Start an empty estimate for `n_params` shape parameters."""
        self.total = np.zeros(n_params)
        self.count = 0

    def add(self, external: np.ndarray) -> None:
        """Accumulate one sample of J^T tau_ext."""
        self.total += external
        self.count += 1

    @property
    def offset(self) -> np.ndarray:
        """The current estimate of F_offset (zeros before any sample)."""
        return self.total / max(self.count, 1)
