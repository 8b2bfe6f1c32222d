"""A node's start, phase by phase: where the time from process start to first output went.

Marks are taken on the monotonic clock (one clock for every process of the machine), so a
benchmark that starts the process can put them beside its own readings. The process's own
start comes from ``/proc/self/stat``; where that is missing the first mark is the origin.
"""

import os
import time
from typing import Callable, List, Optional, Tuple

__all__ = ['process_started', 'StartupTimeline']


def process_started(now: Callable[[], float] = time.monotonic,
                    stat_path: str = '/proc/self/stat') -> Optional[float]:
    """When this process started, on the monotonic clock [s] (Linux), else None.

    :param now: the monotonic clock.
    :param stat_path: the process's stat file.
    :return: the start time, to the kernel's clock tick (10 ms at most).
    """
    try:
        with open(stat_path, encoding='ascii') as stream:
            fields = stream.read().rsplit(')', 1)[1].split()
        ticks = int(fields[19])    # field 22 of proc(5): starttime, clock ticks after boot
        since_boot = time.clock_gettime(time.CLOCK_BOOTTIME)
        reading = now()
    except (OSError, IndexError, ValueError, AttributeError):
        return None
    return reading - (since_boot - ticks / os.sysconf('SC_CLK_TCK'))


class StartupTimeline:
    """Named marks from a start, and the one line that reports them.

    :param origin: the start [s] on `now`'s clock (default: the first mark).
    :param now: the clock.
    """

    def __init__(self, origin: Optional[float] = None,
                 now: Callable[[], float] = time.monotonic) -> None:
        self.origin = origin
        self._now = now
        self.marks: List[Tuple[str, float]] = []

    def mark(self, phase: str, at: Optional[float] = None) -> None:
        """End the phase `phase` now (or at `at`).

        :param phase: what the time since the previous mark was spent on.
        :param at: when it ended, on the timeline's clock (default now).
        """
        at = self._now() if at is None else float(at)
        if self.origin is None:
            self.origin = at
        self.marks.append((phase, at))

    @property
    def total(self) -> float:
        """Seconds from the origin to the last mark (0 without marks)."""
        return self.marks[-1][1] - self.origin if self.marks else 0.0

    def phases(self) -> List[Tuple[str, float]]:
        """Each phase and its duration [s], in order.

        :return: [(phase, seconds)].
        """
        out, previous = [], self.origin
        for phase, at in self.marks:
            out.append((phase, at - previous))
            previous = at
        return out

    def line(self, what: str) -> str:
        """One line: the total and the phases.

        :param what: what the last mark was (``'first command'``).
        :return: e.g. ``first command 0.83 s after the process started: imports 0.41 s, ...``.
        """
        parts = ', '.join(f'{phase} {seconds:.3f} s' for phase, seconds in self.phases())
        return f'{what} {self.total:.3f} s after the process started: {parts}'
