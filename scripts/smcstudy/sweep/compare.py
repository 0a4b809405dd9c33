"""Laws compared at equal error, on plants the choice was not made on.

Selection: on the selection plants (the sweep's fronts) each pair of laws gets common error
levels inside both fronts' spans (at fixed positions in the shared span); at a level each law's point is interpolated along its
front (geometrically, between the two front points that bracket the level, per plant with
the same weight), so the compared median errors are equal up to the interpolation; a pair
whose medians still differ by more than MATCH is not listed.

Evaluation: on the held-out plants (another seed, HELDOUT_PLANTS plants x HELDOUT_SEEDS
disturbance seeds), on which the bracketing points and their front neighbours are run
again. There the two chosen points' median errors differ again, so both laws are matched
again: each law's point is re-interpolated along its held-out front (the points run there)
at the geometric mean of the two held-out median errors; the ratio is reported only where
the matched held-out errors are within MATCH. Two intervals: a cluster bootstrap of the
held-out plants with the selection fixed (the held-out matching redone in each resample),
and one that includes the selection (each resample also redraws the selection plants and
re-derives the fronts and the interpolated points first). A run that did not track counts
as its law's worst (infinite error and chattering); an ill-conditioned run is left out.
The verdicts, with their Monte-Carlo errors and the Holm correction: verdict.py."""

import math

import numpy as np

from smcstudy.sweep import verdict as sv
from smcstudy.sweep.front import CHAT, ERR, TRACK, front, gains_of, percentile, scored
from smcstudy.sweep.verdict import DEFINED  # noqa: F401 (the comparisons' threshold, named here too)

MATCH = 1.1  # compared median errors within 10% of each other
FLOOR_FACTOR = 2.0  # a chattering figure within 2x of the floor reads "at the floor"
LEVELS_PER_PAIR = 3
END_SLACK = 1.05  # a level within 5% beyond a front's end uses the end point
BOOTSTRAP, SELECTION_BOOTSTRAP, SEED = 2000, 2000, 28
# Held-out runs are made for the bracketing points a comparison's selection resamples use at
# least this often (and for the chosen points' front neighbours); a resample that needs a
# rarer point is undefined.
MIN_SHARE = 0.05
# The gain of each law's design condition and the disturbance bound it must reach
# (sliding-mode design): the switching gain against max |tau_dist|; super-twisting's gains
# against Levant's sufficient condition on max |d tau_dist / dt| (levant()).
SWITCHING = {"SMC": ("K", "max_tau_dist"), "SaturationSMC": ("K", "max_tau_dist"),
             "PDParallelSMC": ("Ka", "max_tau_dist"), "FuzzySMC": ("Ka", "max_tau_dist"),
             "SuperTwistingSMC": ("k2", "max_dtau_dist")}


def largest_inertia(ia, ic):
    """The largest eigenvalue of H at the step's target attitude (the inertia through which
    the gains act weakest), per plant."""
    from smcstudy.core import cosim
    b = cosim.start_values("SMC")["step_target[2]"]
    s, c = math.sin(b), math.cos(b)
    out = np.empty(np.shape(ia))
    for i, (a, q) in enumerate(zip(np.ravel(ia), np.ravel(ic))):
        H = np.array([[a * s * s + q * c * c, 0.0, q * c], [0.0, a, 0.0], [q * c, 0.0, q]])
        out.flat[i] = np.linalg.eigvalsh(H).max()
    return out


