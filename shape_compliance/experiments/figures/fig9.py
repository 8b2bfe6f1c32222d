"""Fig. 9 (Section V): the anti-compliant hexapod keeps its body level on a changing slope.

Scenario ``config/scenarios/fig9_platform.yaml``: the SEA hexapod stands in its nominal
stance; at ~2 s the platform under its left feet (legs 1, 3, 5) rises. Controller
``config/controllers/fig9_hexapod.yaml``: one shape parameter per leg (eq. 19), anti-compliance
with a gravity feed-forward, F_sigma = F_g - J^T tau_ext. It senses only joint torques: the body's
orientation is never fed to it (no inertial sensing), it is read from the simulator's ground
truth for the plot alone.

Runs on the same scenario (``variants`` of config/experiments/fig9.yaml): the controller as
configured, variants with other gains, and *no compliance* (the nominal stance held open
loop, F_sigma = 0), last. F_g is calibrated once (``calibrate_gravity``) from the measured
stance load of an open-loop standing run on flat ground, as the config's comment asks
("recompute from a stance sample"). The plot shows every variant's body roll and each leg's
shape parameter sigma_i in the first. Check: after the platform has risen, the first
variant's roll is at most ``max_roll_ratio`` of the rigid body's.
"""

from dataclasses import replace
import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Tuple

import numpy as np

from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.run_spec import RunSpec, scenario_specs
from shape_compliance.experiments.trace import Trace


