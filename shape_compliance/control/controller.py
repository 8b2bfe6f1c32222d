"""A shape controller: shape function + shape dynamics + forcing + command limits.

One tick (the rule, free of ROS; the node only does plumbing):

    nominal gait advances (ramps, phase)  ->  sigma_0
    tau_ext = effort_sign * effort        ->  tau'_ext = J^T tau_ext  ->  F_sigma
    integrate M e_dd + B e_d + K e = F_sigma one fixed step, e = sigma_d - sigma_0
    sigma_d bounded  ->  theta_d = h(sigma_d)  ->  joint position and velocity limits

A command that is not finite is never returned: the previous command is held and the
integrator reset, and the event is counted.
"""

from typing import Optional, Sequence, Union

import numpy as np

from shape_compliance.control.interface import ControlOutput
from shape_compliance.control.dynamics import ShapeSpaceAdmittance, ShapeSpaceDMP
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, NominalGait
from shape_compliance.control.limits import CommandLimiter, CommandLimits, LimitedCommands
from shape_compliance.shapes.base import ShapeFunction

__all__ = ['CommandLimits', 'ControlOutput', 'ShapeController']


class ShapeController(LimitedCommands):
    """Shape-based compliant controller over a chain of `n_joints` joints.

    Implements :class:`shape_compliance.control.interface.Controller`.
    """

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
        self._limiter = CommandLimiter(limits)
        self.effort_sign = float(effort_sign)
        #: Optional slow adaptation of sigma_0 (shape_compliance.control.adaptation); None: off.
        self.adaptation = None
        # Hot-path preparations: a slice indexes faster than an index array and shapes that
        # do not recirculate need no advance() call. What depends on the dynamics and the
        # limits is prepared again whenever those are swapped (the node tunes them live).
        self._active_index = _as_slice(self.active)
        self._recirculates = type(shape).advance is not ShapeFunction.advance
        self._linear = bool(shape.linear)
        # sigma_0's rate is zero for shape functions whose sigma_0 never depends on the phase.
        self._nominal_moves = bool(shape.nominal_depends_on_phase)
        self._prepared_dynamics = None
        self.shape.configure(gait.current)
        self.reset()

    def reset(self) -> None:
        """Put the shape back on the nominal one (zero deviation) and clear history."""
        p = self.shape.n_params
        self.e = np.zeros(p)
        self.e_dot = np.zeros(p)
        self.shape.reset()
        self._limiter.forget()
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
        self._limiter.start_from(positions, self.n_joints)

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
        return self._limiter.within_position(theta)

    def step(self, dt: float, effort: Optional[np.ndarray]) -> ControlOutput:
        """Advance one control period.

        :param dt: period [s], > 0.
        :param effort: measured effort of every joint [N m]; None when feedback is missing,
            in which case no external force is integrated and the shape relaxes to nominal.
        :return: the tick's output; `command` is finite and within the limits.
        """
        shape, gait = self.shape, self.gait
        if self.dynamics is not self._prepared_dynamics:
            self._prepare_dynamics()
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
        if self._uses_jacobian_rate:
            omega = gait.current.temporal_frequency
            jac_rate = shape.jacobian_phase_derivative(sigma_d, phase) * omega
            jac_accel = None if self._jacobian_accel is None else \
                self._jacobian_accel(sigma_d, phase) * (omega * omega)
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt, jac, jac_rate,
                                                    jac_accel)
        else:
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt)
        sigma_d = sigma_0 + self.e
        bounded = self._limiter.bound_shape(sigma_d)
        if bounded is not None:
            sigma_d, clipped = bounded
            self.e = sigma_d - sigma_0
            self.e_dot[clipped] = 0.0
        self.sigma_0 = sigma_0
        command = self.hold.copy()
        command[self._active_index] = shape.evaluate(sigma_d, phase)
        command = self._limiter.limit(command, dt)
        if command is None:
            command = self._refused()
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
        self._jacobian_accel = self.shape.jacobian_phase_second_derivative \
            if self._uses_jacobian_rate else None

    def _refused(self) -> np.ndarray:
        """What goes out instead of a command that was not finite."""
        # Not finite: hold the previous command and restart the integrator from nominal.
        held = self._limiter.held(self.nominal_command)
        self.e[:] = 0.0
        self.e_dot[:] = 0.0
        return held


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
