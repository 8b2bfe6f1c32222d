"""A shape controller: shape function + shape dynamics + forcing + command limits.

One tick (the rule, free of ROS; the node only does plumbing):

    nominal gait advances (ramps, phase)  ->  sigma_0
    tau_ext = effort_sign * effort        ->  tau'_ext = J^T tau_ext  ->  F_sigma
    integrate M e_dd + B e_d + K e = F_sigma one fixed step, e = sigma_d - sigma_0
    sigma_d bounded  ->  theta_d = h(sigma_d)  ->  joint position and velocity limits

A command that is not finite is never returned: the previous command is held and the
integrator reset, and the event is counted.
"""

from dataclasses import dataclass
import math
from typing import Optional, Sequence, Union

import numpy as np

from shape_compliance.dynamics import ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, NominalGait
from shape_compliance.shapes.base import ShapeFunction


@dataclass
class CommandLimits:
    """Bounds on what leaves the controller."""

    position_lower: Union[float, np.ndarray] = -np.pi / 2
    position_upper: Union[float, np.ndarray] = np.pi / 2
    velocity: float = 10.0                    # largest |d theta_d / dt| [rad/s]
    sigma_lower: Union[float, np.ndarray] = -np.inf
    sigma_upper: Union[float, np.ndarray] = np.inf


@dataclass
class ControlOutput:
    """What one tick produced (arrays are the controller's own: copy to keep them)."""

    command: np.ndarray            # theta_d for every joint [rad]
    nominal: np.ndarray            # sigma_0
    desired: np.ndarray            # sigma_d
    desired_velocity: np.ndarray   # d sigma_d / dt
    external_force: np.ndarray     # J^T tau_ext
    shape_force: np.ndarray        # F_sigma
    phase: float                   # carrier phase [rad]