def levant(k1, k2, rate, inertia):
    """Levant's sufficient condition for super-twisting, dS/dt = (u + d) / J with |d'| <= C
    (C = rate, in torque units): k2 > C and k1^2 >= 4 C J (k2 + C) / (k2 - C)."""
    rate, inertia = np.asarray(rate, float), np.asarray(inertia, float)
    with np.errstate(divide="ignore", invalid="ignore"):
        return (k2 > rate) & (k1 * k1 >= 4 * rate * inertia * (k2 + rate) / (k2 - rate))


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
        flag = lambda f: np.array([[f(by[p][m]) for m in mcs] for p in self.points], dtype=bool).reshape(
            len(self.points), len(mcs))
        self.ok = flag(scored)
        self.tracked = flag(lambda r: r["status"] == "ok")
        # Scored: the value; did not track: the worst (inf); tracked but ill-conditioned: left out.
        self.err, self.chat = (np.where(self.ok, get(k), np.where(self.tracked, np.nan, np.inf)) for k in (ERR, CHAT))
        self.bound = {k: get(k) for k in ("max_tau_dist", "max_dtau_dist")}
        self.inertia = largest_inertia(get("Ia"), get("Ic")) if mcs else np.zeros((len(self.points), 0))
        self.floor = get("floor_rms")
        self.cluster = np.array([int(by[self.points[0]][m].get("plant", m)) for m in mcs]) if mcs else np.array([])
        self.gains = {p: gains_of(by[p][mcs[0]]) for p in self.points}

    def summary(self, law, idx=None, design=False):
        """Per point that tracks on at least TRACK of the plants idx: median error and
        chattering (failures as the worst values); a front of them. design: only points
        whose switching gain meets the largest disturbance on every plant."""
        idx = np.arange(self.ok.shape[1]) if idx is None else idx
        share = self.tracked[:, idx].mean(axis=1) if len(idx) else np.zeros(len(self.points))
        ok = share >= TRACK
        if design:
            ok &= meets(self, law)
        rows = np.nonzero(ok)[0]
        # All points' medians in one call (each row's the same bits as its own np.median).
        err, chat = (row_medians(a[np.ix_(rows, idx)]) for a in (self.err, self.chat))
        pts = [{"point": self.points[i], ERR: float(e), CHAT: float(c), "tracked": float(share[i])}
               for i, e, c in zip(rows, err, chat)]
        return front(pts)


def meets(table, law):
    """Per point: does it meet its design condition on every plant it ran on (its switching
    gain at or above max |tau_dist|; for super-twisting, levant())?"""
    g, bound = SWITCHING[law]
    if law == "SuperTwistingSMC":
        return np.array([bool(np.all(levant(table.gains[p].get("k1", 0.0), table.gains[p].get("k2", 0.0),
                                            table.bound[bound][i], table.inertia[i])))
                         for i, p in enumerate(table.points)], dtype=bool)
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
    if w == 0.0 or w == 1.0:  # an end: its own values (0 x log(inf) would be nan)
        return a if w == 0.0 else b
    return np.exp((1 - w) * np.log(a) + w * np.log(b))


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
                            "near_a": near(fronts[a], ba), "near_b": near(fronts[b], bb), "design": design,
                            "sel_error_a": ea, "sel_error_b": eb,
                            "floor_a": at_floor(sel[a], ba), "floor_b": at_floor(sel[b], bb)})
    return out, fronts, dropped


def near(fr, br):
    """The bracket's points and their neighbours on the front: where the held-out matching
    may move the point to."""
    at = [i for i, p in enumerate(fr) if p["point"] in br[:2]]
    return [p["point"] for p in fr[max(min(at) - 1, 0):max(at) + 2]]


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
        keep |= {(c["law_a"], p) for p in c.get("near_a", c["bracket_a"][:2])}
        keep |= {(c["law_b"], p) for p in c.get("near_b", c["bracket_b"][:2])}
        for law, p in keep:
            need.setdefault(law, set()).add(p)
    return need


def _available(held, law, br):
    return br is not None and law in held and br[0] in held[law].index and br[1] in held[law].index


def _ratio(held, c, ba, bb, key):
    """Per held-out run A/B: infinite where only A failed, 0 where only B did, 1 where both
    did (a tie), nan where a run is left out."""
    a = virtual(held[c["law_a"]], ba, key)
    b = virtual(held[c["law_b"]], bb, key)
    with np.errstate(invalid="ignore"):
        r = a / b
    return np.where(np.isinf(a) & np.isinf(b), 1.0, r)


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


