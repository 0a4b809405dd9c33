"""Laws compared at equal error, on plants the choice was not made on.

Selection: on the selection plants (the sweep's fronts) each pair of laws gets common error
levels inside both fronts' spans (at fixed positions in the shared span); at a level each law's point is interpolated along its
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

from smcstudy.sweep.front import CHAT, ERR, front, gains_of, scored

MATCH = 1.1  # compared median errors within 10% of each other
FLOOR_FACTOR = 2.0  # a chattering figure within 2x of the floor reads "at the floor"
LEVELS_PER_PAIR = 3
END_SLACK = 1.05  # a level within 5% beyond a front's end uses the end point
BOOTSTRAP, SELECTION_BOOTSTRAP, SEED = 2000, 2000, 28
DEFINED = 0.95  # the selection interval needs the comparison defined in 95% of resamples
# Held-out runs are made for the bracketing points a comparison's selection resamples use at
# least this often; a resample that needs a rarer point is undefined.
MIN_SHARE = 0.1
# The gain of each law's design condition and the disturbance bound it must reach
# (sliding-mode design): the switching gain against max |tau_dist|; for super-twisting the
# gain of the switched derivative, k2, against max |d tau_dist / dt| (Levant's condition).
SWITCHING = {"SMC": ("K", "max_tau_dist"), "SaturationSMC": ("K", "max_tau_dist"),
             "PDParallelSMC": ("Ka", "max_tau_dist"), "FuzzySMC": ("Ka", "max_tau_dist"),
             "SuperTwistingSMC": ("k2", "max_dtau_dist")}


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
        self.bound = {k: get(k) for k in ("max_tau_dist", "max_dtau_dist")}
        self.floor = get("floor_rms")
        self.cluster = np.array([int(by[self.points[0]][m].get("plant", m)) for m in mcs]) if mcs else np.array([])
        self.gains = {p: gains_of(by[p][mcs[0]]) for p in self.points}

    def summary(self, law, idx=None, design=False):
        """Per point (all scored on the plants idx): median error and chattering; a
        front of them. design: only points whose switching gain meets the largest
        disturbance on every plant."""
        idx = np.arange(self.ok.shape[1]) if idx is None else idx
        ok = self.ok[:, idx].all(axis=1)
        if design:
            ok &= meets(self, law)
        rows = np.nonzero(ok)[0]
        # All points' medians in one call (each row's the same bits as its own np.median).
        err, chat = (row_medians(a[np.ix_(rows, idx)]) for a in (self.err, self.chat))
        pts = [{"point": self.points[i], ERR: float(e), CHAT: float(c), "scored": 1.0}
               for i, e, c in zip(rows, err, chat)]
        return front(pts)


def meets(table, law):
    """Per point: does its design gain reach its disturbance bound on every plant it ran on?"""
    g, bound = SWITCHING[law]
    return np.array([table.gains[p].get(g, 0.0) >= float(np.max(table.bound[bound][i]))
                     for i, p in enumerate(table.points)], dtype=bool)


def span(fr):
    return fr[0][ERR] / END_SLACK, fr[-1][ERR] * END_SLACK


def overlap(fa, fb):
    """(low, high) of the error span two fronts share, or None."""
    lo = max(span(fa)[0], span(fb)[0])
    hi = min(span(fa)[1], span(fb)[1])
    return (lo, hi) if lo <= hi else None


def level_at(fa, fb, position):
    """The error level at `position` in [0, 1] (in log) of the two fronts' shared span (its
    centre if the span is narrower than MATCH), or None if they share none."""
    o = overlap(fa, fb)
    if o is None:
        return None
    lo, hi = o
    return math.sqrt(lo * hi) if hi / lo < MATCH else lo * (hi / lo) ** position


def positions(fa, fb):
    """Where the common levels sit in the shared span: the centres of LEVELS_PER_PAIR equal
    parts (in log), away from its ends, or one at its centre if the span is narrow."""
    o = overlap(fa, fb)
    if o is None:
        return []
    if o[1] / o[0] < MATCH:
        return [0.5]
    return [(k + 0.5) / LEVELS_PER_PAIR for k in range(LEVELS_PER_PAIR)]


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
            for pos in positions(fronts[a], fronts[b]):
                e = level_at(fronts[a], fronts[b], pos)
                ba, bb = bracket(fronts[a], e), bracket(fronts[b], e)
                if ba is None or bb is None:
                    continue
                ea = float(np.nanmedian(virtual(sel[a], ba, "err")))
                eb = float(np.nanmedian(virtual(sel[b], bb, "err")))
                if max(ea, eb) / min(ea, eb) > MATCH:
                    dropped += 1
                    continue
                out.append({"law_a": a, "law_b": b, "level": e, "position": pos, "bracket_a": ba, "bracket_b": bb,
                            "sel_error_a": ea, "sel_error_b": eb,
                            "floor_a": at_floor(sel[a], ba), "floor_b": at_floor(sel[b], bb)})
    return out, fronts, dropped


def at_floor(table, br):
    """Whether the interpolated point's median chattering is within FLOOR_FACTOR of its
    plants' median floor (then its ratios measure the floor, not the law)."""
    chat = float(np.nanmedian(virtual(table, br, "chat")))
    return chat <= FLOOR_FACTOR * float(np.nanmedian(table.floor[table.index[br[0]]]))


