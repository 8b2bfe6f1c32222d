"""Live tuning without jumps: gains, forcing terms and limits move to new values gradually.

ros2_controllers' admittance controller is known to make the command jump when its gains are
changed at run time. Here the new values are reached by linear interpolation over a ramp
time, each tick swapping in fresh dynamics, forcing and limits objects (the controller
prepares its hot path again when they change identity).
"""

from dataclasses import Field, fields
from typing import Any, TypeVar

import numpy as np

from shape_compliance.control.interface import Controller

T = TypeVar('T')


def blended(start: T, target: T, alpha: float) -> T:
    """`target`'s dataclass with each tunable field `alpha` of the way from `start`'s value.

    A field is tunable when both values are floating point (scalars or arrays of the same
    shape) and finite, unless its metadata says ``{'tuning': 'switch'}``. Every other field
    (counts, flags, masks, signs, infinite bounds) takes the target's value at once. Going by
    the dataclass's fields, a field added later is ramped without a change here.

    :param start: the values in force when the ramp began.
    :param target: the values to reach (same dataclass).
    :param alpha: 0 (start) to 1 (target).
    :return: a new instance, made through the dataclass's constructor (and its checks).
    """
    values = {}
    for spec in fields(target):
        if not spec.init:
            continue
        a, b = getattr(start, spec.name), getattr(target, spec.name)
        values[spec.name] = _between(a, b, alpha) if _tunable(spec, a, b) else b
    return type(target)(**values)


def _tunable(spec: Field, a: Any, b: Any) -> bool:
    if spec.metadata.get('tuning') == 'switch':
        return False
    a, b = np.asarray(a), np.asarray(b)
    return a.dtype.kind == 'f' and b.dtype.kind == 'f' and a.shape == b.shape and \
        bool(np.all(np.isfinite(a)) and np.all(np.isfinite(b)))


def _between(a: Any, b: Any, alpha: float) -> Any:
    mixed = np.asarray(a, dtype=float) * (1.0 - alpha) + np.asarray(b, dtype=float) * alpha
    return float(mixed) if mixed.ndim == 0 else mixed


class TuningRamp:
    """Moves a running controller's tunables toward those of a freshly built one."""

    def __init__(self, controller: Controller, target: Controller, duration: float) -> None:
        """Start a ramp.

        :param controller: the running controller (ShapeController or CPGController).
        :param target: a controller built from the new parameters (same structure).
        :param duration: ramp time [s]; 0 applies the new values at once.
        """
        self.controller = controller
        self.duration = max(float(duration), 0.0)
        self.elapsed = 0.0
        self._from = (controller.dynamics, controller.forcing, controller.limits)
        self._to = (target.dynamics, target.forcing, target.limits)
        # The adaptation of sigma_0 converts force with the stiffness: it follows the new one.
        self._adaptation = target.adaptation
        # Goal ramp rates bound a motion already; they take effect at once.
        controller.gait.rates = target.gait.rates

    @property
    def done(self) -> bool:
        """True once the target values are in force."""
        return self.elapsed >= self.duration

    def step(self, dt: float) -> bool:
        """Advance the ramp by `dt` seconds and apply the blended values.

        :param dt: time since the last step [s].
        :return: True when the ramp has finished.
        """
        self.elapsed += dt
        alpha = 1.0 if self.duration <= 0.0 else min(self.elapsed / self.duration, 1.0)
        ctl = self.controller
        (dyn0, force0, lim0), (dyn1, force1, lim1) = self._from, self._to
        if alpha >= 1.0:
            ctl.dynamics, ctl.forcing, ctl.limits = dyn1, force1, lim1
            adaptation = ctl.adaptation
            if adaptation is not None and self._adaptation is not None:
                adaptation.compliance = self._adaptation.compliance.copy()
            return True
        ctl.dynamics = type(dyn1)(blended(dyn0.gains, dyn1.gains, alpha))
        ctl.forcing = blended(force0, force1, alpha)
        ctl.limits = blended(lim0, lim1, alpha)
        return False
