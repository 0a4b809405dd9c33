"""Comparisons at equal error (sweep/compare.py): levels inside both fronts, each
law's point interpolated along its front, compared errors within 10%, no pair twice; and the
committed comparison.csv keeps to that."""

import csv
import itertools

import numpy as np

from smcstudy.core import cosim
from smcstudy.sweep import compare as sc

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
                        "chattering_rms": c / f, "max_tau_dist": 0.5, "max_dtau_dist": 5.0, "floor_rms": 1e-6,
                        "Ia": 0.01, "Ic": 0.008})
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
    """A switching gain against max |tau_dist| (0.5 N.m); super-twisting against Levant's
    condition on max |d tau_dist / dt| (C = 5 N.m/s): k2 > C, and k1^2 >= 4 C J (k2 + C) /
    (k2 - C) with J the plant's largest inertia at the target (at most Ia + Ic here)."""
    smc = sc.Table(rows_of("SMC", [(0.4, 1e-3, 1.0), (0.6, 2e-3, 0.5)]))
    assert list(sc.meets(smc, "SMC")) == [False, True]
    J = float(sc.largest_inertia(np.array([0.01]), np.array([0.008]))[0])
    assert 0.008 <= J <= 0.018
    need = (4 * 5.0 * J * (6.0 + 5.0) / (6.0 - 5.0)) ** 0.5  # k1 at k2 = 6
    for k1, want in ((0.99 * need, [False, False]), (1.01 * need, [False, True])):
        st = [dict(r, k1=k1, k2=r["K"] * 10) for r in rows_of("SuperTwistingSMC", [(0.4, 1e-3, 1.0), (0.6, 2e-3, 0.5)])]
        assert list(sc.meets(sc.Table(st), "SuperTwistingSMC")) == want, k1


