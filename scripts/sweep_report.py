"""The gain sweep's report: per gain point the mean and spread over the Monte-Carlo plants,
each law's Pareto front of chattering against error, its knee, the figures and the
summary's section, all from results/sweep/runs.csv.

Error: RMS error 2-8 s; chattering: torque total variation (TV). A gain point is on the
front only if it tracked the step on every Monte-Carlo plant."""

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import cosim  # noqa: E402
import sweep_grid  # noqa: E402

ERR, TV, HF = "rms_error_late", "chattering_tv", "hf_torque_rms"
COLORS = {"SMC": "tab:red", "SaturationSMC": "tab:blue", "PDParallelSMC": "tab:green", "FuzzySMC": "tab:purple"}
LEVELS = 4  # error levels at which the laws are compared


def points(rows):
    """One dict per (law, point): gains, mean/p10/p90 of the metrics, tracked fraction."""
    groups = {}
    for r in rows:
        groups.setdefault((r["law"], int(r["point"])), []).append(r)
    out = []
    for (law, p), rs in sorted(groups.items()):
        ok = [r for r in rs if r["status"] == "ok"]
        d = {"law": law, "point": p, "default": rs[0]["default"], "runs": len(rs),
             "tracked": len(ok) / len(rs), "failed": sum(r["status"].startswith("failed") for r in rs),
             **{g: rs[0][g] for g in sweep_grid.GAINS if not math.isnan(rs[0][g])}}
        for k in (ERR, TV, HF, "peak_torque", "rise_time_mean"):
            v = np.array([r[k] for r in rs if not math.isnan(r[k])])
            d[k] = float(v.mean()) if len(v) else math.nan
            d[k + "_p10"], d[k + "_p90"] = (float(np.percentile(v, 10)), float(np.percentile(v, 90))) \
                if len(v) else (math.nan, math.nan)
        out.append(d)
    return out


def front(pts):
    """The non-dominated points (lower error and lower TV) among those tracked on every
    plant, by increasing error."""
    cand = sorted((p for p in pts if p["tracked"] == 1.0), key=lambda p: (p[ERR], p[TV]))
    out, best_tv = [], math.inf
    for p in cand:
        if p[TV] < best_tv:
            out.append(p)
            best_tv = p[TV]
    return out