class ShapeController:
    """Shape-based compliant controller over a chain of `n_joints` joints."""

    def __init__(self, shape: ShapeFunction, dynamics: Union[ShapeSpaceDMP, ShapeSpaceAdmittance],
                 forcing: ShapeForcing, gait: NominalGait, n_joints: int,
                 active_joints: Optional[Sequence[int]] = None,
                 hold_positions: Optional[np.ndarray] = None,
                 limits: Optional[CommandLimits] = None, effort_sign: float = -1.0) -> None:
        """Assemble a controller.

        :param shape: the shape function over the active joints.
        :param dynamics: eq. (9) or eq. (10) dynamics for its parameters.
        :param forcing: how the measured shape force becomes F_sigma.
        :param gait: the nominal gait (ramps and phase).
        :param n_joints: number of joints commanded.
        :param active_joints: indices of the joints the shape function drives (default all).
        :param hold_positions: command for the other joints [rad] (default 0).
        :param limits: command limits.
        :param effort_sign: tau_ext = effort_sign * measured effort. Series-elastic modules
            report the torque their spring applies to the link, which opposes the external
            torque at rest, hence the default -1.
        """
        self.shape = shape
        self.dynamics = dynamics
        self.forcing = forcing
        self.gait = gait
        self.n_joints = n_joints
        self.active = np.arange(n_joints) if active_joints is None else \
            np.asarray(active_joints, dtype=int)
        if self.active.size != shape.n_joints:
            raise ValueError(f'the {shape.family} shape function drives {shape.n_joints} '
                             f'joints but {self.active.size} active joints were given')
        if self.active.size and (self.active.min() < 0 or self.active.max() >= n_joints):
            raise ValueError('active joint index out of range')
        self.hold = np.zeros(n_joints) if hold_positions is None else \
            np.asarray(hold_positions, dtype=float)
        self.limits = limits or CommandLimits()
        self.effort_sign = float(effort_sign)
        #: Optional slow adaptation of sigma_0 (shape_compliance.adaptation); None: off.
        self.adaptation = None
        self.rejected_commands = 0
        # Hot-path preparations: a slice indexes faster than an index array and shapes that
        # do not recirculate need no advance() call. What depends on the dynamics and the
        # limits is prepared again whenever those are swapped (the node tunes them live).
        self._active_index = _as_slice(self.active)
        self._recirculates = type(shape).advance is not ShapeFunction.advance
        self._linear = bool(shape.linear)
        # Shape functions whose sigma_0 never depends on the phase may say so
        # (nominal_depends_on_phase = False); sigma_0's rate is then zero.
        self._nominal_moves = bool(getattr(shape, 'nominal_depends_on_phase', True))
        self._prepared_dynamics = None
        self._prepared_bounds = (None, None, None)
        self.shape.configure(gait.current)
        self.reset()

    def reset(self) -> None:
        """Put the shape back on the nominal one (zero deviation) and clear history."""
        p = self.shape.n_params
        self.e = np.zeros(p)
        self.e_dot = np.zeros(p)
        self.shape.reset()
        self._command: Optional[np.ndarray] = None
        self.sigma_0 = self._nominal(self.gait.phase)
        self._zero_force = np.zeros(p)

    def _nominal(self, phase: float) -> np.ndarray:
        sigma_0 = self.shape.nominal(self.gait.current, phase)
        if self.adaptation is not None:
            sigma_0 = sigma_0 + self.adaptation.offset
        return sigma_0

    def start_from(self, positions: np.ndarray) -> None:
        """Take the measured joint positions as the previous command.

        The velocity limit then carries the robot from wherever it is onto the shape instead
        of letting the first command jump there.

        :param positions: measured angle of every joint [rad].
        """
        positions = np.asarray(positions, dtype=float)
        if positions.shape == (self.n_joints,) and np.all(np.isfinite(positions)):
            self._command = np.clip(positions, self.limits.position_lower,
                                    self.limits.position_upper)

    def set_goal(self, goal: GaitParameters) -> None:
        """Ramp the nominal gait toward `goal` (validated by the caller's safety envelope)."""
        self.gait.set_target(goal)

    @property
    def sigma_d(self) -> np.ndarray:
        """The desired shape parameters now."""
        return self.sigma_0 + self.e

    def nominal_command(self) -> np.ndarray:
        """theta_0 = h(sigma_0) on every joint, within the position limits."""
        theta = self.hold.copy()
        theta[self.active] = self.shape.evaluate(self.sigma_0, self.gait.phase)
        return np.clip(theta, self.limits.position_lower, self.limits.position_upper)

    def step(self, dt: float, effort: Optional[np.ndarray]) -> ControlOutput:
        """Advance one control period.

        :param dt: period [s], > 0.
        :param effort: measured effort of every joint [N m]; None when feedback is missing,
            in which case no external force is integrated and the shape relaxes to nominal.
        :return: the tick's output; `command` is finite and within the limits.
        """
        shape, gait, lim = self.shape, self.gait, self.limits
        if self.dynamics is not self._prepared_dynamics:
            self._prepare_dynamics()
        bounds = self._prepared_bounds
        if lim is not bounds[0] or lim.sigma_lower is not bounds[1] or \
                lim.sigma_upper is not bounds[2]:
            self._prepare_bounds()
        phase_before = gait.phase
        if gait.advance(dt):
            shape.configure(gait.current)
        phase = gait.phase
        sigma_0_before = self.sigma_0
        if self._recirculates:
            remap = shape.advance(phase_before, phase, sigma_0_before + self.e)
            if remap is not None:
                # Hand amplitudes on (eq. 16): sigma_d and its rate move with their windows.
                self.e = self.e[remap] + sigma_0_before[remap] - sigma_0_before
                self.e_dot = self.e_dot[remap]
        sigma_0 = shape.nominal(gait.current, phase)
        if self.adaptation is not None:
            sigma_0 = sigma_0 + self.adaptation.offset
        # J of a linear shape function does not depend on sigma: skip forming sigma_d.
        sigma_d = sigma_0 if self._linear else sigma_0 + self.e
        jac = shape.jacobian(sigma_d, phase)
        if effort is None:
            external = self._zero_force
        else:
            external = effort[self._active_index] @ jac     # J^T tau, without a transpose
            external *= self.effort_sign
        force = self.forcing(external)
        if self.adaptation is not None:
            self.adaptation.update(force, dt)
        if self._fast_dmp:
            self._dmp_step(force, dt)
        elif self._uses_jacobian_rate:
            omega = gait.current.temporal_frequency
            jac_rate = shape.jacobian_phase_derivative(sigma_d, phase) * omega
            jac_accel = None if self._jacobian_accel is None else \
                self._jacobian_accel(sigma_d, phase) * (omega * omega)
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt, jac, jac_rate,
                                                    jac_accel)
        else:
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt)
        sigma_d = sigma_0 + self.e
        if self._sigma_bounded:
            bounded = np.minimum(np.maximum(sigma_d, lim.sigma_lower), lim.sigma_upper)
            clipped = bounded != sigma_d
            if clipped.any():
                sigma_d = bounded
                self.e = sigma_d - sigma_0
                self.e_dot[clipped] = 0.0
        self.sigma_0 = sigma_0
        command = self.hold.copy()
        command[self._active_index] = shape.evaluate(sigma_d, phase)
        command = self._limit(command, dt)
        if self._nominal_moves:
            rate = shape.nominal_phase_derivative(gait.current, phase) * \
                gait.current.temporal_frequency
            rate += self.e_dot
        else:
            rate = self.e_dot.copy()
        return ControlOutput(command, sigma_0, sigma_d, rate, external, force, phase)

    def _prepare_dynamics(self) -> None:
        dynamics = self.dynamics
        self._prepared_dynamics = dynamics
        self._uses_jacobian_rate = isinstance(dynamics, ShapeSpaceAdmittance)
        # Exact eq. (9) for a basis that moves in time needs J_dd too (travelling windows).
        self._jacobian_accel = getattr(self.shape, 'jacobian_phase_second_derivative', None) \
            if self._uses_jacobian_rate else None
        self._fast_dmp = type(dynamics) is ShapeSpaceDMP
        self._dmp_key = None

    def _prepare_bounds(self) -> None:
        lim = self.limits
        # Compared by identity; holding the objects keeps their ids from being recycled.
        self._prepared_bounds = (lim, lim.sigma_lower, lim.sigma_upper)
        self._sigma_bounded = bool(np.any(np.isfinite(lim.sigma_lower)) or
                                   np.any(np.isfinite(lim.sigma_upper)))

    def _dmp_step(self, force: np.ndarray, dt: float) -> None:
        """dynamics.implicit_euler_step for diagonal gains as one cached linear map.

        Backward Euler is linear in (e, e_dot, F): e_dot' = k1 e_dot + k2 (F - K e) and
        e' = e + dt e_dot', with k1 = M / D, k2 = dt / D, D = M + dt B + dt^2 K; one matrix
        product replaces the seven element-wise operations. The matrix follows a change of dt
        or of the gains object; gains are never edited in place (the node swaps whole
        dynamics objects).
        """
        g = self.dynamics.gains
        key = self._dmp_key
        if key is None or dt != key[0] or g is not key[1]:
            den = g.mass + dt * g.damping + dt * dt * g.stiffness
            keep, gain = g.mass / den, dt / den
            p = keep.size
            rate = np.hstack([np.diag(-gain * g.stiffness), np.diag(keep), np.diag(gain)])
            position = rate * dt
            position[:, :p] += np.eye(p)
            self._dmp_map = np.vstack([position, rate])
            self._dmp_key = (dt, g)
            self._dmp_p = p
        x = self._dmp_map @ np.concatenate((self.e, self.e_dot, force))
        p = self._dmp_p
        self.e = x[:p]
        self.e_dot = x[p:]

    def _limit(self, command: np.ndarray, dt: float) -> np.ndarray:
        lim = self.limits
        # A finite sum implies finite entries (NaN and inf propagate); only a sum that is not
        # finite needs the element-wise check.
        if not (math.isfinite(command.sum()) or np.all(np.isfinite(command))):
            self.rejected_commands += 1
            held = self._command if self._command is not None else self.nominal_command()
            self.e[:] = 0.0
            self.e_dot[:] = 0.0
            return held.copy()
        if self._command is not None:
            step = lim.velocity * dt
            prev = self._command
            _clip(command, prev - step, prev + step, out=command)
        _clip(command, lim.position_lower, lim.position_upper, out=command)
        self._command = command
        return command


def _clip_fallback(a: np.ndarray, lower, upper, out: np.ndarray) -> np.ndarray:
    np.maximum(a, lower, out=out)
    return np.minimum(out, upper, out=out)


# np.clip's Python wrapper costs several times the clip itself on arrays this small; its
# ufunc is used where this numpy has one (same result: minimum(maximum(a, lower), upper)).
_clip = getattr(getattr(np, '_core', None), 'umath', None)
_clip = getattr(_clip, 'clip', None)
if not isinstance(_clip, np.ufunc):
    _clip = _clip_fallback


def _as_slice(index: np.ndarray):
    """`index` as an equivalent slice when it is an arithmetic progression, else itself."""
    if index.size == 0:
        return index
    if index.size == 1:
        return slice(int(index[0]), int(index[0]) + 1)
    stride = int(index[1] - index[0])
    if stride > 0 and np.all(np.diff(index) == stride):
        return slice(int(index[0]), int(index[-1]) + 1, stride)
    return index
