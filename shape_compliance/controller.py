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
        self._uses_jacobian_rate = isinstance(dynamics, ShapeSpaceAdmittance)
        self.rejected_commands = 0
        self.shape.configure(gait.current)
        self.reset()

    def reset(self) -> None:
        """Put the shape back on the nominal one (zero deviation) and clear history."""
        p = self.shape.n_params
        self.e = np.zeros(p)
        self.e_dot = np.zeros(p)
        self.shape.reset()
        self._command: Optional[np.ndarray] = None
        self.sigma_0 = self.shape.nominal(self.gait.current, self.gait.phase)
        self._zero_force = np.zeros(p)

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
        phase_before = gait.phase
        if gait.advance(dt):
            shape.configure(gait.current)
        phase = gait.phase
        sigma_0_before = self.sigma_0
        remap = shape.advance(phase_before, phase, sigma_0_before + self.e)
        if remap is not None:
            # Hand amplitudes on (eq. 16): sigma_d and its rate move with their windows.
            self.e = self.e[remap] + sigma_0_before[remap] - sigma_0_before
            self.e_dot = self.e_dot[remap]
        sigma_0 = shape.nominal(gait.current, phase)
        sigma_d = sigma_0 + self.e
        jac = shape.jacobian(sigma_d, phase)
        if effort is None:
            external = self._zero_force
        else:
            external = jac.T @ (self.effort_sign * effort[self.active])
        force = self.forcing(external)
        if self._uses_jacobian_rate:
            omega = gait.current.temporal_frequency
            jac_rate = shape.jacobian_phase_derivative(sigma_d, phase) * omega
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt, jac, jac_rate)
        else:
            self.e, self.e_dot = self.dynamics.step(self.e, self.e_dot, force, dt)
        sigma_d = np.clip(sigma_0 + self.e, lim.sigma_lower, lim.sigma_upper)
        clipped = sigma_d != sigma_0 + self.e
        if clipped.any():
            self.e = sigma_d - sigma_0
            self.e_dot[clipped] = 0.0
        self.sigma_0 = sigma_0
        command = self.hold.copy()
        command[self.active] = shape.evaluate(sigma_d, phase)
        command = self._limit(command, dt)
        sigma_0_rate = shape.nominal_phase_derivative(gait.current, phase) * \
            gait.current.temporal_frequency
        return ControlOutput(command, sigma_0, sigma_d, sigma_0_rate + self.e_dot, external,
                             force, phase)

    def _limit(self, command: np.ndarray, dt: float) -> np.ndarray:
        lim = self.limits
        if not np.all(np.isfinite(command)):
            self.rejected_commands += 1
            held = self._command if self._command is not None else self.nominal_command()
            self.e[:] = 0.0
            self.e_dot[:] = 0.0
            return held.copy()
        if self._command is not None:
            step = lim.velocity * dt
            command = np.clip(command, self._command - step, self._command + step)
        command = np.clip(command, lim.position_lower, lim.position_upper)
        self._command = command
        return command
