"""Paired statistics of the multi-trial experiments, against hand-computed and published values.

Reference p-values marked "scipy 1.18.1" were computed once with ``scipy.stats.wilcoxon``
(the untied cases), ``scipy.stats.permutation_test`` and
``scipy.stats.binomtest(...).proportion_ci('wilson')`` on the same data (scipy is not a
dependency of this package).
"""

import math

import numpy as np
import pytest

from shape_compliance.experiments import statistics as st

# Hollander & Wolfe's depression-scale example (scipy.stats.wilcoxon's documentation).
X = [1.83, 0.50, 1.62, 2.48, 1.68, 1.88, 1.55, 3.06, 1.30]
Y = [0.878, 0.647, 0.598, 2.05, 1.06, 1.29, 1.06, 3.14, 1.29]


def test_signed_rank_exact_matches_the_published_example():
    r = st.wilcoxon_signed_rank(st.paired_differences(X, Y))
    assert r.method == 'exact' and r.n == 9
    # Ranks of |d|: the two negative differences have ranks 2 and 3, so T+ = 45 - 5 = 40.
    assert r.statistic == 40.0
    # P(T+ >= 40) over 2^9 sign patterns: T- <= 5 happens for 10 of the 512 (hand count).
    assert r.p_greater == pytest.approx(10 / 512)
    assert r.p_less == pytest.approx(0.986328125)      # scipy 1.18.1
    assert r.p_two_sided == pytest.approx(0.0390625)    # scipy 1.18.1


def test_signed_rank_all_one_sign_is_one_in_two_to_the_n():
    r = st.wilcoxon_signed_rank([-0.3, -1.2, -0.01, -5.0, -2.0])
    assert r.statistic == 0.0
    assert r.p_less == pytest.approx(1 / 32)
    assert r.p_greater == pytest.approx(1.0)
    assert r.p_two_sided == pytest.approx(1 / 16)


def test_signed_rank_with_ties_zeros_and_infinite_differences():
    d = [1, -2, 3, 3, -3, 4, 5, 5, 6, -1.0, 2, 7]
    r = st.wilcoxon_signed_rank(d)
    assert r.statistic == 67.0                                   # scipy 1.18.1
    # The exact conditional test, by brute force over all 2^12 sign patterns of the midranks
    # (scipy's 'exact' ignores the ties and gives 55/4096 here).
    ranks = st.midranks(np.abs(d))
    patterns = (np.arange(2 ** 12)[:, None] >> np.arange(12)[None, :]) & 1
    sums = patterns @ ranks
    assert r.p_greater == pytest.approx(np.mean(sums >= 67.0)) == 57 / 4096
    assert r.p_less == pytest.approx(np.mean(sums <= 67.0))
    normal = st.wilcoxon_signed_rank(d, method='normal')
    assert normal.p_greater == pytest.approx(0.013817179399124543)   # scipy 1.18.1 (approx)
    # Zeros are dropped; an infinite difference (a stalled trial) ranks largest, like 1e9.
    with_zero = st.wilcoxon_signed_rank(d + [0.0, 0.0])
    assert with_zero.n == 12 and with_zero.p_greater == r.p_greater
    a = st.wilcoxon_signed_rank(d[:-1] + [math.inf])
    b = st.wilcoxon_signed_rank(d[:-1] + [1e9])
    assert (a.statistic, a.p_less, a.p_greater) == (b.statistic, b.p_less, b.p_greater)


def test_signed_rank_normal_approximation_for_many_pairs():
    rng = np.random.default_rng(5)
    d = rng.normal(0.3, 1, 80).round(3)
    r = st.wilcoxon_signed_rank(d)
    assert r.method == 'normal'
    assert r.p_greater == pytest.approx(0.1278276643837024, rel=1e-9)   # scipy 1.18.1
    # The exact distribution agrees with the approximation to about a percent here.
    exact = st.wilcoxon_signed_rank(d, method='exact')
    assert exact.p_greater == pytest.approx(r.p_greater, abs=0.005)


