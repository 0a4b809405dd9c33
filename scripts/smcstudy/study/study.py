"""The main job: the chattering comparison of the paper's Figures 12 and 13 (docs: the
study), orchestrated from outside through the FMUs.

Every controller FMU, and the ComputedTorque yardstick, runs against the plant FMU in
three scenarios (nominal; +30%/-25% inertia with a 0.3 N.m disturbance, held as in the
paper or band-limited to 2 Hz), 8 s at 1 ms, on the Gauss-Seidel loop (each law's
container FMU stepped in compiled code: engines/container_run, bit for bit the fmpy
master's). It writes to results/: one CSV trace per run, metrics.csv and metrics.md, figures, and
summary.md; and to target/fmu/: an SSP file, a container FMU and an OSP folder per
controller, whose runs (fmpy.ssp, fmpy, libcosim and Ecos) are checked against the master."""

import csv
import pathlib
import sys
import time

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from smcstudy.chatter import parasitic  # noqa: E402
from smcstudy.chatter import prediction  # noqa: E402
from smcstudy.chatter import pool  # noqa: E402
from smcstudy.study import computed_torque  # noqa: E402
from smcstudy.study import answer  # noqa: E402
from smcstudy.study import drive_answer  # noqa: E402
from smcstudy.core import conditioning  # noqa: E402
from smcstudy.core import drive as drive_variant  # noqa: E402
from smcstudy.core import cosim  # noqa: E402
from smcstudy.core import models  # noqa: E402
from smcstudy.engines import container_run  # noqa: E402
from smcstudy.engines import engine_study  # noqa: E402
from smcstudy.core import metrics  # noqa: E402
from smcstudy.engines import orchestrations  # noqa: E402
from smcstudy.reports import readme  # noqa: E402
from smcstudy.reports import stamp  # noqa: E402
from smcstudy.study import summary  # noqa: E402
from smcstudy.sweep import runner as sweep  # noqa: E402
from smcstudy.sweep import report as sweep_report  # noqa: E402

RESULTS = cosim.ROOT / "results"
# The step of the study: the controllers' own step reference (start values).
TARGET = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
COLORS = {**models.COLORS, computed_torque.NAME: "black"}
LAWS = cosim.CONTROLLERS + [computed_torque.NAME]
SCENARIOS = cosim.SCENARIOS
AXES = ["alpha", "beta", "gamma"]
PHI_SWEEP = [0.01, 0.03, 0.1, 0.3, 0.5, 1.0, 3.0, 10.0, 30.0]
K_SWEEP = [0.1, 0.3, 1.0, 3.0]


def say(msg):
    print(msg, flush=True)


class Stages:
    """Each stage of the study said as it starts ("== name") and its time as it ends
    ("-- 12.3 s: name"): scripts/run.sh lists them at the end of the main job."""

    def __init__(self):
        self.name, self.t0 = None, 0.0

    def start(self, name):
        self.end()
        say(f"== {name}")
        self.name, self.t0 = name, time.perf_counter()

    def end(self):
        if self.name is not None:
            say(f"-- {time.perf_counter() - self.t0:.1f} s: {self.name}")
            self.name = None


def write_trace(path, r):
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(cosim.TRACE_COLUMNS)
        w.writerows(np.round(cosim.trace_table(r), 15).tolist())


def closed_loop(c, pp, values=None):
    if c == computed_torque.NAME:
        return computed_torque.closed_loop(pp, TARGET, cosim.start_values("SMC")["lambda[1]"])
    return container_run.closed_loop(c, pp, values)


def _facts(r):
    """(status, metrics at 5 digits, {min_sin_beta}) of a trace, as the conditioning probe reads them."""
    m = metrics.resolved_row(metrics.compute(r, TARGET))
    status = "ok" if metrics.tracked(r["time"], r["q"], TARGET) else "not tracked"
    return status, m, {"min_sin_beta": metrics.resolved(float(np.min(np.abs(np.sin(r["q"][:, 1])))))}


