"""Timing statistics of a fixed-rate loop: rate, period jitter, compute time, late ticks.

Kept apart from ROS so the arithmetic is tested alone; the controller node feeds it
perf_counter readings and publishes the summary on /diagnostics.
"""

from typing import Dict

import numpy as np


class LoopStats:
    """Ring buffers of the last `window` tick periods and compute times."""

    def __init__(self, period: float, window: int = 2000) -> None:
        """Start empty.

        :param period: nominal period [s].
        :param window: number of ticks the statistics cover.
        """
        self.period = period
        self._periods = np.zeros(window)
        self._compute = np.zeros(window)
        self._n = 0
        self._last_start = None
        self.ticks = 0
        self.late = 0

    def start(self, now: float) -> None:
        """Record the start of a tick at wall time `now` [s]."""
        if self._last_start is not None:
            period = now - self._last_start
            self._periods[self._n % self._periods.size] = period
            # A tick is late when it starts more than half a period after it was due.
            if period > 1.5 * self.period:
                self.late += 1
        self._last_start = now

    def stop(self, now: float) -> None:
        """Record the end of the tick started last, at wall time `now` [s]."""
        if self._last_start is None:
            return
        self._compute[self._n % self._compute.size] = now - self._last_start
        self._n += 1
        self.ticks += 1

    def restart(self) -> None:
        """Forget the previous tick's start (after a pause, so the gap is not a period)."""
        self._last_start = None

    def summary(self) -> Dict[str, float]:
        """Statistics over the window, times in microseconds.

        :return: rate_hz, jitter_p99_us (|period - nominal|), period_max_us,
            compute_mean_us, compute_p99_us, compute_max_us, late_share, ticks.
        """
        n = min(self._n, self._periods.size)
        if n < 2:
            return {'ticks': float(self.ticks), 'late_share': 0.0}
        periods = self._periods[:n]
        compute = self._compute[:n]
        us = 1e6
        return {
            'rate_hz': float(1.0 / max(periods.mean(), 1e-12)),
            'jitter_p99_us': float(np.percentile(np.abs(periods - self.period), 99) * us),
            'period_max_us': float(periods.max() * us),
            'compute_mean_us': float(compute.mean() * us),
            'compute_p99_us': float(np.percentile(compute, 99) * us),
            'compute_max_us': float(compute.max() * us),
            'late_share': float(self.late / max(self.ticks, 1)),
            'ticks': float(self.ticks),
        }