def test_paired_log_differences_treat_two_stalls_as_a_tie():
    d = st.paired_differences([2.0, math.inf, math.inf, 4.0], [1.0, math.inf, 3.0, 4.0],
                              log=True)
    assert d[0] == pytest.approx(math.log(2.0))
    assert d[1] == 0.0 and d[2] == math.inf and d[3] == 0.0
    assert st.win_share([2.0, math.inf, math.inf, 4.0], [1.0, math.inf, 3.0, 4.0]) == (0, 2, 2)
    assert st.win_share([1, 2, 3], [2, 2, 1], lower_is_better=False) == (1, 1, 1)
    with pytest.raises(ValueError):
        st.paired_differences([1.0], [1.0, 2.0])


def test_sign_flip_test_exact_and_sampled():
    d = np.subtract(X, Y)
    p_less, p_greater = st.sign_flip_test(d)
    assert p_greater == pytest.approx(0.013671875)    # scipy 1.18.1, all 512 flips
    # Both tails hold the observed flip (no other flip gives the same sum here).
    assert p_less + p_greater == pytest.approx(1.0 + 1 / 512)
    rng = np.random.default_rng(1)
    many = rng.normal(0.0, 1.0, 40)
    sampled = st.sign_flip_test(many, resamples=20000, seed=3)
    assert sampled == st.sign_flip_test(many, resamples=20000, seed=3)
    assert sum(sampled) == pytest.approx(1.0, abs=0.01)
    with pytest.raises(ValueError):
        st.sign_flip_test([1.0, math.inf])


def test_wilson_interval():
    low, high = st.wilson_interval(7, 20)
    assert low == pytest.approx(0.1811918241010821)    # scipy 1.18.1
    assert high == pytest.approx(0.5671457233147637)
    # Hand-computed: 0 of 10 at 95 % is [0, z^2 / (n + z^2)].
    z = 1.959963984540054
    assert st.wilson_interval(0, 10) == pytest.approx((0.0, z * z / (10 + z * z)))
    assert st.wilson_interval(0, 0) == (0.0, 1.0)


def test_holm_adjusts_step_down():
    # Sorted 0.01, 0.02, 0.04, 0.30 times 4, 3, 2, 1 -> 0.04, 0.06, 0.08, 0.30 (monotone).
    assert st.holm([0.04, 0.01, 0.30, 0.02]) == pytest.approx([0.08, 0.04, 0.30, 0.06])
    assert st.holm([0.5, 0.5]) == pytest.approx([1.0, 1.0])


def test_bootstrap_intervals_are_seeded_cover_the_statistic_and_survive_inf():
    rng = np.random.default_rng(2)
    values = np.exp(rng.normal(1.0, 1.0, 30))
    a = st.bootstrap_interval(values, 'median', seed=4)
    assert a == st.bootstrap_interval(values, 'median', seed=4)
    assert a[0] < st.median(values) < a[1]
    g = st.bootstrap_interval(values, 'geometric_mean', seed=4)
    assert g != st.bootstrap_interval(values, 'geometric_mean', seed=5)
    assert g[0] < st.geometric_mean(values) < g[1]
    # Log-normal with sigma 1: the geometric mean's 95 % interval is about exp(1 +- 1.96 /
    # sqrt(30)), i.e. a ratio of exp(0.72) = 2 from end to end.
    assert g[1] / g[0] == pytest.approx(math.exp(2 * 1.96 / math.sqrt(30)), rel=0.35)
    stalled = np.r_[values[:27], [math.inf] * 3]
    low, high = st.bootstrap_interval(stalled, 'geometric_mean')
    assert math.isfinite(low) and high == math.inf
    assert st.geometric_mean(stalled) == math.inf
    assert math.isfinite(st.median(stalled))
    with pytest.raises(ValueError):
        st.bootstrap_interval([1.0, math.nan])


def test_verdicts_of_single_and_chained_claims():
    assert st.verdict(0.01, True) == st.SUPPORTED
    assert st.verdict(0.01, False) == st.NOT_SUPPORTED
    assert st.verdict(0.2, True) == st.verdict(0.05, False) == st.UNDECIDED
    assert st.verdict(0.04, True, level=0.01) == st.UNDECIDED
    assert st.combine([st.SUPPORTED, st.SUPPORTED]) == st.SUPPORTED
    assert st.combine([st.SUPPORTED, st.UNDECIDED]) == st.UNDECIDED
    assert st.combine([st.UNDECIDED, st.NOT_SUPPORTED]) == st.NOT_SUPPORTED
