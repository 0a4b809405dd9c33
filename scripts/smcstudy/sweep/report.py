"""The gain sweep's report, from the sweep's rows: per gain point the median and spread
over the Monte-Carlo plants (points.csv), each law's front and its rounds, the comparisons
at equal error on held-out plants (comparison.csv) and, where fronts share no error level,
the dominances (dominance.csv), failures and conditioning by class, the
sampled-data bound against the failures and the chattering, the paper's rise times,
robustness under the held disturbance, the figures and the summary's section."""

import csv
import math
import pathlib
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from smcstudy.core import drive as drive_variant  # noqa: E402
from smcstudy.core import cosim  # noqa: E402
from smcstudy.core import inertia  # noqa: E402
from smcstudy.core import models  # noqa: E402
from smcstudy.core import metrics  # noqa: E402
from smcstudy.sweep import compare as sweep_compare  # noqa: E402
from smcstudy.sweep import verdict as sweep_verdict  # noqa: E402
from smcstudy.study import summary  # noqa: E402
from smcstudy.sweep import grid as sweep_grid  # noqa: E402
from smcstudy.sweep import front as sweep_front  # noqa: E402
from smcstudy.sweep.front import CHAT, ERR, SUMMARIZED, front, points  # noqa: E402

COLORS = models.COLORS
# A gain point's median chattering within this factor of its plants' median floor is "at the
# floor": the comparisons' own rule (one constant for both).
AT_FLOOR = sweep_compare.FLOOR_FACTOR
CHAT_NAME = f"tau RMS > {metrics.CHATTER_CUTOFF:g} Hz, 2-8 s"


