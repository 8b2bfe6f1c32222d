"""Fig. 5: independent amplitude compliance in three static activation windows (Section IV-B).

A static wave (omega = 0), W = 3 windows at pi/3, pi, 5 pi/3, A_1 = A_2 = A_3 = 1. Hands
bend the crests under the windows near the head and the middle from ~2 s to 5 s, then under
the middle and the tail from ~6 s to 8 s (balanced three-point bends, see
:func:`bridge_params`). Checks: in each push interval the two pushed windows' amplitudes
fall and the third stays near nominal; after each release every amplitude recovers.
"""

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import numpy as np
import yaml

from shape_compliance.experiments.configs import controller_dict, with_plant
from shape_compliance.experiments.figure import run_then_report
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.lockstep import quiet_stdout
from shape_compliance.experiments.run_spec import RunSpec
from shape_compliance.experiments.trace import Trace
from shape_compliance.control.factory import build_controller


@dataclass
class Phase:
    """One push interval and which windows it pushes."""

    start: float
    end: float
    pushed: Tuple[int, ...]   # 0-based window indices


def phases(cfg: Mapping[str, Any]) -> List[Phase]:
    """The push intervals of the experiment config.

    :param cfg: the experiment config (``phases``: list of {start, end, windows}).
    :return: the phases.
    """
    return [Phase(float(p['start']), float(p['end']), tuple(int(w) for w in p['windows']))
            for p in cfg['phases']]


def bridge_params(cfg: Mapping[str, Any], initial: Sequence[float], seed: int) -> Dict[str, Any]:
    """Bridge parameters: the static wave on a smooth floor, a three-point bend per window.

    A window is "pushed" by a hand on its crest, toward the body's principal axis (force
    ``force`` on each crest body), held by two hands at its flanks, the inflection points on
    either side (pushing the other way with the crest's total force shared between them). The
    forces are fixed in the world ('world' pushes along the normal of the axis of the initial
    pose) and balanced (zero net force and yaw moment), so the bend is local to the window and
    does not shove the snake across the floor. A hand on a flank shared by two pushed windows
    cancels out, as it would.

    :param cfg: the experiment config.
    :param initial: initial joint positions (the nominal shape).
    :param seed: run seed.
    :return: /sim_bridge parameters.
    """
    from sim_bridge.plant.simulator import SimConfig, SnakeSimulator
    with quiet_stdout(), SnakeSimulator(SimConfig(initial_joint_positions=tuple(initial))) as sim:
        xy = sim.link_positions()[:, :2]
        masses = sim.masses
    centre = masses @ xy / masses.sum()
    d = xy - centre
    _, vecs = np.linalg.eigh((d * masses[:, None]).T @ d)
    axis = vecs[:, -1]
    normal = np.array([-axis[1], axis[0]])
    force = float(cfg['force'])
    pushes = []
    for phase in cfg['phases']:
        timing = {'start': float(phase['start']), 'end': float(phase['end']),
                  'ramp': float(cfg['ramp']), 'balance': True, 'mode': 'world'}
        for bend in phase['bends']:
            crest, flanks = list(bend['crest']), list(bend['flanks'])
            side = float(np.sign(np.mean(d[crest] @ normal)))
            toward = [float(v) for v in (-side * normal).tolist()] + [0.0]
            away = [-v for v in toward[:2]] + [0.0]
            pushes.append(dict(timing, links=crest, force=force, direction=toward))
            pushes.append(dict(timing, links=flanks, direction=away,
                               force=force * len(crest) / len(flanks)))
    return {'physics_rate': float(cfg['physics_rate']),
            'duration': float(cfg['duration']), 'seed': int(seed),
            'initial_joint_positions': [float(v) for v in initial],
            'pushes': yaml.safe_dump(pushes, default_flow_style=True, width=1000).strip(),
            'snake': {'friction_mode': 'isotropic', 'friction': float(cfg['friction'])}}


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The runs of Fig. 5 (one; `trials` is ignored for this deterministic push test).

    :param cfg: the experiment config.
    :param seed: run seed.
    :param trials: ignored.
    :return: one run spec.
    """
    params = controller_dict(cfg['controller'])
    initial = build_controller(params).nominal_command()
    return [RunSpec(name='fig5', variant='three static windows', controller=params,
                    controller_name=cfg['controller'],
                    bridge=with_plant(bridge_params(cfg, initial, seed), cfg),
                    duration=float(cfg['duration']),
                    control_rate=float(cfg['control_rate']), seed=seed)]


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


def analyse(trace: Trace, cfg: Mapping[str, Any]) -> Fig5Result:
    """Per-phase amplitude drops and recovery.

    :param trace: the run.
    :param cfg: the experiment config (phases, checks).
    :return: the result.
    :raises ShortRecording: with fewer than two controller samples.
    """
    trace.require('fig5 analysis', control=2)
    t, a, a0 = trace.t, trace.desired, trace.nominal
    checks = cfg['checks']
    settle = float(checks['recovery_s'])
    plist = phases(cfg)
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
    _, trace = runs[0]
    result = analyse(trace, cfg)
    plot(result, Path(out) / f'fig5_{mode}.png')
    pushed = [float(np.mean(result.drops[i, list(p.pushed)]))
              for i, p in enumerate(result.phases)]
    return [{'experiment': 'fig5', 'mode': mode, 'variant': 'three static windows',
             'trials': 1, 'metric': 'mean drop of the pushed windows per phase',
             'value': ', '.join(f'{100 * d:.0f} %' for d in pushed),
             'check': 'PASS' if result.passed() else 'FAIL', 'details': result.summary()}]


run = run_then_report(specs, report)
