"""Fig. 7 (Section IV-C): torsional compliance with a travelling wave over a rock pile.

The controller of Fig. 6 (eqs. 17-18, three torsional windows, DMP) with omega = 1: the wave
sin(eta s - omega t) and the windows travel from head to tail and hand their twists on
(eqs. 15-16), so a twist taken where the body meets a rock moves down the body with the
wave. Controller ``config/controllers/fig7_torsional_rocks.yaml``, scenario
``config/scenarios/fig7_rock_pile.yaml`` (a seeded heap of boxes and spheres ahead of the
snake, unknown to the controller: it senses joint torques only).

Runs (``variants`` of config/experiments/fig7.yaml): per trial i, the pile drawn with seed
(base seed + i), the compliant controller and, last, the same travelling wave held open loop
(F_sigma = 0, rigid shape on the same series-elastic modules). Metric: forward progress
along the initial heading (the body's principal axis toward the head at t = 0) of the
centre of mass and of the head over the run [m], per trial and variant. The plot shows
phi_j vs t of the first compliant trial (the paper's left column) and the progress per trial
and variant.
"""

from pathlib import Path
from typing import Any, Dict, List, Mapping

import numpy as np

from shape_compliance.experiments.figure import run_then_report
from shape_compliance.experiments.plotting import pyplot, save_figure
from shape_compliance.experiments.run_spec import RunSpec, scenario_specs
from shape_compliance.experiments.trace import Trace


def specs(cfg: Mapping[str, Any], seed: int, trials: int) -> List[RunSpec]:
    """The runs of Fig. 7: every variant on every trial's pile, the last variant open loop.

    :param cfg: config/experiments/fig7.yaml.
    :param seed: base seed; trial i uses pile seed + i.
    :param trials: trials per variant.
    :return: one run spec per (trial, variant); ``bridge``: the bridge node's parameters
        for the same run (``scenario``, ``seed``), as in :func:`fig6.specs`.
    """
    return [spec for trial in range(int(trials))
            for spec in scenario_specs('fig7', cfg, int(seed) + trial, trial)]


def heading(positions: np.ndarray) -> np.ndarray:
    """Unit vector of the body's principal axis in the ground plane, pointing to the head.

    :param positions: (bodies, 3) module centres, head first [m].
    :return: (2,) the heading.
    """
    xy = positions[:, :2]
    d = xy - xy.mean(axis=0)
    axis = np.linalg.eigh(d.T @ d)[1][:, -1]
    return axis if d[0] @ axis >= 0.0 else -axis


def progress(trace: Trace, radius: float = 0.025, lift: float = 0.01) -> Dict[str, Any]:
    """Forward progress of the centre of mass and the head along the initial heading.

    :param trace: one run.
    :param radius: module radius [m] (a module on the ground has its centre this high).
    :param lift: a module more than this above the ground is on a stone [m].
    :return: 'com' and 'head' [m] at the end, 'com_t' (pose samples,) [m] over time,
        'z_max' the highest module centre reached [m], 'on_pile_until' the last pose time
        with some module on a stone [s] (0 if never).
    :raises ShortRecording: with fewer than two pose samples.
    """
    trace.require('fig7 progress', poses=2)
    pos = trace.positions
    u = heading(pos[0])
    com = pos.mean(axis=1)[:, :2]
    along = (com - com[0]) @ u
    lifted = trace.pose_t[pos[:, :, 2].max(axis=1) > radius + lift]
    return {'com': float(along[-1]), 'head': float((pos[-1, 0, :2] - pos[0, 0, :2]) @ u),
            'com_t': along, 'z_max': float(pos[:, :, 2].max()),
            'on_pile_until': float(lifted[-1]) if lifted.size else 0.0}


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str) -> list:
    """Progress per trial and variant, Fig. 7's plot; one results row per variant.

    :param cfg: config/experiments/fig7.yaml.
    :param runs: [(spec, trace)].
    :param out: directory for the PNG.
    :param mode: 'fast' or 'nodes'.
    :return: results rows (value: mean COM progress over the trials).
    """
    from sim_bridge.plant.scenarios import load_scenario
    order = [v['label'] for v in cfg['variants']]
    table: Dict[str, Dict[int, Dict[str, Any]]] = {name: {} for name in order}
    traces: Dict[str, Dict[int, Trace]] = {name: {} for name in order}
    radius = load_scenario(cfg['scenario']).config.snake.module_radius
    for spec, trace in runs:
        table[spec.variant][int(spec.trial)] = progress(trace, radius)
        traces[spec.variant][int(spec.trial)] = trace
    order = [name for name in order if table[name]]
    plot(traces, table, order, Path(out) / f'fig7_{mode}.png')
    rigid = cfg['variants'][-1]['label']
    rows = []
    for name in order:
        trials = sorted(table[name])
        com = np.array([table[name][k]['com'] for k in trials])
        head = np.array([table[name][k]['head'] for k in trials])
        rms = np.array([np.sqrt(np.mean(traces[name][k].desired ** 2)) for k in trials])
        seeds = [int(traces[name][k].meta.get('seed', k)) for k in trials]
        until = ', '.join(f"{table[name][k]['on_pile_until']:.1f}" for k in trials)
        details = (f'per trial (pile seeds {seeds}): COM '
                   f'[{", ".join(f"{100 * v:+.1f}" for v in com)}] cm, head '
                   f'[{", ".join(f"{100 * v:+.1f}" for v in head)}] cm; rms phi '
                   f'{np.mean(rms):.3f} rad; highest module '
                   f'{100 * max(table[name][k]["z_max"] for k in trials):.1f} cm; some '
                   f'module on a stone until t = [{until}] s')
        if name != rigid and table.get(rigid):
            both = [k for k in trials if k in table[rigid]]
            diff = np.array([table[name][k]['com'] - table[rigid][k]['com'] for k in both])
            better = int(np.sum(diff > 0))
            details += (f'; vs {rigid}: COM {", ".join(f"{100 * v:+.1f}" for v in diff)} cm '
                        f'({better}/{len(both)} trials further)')
        if np.mean(com) <= 0.0:
            details += '; net motion is backward, away from the pile'
        rows.append({'experiment': 'fig7', 'mode': mode, 'variant': name,
                     'trials': len(trials),
                     'metric': 'COM progress along the initial heading in '
                               f'{float(cfg["duration"]):g} s',
                     'value': f'{100 * np.mean(com):+.1f} ± {100 * np.std(com):.1f} cm',
                     'details': details})
    return rows