def measured(c, pp, values=None):
    """A closed loop and its conditioning probe (beta's start one ulp up) -> (trace, fields):
    the metrics at 5 digits, status (ok: tracked the step), condition, probe spread, the
    least |sin beta| and the metric's floor (the torque that only cancels the disturbance)."""
    r = closed_loop(c, pp, values)
    beta0 = cosim.start_values("SphericalMotor")["q0[2]"]
    probe = closed_loop(c, {**pp, "q0[2]": conditioning.probe_start(beta0)}, values)
    main, again = _facts(r), _facts(probe)
    floor_rms = metrics.resolved(metrics.floor(r["tau_dist"], r["time"][1] - r["time"][0])[0])
    return r, {**main[1], "status": main[0], **conditioning.condition(main, again), **main[2], "floor_rms": floor_rms}


def scored(row):
    return row["status"] == "ok" and row["condition"] == conditioning.WELL


def run_all():
    runs, table = {}, []
    (RESULTS / "traces").mkdir(parents=True, exist_ok=True)
    total = len(LAWS) * len(SCENARIOS)
    for i, (c, (s, pp)) in enumerate(((c, s) for c in LAWS for s in SCENARIOS.items()), 1):
        t0 = time.perf_counter()
        r, row = metrics_row(c, s, pp)
        runs[c, s] = r
        m = row
        table.append(row)
        write_trace(RESULTS / "traces" / f"{c}_{s}.csv", r)
        say(f"  [{i}/{total}] {c:14s} {s:16s} {time.perf_counter() - t0:5.2f} s   rise {m['rise_time_mean']:.3f} s   "
            f"RMS e 2-8 s {m['rms_error_late']:.2e} rad   chattering 2-8 s {m['chattering_rms']:.2e} N.m RMS")
    return runs, table


def metrics_row(c, s, pp):
    """One row of metrics.csv: the closed loop of controller `c` in scenario `s`, measured."""
    r, m = measured(c, pp)
    return r, {"controller": c, "scenario": s, "chattering_compared": s in cosim.CHATTER_SCENARIOS, **m}


