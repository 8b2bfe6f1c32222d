"""CPG baselines of Section VI (after Ijspeert and Crespi 2007), with the shape controller's API.

One phase oscillator per in-plane joint, all at the gait's temporal frequency omega, coupled
to their nearest neighbours with phase biases that make the travelling wave sin(eta s - omega t):

    dphi_i/dt = omega + w sum_{j = i +- 1} sin(phi_j - phi_i - b_ij),   b_ij = -eta (s_j - s_i)
    theta_i   = kappa + r_i sin(phi_i)

(phi_i = omega t - eta s_i + pi on the wave, so the tail lags by eta * delta_s per joint). The
coupling is not weighted by the neighbour's amplitude as in the original: the forced variant
can drive an amplitude through zero, which would flip an amplitude-weighted coupling.

Amplitudes follow critically damped dynamics toward the estimated amplitudes R_i,
r_dd = a (a/4 (R_i - r_i) - r_d), i.e. M r_dd + B r_d + K (r - R) = F with M = 1, B = a,
K = a^2 / 4. The "simple fitting procedure" for R_i is the serpenoid's amplitude at each joint:
the gait's `amplitude` (or per-oscillator `window_amplitudes`).

"CPG with force" drives the same amplitude dynamics, with the nine-window controller's M, B, K,
by that controller's amplitude force: F = J^T tau_ext - F_offset with the Jacobian of windows
fixed at the joints, d theta_i / d r_i = sin(phi_i), so F_i = sin(phi_i) tau_ext_i. With force
the CPG's amplitude dynamics are the nine-window DMP's, except that its windows do not travel.
"""

from typing import Optional, Sequence

import numpy as np

from shape_compliance.control.adaptation import NominalAdaptation
from shape_compliance.control.interface import ControlOutput
from shape_compliance.control.dynamics import ShapeGains, ShapeSpaceDMP
from shape_compliance.control.forcing import ShapeForcing
from shape_compliance.gait import GaitParameters, NominalGait
from shape_compliance.control.limits import CommandLimiter, CommandLimits, LimitedCommands
from shape_compliance.shapes.base import ShapeFunction


def wave_phases(phase: float, spatial_frequency: float, arc_length: np.ndarray) -> np.ndarray:
    """The oscillator phases on the nominal wave: phi_i = phase - eta s_i + pi.

    :param phase: the gait's carrier phase [rad].
    :param spatial_frequency: eta.
    :param arc_length: s of the oscillators' joints.
    :return: phi_i [rad].
    """
    return phase - spatial_frequency * arc_length + np.pi


