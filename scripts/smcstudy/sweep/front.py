"""Each law's trade-off front in the sweep: per gain point the median over the Monte-Carlo
plants, the non-dominated points, the front's hypervolume and where to refine it.

Error: RMS error 2-8 s; chattering: torque RMS above metrics.CHATTER_CUTOFF, 2-8 s. A run is
scored if it tracked the step (metrics.tracked) and is well-conditioned (sweep_worker's probe;
not near the singularity). A gain point is on the front only if it tracks on at least TRACK
of its plants; its medians count each run that did not track as the worst value (infinite
error and chattering) and leave out the tracked runs that are ill-conditioned."""

import math

import numpy as np

from smcstudy.core import decimals
from smcstudy.core.conditioning import WELL
from smcstudy.core.gains import GAINS
from smcstudy.sweep import grid as sweep_grid

ERR, CHAT = "rms_error_late", "chattering_rms"
SUMMARIZED = (ERR, CHAT, "chattering_tv", "chattering_rms_step", "torque_tv", "peak_torque", "rise_time_mean")
# A point is on a front only if it tracks on at least this share of its plants (31 of 32,
# 61 of 64: one failure in 20 at most); its failures count in its medians.
TRACK = 0.95
# The hypervolume's reference sits this many decades beyond the law's first front.
HV_MARGIN = 0.1


def scored(r):
    """A run that counts: it tracked the step and is well-conditioned."""
    return r["status"] == "ok" and r.get("condition", WELL) == WELL


def value(r, k):
    """A run's metric k as the medians count it: its value if scored, the worst (inf) if it
    did not track, None (left out) if it tracked but is ill-conditioned."""
    return r[k] if scored(r) else None if r["status"] == "ok" else math.inf


def percentile(v, q):
    """np.percentile, with inf where it interpolates between two infinite values (nan there)."""
    with np.errstate(invalid="ignore"):
        x = float(np.percentile(v, q))
    return math.inf if math.isnan(x) else x


def gains_of(p):
    return {g: p[g] for g in GAINS if g in p and not (isinstance(p[g], float) and math.isnan(p[g]))}


def points(rows):
    """One dict per (law, point): gains, median/p10/p90 of the metrics (value()), the
    tracked and scored fractions, and how many runs failed or are ill-conditioned."""
    groups = {}
    for r in rows:
        groups.setdefault((r["law"], int(r["point"])), []).append(r)
    out = []
    for (law, p), rs in sorted(groups.items()):
        ok = [r for r in rs if scored(r)]
        counted = [r for r in rs if value(r, ERR) is not None]
        d = {"law": law, "point": p, "default": rs[0]["default"], "runs": len(rs),
             "tracked": sum(r["status"] == "ok" for r in rs) / len(rs), "scored": len(ok) / len(rs),
             "failed": sum(r["status"].startswith("failed") for r in rs),
             "ill_conditioned": sum(r.get("condition") == "ill-conditioned" for r in rs),
             "near_singular": sum(r.get("condition") == "near-singular" for r in rs),
             **gains_of(rs[0])}
        for k in SUMMARIZED:
            v = np.array([value(r, k) for r in counted], dtype=float)
            d[k] = float(np.median(v)) if len(v) else math.nan
            d[k + "_p10"], d[k + "_p90"] = (percentile(v, 10), percentile(v, 90)) if len(v) else (math.nan, math.nan)
        out.append(d)
    return out


def front(pts):
    """The non-dominated points (lower error and lower chattering) among those that track on
    at least TRACK of their plants (and have finite medians), by increasing error."""
    cand = sorted((p for p in pts if p["tracked"] >= TRACK and math.isfinite(p[ERR]) and math.isfinite(p[CHAT])),
                  key=lambda p: (p[ERR], p[CHAT]))
    out, best = [], math.inf
    for p in cand:
        if p[CHAT] < best:
            out.append(p)
            best = p[CHAT]
    return out


def hypervolume(fr, ref):
    """Area dominated by the front in (log10 error, log10 chattering), up to `ref`."""
    area, top = 0.0, ref[1]
    for p in fr:  # by increasing error, decreasing chattering
        x, y = math.log10(p[ERR]), math.log10(p[CHAT])
        if x < ref[0] and y < top:
            area += (ref[0] - x) * (top - y)
            top = y
    return area


def reference(fr):
    """The hypervolume's reference point of a law: its first front's worst error and
    chattering, HV_MARGIN decades out (fixed for the law's later rounds)."""
    return (math.log10(max(p[ERR] for p in fr)) + HV_MARGIN, math.log10(max(p[CHAT] for p in fr)) + HV_MARGIN)


def _log_distance(a, b):
    return math.sqrt(sum(math.log10(a[g] / b[g]) ** 2 for g in a))


def _midpoint(a, b):
    return {g: decimals.geometric_mean(a[g], b[g]) for g in a}


def _bounded(g, value, limit):
    lo, hi = sweep_grid.BOUNDS[g]
    if g == "Kb":
        hi = min(hi, limit)
    return min(max(value, lo), hi)


def extensions(fr, known, limit):
    """Past the grid: for a front point whose gain g is the largest or smallest value of g
    run so far, the point one step further out (as far in log as the nearest value inside),
    held within BOUNDS and, for Kb, below the sampled-data bound `limit`."""
    out = []
    for p in fr:
        for g, v in gains_of(p).items():
            values = sorted({k[g] for k in known})
            if len(values) < 2 or v not in (values[0], values[-1]):
                continue
            inner = values[1] if v == values[0] else values[-2]
            step = decimals.short(_bounded(g, decimals.beyond(v, inner), limit))
            if step != v:
                out.append({**gains_of(p), g: step})
    return out


def refinements(fr, known, room, limit=math.inf):
    """Up to `room` new gain points: first past the grid where a front point sits on its edge
    (extensions); then the log-space midpoints of neighbouring front points, widest gaps (in
    log error x log chattering) first; then midpoints between front points and their nearest
    other gain points, nearest first; then between the best scored points, so that every law
    spends its whole budget. None at a point already run."""
    known = [gains_of(k) for k in known]
    cands = []
    if fr:
        at = [gains_of(p) for p in fr]
        cands += extensions(fr, known, limit)
        gaps = sorted(((math.hypot(math.log10(b[ERR] / a[ERR]), math.log10(b[CHAT] / a[CHAT])), i)
                       for i, (a, b) in enumerate(zip(fr, fr[1:]))), reverse=True)
        cands += [_midpoint(at[i], at[i + 1]) for _, i in gaps]
        for rank in range(len(known)):
            for a in at:
                others = sorted((k for k in known if k != a), key=lambda k: (_log_distance(k, a), sorted(k.items())))
                if rank < len(others):
                    cands.append(_midpoint(a, others[rank]))
    cands += [_midpoint(a, b) for i, a in enumerate(known) for b in known[i + 1:]]
    out = []
    for m in cands:
        if len(out) >= room:
            break
        if m not in known and m not in out:
            out.append(m)
    return out
