"""results/summary.md and the README's study block, written from the study's numbers.

Every number below comes from a run of the study or from the FMUs' own start values, and
every explanatory sentence is emitted only when the numbers it rests on say so."""

import math
import re

import numpy as np
from fmpy import read_model_description

from smcstudy.study import computed_torque
from smcstudy.study import drive_answer
from smcstudy.core import cosim
from smcstudy.core import metrics
from smcstudy.reports import readme

LATE = f"RMS e {metrics.STEP_WINDOW:g}-{cosim.STOP:g} s"
# |S| below this fraction of |S(0)| counts as on the sliding surface: wider than the
# band the sampled switching chatters in (about K h / H per step).
SURFACE_TOL = 0.05
# A law on the surface for at least this share of its rise rises as the surface does.
ON_SURFACE = 0.75
# The paper's claims, to set against what the FMUs show.
PAPER_RISE = {"FuzzySMC": 0.47, "PDParallelSMC": 0.55, "SaturationSMC": 3.14}


def axes(values, name):
    """The three values name[1..3]; one number if they are equal."""
    v = [values[f"{name}[{i}]"] for i in (1, 2, 3)]
    return f"{v[0]:g}" if len(set(v)) == 1 else "(" + ", ".join(f"{x:g}" for x in v) + ")"


def surface_during_rise(r, target):
    """Mean over the axes of the fraction of the 10-90% rise spent with |S| < SURFACE_TOL
    |S(0)|, and the latest axis' first time there."""
    t, q, s = r["time"], r["q"], r["S"]
    fractions, reached = [], []
    for i in range(3):
        f = (q[:, i] - q[0, i]) / (target[i] - q[0, i])
        k10, k90 = np.argmax(f >= 0.1), np.argmax(f >= 0.9)
        on = np.abs(s[:, i]) < SURFACE_TOL * abs(s[0, i])
        fractions.append(float(np.mean(on[k10:k90 + 1])))
        reached.append(float(t[np.argmax(on)]) if on.any() else float("nan"))
    return float(np.mean(fractions)), float(np.max(reached))


def pick(table, c, s, key):
    return next(r[key] for r in table if r["controller"] == c and r["scenario"] == s)


def monotone(values):
    d = np.diff(values)
    return "rises" if np.all(d > 0) else "falls" if np.all(d < 0) else "is not monotonic"


def header():
    plant = cosim.start_values("SphericalMotor")
    ctrl = cosim.start_values("SMC")
    q0 = [plant[f"q0[{i}]"] for i in (1, 2, 3)]
    target = [ctrl[f"step_target[{i}]"] for i in (1, 2, 3)]
    unc = cosim.SCENARIOS["uncertain"]
    band = cosim.BAND_LIMITED["disturbance_bandwidth"]
    ia, ic = plant["Ia"], plant["Ic"]
    return (f"{cosim.STOP:g} s at {cosim.STEP * 1e3:g} ms, a step from q0 = ({', '.join(f'{x:.4g}' for x in q0)}) rad "
            f"to ({', '.join(f'{x:.4g}' for x in target)}) rad at t = {ctrl['step_time']:g} s; scenarios: nominal "
            f"(Ia = {ia:g}, Ic = {ic:g} kg.m^2) and uncertain (Ia = {unc['Ia']:g} ({100 * (unc['Ia'] / ia - 1):+.0f}%), "
            f"Ic = {unc['Ic']:g} ({100 * (unc['Ic'] / ic - 1):+.0f}%), a disturbance of std "
            f"{unc['disturbance_std']:g} N.m held {plant['disturbance_hold']:g} s: the project's reading of the paper's "
            f"\"band limited white noise with 30% amplitude\") and uncertain_smooth "
            f"(the same inertias, a disturbance of the same std band-limited to {band:g} Hz); the Gauss-Seidel loop, "
            "in each law's container FMU stepped in compiled code (bit for bit the fmpy master's). "
            f"Chattering (torque content above {metrics.CHATTER_CUTOFF:g} Hz) is compared in "
            f"{' and '.join(cosim.CHATTER_SCENARIOS)}, where the torque the task needs is smooth.")


