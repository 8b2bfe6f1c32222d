"""Fig. 2 of the paper from a recorded bag: whole-body amplitude compliance under a push.

The controller's ShapeState carries sigma_d = (kappa, A1, A2) and tau'_ext = J^T tau_ext.
With omega = 0 the nominal wave is A1 = A, A2 = 0, so the desired amplitude is
A_d = |(A1, A2)| and the amplitude force is tau'_ext projected on the amplitude direction.
"""

from dataclasses import dataclass
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Tuple

import numpy as np

from shape_compliance.experiments.figure import run_then_report
from shape_compliance.experiments.run_spec import RunSpec, scenario_specs
from shape_compliance.experiments.trace import ShortRecording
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
    if len(stamps) < 2:
        raise ShortRecording(f'{bag}: fig2 analysis: {len(stamps)} {SHAPE_STATE} messages '
                             '(needs 2)')
    return analyse_arrays(np.asarray(stamps), np.asarray(desired), np.asarray(nominal),
                          np.asarray(force), push_start, push_end, tolerance, bad, counts)


def analyse_trace(trace, push_start: float, push_end: float, tolerance: float = 0.05
                  ) -> Fig2Result:
    """Compute the Fig. 2 curves and checks from a run's trace (fast or nodes mode).

    :param trace: a :class:`shape_compliance.experiments.trace.Trace` of the serpenoid
        controller (sigma = kappa, A1, A2).
    :param push_start: start of the push [s, sim time].
    :param push_end: end of the push [s].
    :param tolerance: relative band around nominal that counts as recovered.
    :return: the result.
    :raises ShortRecording: with fewer than two controller samples.
    """
    trace.require('fig2 analysis', control=2)
    values = [trace.nominal, trace.desired, trace.external, trace.shape_force]
    bad = int(sum(int(np.sum(~np.all(np.isfinite(v), axis=1))) for v in values))
    return analyse_arrays(trace.t, trace.desired, trace.nominal, trace.external, push_start,
                          push_end, tolerance, {SHAPE_STATE: bad} if bad else {},
                          {SHAPE_STATE: int(trace.t.size)})


def analyse_arrays(t: np.ndarray, desired: np.ndarray, nominal: np.ndarray, force: np.ndarray,
                   push_start: float, push_end: float, tolerance: float = 0.05,
                   bad: Optional[Dict[str, int]] = None,
                   counts: Optional[Dict[str, int]] = None) -> Fig2Result:
    """The Fig. 2 curves and checks from per-tick arrays (rows: ticks).

    :param t: tick times [s].
    :param desired: sigma_d = (kappa, A1, A2) per tick.
    :param nominal: sigma_0 per tick.
    :param force: tau'_ext = J^T tau_ext per tick.
    :param push_start: start of the push [s].
    :param push_end: end of the push [s].
    :param tolerance: relative band around nominal that counts as recovered.
    :param bad: topic -> count of messages with non-finite values.
    :param counts: topic -> message count.
    :return: the result.
    """
    bad = dict(bad or {})
    counts = dict(counts or {})
    t = np.asarray(t, dtype=float)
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


# ------------------------------------------------------------------------------ runner hooks
def push_interval(spec: RunSpec) -> Tuple[float, float]:
    """When the scenario's hands push: from the first push's start to the last one's end.

    :param spec: the run's spec (its scenario and seed).
    :return: (start, end) [s].
    :raises ValueError: when the scenario has no push.
    """
    from sim_bridge.plant.scenarios import load_scenario
    pushes = load_scenario(spec.scenario, spec.seed).config.pushes
    if not pushes:
        raise ValueError(f'fig2: the scenario {spec.scenario!r} has no push')
    return min(p.start for p in pushes), max(p.end for p in pushes)


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The run of Fig. 2 for the experiment runner (one deterministic run).

    :param cfg: config/experiments/fig2.yaml.
    :param seed: run seed (the bridge's noise seed).
    :param trials: ignored.
    :return: one run spec.
    """
    return scenario_specs('fig2', cfg, seed)


def report(cfg, runs: list, out: Path, mode: str) -> list:
    """Analyse and plot the Fig. 2 run; rows for the results table.

    :param cfg: config/experiments/fig2.yaml.
    :param runs: [(spec, trace)].
    :param out: directory for the PNG.
    :param mode: 'fast' or 'nodes'.
    :return: one results row.
    """
    spec, trace = runs[0]
    result = analyse_trace(trace, *push_interval(spec))
    checks = cfg['checks']
    plot(result, Path(out) / f'fig2_{mode}.png')
    ok = result.passed(float(checks['min_drop']), float(checks['recovery_s']))
    recovery = 'never' if result.recovered_at is None else \
        f'{result.recovered_at - result.push_end:.2f} s after release'
    pushed = (result.time > result.push_start + 0.5) & (result.time < result.push_end)
    return [{'experiment': 'fig2', 'mode': mode, 'variant': spec.variant,
             'trials': 1, 'metric': 'A_d drop during push', 'value': f'{100 * result.drop:.1f} %',
             'check': 'PASS' if ok else 'FAIL',
             'details': f'A_0 {np.median(result.nominal):.3f} rad, min A_d '
                        f'{result.min_during_push:.3f} rad, back within 5 %: {recovery}, '
                        f"mean tau'_ext on A during push "
                        f'{np.mean(result.force[pushed]) if pushed.any() else math.nan:.2f} N m'}]


run = run_then_report(specs, report)