def knee(fr):
    """The front point farthest from the chord between its ends, in log-log coordinates."""
    if len(fr) < 3:
        return fr[len(fr) // 2] if fr else None
    xy = np.log10([[p[ERR], p[TV]] for p in fr])
    a, b = xy[0], xy[-1]
    d = np.abs(np.cross(b - a, xy - a)) / np.linalg.norm(b - a)
    return fr[int(np.argmax(d))]


def label(p):
    return ", ".join(f"{g} = {p[g]:.3g}" for g in sweep_grid.GAINS if g in p)


def plot_fronts(pts, fronts, knees, path):
    fig, ax = plt.subplots(1, 2, figsize=(14, 6))
    for k, (key, name) in enumerate([(TV, "torque total variation [N.m/s]"), (HF, "torque RMS > 50 Hz [N.m]")]):
        a = ax[k]
        for law, color in COLORS.items():
            mine = [p for p in pts if p["law"] == law and p["tracked"] == 1.0]
            if not mine:
                continue
            a.scatter([p[ERR] for p in mine], [p[key] for p in mine], s=10, color=color, alpha=0.3)
            if k == 0:
                fr = fronts[law]
                a.plot([p[ERR] for p in fr], [p[TV] for p in fr], "-o", color=color, ms=4, label=f"{law} front")
                if knees[law]:
                    a.scatter([knees[law][ERR]], [knees[law][TV]], s=120, facecolors="none", edgecolors=color, lw=2)
            d = next((p for p in pts if p["law"] == law and p["default"]), None)
            if d and d["tracked"] == 1.0:
                a.scatter([d[ERR]], [d[key]], marker="*", s=160, color=color, edgecolors="k",
                          label=f"{law} default gains" if k == 0 else None)
        a.set_xscale("log")
        a.set_yscale("log")
        a.set_xlabel("RMS error 2-8 s, mean over the Monte-Carlo plants [rad]")
        a.set_ylabel(name + ", mean")
    ax[0].legend(fontsize=8)
    ax[0].set_title("Chattering vs error: gain points, each law's Pareto front, knee (circle)")
    ax[1].set_title("High-frequency torque vs error (same gain points)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def plot_robustness(rows, pts, knees, path):
    """Distributions across the Monte-Carlo plants at the default gains and at the knee."""
    fig, ax = plt.subplots(1, 2, figsize=(14, 5.5))
    laws = [law for law in COLORS if knees.get(law)]
    for k, (key, name) in enumerate([(ERR, "RMS error 2-8 s [rad]"), (TV, "torque total variation [N.m/s]")]):
        data, names, colors = [], [], []
        for law in laws:
            d = next(p for p in pts if p["law"] == law and p["default"])
            for which, p in (("default", d), ("knee", knees[law])):
                v = [r[key] for r in rows if r["law"] == law and int(r["point"]) == p["point"] and not math.isnan(r[key])]
                data.append(v)
                names.append(f"{law}\n{which}")
                colors.append(COLORS[law])
        bp = ax[k].boxplot(data, tick_labels=names, patch_artist=True, whis=(5, 95))
        for patch, c in zip(bp["boxes"], colors):
            patch.set_facecolor(c)
            patch.set_alpha(0.4)
        ax[k].set_yscale("log")
        ax[k].set_ylabel(name)
        ax[k].tick_params(axis="x", labelsize=7)
    fig.suptitle("Across the Monte-Carlo plants (Ia, Ic +-30%, disturbance std 0-0.3 N.m): boxes 25-75%, whiskers 5-95%")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def levels(fronts):
    """Error levels log-spaced over the span of all fronts (inner points): at each, a law
    competes with its least chattering front point at or below that error, if it has one."""
    lo = min(fr[0][ERR] for fr in fronts.values())
    hi = max(fr[-1][ERR] for fr in fronts.values())
    return [float(x) for x in np.geomspace(lo, hi, LEVELS + 2)[1:-1]] if lo < hi else []


def least_chattering(fr, level):
    ok = [p for p in fr if p[ERR] <= level]
    return min(ok, key=lambda p: p[TV]) if ok else None


def write_table(pts, path):
    keys = ["law", "point", "default", "runs", "tracked", "failed"] + sweep_grid.GAINS + \
        [k + s for k in (ERR, TV, HF, "peak_torque", "rise_time_mean") for s in ("", "_p10", "_p90")]
    with open(path, "w") as f:
        f.write(",".join(keys) + "\n")
        for p in pts:
            f.write(",".join(str(p.get(k, "")) for k in keys) + "\n")


def lines(rows, pts, fronts, knees):
    n_ok = sum(r["status"] == "ok" for r in rows)
    failed = [r for r in rows if r["status"].startswith("failed")]
    laws = [law for law in COLORS if fronts.get(law)]
    out = [f"{len(rows)} closed loops ({cosim.STOP:g} s at {cosim.STEP * 1e3:g} ms): {len(pts)} gain points x "
           f"{len({int(r['mc']) for r in rows})} Monte-Carlo plants (Ia, Ic uniform within +-{100 * sweep_grid.SPREAD:g}% "
           f"of nominal, disturbance std uniform in [0, {sweep_grid.DIST_MAX:g}] N.m, a disturbance seed each; the same "
           f"plants for every point). {n_ok} tracked the step (every axis within {0.05:g} rad of the target at the end), "
           f"{len(rows) - n_ok - len(failed)} did not, {len(failed)} failed. Every run: `results/sweep/runs.csv`; per "
           "gain point: `results/sweep/points.csv`; figures `results/sweep/fronts.png`, `results/sweep/robustness.png`.", ""]
    out += ["| law | gain points | tracked on every plant | error range on the front [rad] | TV range on the front [N.m/s] | "
            "knee | knee: error, TV | default: error, TV |", "|---|---|---|---|---|---|---|---|"]
    for law in laws:
        mine = [p for p in pts if p["law"] == law]
        fr, kn = fronts[law], knees[law]
        d = next(p for p in mine if p["default"])
        partly = "" if d["tracked"] == 1.0 else f" (tracked on {100 * d['tracked']:.0f}%)"
        out.append(f"| {law} | {len(mine)} | {sum(p['tracked'] == 1.0 for p in mine)} | {fr[0][ERR]:.2e} to {fr[-1][ERR]:.2e} | "
                   f"{fr[-1][TV]:.3g} to {fr[0][TV]:.3g} | {label(kn)} | {kn[ERR]:.2e}, {kn[TV]:.3g} | "
                   f"{d[ERR]:.2e}, {d[TV]:.3g}{partly} |")
    lv = levels({law: fronts[law] for law in laws})
    out.append("")
    if not lv:
        out.append("- The laws' fronts share no error range: no comparison at equal error.")
        return out
    out += ["Least chattering (mean TV [N.m/s]) each law reaches with a mean error at or below the level, among its "
            "gain points tracked on every plant (- : none is that accurate):", "",
            "| error level [rad] | " + " | ".join(laws) + " | least |", "|---|" + "---|" * (len(laws) + 1)]
    ranks = []
    for e in lv:
        best = {law: least_chattering(fronts[law], e) for law in laws}
        able = sorted((law for law in laws if best[law]), key=lambda law: best[law][TV])
        ranks.append((e, able, best))
        out.append(f"| {e:.2e} | " + " | ".join(f"{best[law][TV]:.3g} ({label(best[law])})" if best[law] else "-"
                                              for law in laws) + f" | {able[0]} |")
    out.append("")
    for e, able, best in ranks:
        win = able[0]
        out.append(f"- At error <= {e:.2e} rad, {win} chatters least ({best[win][TV]:.3g} N.m/s)"
                   + ("; then " + ", ".join(f"{law} {best[law][TV] / best[win][TV]:.3g}x" for law in able[1:])
                      if len(able) > 1 else "")
                   + (f"; {', '.join(law for law in laws if not best[law])} cannot reach it" if len(able) < len(laws)
                      else "") + ".")
    winners = [able[0] for _, able, _ in ranks]
    smc_first = any(w == "SMC" for w in winners)
    out.append("- Paper: the attenuation methods chatter less than SMC, and fuzzy tracks best under uncertainty. "
               "Measured at equal error over these plants: SMC is "
               + ("the least chattering law at some level" if smc_first else "never the least chattering law")
               + "; " + ("the same law chatters least at every level: " + winners[0] if len(set(winners)) == 1
                         else "the least chattering law changes with the level: " + ", ".join(winners))
               + f"; the smallest mean error on any front is {min(fronts[law][0][ERR] for law in laws):.2e} rad "
               f"({min(laws, key=lambda law: fronts[law][0][ERR])}).")
    return out


def write(rows, out_dir, say=print):
    pts = points(rows)
    laws = sorted({p["law"] for p in pts}, key=list(COLORS).index)
    fronts = {law: front([p for p in pts if p["law"] == law]) for law in laws}
    knees = {law: knee(fronts[law]) for law in laws}
    write_table(pts, out_dir / "points.csv")
    plot_fronts(pts, fronts, knees, out_dir / "fronts.png")
    plot_robustness(rows, pts, knees, out_dir / "robustness.png")
    said = lines(rows, pts, fronts, knees)
    (out_dir / "summary.md").write_text("# Chattering vs error: the gain sweep\n\n" + "\n".join(said) + "\n")
    say(f"  sweep report: {out_dir / 'summary.md'}, fronts.png, robustness.png, points.csv")
    return said