def rise_claims(runs, table, target, fuzzy_eq):
    C = cosim.CONTROLLERS
    lam = cosim.start_values("SMC")["lambda[1]"]
    rise = {c: pick(table, c, "nominal", "rise_time_mean") for c in C}
    surf = {c: surface_during_rise(runs[c, "nominal"], target) for c in C}
    order = sorted(C, key=lambda c: rise[c])
    paper = sorted(PAPER_RISE, key=PAPER_RISE.get)
    measured = sorted(PAPER_RISE, key=lambda c: rise[c])
    lines = ["- **Rise time.** Paper: fuzzy 0.47 s < PD-parallel 0.55 s < saturation 3.14 s. Measured "
             "(nominal, mean of the axes): " + " < ".join(f"{c} {rise[c]:.3f} s" for c in order) +
             f". Order of the paper's three: {' < '.join(measured)}. "
             f"{'Agrees' if measured == paper else 'Disagrees'}."]
    on = [c for c in C if surf[c][0] >= ON_SURFACE]
    off = [c for c in C if surf[c][0] < ON_SURFACE]
    predicted = math.log(9) / lam
    if on:
        spread = max(abs(rise[c] - predicted) for c in on)
        lines.append(f"  On the sliding surface S = 0 the error decays as e' = -lambda e (lambda = {lam:g} 1/s, the "
                     f"FMUs' start value): a 10-90% rise of ln(9)/lambda = {predicted:.3f} s. "
                     + ", ".join(f"{c} is on the surface (|S| < {100 * SURFACE_TOL:g}% of |S(0)|) for {100 * surf[c][0]:.0f}% "
                                 f"of its rise, reached by t = {surf[c][1]:.3f} s" for c in on)
                     + f"; their rise times lie within {spread:.3f} s of ln(9)/lambda.")
    fz = cosim.start_values("FuzzySMC")
    for c in off:
        what = f" (use_equivalent = {fz['use_equivalent']:g})" if c == "FuzzySMC" else ""
        text = (f"  {c} is on the surface for only {100 * surf[c][0]:.0f}% of its rise{what}, so its rise time "
                f"{rise[c]:.3f} s is not that of the surface ({rise[c] - predicted:+.3f} s from ln(9)/lambda).")
        if c == "FuzzySMC" and fuzzy_eq:
            text += (f" A run with use_equivalent = 1: on the surface for {100 * fuzzy_eq['surface']:.0f}% of its rise, "
                     f"rise time {fuzzy_eq['rise']:.3f} s.")
        lines.append(text)
    sat = cosim.start_values("SaturationSMC")
    if rise["SaturationSMC"] < 0.5 * PAPER_RISE["SaturationSMC"]:
        lines.append(f"  The paper's 3.14 s for saturation does not appear with the FMUs' default gains (K = "
                     f"{axes(sat, 'K')} N.m, phi = {axes(sat, 'phi')} rad/s): measured {rise['SaturationSMC']:.3f} s; "
                     "the gain sweep (docs/sweep.md) lists the gains whose rise matches the paper's.")
    return lines


def scored(row):
    return row["status"] == "ok" and row["condition"] == "well-conditioned"


def why_not(row):
    return row["status"] if row["status"] != "ok" else row["condition"]


def min_max(rows, key, fmt):
    v = [r[key] for r in rows]
    return f"{fmt.format(min(v))} to {fmt.format(max(v))}"


def sweep_claims(sweep):
    """The boundary-layer sweep per scenario: trends and min-max ranges over the scored runs
    only; the others are named."""
    lines = []
    for s in cosim.CHATTER_SCENARIOS:
        every = sorted((r for r in sweep if r["scenario"] == s), key=lambda r: r["phi"])
        rows = [r for r in every if scored(r)]
        out = [r for r in every if not scored(r)]
        text = f"  Boundary-layer sweep, {s} (`boundary_layer_sweep.png`), phi = {every[0]['phi']:g} to " \
               f"{every[-1]['phi']:g} rad/s: "
        if rows:
            slow = max(rows, key=lambda r: r["rise_time_mean"])
            text += (f"over the {len(rows)} scored runs chattering RMS {monotone([r['chattering_rms'] for r in rows])} "
                     f"({min_max(rows, 'chattering_rms', '{:.3g}')} N.m), {LATE} "
                     f"{monotone([r['rms_error_late'] for r in rows])} ({min_max(rows, 'rms_error_late', '{:.2e}')} rad), "
                     f"rise time {monotone([r['rise_time_mean'] for r in rows])} "
                     f"({min_max(rows, 'rise_time_mean', '{:.3f}')} s; slowest at phi = {slow['phi']:g}).")
        else:
            text += "no run is scored."
        if out:
            text += " Not scored (left out of the ranges): " + ", ".join(
                f"phi = {r['phi']:g} ({why_not(r)})" for r in out) + "."
        lines.append(text)
    return lines


