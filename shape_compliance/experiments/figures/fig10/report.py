"""Fig. 10's report: the results rows, the tables and the figure."""

import math
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence

import numpy as np

from .metric import TrialMetric
from .protocol import controller_entries, entry_name, seeded_metrics
from .verdicts import (claims, ClaimVerdict, compare, controller_summary, PairComparison,
                       statistics_config, twin_claims)
from shape_compliance.experiments.plotting import pyplot, save_figure


def _interval(ci: Sequence[float]) -> str:
    return f'[{ci[0]:.2f}, {ci[1]:.2f}]'


def _link_text(c: PairComparison, adjusted: float, verdict: str) -> str:
    return (f'{c.a} < {c.b}: {verdict} (better on {c.wins} of {c.layouts} layouts, '
            f'{c.ties} ties; median ratio {c.ratio:.2f}; p = {c.test.p_two_sided:.3g}, '
            f'Holm {adjusted:.3g})')


def report(cfg: Mapping[str, Any], runs: list, out: Path, mode: str,
           offsets: Optional[Mapping[str, Sequence[float]]] = None,
           entries: Optional[List[Dict[str, str]]] = None) -> list:
    """Chart like Fig. 10 with intervals, per-trial and per-pair CSVs, and the results rows.

    Rows: one per controller (mean +- sd as before; median, geometric mean and exits with
    their intervals in the details), then one per paper's claim with its computed verdict.

    :param cfg: the experiment config.
    :param runs: [(spec, trace)] of the trials.
    :param out: results directory.
    :param mode: 'fast' or 'nodes'.
    :param offsets: controller config -> F_offset used.
    :param entries: controllers in display order.
    :return: results rows.
    """
    entries = entries or controller_entries(cfg)
    per = seeded_metrics(runs)
    stats = statistics_config(cfg)
    out = Path(out)
    lines = ['controller,seed,duration_s,exited,cycles,distance_m,head_arc_m,displacement_m,'
             'cycles_per_metre,sign_flips']
    for label, by_seed in per.items():
        for s, m in by_seed.items():
            lines.append(f'{label},{s},{m.duration:.2f},{int(m.exited)},{m.cycles:.3f},'
                         f'{m.distance:.4f},{m.head_arc:.4f},{m.displacement:.4f},'
                         f'{m.cycles_per_metre:.4f},{m.flips}')
    (out / f'fig10_trials_{mode}.csv').write_text('\n'.join(lines) + '\n')
    order = [e['label'] for e in entries if e['label'] in per]
    pairs = ['a,b,layouts,a_better,ties,b_better,median_ratio,T_plus,p_two_sided']
    for i, a in enumerate(order):
        for b in order[i + 1:]:
            c = compare(a, b, per)
            pairs.append(f'{a},{b},{c.layouts},{c.wins},{c.ties},{c.losses},{c.ratio:.4g},'
                         f'{c.test.statistic:g},{c.test.p_two_sided:.4g}')
    (out / f'fig10_pairs_{mode}.csv').write_text('\n'.join(pairs) + '\n')
    summaries = {label: controller_summary(list(per[label].values()), stats)
                 for label in order}
    # Two families, each Holm-corrected on its own: compliant against twin, the paper's.
    verdicts = claims({**cfg, 'claims': twin_claims(entries)}, per, entries) + \
        claims(cfg, per, entries)
    plot(per, order, out / f'fig10_{mode}.png', cfg, summaries, verdicts)
    rows = []
    level = f"{100 * stats['interval']:g} %"
    for e in entries:
        if e['label'] not in per:
            continue
        values = list(per[e['label']].values())
        sm = summaries[e['label']]
        cpm = [m.cycles_per_metre for m in values]
        offset = (offsets or {}).get(e.get('twin_of', entry_name(e)))
        # Median and geometric mean too: one stalled trial (D -> 0, cycles per metre -> inf)
        # dominates a mean, and trials span two decades.
        details = (f"median {sm['median']:.2f} {_interval(sm['median_ci'])}, geometric mean "
                   f"{sm['geometric_mean']:.2f} {_interval(sm['geometric_ci'])} ({level} "
                   f"bootstrap); exited hull {sm['exited']}/{len(values)} "
                   f"{_interval(sm['exit_ci'])} (Wilson); "
                   f'per trial {", ".join(f"{v:.2f}" for v in cpm)}; '
                   f'mean T {np.mean([m.duration for m in values]):.0f} s, '
                   f'D {np.mean([m.distance for m in values]):.2f} m, '
                   f'raw head arc {np.mean([m.head_arc for m in values]):.2f} m')
        if offset is not None:
            details += f'; F_offset [{", ".join(f"{v:.2f}" for v in offset)}]'
        rows.append({'experiment': 'fig10', 'mode': mode, 'variant': e['label'],
                     'trials': len(values), 'metric': 'cycles per metre (mean +- sd)',
                     'value': f"{sm['mean']:.2f} +- {sm['sd']:.2f}", 'check': '',
                     'details': details})
    for v in verdicts:
        rows.append({'experiment': 'fig10', 'mode': mode, 'variant': f'claim: {v.name}',
                     'trials': min(c.layouts for c in v.links),
                     'metric': (f"paired Wilcoxon signed-rank of log cycles per metre, Holm "
                                f"{stats['level']:g}"),
                     'value': v.verdict, 'check': '',
                     'details': '; '.join(_link_text(c, p, lv) for c, p, lv in
                                          zip(v.links, v.adjusted, v.link_verdicts))})
    return rows


