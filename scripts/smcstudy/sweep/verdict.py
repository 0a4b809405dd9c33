"""The verdicts of a sweep's report, with the Monte-Carlo error of the bootstrap they come
from: each test's p-value from its resamples, the family-wise (Holm) correction over every
test of the report, and a verdict only where a threshold is cleared by MARGIN Monte-Carlo
standard errors ("undecided" where it is within them).

A bootstrap of B resamples estimates a share (a p-value, the share of resamples a comparison
is defined in) with the binomial standard error sqrt(s (1 - s) / B), and a percentile of the
resampled medians with the spread of the order statistics whose ranks lie one binomial
standard deviation either side of it."""

import math

import numpy as np

ALPHA = 0.05  # the family-wise error rate of each report's tests (Holm)
MARGIN = 2.0  # a threshold counts as cleared only by this many Monte-Carlo standard errors
DEFINED = 0.95  # a test needs to be defined in this share of its selection resamples


def share_se(share, count):
    """The binomial standard error of a share estimated from `count` resamples."""
    return math.sqrt(max(share * (1 - share), 0.0) / count) if count else math.nan


def one_sided_p(medians, side):
    """The bootstrap p-value of 'the ratio lies on `side` of 1' (-1: below, +1: above): the
    share of the defined resamples (nan left out: the defined share is tested on its own)
    not strictly on that side, as (k + 1) / (n + 1)."""
    m = np.asarray(medians, dtype=float)
    m = m[~np.isnan(m)]
    on = (m < 1) if side < 0 else (m > 1)
    return (int(np.sum(~on)) + 1) / (len(m) + 1)


def percentile_se(values, q):
    """The Monte-Carlo standard error of the q-th percentile of `values` (nan left out): half
    the distance between the order statistics at ranks q n -+ sqrt(n q (1 - q))."""
    v = np.sort(np.asarray(values, dtype=float)[~np.isnan(values)])
    n = len(v)
    if n < 2:
        return math.nan
    p = q / 100
    s = math.sqrt(n * p * (1 - p))
    lo = v[min(max(int(math.floor(p * n - s)), 0), n - 1)]
    hi = v[min(max(int(math.ceil(p * n + s)), 0), n - 1)]
    return float(hi - lo) / 2 if math.isfinite(hi - lo) else math.inf


def holm(tests):
    """Adds 'p_holm' and 'p_holm_se' to each dict of `tests` that has a 'p' (and 'p_se'): the
    step-down adjusted p-values over the family, each with its Monte-Carlo error scaled by
    the same factor as the p it comes from."""
    family = sorted((t for t in tests if not math.isnan(t.get("p", math.nan))), key=lambda t: t["p"])
    m, top, top_se = len(family), 0.0, 0.0
    for i, t in enumerate(family):
        factor = m - i
        adj = min(1.0, factor * t["p"])
        if adj >= top:
            top, top_se = adj, factor * t["p_se"]
        t["p_holm"], t["p_holm_se"] = top, top_se
    for t in tests:
        t.setdefault("p_holm", math.nan)
        t.setdefault("p_holm_se", math.nan)
    return tests


def decide(t, blocked=""):
    """'resolved', 'undecided' or 'not resolved' (with the reason) for a test with p_holm, its
    error, and its defined share with its error; blocked: a reason no ratio is tested."""
    if blocked:
        return "not resolved", blocked
    p, se = t["p_holm"], t["p_holm_se"]
    d, dse = t["defined"], t["defined_se"]
    if math.isnan(p) or p - MARGIN * se >= ALPHA:
        return "not resolved", f"an interval reaches 1 (Holm p = {p:.2g})"
    if d + MARGIN * dse < DEFINED:
        return "not resolved", f"defined in only {100 * d:.0f}% of the selection resamples"
    if p + MARGIN * se < ALPHA and d - MARGIN * dse >= DEFINED:
        return "resolved", ""
    why = (f"Holm p = {p:.2g} +- {se:.1g}" if p + MARGIN * se >= ALPHA
           else f"defined in {100 * d:.1f}% +- {100 * dse:.1f}%")
    return "undecided", f"within {MARGIN:g} Monte-Carlo errors of its threshold ({why})"
