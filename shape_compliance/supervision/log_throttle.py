"""At most one log line per period from a stream of repeated events, the rest counted.

rclpy's own ``throttle_duration_sec`` decides per call, after inspecting the caller's frame:
about a millisecond a call on a loaded machine, so a driver flooding a node with malformed
messages would starve its control loop through the log alone. This rule is decided first,
on integers.
"""

from typing import Optional


class LogThrottle:
    """Lets a line through at most once per period and counts the ones it holds back.

    :param period_ns: shortest time between two lines [ns].
    """

    def __init__(self, period_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError('period_ns must be positive')
        self.period_ns = int(period_ns)
        self._last: Optional[int] = None
        self._held = 0

    def admit(self, now_ns: int) -> Optional[int]:
        """Whether a line may go out at `now_ns`.

        :param now_ns: the time now, on a steady clock.
        :return: None to hold this line back, else how many were held back since the last
            line that went out (0 for the first).
        """
        if self._last is not None and now_ns - self._last < self.period_ns:
            self._held += 1
            return None
        held, self._held, self._last = self._held, 0, int(now_ns)
        return held
