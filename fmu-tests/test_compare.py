"""Comparisons at equal error (sweep/sweep_compare.py): levels inside both fronts, each
law's point interpolated along its front, compared errors within 10%, no pair twice; and the
committed comparison.csv keeps to that."""

import csv
import itertools

import numpy as np

from smcstudy.core import cosim
from smcstudy.sweep import sweep_compare as sc

PLANTS = 8


def rows_of(law, points):
    """Synthetic sweep rows: points [(gain, error, chattering)] on PLANTS plants, a spread
    of +-10% over the plants."""
    out = []
    for i, (k, e, c) in enumerate(points):
        for m in range(PLANTS):
            f = 0.9 + 0.2 * m / (PLANTS - 1)
            out.append({"law": law, "point": i, "mc": m, "plant": m, "default": i == 0, "K": k, "Ka": k,
                        "status": "ok", "condition": "well-conditioned", "rms_error_late": e * f,
                        "chattering_rms": c / f, "max_tau_dist": 0.5, "max_dtau_dist": 5.0, "floor_rms": 1e-6})
    return out


def tables():
    a = rows_of("SMC", [(1.0, 1e-3, 1.0), (2.0, 4e-3, 0.25), (3.0, 1.6e-2, 0.0625)])
    b = rows_of("FuzzySMC", [(1.0, 2e-3, 0.1), (2.0, 8e-3, 0.02)])
    return {"SMC": sc.Table(a), "FuzzySMC": sc.Table(b)}


def test_points_are_interpolated_along_the_front_at_equal_error():
    sel = tables()
    comps, fronts, dropped = sc.plan(sel, ["SMC", "FuzzySMC"])
    assert comps and dropped == 0
    keys = [(c["law_a"], c["law_b"], round(c["level"], 12)) for c in comps]
    assert len(keys) == len(set(keys)), "no pair listed twice"
    for c in comps:
        assert max(c["sel_error_a"], c["sel_error_b"]) / min(c["sel_error_a"], c["sel_error_b"]) <= sc.MATCH
        lo, hi = c["level"] / 1.05, c["level"] * 1.05
        assert lo <= c["sel_error_a"] <= hi and lo <= c["sel_error_b"] <= hi
    # On SMC's front between 1e-3 (chattering 1) and 4e-3 (0.25), 2e-3 lies half way in log:
    br = sc.bracket(fronts["SMC"], 2e-3)
    assert br[:2] == (0, 1) and np.isclose(br[2], 0.5)
    assert np.allclose(sc.virtual(sel["SMC"], br, "chat"), np.sqrt(1.0 * 0.25) / (0.9 + 0.2 * np.arange(PLANTS) / 7))


def test_the_design_condition_is_each_laws_own():
    """A switching gain against max |tau_dist| (0.5 N.m); super-twisting's k2 against
    max |d tau_dist / dt| (5 N.m/s), whatever its k1."""
    smc = sc.Table(rows_of("SMC", [(0.4, 1e-3, 1.0), (0.6, 2e-3, 0.5)]))
    assert list(sc.meets(smc, "SMC")) == [False, True]
    st = [dict(r, k1=0.1, k2=r["K"] * 10) for r in rows_of("SuperTwistingSMC", [(0.4, 1e-3, 1.0), (0.6, 2e-3, 0.5)])]
    assert list(sc.meets(sc.Table(st), "SuperTwistingSMC")) == [False, True]


def test_max_rate_is_the_largest_difference_quotient():
    from smcstudy.sweep.sweep_worker import max_rate
    t = np.arange(1001) * 1e-3
    x = np.column_stack([0.1 * np.sin(2 * np.pi * t), 0.5 * t, -3 * t])
    assert np.isclose(max_rate(x, 1e-3), 3.0) and max_rate(x[:1], 1e-3) == 0.0


def test_fronts_that_share_no_error_are_not_compared():
    a = rows_of("SMC", [(1.0, 1e-3, 1.0)])
    b = rows_of("FuzzySMC", [(1.0, 1e-2, 0.1)])
    comps, _, _ = sc.plan({"SMC": sc.Table(a), "FuzzySMC": sc.Table(b)}, ["SMC", "FuzzySMC"])
    assert comps == []


def test_held_out_evaluation_gives_both_intervals():
    sel = tables()
    comps, _, _ = sc.plan(sel, ["SMC", "FuzzySMC"])
    res = sc.selection_resamples(sel, ["SMC", "FuzzySMC"], comps)
    out = sc.evaluate(sel, comps, res)
    for c in out:
        assert c["ci_low"] <= c["median_ratio"] <= c["ci_high"]
        assert c["defined"] > 0.5 and c["sel_ci_low"] <= c["sel_ci_high"]
    middle = out[len(out) // 2]
    assert middle["defined"] >= sc.DEFINED
    assert middle["resolved"] and middle["less_chattering"] == "FuzzySMC"  # about 5x less everywhere


def test_committed_comparisons_are_at_equal_error_and_listed_once():
    with open(cosim.ROOT / "results" / "sweep" / "comparison.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    keys = [(r["set"], r["law_a"], r["law_b"], r["level"]) for r in rows]
    assert len(keys) == len(set(keys))
    for r in rows:
        a, b = float(r["sel_error_a"]), float(r["sel_error_b"])
        assert max(a, b) / min(a, b) <= sc.MATCH + 1e-9, r
        assert r["resolved"] in ("True", "False")
    for (s, x, y, _), (t, u, v, _) in itertools.combinations(keys, 2):
        assert not (s == t and {x, y} == {u, v} and x != u), "a pair in both orders"


def test_a_dominating_front_is_named_where_fronts_share_no_error():
    """Fronts apart in error: the one with less error and less chattering at every point of
    the other's dominates it; crossing fronts dominate neither."""
    low = rows_of("SMC", [(1.0, 1e-4, 0.1), (2.0, 2e-4, 0.05)])
    high = rows_of("FuzzySMC", [(1.0, 1e-2, 0.2)])
    fronts = {law: sc.Table(r).summary(law) for law, r in (("SMC", low), ("FuzzySMC", high))}
    assert sc.apart(fronts, ["SMC", "FuzzySMC"])[0][4] == "SMC"
    fronts["FuzzySMC"] = sc.Table(rows_of("FuzzySMC", [(1.0, 1e-2, 0.01)])).summary("FuzzySMC")
    assert sc.apart(fronts, ["SMC", "FuzzySMC"])[0][4] is None
