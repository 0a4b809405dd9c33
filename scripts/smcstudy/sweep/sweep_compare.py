"""Laws compared at equal error, on plants the choice was not made on.

Selection: on the selection plants (the sweep's fronts) each pair of laws gets common error
levels inside both fronts' spans; at a level each law's point is interpolated along its
front (geometrically, between the two front points that bracket the level, per plant with
the same weight), so the compared median errors are equal up to the interpolation; a pair
whose medians still differ by more than MATCH is not listed.

Evaluation: the ratios, intervals and wins come from the held-out plants (another seed,
HELDOUT_PLANTS plants x HELDOUT_SEEDS disturbance seeds), on which the bracketing points are
run again. Two intervals: a cluster bootstrap of the held-out plants with the choice fixed,
and one that includes the selection (each resample also redraws the selection plants and
re-derives the fronts and the interpolated points before the held-out resample). A
comparison is resolved only where both intervals exclude 1 on the same side."""

import math

import numpy as np

from smcstudy.sweep.sweep_front import CHAT, ERR, front, gains_of, scored

MATCH = 1.1  # compared median errors within 10% of each other
LEVELS_PER_PAIR = 3
END_SLACK = 1.05  # a level within 5% beyond a front's end uses the end point
BOOTSTRAP, SELECTION_BOOTSTRAP, SEED = 2000, 2000, 28
DEFINED = 0.95  # the selection interval needs the comparison defined in 95% of resamples
# The switching gain of each law, against the disturbance bound (sliding-mode design).
SWITCHING = {"SMC": "K", "SaturationSMC": "K", "PDParallelSMC": "Ka", "FuzzySMC": "Ka"}


class Table:
    """One law's runs on one plant set as arrays (point x run): error, chattering, scored,
    the largest disturbance, and the plant (cluster) of each run."""

    def __init__(self, rows):
        by = {}
        for r in rows:
            by.setdefault(int(r["point"]), {})[int(r["mc"])] = r
        self.points = sorted(by)
        mcs = sorted(by[self.points[0]]) if self.points else []
        self.index = {p: i for i, p in enumerate(self.points)}
        get = lambda k, f=float: np.array([[f(by[p][m][k]) for m in mcs] for p in self.points]).reshape(
            len(self.points), len(mcs))
        self.ok = np.array([[scored(by[p][m]) for m in mcs] for p in self.points], dtype=bool).reshape(
            len(self.points), len(mcs))
        self.err = np.where(self.ok, get(ERR), np.nan)
        self.chat = np.where(self.ok, get(CHAT), np.nan)
        self.dist = get("max_tau_dist")
        self.cluster = np.array([int(by[self.points[0]][m].get("plant", m)) for m in mcs]) if mcs else np.array([])
        self.gains = {p: gains_of(by[p][mcs[0]]) for p in self.points}
        self.default = {p: by[p][mcs[0]]["default"] for p in self.points}

    def summary(self, law, idx=None, design=False):
        """Per point (all scored on the plants idx): median error and chattering; a
        front of them. design: only points whose switching gain meets the largest
        disturbance on every plant."""
        idx = np.arange(self.ok.shape[1]) if idx is None else idx
        ok = self.ok[:, idx].all(axis=1)
        if design:
            ok &= meets(self, law)
        pts = [{"point": p, ERR: float(np.median(self.err[i, idx])), CHAT: float(np.median(self.chat[i, idx])),
                "scored": 1.0} for i, p in enumerate(self.points) if ok[i]]
        return front(pts)


def meets(table, law):
    """Per point: does its switching gain reach max |tau_dist| on every plant it ran on?"""
    g = SWITCHING[law]
    return np.array([table.gains[p].get(g, 0.0) >= float(np.max(table.dist[i]))
                     for i, p in enumerate(table.points)], dtype=bool)


def span(fr):
    return fr[0][ERR] / END_SLACK, fr[-1][ERR] * END_SLACK