def median(v):
    """The median of v's values that are not nan (nan if none), as np.median gives it."""
    return float(row_medians(np.asarray(v, dtype=float)[None])[0])


class Draws:
    """The held-out resamples every comparison of one evaluation uses (the same draws for all:
    a joint bootstrap), and each law's held-out front on each of them, made once."""

    def __init__(self, held, rng, fixed, selection):
        members = clusters_of(next(iter(held.values())).cluster)
        self.idx = {"fixed": [draw(members, rng) for _ in range(fixed)],
                    "sel": [draw(members, rng) for _ in range(selection)]}
        self.made = {}

    def fronts(self, held, c, kind, j):
        """(A's, B's) held-out fronts on resample j of `kind`, for matched()."""
        out = []
        for law in (c["law_a"], c["law_b"]):
            key = (law, kind, j, c.get("design", False))
            if key not in self.made:
                self.made[key] = held[law].summary(law, self.idx[kind][j], key[3])
            out.append(self.made[key])
        return tuple(out)


def matched(held, c, ba, bb, idx, fronts=None):
    """Both laws' brackets on the held-out runs idx, re-interpolated along each law's held-out
    front (its points run there; `fronts`, if made already) at one error level: the geometric
    mean of the chosen points' held-out median errors, or the nearest level the two held-out
    fronts share; None where a point is not available or the fronts share no error level."""
    if not (_available(held, c["law_a"], ba) and _available(held, c["law_b"], bb)):
        return None
    ha, hb = held[c["law_a"]], held[c["law_b"]]
    ea, eb = median(virtual(ha, ba, "err")[idx]), median(virtual(hb, bb, "err")[idx])
    if not (math.isfinite(ea) and math.isfinite(eb)):
        return None
    fa, fb = fronts or (ha.summary(c["law_a"], idx, c.get("design", False)),
                        hb.summary(c["law_b"], idx, c.get("design", False)))
    o = overlap(fa, fb) if fa and fb else None
    if o is None:
        return None
    level = min(max(math.sqrt(ea * eb), o[0]), o[1])
    na, nb = bracket(fa, level), bracket(fb, level)
    return (na, nb) if na is not None and nb is not None else None


def _matched_median(held, c, ba, bb, idx, fronts=None):
    """The median chattering ratio over the runs idx at the brackets matched there (nan: none)."""
    m = matched(held, c, ba, bb, idx, fronts)
    return median(_ratio(held, c, m[0], m[1], "chat")[idx]) if m else math.nan


def pct(v, q):
    """front.percentile of v's values that are not nan (nan if none)."""
    v = np.asarray(v, dtype=float)
    v = v[~np.isnan(v)]
    return percentile(v, q) if len(v) else math.nan


def _intervals(row, prefix, medians):
    """The 95% interval of the resampled medians and the Monte-Carlo error of each end."""
    row[prefix + "_low"], row[prefix + "_high"] = pct(medians, 2.5), pct(medians, 97.5)
    row[prefix + "_low_se"] = sv.percentile_se(medians, 2.5)
    row[prefix + "_high_se"] = sv.percentile_se(medians, 97.5)


def two_sided(fixed, sel):
    """p of 'the ratio is not 1' from both bootstraps (each side needs both): 2 x the smaller
    side's larger one-sided p, with its binomial error; and the side (-1: A less)."""
    sides = []
    for side in (-1, 1):
        ps = [(sv.one_sided_p(m, side), int(np.sum(~np.isnan(m)))) for m in (fixed, sel)]
        sides.append((max(ps), side))
    (p, n), side = min(sides)
    return min(1.0, 2 * p), min(1.0, 2 * sv.share_se(p, n)), side


