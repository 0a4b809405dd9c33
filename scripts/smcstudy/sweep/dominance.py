"""Laws whose fronts share no error level cannot be put at equal error; where one law's front
dominates the other's on the selection plants (no more median error and no more median
chattering), that dominance is tested on the held-out plants with the comparisons' statistics.

Pick: of the dominated front, the point nearest in (log) error to the dominating front; of the
dominating front, the point that dominates it nearest to it in error. Evaluation: per held-out
run the error and the chattering ratio (dominating / dominated), their medians, intervals with
the choice fixed (a cluster bootstrap of the held-out plants, one resample for both ratios)
and intervals with the selection (each selection resample re-derives both fronts; the
dominance is defined where they still share no error level and the same law's front still
dominates, and the pick is made again). Resolved needs all four intervals below 1, the
dominance defined in sweep_compare.DEFINED of the resamples, and neither point at the floor;
its p is the largest of the four one-sided bootstrap p-values (verdict.py), in the report's
Holm family."""

import math

import numpy as np

from smcstudy.sweep import compare as sc
from smcstudy.sweep import verdict as sv
from smcstudy.sweep.front import CHAT, ERR

SEED = sc.SEED + 2


def better(p, q):
    """p has no more error and no more chattering than q, and less of one."""
    return p[ERR] <= q[ERR] and p[CHAT] <= q[CHAT] and (p[ERR] < q[ERR] or p[CHAT] < q[CHAT])


def pick(top, low):
    """(point of front `top`, point of front `low`): the pair the dominance is tested on."""
    lo, hi = top[0][ERR], top[-1][ERR]
    gap = lambda e: 0.0 if lo <= e <= hi else min(abs(math.log(e / lo)), abs(math.log(e / hi)))
    q = min(low, key=lambda p: gap(p[ERR]))
    p = min((p for p in top if better(p, q)), key=lambda p: abs(math.log(p[ERR] / q[ERR])))
    return p["point"], q["point"]


def brackets(top, low):
    p, q = pick(top, low)
    return (p, p, 0.0), (q, q, 0.0)


def plan(sel, fronts, apart):
    """The dominances to test: [{law_a (dominating), law_b, bracket_a, bracket_b, selection
    medians, floors}] for each pair of sc.apart(fronts) with a dominating front."""
    out = []
    for a, b, _, _, top in apart:
        if top is None:
            continue
        low = b if top == a else a
        ba, bb = brackets(fronts[top], fronts[low])
        row = {"law_a": top, "law_b": low, "bracket_a": ba, "bracket_b": bb}
        for side, law, br in (("a", top, ba), ("b", low, bb)):
            row["sel_error_" + side] = float(np.nanmedian(sc.virtual(sel[law], br, "err")))
            row["sel_chat_" + side] = float(np.nanmedian(sc.virtual(sel[law], br, "chat")))
            row["floor_" + side] = sc.at_floor(sel[law], br)
        out.append(row)
    return out


def resamples(sel, doms, design=False, resampled=None):
    """Per selection resample (the comparisons' draws, sc.resampled_fronts): per dominance its
    two brackets picked again, or (None, None) where the resampled fronts share an error
    level or the law's front no longer dominates."""
    laws = sorted({d[k] for d in doms for k in ("law_a", "law_b")})
    if not laws:
        return []
    out = []
    for fronts in resampled if resampled is not None else sc.resampled_fronts(sel, laws, design):
        row = []
        for d in doms:
            top, low = fronts[d["law_a"]], fronts[d["law_b"]]
            kept = top and low and sc.overlap(top, low) is None and sc.dominates(top, low)
            row.append(brackets(top, low) if kept else (None, None))
        out.append(row)
    return out


def _medians(chats, errs, picks):
    """Per pick (row k: the runs of a resample of chats[k] and errs[k], or of the one row
    given), the median chattering and error ratio over the runs where both are defined."""
    c, e = sc.picked(chats, picks), sc.picked(errs, picks)
    gone = np.isnan(c) | np.isnan(e)
    c[gone], e[gone] = np.nan, np.nan
    return list(zip(sc.row_medians(c).tolist(), sc.row_medians(e).tolist()))


def evaluate(held, doms, res):
    """Each dominance on the held-out plants: the medians of both ratios, both intervals of
    each, the share of resamples it is defined in, and the runs each law wins on both counts."""
    rng = np.random.Generator(np.random.PCG64(SEED))
    out = []
    for k, d in enumerate(doms):
        ha = held[d["law_a"]]
        members = sc.clusters_of(ha.cluster)
        chat = sc._ratio(held, d, d["bracket_a"], d["bracket_b"], "chat")
        err = sc._ratio(held, d, d["bracket_a"], d["bracket_b"], "err")
        fixed = _medians(chat, err, [sc.draw(members, rng) for _ in range(sc.BOOTSTRAP)])
        chats, errs, picks = [], [], []
        for ba, bb in (r[k] for r in res):  # the defined resamples, each with its draw, in order
            if sc._available(held, d["law_a"], ba) and sc._available(held, d["law_b"], bb):
                chats.append(sc._ratio(held, d, ba, bb, "chat"))
                errs.append(sc._ratio(held, d, ba, bb, "err"))
                picks.append(sc.draw(members, rng))
        sel = _medians(np.array(chats), np.array(errs), picks) if picks else []
        ok = ~(np.isnan(chat) | np.isnan(err))
        row = {**d, "runs": int(chat.size), "scored_runs": int(ok.sum()),
               "held_error_a": float(np.nanmedian(sc.virtual(ha, d["bracket_a"], "err"))),
               "held_error_b": float(np.nanmedian(sc.virtual(held[d["law_b"]], d["bracket_b"], "err"))),
               "median_ratio": float(np.median(chat[ok])) if ok.any() else math.nan,
               "error_ratio": float(np.median(err[ok])) if ok.any() else math.nan,
               "wins_a": int(np.sum((chat[ok] < 1) & (err[ok] < 1))), "wins_b": int(np.sum((chat[ok] > 1) & (err[ok] > 1))),
               "defined": len(sel) / len(res) if res else math.nan}
        row["defined_se"] = sv.share_se(row["defined"], len(res)) if res else math.nan
        ps = []
        for name, j, pairs in (("ci", 0, fixed), ("sel_ci", 0, sel), ("err_ci", 1, fixed), ("err_sel_ci", 1, sel)):
            medians = np.array([x[j] for x in pairs], dtype=float)
            sc._intervals(row, name, medians)
            ps.append((sv.one_sided_p(medians, -1), int(np.sum(~np.isnan(medians)))) if len(medians) else (1.0, 0))
        p, n = max(ps)
        row["p"], row["p_se"] = p, sv.share_se(p, n) if n else math.nan
        out.append(row)
    return out


def blocked(d):
    """Why a dominance gets no test: a point at the floor."""
    floor = [d["law_" + x] for x in "ab" if d["floor_" + x]]
    return f"{' and '.join(floor)} at the floor" if floor else ""
