"""The goal envelope: which planner goals the controller accepts.

A goal for another shape family, with a non-finite value, or outside the envelope (the
``max_*`` parameters, the joint position and velocity limits) is rejected as a whole, with
the reason; the previous goal stays in force.
"""

from dataclasses import dataclass
import math
from typing import Any, Mapping, Sequence

from shape_compliance.gait import GaitParameters

#: The parameters of the envelope (the controller node's names).
PARAMETERS = ('max_amplitude', 'max_offset', 'max_spatial_frequency', 'max_temporal_frequency')


@dataclass(frozen=True)
class GoalEnvelope:
    """The bounds a gait goal must respect.

    :param family: the running shape family.
    :param n_windows: its number of activation windows (0: none).
    :param max_amplitude: largest amplitude [rad].
    :param max_offset: largest |offset| [rad].
    :param max_spatial_frequency: largest spatial frequency.
    :param max_temporal_frequency: largest |temporal frequency| [rad/s].
    :param position_limit: the commanded |theta| limit [rad].
    :param velocity_limit: the commanded |d theta/dt| limit [rad/s].
    """

    family: str
    n_windows: int
    max_amplitude: float
    max_offset: float
    max_spatial_frequency: float
    max_temporal_frequency: float
    position_limit: float
    velocity_limit: float

    @classmethod
    def from_parameters(cls, values: Mapping[str, Any], family: str, n_windows: int,
                        position_limit: float, velocity_limit: float) -> 'GoalEnvelope':
        """Build the envelope from the node's parameter values.

        :param values: at least the :data:`PARAMETERS`.
        :param family: the running shape family.
        :param n_windows: its number of windows.
        :param position_limit: the controller's position limit [rad].
        :param velocity_limit: the controller's velocity limit [rad/s].
        :return: the envelope.
        """
        return cls(family, n_windows, *(float(values[k]) for k in PARAMETERS),
                   float(position_limit), float(velocity_limit))

    def check(self, goal: GaitParameters, family: str = '') -> str:
        """Why `goal` is outside the envelope, or '' when it is acceptable.

        :param goal: the goal.
        :param family: the family the goal is for ('' : any).
        :return: the reason for rejecting it, empty if accepted.
        """
        if family and family != self.family:
            return f"goal is for shape family '{family}', running '{self.family}'"
        windows: Sequence[float] = goal.window_amplitudes
        values = [goal.offset, goal.amplitude, goal.spatial_frequency,
                  goal.temporal_frequency, *windows]
        if not all(math.isfinite(v) for v in values):
            return 'non-finite value'
        max_amp = self.max_amplitude
        amplitudes = [goal.amplitude, *windows]
        checks = [
            (0.0 <= goal.amplitude <= max_amp,
             f'amplitude {goal.amplitude} not in [0, {max_amp}]'),
            (abs(goal.offset) <= self.max_offset,
             f'|offset| {abs(goal.offset)} > {self.max_offset}'),
            (0.0 < goal.spatial_frequency <= self.max_spatial_frequency,
             f'spatial_frequency {goal.spatial_frequency} not in (0, '
             f'{self.max_spatial_frequency}]'),
            (abs(goal.temporal_frequency) <= self.max_temporal_frequency,
             f'|temporal_frequency| {abs(goal.temporal_frequency)} > '
             f'{self.max_temporal_frequency}'),
        ]
        if windows:
            checks.append((len(windows) == self.n_windows,
                           f'{len(windows)} window amplitudes for {self.n_windows} windows'))
            checks.append((all(0.0 <= a <= max_amp for a in windows),
                           f'window amplitudes must be in [0, {max_amp}]'))
        peak = abs(goal.offset) + max(amplitudes)
        checks.append((peak <= self.position_limit,
                       f'|offset| + amplitude = {peak:.3f} exceeds the joint limit '
                       f'{self.position_limit}'))
        speed = max(amplitudes) * abs(goal.temporal_frequency)
        checks.append((speed <= self.velocity_limit,
                       f'peak joint speed {speed:.3f} rad/s exceeds the velocity limit '
                       f'{self.velocity_limit}'))
        for ok, why in checks:
            if not ok:
                return why
        return ''
