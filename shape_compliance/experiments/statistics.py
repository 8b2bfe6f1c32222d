"""Paired statistics of multi-trial experiments: intervals, paired tests, verdicts.

Every controller of a multi-trial experiment meets the same seeded layouts, so controllers are
compared layout by layout. The metrics of interest diverge when a trial stalls (cycles per
metre -> inf), so everything here is rank- or order-based or works on logarithms, and takes
``inf`` as a valid, worst value:

* per controller: the median and the geometric mean, each with a seeded percentile bootstrap
  interval (:func:`bootstrap_interval`);
* per pair of controllers: the share of layouts where one beats the other and the Wilcoxon
  signed-rank test of the paired log ratios (:func:`wilcoxon_signed_rank`; exact null
  distribution, midranks for ties, up to :data:`EXACT_MAX` pairs, normal approximation beyond),
  or a paired sign-flip permutation test of the mean difference (:func:`sign_flip_test`);
* per controller: the share of trials with an event (leaving the peg hull) with a Wilson
  score interval (:func:`wilson_interval`);
* per family of claims: Holm's step-down correction (:func:`holm`) and a three-way verdict
  (:func:`verdict`).

numpy only (and the standard library's normal distribution): no result depends on the machine.
"""

from dataclasses import dataclass
import math
from statistics import NormalDist
from typing import List, Sequence, Tuple

import numpy as np

#: Up to this many non-zero paired differences the Wilcoxon p-value is exact.
EXACT_MAX = 60
#: Enumerate every sign flip up to this many pairs; sample them beyond.
FLIP_EXACT_MAX = 18

SUPPORTED = 'supported'
NOT_SUPPORTED = 'not supported'
UNDECIDED = 'undecided'


def _values(values: Sequence[float]) -> np.ndarray:
    arr = np.asarray(values, dtype=float).ravel()
    if np.isnan(arr).any():
        raise ValueError('values must not be NaN (inf is a valid, worst value)')
    return arr


def median(values: Sequence[float]) -> float:
    """The median (inf allowed).

    :param values: one value per trial.
    :return: the median; nan when there are none.
    """
    arr = _values(values)
    return float(np.median(arr)) if arr.size else math.nan


def geometric_mean(values: Sequence[float]) -> float:
    """exp(mean(log v)) of positive values (inf when any value is inf).

    :param values: one positive value per trial.
    :return: the geometric mean; nan when there are none.
    """
    arr = _values(values)
    if not arr.size:
        return math.nan
    if (arr <= 0).any():
        raise ValueError('the geometric mean needs positive values')
    return float(np.exp(np.mean(np.log(arr))))


def _geometric_rows(samples: np.ndarray) -> np.ndarray:
    return np.exp(np.mean(np.log(samples), axis=1))


def _median_rows(samples: np.ndarray) -> np.ndarray:
    return np.median(samples, axis=1)


ROW_STATISTICS = {'median': _median_rows, 'geometric_mean': _geometric_rows}


def bootstrap_interval(values: Sequence[float], statistic: str = 'median',
                       level: float = 0.95, resamples: int = 10000,
                       seed: int = 0) -> Tuple[float, float]:
    """Percentile bootstrap interval of a statistic, from a seeded generator.

    The interval's ends are order statistics of the resampled statistics (no interpolation),
    so a resample whose statistic is inf gives an inf end instead of a nan.

    :param values: one value per trial (inf allowed).
    :param statistic: 'median' or 'geometric_mean'.
    :param level: coverage, in (0, 1).
    :param resamples: bootstrap resamples.
    :param seed: generator seed: the same values and seed give the same interval.
    :return: (low, high); (nan, nan) when there are no values.
    """
    if statistic not in ROW_STATISTICS:
        raise ValueError(f'unknown statistic {statistic!r}; known: {sorted(ROW_STATISTICS)}')
    if not 0.0 < level < 1.0:
        raise ValueError('level must be in (0, 1)')
    arr = _values(values)
    if not arr.size:
        return math.nan, math.nan
    rng = np.random.default_rng(seed)
    samples = arr[rng.integers(0, arr.size, size=(int(resamples), arr.size))]
    with np.errstate(invalid='ignore', divide='ignore'):
        stats = np.sort(ROW_STATISTICS[statistic](samples))
    tail = 0.5 * (1.0 - level)
    low = stats[int(math.floor(tail * resamples))]
    high = stats[max(int(math.ceil((1.0 - tail) * resamples)) - 1, 0)]
    return float(low), float(high)


def wilson_interval(successes: int, trials: int, level: float = 0.95) -> Tuple[float, float]:
    """Wilson score interval of a binomial share.

    :param successes: trials with the event.
    :param trials: trials.
    :param level: coverage, in (0, 1).
    :return: (low, high) of the share; (0, 1) for no trials.
    """
    if trials <= 0:
        return 0.0, 1.0
    if not 0 <= successes <= trials:
        raise ValueError('successes must be within [0, trials]')
    z = NormalDist().inv_cdf(0.5 + 0.5 * level)
    p = successes / trials
    centre = (p + z * z / (2 * trials)) / (1 + z * z / trials)
    half = z / (1 + z * z / trials) * math.sqrt(p * (1 - p) / trials
                                                + z * z / (4 * trials * trials))
    return max(0.0, centre - half), min(1.0, centre + half)


