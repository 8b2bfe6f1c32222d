"""Live tuning without jumps: gains, forcing terms and limits move to new values gradually.

ros2_controllers' admittance controller is known to make the command jump when its gains are
changed at run time. Here the new values are reached by linear interpolation over a ramp
time, each tick swapping in fresh dynamics, forcing and limits objects (the controller
prepares its hot path again when they change identity).
"""

from dataclasses import replace

import numpy as np

from shape_compliance.control import Controller
from shape_compliance.dynamics import ShapeGains
from shape_compliance.forcing import ShapeForcing


def _mix(a, b, alpha: float):
    return np.asarray(a, dtype=float) * (1.0 - alpha) + np.asarray(b, dtype=float) * alpha


def _vector(value, n: int) -> np.ndarray:
    return np.zeros(n) if value is None else np.asarray(value, dtype=float)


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
        g0, g1 = dyn0.gains, dyn1.gains
        ctl.dynamics = type(dyn1)(ShapeGains(_mix(g0.mass, g1.mass, alpha),
                                             _mix(g0.damping, g1.damping, alpha),
                                             _mix(g0.stiffness, g1.stiffness, alpha)))
        n = force1.n_params
        ctl.forcing = ShapeForcing(
            n, force1.compliance_sign,
            _mix(_vector(force0.friction_offset, n), _vector(force1.friction_offset, n), alpha),
            _mix(_vector(force0.gravity_feedforward, n),
                 _vector(force1.gravity_feedforward, n), alpha),
            force1.compliant)
        ctl.limits = replace(
            lim1,
            position_lower=_mix(lim0.position_lower, lim1.position_lower, alpha),
            position_upper=_mix(lim0.position_upper, lim1.position_upper, alpha),
            velocity=float(_mix(lim0.velocity, lim1.velocity, alpha)))
        return False
