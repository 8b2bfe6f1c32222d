"""Fig. 10's statistics: per-controller summaries, paired comparisons and the claims' verdicts."""

from dataclasses import dataclass
import math
from typing import Any, Dict, List, Mapping, Sequence, Tuple

import numpy as np

from shape_compliance.experiments import statistics as st
from .metric import TrialMetric
from .protocol import entry_name


def statistics_config(cfg: Mapping[str, Any]) -> Dict[str, float]:
    """The experiment's statistics settings as numbers (the schema gives the defaults).

    :param cfg: the experiment config.
    :return: level, interval, resamples, seed.
    """
    given = cfg['statistics']
    return {'level': float(given['level']), 'interval': float(given['interval']),
            'resamples': int(given['resamples']), 'seed': int(given['seed'])}


def controller_summary(values: Sequence[TrialMetric], stats: Mapping[str, float]
                       ) -> Dict[str, Any]:
    """One controller's statistics over its trials.

    :param values: its trial metrics.
    :param stats: :func:`statistics_config`.
    :return: n, median, median_ci, geometric_mean, geometric_ci, mean, sd (of the finite
        trials), exited, exit_ci.
    """
    cpm = np.array([m.cycles_per_metre for m in values])
    out = st.summary(cpm, stats['interval'], stats['resamples'], stats['seed'])
    finite = cpm[np.isfinite(cpm)]
    out['mean'] = float(np.mean(finite)) if finite.size else math.inf
    out['sd'] = float(np.std(finite, ddof=1)) if finite.size > 1 else 0.0
    out['exited'] = int(sum(m.exited for m in values))
    out['exit_ci'] = st.wilson_interval(out['exited'], len(values), stats['interval'])
    return out


@dataclass(frozen=True)
class PairComparison:
    """Controller a against controller b on the layouts both ran (lower is better)."""

    a: str
    b: str
    layouts: int
    wins: int            # layouts where a has fewer cycles per metre
    ties: int
    losses: int
    ratio: float         # median over the layouts of a / b
    test: st.SignedRankResult   # of log(a) - log(b)


def compare(a: str, b: str, per: Mapping[str, Mapping[int, TrialMetric]]) -> PairComparison:
    """The paired comparison of two controllers over their shared layouts.

    :param a: variant label.
    :param b: variant label.
    :param per: :func:`seeded_metrics`.
    :return: the comparison.
    """
    seeds = sorted(set(per[a]) & set(per[b]))
    x = [per[a][s].cycles_per_metre for s in seeds]
    y = [per[b][s].cycles_per_metre for s in seeds]
    d = st.paired_differences(x, y, log=True)
    wins, ties, losses = st.win_share(x, y)
    ratio = float(np.exp(np.median(d))) if d.size else math.nan
    return PairComparison(a, b, len(seeds), wins, ties, losses, ratio,
                          st.wilcoxon_signed_rank(d))


@dataclass(frozen=True)
class ClaimVerdict:
    """A paper's claim, its links' comparisons and verdicts, and its own verdict."""

    name: str
    links: Tuple[PairComparison, ...]
    adjusted: Tuple[float, ...]      # Holm-adjusted two-sided p-values of the links
    link_verdicts: Tuple[str, ...]
    verdict: str


def twin_claims(entries: Sequence[Mapping[str, Any]]) -> List[Dict[str, Any]]:
    """One claim per controller with a rigid twin: "compliance helps" (compliant < twin).

    :param entries: the controllers (:func:`_controllers`).
    :return: claims in the form of the config's ``claims``.
    """
    labels = {entry_name(e): e['label'] for e in entries}
    return [{'name': f"compliance helps {labels.get(e['twin_of'], e['twin_of'])} "
                     '(compliant < rigid twin)',
             'links': [[e['twin_of'], entry_name(e)]]}
            for e in entries if e.get('twin_of')]


def claims(cfg: Mapping[str, Any], per: Mapping[str, Mapping[int, TrialMetric]],
           entries: Sequence[Mapping[str, str]]) -> List[ClaimVerdict]:
    """The verdicts of the paper's claims (``cfg['claims']``) on these trials.

    Claims whose controllers did not all run (``only``) are left out; the Holm correction
    runs over the links of the claims that remain.

    :param cfg: the experiment config (claims, statistics).
    :param per: :func:`seeded_metrics`.
    :param entries: the controllers (config -> label).
    :return: one verdict per claim.
    """
    label = {entry_name(e): e['label'] for e in entries}
    stats = statistics_config(cfg)
    wanted = []
    for claim in cfg['claims']:
        links = [(label.get(a), label.get(b)) for a, b in claim['links']]
        if all(a in per and b in per for a, b in links):
            wanted.append((claim['name'], [compare(a, b, per) for a, b in links]))
    pvalues = [c.test.p_two_sided for _, links in wanted for c in links]
    adjusted = iter(st.holm(pvalues)) if pvalues else iter(())
    out = []
    for name, links in wanted:
        adj = tuple(next(adjusted) for _ in links)
        verdicts = tuple(st.verdict(p, c.test.p_less < c.test.p_greater, stats['level'])
                         for p, c in zip(adj, links))
        out.append(ClaimVerdict(name, tuple(links), adj, verdicts, st.combine(verdicts)))
    return out
