"""Command limits and the one limiter every controller passes its command through.

What leaves a controller is bounded here and nowhere else: the joint position limits, the
largest joint speed (against the previous command, so that the first command after a start
does not jump onto the shape), and a guard that never lets a non-finite command out. The
shape parameters' own bounds (sigma_lower, sigma_upper) are applied here too, before h.
"""

from dataclasses import dataclass
import math
from typing import Callable, Optional, Tuple, Union

import numpy as np


@dataclass
class CommandLimits:
    """Bounds on what leaves the controller."""

    position_lower: Union[float, np.ndarray] = -np.pi / 2
    position_upper: Union[float, np.ndarray] = np.pi / 2
    velocity: float = 10.0                    # largest |d theta_d / dt| [rad/s]
    sigma_lower: Union[float, np.ndarray] = -np.inf
    sigma_upper: Union[float, np.ndarray] = np.inf


def _clip_fallback(a: np.ndarray, lower, upper, out: np.ndarray) -> np.ndarray:
    np.maximum(a, lower, out=out)
    return np.minimum(out, upper, out=out)


# np.clip's Python wrapper costs several times the clip itself on arrays this small (1.5 us
# against 0.3 us for 18 joints); its ufunc is used where this numpy has one. Same values:
# minimum(maximum(a, lower), upper).
_clip = getattr(getattr(np, '_core', None), 'umath', None)
_clip = getattr(_clip, 'clip', None)
if not isinstance(_clip, np.ufunc):
    _clip = _clip_fallback


class CommandLimiter:
    """Bounds joint commands in position and rate and holds the last one that left.

    The limits object may be swapped at any time (live tuning replaces it whole); the
    limiter reads it at every call and prepares again what depends on the sigma bounds when
    they change identity.
    """

    def __init__(self, limits: Optional[CommandLimits] = None) -> None:
        """Create a limiter with no previous command.

        :param limits: the bounds (default :class:`CommandLimits`).
        """
        self.limits = limits or CommandLimits()
        #: The last command that left (the reference of the rate limit); None before any.
        self.previous: Optional[np.ndarray] = None
        #: Commands refused because they were not finite.
        self.rejected = 0
        self._prepared = (None, None, None)
        self._sigma_bounded = False

    def forget(self) -> None:
        """Drop the previous command: the next one is bounded in position only."""
        self.previous = None

    def start_from(self, positions: np.ndarray, n_joints: int) -> None:
        """Take measured joint positions as the previous command.

        The rate limit then carries the robot from wherever it is onto the shape instead of
        letting the first command jump there. Positions of the wrong size or not finite are
        ignored (the previous command stays as it was).

        :param positions: measured angle of every joint [rad].
        :param n_joints: number of joints commanded.
        """
        positions = np.asarray(positions, dtype=float)
        if positions.shape == (n_joints,) and np.all(np.isfinite(positions)):
            self.previous = self.within_position(positions)

    def within_position(self, theta: np.ndarray) -> np.ndarray:
        """`theta` within the joint position limits, as a new array.

        :param theta: joint angles [rad].
        :return: the bounded angles.
        """
        return np.clip(theta, self.limits.position_lower, self.limits.position_upper)

    def limit(self, command: np.ndarray, dt: float) -> Optional[np.ndarray]:
        """Bound a command in rate and position, in place, and remember it.

        :param command: joint commands [rad]; modified in place.
        :param dt: time since the previous command [s].
        :return: `command`, or None when it is not finite (counted in :attr:`rejected`; the
            previous command stays the reference).
        """
        # A finite sum implies finite entries (NaN and inf propagate); only a sum that is not
        # finite needs the element-wise check.
        if not (math.isfinite(command.sum()) or np.all(np.isfinite(command))):
            self.rejected += 1
            return None
        lim = self.limits
        prev = self.previous
        if prev is not None:
            step = lim.velocity * dt
            _clip(command, prev - step, prev + step, out=command)
        _clip(command, lim.position_lower, lim.position_upper, out=command)
        self.previous = command
        return command

    def held(self, nominal: Callable[[], np.ndarray]) -> np.ndarray:
        """What to send instead of a refused command: the previous one, else `nominal()`.

        :param nominal: the nominal command, called only when there is no previous one.
        :return: a new array.
        """
        return (self.previous if self.previous is not None else nominal()).copy()

    def bound_shape(self, sigma: np.ndarray) -> Optional[Tuple[np.ndarray, np.ndarray]]:
        """`sigma` within [sigma_lower, sigma_upper].

        :param sigma: shape parameters.
        :return: None when no bound is active, else (bounded sigma as a new array, the mask
            of the parameters that were clipped).
        """
        lim = self.limits
        prepared = self._prepared
        if lim is not prepared[0] or lim.sigma_lower is not prepared[1] or \
                lim.sigma_upper is not prepared[2]:
            # Compared by identity; holding the objects keeps their ids from being recycled.
            self._prepared = (lim, lim.sigma_lower, lim.sigma_upper)
            self._sigma_bounded = bool(np.any(np.isfinite(lim.sigma_lower)) or
                                       np.any(np.isfinite(lim.sigma_upper)))
        if not self._sigma_bounded:
            return None
        bounded = np.minimum(np.maximum(sigma, lim.sigma_lower), lim.sigma_upper)
        clipped = bounded != sigma
        return (bounded, clipped) if clipped.any() else None


class LimitedCommands:
    """What a controller whose commands leave through a :class:`CommandLimiter` exposes."""

    _limiter: CommandLimiter

    @property
    def limits(self) -> CommandLimits:
        """The command limits in force (replace the object to change them)."""
        return self._limiter.limits

    @limits.setter
    def limits(self, limits: CommandLimits) -> None:
        self._limiter.limits = limits

    @property
    def rejected_commands(self) -> int:
        """Commands refused because they were not finite (the previous one was held)."""
        return self._limiter.rejected
