"""A one-line progress bar for long experiments."""

import math
import sys
import time


class Progress:
    """A one-line progress bar on stderr (no dependencies): done/total, elapsed, ETA."""

    def __init__(self, label: str, total: float, unit: str = '', stream=None,
                 min_interval: float = 0.5) -> None:
        """Start the bar.

        :param label: text in front.
        :param total: amount of work (trials, simulated seconds, ...).
        :param unit: shown after the counts.
        :param stream: where to write (default stderr).
        :param min_interval: least wall time between redraws [s].
        """
        self.label, self.total, self.unit = label, float(total), unit
        self.stream = stream or sys.stderr
        self.done = 0.0
        self.start = time.monotonic()
        self._drawn = 0.0
        self.min_interval = min_interval
        self._tty = hasattr(self.stream, 'isatty') and self.stream.isatty()
        self._finished = False
        self.draw(force=True)

    def advance(self, amount: float = 1.0) -> None:
        """Count `amount` more work done and redraw (throttled).

        :param amount: work done since the last call.
        """
        self.done = min(self.total, self.done + amount)
        self.draw()

    def draw(self, force: bool = False) -> None:
        """Redraw the line now (if forced or due).

        :param force: ignore the redraw interval.
        """
        now = time.monotonic()
        if not force and now - self._drawn < self.min_interval and self.done < self.total:
            return
        if not self._tty and not force and now - self._drawn < 10.0 and \
                self.done < self.total:
            return   # a log file gets a line every 10 s, not a stream of them
        self._drawn = now
        frac = self.done / self.total if self.total > 0 else 1.0
        width = 24
        bar = '#' * int(round(frac * width))
        elapsed = now - self.start
        eta = elapsed * (1.0 - frac) / frac if frac > 0 else math.nan
        text = (f'{self.label} [{bar:<{width}}] {self.done:g}/{self.total:g}{self.unit} '
                f'{elapsed:5.0f} s elapsed, ETA {eta:4.0f} s')
        finished = self.done >= self.total
        if finished and self._finished:
            return
        self._finished = finished
        end = '\r' if self._tty and not finished else '\n'
        self.stream.write(text + end)
        self.stream.flush()

    def close(self) -> None:
        """Finish the line."""
        if self.done < self.total:
            self.done = self.total
        self.draw(force=True)