def plot(per: Mapping[str, Mapping[int, TrialMetric]], order: Sequence[str], path: Path,
         cfg: Mapping[str, Any],
         summaries: Optional[Mapping[str, Mapping[str, Any]]] = None,
         verdicts: Sequence[ClaimVerdict] = ()) -> Path:
    """Fig. 10's chart: trials, mean, and the median and geometric mean with their intervals.

    :param per: variant -> {seed: trial metric}.
    :param order: variants left to right.
    :param path: PNG to write.
    :param cfg: the experiment config (caption, statistics).
    :param summaries: variant -> :func:`controller_summary` (computed when not given).
    :param verdicts: the claims' verdicts, listed under the chart.
    :return: `path`.
    """
    plt = pyplot()
    stats = statistics_config(cfg)
    # Six controllers fit at 9 inches; with their rigid twins the chart grows to keep labels apart.
    fig, ax = plt.subplots(figsize=(max(9.0, 1.25 * len(order)), 5.2 + 0.22 * len(verdicts)))
    for i, label in enumerate(order):
        values = list(per[label].values())
        sm = (summaries or {}).get(label) or controller_summary(values, stats)
        cpm = np.array([m.cycles_per_metre for m in values])
        finite = cpm[np.isfinite(cpm)]
        for v in finite:
            ax.hlines(v, i - 0.3, i + 0.3, colors='k', lw=1, alpha=0.6, zorder=3)
        if finite.size:
            ax.hlines(sm['mean'], i - 0.38, i + 0.38, colors='r', lw=2.5)
        # The intervals' ends may be inf (stalled trials): draw them to the axis's top.
        for offset, key, ci, colour in ((-0.12, 'median', 'median_ci', 'C0'),
                                        (0.12, 'geometric_mean', 'geometric_ci', 'C2')):
            centre = sm[key]
            if not math.isfinite(centre):
                continue
            low, high = sm[ci]
            high = high if math.isfinite(high) else 10 * max(finite.max(), centre)
            ax.errorbar(i + offset, centre, yerr=[[centre - low], [high - centre]], fmt='o',
                        color=colour, capsize=5, lw=1.8, ms=5)
        ax.annotate(f"exit {sm['exited']}/{len(values)}", (i, 1.0), ha='center',
                    xycoords=('data', 'axes fraction'), fontsize=7, xytext=(0, -10),
                    textcoords='offset points')
        if finite.size < cpm.size:
            ax.annotate(f'{cpm.size - finite.size} x no progress', (i, 0), ha='center',
                        xycoords=('data', 'axes fraction'), fontsize=7, xytext=(0, 4),
                        textcoords='offset points')
    ax.set_xticks(range(len(order)))
    ax.set_xticklabels([label.replace(' (', '\n(').replace(' ', '\n', 1) for label in order],
                       fontsize=9)
    ax.set_ylabel('cycles per metre (lower is better)')
    # Trials span two decades (a stalled trial has D -> 0): a log axis shows them all.
    ax.set_yscale('log')
    ax.grid(True, axis='y', alpha=0.3)
    n = max((len(per[label]) for label in order), default=0)
    text = (f'Randomised peg array (paper Fig. 10), {n} layouts: black = trials, red = mean,\n'
            f"blue = median, green = geometric mean, with {100 * stats['interval']:g} % "
            'bootstrap intervals')
    pc = cfg['pegs']
    text += (f"\n{pc['density']} pegs/m², r = {pc['radius']} m, friction "
             f"{cfg['friction']}, eta = 1.5, A0 = 1, omega = 1")
    ax.set_title(text, fontsize=9)
    if verdicts:
        caption = '\n'.join(f'{v.name}: {v.verdict.upper()} (links: '
                            + ', '.join(lv for lv in v.link_verdicts) + ')'
                            for v in verdicts)
        fig.text(0.01, 0.01, f"Paired Wilcoxon, Holm {stats['level']:g}:\n{caption}",
                 fontsize=6.5, va='bottom', ha='left')
        fig.tight_layout(rect=(0, 0.03 + 0.035 * len(verdicts), 1, 1))
    else:
        fig.tight_layout()
    return save_figure(fig, path)