def test_max_rate_is_the_largest_difference_quotient():
    from smcstudy.sweep.worker import max_rate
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
    out = sc.decide({"all": {"rows": sc.evaluate(sel, comps, res), "dominance": []}})["all"]["rows"]
    for c in out:
        assert c["ci_low"] <= c["median_ratio"] <= c["ci_high"]
        assert c["defined"] > 0.5 and c["sel_ci_low"] <= c["sel_ci_high"]
    middle = out[len(out) // 2]
    assert middle["defined"] >= sc.DEFINED and middle["matched"]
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


def test_a_dominance_is_tested_on_the_point_nearest_in_error():
    """The dominated front's point nearest to the dominating front in error, and the point of
    the dominating front that dominates it nearest to it."""
    from smcstudy.sweep import dominance as sd
    top = sc.Table(rows_of("SuperTwistingSMC", [(1.0, 1e-5, 0.01), (2.0, 2e-5, 0.005), (3.0, 4e-5, 0.002)]))
    low = sc.Table(rows_of("SMC", [(1.0, 1e-3, 1.0), (2.0, 4e-3, 0.5)]))
    sel = {"SuperTwistingSMC": top, "SMC": low}
    laws = ["SMC", "SuperTwistingSMC"]
    fronts = {law: sel[law].summary(law) for law in laws}
    doms = sd.plan(sel, fronts, sc.apart(fronts, laws))
    assert len(doms) == 1 and doms[0]["law_a"] == "SuperTwistingSMC" and doms[0]["law_b"] == "SMC"
    assert doms[0]["bracket_b"][0] == 0 and doms[0]["bracket_a"][0] == 2


def test_held_out_dominance_needs_both_ratios_below_one():
    """A front with half the error and a tenth of the chattering on every plant resolves; one
    whose chattering is the same as the other's within the plants' spread does not."""
    from smcstudy.sweep import dominance as sd
    laws = ["SMC", "FuzzySMC"]
    for chat, resolved in ((0.1, True), (0.999, False)):
        rng = np.random.Generator(np.random.PCG64(3))
        b = rows_of("SMC", [(1.0, 2e-3, 1.0)])
        a = [dict(r, rms_error_late=r["rms_error_late"] / 2,
                  chattering_rms=chat * r["chattering_rms"] * float(rng.uniform(0.9, 1.1)))
             for r in rows_of("FuzzySMC", [(1.0, 2e-3, 1.0)])]
        sel = {"SMC": sc.Table(b), "FuzzySMC": sc.Table(a)}
        fronts = {law: sel[law].summary(law) for law in laws}
        apart = sc.apart(fronts, laws)
        doms = sd.plan(sel, fronts, apart)
        out = sd.evaluate(sel, doms, sd.resamples(sel, doms))
        sc.decide({"all": {"rows": [], "dominance": out}})
        assert len(out) == 1 and out[0]["law_a"] == "FuzzySMC"
        d = out[0]
        assert d["err_ci_low"] <= d["error_ratio"] <= d["err_ci_high"] and np.isclose(d["error_ratio"], 0.5)
        assert d["ci_low"] <= d["median_ratio"] <= d["ci_high"]
        assert d["resolved"] is resolved
        assert d["defined"] == 1.0 if resolved else d["defined"] < 1.0  # a near tie loses the order in resamples


def test_a_dominance_whose_fronts_meet_in_a_resample_is_undefined_there():
    from smcstudy.sweep import dominance as sd
    top = sc.Table(rows_of("FuzzySMC", [(1.0, 1e-3, 0.1)]))
    low = sc.Table(rows_of("SMC", [(1.0, 1.1e-3, 1.0)]))  # spans meet: 1e-3 x 1.05 > 1.1e-3 / 1.05
    sel = {"FuzzySMC": top, "SMC": low}
    fronts = {law: sel[law].summary(law) for law in sel}
    assert sc.apart(fronts, ["SMC", "FuzzySMC"]) == []
    doms = [{"law_a": "FuzzySMC", "law_b": "SMC"}]
    assert all(r[0] == (None, None) for r in sd.resamples(sel, doms))


def test_committed_dominances_keep_to_their_rule():
    """Every sweep's dominance.csv: resolved exactly where its Holm p clears 0.05 and its
    defined share clears 95%, each by two Monte-Carlo errors, and neither point is at the
    floor; its p the largest of its four one-sided p-values, each above 1 / (B + 1); each
    median inside its fixed-choice interval."""
    from smcstudy.sweep import verdict as sv
    from smcstudy.study import study
    seen = 0
    files = sorted((cosim.ROOT / "results").glob("sweep*/dominance.csv"))
    assert len(files) == 1 + len(study.DRIVE_CASES), files
    for path in files:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
        for r in rows:
            x = {k: float(v) for k, v in r.items() if k.endswith(("_low", "_high", "ratio", "_se")) or k in ("defined", "p", "p_holm")}
            floor = r["floor_a"] == "True" or r["floor_b"] == "True"
            rule = (not floor and x["p_holm"] + sv.MARGIN * x["p_holm_se"] < sv.ALPHA
                    and x["defined"] - sv.MARGIN * x["defined_se"] >= sc.DEFINED)
            assert (r["verdict"] == "resolved") == rule and r["resolved"] == str(rule), r
            if not floor:
                assert x["p_holm"] >= x["p"] >= 1 / (sc.BOOTSTRAP + 1)
            if not np.isnan(x["ci_low"]):
                assert x["ci_low"] <= x["median_ratio"] <= x["ci_high"]
                assert x["err_ci_low"] <= x["error_ratio"] <= x["err_ci_high"]
            seen += 1
    assert seen, "no dominance was tested in any sweep"


def test_row_medians_are_np_median_of_each_rows_defined_values_bit_for_bit():
    """The reports' medians over many resamples at once: each row's value is np.median of its
    values that are not nan (odd and even counts, ties, nan-only rows, infinities, no rows)."""
    rng = np.random.default_rng(9)
    for width in (1, 2, 3, 8, 33, 128):
        v = rng.lognormal(size=(300, width)) * rng.choice([1.0, 1e-9, 1e9], size=(300, 1))
        v[rng.random(v.shape) < 0.2] = np.nan
        v[::17] = np.nan
        v[5, 0], v[6] = np.inf, np.round(v[6], 0)
        got = sc.row_medians(v)
        want = [np.median(r[~np.isnan(r)]) if (~np.isnan(r)).any() else np.nan for r in v]
        assert np.array_equal(got, np.array(want), equal_nan=True), width
    assert sc.row_medians(np.empty((0, 4))).shape == (0,)


def test_a_failed_run_counts_against_its_law_and_a_point_keeps_its_front_place_up_to_one_in_twenty():
    """A run that did not track is its law's worst value (inf): the medians shift, a ratio
    against it favours the other law, two failures tie; a point that tracks on 95% of its
    plants stays a front candidate, one below does not."""
    from smcstudy.sweep import front as sf
    n = 40
    rows = [{**{k: 1.0 for k in sf.SUMMARIZED}, **r, "mc": m, "plant": m, "rms_error_late": 1e-3 * (1 + m / n)}
            for m, r in enumerate(rows_of("SMC", [(1.0, 1e-3, 1.0)]) * (n // PLANTS))]
    for r in rows[:2]:
        r["status"] = "not tracked"
    p = sf.points(rows)[0]
    assert p["tracked"] == 0.95 and sf.front([p]) == [p]
    errs = sorted([r["rms_error_late"] for r in rows[2:]] + [np.inf, np.inf])
    assert p["rms_error_late"] == np.median(errs) > np.median([r["rms_error_late"] for r in rows[2:]])
    rows[2]["status"] = "failed: at t = 1.0: the plant's step failed"
    assert sf.front(sf.points(rows)) == []
    assert sc.Table(rows).summary("SMC") == []
    a = sc.Table(rows_of("SMC", [(1.0, 1e-3, 1.0)]))
    b_rows = rows_of("FuzzySMC", [(1.0, 1e-3, 1.0)])
    b_rows[0]["status"] = b_rows[1]["status"] = "not tracked"
    held = {"SMC": a, "FuzzySMC": sc.Table(b_rows)}
    held["SMC"].err[0, 1] = held["SMC"].chat[0, 1] = np.inf  # SMC failed on plant 1 too
    r = sc._ratio(held, {"law_a": "SMC", "law_b": "FuzzySMC"}, (0, 0, 0.0), (0, 0, 0.0), "chat")
    assert r[0] == 0.0 and r[1] == 1.0 and np.all(r[2:] == 1.0)


def test_held_out_points_are_matched_again_at_equal_error():
    """On the held-out plants the chosen points' errors are 25% apart; both are moved along
    their held-out fronts to the geometric mean of the two, which their medians then meet."""
    a = sc.Table(rows_of("SMC", [(1.0, 1e-3, 1.0), (2.0, 4e-3, 0.25)]))
    b = sc.Table(rows_of("FuzzySMC", [(1.0, 0.8e-3, 0.6), (2.0, 1.25e-3, 0.5), (3.0, 5e-3, 0.125)]))
    held = {"SMC": a, "FuzzySMC": b}
    c = {"law_a": "SMC", "law_b": "FuzzySMC"}
    m = sc.matched(held, c, (0, 0, 0.0), (1, 1, 0.0), np.arange(PLANTS))
    assert m is not None
    ea = np.median(sc.virtual(a, m[0], "err"))
    eb = np.median(sc.virtual(b, m[1], "err"))
    assert abs(ea / eb - 1) < 1e-9 and np.isclose(ea, np.sqrt(np.median(a.err[0]) * np.median(b.err[1])))
    assert m[0][:2] == (0, 1) and m[0][2] > 0 and m[1][:2] == (0, 1) and 0 < m[1][2] < 1  # both moved
    single = {"SMC": sc.Table(rows_of("SMC", [(1.0, 1e-3, 1.0)])), "FuzzySMC": sc.Table(rows_of("FuzzySMC", [(1.0, 2e-3, 1.0)]))}
    assert sc.matched(single, c, (0, 0, 0.0), (0, 0, 0.0), np.arange(PLANTS)) is None  # no held-out point reaches


def test_committed_ratios_are_at_equal_error_on_the_held_out_plants_and_failures_count():
    """Every committed comparison with a ratio: its matched held-out median errors within
    MATCH; every verdict follows from its Holm p, defined share and their Monte-Carlo errors."""
    from smcstudy.sweep import verdict as sv
    for path in sorted((cosim.ROOT / "results").glob("sweep*/comparison.csv")):
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                x = {k: float(r[k]) for k in ("held_error_a", "held_error_b", "p_holm", "p_holm_se", "defined",
                                             "defined_se", "median_ratio")}
                if r["matched"] == "True":
                    assert max(x["held_error_a"], x["held_error_b"]) / min(x["held_error_a"], x["held_error_b"]) \
                        <= sc.MATCH + 1e-9, (path, r)
                else:
                    assert r["verdict"] == "not resolved"
                if r["verdict"] == "resolved":
                    assert x["p_holm"] + sv.MARGIN * x["p_holm_se"] < sv.ALPHA
                    assert x["defined"] - sv.MARGIN * x["defined_se"] >= sc.DEFINED
                    assert r["floor_a"] == r["floor_b"] == "False"
                if r["verdict"] == "undecided":
                    assert (abs(x["p_holm"] - sv.ALPHA) <= sv.MARGIN * x["p_holm_se"]
                            or abs(x["defined"] - sc.DEFINED) <= sv.MARGIN * x["defined_se"]), r