def knee(fr):
    """The front point farthest from the chord between its ends, in log-log coordinates."""
    if len(fr) < 3:
        return fr[len(fr) // 2] if fr else None
    xy = np.log10([[p[ERR], p[CHAT]] for p in fr])
    a, b = xy[0], xy[-1]
    u, v = b - a, xy - a  # the 2-D cross product u x v, written out
    d = np.abs(u[0] * v[:, 1] - u[1] * v[:, 0]) / np.linalg.norm(u)
    return fr[int(np.argmax(d))]


def label(p):
    return ", ".join(f"{g} = {p[g]:.3g}" for g in sweep_grid.GAINS if g in p)


def failure_class(status):
    if status == "ok":
        return "ok"
    if status == "not tracked":
        return f"not tracked (an axis off by {metrics.TRACK_TOL:g} rad or more in the last {metrics.TRACK_WINDOW:g} s)"
    if "multiple of pi" in status or "singular" in status:
        return "failed: the Euler angles' singularity (beta crosses a multiple of pi)"
    return "failed: " + status.split(":", 2)[-1].strip()[:80]


def failure_time(status):
    m = re.search(r"at t = ([0-9.eE+-]+)", status)
    return float(m.group(1)) if m else math.nan


def failure_lines(rows):
    classes = {}
    for r in rows:
        classes.setdefault((r["law"], failure_class(r["status"])), []).append(r)
    out = ["| law | outcome | runs | gain points | failure times [s] |", "|---|---|---|---|---|"]
    for (law, cls), rs in sorted(classes.items(), key=lambda x: (list(COLORS).index(x[0][0]), x[0][1])):
        if cls == "ok":
            continue
        times = [failure_time(r["status"]) for r in rs if r["status"].startswith("failed")]
        times = [t for t in times if not math.isnan(t)]
        span = f"{min(times):.3f} to {max(times):.3f}" if times else "-"
        out.append(f"| {law} | {cls} | {len(rs)} | {len({int(r['point']) for r in rs})} | {span} |")
    return out


def rise_lines(pts):
    out = ["| law | paper's rise [s] | gain points within 10% | of them, least chattering: gains | error [rad] | "
           f"chattering ({CHAT_NAME}) [N.m] |", "|---|---|---|---|---|---|"]
    for law, paper in summary.PAPER_RISE.items():
        if not any(p["law"] == law for p in pts):
            continue
        match = [p for p in pts if p["law"] == law and abs(p["rise_time_mean"] - paper) <= 0.1 * paper]
        if match:
            b = min(match, key=lambda p: p[CHAT])
            out.append(f"| {law} | {paper:g} | {len(match)} | {label(b)} (rise {b['rise_time_mean']:.3f} s, scored on "
                       f"{100 * b['scored']:.0f}%) | {b[ERR]:.2e} | {b[CHAT]:.2e} |")
        else:
            finite = [p for p in pts if p["law"] == law and not math.isnan(p["rise_time_mean"])]
            if not finite:
                continue
            near = min(finite, key=lambda p: abs(p["rise_time_mean"] - paper))
            out.append(f"| {law} | {paper:g} | 0 (nearest: {near['rise_time_mean']:.3f} s at {label(near)}) | - | - | - |")
    return out


def robustness_lines(pts, held):
    hp = {(p["law"], p["point"]): p for p in points(held)} if held else {}
    out = ["| law | gain point | RMS e 2-8 s, band-limited [rad] | RMS e 2-8 s, held [rad] | scored, held |",
           "|---|---|---|---|---|"]
    for (law, i), h in hp.items():
        s = next(p for p in pts if p["law"] == law and p["point"] == i)
        what = "default" if s["default"] else "knee"
        out.append(f"| {law} | {what}: {label(s)} | {s[ERR]:.2e} ({s[ERR + '_p10']:.1e}-{s[ERR + '_p90']:.1e}) | "
                   f"{h[ERR]:.2e} ({h[ERR + '_p10']:.1e}-{h[ERR + '_p90']:.1e}) | {100 * h['scored']:.0f}% |")
    return out


def plot_fronts(pts, fronts, knees, path):
    fig, ax = plt.subplots(figsize=(9, 6.5))
    for law, color in COLORS.items():
        mine = [p for p in pts if p["law"] == law and p["tracked"] >= sweep_front.TRACK and math.isfinite(p[ERR])]
        if not mine:
            continue
        ax.scatter([p[ERR] for p in mine], [p[CHAT] for p in mine], s=10, color=color, alpha=0.3)
        fr = fronts[law]
        ax.plot([p[ERR] for p in fr], [p[CHAT] for p in fr], "-o", color=color, ms=4, label=f"{law} front")
        if knees[law]:
            ax.scatter([knees[law][ERR]], [knees[law][CHAT]], s=120, facecolors="none", edgecolors=color, lw=2)
        d = next((p for p in mine if p["default"]), None)
        if d:
            ax.scatter([d[ERR]], [d[CHAT]], marker="*", s=160, color=color, edgecolors="k", label=f"{law} default")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("RMS error 2-8 s, median over the plants [rad]")
    ax.set_ylabel(f"chattering: {CHAT_NAME}, median [N.m]")
    ax.set_title("Chattering vs error (band-limited disturbance): gain points, fronts, knees (circles)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)




def design_flags(rows, laws):
    """{(law, point): whether its design gain reaches its disturbance bound on every plant}."""
    out = {}
    for law in laws:
        t = sweep_compare.Table([r for r in rows if r["law"] == law])
        out.update({(law, p): bool(m) for p, m in zip(t.points, sweep_compare.meets(t, law))})
    return out


def floors(rows):
    """{(law, point): median floor over the point's plants}."""
    by = {}
    for r in rows:
        if not math.isnan(r["floor_rms"]):
            by.setdefault((r["law"], int(r["point"])), []).append(r["floor_rms"])
    return {k: float(np.median(v)) for k, v in by.items()}


def at_floor(p, fl):
    f = fl.get((p["law"], p["point"]), math.nan)
    return not math.isnan(f) and p[CHAT] <= AT_FLOOR * f


def rounds_lines(rounds, laws):
    out = ["| law | rounds | gain points | runs | front points | of them on the edge of the points run | "
           "hypervolume change, last round |", "|---|---|---|---|---|---|---|"]
    for law in laws:
        mine = [r for r in rounds if r["law"] == law]
        last = mine[-1]
        ch = f"{100 * last['change']:.2g}%" if last["change"] != "" else "-"
        out.append(f"| {law} | {len(mine)} | {last['points']} | {last['runs']} | {last['front_points']} | "
                   f"{last['on_edge']} | {ch} |")
    return out


def span(values, fmt="{:.2e}"):
    return f"{fmt.format(min(values))} to {fmt.format(max(values))}" if values else "-"


def front_lines(pts, fronts, knees, flags, fl):
    out = ["| law | tracked on 95% of the plants | front points' failure rate, max | error on the front, min-max "
           "[rad] | chattering on the front, min-max [N.m] | front points at the floor | front points meeting the disturbance bound | knee: gains, error, "
           "chattering | default: error, chattering |", "|---|---|---|---|---|---|---|---|---|"]
    for law, fr in fronts.items():
        mine = [p for p in pts if p["law"] == law]
        kn, d = knees[law], next(p for p in mine if p["default"])
        partly = "" if d["tracked"] == 1.0 else f" (tracked on {100 * d['tracked']:.0f}%)"
        rate = max(1 - p["tracked"] for p in fr) if fr else math.nan
        out.append(f"| {law} | {sum(p['tracked'] >= sweep_front.TRACK for p in mine)} of {len(mine)} | "
                   f"{100 * rate:.1f}% | {span([p[ERR] for p in fr])} | "
                   f"{span([p[CHAT] for p in fr])} | {sum(at_floor(p, fl) for p in fr)} of {len(fr)} | "
                   f"{sum(flags[law, p['point']] for p in fr)} of {len(fr)} | {label(kn)}, {kn[ERR]:.2e}, "
                   f"{kn[CHAT]:.2e} | {d[ERR]:.2e}, {d[CHAT]:.2e}{partly} |")
    return out


def bracket_label(c, side, gains):
    lo, hi, w = c["bracket_" + side]
    law = c["law_" + side]
    if lo == hi or w == 0.0:
        return f"{law} ({label(gains[law, lo])})"
    return f"{law} ({label(gains[law, lo])} .. {label(gains[law, hi])}, w = {w:.2f})"


def interval(lo, hi):
    return f"{lo:.3g}-{hi:.3g}" if not (math.isnan(lo) or math.isnan(hi)) else "-"


def interval_se(c, prefix):
    """An interval with the larger Monte-Carlo error of its two ends."""
    se = max(c.get(prefix + "_low_se", math.nan), c.get(prefix + "_high_se", math.nan))
    return interval(c[prefix + "_low"], c[prefix + "_high"]) + (f" (+-{se:.1g})" if math.isfinite(se) else "")


def verdict_text(c):
    """The verdict cell: what is resolved, or why not, with the test's Holm p."""
    if c["verdict"] == "resolved":
        what = (f"{c['less_chattering']} chatters less" if "side" in c
                else f"{c['law_a']} has less error and less chattering")
        return f"{what} (Holm p = {c['p_holm']:.2g})"
    return f"{c['verdict']}: {c['why']}"


def comparison_lines(block, gains, heldout):
    comp = block["rows"]
    out = ["| level [rad] | A | B | error A / B, selection [rad] | matched on the held-out plants: A | B | "
           "error A / B, held-out [rad] | chattering A/B, held-out median | fixed-choice 95% | with selection 95% | "
           "defined | error A/B | A wins / B wins | verdict |", "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for c in comp:
        m = c["held_match"]
        ma, mb = ((bracket_label({**c, "bracket_a": m[0]}, "a", gains), bracket_label({**c, "bracket_b": m[1]}, "b", gains))
                  if m else ("-", "-"))
        ratio = f"{c['median_ratio']:.3g}" if c["matched"] and not (c["floor_a"] or c["floor_b"]) else "-"
        out.append(f"| {c['level']:.3g} | {bracket_label(c, 'a', gains)} | {bracket_label(c, 'b', gains)} | "
                   f"{c['sel_error_a']:.3g} / {c['sel_error_b']:.3g} | {ma} | {mb} | "
                   f"{c['held_error_a']:.3g} / {c['held_error_b']:.3g} | {ratio} | {interval_se(c, 'ci')} | "
                   f"{interval_se(c, 'sel_ci')} | {100 * c['defined']:.1f}% (+-{100 * c['defined_se']:.1f}) | "
                   f"{c['error_ratio']:.3g} | {c['wins_a']} / {c['wins_b']} | {verdict_text(c)} |")
    n = sum(c["verdict"] == "resolved" for c in comp)
    u = sum(c["verdict"] == "undecided" for c in comp)
    nf = sum(c["floor_a"] or c["floor_b"] for c in comp)
    nm = sum(not c["matched"] and not (c["floor_a"] or c["floor_b"]) for c in comp)
    out += ["", f"- {n} of {len(comp)} comparisons resolve, {u} undecided, {len(comp) - n - u} not resolved ({nf} "
            f"because a point is at the floor, {nm} not at equal error on the held-out plants). {block['dropped']} "
            f"pairs of points at a common level were not listed: their selection median errors differ by more than "
            f"{100 * (sweep_compare.MATCH - 1):.0f}%."]
    gaps = [max(c["held_error_a"], c["held_error_b"]) / min(c["held_error_a"], c["held_error_b"]) for c in comp
            if c["matched"]]
    if gaps:
        out.append(f"- On the held-out plants the matched median errors differ by up to {100 * (max(gaps) - 1):.1f}% "
                   f"(median {100 * (float(np.median(gaps)) - 1):.1f}%); 'error A/B' is the median per-run error "
                   "ratio the chattering ratio comes with.")
    tested = {(d["law_a"], d["law_b"]) for d in block.get("dominance", [])}
    for a, b, sa, sb, top in block.get("apart", []):
        low = b if top == a else a
        where = "tested on the held-out plants below" if (top, low) in tested else "not evaluated on held-out plants"
        dominated = (f" On the selection plants {top}'s front dominates {low}'s (every point of {low}'s has one of "
                     f"{top}'s with no more median error and no more median chattering; {where}).") if top else ""
        out.append(f"- {a} and {b} are not compared: their fronts share no error level ({a} {sa[0]:.2e} to "
                   f"{sa[1]:.2e} rad, {b} {sb[0]:.2e} to {sb[1]:.2e} rad); these runs cannot put them at equal "
                   f"error.{dominated}")
    if block.get("without_front"):
        out.append(f"- No front here (no point tracked on 95% of the plants): {', '.join(block['without_front'])}.")
    return out + dominance_lines(block.get("dominance", []), gains)


def dominance_lines(doms, gains):
    """The dominances where fronts share no error level, on the held-out plants."""
    if not doms:
        return []
    out = ["", "Where two fronts share no error level and one dominates on the selection plants, the dominance on the "
           "held-out plants (dominance.py): A's point dominating B's point nearest to A's front in error; per "
           "run both ratios A/B, their medians and 95% intervals, fixed-choice and with the selection (resamples of "
           "the selection plants that re-derive both fronts and the pair; defined where the fronts still share no "
           "error level and A's still dominates). Resolved needs all four one-sided bootstrap p-values (their largest is the "
           "test's p) below the Holm threshold by the margin, and the defined share likewise.", "",
           "| A | B | error A / B, selection [rad] | chattering A / B, selection [N.m] | error A/B, held-out median | "
           "fixed-choice 95% | with selection 95% | chattering A/B, held-out median | fixed-choice 95% | "
           "with selection 95% | defined | runs A less of both / B less of both | verdict |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for d in doms:
        verdict = verdict_text(d)
        out.append(f"| {bracket_label(d, 'a', gains)} | {bracket_label(d, 'b', gains)} | "
                   f"{d['sel_error_a']:.3g} / {d['sel_error_b']:.3g} | {d['sel_chat_a']:.3g} / {d['sel_chat_b']:.3g} | "
                   f"{d['error_ratio']:.3g} | {interval(d['err_ci_low'], d['err_ci_high'])} | "
                   f"{interval(d['err_sel_ci_low'], d['err_sel_ci_high'])} | {d['median_ratio']:.3g} | "
                   f"{interval(d['ci_low'], d['ci_high'])} | {interval_se(d, 'sel_ci')} | "
                   f"{100 * d['defined']:.1f}% (+-{100 * d['defined_se']:.1f}) | {d['wins_a']} / {d['wins_b']} | {verdict} |")
    won = [d for d in doms if d["resolved"]]
    tops = {}
    for d in won:
        tops.setdefault(d["law_a"], []).append(d["law_b"])
    said = "; ".join(f"{a} over {', '.join(bs)}" for a, bs in tops.items()) if won else "none"
    out += ["", f"- Dominance resolved on the held-out plants (less error and less chattering, all four intervals "
            f"below 1, Holm p below {sweep_verdict.ALPHA:g} by {sweep_verdict.MARGIN:g} Monte-Carlo errors): {said} "
            f"({len(won)} of {len(doms)} tested; {sum(d['verdict'] == 'undecided' for d in doms)} undecided)."]
    return out


def conditioning_lines(rows):
    """Per law: runs by outcome and condition."""
    out = ["| law | runs | tracked and well-conditioned (scored) | not tracked | failed | tracked, ill-conditioned | "
           "tracked, near-singular | largest probe spread of a scored run |", "|---|---|---|---|---|---|---|---|"]
    for law in COLORS:
        mine = [r for r in rows if r["law"] == law]
        if not mine:
            continue
        sc = [r for r in mine if r["status"] == "ok" and r["condition"] == "well-conditioned"]
        out.append(f"| {law} | {len(mine)} | {len(sc)} | {sum(r['status'] == 'not tracked' for r in mine)} | "
                   f"{sum(r['status'].startswith('failed') for r in mine)} | "
                   f"{sum(r['condition'] == 'ill-conditioned' for r in mine)} | "
                   f"{sum(r['condition'] == 'near-singular' for r in mine)} | "
                   f"{max((r['probe_spread'] for r in sc), default=0):.2g} |")
    out += ["", "- A run that did not track (not tracked, or failed) is not scored whatever its probe would say, "
            "so it is not probed: the conditioning columns count the runs that tracked."]
    return out


def mechanism_lines(rows, kb_limit, step):
    from smcstudy.core import conditioning
    from smcstudy.sweep import mechanism as mech
    beta0 = cosim.start_values("SphericalMotor")["q0[2]"]
    target = cosim.start_values("SMC")["step_target[2]"]
    out = ["| law | linear gain | outcome | bound at | runs | predicted and seen | predicted only | seen only | "
           "neither | AUC of h k / (2 lambda_min) |", "|---|---|---|---|---|---|---|---|---|---|"]
    cases = [("PDParallelSMC", "failed", "start", mech.failures(rows, beta0, step)),
             ("SaturationSMC", f"chattering above {AT_FLOOR:g}x the floor", "start",
              mech.chattering(rows, beta0, AT_FLOOR, step)),
             ("SaturationSMC", f"chattering above {AT_FLOOR:g}x the floor", "target",
              mech.chattering(rows, target, AT_FLOOR, step))]
    for law, what, where, c in cases:
        if not c["runs"]:
            continue
        out.append(f"| {law} | {mech.NAME[law]} | {what} | {where} (beta = {beta0 if where == 'start' else target:.4g}) "
                   f"| {c['runs']} | {c['both']} | {c['predicted_only']} | {c['observed_only']} | {c['neither']} | "
                   f"{c['auc']:.3f} |")
    out += ["", f"- The sampled-data bound at the start for the least inertia among the plants: Kb < {kb_limit:.3g} "
            "(refinement does not extend Kb past it).",
            f"- A run is near-singular where |sin beta| falls below {conditioning.SINGULAR_SIN:g}, and ill-conditioned "
            f"where beta's start moved by one ulp moves a metric by more than {conditioning.PROBE_TOL:g} relative "
            "(or changes the outcome): neither is scored."]
    return out


def scan_lines(rows, defaults, step):
    scan = sweep_grid.scan_points("PDParallelSMC", defaults)
    if not scan:
        return []
    from smcstudy.sweep import mechanism as mech
    beta0 = cosim.start_values("SphericalMotor")["q0[2]"]
    by = {}
    for r in rows:
        if r["law"] == "PDParallelSMC" and {"Ka": r["Ka"], "Kb": r["Kb"]} in scan:
            by.setdefault(r["Kb"], []).append(r)
    kbs = sorted(by)
    if not kbs:
        return []
    cells = [f"{kb:.3g}: {sum(r['status'].startswith('failed') for r in by[kb])} failed, "
             f"{sum(mech.ratio(r, 'PDParallelSMC', beta0, step) > 1 for r in by[kb])} predicted" for kb in kbs]
    return [f"PDParallelSMC's Kb scan at its default Ka = {scan[0]['Ka']:g} on the same {len(by[kbs[0]])} plants "
            "(runs that failed, and runs the sampled-data bound at the start predicts unstable, per Kb): "
            + "; ".join(cells) + "."]


def write_csv(rows, keys, path):
    """A CSV file any reader parses: the csv module's quoting, floats at 5 digits."""
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(keys)
        for r in rows:
            w.writerow([metrics.resolved(r.get(k, "")) for k in keys])


def comparison_csv(comps, gains, path):
    keys = ["set", "level", "position", "law_a", "gains_a", "law_b", "gains_b", "floor_a", "floor_b", "sel_error_a",
            "sel_error_b", "held_error_a",
            "held_error_b", "matched", "matched_a", "matched_b", "median_ratio", "error_ratio", "ci_low", "ci_low_se",
            "ci_high", "ci_high_se", "sel_ci_low", "sel_ci_low_se", "sel_ci_high", "sel_ci_high_se", "fixed_defined",
            "defined", "defined_se", "p", "p_se", "p_holm", "p_holm_se", "runs", "scored_runs", "wins_a", "wins_b",
            "verdict", "why", "resolved", "less_chattering"]
    rows = []
    for key, block in comps.items():
        for c in block["rows"]:
            m = c["held_match"]
            rows.append({**c, "set": key, "gains_a": bracket_label(c, "a", gains), "gains_b": bracket_label(c, "b", gains),
                         "matched_a": bracket_label({**c, "bracket_a": m[0]}, "a", gains) if m else "",
                         "matched_b": bracket_label({**c, "bracket_b": m[1]}, "b", gains) if m else ""})
    write_csv(rows, keys, path)


def dominance_csv(comps, gains, path):
    keys = ["set", "law_a", "gains_a", "law_b", "gains_b", "floor_a", "floor_b", "sel_error_a", "sel_error_b",
            "sel_chat_a", "sel_chat_b", "held_error_a", "held_error_b", "error_ratio", "err_ci_low", "err_ci_high",
            "err_sel_ci_low", "err_sel_ci_high", "median_ratio", "ci_low", "ci_high", "sel_ci_low", "sel_ci_low_se",
            "sel_ci_high", "sel_ci_high_se", "defined", "defined_se", "p", "p_se", "p_holm", "p_holm_se", "runs",
            "scored_runs", "wins_a", "wins_b", "verdict", "why", "resolved"]
    rows = [{**d, "set": key, "gains_a": bracket_label(d, "a", gains), "gains_b": bracket_label(d, "b", gains)}
            for key, block in comps.items() for d in block.get("dominance", [])]
    write_csv(rows, keys, path)


def plot_ratios(comps, path):
    rows = [(k, c) for k, b in comps.items() for c in b["rows"]]
    fig, ax = plt.subplots(figsize=(10, 0.4 * max(len(rows), 4) + 1.5))
    for i, (k, c) in enumerate(rows):
        color = "k" if c["resolved"] else "0.6"
        m = c["median_ratio"]
        ax.errorbar([m], [i - 0.12], xerr=[[m - c["ci_low"]], [c["ci_high"] - m]], fmt="o", color=color, ms=4)
        if not math.isnan(c["sel_ci_low"]):
            ax.errorbar([m], [i + 0.12], xerr=[[max(m - c["sel_ci_low"], 0)], [max(c["sel_ci_high"] - m, 0)]],
                        fmt="s", color=color, ms=3, alpha=0.6)
    ax.axvline(1.0, color="r", lw=0.8)
    ax.set_yticks(range(len(rows)), [f"{k}: {c['level']:.2e}: {c['law_a']} / {c['law_b']}" for k, c in rows],
                  fontsize=7)
    ax.set_xscale("log")
    ax.set_xlabel("held-out chattering ratio A/B: median; circles the fixed-choice 95% interval, squares with the "
                  "selection (grey: not resolved)", fontsize=8)
    ax.invert_yaxis()
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_robustness(rows, held, path):
    """Per law, its default and knee points: the spread over the plants of the RMS error
    2-8 s (scored runs), under the band-limited disturbance and under the held one."""
    groups = {}
    for r in held:
        if sweep_front.scored(r):
            groups.setdefault((r["law"], int(r["point"])), {"held": [], "band": [], "default": r["default"]})
            groups[r["law"], int(r["point"])]["held"].append(r[ERR])
    for r in rows:
        k = (r["law"], int(r["point"]))
        if k in groups and sweep_front.scored(r):
            groups[k]["band"].append(r[ERR])
    keys = sorted(groups, key=lambda k: (list(COLORS).index(k[0]), not groups[k]["default"]))
    fig, ax = plt.subplots(figsize=(11, 5))
    for i, k in enumerate(keys):
        for j, (kind, shade) in enumerate((("band", 0.35), ("held", 0.8))):
            v = groups[k][kind]
            if v:
                b = ax.boxplot([v], positions=[3 * i + j], widths=0.8, patch_artist=True, showfliers=True)
                b["boxes"][0].set_facecolor(COLORS[k[0]])
                b["boxes"][0].set_alpha(shade)
    ax.set_xticks([3 * i + 0.5 for i in range(len(keys))],
                  [f"{k[0]}\n{'default' if groups[k]['default'] else 'knee'}" for k in keys], fontsize=8)
    ax.set_yscale("log")
    ax.set_ylabel("RMS error 2-8 s over the plants [rad]")
    ax.set_title("Robustness: error over the selection plants, band-limited (light) and held (dark) disturbance")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def write(result, out_dir, say=print):
    rows = result["rows"]
    pts = points(rows)
    laws = [law for law in COLORS if any(p["law"] == law for p in pts)]
    fronts = {law: front([p for p in pts if p["law"] == law]) for law in laws}
    fronts = {law: fr for law, fr in fronts.items() if fr}
    knees = {law: knee(fronts.get(law, [])) for law in laws}
    flags, fl = design_flags(rows, laws), floors(rows)
    on_front = {(law, p["point"]) for law, fr in fronts.items() for p in fr}
    for p in pts:
        k = (p["law"], p["point"])
        p.update({"meets_disturbance_bound": flags[k], "floor_rms": fl.get(k, math.nan),
                  "at_floor": at_floor(p, fl), "on_front": k in on_front})
    keys = ["law", "point", "default", "runs", "tracked", "scored", "failed", "ill_conditioned", "near_singular",
            "on_front", "meets_disturbance_bound", "at_floor", "floor_rms"] + sweep_grid.GAINS + \
        [k + s for k in SUMMARIZED for s in ("", "_p10", "_p90")]
    write_csv(pts, keys, out_dir / "points.csv")
    gains = {(p["law"], p["point"]): p for p in pts}
    comparison_csv(result["comparisons"], gains, out_dir / "comparison.csv")
    dominance_csv(result["comparisons"], gains, out_dir / "dominance.csv")
    plot_fronts(pts, fronts, knees, out_dir / "fronts.png")
    plot_ratios(result["comparisons"], out_dir / "ratios.png")
    plot_robustness(rows, result["held"], out_dir / "robustness.png")
    said = lines(result, pts, fronts, knees, laws, flags, fl, gains)
    (out_dir / "summary.md").write_text("# Chattering vs error: the gain sweep\n\n" + "\n".join(said) + "\n")
    say(f"  sweep report: {out_dir / 'summary.md'}, fronts.png, ratios.png, robustness.png, points.csv, "
        "comparison.csv, dominance.csv")
    return said


def folder(out):
    """The report's folder as the repository names it (results/sweep by default)."""
    try:
        return str(pathlib.Path(out).resolve().relative_to(cosim.ROOT)) if out else "results/sweep"
    except ValueError:
        return str(out)


def lines(result, pts, fronts, knees, laws, flags, fl, gains):
    rows, held, ho = result["rows"], result["held"], result["heldout"]
    n_sc = sum(r["status"] == "ok" and r["condition"] == "well-conditioned" for r in rows)
    changed = drive_variant.phrase(result.get("actuator") or {})
    at = (f"the Actuator at {changed}, otherwise the Actuator and the Sensor at their defaults"
          if changed else "the Actuator and the Sensor at their defaults")
    drive = (f" with the drive ({at}, docs/spec.md section 6, between "
             "controller and plant; chattering and error of the applied torque)") if result.get("drive") else ""
    where = folder(result.get("out"))
    out = [f"{len(rows)} closed loops ({cosim.STOP:g} s at {result.get('step', cosim.STEP) * 1e3:g} ms){drive}, each that tracked with its "
           f"conditioning probe, for the fronts: each gain point on the same {result['mc']} selection plants (Ia, Ic uniform within "
           f"+-{100 * sweep_grid.SPREAD:g}% of nominal, a disturbance of std uniform in [0, {sweep_grid.DIST_MAX:g}] N.m "
           f"band-limited to {cosim.BAND_LIMITED['disturbance_bandwidth']:g} Hz, a seed each); {len(ho)} on "
           f"{result['heldout_plants']} held-out plants (another seed, {sweep_grid.HELDOUT_SEEDS} disturbance seeds "
           f"each) for the comparisons; {len(held)} under the held disturbance. {n_sc} of the {len(rows)} front runs "
           "are scored (tracked the step: every axis within "
           f"{metrics.TRACK_TOL:g} rad over the last {metrics.TRACK_WINDOW:g} s; and well-conditioned). Per gain point "
           f"the median over its plants, a run that did not track counting as the worst value (infinite error and "
           f"chattering) and an ill-conditioned one left out; a point is on a front only if it tracked on at least "
           f"{100 * sweep_front.TRACK:g}% of its plants (its failure rate shown). Files: "
           f"`{where}/runs.csv`, `points.csv`, `comparison.csv`, `dominance.csv`, `rounds.csv`; figures `fronts.png`, `ratios.png`, "
           "`robustness.png`.",
           "", f"Rounds: every law spends exactly {result['budget']} gain points ({result['budget'] * result['mc']} runs) "
           f"over {len({r['round'] for r in result['rounds']})} rounds; after each round it adds its share of what is "
           "left: first one step past the points run where a front point sits on their edge, then the log-space "
           "midpoints of neighbouring front points, then midpoints towards the nearest other points. The hypervolume "
           f"(log error x log chattering) is taken up to {sweep_front.HV_MARGIN:g} decade beyond the law's first "
           "front.", ""]
    out += rounds_lines(result["rounds"], laws)
    out += [""] + front_lines(pts, fronts, knees, flags, fl)
    out += ["", f"- At the floor: a point's median chattering within {AT_FLOOR:g}x of the median floor of its plants "
            "(the chattering figure of the torque that only cancels the disturbance, filtered over the whole record "
            "and cut to 2-8 s): such a point is not told apart from a law that adds no chattering, and its ratios "
            "measure the floor, not the law.",
            "- Meeting the disturbance bound: the switching gain (K, or Ka) at or above max |tau_dist| on every plant "
            "of the point, for SuperTwistingSMC Levant's sufficient condition on every plant: k2 > C and k1^2 >= "
            "4 C J (k2 + C) / (k2 - C), C = max |d tau_dist / dt| and J the plant's largest inertia at the target "
            "(a sliding-mode design); below it the law is not shown to reject the disturbance by sliding."]
    for key, title in (("all", "all scored points"), ("design", "only points meeting the disturbance bound")):
        out += ["", f"### Comparisons at equal error, {title}", ""]
        if key == "all":
            out += [f"Chosen on the selection plants: for each pair of laws up to {sweep_compare.LEVELS_PER_PAIR} "
                    "common error levels inside both fronts; at a level each law's point interpolated along its front "
                    "(between the bracketing front points, weight w of the upper, geometrically per plant). Evaluated "
                    f"on the held-out plants: per run the chattering ratio, its median, the fixed-choice interval "
                    f"({sweep_compare.BOOTSTRAP} cluster resamples of the held-out plants) and the interval with the "
                    f"selection ({sweep_compare.SELECTION_BOOTSTRAP} resamples that also redraw the selection plants "
                    "and re-derive the fronts and the points at the same position in their shared error span; "
                    "defined: the share of resamples whose fronts still share a span there, with points that ran "
                    "on the held-out plants, which are those that at least "
                    f"{100 * sweep_compare.MIN_SHARE:g}% of a comparison's resamples use, and the chosen points' "
                    "front neighbours). On the held-out plants both points are matched again: each re-interpolated "
                    "along its law's held-out front at the geometric mean of their held-out median errors, in every "
                    "resample too; a ratio is given only where the matched errors are within "
                    f"{100 * (sweep_compare.MATCH - 1):.0f}%. A held-out run that did not track counts against its "
                    "law (infinite error and chattering: a ratio against it favours the other law; two failures "
                    "tie); an ill-conditioned one is left out. Each test's p is twice the larger one-sided bootstrap "
                    "p of its side over the two bootstraps; the report's tests (comparisons and dominances, both "
                    f"sets) are one family, Holm-corrected at {sweep_verdict.ALPHA:g}. Resolved needs the Holm p "
                    f"below {sweep_verdict.ALPHA:g} and the defined share at or above "
                    f"{100 * sweep_compare.DEFINED:g}%, each by {sweep_verdict.MARGIN:g} Monte-Carlo standard errors "
                    f"(binomial, over B = {sweep_compare.BOOTSTRAP} resamples each); within them it is undecided. "
                    "The intervals' ends carry their Monte-Carlo error (order statistics).", ""]
        out += comparison_lines(result["comparisons"][key], gains, result["heldout_plants"])
    out += ["", "### Outcomes and conditioning", ""] + conditioning_lines(rows + ho)
    out += [""] + failure_lines(rows + held + ho)
    out += ["", "### The sampled-data bound", ""] + mechanism_lines(rows, result["kb_limit"], result.get("step", cosim.STEP))
    out += [""] + scan_lines(rows, cosim.start_values("PDParallelSMC"), result.get("step", cosim.STEP))
    out += ["", "### The paper's rise times", "",
            "Gain points whose median rise (10-90%, mean of the axes) is within 10% of the paper's:", ""] + rise_lines(pts)
    out += ["", "### Robustness: the held disturbance", "",
            "The default and knee points of each law on the selection plants with the held disturbance of the study's uncertain scenario "
            "(median and 10-90% over the scored runs; the whole spread per law in `robustness.png`):", ""] \
        + robustness_lines(pts, held)
    return out
