"""Whether the control loop keeps up, and where its time goes once it does not.

Once per diagnostics report :meth:`OverloadMonitor.report` compares the ticks of the last
report's window with what they should have been: on a timer, ``rate`` ticks per second of
the node's clock (sim time runs slow on a busy machine, and so may the ticks); in lockstep,
one per joint state that arrived. Counting is all the loop
does while it keeps up. Once a report finds it behind, :attr:`OverloadMonitor.profiling`
asks the loop to time its parts (the joint-state callback, the tick's computation, the
publishing) until a report finds it keeping up again, so the next reports say where the time
went, as shares of one core over the window.
"""

from typing import Dict, List, Optional, Tuple

#: The parts of the loop's time, in the order they are reported.
PARTS = ('callback', 'tick', 'publish')


class OverloadMonitor:
    """Counts against expectations, window by window; times the loop's parts when behind.

    :param rate: the control rate [Hz, node clock].
    :param lockstep: ticks come with joint states (one is owed to each).
    :param min_share: the loop is behind below this share of the ticks it should have run.
    """

    def __init__(self, rate: float, lockstep: bool = False, min_share: float = 0.95) -> None:
        self.rate = float(rate)
        self.lockstep = bool(lockstep)
        self.min_share = float(min_share)
        self.profiling = False
        self.behind = ''
        self._spent: Dict[str, float] = dict.fromkeys(PARTS, 0.0)
        self._last: Optional[Tuple[float, float, int, int]] = None
        self.values: List[Tuple[str, str]] = []

    def add(self, part: str, seconds: float) -> None:
        """Count `seconds` of wall time spent in `part` (only while :attr:`profiling`).

        :param part: one of :data:`PARTS`.
        :param seconds: wall time [s].
        """
        self._spent[part] += seconds

    def report(self, node_s: float, wall_s: float, ticks: int, received: int,
               running: bool = True) -> str:
        """Close a window: decide whether the loop is behind and what to report.

        :param node_s: now on the node's clock [s] (sim time with use_sim_time).
        :param wall_s: now on a wall clock [s].
        :param ticks: ticks run so far.
        :param received: joint states taken (and accepted) so far.
        :param running: whether the loop was meant to tick (started and active); a window
            in which it was not is no evidence.
        :return: '' while it keeps up, else one line saying how far behind and where the
            time went (when it was timed); :attr:`values` holds the key-value pairs.
        """
        last, self._last = self._last, (node_s, wall_s, ticks, received)
        spent, self._spent = self._spent, dict.fromkeys(PARTS, 0.0)
        timed, self.profiling = self.profiling, False
        self.values, self.behind = [], ''
        if last is None or not running:
            return ''
        node_dt, wall_dt = node_s - last[0], wall_s - last[1]
        d_ticks, d_received = ticks - last[2], received - last[3]
        if node_dt <= 0.0 or wall_dt <= 0.0:
            return ''   # a clock that stood still or went back (a simulation restart)
        expected = d_received if self.lockstep else self.rate * node_dt
        self.values = [('achieved_rate_hz', f'{d_ticks / node_dt:.1f}'),
                       ('joint_state_rate_hz', f'{d_received / node_dt:.1f}'),
                       ('real_time_factor', f'{node_dt / wall_dt:.3f}')]
        if d_ticks >= self.min_share * expected:
            return ''
        self.profiling = True
        line = (f'behind: {d_ticks} ticks of {expected:.0f} due in {node_dt:.2f} s '
                f'({d_ticks / node_dt:.0f} Hz of {self.rate:g}; {d_received} joint states)')
        if timed:
            shares = {part: spent[part] / wall_dt for part in PARTS}
            shares['outside'] = max(0.0, 1.0 - sum(shares.values()))
            self.values += [(f'time_{part}_share', f'{share:.3f}')
                            for part, share in shares.items()]
            line += '; wall time: ' + ', '.join(f'{part} {100 * share:.0f} %'
                                                for part, share in shares.items())
            line += ' (outside: executor, middleware, idle or waiting for a core)'
        self.behind = line
        return line
