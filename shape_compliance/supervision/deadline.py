"""A loop on absolute deadlines: tick k is due at ``start + k * period``, whatever came before.

A tick that runs past the next deadline is an *overrun*: it is counted, the deadlines it
covered are skipped, and the loop goes on at the next deadline still ahead, on the same grid.
So late ticks never accumulate as drift, and a stalled process does not come back with a burst
of catch-up ticks. This is the schedule ros2_control's ``ros2_control_node`` keeps.

:class:`DeadlineSchedule` is the rule alone, on injected integer nanoseconds;
:class:`DeadlineLoop` runs it on a thread of its own, on the monotonic clock.
"""

import threading
import time
from typing import Callable, Optional

# prctl(PR_SET_TIMERSLACK): Linux lets a normal thread's sleep end up to 50 us late so that
# wake-ups can be merged; a control thread asks for 1 us. SCHED_FIFO threads have none anyway.
_PR_SET_TIMERSLACK = 29
_TIMER_SLACK_NS = 1000


class DeadlineSchedule:
    """Deadlines ``start_ns + k * period_ns``, k = 0, 1, ...; overruns skip, never drift.

    :param period_ns: the period [ns], > 0.
    :param start_ns: the first deadline [ns].
    """

    def __init__(self, period_ns: int, start_ns: int) -> None:
        if period_ns <= 0:
            raise ValueError(f'period must be > 0 ns, got {period_ns}')
        self.period_ns = int(period_ns)
        self.start_ns = int(start_ns)
        self.index = 0
        self.ticks = 0
        self.overruns = 0
        self.skipped = 0

    @property
    def next_ns(self) -> int:
        """The deadline of the next tick [ns]."""
        return self.start_ns + self.index * self.period_ns

    def done(self, now_ns: int) -> int:
        """Close the tick that was due at :attr:`next_ns`, ended at `now_ns`; pick the next.

        :param now_ns: when the tick ended [ns].
        :return: the number of deadlines skipped (0 unless the tick overran).
        """
        self.ticks += 1
        self.index += 1
        late_by = now_ns - self.next_ns
        if late_by <= 0:
            return 0
        missed = -(-late_by // self.period_ns)
        self.overruns += 1
        self.skipped += missed
        self.index += missed
        return missed


def reduce_timer_slack() -> bool:
    """Let the calling thread's sleeps end within 1 us of their time (Linux; else no-op).

    :return: True when the kernel took the setting.
    """
    # Here, not at the top: ctypes.util pulls in subprocess and tempfile, which a controller
    # on any other trigger would import for nothing at every start.
    import ctypes
    import ctypes.util
    name = ctypes.util.find_library('c')
    if name is None:
        return False
    try:
        libc = ctypes.CDLL(name, use_errno=True)
        return libc.prctl(_PR_SET_TIMERSLACK, _TIMER_SLACK_NS, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


class DeadlineLoop:
    """Call ``tick()`` at every deadline of a :class:`DeadlineSchedule`, on its own thread.

    The thread sleeps to ``deadline - spin_s`` and then, if `spin_s` > 0, polls the clock up to
    the deadline: a sleep ends late by the scheduler's wake-up latency, a poll does not, at
    the cost of a busy core for `spin_s` per tick.

    :param period_s: the period [s].
    :param tick: called at each deadline, on the loop's thread.
    :param spin_s: how long before each deadline to stop sleeping and poll [s].
    :param on_start: called first on the loop's thread (e.g. to set its scheduling policy).
    :param on_error: called on the loop's thread with an exception `tick` raised; the loop
        then ends (a control loop must not go on after a tick it could not finish).
    :param name: the thread's name.
    """

    def __init__(self, period_s: float, tick: Callable[[], None], spin_s: float = 0.0,
                 on_start: Optional[Callable[[], None]] = None,
                 on_error: Optional[Callable[[BaseException], None]] = None,
                 name: str = 'control') -> None:
        if spin_s < 0.0 or spin_s >= period_s:
            raise ValueError(f'spin must be in [0, period), got {spin_s} s')
        self.period_ns = int(round(period_s * 1e9))
        self.spin_ns = int(round(spin_s * 1e9))
        self._tick = tick
        self._on_start = on_start
        self._on_error = on_error
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self.schedule: Optional[DeadlineSchedule] = None
        self.error: Optional[BaseException] = None

    def start(self) -> None:
        """Start the thread; the first tick is due one period from now."""
        self._thread.start()

    def stop(self, timeout: float = 2.0) -> None:
        """Ask the thread to end and wait for it (at most one tick plus one period).

        :param timeout: how long to wait for the thread [s].
        """
        self._stop.set()
        if self._thread.is_alive() and threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    @property
    def running(self) -> bool:
        """Whether the thread is alive."""
        return self._thread.is_alive()

    @property
    def overruns(self) -> int:
        """Ticks that ran past the next deadline."""
        return 0 if self.schedule is None else self.schedule.overruns

    @property
    def skipped(self) -> int:
        """Deadlines skipped after overruns."""
        return 0 if self.schedule is None else self.schedule.skipped

    def _run(self) -> None:
        reduce_timer_slack()
        if self._on_start is not None:
            self._on_start()
        clock = time.monotonic_ns
        schedule = self.schedule = DeadlineSchedule(self.period_ns, clock() + self.period_ns)
        stop = self._stop
        while not stop.is_set():
            due = schedule.next_ns
            wake = due - self.spin_ns
            now = clock()
            while now < wake and not stop.is_set():
                # Bounded so that a stop (or a slow rate) never waits long for the flag.
                time.sleep(min(wake - now, 50_000_000) * 1e-9)
                now = clock()
            while now < due:
                now = clock()
            if stop.is_set():
                break
            try:
                self._tick()
            except Exception as exc:  # any failure ends the loop, and is reported
                self.error = exc
                if self._on_error is not None:
                    self._on_error(exc)
                break
            schedule.done(clock())
