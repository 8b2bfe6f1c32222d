"""The goal envelope: which planner goals the controller accepts.

A goal for another shape family, with a non-finite value, or outside the envelope (the
``max_*`` parameters, the joint position and velocity limits) is rejected as a whole, with a
reason code and the reason in words; the previous goal stays in force. The codes are those of
``shape_compliance_msgs/GaitGoalStatus`` (a test holds the two to the same numbers).
"""

from dataclasses import dataclass
import enum
import math
from typing import Any, Mapping, NamedTuple, Sequence

from shape_compliance.gait import GaitParameters

#: The parameters of the envelope (the controller node's names).
PARAMETERS = ('max_amplitude', 'max_offset', 'max_spatial_frequency', 'max_temporal_frequency')

#: Largest |twist| of a torsional window [rad]: phi and phi + 2 pi are the same rotation, so
#: a larger one only winds the ramp the long way round.
MAX_TWIST = math.pi


class GoalCode(enum.IntEnum):
    """Why a goal was accepted or rejected (GaitGoalStatus's uint8 constants)."""

    ACCEPTED = 0
    WRONG_FAMILY = 1
    NON_FINITE = 2
    MALFORMED = 3
    UNKNOWN_NAME = 4
    WINDOW_COUNT = 5
    AMPLITUDE = 6
    OFFSET = 7
    SPATIAL_FREQUENCY = 8
    TEMPORAL_FREQUENCY = 9
    TWIST = 10
    POSITION_LIMIT = 11
    VELOCITY_LIMIT = 12


class Verdict(NamedTuple):
    """The envelope's answer to one goal.

    :param code: the reason code (:attr:`GoalCode.ACCEPTED` when accepted).
    :param reason: the reason in words, empty when accepted.
    """

    code: GoalCode
    reason: str

    @property
    def accepted(self) -> bool:
        """Whether the goal was accepted."""
        return self.code == GoalCode.ACCEPTED


ACCEPTED = Verdict(GoalCode.ACCEPTED, '')


@dataclass(frozen=True)
class GoalEnvelope:
    """The bounds a gait goal must respect.

    :param family: the running shape family.
    :param n_windows: its number of per-window nominal amplitudes a goal may set (0: none).
    :param max_amplitude: largest amplitude [rad].
    :param max_offset: largest |offset| [rad].
    :param max_spatial_frequency: largest spatial frequency.
    :param max_temporal_frequency: largest |temporal frequency| [rad/s].
    :param position_limit: the commanded |theta| limit [rad].
    :param velocity_limit: the commanded |d theta/dt| limit [rad/s].
    :param n_twists: its number of per-window twists a goal may set (0: none).
    """

    family: str
    n_windows: int
    max_amplitude: float
    max_offset: float
    max_spatial_frequency: float
    max_temporal_frequency: float
    position_limit: float
    velocity_limit: float
    n_twists: int = 0

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any], family: str, n_windows: int,
                        position_limit: float, velocity_limit: float,
                        n_twists: int = 0) -> 'GoalEnvelope':
        """Build the envelope from the node's parameter values.

        :param values: at least the :data:`PARAMETERS`.
        :param family: the running shape family.
        :param n_windows: its number of per-window amplitudes a goal may set.
        :param position_limit: the controller's position limit [rad].
        :param velocity_limit: the controller's velocity limit [rad/s].
        :param n_twists: its number of per-window twists a goal may set.
        :return: the envelope.
        """
        return cls(family, n_windows, *(float(values[k]) for k in PARAMETERS),
                   float(position_limit), float(velocity_limit), int(n_twists))

    def check(self, goal: GaitParameters, family: str = '') -> str:
        """Why `goal` is outside the envelope, or '' when it is acceptable.

        :param goal: the goal.
        :param family: the family the goal is for ('' : any).
        :return: the reason for rejecting it, empty if accepted.
        """
        return self.evaluate(goal, family).reason

    def evaluate(self, goal: GaitParameters, family: str = '') -> Verdict:
        """Accept or reject `goal`, with the code and the reason.

        :param goal: the goal.
        :param family: the family the goal is for ('' : any).
        :return: the verdict; the first rule broken decides the code.
        """
        if family and family != self.family:
            return Verdict(GoalCode.WRONG_FAMILY,
                           f"goal is for shape family '{family}', running '{self.family}'")
        windows: Sequence[float] = goal.window_amplitudes
        twists: Sequence[float] = goal.window_twists
        values = [goal.offset, goal.amplitude, goal.spatial_frequency,
                  goal.temporal_frequency, *windows, *twists]
        if not all(math.isfinite(v) for v in values):
            return Verdict(GoalCode.NON_FINITE, 'non-finite value')
        max_amp = self.max_amplitude
        amplitudes = [goal.amplitude, *windows]
        checks = [
            (0.0 <= goal.amplitude <= max_amp, GoalCode.AMPLITUDE,
             f'amplitude {goal.amplitude} not in [0, {max_amp}]'),
            (abs(goal.offset) <= self.max_offset, GoalCode.OFFSET,
             f'|offset| {abs(goal.offset)} > {self.max_offset}'),
            (0.0 < goal.spatial_frequency <= self.max_spatial_frequency,
             GoalCode.SPATIAL_FREQUENCY,
             f'spatial_frequency {goal.spatial_frequency} not in (0, '
             f'{self.max_spatial_frequency}]'),
            (abs(goal.temporal_frequency) <= self.max_temporal_frequency,
             GoalCode.TEMPORAL_FREQUENCY,
             f'|temporal_frequency| {abs(goal.temporal_frequency)} > '
             f'{self.max_temporal_frequency}'),
        ]
        if windows:
            checks.append((len(windows) == self.n_windows, GoalCode.WINDOW_COUNT,
                           f'{len(windows)} window amplitudes for {self.n_windows} windows'))
            checks.append((all(0.0 <= a <= max_amp for a in windows), GoalCode.AMPLITUDE,
                           f'window amplitudes must be in [0, {max_amp}]'))
        if twists:
            checks.append((self.n_twists > 0, GoalCode.UNKNOWN_NAME,
                           f"window twists for shape family '{self.family}', which has none"))
            checks.append((len(twists) == self.n_twists, GoalCode.WINDOW_COUNT,
                           f'{len(twists)} window twists for {self.n_twists} windows'))
            checks.append((all(abs(t) <= MAX_TWIST for t in twists), GoalCode.TWIST,
                           'window twists must be in [-pi, pi]'))
        peak = abs(goal.offset) + max(amplitudes)
        checks.append((peak <= self.position_limit, GoalCode.POSITION_LIMIT,
                       f'|offset| + amplitude = {peak:.3f} exceeds the joint limit '
                       f'{self.position_limit}'))
        speed = max(amplitudes) * abs(goal.temporal_frequency)
        checks.append((speed <= self.velocity_limit, GoalCode.VELOCITY_LIMIT,
                       f'peak joint speed {speed:.3f} rad/s exceeds the velocity limit '
                       f'{self.velocity_limit}'))
        for ok, code, why in checks:
            if not ok:
                return Verdict(code, why)
        return ACCEPTED
