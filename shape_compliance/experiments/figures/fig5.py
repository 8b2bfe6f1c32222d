"""Fig. 5: independent amplitude compliance in three static activation windows (Section IV-B).

A static wave (omega = 0), W = 3 windows at pi/3, pi, 5 pi/3, A_1 = A_2 = A_3 = 1. Hands
bend the crests under the windows near the head and the middle from ~2 s to 5 s, then under
the middle and the tail from ~6 s to 8 s (balanced three-point bends, the scenario
``config/scenarios/fig5_windows_push.yaml``). Checks: in each push interval the two pushed
windows' amplitudes fall and the third stays near nominal; after each release every
amplitude recovers.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any, List, Mapping, Sequence, Tuple

import numpy as np

from shape_compliance.experiments.figure import run_then_report
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.run_spec import RunSpec, scenario_specs
from shape_compliance.experiments.trace import Trace


@dataclass
class Phase:
    """One push interval and which windows it pushes."""

    start: float
    end: float
    pushed: Tuple[int, ...]   # 0-based window indices


def phases(cfg: Mapping[str, Any], pushes: Sequence[Any]) -> List[Phase]:
    """The push phases: the scenario's bends grouped by their interval, in time order.

    :param cfg: the experiment config (``pushed_windows``: the windows of each phase).
    :param pushes: the scenario's pushes (:class:`sim_bridge.plant.simulator.Push`).
    :return: the phases.
    :raises ValueError: when the phases and ``pushed_windows`` do not pair up.
    """
    intervals = sorted({(p.start, p.end) for p in pushes if p.mode == 'bend'})
    windows = cfg['pushed_windows']
    if len(windows) != len(intervals):
        raise ValueError(f'fig5: {len(intervals)} push phases in the scenario, '
                         f'{len(windows)} entries in pushed_windows')
    return [Phase(start, end, tuple(int(w) for w in pushed))
            for (start, end), pushed in zip(intervals, windows)]


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The run of Fig. 5 (one; `trials` is ignored for this deterministic push test).

    :param cfg: the experiment config.
    :param seed: run seed.
    :param trials: ignored.
    :return: one run spec.
    """
    return scenario_specs('fig5', cfg, seed)


@dataclass
class Fig5Result:
    """Window amplitudes over time and the per-phase checks."""

    t: np.ndarray
    amplitudes: np.ndarray     # (ticks, 3)
    nominal: np.ndarray        # (ticks, 3)
    force: np.ndarray          # (ticks, 3), J^T tau_ext per window
    phases: List[Phase]
    drops: np.ndarray          # (phases, windows): largest relative fall during the phase
    recovered: np.ndarray      # (phases,): worst |A - A0| / A0 from 1.5 s after release
    min_drop: float
    max_other: float
    tolerance: float

    def passed(self) -> bool:
        """Pushed windows fell, the other stayed near nominal, all recovered."""
        ok = np.all(np.isfinite(self.amplitudes))
        for i, phase in enumerate(self.phases):
            pushed = list(phase.pushed)
            other = [w for w in range(self.amplitudes.shape[1]) if w not in pushed]
            ok &= bool(np.all(self.drops[i, pushed] >= self.min_drop))
            ok &= bool(np.all(self.drops[i, other] <= self.max_other))
            ok &= bool(self.recovered[i] <= self.tolerance)
        return bool(ok)

    def summary(self) -> str:
        """One line: drops per phase and recovery."""
        parts = []
        for i, phase in enumerate(self.phases):
            drops = ', '.join(f'A{w + 1} {100 * self.drops[i, w]:.0f}%'
                              for w in range(self.drops.shape[1]))
            parts.append(f'{phase.start:g}-{phase.end:g} s: {drops}; '
                         f'after release within {100 * self.recovered[i]:.1f}%')
        return ' | '.join(parts)


def analyse(trace: Trace, cfg: Mapping[str, Any], spec: RunSpec) -> Fig5Result:
    """Per-phase amplitude drops and recovery.

    :param trace: the run.
    :param cfg: the experiment config (pushed_windows, checks).
    :param spec: its spec (the scenario and seed of the bends).
    :return: the result.
    :raises ShortRecording: with fewer than two controller samples.
    """
    from sim_bridge.plant.scenarios import load_scenario
    trace.require('fig5 analysis', control=2)
    t, a, a0 = trace.t, trace.desired, trace.nominal
    checks = cfg['checks']
    settle = float(checks['recovery_s'])
    plist = phases(cfg, load_scenario(spec.scenario, spec.seed).config.pushes)
    drops = np.zeros((len(plist), a.shape[1]))
    recovered = np.zeros(len(plist))
    for i, phase in enumerate(plist):
        during = (t >= phase.start) & (t < phase.end)
        # A phase the run did not reach has no drop (NaN fails the check).
        drops[i] = 1.0 - np.min(a[during] / a0[during], axis=0) if during.any() else np.nan
        nxt = plist[i + 1].start if i + 1 < len(plist) else t[-1] + 1.0
        after = (t >= phase.end + settle) & (t < nxt)
        recovered[i] = float(np.max(np.abs(a[after] - a0[after]) / np.abs(a0[after]))) \
            if after.any() else np.inf
    return Fig5Result(t, a, a0, trace.external, plist, drops, recovered,
                      float(checks['min_drop']), float(checks['max_other']),
                      float(checks['tolerance']))


def plot(result: Fig5Result, path: Path) -> Path:
    """Fig. 5's left column: A_1, A_2, A_3 vs t, push intervals shaded.

    :param result: the analysed run.
    :param path: PNG to write.
    :return: `path`.
    """
    plt = pyplot()
    n = result.amplitudes.shape[1]
    fig, axes = plt.subplots(n, 1, sharex=True, figsize=(7, 5.5))
    for w, ax in enumerate(axes):
        for phase in result.phases:
            shade = '0.8' if w in phase.pushed else '0.93'
            ax.axvspan(phase.start, phase.end, color=shade, lw=0)
        ax.plot(result.t, result.nominal[:, w], 'k--', lw=1)
        ax.plot(result.t, result.amplitudes[:, w], f'C{w}', lw=2)
        ax.set_ylabel(f'$A_{w + 1}$ [rad]')
        ax.set_ylim(0.0, 1.3 * float(np.max(result.nominal[:, w])))
        ax.grid(True, alpha=0.3)
    axes[0].set_title('Amplitude compliance in three static windows (paper Fig. 5)\n'
                      'dark: this window is pushed; dashed: nominal', fontsize=10)
    axes[-1].set_xlabel('time [s]')
    fig.tight_layout()
    return save_figure(fig, path)


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str) -> list:
    """Analyse and plot the Fig. 5 run; rows for the results table.

    :param cfg: config/experiments/fig5.yaml.
    :param runs: [(spec, trace)].
    :param out: directory for the PNG.
    :param mode: 'fast' or 'nodes'.
    :return: one results row.
    """
    spec, trace = runs[0]
    result = analyse(trace, cfg, spec)
    plot(result, Path(out) / f'fig5_{mode}.png')
    pushed = [float(np.mean(result.drops[i, list(p.pushed)]))
              for i, p in enumerate(result.phases)]
    return [{'experiment': 'fig5', 'mode': mode, 'variant': spec.variant,
             'trials': 1, 'metric': 'mean drop of the pushed windows per phase',
             'value': ', '.join(f'{100 * d:.0f} %' for d in pushed),
             'check': 'PASS' if result.passed() else 'FAIL', 'details': result.summary()}]


run = run_then_report(specs, report)