def midranks(values: Sequence[float]) -> np.ndarray:
    """Ranks 1..n, ties given the mean of the ranks they share (inf ranks last).

    :param values: the values.
    :return: float ranks in the input's order.
    """
    arr = _values(values)
    order = np.argsort(arr, kind='mergesort')
    ranks = np.empty(arr.size)
    ranks[order] = np.arange(1, arr.size + 1)
    sorted_values = arr[order]
    # Group equal values: each group gets the mean of its positions.
    starts = np.flatnonzero(np.r_[True, sorted_values[1:] != sorted_values[:-1]])
    ends = np.r_[starts[1:], arr.size]
    for start, end in zip(starts, ends):
        if end - start > 1:
            ranks[order[start:end]] = 0.5 * (start + 1 + end)
    return ranks


def paired_differences(x: Sequence[float], y: Sequence[float], log: bool = False
                       ) -> np.ndarray:
    """x - y per pair (or log x - log y); two infs are a tie (0), not nan.

    :param x: one value per layout.
    :param y: the other controller's value on the same layouts.
    :param log: difference of logarithms (for positive, ratio-scale metrics).
    :return: the differences.
    """
    a, b = _values(x), _values(y)
    if a.shape != b.shape:
        raise ValueError('paired samples must have the same length')
    if log:
        if (a <= 0).any() or (b <= 0).any():
            raise ValueError('log differences need positive values')
        a, b = np.log(a), np.log(b)
    with np.errstate(invalid='ignore'):
        d = a - b
    d[np.isnan(d)] = 0.0   # inf - inf: both stalled, a tie
    return d


@dataclass(frozen=True)
class SignedRankResult:
    """Wilcoxon signed-rank test of paired differences d = x - y."""

    statistic: float     # T+, the sum of the ranks of |d| over the positive d
    n: int               # non-zero differences (zeros are dropped)
    p_less: float        # one-sided p-value for d < 0 (x below y)
    p_greater: float     # one-sided p-value for d > 0
    method: str          # 'exact' or 'normal'

    @property
    def p_two_sided(self) -> float:
        """Two-sided p-value: twice the smaller one-sided one (at most 1)."""
        return min(1.0, 2.0 * min(self.p_less, self.p_greater))


def wilcoxon_signed_rank(differences: Sequence[float], method: str = 'auto'
                         ) -> SignedRankResult:
    """Wilcoxon signed-rank test of paired differences (zeros dropped, ties midranked).

    'exact' enumerates the null distribution of T+ over the 2^n equally likely sign
    assignments of the observed (mid)ranks, by dynamic programming on doubled ranks (which
    are integers); it is the exact conditional test even with ties. 'normal' uses the normal
    approximation with the tie correction of the variance and no continuity correction
    (scipy's defaults). 'auto' is exact up to :data:`EXACT_MAX` non-zero differences.

    :param differences: x - y per pair (inf allowed: it ranks largest).
    :param method: 'auto', 'exact' or 'normal'.
    :return: the statistic and the one-sided p-values.
    """
    d = _values(differences)
    d = d[d != 0.0]
    n = int(d.size)
    if n == 0:
        return SignedRankResult(0.0, 0, 1.0, 1.0, 'exact')
    ranks = midranks(np.abs(d))
    t_plus = float(ranks[d > 0].sum())
    if method == 'auto':
        method = 'exact' if n <= EXACT_MAX else 'normal'
    if method == 'exact':
        doubled = np.rint(2.0 * ranks).astype(np.int64)
        counts = np.zeros(int(doubled.sum()) + 1)
        counts[0] = 1.0
        for r in doubled:
            # Each rank is in T+ or not, with probability 1/2 each (scaled at the end).
            shifted = np.zeros_like(counts)
            shifted[r:] = counts[:-r]
            counts = counts + shifted
        probs = counts / counts.sum()
        t2 = int(round(2.0 * t_plus))
        p_less = float(probs[:t2 + 1].sum())
        p_greater = float(probs[t2:].sum())
    elif method == 'normal':
        mean = n * (n + 1) / 4.0
        _, tie_counts = np.unique(ranks, return_counts=True)
        var = n * (n + 1) * (2 * n + 1) / 24.0 - float(np.sum(tie_counts ** 3 - tie_counts)
                                                       ) / 48.0
        z = (t_plus - mean) / math.sqrt(var) if var > 0 else 0.0
        normal = NormalDist()
        p_less, p_greater = normal.cdf(z), 1.0 - normal.cdf(z)
    else:
        raise ValueError("method must be 'auto', 'exact' or 'normal'")
    return SignedRankResult(t_plus, n, min(1.0, p_less), min(1.0, p_greater), method)


