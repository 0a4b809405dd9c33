"""The study's section on the co-simulation engines: every controller x scenario in
libcosim (OSP and SSP files) and Ecos (SSP file), checked against the master on the
engine's schedule and set against the study's Gauss-Seidel loop; wall time per run."""

import statistics
import time

import numpy as np

from smcstudy.chatter import pool
from smcstudy.core import cosim
from smcstudy.engines import container_run
from smcstudy.engines import engines
from smcstudy.engines import orchestrations
from smcstudy.engines import osp

TIMED_RUNS = 5  # per engine and controller, nominal; median and fastest are reported


def _timed(fn):
    return [fn() for _ in range(TIMED_RUNS)]


def _master_wall(controller):
    def once():
        t0 = time.perf_counter()
        cosim.closed_loop(controller)
        return time.perf_counter() - t0
    return _timed(once)


def run(gauss_seidel, say=print):
    """gauss_seidel: the study's runs {(controller, scenario): trace}. Returns one row per
    engine and controller; one process per controller (chatter/pool: the same numbers; the
    wall times, which are not results, then share the machine)."""
    tasks = [(c, {s: gauss_seidel[c, s]["q"] for s in cosim.SCENARIOS}) for c in cosim.CONTROLLERS]
    rows = [r for law_rows in pool.starmap(law_rows, tasks) for r in law_rows]
    for c in cosim.CONTROLLERS:
        say(f"  {c}: " + ", ".join(f"{r['engine']} {r['wall']:.3f} s" for r in rows if r["controller"] == c))
    return rows


def law_rows(c, gauss_seidel_q):
    """run()'s rows of controller `c`; gauss_seidel_q: {scenario: q of the study's loop}."""
    osp.write_osp(c)
    masters = {(s, clock): cosim.closed_loop(c, cosim.SCENARIOS[s], scheme="jacobi-exchanged", clock=clock)
               for s in cosim.SCENARIOS for clock in set(engines.CLOCK.values()) | {"uniform"}}
    rows = [{"engine": "fmpy master (the study's, Gauss-Seidel)", "controller": c, "walls": _master_wall(c)}]
    for e, label in engines.SOURCES.items():
        row = {"engine": label, "controller": c, "vs_master_q": 0.0, "vs_master_tau": 0.0, "clock_effect": 0.0}
        for s in cosim.SCENARIOS:
            r = engines.run(e, c, s)
            ref = masters[s, engines.CLOCK[e]]
            row["vs_master_q"] = max(row["vs_master_q"], float(np.abs(r["q"] - ref["q"]).max()))
            row["vs_master_tau"] = max(row["vs_master_tau"],
                                       float(np.abs(r["tau_used"] - ref["tau_in"][:-1]).max()))
            row["clock_effect"] = max(row["clock_effect"],
                                      float(np.abs(ref["q"] - masters[s, "uniform"]["q"]).max()))
            row[f"vs_gs_{s}"] = float(np.abs(r["q"] - gauss_seidel_q[s]).max())
        row["walls"] = _timed(lambda: engines.run(e, c, "nominal", record=False)["wall"])
        rows.append(row)
    for r in rows:
        r["wall"], r["wall_min"] = statistics.median(r["walls"]), min(r["walls"])
    return rows


DRIVE = {"Actuator": {}, "Sensor": {}}  # both at their defaults (docs/spec.md section 6)


def drive_run(say=print):
    """The loop with the Actuator and the Sensor, every controller x scenario, from
    <controller>_drive_loop_osp/ and <controller>_drive_loop.ssp in every engine: one row
    per engine and controller, the largest differences to the master on the engine's
    schedule and to the study's Gauss-Seidel loop with the same drive. One process per
    controller."""
    rows = [r for law_rows in pool.starmap(drive_rows, [(c,) for c in cosim.CONTROLLERS]) for r in law_rows]
    for c in cosim.CONTROLLERS:
        say(f"  {c} with the drive: " + ", ".join(f"{r['engine']} {r['vs_master_q']:.1e} rad" for r in rows
                                                 if r["controller"] == c))
    return rows


def drive_rows(c):
    orchestrations.write_ssp(c, drive=True)
    osp.write_osp(c, drive=True)
    # The master's loop on each engine's schedule and clock, and the Gauss-Seidel loop (from
    # the drive's container, bit for bit the master's): once per scenario.
    refs = {(s, clock): cosim.closed_loop(c, cosim.SCENARIOS[s], scheme="jacobi-exchanged", clock=clock,
                                          parasitics=DRIVE)
            for s in cosim.SCENARIOS for clock in sorted(set(engines.CLOCK.values()))}
    gauss_seidel = {s: container_run.closed_loop(c, cosim.SCENARIOS[s], drive=True) for s in cosim.SCENARIOS}
    rows = []
    for e in engines.SOURCES:
        row = {"engine": engines.SOURCES[e], "controller": c, "vs_master_q": 0.0, "vs_master_tau": 0.0}
        for s in cosim.SCENARIOS:
            r = engines.run(e, c, s, drive=True)
            ref, gs = refs[s, engines.CLOCK[e]], gauss_seidel[s]
            row["vs_master_q"] = max(row["vs_master_q"], float(np.abs(r["q"] - ref["q"]).max()))
            row["vs_master_tau"] = max(row["vs_master_tau"],
                                       float(np.abs(r["tau_used"] - ref["tau_in"][:-1]).max()))
            row[f"vs_gs_{s}"] = float(np.abs(r["q"] - gs["q"]).max())
        rows.append(row)
    return rows