def write_metrics(table):
    keys = list(table[0].keys())
    with open(RESULTS / "metrics.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(table)
    lines = ["| controller | scenario | scored | " + " | ".join(h for _, h, _ in metrics.COLUMNS) + " |",
             "|---|---|---|" + "---|" * len(metrics.COLUMNS)]
    for row in table:
        cells = [fmt.format(row[k]) if row["chattering_compared"] or k not in metrics.CHATTERING else "-"
                 for k, _, fmt in metrics.COLUMNS]
        mark = "yes" if scored(row) else f"**no: {row['status'] if row['status'] != 'ok' else row['condition']}**"
        lines.append(f"| {row['controller']} | {row['scenario']} | {mark} | " + " | ".join(cells) + " |")
    lines += ["", "- : chattering is not compared under the held disturbance, whose rejection needs a torque that "
              "jumps every hold interval (see the summary's yardstick line); metrics.csv keeps the values.",
              f"- scored: the run tracked the step (every axis within {metrics.TRACK_TOL:g} rad of the target over the "
              f"last {metrics.TRACK_WINDOW:g} s) and is well-conditioned (its metrics move by less than "
              f"{conditioning.PROBE_TOL:g} relative when beta starts one ulp higher, and |sin beta| stays above "
              f"{conditioning.SINGULAR_SIN:g}). A row that is not scored is not compared."]
    md = "\n".join(lines) + "\n"
    (RESULTS / "metrics.md").write_text(md)
    return md


def plot_per_axis(runs, key, unit, title, filename, lw, reference=None, ylim=None):
    """One panel per axis (rows) and scenario (columns), a line per controller."""
    fig, ax = plt.subplots(3, len(SCENARIOS), figsize=(16, 9), sharex=True)
    for j, s in enumerate(SCENARIOS):
        for i in range(3):
            a = ax[i, j]
            for c in LAWS:
                r = runs[c, s]
                a.plot(r["time"], r[key][:, i], color=COLORS[c], lw=lw, label=c)
            if reference:
                a.plot(r["time"], r[reference][:, i], "k--", lw=0.8, label="reference")
            a.set_ylabel(f"{unit.format(axis=AXES[i])}")
            if ylim:
                a.set_ylim(*ylim)
            if i == 0:
                a.set_title(s)
        ax[2, j].set_xlabel("time [s]")
    ax[0, 0].legend(fontsize=8)
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(RESULTS / filename, dpi=100)
    plt.close(fig)


def plot_tracking(runs):
    plot_per_axis(runs, "q", "{axis} [rad]", "Tracking of a +1 rad step on every axis", "tracking.png",
                  lw=1, reference="q_ref")


def plot_torques(runs, scenario, window=(4.0, 4.1)):
    fig, ax = plt.subplots(3, 2, figsize=(13, 9), gridspec_kw={"width_ratios": [2, 1]})
    for i in range(3):
        for c in LAWS:
            r = runs[c, scenario]
            ax[i, 0].plot(r["time"], r["tau"][:, i], color=COLORS[c], lw=0.6, label=c)
            sel = (r["time"] >= window[0]) & (r["time"] <= window[1])
            ax[i, 1].step(r["time"][sel], r["tau"][sel, i], where="post", color=COLORS[c], lw=0.8)
        ax[i, 0].set_ylabel(f"tau {AXES[i]} [N.m]")
        ax[i, 1].set_title(f"zoom {window[0]}-{window[1]} s" if i == 0 else "")
    ax[2, 0].set_xlabel("time [s]")
    ax[2, 1].set_xlabel("time [s]")
    ax[0, 0].legend(fontsize=8, ncol=5)
    fig.suptitle(f"Control torques, {scenario}: chattering is the fast switching in the zoom")
    fig.tight_layout()
    fig.savefig(RESULTS / f"torque_{scenario}.png", dpi=100)
    plt.close(fig)


def plot_surface(runs):
    plot_per_axis(runs, "S", "S {axis} [rad/s]", "Sliding surface S = de + lambda e", "sliding_surface.png",
                  lw=0.6, ylim=(-1.0, 0.5))


def plot_bars(table):
    fig, ax = plt.subplots(1, 3, figsize=(15, 4.5))
    x = np.arange(len(LAWS))
    for k, (key, label, log, scen) in enumerate([
            ("chattering_rms", f"chattering: tau RMS > {metrics.CHATTER_CUTOFF:g} Hz, 2-8 s [N.m]", True,
             cosim.CHATTER_SCENARIOS),
            ("rms_error_late", "RMS error 2-8 s [rad]", True, list(SCENARIOS)),
            ("rise_time_mean", "rise time 10-90% [s]", False, list(SCENARIOS))]):
        width = 0.8 / len(scen)
        for j, s in enumerate(scen):
            rows = [next(r for r in table if r["controller"] == c and r["scenario"] == s) for c in LAWS]
            bars = ax[k].bar(x + (j - (len(scen) - 1) / 2) * width, [r[key] for r in rows], width, label=s)
            for b, r in zip(bars, rows):  # not scored: hatched, never compared
                if not scored(r):
                    b.set_hatch("xx")
                    b.set_alpha(0.4)
        ax[k].set_xticks(x, LAWS, rotation=15)
        ax[k].legend(fontsize=7)
        ax[k].set_title(label + "\n(hatched: not scored)", fontsize=9)
        if log:
            ax[k].set_yscale("log")
    fig.tight_layout()
    fig.savefig(RESULTS / "comparison_bars.png", dpi=100)
    plt.close(fig)


def phi_sweep():
    rows = []
    for phi in PHI_SWEEP:
        for s, pp in SCENARIOS.items():
            _, m = measured("SaturationSMC", pp, {f"phi[{i}]": phi for i in (1, 2, 3)})
            rows.append({"phi": phi, "scenario": s, **m})
    say(f"  boundary-layer sweep: {len(rows)} runs")
    fig, ax = plt.subplots(1, 3, figsize=(14, 4))
    for s in SCENARIOS:
        sel = [r for r in rows if r["scenario"] == s]
        for k, (key, label) in enumerate([("chattering_rms", f"chattering: tau RMS > {metrics.CHATTER_CUTOFF:g} Hz, "
                                                             "2-8 s [N.m]"),
                                          ("rms_error_late", "RMS error 2-8 s [rad]"),
                                          ("rise_time_mean", "rise time [s]")]):
            line, = ax[k].plot([r["phi"] for r in sel], [r[key] for r in sel], "-", label=s)
            for r in sel:  # filled: scored; open: not tracked or not well-conditioned
                ax[k].plot([r["phi"]], [r[key]], "o", color=line.get_color(),
                           markerfacecolor=line.get_color() if scored(r) else "none")
            ax[k].set_xscale("log")
            ax[k].set_xlabel("boundary layer phi [rad/s]")
            ax[k].set_title(label)
    ax[0].set_yscale("log")
    ax[1].set_yscale("log")
    paper = summary.PAPER_RISE["SaturationSMC"]
    ax[2].axhline(paper, color="k", ls=":", label=f"paper: {paper:g} s")
    ax[2].legend()
    k = summary.axes(cosim.start_values("SaturationSMC"), "K")
    fig.suptitle(f"SaturationSMC: boundary layer thickness sweep (K = {k} N.m; open markers: not scored)")
    fig.tight_layout()
    fig.savefig(RESULTS / "boundary_layer_sweep.png", dpi=100)
    plt.close(fig)
    return rows


def k_sweep():
    """SMC's switching gain under uncertainty: what the error owes to it."""
    rows = []
    for k in K_SWEEP:
        _, m = measured("SMC", cosim.SCENARIOS["uncertain"], {f"K[{i}]": k for i in (1, 2, 3)})
        rows.append({"K": k, **m})
    say(f"  switching-gain sweep: {len(rows)} runs")
    return rows


def fuzzy_with_equivalent():
    """FuzzySMC with its model-based equivalent term on: is it then on the surface?"""
    r = cosim.closed_loop("FuzzySMC", cosim.SCENARIOS["nominal"], {"use_equivalent": True})
    m = metrics.compute(r, TARGET)
    return {"surface": summary.surface_during_rise(r, TARGET)[0], "rise": m["rise_time_mean"]}


def check_orchestrations(stop=cosim.STOP):
    """SSP and container runs of every controller (nominal and uncertain, whole runs)
    against the master: the container must match the Gauss-Seidel master, the SSP the
    Jacobi schedule fmpy.ssp uses. One process per controller (pool: the same numbers)."""
    out = [row for rows in pool.starmap(orchestration_rows, [(c, stop) for c in cosim.CONTROLLERS]) for row in rows]
    say(f"  SSP files and container FMUs written to {cosim.FMU_DIR} and checked")
    return out


def orchestration_rows(c, stop):
    orchestrations.write_ssp(c)
    orchestrations.build_container(c)
    out = []
    for s, pp in cosim.SCENARIOS.items():
        gs = cosim.closed_loop(c, pp, stop=stop)
        jac = cosim.closed_loop(c, pp, stop=stop, scheme="jacobi")
        _, q_ssp, _ = orchestrations.run_ssp(c, s, stop=stop)
        _, q_ct, _ = orchestrations.run_container(c, s, stop=stop)
        n = len(q_ssp)
        assert len(q_ct) == len(gs["q"]), "the container run is not the whole run"
        out.append({
            "controller": c, "scenario": s,
            "container_vs_master": float(np.abs(q_ct - gs["q"]).max()),
            "ssp_vs_jacobi_master": float(np.abs(q_ssp - jac["q"][1:n + 1]).max()),
            "jacobi_vs_gauss_seidel": float(np.abs(jac["q"] - gs["q"]).max()),
        })
    return out


# The sweeps with the drive: as many selection and held-out plants as the ideal loop's (32, and
# 64 x 2 disturbance seeds), drawn from their own seed (the ideal sweep's + DRIVE_SEED_OFFSET:
# independent plants, the same for every drive sweep so that h and mu are compared on common
# plants), fewer gain points and rounds (every law's round-0 grid is whole at 24 points;
# docs/chattering.md). h and mu are swept apart, each from the default (h = 1 ms, mu = 2 ms):
# h = 2 ms, and mu = 5 ms. (h [s], the Actuator's parameters set away from their defaults.) A
# sweep's cost goes as 1 / h (runs/s on 2 cores at h = 0.25, 0.5, 1, 2 ms: 7.8, 15, 27, 49 in
# the smaller sweeps of 0.3.x): h = 0.5 and 0.25 ms are left out by design, to keep the main
# job within 20 minutes; so are mu = 10 ms and the computation delay (`smcstudy sweep --drive
# --mu 0.01`, `--delay 0.001` run them).
DRIVE_SEED_OFFSET = 10
DRIVE_SWEEP = ["--mc", "32", "--budget", "24", "--rounds", "2", "--heldout", "64"]
DRIVE_CASES = ((1e-3, {}), (2e-3, {}), (1e-3, {"mu": 0.005}))


def drive_folder(step, actuator):
    """results/<this>: sweep-drive at the study's h and the Actuator's defaults, else tagged."""
    return ("sweep-drive" + (f"-h{step * 1e3:g}ms" if step != cosim.STEP else "")
            + drive_variant.tag(actuator, "-"))


def answer_cases(args, drive_args):
    """README's answer table's rows: (label, link name, sweep folder, its path from README)."""
    return [("ideal loop, h = 1 ms", "s0", args.out, from_readme(args.out))] + [
        (f"drive, {drive_setting(h, actuator)}", f"s{i + 1}", a.out, from_readme(a.out))
        for i, ((h, actuator), a) in enumerate(zip(DRIVE_CASES, drive_args))]


def from_readme(folder):
    """A sweep folder as README links it."""
    folder = pathlib.Path(folder).resolve()
    return folder.relative_to(cosim.ROOT) if folder.is_relative_to(cosim.ROOT) else folder


def drive_setting(step, actuator):
    """'h = 1 ms, mu = 2 ms[, delay = 1 ms]': mu always (its default shown), the rest where set."""
    return f"h = {step * 1e3:g} ms, " + drive_variant.phrase({"mu": cosim.start_values("Actuator")["mu"],
                                                             **actuator})


def drive_sweep_options(args, step, actuator):
    """The drive sweep's options at h = step (and the Actuator's `actuator` parameters): its
    own size and folders, the ideal sweep's cluster."""
    where = ["--scheduler", args.scheduler] if args.scheduler else []
    where += ["--workers", str(args.workers)] if args.workers else []
    where += [x for k, v in actuator.items() for x in (f"--{k}", repr(v))]
    name = drive_folder(step, actuator)
    seed = ["--seed", str((args.seed + DRIVE_SEED_OFFSET) % 2**32)]
    return ["--fresh", "--drive", *DRIVE_SWEEP, *seed, "--step", repr(step), *where, "--out", str(RESULTS / name),
            "--work", str(sweep.WORK.parent / name.replace("sweep-", "work-"))]


def drive_comparisons(lines, step, actuator):
    """A drive sweep's comparisons at equal error (all scored points) for the summary."""
    start = next(i for i, line in enumerate(lines) if line.startswith("### Comparisons at equal error, all"))
    end = next(i for i, line in enumerate(lines) if line.startswith("### Comparisons at equal error, only"))
    return [f"{summary.DRIVE_HEADING} {drive_setting(step, actuator)}, at equal error (the gain "
            f"sweep with the Actuator and Sensor in the loop, `{drive_folder(step, actuator)}/summary.md`):", ""] \
        + lines[start + 2:end]


def chatter_summary(predicted, parasitic_lines):
    """The summary's lines of the two chattering steps: the prediction's score and the
    parasitic table's orders (their full tables: results/prediction.md, parasitic.md)."""
    within = next(line for line in predicted if line.startswith("Within"))
    return ([f"- The chattering cycle predicted (describing function, and the exact cycles of the sampled relay) "
             f"against the loop with a second-order actuator (`prediction.md`, method in docs/chattering.md): "
             f"{within[0].lower()}{within[1:]}",
             "- Every law at its default gains with the drive's parasitic dynamics (`parasitic.md`):", ""]
            + parasitic.ranking_lines(parasitic_lines)
            + ["", "At equal error the drive's loop is compared by smaller gain sweeps (next), at "
               + "; ".join(drive_setting(h, a) for h, a in DRIVE_CASES)
               + "; the Sensor and the rest of the Actuator at their defaults."])


def main(argv):
    """argv: options of scripts/smcstudy/sweep/runner.py for the gain sweep (e.g. --mc 40, --scheduler ADDR)."""
    # The sweep's options, checked before anything runs or is written (--help ends here).
    args = sweep.parse(["--fresh"] + list(argv), prog="python -m smcstudy study", description=(
        "The main job's study: every controller's closed loops, the figures, the engines, the chattering tables, "
        "then the gain sweeps (ideal loop and drive), into results/. The options are the gain sweep's."))
    drive_args = [sweep.parse(drive_sweep_options(args, h, a)) for h, a in DRIVE_CASES]
    t0, started = time.perf_counter(), time.time()
    stages = Stages()
    stages.start("closed loops (8 s at 1 ms)")
    runs, table = run_all()
    md_table = write_metrics(table)
    stages.start("figures")
    plot_tracking(runs)
    for s in SCENARIOS:
        plot_torques(runs, s)
    plot_surface(runs)
    plot_bars(table)
    stages.start("boundary layer sweep")
    phis = phi_sweep()
    stages.start("switching-gain sweep and FuzzySMC with its equivalent term")
    ksweep = k_sweep()
    fuzzy_eq = fuzzy_with_equivalent()
    stages.start("SSP and container orchestrations")
    orch = check_orchestrations()
    stages.start("co-simulation engines: libcosim (OSP, SSP) and Ecos (SSP)")
    engine_rows = engine_study.run(runs, say)
    engine_lines = engine_study.lines(engine_rows) + [""] + engine_study.drive_lines(engine_study.drive_run(say))
    engine_lines += engine_study.delay_lines(engine_study.delay_equivalent(say=say))
    stages.start("chattering predicted (describing function, exact sampled-relay cycles) against the loop "
                 "(results/prediction.md)")
    predicted = prediction.write(say)
    stages.start("every law with the Actuator and Sensor FMUs, against the ideal loop (results/parasitic.md)")
    chatter_lines = chatter_summary(predicted, parasitic.write(say))
    stages.start("gain sweep x Monte-Carlo plants, on Dask (scripts/smcstudy/sweep/runner.py)")
    t_sweep = time.perf_counter()
    sweep_lines = sweep_report.write(sweep.run(args, say), args.out, say)
    for (h, actuator), a in zip(DRIVE_CASES, drive_args):
        stages.start(f"the same with the drive (Actuator and Sensor) in the loop at {drive_setting(h, actuator)}, fewer "
                     "gain points (docs/chattering.md)")
        chatter_lines += [""] + drive_comparisons(sweep_report.write(sweep.run(a, say), a.out, say), h, actuator)
    chatter_lines += [""] + drive_answer.lines([(drive_setting(h, actuator), a.out) for (h, actuator), a
                                                in zip(DRIVE_CASES, drive_args)], args.out)
    stages.start("the answer, the summary and the manifest")
    readme.replace_block("answer", "\n".join(answer.block(answer_cases(args, drive_args))))
    t_sweep = time.perf_counter() - t_sweep
    summary.write(RESULTS, runs, table, md_table, phis, ksweep, fuzzy_eq, orch, TARGET,
                  engine_lines, sweep_lines, chatter_lines)
    timings = cosim.ROOT / "target" / "study" / "engine-timings.md"
    timings.parent.mkdir(parents=True, exist_ok=True)
    timings.write_text("\n".join(engine_study.timing_lines(engine_rows)) + "\n")
    say(md_table)
    written = [f for f in RESULTS.rglob("*") if f.is_file() and f.stat().st_mtime >= started - 1
               and "traces" not in f.relative_to(RESULTS).parts and f.name != "stamp.json"]
    stamp.write_manifest(RESULTS, written)
    stages.end()
    total = time.perf_counter() - t0
    say(f"wrote {RESULTS}/ (metrics, figures, traces, summary.md) in {total:.1f} s")
    # For the main job's time split (scripts/run.sh reads these two lines).
    say(f"time: study {total - t_sweep:.1f} s")
    say(f"time: sweep {t_sweep:.1f} s")


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