def plot(traces: Mapping[str, Mapping[int, Trace]],
         table: Mapping[str, Mapping[int, Mapping[str, Any]]], order: List[str],
         path: Path) -> Path:
    """phi_j vs t of the first compliant trial; COM progress vs t and at the end per trial.

    :param traces: variant -> trial -> trace.
    :param table: variant -> trial -> :func:`progress` result.
    :param order: variants, the rigid one last.
    :param path: PNG to write.
    :return: `path`.
    """
    plt = pyplot()
    fig, (ax_p, ax_c, ax_b) = plt.subplots(3, 1, figsize=(7, 8.5))
    first = traces[order[0]]
    if first:
        k0 = min(first)
        trace = first[k0]
        for j in range(trace.desired.shape[1]):
            ax_p.plot(trace.t, trace.desired[:, j], color=f'C{j}', lw=1.2,
                      label=f'$\\varphi_{j + 1}$')
        ax_p.set_title(f'Torsional compliance over a rock pile, omega = 1 (paper Fig. 7)\n'
                       f'twists of {order[0]}, trial {k0} (pile seed '
                       f'{trace.meta.get("seed", k0)})', fontsize=10)
    ax_p.axhline(0.0, color='k', lw=0.6)
    ax_p.set_xlabel('time [s]')
    ax_p.set_ylabel(r'twist $\varphi_j$ [rad]')
    ax_p.legend(loc='best', fontsize=8, ncol=3)
    ax_p.grid(True, alpha=0.3)
    for v, name in enumerate(order):
        rigid = v == len(order) - 1 and len(order) > 1
        for k in sorted(table[name]):
            ax_c.plot(traces[name][k].pose_t, 100 * table[name][k]['com_t'],
                      color='k' if rigid else f'C{v + 3}', ls='--' if rigid else '-', lw=1,
                      label=name if k == min(table[name]) else None)
    ax_c.axhline(0.0, color='k', lw=0.6)
    ax_c.set_xlabel('time [s]')
    ax_c.set_ylabel('COM progress [cm]')
    ax_c.legend(loc='best', fontsize=8)
    ax_c.grid(True, alpha=0.3)
    trials = sorted({k for name in order for k in table[name]})
    width = 0.8 / max(1, len(order))
    for v, name in enumerate(order):
        rigid = v == len(order) - 1 and len(order) > 1
        xs = np.array([k for k in trials if k in table[name]], dtype=float)
        ax_b.bar(xs + (v - 0.5 * (len(order) - 1)) * width,
                 [100 * table[name][int(k)]['com'] for k in xs], width,
                 color='0.3' if rigid else f'C{v + 3}', label=name)
    ax_b.axhline(0.0, color='k', lw=0.6)
    ax_b.set_xticks(trials)
    ax_b.set_xticklabels([f'trial {k}' for k in trials])
    ax_b.set_ylabel('COM progress at the end [cm]')
    ax_b.legend(loc='best', fontsize=8)
    ax_b.grid(True, axis='y', alpha=0.3)
    fig.tight_layout()
    return save_figure(fig, path)


run = run_then_report(specs, report)
