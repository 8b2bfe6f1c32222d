"""How the bridge paces the simulation: wall-clock ticks or lockstep with the controller.

Plain decisions with the wall time passed in, so that they are tested without ROS or
PyBullet; :class:`sim_bridge.bridge_run.BridgeRun` acts on them.

* :class:`RealtimePacer`: a wall-clock timer at the tick rate runs every tick that is due,
  catching up at most ``max_catchup`` ticks at once; the rest is dropped and sim time falls
  behind.
* :class:`LockstepPacer`: after the joint state stamped t the bridge waits for the command
  stamped t, applies it and advances one tick. After ``timeout`` wall seconds it advances
  with the last command (a miss). Until the first command it says the tick again (the
  controller may not be up yet), and a tick whose joint state was not sent (dropped, or
  still in a delay line) is advanced at once: nobody will answer it.
"""

from collections import deque
from enum import Enum
from typing import Deque, Optional, Tuple

#: Ticks a late realtime timer may run at once.
MAX_CATCHUP_TICKS = 5
#: The achieved real-time factor is measured over about this many recent wall seconds.
FACTOR_WINDOW = 5.0
#: Lockstep: wall period of the timer that republishes and checks the timeout [s].
LOCKSTEP_IDLE_PERIOD = 0.05


class RealtimePacer:
    """Which ticks are due on a wall clock.

    :param tick_rate: ticks per wall second [Hz].
    :param max_catchup: ticks run at once at the most.
    """

    def __init__(self, tick_rate: float, max_catchup: int = MAX_CATCHUP_TICKS) -> None:
        self.tick_rate = float(tick_rate)
        self.max_catchup = int(max_catchup)
        self._wall0 = 0.0
        self.dropped_ticks = 0
        # (wall time, ticks run) about every tenth of the window: the factor's history.
        self._history: Deque[Tuple[float, int]] = deque(maxlen=11)

    def start(self, now: float) -> None:
        """Tick 0 is now.

        :param now: wall time [s].
        """
        self._wall0 = now
        self._history.clear()
        self._history.append((now, 0))

    def real_time_factor(self, now: float, ticks: int) -> Tuple[float, float]:
        """Simulated seconds run per wall second, over about the last :data:`FACTOR_WINDOW`.

        :param now: wall time [s].
        :param ticks: ticks run so far.
        :return: (the factor, the wall seconds it covers); (1, 0) before the start.
        """
        if not self._history or now <= self._history[0][0]:
            return 1.0, 0.0
        then, ticks_then = self._history[0]
        return (ticks - ticks_then) / (self.tick_rate * (now - then)), now - then

    def due(self, now: float, ticks: int) -> Tuple[int, int]:
        """Ticks to run now, and how many of the due ones were dropped this time.

        :param now: wall time [s].
        :param ticks: ticks run so far.
        :return: (ticks to run, ticks dropped now).
        """
        if self._history and now - self._history[-1][0] >= FACTOR_WINDOW / 10:
            self._history.append((now, ticks))
        due = int((now - self._wall0) * self.tick_rate) - ticks
        if due <= 0:
            return 0, 0
        dropped = max(0, due - self.max_catchup)
        if dropped:
            self.dropped_ticks += dropped
            # The dropped ticks are given up for good: the schedule moves on by as much.
            self._wall0 += dropped / self.tick_rate
        return due - dropped, dropped


class Lockstep(Enum):
    """What a lockstep event asks of the bridge."""

    NOTHING = 0
    ADVANCE = 1       # apply (a command) and advance one tick
    HOLD = 2          # keep the command as the fallback, do not advance
    REPUBLISH = 3     # say the current tick again
    MISS = 4          # the answer is late: advance with the last command


class LockstepPacer:
    """The lockstep handshake on joint-state stamps [ns].

    :param timeout: wall seconds to wait for the answer before advancing without it.
    """

    def __init__(self, timeout: float) -> None:
        self.timeout = float(timeout)
        self.expected: Optional[int] = None  # stamp of the state waiting for its answer
        self.held = -1                        # stamp of the last command taken
        self.published_at = 0.0
        self.misses = 0

    def published(self, stamp: Optional[int], now: float) -> None:
        """A tick went out, with the joint state stamped ``stamp`` (``None``: none sent).

        :param stamp: the state's stamp [ns], or ``None``.
        :param now: wall time [s].
        """
        self.expected = stamp
        self.published_at = now

    def on_command(self, stamp: int, sim_time_ns: int) -> Lockstep:
        """What to do with a command stamped ``stamp``.

        :param stamp: the command's stamp [ns].
        :param sim_time_ns: the simulation's time [ns].
        :return: ADVANCE (the answer to the current tick), HOLD (a late answer to an earlier
            tick: still the freshest intent for the fallback) or NOTHING (a duplicate of an
            applied tick, or one from before a restart, stamped later than the clock).
        """
        if stamp == self.expected:
            self.held = stamp
            return Lockstep.ADVANCE
        if self.held < stamp <= sim_time_ns:
            self.held = stamp
            return Lockstep.HOLD
        return Lockstep.NOTHING

    def on_timer(self, now: float, commands_received: int) -> Lockstep:
        """What the idle timer does.

        :param now: wall time [s].
        :param commands_received: commands taken so far.
        :return: ADVANCE (nothing was sent for this tick), REPUBLISH (no command yet), MISS
            (the timeout passed; counted in :attr:`misses`) or NOTHING.
        """
        if self.expected is None:
            return Lockstep.ADVANCE
        if commands_received == 0:
            return Lockstep.REPUBLISH
        if now - self.published_at > self.timeout:
            self.misses += 1
            return Lockstep.MISS
        return Lockstep.NOTHING

    def restart(self) -> None:
        """The simulation restarted: stamps start again from 0."""
        self.held = -1