# The extra loop delays tried against the Jacobi schedule, in communication steps.
DELAY_STEPS = (1, 2, 3, 4)


def delay_equivalent(scenario="nominal", say=print):
    """How much of the engines' gap to the Gauss-Seidel drive loop a pure delay explains: per
    controller, the Gauss-Seidel loop with the Actuator's delay at k steps (k in DELAY_STEPS)
    against the master's loop on the engines' Jacobi schedule. {controller: (gap, {k: residual})}
    with max |q| differences [rad]."""
    out = {}
    for c in cosim.CONTROLLERS:
        jacobi = cosim.closed_loop(c, cosim.SCENARIOS[scenario], scheme="jacobi-exchanged", parasitics=DRIVE)
        gs = container_run.closed_loop(c, cosim.SCENARIOS[scenario], drive=True)
        gap = float(np.abs(jacobi["q"] - gs["q"]).max())
        residual = {}
        for k in DELAY_STEPS:
            r = container_run.closed_loop(c, cosim.SCENARIOS[scenario], drive=True, actuator={"delay": k * cosim.STEP})
            residual[k] = float(np.abs(jacobi["q"] - r["q"]).max())
        out[c] = (gap, residual)
        say(f"  {c}: Jacobi vs Gauss-Seidel {gap * 1e3:.2f} mrad; with the delay k h: "
            + ", ".join(f"k = {k} {x * 1e3:.2f}" for k, x in residual.items()))
    return out


def delay_lines(found, scenario="nominal"):
    """The engine gap's explanation, from `delay_equivalent`'s runs."""
    best = {c: min(res, key=res.get) for c, (_, res) in found.items()}
    share = {c: found[c][1][best[c]] / found[c][0] for c in found if found[c][0] > 0}
    return [f"- What the gap is ({scenario}, computed): the Gauss-Seidel loop with the Actuator's delay set to k "
            "communication steps, against the master's loop on the engines' Jacobi schedule. " + "; ".join(
                f"{c}: gap {gap * 1e3:.3g} mrad, closest at k = {best[c]} ({res[best[c]] * 1e3:.3g} mrad left, "
                f"{100 * share.get(c, 0):.0f}% of the gap)" for c, (gap, res) in found.items())
            + ". " + delay_verdict(best, share)]


def delay_verdict(best, share, small=0.2):
    """Whether a pure delay explains the gap: per controller, its residual's share of the gap."""
    explained = sorted(c for c in share if share[c] <= small)
    rest = sorted(c for c in share if share[c] > small)
    said = []
    if explained:
        said.append(f"For {', '.join(explained)} a pure loop delay accounts for the gap (at most {100 * small:.0f}% of it "
                    "left): the engines' loop is the Gauss-Seidel loop with that extra loop delay")
    if rest:
        said.append(f"for {', '.join(rest)} no pure loop delay of {DELAY_STEPS[0]} to {DELAY_STEPS[-1]} steps "
                    f"reproduces the engines' loop (more than {100 * small:.0f}% of the gap left)")
    return "; ".join(said) + "."


def drive_lines(rows):
    out = ["With the drive: the same in every engine from `<controller>_drive_loop_osp/<scenario>/OspSystemStructure.xml`"
           " and `<controller>_drive_loop.ssp` (controller -> Actuator "
           "-> plant -> Sensor -> controller, both at their defaults), against the master's four-FMU loop "
           "(`cosim.closed_loop(..., parasitics=...)`) on the engine's schedule and on the study's Gauss-Seidel one.",
           "", "| engine | controller | vs master on the engine's schedule: q [rad], torque [N.m] | "
           + " | ".join(f"vs Gauss-Seidel, {s} [mrad]" for s in cosim.SCENARIOS) + " |",
           "|---|---|---|" + "---|" * len(cosim.SCENARIOS)]
    for r in rows:
        out.append(f"| {r['engine']} | {r['controller']} | {r['vs_master_q']:.1e}, {r['vs_master_tau']:.1e} | "
                   + " | ".join(f"{r[f'vs_gs_{s}'] * 1e3:.2f}" for s in cosim.SCENARIOS) + " |")
    worst = max(max(r["vs_master_q"], r["vs_master_tau"]) for r in rows)
    gs = [r[f"vs_gs_{s}"] for r in rows for s in cosim.SCENARIOS]
    out += ["", f"- Every engine run with the drive equals, {'bit for bit' if worst == 0 else f'to {worst:.1e}'}, "
            "the master's four-FMU loop on the engine's schedule (initialization: one pass plant -> Sensor -> "
            "controller -> Actuator -> plant; then each FMU steps on the others' outputs of the previous "
            f"communication point). Against the Gauss-Seidel loop with the same drive they differ by "
            f"{min(gs) * 1e3:.2f} to {max(gs) * 1e3:.2f} mrad (on the Jacobi schedule each of the loop's four links "
            "passes its value on one step later)."]
    return out


