"""Goals keyed like ShapeState: which names a running shape accepts, and what they set.

A keyed goal (``shape_compliance_msgs/ShapeGoal``) is a list of names and values. The names
are the four gait parameters, which every family has, and the running shape's nominal
parameters where the planner sets them, as the shape function declares them
(:meth:`shape_compliance.shapes.base.ShapeFunction.goal_keys`): the window amplitudes
``A1..AW`` of ``windows`` (and of ``torsional_windows``, whose own parameters are the twists
``phi1..phiW``), the leg amplitudes ``leg1..legN`` of ``hexapod_legs`` and the oscillator
amplitudes ``r1..rN`` of the CPGs. A serpenoid's ``kappa, A1, A2`` and a learned basis's
``c1..ck`` follow from the gait (or the basis file) and are not set one by one.

A name a goal leaves out keeps the value of the goal in force, so that a planner may change
one window alone. Malformed goals (names and values of different lengths, a name twice, a
name the running shape does not have) are rejected here with the name; the envelope
(:mod:`.goal_envelope`) judges the values.
"""

from dataclasses import dataclass, replace
from typing import Dict, Sequence, Tuple, Union

from shape_compliance.gait import GaitParameters
from shape_compliance.shapes.base import ShapeFunction
from shape_compliance.supervision.goal_envelope import GoalCode, Verdict

#: The gait parameters every family takes, in GaitParameters' order.
GAIT_KEYS = ('offset', 'amplitude', 'spatial_frequency', 'temporal_frequency')


@dataclass(frozen=True)
class GoalKeys:
    """The names a keyed goal may use for one running shape.

    :param family: the running shape family.
    :param amplitude_names: names of the per-window amplitudes, head first (may be empty).
    :param twist_names: names of the per-window twists, head first (torsional only).
    """

    family: str
    amplitude_names: Tuple[str, ...] = ()
    twist_names: Tuple[str, ...] = ()

    @classmethod
    def for_shape(cls, family: str, shape: ShapeFunction) -> 'GoalKeys':
        """The keys of a running shape, as its shape function declares them.

        :param family: the controller's shape family (for the messages).
        :param shape: its shape function.
        :return: the keys.
        """
        amplitudes, twists = shape.goal_keys()
        return cls(family, tuple(amplitudes), tuple(twists))

    @property
    def names(self) -> Tuple[str, ...]:
        """Every name a goal may use, gait parameters first."""
        return GAIT_KEYS + self.amplitude_names + self.twist_names

    def apply(self, base: GaitParameters, names: Sequence[str],
              values: Sequence[float]) -> Union[GaitParameters, Verdict]:
        """The goal `names` = `values` make of the goal in force, or why it is malformed.

        :param base: the goal in force (the gait's target).
        :param names: the keys given.
        :param values: their values, in the order of `names`.
        :return: the new goal (for the envelope to judge), or a rejecting verdict.
        """
        if len(names) != len(values):
            return Verdict(GoalCode.MALFORMED,
                           f'{len(names)} names for {len(values)} values')
        given: Dict[str, float] = {}
        for name, value in zip(names, values):
            if name in given:
                return Verdict(GoalCode.MALFORMED, f"name '{name}' given twice")
            given[name] = float(value)
        unknown = [n for n in given if n not in self.names]
        if unknown:
            return Verdict(GoalCode.UNKNOWN_NAME,
                           f"shape family '{self.family}' has no goal parameter "
                           f"{', '.join(repr(n) for n in unknown)}; it takes "
                           f"{', '.join(self.names)}")
        goal = replace(base, **{k: given[k] for k in GAIT_KEYS if k in given})
        if any(n in given for n in self.amplitude_names):
            current = base.window_amplitudes or (goal.amplitude,) * len(self.amplitude_names)
            goal = replace(goal, window_amplitudes=tuple(
                given.get(n, a) for n, a in zip(self.amplitude_names, current)))
        elif 'amplitude' in given:
            # As in a GaitGoal without window amplitudes: every window takes `amplitude`.
            goal = replace(goal, window_amplitudes=())
        if any(n in given for n in self.twist_names):
            current = base.window_twists or (0.0,) * len(self.twist_names)
            goal = replace(goal, window_twists=tuple(
                given.get(n, t) for n, t in zip(self.twist_names, current)))
        return goal

    def keyed(self, goal: GaitParameters) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """A goal as names and values (every name whose value the goal fixes).

        :param goal: the goal.
        :return: (names, values), gait parameters first.
        """
        names = list(GAIT_KEYS)
        values = [goal.offset, goal.amplitude, goal.spatial_frequency, goal.temporal_frequency]
        if goal.window_amplitudes and len(goal.window_amplitudes) == len(self.amplitude_names):
            names += self.amplitude_names
            values += goal.window_amplitudes
        if goal.window_twists and len(goal.window_twists) == len(self.twist_names):
            names += self.twist_names
            values += goal.window_twists
        return tuple(names), tuple(float(v) for v in values)