def evaluate(held, comps, resamples):
    """Each comparison on the held-out plants: both matched errors, the median chattering and
    error ratios, wins, the fixed-choice and the selection-inclusive 95% intervals (with
    their Monte-Carlo errors), the defined share and the test's p (verdicts: decide)."""
    rng = np.random.Generator(np.random.PCG64(SEED + 1))
    draws = Draws(held, rng, BOOTSTRAP, len(resamples)) if comps else None
    out = []
    for k, c in enumerate(comps):
        ha = held[c["law_a"]]
        n = ha.err.shape[1]
        every = np.arange(n)
        m = matched(held, c, c["bracket_a"], c["bracket_b"], every)
        fixed = np.array([_matched_median(held, c, c["bracket_a"], c["bracket_b"], d, draws.fronts(held, c, "fixed", j))
                          for j, d in enumerate(draws.idx["fixed"])])
        sel = []
        for j, r in enumerate(resamples):  # each selection resample's brackets, matched on its own held-out draw
            ba, bb = r[k]
            sel.append(_matched_median(held, c, ba, bb, draws.idx["sel"][j], draws.fronts(held, c, "sel", j))
                       if ba and bb else math.nan)
        sel = np.array(sel)
        row = {**c, "held_match": m, "runs": n}
        if m:
            ratio, eratio = (_ratio(held, c, m[0], m[1], key) for key in ("chat", "err"))
            both = ~np.isnan(ratio)
            row.update({"held_error_a": median(virtual(ha, m[0], "err")),
                        "held_error_b": median(virtual(held[c["law_b"]], m[1], "err")),
                        "scored_runs": int(both.sum()), "median_ratio": median(ratio), "error_ratio": median(eratio),
                        "wins_a": int(np.sum(ratio[both] < 1)), "wins_b": int(np.sum(ratio[both] > 1))})
        else:
            row.update({"held_error_a": math.nan, "held_error_b": math.nan, "scored_runs": 0,
                        "median_ratio": math.nan, "error_ratio": math.nan, "wins_a": 0, "wins_b": 0})
        ea, eb = row["held_error_a"], row["held_error_b"]
        row["matched"] = bool(m) and 0 < min(ea, eb) and max(ea, eb) / min(ea, eb) <= MATCH
        _intervals(row, "ci", fixed)
        _intervals(row, "sel_ci", sel)
        row["fixed_defined"] = float(np.mean(~np.isnan(fixed)))
        row["defined"] = float(np.mean(~np.isnan(sel))) if len(sel) else math.nan
        row["defined_se"] = sv.share_se(row["defined"], len(sel))
        row["p"], row["p_se"], side = two_sided(fixed, sel) if row["matched"] else (math.nan, math.nan, 0)
        row["side"] = side
        out.append(row)
    return out


def blocked(c):
    """Why a comparison gets no test: a point at the floor, or no match on the held-out plants."""
    floor = [c["law_" + x] for x in "ab" if c["floor_" + x]]
    if floor:
        return f"{' and '.join(floor)} at the floor: no ratio"
    if not c["matched"]:
        return f"not at equal error on the held-out plants (within {100 * (MATCH - 1):.0f}%)"
    return ""


def decide(blocks):
    """The verdicts of one report: every comparison and dominance of its blocks ({key: {"rows",
    "dominance"}}) in one Holm family; each gets 'verdict', 'why', 'resolved' and, for a
    resolved comparison, 'less_chattering'."""
    from smcstudy.sweep import dominance as sd
    tests = [(c, blocked(c)) for b in blocks.values() for c in b["rows"]] + \
        [(d, sd.blocked(d)) for b in blocks.values() for d in b.get("dominance", [])]
    for t, why in tests:
        if why:
            t["p"] = t["p_se"] = math.nan
    sv.holm([t for t, _ in tests])
    for t, why in tests:
        t["verdict"], t["why"] = sv.decide(t, why)
        t["resolved"] = t["verdict"] == "resolved"
        if "side" in t:
            t["less_chattering"] = (t["law_a"] if t["side"] < 0 else t["law_b"]) if t["resolved"] else ""
    return blocks