class OscillatorAmplitudes(ShapeFunction):
    """The CPG seen as a shape function: windows fixed at the joints, theta_i = r_i sin(phi_i).

    The oscillator phases are the controller's state (set by it every tick); the carrier phase
    argument is ignored. On the wave every phi_i advances one for one with the carrier phase.
    """

    family = 'cpg'
    linear = True
    #: R_i follows the gait's amplitudes, not the phase.
    nominal_depends_on_phase = False

    def __init__(self, n_oscillators: int) -> None:
        """Create the map for `n_oscillators` oscillators (one per driven joint)."""
        self.n_joints = n_oscillators
        # Per-oscillator estimated amplitudes travel as the gait's window_amplitudes.
        self.n_windows = n_oscillators
        self.names = tuple(f'r{i + 1}' for i in range(n_oscillators))
        self.phases = np.zeros(n_oscillators)
        self._nominal_gait = None

    def evaluate(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """theta_i = r_i sin(phi_i) (offset excluded)."""
        return sigma * np.sin(self.phases)

    def jacobian(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """J = diag(sin(phi_i))."""
        return np.diag(np.sin(self.phases))

    def jacobian_phase_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """diag(cos(phi_i)): on the wave the oscillator phases move with the carrier."""
        return np.diag(np.cos(self.phases))

    def jacobian_phase_second_derivative(self, sigma: np.ndarray, phase: float) -> np.ndarray:
        """-diag(sin(phi_i))."""
        return -np.diag(np.sin(self.phases))

    def nominal(self, gait: GaitParameters, phase: float) -> np.ndarray:
        """R_i: the gait's per-oscillator amplitudes or its `amplitude` for all."""
        if gait is not self._nominal_gait:
            nominal = gait.window_amplitude_array(self.n_joints).copy()
            nominal.flags.writeable = False
            self._nominal, self._nominal_gait = nominal, gait
        return self._nominal


class CPGController(LimitedCommands):
    """Phase-oscillator controller; a :class:`shape_compliance.control.interface.Controller`."""

    #: The CPG has no slow adaptation of its nominal amplitudes.
    adaptation: Optional[NominalAdaptation] = None

    def __init__(self, gait: NominalGait, n_joints: int, active_joints: Sequence[int],
                 arc_length: np.ndarray, amplitude_gains: ShapeGains,
                 forcing: Optional[ShapeForcing] = None, coupling: float = 4.0,
                 limits: Optional[CommandLimits] = None, effort_sign: float = -1.0,
                 hold_positions: Optional[np.ndarray] = None) -> None:
        """Assemble the CPG.

        :param gait: the nominal gait (omega, eta, amplitude, offset; ramps and phase).
        :param n_joints: number of joints commanded.
        :param active_joints: the joints with an oscillator (the in-plane joints).
        :param arc_length: s of those joints (body arc length, 0 at the head).
        :param amplitude_gains: M, B, K of the amplitude dynamics, one per oscillator.
        :param forcing: the amplitude force (CPG with force); None for the plain CPG.
        :param coupling: w, nearest-neighbour coupling strength [rad/s].
        :param limits: command limits.
        :param effort_sign: tau_ext = effort_sign * effort (as for the shape controller).
        :param hold_positions: command of the joints without an oscillator (default 0).
        """
        self.gait = gait
        self.n_joints = n_joints
        self.active = np.asarray(active_joints, dtype=int)
        self.s = np.asarray(arc_length, dtype=float)
        if self.s.shape != self.active.shape or self.active.size < 2:
            raise ValueError('one arc length per oscillator, at least two oscillators')
        # The amplitude dynamics as a shape-space DMP, so that a node can swap `dynamics`
        # (live gain tuning) on either kind of controller.
        self.dynamics = ShapeSpaceDMP(amplitude_gains)
        self.force_driven = forcing is not None
        n = self.active.size
        self.forcing = forcing if forcing is not None else ShapeForcing(n)
        if self.forcing.n_params != n:
            raise ValueError(f'the forcing must have {n} parameters')
        if not coupling > 0.0:
            raise ValueError('coupling must be > 0')
        self.coupling = float(coupling)
        self._limiter = CommandLimiter(limits)
        self.effort_sign = float(effort_sign)
        self.hold = np.zeros(n_joints) if hold_positions is None else \
            np.asarray(hold_positions, dtype=float)
        self.shape = OscillatorAmplitudes(n)
        self._ds = np.diff(self.s)
        self._zero_force = np.zeros(n)
        self.reset()

    @property
    def gains(self) -> ShapeGains:
        """M, B, K of the amplitude dynamics."""
        return self.dynamics.gains

    @property
    def names(self):
        """Names of the amplitude parameters (r1, r2, ...)."""
        return self.shape.names

    @property
    def phases(self) -> np.ndarray:
        """The oscillator phases phi_i [rad]."""
        return self.shape.phases

    def reset(self) -> None:
        """Oscillators on the nominal wave at the gait's phase, amplitudes at R, at rest."""
        gait = self.gait
        self.shape.phases = wave_phases(gait.phase, gait.current.spatial_frequency, self.s)
        self.r = self.shape.nominal(gait.current, gait.phase).copy()
        self.r_dot = np.zeros_like(self.r)
        self._limiter.forget()

    def start_from(self, positions: np.ndarray) -> None:
        """Take the measured joint positions as the previous command (see ShapeController).

        :param positions: measured angle of every joint [rad].
        """
        self._limiter.start_from(positions, self.n_joints)

    def set_state(self, phases: Optional[np.ndarray] = None,
                  amplitudes: Optional[np.ndarray] = None,
                  amplitude_rates: Optional[np.ndarray] = None) -> None:
        """Put the oscillators in a given state (tests, warm starts).

        :param phases: phi_i [rad].
        :param amplitudes: r_i [rad].
        :param amplitude_rates: r_dot_i [rad/s].
        """
        if phases is not None:
            self.shape.phases = np.array(phases, dtype=float)
        if amplitudes is not None:
            self.r = np.array(amplitudes, dtype=float)
        if amplitude_rates is not None:
            self.r_dot = np.array(amplitude_rates, dtype=float)

    def set_goal(self, goal: GaitParameters) -> None:
        """Ramp the nominal gait toward `goal`."""
        self.gait.set_target(goal)

    @property
    def sigma_0(self) -> np.ndarray:
        """The estimated amplitudes R_i now."""
        return self.shape.nominal(self.gait.current, self.gait.phase)

    @property
    def sigma_d(self) -> np.ndarray:
        """The oscillator amplitudes r_i now."""
        return self.r

    def phase_errors(self) -> np.ndarray:
        """phi_{i+1} - phi_i + eta delta_s, wrapped to (-pi, pi]: zero on the wave."""
        eta = self.gait.current.spatial_frequency
        err = np.diff(self.shape.phases) + eta * self._ds
        return np.angle(np.exp(1j * err))

    def nominal_command(self) -> np.ndarray:
        """kappa + R_i sin(phi_i) on the oscillator joints, within the position limits."""
        theta = self.hold.copy()
        theta[self.active] = self.gait.current.offset + \
            self.shape.evaluate(self.sigma_0, self.gait.phase)
        return self._limiter.within_position(theta)

    def step(self, dt: float, effort: Optional[np.ndarray]) -> ControlOutput:
        """Advance one control period.

        :param dt: period [s], > 0.
        :param effort: measured effort of every joint [N m], or None (no force integrated).
        :return: the tick's output (desired = r, nominal = R, phase = the gait's phase).
        """
        gait = self.gait
        gait.advance(dt)
        cur = gait.current
        phi = self.shape.phases
        # Nearest-neighbour coupling: err_i = 0 when phi_{i+1} lags phi_i by eta * delta_s.
        err = np.sin(phi[1:] - phi[:-1] + cur.spatial_frequency * self._ds)
        rate = np.full(phi.size, cur.temporal_frequency)
        rate[:-1] += self.coupling * err
        rate[1:] -= self.coupling * err
        phi = phi + dt * rate
        self.shape.phases = phi
        sin_phi = np.sin(phi)
        if effort is None:
            external = self._zero_force
        else:
            external = sin_phi * (self.effort_sign * np.asarray(effort)[self.active])
        force = self.forcing(external) if self.force_driven else self._zero_force
        nominal = self.shape.nominal(cur, gait.phase)
        e, self.r_dot = self.dynamics.step(self.r - nominal, self.r_dot, force, dt)
        r = nominal + e
        bounded = self._limiter.bound_shape(r)
        if bounded is not None:
            r, clipped = bounded
            self.r_dot[clipped] = 0.0
        self.r = r
        command = self.hold.copy()
        command[self.active] = cur.offset + r * sin_phi
        command = self._limiter.limit(command, dt)
        if command is None:
            command = self._refused()
        return ControlOutput(command, nominal, r, self.r_dot, external, force, gait.phase)

    def _refused(self) -> np.ndarray:
        """What goes out instead of a command that was not finite."""
        # Not finite: hold the previous command and put the amplitudes back at R, at rest.
        held = self._limiter.held(self.nominal_command)
        self.r = self.sigma_0.copy()
        self.r_dot = np.zeros_like(self.r)
        return held