def sign_flip_test(differences: Sequence[float], resamples: int = 20000, seed: int = 0
                   ) -> Tuple[float, float]:
    """Paired permutation (sign-flip) test of the mean difference.

    Under the null each difference is as likely to have either sign. Every flip is
    enumerated up to :data:`FLIP_EXACT_MAX` pairs (exact); beyond, ``resamples`` seeded
    random flips, the observed one counted among them (so p > 0).

    :param differences: x - y per pair (finite: a mean of an inf is no statistic).
    :param resamples: random flips when not enumerated.
    :param seed: generator seed.
    :return: (p_less, p_greater), one-sided p-values for a negative and a positive mean.
    """
    d = _values(differences)
    if not np.isfinite(d).all():
        raise ValueError('the sign-flip test needs finite differences (use log ratios of '
                         'finite values, or the signed-rank test)')
    n = d.size
    if n == 0:
        return 1.0, 1.0
    observed = d.sum()
    if n <= FLIP_EXACT_MAX:
        bits = (np.arange(2 ** n)[:, None] >> np.arange(n)[None, :]) & 1
        sums = (1 - 2 * bits) @ d
        extra = 0
    else:
        rng = np.random.default_rng(seed)
        signs = rng.choice(np.array([-1.0, 1.0]), size=(int(resamples), n))
        sums = signs @ d
        extra = 1
    # A relative tolerance: sums of the same values in another order differ in the last bits.
    tol = 1e-12 * max(1.0, float(np.abs(d).sum()))
    p_less = (np.count_nonzero(sums <= observed + tol) + extra) / (sums.size + extra)
    p_greater = (np.count_nonzero(sums >= observed - tol) + extra) / (sums.size + extra)
    return float(p_less), float(p_greater)


def holm(pvalues: Sequence[float]) -> List[float]:
    """Holm's step-down adjusted p-values (family-wise error rate).

    :param pvalues: the family's raw p-values.
    :return: adjusted p-values in the input's order; reject where adjusted < level.
    """
    p = np.asarray(pvalues, dtype=float)
    m = p.size
    order = np.argsort(p, kind='mergesort')
    scaled = np.minimum(1.0, (m - np.arange(m)) * p[order])
    adjusted = np.empty(m)
    adjusted[order] = np.maximum.accumulate(scaled)
    return [float(v) for v in adjusted]


def win_share(x: Sequence[float], y: Sequence[float],
              lower_is_better: bool = True) -> Tuple[int, int, int]:
    """On how many layouts x beats y, ties, and loses.

    :param x: one value per layout.
    :param y: the other controller's values on the same layouts.
    :param lower_is_better: the metric's sense.
    :return: (wins, ties, losses) of x.
    """
    d = paired_differences(x, y)
    if not lower_is_better:
        d = -d
    return int(np.sum(d < 0)), int(np.sum(d == 0)), int(np.sum(d > 0))


def verdict(p_adjusted: float, favours_claim: bool, level: float = 0.05) -> str:
    """Three-way verdict of a directional claim from its (corrected) two-sided p-value.

    :param p_adjusted: the two-sided p-value of the paired test, after the family's
        correction (:func:`holm`).
    :param favours_claim: whether the data lean the claim's way (its one-sided p-value is the
        smaller of the two).
    :param level: the significance level.
    :return: :data:`UNDECIDED` when the test does not reject at `level`; otherwise
        :data:`SUPPORTED` when the data lean the claim's way, :data:`NOT_SUPPORTED` (the data
        show the opposite) when they do not.
    """
    if not p_adjusted < level:
        return UNDECIDED
    return SUPPORTED if favours_claim else NOT_SUPPORTED


def combine(verdicts: Sequence[str]) -> str:
    """Verdict of a claim made of several links (a chain such as a < b < c).

    :param verdicts: the links' verdicts.
    :return: supported when every link is, not supported when any link is, else undecided.
    """
    if verdicts and all(v == SUPPORTED for v in verdicts):
        return SUPPORTED
    if any(v == NOT_SUPPORTED for v in verdicts):
        return NOT_SUPPORTED
    return UNDECIDED


def summary(values: Sequence[float], level: float = 0.95, resamples: int = 10000,
            seed: int = 0) -> dict:
    """Median and geometric mean of one controller's trials with bootstrap intervals.

    :param values: one positive value per trial (inf allowed).
    :param level: interval coverage.
    :param resamples: bootstrap resamples.
    :param seed: bootstrap seed (both statistics use it).
    :return: n, median, median_ci, geometric_mean, geometric_ci.
    """
    return {'n': len(values), 'median': median(values),
            'median_ci': bootstrap_interval(values, 'median', level, resamples, seed),
            'geometric_mean': geometric_mean(values),
            'geometric_ci': bootstrap_interval(values, 'geometric_mean', level, resamples,
                                               seed)}