def dominates(fa, fb):
    """Whether every point of front fb has a point of fa at or below both its median error
    and its median chattering, below in at least one."""
    return all(any(p[ERR] <= q[ERR] and p[CHAT] <= q[CHAT] and (p[ERR] < q[ERR] or p[CHAT] < q[CHAT])
                   for p in fa) for q in fb)


def apart(fronts, laws):
    """The pairs of laws whose fronts share no error level: [(a, b, a's error span, b's,
    the law whose front dominates the other's on the selection plants, or None)] (not
    comparable at equal error on these runs)."""
    out = []
    for i, a in enumerate(laws):
        for b in laws[i + 1:]:
            fa, fb = fronts.get(a), fronts.get(b)
            if fa and fb and overlap(fa, fb) is None:
                top = a if dominates(fa, fb) else b if dominates(fb, fa) else None
                out.append((a, b, (fa[0][ERR], fa[-1][ERR]), (fb[0][ERR], fb[-1][ERR]), top))
    return out


def resampled_fronts(sel, laws, design=False):
    """Each law's front in each of the SELECTION_BOOTSTRAP cluster resamples of the
    selection plants (the same draws for every law and every use)."""
    n = next(iter(sel.values())).ok.shape[1]
    rng = np.random.Generator(np.random.PCG64(SEED))
    out = []
    for _ in range(SELECTION_BOOTSTRAP):
        idx = rng.integers(0, n, n)
        out.append({law: sel[law].summary(law, idx, design) for law in laws})
    return out


def selection_resamples(sel, laws, comps, design=False, resampled=None):
    """For each selection resample: per comparison the two brackets re-derived at the level
    at the comparison's position in the resampled fronts' shared span (None where they no
    longer share one). resampled: resampled_fronts(sel, laws, design), if already made."""
    out = []
    for fronts in resampled if resampled is not None else resampled_fronts(sel, laws, design):
        row = []
        for c in comps:
            fa, fb = fronts[c["law_a"]], fronts[c["law_b"]]
            e = level_at(fa, fb, c["position"]) if fa and fb else None
            row.append((bracket(fa, e), bracket(fb, e)) if e is not None else (None, None))
        out.append(row)
    return out


