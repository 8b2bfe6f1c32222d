"""Fig. 2 of the paper from a recorded bag: whole-body amplitude compliance under a push.

The controller's ShapeState carries sigma_d = (kappa, A1, A2) and tau'_ext = J^T tau_ext.
With omega = 0 the nominal wave is A1 = A, A2 = 0, so the desired amplitude is
A_d = |(A1, A2)| and the amplitude force is tau'_ext projected on the amplitude direction.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Dict, Optional

import numpy as np

from shape_compliance.recording.bag_reader import read_bag

SHAPE_STATE = '/shape_controller/shape_state'


@dataclass
class Fig2Result:
    """The curves of Fig. 2 and the checks the experiment must pass."""

    time: np.ndarray            # [s], sim time of each controller tick
    amplitude: np.ndarray       # A_d [rad]
    nominal: np.ndarray         # A_0 [rad]
    force: np.ndarray           # amplitude component of tau'_ext [N m]
    push_start: float
    push_end: float
    min_during_push: float
    recovered_at: Optional[float]   # first time after release within tolerance for good
    non_finite: Dict[str, int]      # topic -> messages with NaN/inf
    messages: Dict[str, int]        # topic -> message count

    @property
    def drop(self) -> float:
        """Largest relative fall of A_d below nominal during the push."""
        return 1.0 - self.min_during_push / float(np.median(self.nominal))

    def passed(self, min_drop: float = 0.05, recovery_s: float = 2.5) -> bool:
        """True when A_d fell during the push and recovered in time, with no NaN anywhere."""
        return (self.drop >= min_drop and self.recovered_at is not None
                and self.recovered_at - self.push_end <= recovery_s
                and not any(self.non_finite.values()))


def _non_finite(msg) -> bool:
    for name in ('position', 'velocity', 'effort', 'data', 'nominal', 'desired',
                 'desired_velocity', 'external_force', 'shape_force'):
        values = getattr(msg, name, None)
        if values is not None and len(values) and not np.all(np.isfinite(values)):
            return True
    return False


def analyse(bag: Path, push_start: float, push_end: float, tolerance: float = 0.05
            ) -> Fig2Result:
    """Read the bag and compute the Fig. 2 curves and checks.

    :param bag: bag directory.
    :param push_start: start of the push [s, sim time].
    :param push_end: end of the push [s].
    :param tolerance: relative band around nominal that counts as recovered.
    :return: the result.
    """
    stamps, desired, nominal, force = [], [], [], []
    counts: Dict[str, int] = {}
    bad: Dict[str, int] = {}
    for topic, msg, _ in read_bag(bag):
        counts[topic] = counts.get(topic, 0) + 1
        if _non_finite(msg):
            bad[topic] = bad.get(topic, 0) + 1
        if topic == SHAPE_STATE:
            stamps.append(msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec)
            desired.append(msg.desired)
            nominal.append(msg.nominal)
            force.append(msg.external_force)
    if not stamps:
        raise ValueError(f'{bag}: no {SHAPE_STATE} messages')
    t = np.asarray(stamps)
    order = np.argsort(t, kind='stable')
    t = t[order]
    desired = np.asarray(desired)[order]
    nominal = np.asarray(nominal)[order]
    force = np.asarray(force)[order]
    amplitude = np.hypot(desired[:, 1], desired[:, 2])
    amp0 = np.hypot(nominal[:, 1], nominal[:, 2])
    direction = nominal[:, 1:3] / np.maximum(amp0, 1e-9)[:, None]
    amp_force = np.sum(force[:, 1:3] * direction, axis=1)
    during = (t >= push_start) & (t < push_end)
    low = float(amplitude[during].min()) if during.any() else math.nan
    outside = np.abs(amplitude - amp0) > tolerance * amp0
    after = t >= push_end
    recovered = None
    if after.any():
        late_bad = np.nonzero(outside & after)[0]
        first_after = np.nonzero(after)[0][0]
        index = first_after if late_bad.size == 0 else late_bad[-1] + 1
        if index < t.size:
            recovered = float(t[index])
    return Fig2Result(t, amplitude, amp0, amp_force, push_start, push_end, low, recovered,
                      bad, counts)


def plot(result: Fig2Result, path: Path) -> Path:
    """Draw Fig. 2's left column: A_d(t) and tau'_ext(t), push interval shaded.

    :param result: the analysed run.
    :param path: PNG to write.
    :return: `path`.
    """
    import matplotlib
    matplotlib.use('Agg')
    import matplotlib.pyplot as plt
    fig, (ax_a, ax_f) = plt.subplots(2, 1, sharex=True, figsize=(7, 5), dpi=120)
    for ax in (ax_a, ax_f):
        ax.axvspan(result.push_start, result.push_end, color='0.9', label='push')
        ax.grid(True, alpha=0.3)
    ax_a.plot(result.time, result.nominal, 'k--', lw=1, label='$A_0$ (nominal)')
    ax_a.plot(result.time, result.amplitude, 'C0', lw=2, label='$A_d$')
    ax_a.set_ylabel('amplitude [rad]')
    ax_a.legend(loc='lower right')
    ax_a.set_title('Whole-body amplitude compliance (paper Fig. 2)')
    ax_f.plot(result.time, result.force, 'C3', lw=1.5, label=r"$\tau'_{ext}$ on $A$")
    ax_f.set_ylabel(r"$\tau'_{ext}$ [N m]")
    ax_f.set_xlabel('time [s]')
    ax_f.legend(loc='lower right')
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path)
    plt.close(fig)
    return path
