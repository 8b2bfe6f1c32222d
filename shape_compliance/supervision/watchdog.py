"""The feedback watchdog: joint states older than a few periods stop force integration."""

import math
from typing import Optional

#: What the loop does while feedback is stale.
ACTIONS = ('nominal', 'hold')


class FeedbackWatchdog:
    """Trips when the newest joint state is older than ``timeout_periods`` control periods.

    ``nominal`` relaxes the shape to nominal while the gait runs on; ``hold`` freezes the
    command and the gait. Times are integer nanoseconds on the node's clock.

    :param timeout_periods: the age, in periods, beyond which feedback is stale.
    :param action: 'nominal' or 'hold'.
    """

    def __init__(self, timeout_periods: int, action: str = 'nominal') -> None:
        self.timeout_periods = timeout_periods
        self.action = action
        self.reset()

    @property
    def action(self) -> str:
        """Return what the loop does while feedback is stale."""
        return self._action

    @action.setter
    def action(self, action: str) -> None:
        if action not in ACTIONS:
            raise ValueError(f"watchdog action must be 'nominal' or 'hold', got {action!r}")
        self._action = action

    def reset(self) -> None:
        """Forget the feedback and the trips (a fresh start)."""
        self.feedback_ns: Optional[int] = None
        self.stale = False
        self.trips = 0

    def feed(self, now_ns: int) -> None:
        """Note a joint state taken at `now_ns`."""
        self.feedback_ns = now_ns

    def age(self, now_ns: int) -> float:
        """Return the newest joint state's age [s] (inf before the first)."""
        if self.feedback_ns is None:
            return math.inf
        return (now_ns - self.feedback_ns) * 1e-9

    def update(self, now_ns: int, period: float) -> Optional[bool]:
        """Decide whether feedback is stale at `now_ns`.

        :param now_ns: the tick's time.
        :param period: the control period [s].
        :return: the new state (True: tripped, False: recovered) when it changed, else None.
        """
        stale = self.feedback_ns is None or \
            self.age(now_ns) > self.timeout_periods * period
        if stale == self.stale:
            return None
        self.stale = stale
        if stale:
            self.trips += 1
        return stale

    @property
    def holding(self) -> bool:
        """Return True while the command is to be frozen (stale, action 'hold')."""
        return self.stale and self._action == 'hold'