def row_of(table, c, s):
    return next(r for r in table if r["controller"] == c and r["scenario"] == s)


def not_scored(table, s, laws):
    out = [c for c in laws if not scored(row_of(table, c, s))]
    return (" Not scored, so not compared: " + ", ".join(f"{c} ({why_not(row_of(table, c, s))})" for c in out)
            + ".") if out else ""


def error_claims(table, sweep, ksweep):
    C = cosim.CONTROLLERS
    err = {(c, s): pick(table, c, s, "rms_error_late") for c in C for s in cosim.SCENARIOS}
    lines = []
    best_unc = None
    for s, paper, name in [("nominal", "PDParallelSMC", "PD-parallel"), ("uncertain", "FuzzySMC", "fuzzy")]:
        ok = [c for c in C if scored(row_of(table, c, s))]
        if not ok:
            lines.append(f"- **Error, {s}.** No law is scored here." + not_scored(table, s, C))
            continue
        best = min(ok, key=lambda c: err[c, s])
        best_unc = best if s == "uncertain" else best_unc
        lines.append(f"- **Error, {s}.** Paper: {name} best. Measured: {best} best ({LATE} = {err[best, s]:.2e} rad); "
                     + ", ".join(f"{c} {err[c, s]:.2e}" for c in ok if c != best)
                     + f". {'Agrees' if best == paper else 'Disagrees'}." + not_scored(table, s, C))
    ks = sorted(ksweep, key=lambda r: r["K"])
    k_trend = monotone([r["rms_error_late"] for r in ks])
    lines.append(f"  Switching-gain sweep of SMC, uncertain: {LATE} "
                 + ", ".join(f"{r['rms_error_late']:.2e} at K = {r['K']:g}" for r in ks)
                 + f" N.m (it {k_trend} with K; smallest at K = {min(ks, key=lambda r: r['rms_error_late'])['K']:g}); "
                 "torque TV " + ", ".join(f"{r['torque_tv']:.0f}" for r in ks) + " N.m/s.")
    unc = sorted((r for r in sweep if r["scenario"] == "uncertain"), key=lambda r: r["phi"])
    phi_trend = monotone([r["rms_error_late"] for r in unc])
    if best_unc == "SMC" and k_trend == "falls" and phi_trend == "rises":
        lines.append("  So under uncertainty the error falls as the switching term acts harder (a larger K, a "
                     "thinner boundary layer) and the chattering grows with it: SMC's unsmoothed switching gives the "
                     "smallest error and the most chattering.")
    return lines


def orchestration_table(orch):
    lines = [f"Whole {cosim.STOP:g}-s runs, max |q| difference [rad]: the container FMU against the master "
             "(Gauss-Seidel), the SSP run by fmpy.ssp against the master on fmpy.ssp's schedule (Jacobi: every "
             "component steps on the previous round's values, starting from 0), and the two schedules "
             "against each other.", "",
             "| controller | scenario | container vs master | SSP vs master (Jacobi) | Jacobi vs Gauss-Seidel |",
             "|---|---|---|---|---|"]
    for o in orch:
        lines.append(f"| {o['controller']} | {o['scenario']} | {o['container_vs_master']:.1e} | "
                     f"{o['ssp_vs_jacobi_master']:.1e} | {o['jacobi_vs_gauss_seidel']:.1e} |")
    return lines


def boundary_layer_claim(rms, bar, ok):
    """The paper's conclusion that the boundary layer chatters more than the PD-parallel and
    fuzzy terms, against the measured values and the floor (`bar`: twice the floor)."""
    sat, rivals = "SaturationSMC", [c for c in ("PDParallelSMC", "FuzzySMC") if c in ok]
    head = "Paper: the boundary layer (SaturationSMC) chatters more than PD-parallel and fuzzy. Measured: "
    if sat not in ok or not rivals:
        return head + "not comparable here (" + ", ".join(c for c in [sat, "PDParallelSMC", "FuzzySMC"]
                                                         if c not in ok) + " not scored)."
    said = ", ".join(f"{c} {rms[c]:.2e}" for c in [sat] + rivals) + " N.m"
    if rms[sat] <= bar:
        above = [c for c in rivals if rms[c] > bar]
        return head + said + "; SaturationSMC is at the floor, " + (
            f"below {', '.join(above)}. Disagrees." if above else "as are the others: not told apart.")
    more = all(rms[sat] > rms[c] for c in rivals)
    return head + said + (". Agrees." if more else ". Disagrees.")