def lines(rows):
    eng = [r for r in rows if "vs_master_q" in r]
    out = [f"Every controller x scenario, {cosim.STOP:g} s at {cosim.STEP * 1e3:g} ms, from the files in "
           "`target/fmu/` (`<controller>_loop_osp/<scenario>/OspSystemStructure.xml`, `<controller>_loop.ssp`). "
           "Differences: max |q| over the run, every scenario. (Wall times depend on the machine and what else it "
           "runs: they go to `target/study/engine-timings.md`, not into the results.)", "",
           "| engine | controller | vs master on the engine's schedule: q [rad], torque [N.m] | "
           + " | ".join(f"vs Gauss-Seidel, {s} [mrad]" for s in cosim.SCENARIOS) + " |",
           "|---|---|---|" + "---|" * len(cosim.SCENARIOS)]
    for r in rows:
        cells = [r["engine"], r["controller"]]
        if "vs_master_q" in r:
            cells += [f"{r['vs_master_q']:.1e}, {r['vs_master_tau']:.1e}"]
            cells += [f"{r[f'vs_gs_{s}'] * 1e3:.2f}" for s in cosim.SCENARIOS]
        else:
            cells += ["(the reference)"] + ["0"] * len(cosim.SCENARIOS)
        out.append("| " + " | ".join(cells) + " |")
    worst = max(max(r["vs_master_q"], r["vs_master_tau"]) for r in eng)
    agree = "bit for bit" if worst == 0 else f"to {worst:.1e}"
    gs = [r[f"vs_gs_{s}"] for r in eng for s in cosim.SCENARIOS]
    clock = max(r["clock_effect"] for r in eng)
    out += ["",
            f"- Every engine run equals, {agree}, the study's master run on the engine's schedule "
            "(`cosim.closed_loop(..., scheme=\"jacobi-exchanged\", clock=...)`): at initialization the outputs are "
            "exchanged once (controller inputs from the plant, then the plant's torque from the controller); then "
            "both FMUs step on the values of the previous communication point and exchange after the step (Jacobi). "
            "The clock is the engine's time arithmetic (libcosim: integer nanoseconds, step sizes as differences of "
            "doubles; Ecos: time accumulated in double); on the uniform clock t = k h instead, the same schedule "
            f"differs from the engine by at most {clock:.1e} rad.",
            f"- Against the study's Gauss-Seidel loop the engines' loops differ by {min(gs) * 1e3:.2f} to "
            f"{max(gs) * 1e3:.2f} mrad: in the engines' schedule the torque the plant integrates over a step is "
            "computed from the measurement one step older, a one-step delay of the sampled controller that the "
            "Gauss-Seidel loop does not have."]
    return out


def timing_lines(rows):
    """The wall times (not results: they change from run to run)."""
    n = round(cosim.STOP / cosim.STEP)
    out = [f"Wall time: creating the execution (extracting the FMUs), initializing and {n} steps, median and "
           f"fastest of {TIMED_RUNS} nominal runs without observers.", "",
           "| engine | controller | wall per run, median (fastest) [s] | per step, median [us] |", "|---|---|---|---|"]
    out += [f"| {r['engine']} | {r['controller']} | {r['wall']:.3f} ({r['wall_min']:.3f}) | "
            f"{r['wall'] / n * 1e6:.0f} |" for r in rows]
    by_engine = {}
    for r in rows:
        by_engine.setdefault(r["engine"], []).extend(r["walls"])
    med = {e: statistics.median(w) for e, w in by_engine.items()}
    fastest = min(med, key=med.get)
    out.append(f"- Wall time per run, median of all {len(cosim.CONTROLLERS) * TIMED_RUNS} timed runs of each: " + ", ".join(
        f"{e} {w:.3f} s ({w / med[fastest]:.1f}x)" for e, w in sorted(med.items(), key=lambda x: x[1]))
        + ". From the fastest to the slowest of them: " + ", ".join(
        f"{e} {min(w):.3f} to {max(w):.3f} s" for e, w in by_engine.items()) + ".")
    return out
