"""The goal desk: every planner goal judged against the one in force and the envelope.

Goals come three ways (a GaitGoal, a keyed ShapeGoal on a topic, the same through SetGait);
the desk answers each with a :class:`~shape_compliance.supervision.goal_envelope.Verdict`,
makes an accepted goal the gait's target, and counts and reports what it refused. It knows
nothing of messages: the node translates them into the calls here.
"""

import threading
from typing import Callable, Sequence, Tuple

from shape_compliance.gait import GaitParameters
from shape_compliance.supervision.goal_envelope import GoalEnvelope, Verdict
from shape_compliance.supervision.keyed_goal import GoalKeys


class GoalDesk:
    """Judges goals for one running controller and sets those it accepts.

    :param controller: the controller whose gait the goals set (``gait.target``,
        ``set_goal``).
    :param family: the controller's shape family.
    :param keys: the names a keyed goal may use (:class:`GoalKeys`).
    :param envelope: the envelope in force now (it follows the parameters and limits).
    :param lock: held while the goal is set (the tick may run on another thread).
    :param log: called with (level, line) for each goal set or refused.
    """

    def __init__(self, controller, family: str, keys: GoalKeys,
                 envelope: Callable[[], GoalEnvelope], lock: threading.Lock,
                 log: Callable[[str, str], None]) -> None:
        self.controller = controller
        self.family = family
        self.keys = keys
        self._envelope = envelope
        self._lock = lock
        self._log = log
        #: Goals refused so far.
        self.rejected = 0

    def gait_goal(self, offset: float, amplitude: float, spatial_frequency: float,
                  temporal_frequency: float, window_amplitudes: Sequence[float]
                  ) -> GaitParameters:
        """The goal a GaitGoal (version 1) asks for: its four values and windows.

        It cannot name twists, so the twists in force stay.
        """
        return GaitParameters(offset, amplitude, spatial_frequency, temporal_frequency,
                              tuple(window_amplitudes),
                              self.controller.gait.target.window_twists)

    def take_keyed(self, family: str, names: Sequence[str], values: Sequence[float]
                   ) -> Verdict:
        """Judge a keyed goal against the goal in force and the envelope; set it if accepted.

        :param family: the family it is meant for ('': any).
        :param names: the shape goal's keys.
        :param values: their values.
        :return: the verdict.
        """
        if family and family != self.family:
            return self.take(self.controller.gait.target, family)
        goal = self.keys.apply(self.controller.gait.target, list(names), list(values))
        if isinstance(goal, Verdict):
            return self._refused(goal)
        return self.take(goal, family)

    def take(self, goal: GaitParameters, family: str = '') -> Verdict:
        """Judge `goal` against the envelope and make it the gait's target if accepted.

        :param goal: the goal.
        :param family: the family it is meant for ('': any).
        :return: the verdict (refusals are counted and logged).
        """
        verdict = self._envelope().evaluate(goal, family)
        if not verdict.accepted:
            return self._refused(verdict)
        with self._lock:
            self.controller.set_goal(goal)
        self._log('info',
                  f'gait goal: offset {goal.offset:.3f} amplitude {goal.amplitude:.3f} '
                  f'eta {goal.spatial_frequency:.3f} omega {goal.temporal_frequency:.3f}'
                  + (f' windows {list(goal.window_amplitudes)}' if goal.window_amplitudes
                     else '')
                  + (f' twists {list(goal.window_twists)}' if goal.window_twists else ''))
        return verdict

    def check(self, goal: GaitParameters, family: str = '') -> str:
        """Why `goal` is outside the envelope, or '' when it is acceptable (nothing is set)."""
        return self._envelope().check(goal, family)

    def in_force(self) -> Tuple[Tuple[str, ...], Tuple[float, ...]]:
        """The goal in force as keyed names and values."""
        names, values = self.keys.keyed(self.controller.gait.target)
        return tuple(names), tuple(values)

    def _refused(self, verdict: Verdict) -> Verdict:
        self.rejected += 1
        self._log('warning', f'rejected gait goal: {verdict.reason}')
        return verdict