def needed(comps, resamples, share=None):
    """{law: set of points} the held-out plants must run: every bracketing point of the
    comparisons, and those of their selection resamples that at least `share` of a
    comparison's resamples use (MIN_SHARE; a resample that needs a rarer point counts as
    undefined)."""
    share = MIN_SHARE if share is None else share
    need = {}
    for k, c in enumerate(comps):
        counts = {}
        for r in resamples:
            for law, br in ((c["law_a"], r[k][0]), (c["law_b"], r[k][1])):
                if br is not None:
                    for p in {br[0], br[1]}:
                        counts[law, p] = counts.get((law, p), 0) + 1
        keep = {key for key, n in counts.items() if n >= share * len(resamples)}
        keep |= {(c["law_a"], p) for p in c["bracket_a"][:2]} | {(c["law_b"], p) for p in c["bracket_b"][:2]}
        for law, p in keep:
            need.setdefault(law, set()).add(p)
    return need


def _available(held, law, br):
    return br is not None and law in held and br[0] in held[law].index and br[1] in held[law].index


def _ratio(held, c, ba, bb, key):
    a = virtual(held[c["law_a"]], ba, key)
    b = virtual(held[c["law_b"]], bb, key)
    return a / b


def row_medians(v):
    """Per row of the 2-D array v, the median of its values that are not nan (nan if none):
    np.median's result on them, bit for bit (the middle value, or the sum of the two middle
    ones halved, as np.median takes their mean), for all rows in one sort."""
    v = np.asarray(v, dtype=float)
    s = np.sort(v, axis=1)  # nan sorts last
    m = np.sum(~np.isnan(v), axis=1)
    rows = np.arange(len(v))
    hi = s[rows, np.minimum(m // 2, s.shape[1] - 1)] if s.shape[1] else np.full(len(v), np.nan)
    lo = s[rows, np.maximum(m - 1, 0) // 2] if s.shape[1] else hi
    out = np.where(m % 2 == 1, hi, (lo + hi) / 2)
    return np.where(m > 0, out, np.nan)


def clusters_of(clusters):
    """The members (run indices) of each cluster, in np.unique's order."""
    return [np.nonzero(clusters == i)[0] for i in np.unique(clusters)]


def draw(members, rng):
    """One cluster-bootstrap resample: the run indices of len(members) clusters drawn with
    replacement."""
    return np.concatenate([members[j] for j in rng.integers(0, len(members), len(members))])


def picked(values, picks):
    """Row k: values[picks[k]] (values 1-D), or values[k][picks[k]] (values one row per
    pick); rows padded with nan to the longest pick."""
    rows = np.atleast_2d(np.asarray(values, dtype=float))
    padded = np.concatenate([rows, np.full((len(rows), 1), np.nan)], axis=1)
    idx = np.full((len(picks), max((len(p) for p in picks), default=0)), rows.shape[1])
    for k, p in enumerate(picks):
        idx[k, :len(p)] = p
    return padded[0][idx] if len(rows) == 1 else np.take_along_axis(padded, idx, axis=1)


def _cluster_medians(values, clusters, rng, count):
    """Medians of `values` over `count` cluster-bootstrap resamples (nan values left out)."""
    members = clusters_of(clusters)
    return row_medians(picked(values, [draw(members, rng) for _ in range(count)]))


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
        members = clusters_of(ha.cluster)
        ratios, picks = [], []
        for r in resamples:  # each defined resample's ratio, and its draw (in the same order as drawn)
            ba, bb = r[k]
            if not (_available(held, c["law_a"], ba) and _available(held, c["law_b"], bb)):
                continue
            ratios.append(_ratio(held, c, ba, bb, "chat"))
            picks.append(draw(members, rng))
        sel = row_medians(picked(np.array(ratios), picks)) if ratios else np.array([])
        sel = sel[~np.isnan(sel)]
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
    """Resolved only where both intervals exclude 1 on the same side, the comparison is
    defined in DEFINED of the selection resamples, and neither point is at the floor."""
    lower = c["ci_high"] < 1 and c["sel_ci_high"] < 1
    upper = c["ci_low"] > 1 and c["sel_ci_low"] > 1
    resolved = (lower or upper) and c["defined"] >= DEFINED and not (c["floor_a"] or c["floor_b"])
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
