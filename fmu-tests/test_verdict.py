"""The verdicts' statistics (sweep/verdict.py): the Holm correction against its definition
(step-down rejection), the Monte-Carlo error of a bootstrap percentile against the spread
of that percentile over independent repeats, and 'undecided' within the margin."""

import itertools
import math

import numpy as np

from smcstudy.sweep import verdict as sv


def holm_rejects(ps, alpha):
    """Holm's procedure as written: sort, reject while p_(i) <= alpha / (m - i), stop at the first that is not."""
    order = sorted(range(len(ps)), key=lambda i: ps[i])
    out = set()
    for rank, i in enumerate(order):
        if ps[i] > alpha / (len(ps) - rank):
            break
        out.add(i)
    return out


def test_holm_adjusted_p_rejects_exactly_what_the_step_down_procedure_rejects():
    rng = np.random.Generator(np.random.PCG64(40))
    for _ in range(300):
        m = int(rng.integers(1, 9))
        ps = [float(x) for x in rng.choice([1e-4, 0.004, 0.006, 0.01, 0.0125, 0.02, 0.03, 0.2, 0.6], m)]
        tests = sv.holm([{"p": p, "p_se": 0.0} for p in ps])
        for alpha in (0.01, 0.05):
            assert {i for i, t in enumerate(tests) if t["p_holm"] <= alpha} == holm_rejects(ps, alpha), (ps, alpha)
        assert all(t["p_holm"] >= t["p"] for t in tests)
    assert math.isnan(sv.holm([{"p": math.nan}])[0]["p_holm"])


def test_the_percentile_error_matches_its_spread_over_repeated_bootstraps():
    """The order-statistic error of the 2.5th and 97.5th percentiles of B = 2000 medians
    against the standard deviation of those percentiles over 200 independent sets of 2000."""
    rng = np.random.Generator(np.random.PCG64(41))
    draws = lambda: np.median(rng.lognormal(0.0, 0.5, (2000, 31)), axis=1)
    for q in (2.5, 97.5):
        repeat = np.std([np.percentile(draws(), q) for _ in range(200)])
        se = np.mean([sv.percentile_se(draws(), q) for _ in range(20)])
        assert 0.7 < se / repeat < 1.4, (q, se, repeat)


def test_a_p_value_within_the_margin_is_undecided_and_one_beyond_it_is_decided():
    base = {"defined": 1.0, "defined_se": 0.0}
    assert sv.decide({**base, "p_holm": 0.01, "p_holm_se": 0.005})[0] == "resolved"
    assert sv.decide({**base, "p_holm": 0.045, "p_holm_se": 0.005})[0] == "undecided"
    assert sv.decide({**base, "p_holm": 0.2, "p_holm_se": 0.01})[0] == "not resolved"
    near = {"p_holm": 0.001, "p_holm_se": 0.0005, "defined": 0.955, "defined_se": 0.0046}
    assert sv.decide(near)[0] == "undecided"
    assert sv.decide({**near, "defined": 0.9})[0] == "not resolved"
    assert sv.decide(base | {"p_holm": 0.0, "p_holm_se": 0.0}, "SMC at the floor")[0] == "not resolved"


def test_the_one_sided_p_counts_the_resamples_off_its_side():
    m = np.array([0.5] * 97 + [1.0, 2.0, math.nan])
    assert sv.one_sided_p(m, -1) == (2 + 1) / (99 + 1)
    assert sv.one_sided_p(m, 1) == (98 + 1) / (99 + 1)
    for a, b in itertools.product((0.1, 0.5), (10, 2000)):
        assert math.isclose(sv.share_se(a, b), math.sqrt(a * (1 - a) / b))
