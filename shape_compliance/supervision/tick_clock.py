"""The step of each control tick, measured on the node's clock, and clock jumps."""

from typing import Optional


class TickClock:
    """Turns tick times into integration steps.

    The first tick takes one period. Time going backwards (a simulation reset) is reported so
    the loop can restart its integrator, and that tick takes one period; a repeated time is
    no tick at all. On a timer, a step is at most five periods, so a stalled process does not
    take one huge step.

    :param period: the control period [s].
    :param lockstep: ticks come with joint states (no cap on the step).
    """

    MAX_PERIODS = 5.0

    def __init__(self, period: float, lockstep: bool = False) -> None:
        self.period = period
        self.lockstep = lockstep
        self.last_ns: Optional[int] = None
        self.jumped = False

    def reset(self) -> None:
        """Forget the last tick."""
        self.last_ns = None
        self.jumped = False

    def step(self, now_ns: int) -> Optional[float]:
        """The step [s] of a tick at `now_ns`, or None for no tick (the same time again).

        After the call, :attr:`jumped` says whether time went backwards.

        :param now_ns: the tick's time on the node's clock.
        :return: dt [s] or None.
        """
        self.jumped = False
        if self.last_ns is None:
            dt = self.period
        else:
            dt = (now_ns - self.last_ns) * 1e-9
            if dt < 0.0:
                self.jumped = True
                dt = self.period
            elif dt == 0.0:
                return None
        self.last_ns = now_ns
        if not self.lockstep:
            dt = min(dt, self.MAX_PERIODS * self.period)
        return dt