def levels(fa, fb):
    """Common error levels of two fronts: LEVELS_PER_PAIR log-spaced over the overlap of
    their spans (one at its centre if the overlap is narrow), none if they do not meet."""
    lo = max(span(fa)[0], span(fb)[0])
    hi = min(span(fa)[1], span(fb)[1])
    if lo > hi:
        return []
    if hi / lo < MATCH:
        return [math.sqrt(lo * hi)]
    return [lo * (hi / lo) ** (k / (LEVELS_PER_PAIR - 1)) for k in range(LEVELS_PER_PAIR)]


def bracket(fr, level):
    """(lower point, upper point, weight of the upper) of the front at `level`, or None."""
    if not fr:
        return None
    if level <= fr[0][ERR]:
        return (fr[0]["point"], fr[0]["point"], 0.0) if level * END_SLACK >= fr[0][ERR] else None
    if level >= fr[-1][ERR]:
        return (fr[-1]["point"], fr[-1]["point"], 0.0) if level <= fr[-1][ERR] * END_SLACK else None
    for a, b in zip(fr, fr[1:]):
        if a[ERR] <= level <= b[ERR]:
            w = math.log(level / a[ERR]) / math.log(b[ERR] / a[ERR]) if b[ERR] > a[ERR] else 0.0
            return a["point"], b["point"], w
    return None


def virtual(table, br, key):
    """Per run of `table`: the bracketed point's `key` (err or chat) interpolated
    geometrically with the bracket's weight."""
    lo, hi, w = br
    x = getattr(table, key)
    a, b = x[table.index[lo]], x[table.index[hi]]
    return a if w == 0.0 else np.exp((1 - w) * np.log(a) + w * np.log(b))


def plan(sel, laws, design=False):
    """The comparisons on the selection plants: [{a, b, level, bracket_a, bracket_b, error_a,
    error_b}] for each pair of laws and common level whose errors match."""
    fronts = {law: sel[law].summary(law, design=design) for law in laws}
    out, dropped = [], 0
    for i, a in enumerate(laws):
        for b in laws[i + 1:]:
            if not (fronts[a] and fronts[b]):
                continue
            for e in levels(fronts[a], fronts[b]):
                ba, bb = bracket(fronts[a], e), bracket(fronts[b], e)
                if ba is None or bb is None:
                    continue
                ea = float(np.nanmedian(virtual(sel[a], ba, "err")))
                eb = float(np.nanmedian(virtual(sel[b], bb, "err")))
                if max(ea, eb) / min(ea, eb) > MATCH:
                    dropped += 1
                    continue
                out.append({"law_a": a, "law_b": b, "level": e, "bracket_a": ba, "bracket_b": bb,
                            "sel_error_a": ea, "sel_error_b": eb})
    return out, fronts, dropped


def selection_resamples(sel, laws, comps, design=False):
    """For each selection resample: per comparison the two brackets re-derived at its level
    (None where a front no longer reaches it)."""
    n = next(iter(sel.values())).ok.shape[1]
    rng = np.random.Generator(np.random.PCG64(SEED))
    out = []
    for _ in range(SELECTION_BOOTSTRAP):
        idx = rng.integers(0, n, n)
        fronts = {law: sel[law].summary(law, idx, design) for law in laws}
        out.append([(bracket(fronts[c["law_a"]], c["level"]), bracket(fronts[c["law_b"]], c["level"]))
                    for c in comps])
    return out


def needed(comps, resamples):
    """{law: set of points} the held-out plants must run: every bracketing point of the
    comparisons and of their selection resamples."""
    need = {}
    for k, c in enumerate(comps):
        brs = [(c["bracket_a"], c["bracket_b"])] + [r[k] for r in resamples]
        for ba, bb in brs:
            for law, br in ((c["law_a"], ba), (c["law_b"], bb)):
                if br is not None:
                    need.setdefault(law, set()).update({br[0], br[1]})
    return need


