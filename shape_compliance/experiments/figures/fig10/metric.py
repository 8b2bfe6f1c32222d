"""Fig. 10's metric: cycles per metre of a trial, from its head path."""

from dataclasses import dataclass
import math

import numpy as np

from shape_compliance.experiments.trace import ShortRecording
from sim_bridge.metrics import arc_length_travelled, cycles_per_metre, wave_cycles


def moving_average(values: np.ndarray, window: int) -> np.ndarray:
    """Centred moving average over `window` samples, only where the window fits.

    :param values: (n, d).
    :param window: samples (>= 1).
    :return: (n - window + 1, d); empty when n < window.
    """
    values = np.asarray(values, dtype=float)
    if window <= 1:
        return values
    if len(values) < window:
        return values[:0]
    csum = np.cumsum(np.vstack([np.zeros((1, values.shape[1])), values]), axis=0)
    return (csum[window:] - csum[:-window]) / window


@dataclass
class TrialMetric:
    """The Fig. 10 metric of one trial and what it is made of."""

    duration: float        # T [s]
    cycles: float          # N = omega T / (2 pi)
    distance: float        # D: path length of the period-averaged head [m]
    head_arc: float        # raw arc length of the head [m]
    displacement: float    # |head(T) - head(0)|, period-averaged ends [m]
    exited: bool           # ended by leaving the hull (else by the time limit)
    flips: int = 0         # amplitudes turned against their nominal (controlled.sign_flips)

    @property
    def cycles_per_metre(self) -> float:
        """N / D (inf when the head made no progress)."""
        return cycles_per_metre(self.cycles, self.distance)


def trial_metric(pose_t: np.ndarray, head_xy: np.ndarray, omega: float, duration: float,
                 exited: bool = False) -> TrialMetric:
    """Cycles per metre of one trial from the head's sampled positions.

    D is the length of the head's path after a centred moving average over one wave period
    P = 2 pi / omega. That smoothed path spans T - P of the trial, so its length is scaled by
    T / (T - P): steady travel at speed v scores D = v T whatever the trial's length. A trial
    shorter than 1.5 periods has no usable average; its D is the net displacement of the
    head (start to end), 0 for a single sample.

    :param pose_t: sample times [s], evenly spaced (repeated stamps are tolerated).
    :param head_xy: (n, 2) head positions [m].
    :param omega: nominal temporal frequency [rad/s].
    :param duration: trial duration T [s].
    :param exited: whether the trial ended by leaving the hull.
    :return: the metric.
    :raises ShortRecording: without any sample.
    """
    pose_t = np.asarray(pose_t, dtype=float)
    head_xy = np.asarray(head_xy, dtype=float)
    if head_xy.ndim != 2 or not len(head_xy):
        raise ShortRecording('fig10 metric: no pose samples')
    head_xy = head_xy[:, :2]
    cycles = wave_cycles(omega, duration)
    # Only steps forward in time: a repeated stamp (two samples of one tick) is no step.
    steps = np.diff(pose_t)
    steps = steps[steps > 0.0]
    dt = float(np.median(steps)) if steps.size else 1.0
    period = 2.0 * math.pi / abs(omega) if omega else 0.0
    window = max(1, int(round(period / dt))) if omega else 1
    span = (len(head_xy) - window) * dt
    if len(head_xy) > 1 and span >= 0.5 * period:
        smooth = moving_average(head_xy, window)
        distance = arc_length_travelled(smooth) * (len(head_xy) - 1) / \
            max(len(head_xy) - window, 1)
        disp = float(np.hypot(*(smooth[-1] - smooth[0])))
    else:
        disp = float(np.hypot(*(head_xy[-1] - head_xy[0]))) if len(head_xy) > 1 else 0.0
        distance = disp
    return TrialMetric(duration, cycles, distance, arc_length_travelled(head_xy), disp, exited)
