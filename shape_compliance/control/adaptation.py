"""Slow adaptation of the nominal shape sigma_0 (beyond the paper; Section VII's future work).

Shape compliance bends sigma_d away from sigma_0 while a shape force acts and lets it spring
back afterwards. When the force persists (a robot that keeps pressing on the same kind of
terrain), the nominal itself is off. A leaky integrator of the compliant deviation the force
asks for, K^-1 F, moves sigma_0 toward it:

    T d delta / dt = K^-1 F - delta,    |delta| <= max_deviation,    sigma_0' = sigma_0 + delta

with a time constant T of at least ten seconds, far slower than the shape dynamics (tenths
of a second) and than a wave cycle (seconds), so that contacts that come and go within a
cycle average out and only the persistent part adapts the nominal. Off by default: a
controller adapts only when it is given an adaptation.

The controller calls :meth:`offset` when it forms sigma_0 and :meth:`update` with each tick's
shape force (ShapeController.adaptation hook).
"""

import math
from typing import Optional, Sequence, Union

import numpy as np

#: Shortest allowed time constant [s]: adaptation must stay slow against the shape dynamics.
MIN_TIME_CONSTANT = 10.0


class NominalAdaptation:
    """Leaky integrator of K^-1 F_sigma, bounded, added to the nominal shape."""

    def __init__(self, stiffness: Union[float, Sequence[float], np.ndarray],
                 time_constant: float = 30.0, max_deviation: Union[float, np.ndarray] = 0.2,
                 n_params: Optional[int] = None) -> None:
        """Create the adaptation.

        :param stiffness: K per shape parameter, converting shape force to deviation.
        :param time_constant: T [s], at least :data:`MIN_TIME_CONSTANT`.
        :param max_deviation: bound on |delta| per parameter [parameter units].
        :param n_params: number of parameters when `stiffness` is a scalar.
        :raises ValueError: for a too short time constant or non-positive values.
        """
        k = np.asarray(stiffness, dtype=float).ravel()
        if k.size == 1 and n_params is not None:
            k = np.full(n_params, k[0])
        if not np.all(k > 0.0) or not np.all(np.isfinite(k)):
            raise ValueError('stiffness must be > 0 and finite')
        if not time_constant >= MIN_TIME_CONSTANT:
            raise ValueError(f'time_constant must be >= {MIN_TIME_CONSTANT} s')
        bound = np.broadcast_to(np.asarray(max_deviation, dtype=float), k.shape).copy()
        if not np.all(bound >= 0.0):
            raise ValueError('max_deviation must be >= 0')
        self.compliance = 1.0 / k
        self.time_constant = float(time_constant)
        self.max_deviation = bound
        self.delta = np.zeros(k.size)
        self._dt = None
        self._gain = 0.0

    @classmethod
    def for_dynamics(cls, dynamics, time_constant: float = 30.0,
                     max_deviation: Union[float, np.ndarray] = 0.2) -> 'NominalAdaptation':
        """An adaptation using the stiffness of a shape-space DMP.

        :param dynamics: a :class:`ShapeSpaceDMP` (per-parameter stiffness).
        :param time_constant: T [s].
        :param max_deviation: bound on |delta|.
        :return: the adaptation.
        """
        return cls(dynamics.gains.stiffness, time_constant, max_deviation)

    @property
    def offset(self) -> np.ndarray:
        """delta, the current change of the nominal shape."""
        return self.delta

    def update(self, shape_force: np.ndarray, dt: float) -> np.ndarray:
        """Integrate one tick of the shape force.

        :param shape_force: F_sigma of the tick.
        :param dt: tick [s].
        :return: the new delta.
        """
        if not np.isfinite(shape_force).all():
            # One corrupt reading must not poison the slow estimate for good: skip the tick.
            return self.delta
        if dt != self._dt:
            # Exact discretisation of the first-order lag for a force held over the tick.
            self._gain = 1.0 - math.exp(-dt / self.time_constant)
            self._dt = dt
        delta = self.delta + self._gain * (self.compliance * shape_force - self.delta)
        np.clip(delta, -self.max_deviation, self.max_deviation, out=delta)
        self.delta = delta
        return delta

    def reset(self) -> None:
        """Forget what was learned."""
        self.delta = np.zeros_like(self.delta)