def roll_pitch(quaternions: np.ndarray) -> np.ndarray:
    """Roll and pitch [rad] of (x, y, z, w) quaternions (ZYX Euler angles).

    :param quaternions: (n, 4).
    :return: (n, 2): roll about the body's x, pitch about its y.
    """
    x, y, z, w = np.asarray(quaternions, dtype=float).T
    roll = np.arctan2(2 * (w * x + y * z), 1 - 2 * (x * x + y * y))
    pitch = np.arcsin(np.clip(2 * (w * y - z * x), -1.0, 1.0))
    return np.stack([roll, pitch], axis=1)


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The runs of Fig. 9: the variants of the config, the last one held open loop.

    :param cfg: config/experiments/fig9.yaml (``variants``: label, controller overrides,
        open_loop).
    :param seed: scenario seed.
    :param trials: ignored.
    :return: one run spec per variant.
    """
    return scenario_specs('fig9', cfg, seed)


def rise(cfg: Mapping[str, Any]) -> Tuple[float, float]:
    """When the scenario's platform starts and stops rising (its file says it once).

    :param cfg: the experiment config (``scenario``).
    :return: (start, end) [s].
    :raises ValueError: when the scenario has no platform.
    """
    from sim_bridge.plant.scenarios import load_scenario
    platform = getattr(load_scenario(cfg['scenario']).config, 'platform', None)
    if platform is None:
        raise ValueError(f"fig9: scenario {cfg['scenario']!r} has no platform")
    return platform.start, platform.end


def calibration_spec(cfg: Mapping[str, Any], seed: int) -> RunSpec:
    """Open-loop standing on flat ground (the scenario before the platform moves).

    :param cfg: the experiment config.
    :param seed: scenario seed.
    :return: the run spec.
    :raises ValueError: when the platform starts rising within 0.05 s.
    """
    start = rise(cfg)[0]
    if start <= 0.05:
        raise ValueError(f'fig9: the platform rises at {start:g} s; the F_g calibration '
                         'stands until 0.05 s before it')
    return replace(specs(cfg, seed, 1)[0], variant='F_g calibration', label='fig9-calibration',
                   open_loop=True, duration=start - 0.05)


def gravity_feedforward(trace: Trace, start: float, sign: float = -1.0) -> List[float]:
    """F_g that cancels the measured stance load: -sign x mean J^T tau_ext from `start` on.

    F = sign J^T tau_ext + F_g is then zero in the nominal stance (for anti-compliance,
    sign = -1, F_g is the mean measured shape force itself).

    :param trace: the open-loop standing run.
    :param start: skip the settling before this time [s].
    :param sign: the controller's compliance_sign.
    :return: one value per leg.
    """
    keep = trace.t >= start
    return [float(-sign * v) for v in trace.external[keep].mean(axis=0)]


def run(cfg: Dict[str, Any], seed: int, trials: int, execute, out: Path, mode: str) -> list:
    """Calibrate F_g if asked (fast mode, once), then run both variants and report.

    :param cfg: the experiment config.
    :param seed: scenario seed.
    :param trials: ignored.
    :param execute: the runner's executor.
    :param out: results directory.
    :param mode: 'fast' or 'nodes'.
    :return: results rows.
    """
    run_specs = specs(cfg, seed, trials)
    note = 'F_g from the config'
    if cfg['calibrate_gravity']:
        cal = execute.sibling('fast')   # one run: on one worker whatever the engine
        done = cal([calibration_spec(cfg, seed)], 'F_g calibration')
        execute.failures.extend(cal.failures)
        if done:
            skip = float(cfg['calibration_skip'])
            for spec in run_specs:
                sign = float(spec.controller.get('compliance_sign', 1.0))
                fg = gravity_feedforward(done[0][1], skip, sign)
                spec.controller = dict(spec.controller, gravity_feedforward=fg)
            note = f'F_g calibrated standing [{", ".join(f"{v:.2f}" for v in fg)}]'
    rows = report(cfg, execute(run_specs), out, mode)
    for row in rows:
        row['details'] = f"{row['details']}; {note}"
    return rows


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str) -> list:
    """Body roll of every variant, sigma per leg of the first; one results row per variant.

    :param cfg: config/experiments/fig9.yaml.
    :param runs: [(spec, trace)].
    :param out: directory for the PNG.
    :param mode: 'fast' or 'nodes'.
    :return: results rows; the first variant's carries the check against the last one
        (the rigid stance).
    """
    by = {spec.variant: trace for spec, trace in runs}
    order = [v['label'] for v in cfg['variants'] if v['label'] in by]
    settle = float(cfg['settle_after'])
    rising = rise(cfg)
    start = rising[0]
    stats = {}
    for name in order:
        trace = by[name]
        trace.require('fig9 roll', control=2, poses=2)
        rp = roll_pitch(trace.orientations[:, 0])
        before = rp[trace.pose_t < start, 0]
        level = float(np.mean(before)) if before.size else 0.0
        late = trace.pose_t >= settle
        # A run that ended before settling has no late roll (NaN fails the check).
        roll = float(np.mean(np.abs(rp[late, 0] - level))) if late.any() else math.nan
        stats[name] = (rp, level, roll)
    plot({k: by[k] for k in order}, stats, rising, Path(out) / f'fig9_{mode}.png')
    rigid = cfg['variants'][-1]['label']
    rows = []
    for name in order:
        trace = by[name]
        roll = stats[name][2]
        settled = trace.t >= settle
        sig = (trace.desired[settled].mean(axis=0) if settled.any()
               else np.full(trace.desired.shape[1], math.nan))
        change = load_change(trace, start, settle)
        delta = ', '.join(f'{v:+.3f}' for v in change)
        row = {'experiment': 'fig9', 'mode': mode, 'variant': name, 'trials': 1,
               'metric': f'mean |roll| after {settle:g} s',
               'value': f'{math.degrees(roll):.2f} deg',
               'details': f'sigma per leg after the rise [{", ".join(f"{v:.2f}" for v in sig)}]'
                          f' (nominal {trace.nominal[0, 0]:.2f}; legs 1, 3, 5 left); '
                          f'change of J^T tau_ext per leg [{delta}] N m'}
        if name == order[0] and rigid in stats and name != rigid:
            ratio = roll / stats[rigid][2] if stats[rigid][2] > 0 else math.inf
            ok = ratio <= float(cfg['checks']['max_roll_ratio'])
            row['check'] = 'PASS' if ok else 'FAIL'
            row['details'] += f'; roll / rigid roll = {ratio:.2f}'
        rows.append(row)
    return rows


def load_change(trace: Trace, before: float, after: float) -> np.ndarray:
    """Each leg's measured shape force J^T tau_ext after settling less that before the rise.

    :param trace: a run.
    :param before: the rise starts here [s] (the mean of the ticks before it).
    :param after: settled from here [s] (the mean of the ticks from it on).
    :return: one value per leg [N m] (NaN where either span is empty).
    """
    early, late = trace.t < before, trace.t >= after
    if not early.any() or not late.any():
        return np.full(trace.external.shape[1], math.nan)
    return trace.external[late].mean(axis=0) - trace.external[early].mean(axis=0)


def plot(by: Mapping[str, Trace], stats: Mapping[str, Any], rising: Tuple[float, float],
         path: Path) -> Path:
    """Body roll vs t (both runs) and sigma per leg (compliant run), platform rise shaded.

    :param by: variant -> trace.
    :param stats: variant -> (roll/pitch, level, late mean |roll|).
    :param rising: when the platform rises, shaded (:func:`rise`) [s].
    :param path: PNG to write.
    :return: `path`.
    """
    plt = pyplot()
    fig, (ax_r, ax_s) = plt.subplots(2, 1, sharex=True, figsize=(7, 5.5))
    for ax in (ax_r, ax_s):
        ax.axvspan(*rising, color='0.9', lw=0)
        ax.grid(True, alpha=0.3)
    names = list(by)
    for k, name in enumerate(names):
        trace = by[name]
        rp = stats[name][0]
        rigid = k == len(names) - 1
        ax_r.plot(trace.pose_t, np.degrees(rp[:, 0]), color='k' if rigid else f'C{k}',
                  ls='--' if rigid else '-', lw=2, label=name)
    ax_r.set_ylabel('body roll [deg]')
    ax_r.legend(loc='best', fontsize=8)
    ax_r.set_title('Hexapod on a rising platform under its left feet (paper Fig. 9)\n'
                   'anti-compliance F = F_g - J^T tau, joint torques only', fontsize=10)
    comp = by.get(names[0]) if names else None
    if comp is not None:
        for i in range(comp.desired.shape[1]):
            side = 'left' if i % 2 == 0 else 'right'
            ax_s.plot(comp.t, comp.desired[:, i], color=f'C{i}', lw=1.5,
                      ls='-' if side == 'left' else ':', label=f'leg {i + 1} ({side})')
        ax_s.plot(comp.t, comp.nominal[:, 0], 'k--', lw=1, label='nominal')
    ax_s.set_ylabel(r'$\sigma_i$ [rad]' + f' ({names[0]})' if names else '')
    ax_s.set_xlabel('time [s]')
    ax_s.legend(loc='best', fontsize=7, ncol=4)
    fig.tight_layout()
    return save_figure(fig, path)