def _ratio(held, c, ba, bb, key):
    a = virtual(held[c["law_a"]], ba, key)
    b = virtual(held[c["law_b"]], bb, key)
    return a / b


def _cluster_medians(values, clusters, rng, count):
    """Medians of `values` over `count` cluster-bootstrap resamples (nan values left out)."""
    ids = np.unique(clusters)
    members = [np.nonzero(clusters == i)[0] for i in ids]
    out = np.empty(count)
    for k in range(count):
        pick = np.concatenate([members[j] for j in rng.integers(0, len(ids), len(ids))])
        v = values[pick]
        v = v[~np.isnan(v)]
        out[k] = np.median(v) if len(v) else np.nan
    return out


def evaluate(held, comps, resamples):
    """Each comparison on the held-out plants: both errors, the median chattering and error
    ratios, wins, the fixed-choice and the selection-inclusive 95% intervals."""
    rng = np.random.Generator(np.random.PCG64(SEED + 1))
    out = []
    for k, c in enumerate(comps):
        ha, hb = held[c["law_a"]], held[c["law_b"]]
        ratio = _ratio(held, c, c["bracket_a"], c["bracket_b"], "chat")
        eratio = _ratio(held, c, c["bracket_a"], c["bracket_b"], "err")
        both = ~np.isnan(ratio)
        fixed = _cluster_medians(ratio, ha.cluster, rng, BOOTSTRAP)
        sel = []
        for r in resamples:
            ba, bb = r[k]
            if ba is None or bb is None:
                continue
            rr = _ratio(held, c, ba, bb, "chat")
            sel.append(_cluster_medians(rr, ha.cluster, rng, 1)[0])
        sel = np.array([s for s in sel if not math.isnan(s)])
        row = {**c, "held_error_a": float(np.nanmedian(virtual(ha, c["bracket_a"], "err"))),
               "held_error_b": float(np.nanmedian(virtual(hb, c["bracket_b"], "err"))),
               "runs": int(ratio.size), "scored_runs": int(both.sum()),
               "median_ratio": float(np.median(ratio[both])) if both.any() else math.nan,
               "error_ratio": float(np.median(eratio[both])) if both.any() else math.nan,
               "wins_a": int(np.sum(ratio[both] < 1)), "wins_b": int(np.sum(ratio[both] > 1)),
               "ci_low": float(np.nanpercentile(fixed, 2.5)), "ci_high": float(np.nanpercentile(fixed, 97.5)),
               "defined": len(sel) / len(resamples) if resamples else math.nan,
               "sel_ci_low": float(np.percentile(sel, 2.5)) if len(sel) else math.nan,
               "sel_ci_high": float(np.percentile(sel, 97.5)) if len(sel) else math.nan}
        out.append({**row, **verdict(row)})
    return out


def verdict(c):
    """Resolved only where both intervals exclude 1 on the same side (and the comparison is
    defined in DEFINED of the selection resamples)."""
    lower = c["ci_high"] < 1 and c["sel_ci_high"] < 1
    upper = c["ci_low"] > 1 and c["sel_ci_low"] > 1
    resolved = (lower or upper) and c["defined"] >= DEFINED
    better = (c["law_a"] if lower else c["law_b"]) if resolved else ""
    return {"resolved": resolved, "less_chattering": better}


def plants_needed(c, plants):
    """Held-out plants at which the selection-inclusive interval would exclude 1 if it
    narrowed as 1/sqrt(N) about the same median (a rough planning number)."""
    lo, hi = c["sel_ci_low"], c["sel_ci_high"]
    if not (lo > 0 and hi > 0 and c["median_ratio"] > 0) or c["median_ratio"] == 1:
        return math.inf
    half = (math.log(hi) - math.log(lo)) / 2
    return math.ceil(plants * (half / abs(math.log(c["median_ratio"]))) ** 2)