def chattering_claims(table):
    """Per scenario where chattering is compared: the laws' chattering and the yardstick's."""
    C, Y = cosim.CONTROLLERS, computed_torque.NAME
    lines = []
    for s in cosim.CHATTER_SCENARIOS:
        rms = {c: pick(table, c, s, "chattering_rms") for c in C + [Y]}
        fl = pick(table, Y, s, "floor_rms")
        bar = max(2 * fl, 2 * rms[Y])  # the floor, or the yardstick where there is no disturbance
        ok = [c for c in C if scored(row_of(table, c, s))]
        above = sorted((c for c in ok if rms[c] > bar), key=lambda c: -rms[c])
        at = [c for c in ok if rms[c] <= bar]
        agrees = bool(above) and above[0] == "SMC" and "SMC" in ok
        lines.append(f"- **Chattering, {s}** (tau RMS above {metrics.CHATTER_CUTOFF:g} Hz, 2-8 s). Paper: SMC chatters, "
                     f"the attenuation methods less. Measured: " + (", ".join(f"{c} {rms[c]:.2e}" for c in above) or "-")
                     + f" N.m{'; at the floor: ' + ', '.join(at) if at else ''}. "
                     + ("Agrees." if agrees else "Does not show it." if "SMC" in ok else "SMC is not scored here.")
                     + (f" The floor here (the torque that only cancels the disturbance, through the metric): {fl:.2e} "
                        "N.m" if fl > 0 else " No disturbance here, so no floor but the yardstick's")
                     + f"; yardstick {Y}: {rms[Y]:.2e} N.m." + not_scored(table, s, C))
        if at:
            lines.append(f"  {', '.join(f'{c} ({rms[c]:.2e} N.m)' for c in at)} {'is' if len(at) == 1 else 'are'} "
                         f"within 2x of the floor or the yardstick (the larger, {bar / 2:.2e} N.m): at the floor, not "
                         "told apart from a law that adds no chattering; no ratio to it is given.")
        lines.append("  " + boundary_layer_claim(rms, bar, ok))
    held = {c: pick(table, c, "uncertain", "chattering_rms") for c in ("SMC", Y)}
    tv = {c: pick(table, c, "uncertain", "torque_tv") for c in C + [Y]}
    below = [c for c in C if tv[c] < tv[Y]]
    lines.append(f"- Under the held disturbance (uncertain) the yardstick, which only cancels the disturbance, has a "
                 f"torque RMS above {metrics.CHATTER_CUTOFF:g} Hz of {held[Y]:.2e} N.m ({100 * held[Y] / held['SMC']:.2g}% "
                 f"of SMC's) and a torque TV of {tv[Y]:.3g} N.m/s"
                 + (f", above that of {', '.join(below)} ({', '.join(f'{tv[c]:.3g}' for c in below)}): there the torque "
                    "the task needs jumps every hold interval, so chattering is not compared in that scenario."
                    if below else ": chattering is not compared in that scenario, whose needed torque jumps every hold "
                    "interval."))
    return lines


def claims(runs, table, sweep, ksweep, fuzzy_eq, target):
    lines = chattering_claims(table)
    lines += rise_claims(runs, table, target, fuzzy_eq)
    lines += sweep_claims(sweep)
    lines += error_claims(table, sweep, ksweep)
    return lines


# The line that opens each drive sweep's block in the summary (study.drive_comparisons).
DRIVE_HEADING = "With the drive at"


def drive_blocks(chatter):
    """Each drive sweep's lines in the summary: [(mu, delay, h (all in ms), its setting as
    written, its folder, its lines)]."""
    blocks = []
    for line in chatter:
        m = re.match(re.escape(DRIVE_HEADING) + r" (h = ([\d.]+) ms, mu = ([\d.]+) ms(?:, delay = ([\d.]+) ms)?), "
                     r".*`([\w.-]+)/summary\.md`", line)
        if m:
            setting, h, mu, delay, folder = m.groups()
            blocks.append((float(mu), float(delay or 0), float(h), setting, folder, []))
        elif blocks:
            blocks[-1][-1].append(line)
    return blocks


