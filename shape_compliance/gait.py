"""The nominal gait a planner asks for, and its smooth evolution in time.

A planner changes the nominal shape sigma_0 through a handful of gait parameters. The
controller must never let such a change make the commanded joints jump, so targets are
approached at bounded rates and the carrier phase is integrated (phase continuity when the
temporal frequency changes) instead of being computed as omega * t.
"""

from dataclasses import dataclass, field, replace
from typing import Tuple

import numpy as np


@dataclass(frozen=True)
class GaitParameters:
    """Nominal serpenoid parameters, eq. (11): theta = kappa + A sin(eta s - omega t).

    Arc length s runs from 0 at the head joint to 2 pi at the tail joint (see
    :func:`shape_compliance.shapes.base.body_arc_length`).
    """

    offset: float = 0.0               # kappa [rad]
    amplitude: float = 1.0            # A [rad]
    spatial_frequency: float = 1.5    # eta [rad per unit s]
    temporal_frequency: float = 0.0   # omega [rad/s]
    # Per-window nominal amplitudes A_j [rad], head first; empty: all equal `amplitude`.
    window_amplitudes: Tuple[float, ...] = ()
    # Per-window nominal twists phi_j [rad] of torsional windows, head first; empty: the
    # shape function's own (configured) twists.
    window_twists: Tuple[float, ...] = ()

    def as_array(self) -> np.ndarray:
        """Return (kappa, A, eta, omega) as an array, the ramped scalars."""
        return np.array([self.offset, self.amplitude, self.spatial_frequency,
                         self.temporal_frequency])

    def window_amplitude_array(self, n_windows: int) -> np.ndarray:
        """Return the nominal amplitude of each of `n_windows` windows.

        :param n_windows: number of activation windows of the running shape function.
        :return: array of shape (n_windows,).
        :raises ValueError: if per-window amplitudes were given for another number of windows.
        """
        if not self.window_amplitudes:
            return np.full(n_windows, self.amplitude)
        if len(self.window_amplitudes) != n_windows:
            raise ValueError(f'window_amplitudes has {len(self.window_amplitudes)} entries, '
                             f'the shape function has {n_windows} windows')
        return np.asarray(self.window_amplitudes, dtype=float)


@dataclass(frozen=True)
class GaitRates:
    """Largest rates at which the nominal gait follows a new goal."""

    offset: float = 0.5               # [rad/s]
    amplitude: float = 0.5            # [rad/s], also for window amplitudes
    spatial_frequency: float = 0.5    # [1/s per unit s]
    temporal_frequency: float = 1.0   # [rad/s^2]

    def as_array(self) -> np.ndarray:
        """Return the rates in the order of :meth:`GaitParameters.as_array`."""
        return np.array([self.offset, self.amplitude, self.spatial_frequency,
                         self.temporal_frequency])


@dataclass
class NominalGait:
    """The nominal gait in force: ramps toward the goal and integrates the carrier phase."""

    current: GaitParameters = field(default_factory=GaitParameters)
    rates: GaitRates = field(default_factory=GaitRates)
    phase: float = 0.0

    def __post_init__(self) -> None:
        self.target = self.current

    def set_target(self, goal: GaitParameters) -> None:
        """Make `goal` the gait to ramp toward (validation is the caller's)."""
        if goal.window_amplitudes and not self.current.window_amplitudes:
            self.current = replace(
                self.current,
                window_amplitudes=(self.current.amplitude,) * len(goal.window_amplitudes))
        if goal.window_twists and not self.current.window_twists:
            # The configured twists travel in the gait from the start (gait_from_config), so
            # a gait without them runs the planar wave: twists of zero.
            self.current = replace(self.current,
                                   window_twists=(0.0,) * len(goal.window_twists))
        self.target = goal

    def reset(self, gait: GaitParameters, phase: float = 0.0) -> None:
        """Jump to `gait` at `phase` (only when nothing is being commanded)."""
        self.current = gait
        self.target = gait
        self.phase = phase

    def advance(self, dt: float) -> bool:
        """Move the gait by one step of `dt` seconds.

        The phase advances with the temporal frequency in force during the step, so that a
        change of omega bends the phase instead of making it jump.

        :param dt: step length [s], non-negative.
        :return: True when a ramped parameter changed (the shape basis may need rebuilding).
        """
        cur, tgt = self.current, self.target
        changed = cur != tgt
        if changed:
            now = _toward(cur.as_array(), tgt.as_array(), self.rates.as_array() * dt)
            windows = cur.window_amplitudes
            if tgt.window_amplitudes:
                windows = tuple(_toward(np.asarray(cur.window_amplitudes),
                                        np.asarray(tgt.window_amplitudes),
                                        self.rates.amplitude * dt))
            elif windows:
                windows = tuple(_toward(np.asarray(windows), np.full(len(windows), now[1]),
                                        self.rates.amplitude * dt))
                if all(w == now[1] for w in windows):
                    windows = ()
            twists = cur.window_twists
            if tgt.window_twists:
                # Twists are angles like amplitudes and ramp at the amplitude rate.
                twists = tuple(_toward(np.asarray(cur.window_twists),
                                       np.asarray(tgt.window_twists),
                                       self.rates.amplitude * dt))
            omega_mid = 0.5 * (cur.temporal_frequency + now[3])
            self.current = GaitParameters(float(now[0]), float(now[1]), float(now[2]),
                                          float(now[3]), windows, twists)
        else:
            omega_mid = cur.temporal_frequency
        # Unwrapped on purpose: window recirculation works modulo spacings that need not
        # divide 2 pi. A float64 phase keeps 1e-9 rad resolution for years at 10 rad/s.
        self.phase += omega_mid * dt
        return changed


def _toward(value: np.ndarray, target: np.ndarray, max_step) -> np.ndarray:
    return value + np.clip(target - value, -max_step, max_step)