def against_ideal(chatter):
    """The parasitic table's '<case> against the ideal loop: <finding>' lines, one per
    finding (the cases that share it joined)."""
    found = {}
    for line in chatter:
        m = re.match(r"- (.*) against the ideal loop: (.*)", line)
        if m:
            found.setdefault(m.group(2), []).append(m.group(1))
    return [f"- {'; '.join(cases)} against the ideal loop: {finding}" for finding, cases in found.items()]


def front_page(chatter):
    """README's share of the parasitic-dynamics section: the prediction's score, where the
    drive changes the default-gain order, what each drive sweep resolves on held-out plants,
    and the answer across them (drive_answer)."""
    changes = against_ideal(chatter)
    answer = [line for line in chatter if line.startswith(drive_answer.HEADS)]
    drive = []
    for *_, setting, folder, lines in sorted(drive_blocks(chatter)):
        equal = next((ln for ln in lines if re.match(r"- \d+ of \d+ comparisons resolve", ln)), None)
        dom = next((ln for ln in lines if ln.startswith("- Dominance resolved on the held-out plants")), None)
        none = next((ln for ln in lines if ln.startswith("- No front here")), None)
        if equal:
            n, m = re.match(r"- (\d+) of (\d+)", equal).groups()
            drive.append(f"- The gain sweep with the drive at {setting} (`results/{folder}/summary.md`): "
                         f"{n} of {m} comparisons at equal error resolve"
                         + (f"; where fronts share no error level, {dom[2].lower()}{dom[3:].rstrip('.')}" if dom else "")
                         + (f"; {none[2].lower()}{none[3:]}" if none else "."))
    return chatter[:1] + changes + drive + answer + [
        "- Tables: `results/prediction.md`, `results/parasitic.md`; all of it in `results/summary.md`."]


def write(results, runs, table, md_table, sweep, ksweep, fuzzy_eq, orch, target, engine_lines, sweep_lines,
          chatter_lines):
    said = claims(runs, table, sweep, ksweep, fuzzy_eq, target)
    lines = ["# Chattering comparison: what the FMUs show", "",
             "Generated by the main job (`./scripts/run.sh`) from the measured metrics; " + header(), "",
             md_table, "", "## Against the paper's claims", ""] + said
    lines += ["", "## The orchestrations agree", ""] + orchestration_table(orch)
    lines += ["", "## Co-simulation engines: libcosim and Ecos", ""] + engine_lines
    lines += ["", "## With parasitic dynamics: the Actuator and Sensor FMUs in the loop", ""] + chatter_lines
    lines += ["", "## Chattering vs error at equal footing: gain sweep x Monte-Carlo plants", "",
              "![fronts](sweep/fronts.png)", "", "![paired ratios](sweep/ratios.png)", "",
              "![robustness](sweep/robustness.png)", ""] + sweep_lines
    lines += ["", "Figures: `tracking.png`, `torque_nominal.png`, `torque_uncertain.png`, `torque_uncertain_smooth.png`, "
              "`sliding_surface.png`, "
              "`comparison_bars.png`, `boundary_layer_sweep.png`. Traces (written by the main job, not committed): "
              "`traces/<controller>_<scenario>.csv`.", ""]
    (results / "summary.md").write_text("\n".join(lines))
    readme.replace_block("study", "\n".join(
        ["Generated by the main job from its runs (also in `results/summary.md`): " + header(), "",
         md_table, "", "![chattering, error and rise time per controller](../results/comparison_bars.png)", ""] + said
        + ["", "With parasitic dynamics (the Actuator and Sensor FMUs in the loop):", ""] + front_page(chatter_lines)))
    readme.replace_block("sweep", "\n".join(
        ["Generated by the main job (`scripts/smcstudy/sweep/runner.py` on Dask, also in `results/summary.md`):", "",
         "![chattering vs error per law](../results/sweep/fronts.png)", "",
         "![paired chattering ratios at equal error](../results/sweep/ratios.png)", "",
         "![error over the plants, band-limited and held disturbance](../results/sweep/robustness.png)", ""]
        + sweep_lines))
