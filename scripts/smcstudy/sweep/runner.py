"""The gain sweep on Dask: every law's attenuation gains in rounds that refine its front
(grid.py, front.py), each point against the same Monte-Carlo plants, one closed
loop per run and, if it tracked, its conditioning probe in the law's container FMU (worker.py); then
the comparisons at equal error, evaluated on held-out plants (compare.py; where two
fronts share no error level, the dominance of one over the other: dominance.py), robustness
runs under the held disturbance, and the report (report.py).

By default an in-process LocalCluster uses this machine's cores; --scheduler ADDRESS runs
the same sweep on an existing cluster (the workers get the FMUs and the worker code from
this client). Rows are appended to WORK/runs.csv (under target/) as runs finish; rerunning
the same sweep resumes from there (finished runs, failed ones included, are not repeated),
never from the committed results. At the end the runs are written to OUT/runs.csv in run
order (the same commit gives the same bytes). A run whose FMU fails is recorded with the
reason; a task whose worker dies is rerun by Dask on another worker, and if that keeps
happening the sweep stops with an error: a lost worker is not a result. Wall times and
worker addresses go to target/sweep/timings.csv."""

import csv
import json
import math
import pathlib
import sys
import time

import numpy as np

from smcstudy import native
from smcstudy.core import cosim
from smcstudy.core.cli import Parser, whole_steps
from smcstudy.core import drive as drive_variant
from smcstudy.core import inertia
from smcstudy.core import metrics
from smcstudy.engines import orchestrations
from smcstudy.sweep import progress
from smcstudy.sweep import front as sweep_front
from smcstudy.sweep import grid as sweep_grid

OUT = cosim.ROOT / "results" / "sweep"
WORK = cosim.ROOT / "target" / "sweep" / "work"
TIMINGS = cosim.ROOT / "target" / "sweep" / "timings.csv"
PACKAGE = pathlib.Path(__file__).resolve().parents[1]  # the smcstudy package, shipped to the workers
METRICS = ["rise_time_mean", "overshoot_pct", "rms_error", "rms_error_late", "peak_torque"] + metrics.CHATTERING \
    + ["torque_tv", "chattering_command", "rate_rms"]
TRAJECTORY = ["condition", "probe_spread", "min_sin_beta", "lambda_min", "max_tau_dist", "max_dtau_dist",
              "floor_rms"]
FIELDS = (["run_id", "scenario", "law", "point", "default", "mc", "plant"] + sweep_grid.GAINS
          + ["Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth", "status"]
          + METRICS + TRAJECTORY)
TEXT = ("run_id", "scenario", "law", "status", "condition")


def parse(argv, prog="python -m smcstudy sweep", description=None):
    p = Parser(prog=prog, description=description or __doc__.split("\n\n")[0])
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    p.add_argument("--laws", nargs="+", default=cosim.CONTROLLERS, choices=cosim.CONTROLLERS)
    p.add_argument("--mc", type=int, default=32, help="Monte-Carlo plants per gain point")
    p.add_argument("--seed", type=int, default=2016, help="seed of the Monte-Carlo draws")
    p.add_argument("--batch", type=int, default=4, help="runs per Dask task")
    p.add_argument("--budget", type=int, default=sweep_grid.BUDGET, help="gain points per law over all rounds")
    p.add_argument("--rounds", type=int, default=sweep_grid.ROUNDS, help="rounds (round 0 included)")
    p.add_argument("--heldout", type=int, default=sweep_grid.HELDOUT_PLANTS,
                   help="held-out plants (each with several disturbance seeds); 0: no held-out evaluation")
    p.add_argument("--timings", type=pathlib.Path, default=TIMINGS, help="where the wall times and workers go")
    p.add_argument("--out", type=pathlib.Path, default=OUT, help="where runs.csv and the report go")
    p.add_argument("--work", type=pathlib.Path, default=WORK, help="the runs as they finish (resumed from)")
    p.add_argument("--fresh", action="store_true", help="discard the results of a different earlier sweep")
    p.add_argument("--drive", action="store_true",
                   help="the loop with the Actuator and the Sensor at their defaults (docs/spec.md section 6)")
    p.add_argument("--step", type=float, default=cosim.STEP,
                   help=f"the communication step h [s] of the loops (default {cosim.STEP:g}; a whole number of "
                        f"steps in the {cosim.STOP:g} s run, 1e-4 to 1e-2)")
    p.add_argument("--mu", type=float, default=None,
                   help="with --drive: the Actuator's time constant mu [s] (default: its start value, docs/spec.md)")
    p.add_argument("--delay", type=float, default=None,
                   help="with --drive: the Actuator's pure delay [s] (default: its start value, docs/spec.md)")
    p.add_argument("--no-report", action="store_true")
    a = p.parse_args(argv)
    if a.mu is not None and (not a.drive or not 0 < a.mu <= 1):
        p.error("--mu needs --drive and a time constant in (0, 1] s")
    if a.delay is not None and (not a.drive or not 0 < a.delay <= 1):
        p.error("--delay needs --drive and a delay in (0, 1] s")
    a.actuator = drive_variant.overrides(a)
    if not 1e-4 <= a.step <= 1e-2 or not whole_steps(cosim.STOP, a.step):
        p.error(f"--step must be in [1e-4, 1e-2] s and divide the {cosim.STOP:g} s run into whole steps")
    if a.mc < 2:
        p.error("--mc must be at least 2 (paired comparisons need plants)")
    if not 0 <= a.seed < 2**32:
        p.error("--seed must be a whole number in [0, 2^32)")
    if min(a.batch, a.budget, a.rounds) < 1 or (a.workers is not None and a.workers < 1):
        p.error("--batch, --budget, --rounds and --workers must be at least 1")
    if a.heldout < 0 or a.heldout == 1:
        p.error("--heldout must be 0 (none) or at least 2")
    for name in ("out", "work"):
        d = getattr(a, name)
        if d.exists() and not d.is_dir():
            p.error(f"--{name} {d} is not a folder")
    return a


def defaults():
    return {law: cosim.start_values(law) for law in cosim.CONTROLLERS}


def prepare(out, cfg, fresh):
    """The runs already in out/runs.csv (by run_id), after checking they belong to `cfg`."""
    out.mkdir(parents=True, exist_ok=True)
    cfg_file, runs_file = out / "config.json", out / "runs.csv"
    if cfg_file.exists():
        old = json.loads(cfg_file.read_text())
        if old["id"] != cfg["id"]:
            if not fresh:
                raise SystemExit(f"{out} holds another sweep ({old['id']}, this is {cfg['id']}): "
                                 "pass --fresh to replace it, or --out another folder")
            runs_file.unlink(missing_ok=True)
    cfg_file.write_text(json.dumps(cfg, indent=1, sort_keys=True) + "\n")
    drop_partial_line(runs_file)
    return read_rows(runs_file)


def drop_partial_line(path):
    """A sweep killed while writing leaves half a row: cut it, so that run is redone."""
    if path.exists():
        data = path.read_bytes()
        if data and not data.endswith(b"\n"):
            path.write_bytes(data[:data.rfind(b"\n") + 1])


def read_rows(path):
    """The complete rows of runs.csv by run_id (the last one of a run_id wins). Each line is
    read on its own (no row spans lines: statuses are written on one line), so a damaged
    line, a stray quote or a row cut short, is dropped and its run redone, and cannot take
    the lines after it along."""
    if not path.exists():
        return {}
    with open(path, newline="") as f:
        lines = f.read().splitlines()
    if not lines:
        return {}
    header = next(csv.reader(lines[:1]))
    rows = {}
    for line in lines[1:]:
        try:
            values = next(csv.reader([line], strict=True))
        except (csv.Error, StopIteration):
            continue
        if len(values) == len(header):
            r = dict(zip(header, values))
            rows[r["run_id"]] = r
    return rows


def belongs(row, run):
    """Whether a finished row is the run's: every field of the run (parameters, plant,
    gains) equal, and a status. A row of another sweep (another seed, plants or gains) with
    the same run_id is not."""
    if not row.get("status"):
        return False
    for k, v in run.items():
        got = row.get(k)
        if got is None:
            return False
        if isinstance(v, str) or isinstance(v, bool):
            if got != str(v):
                return False
        else:
            try:
                x = float(got)
            except ValueError:
                return False
            if not (x == float(v) or (math.isnan(x) and math.isnan(float(v)))):
                return False
    return True


class Writer:
    """Appends rows to runs.csv as they come, each run_id once, and their wall time and
    worker to TIMINGS."""

    def __init__(self, path, done, timings):
        self.done = set(done)
        new = not path.exists() or path.stat().st_size == 0
        self.f = open(path, "a", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=FIELDS, extrasaction="ignore")
        if new:
            self.w.writeheader()
        timings.parent.mkdir(parents=True, exist_ok=True)
        new = not timings.exists()
        self.t = open(timings, "a", newline="")
        self.tw = csv.DictWriter(self.t, fieldnames=["run_id", "seconds", "worker"], extrasaction="ignore")
        if new:
            self.tw.writeheader()

    def write(self, rows):
        for r in rows:
            if r["run_id"] not in self.done:
                self.done.add(r["run_id"])
                self.w.writerow(r)
                self.tw.writerow(r)
        self.f.flush()
        self.t.flush()

    def close(self):
        self.f.close()
        self.t.close()


def client_for(args):
    import logging
    from distributed import Client, LocalCluster
    # Its notice of a closed connection (INFO) carries the closed comm's traceback; the sweep
    # reports a lost scheduler in its own line.
    logging.getLogger("distributed.batched").setLevel(logging.WARNING)
    if args.scheduler:
        return Client(args.scheduler), None
    import dask
    # Dask's nanny gives its workers MALLOC_TRIM_THRESHOLD_=65536, which turns off glibc's
    # adaptive mmap threshold: every array of a run's trace and metrics (0.2 MB and more) is
    # then mapped and unmapped afresh, 6 ms of a 40 ms run (measured). The workers hold a
    # run's arrays only while it runs: they keep glibc's defaults.
    with dask.config.set({"distributed.nanny.pre-spawn-environ.MALLOC_TRIM_THRESHOLD_": None}):
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                               dashboard_address=None)
    return Client(cluster), cluster


def ship(client, laws, drive, step, actuator):
    """Worker code and the laws' container FMUs (stepping their components at `step`, the
    Actuator's `actuator` parameters set), from this client to every worker."""
    from smcstudy.sweep import worker as sweep_worker
    client.upload_file(str(package_zip()))
    files = {law: orchestrations.build_container(law, drive, step, actuator).read_bytes() for law in laws}
    client.register_plugin(sweep_worker.LoopFMUs(files, native.build().read_bytes()))
    # Each worker imports the worker's code and loads every law's container before the first
    # task: a fixed cost of the sweep, not of its first runs.
    client.run(warm, list(laws))


def warm(laws, dask_worker=None):
    from smcstudy.sweep import worker as sweep_worker
    for law in laws:
        sweep_worker.loop(law, dask_worker.plugins[sweep_worker.PLUGIN].dirs)


def package_zip():
    """The smcstudy package as a zip for the workers (they see neither the repository nor
    its code; Dask puts an uploaded zip on their sys.path)."""
    import zipfile
    path = cosim.ROOT / "target" / "sweep" / "smcstudy.zip"
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w") as z:
        for f in sorted(PACKAGE.rglob("*.py")):
            z.write(f, f.relative_to(PACKAGE.parent))
    return path


def submit(client, todo, batch, target, step):
    from smcstudy.sweep import worker as sweep_worker
    futures = {}
    for i in range(0, len(todo), batch):
        chunk = todo[i:i + batch]
        f = client.submit(sweep_worker.run_batch, chunk, cosim.STOP, step, list(target), pure=False,
                          key=f"runs-{chunk[0]['run_id']}")
        futures[f] = chunk
    return futures


def collect(futures, writer, errors):
    from distributed import as_completed
    shown = progress.Progress(sum(len(chunk) for chunk in futures.values()))
    try:
        for f in as_completed(list(futures)):
            try:
                writer.write(f.result())
            except Exception as e:  # the task never finished: its workers died (KilledWorker) or similar
                errors.append(f"{type(e).__name__}: {e}")
            shown.add(len(futures[f]))
    except Exception as e:  # the scheduler went away
        errors.append(f"{type(e).__name__}: {e}")
    finally:
        shown.close()


class LostRuns(RuntimeError):
    """Runs that did not finish for reasons outside the FMUs (lost workers or scheduler):
    not results; a rerun resumes with them."""


class Runner:
    """Runs lists of runs on Dask (started on first need), appending rows as they come."""

    def __init__(self, args, done, say):
        self.args, self.done, self.say = args, done, say
        self.client = self.cluster = None
        self.target = [cosim.start_values(args.laws[0])[f"step_target[{i}]"] for i in (1, 2, 3)]
        self.ran, self.seconds = 0, 0.0

    def rows(self, runs):
        """The typed rows of `runs`, running those without a row that belongs to them."""
        todo = [r for r in runs if not belongs(self.done.get(r["run_id"], {}), r)]
        for r in todo:
            self.done.pop(r["run_id"], None)  # a foreign or broken row: redone, replaced
        if todo:
            self._run(todo)
        missing = [r["run_id"] for r in runs if not belongs(self.done.get(r["run_id"], {}), r)]
        if missing:
            raise LostRuns(f"{len(missing)} runs have no result after running (first {missing[0]})")
        return [_typed(self.done[r["run_id"]]) for r in runs]

    def _run(self, todo):
        if self.client is None:
            self.client, self.cluster = client_for(self.args)
            ship(self.client, self.args.laws, self.args.drive, self.args.step, self.args.actuator)
        t0 = time.perf_counter()
        writer = Writer(self.args.work / "runs.csv", self.done, self.args.timings)
        errors = []
        futures = submit(self.client, todo, self.args.batch, self.target, self.args.step)
        collect(futures, writer, errors)
        writer.close()
        self.done.update(read_rows(self.args.work / "runs.csv"))
        if errors:
            first = " ".join(errors[0].split())[:300]
            raise LostRuns(f"{len(errors)} sweep tasks were lost, not results (rerun to resume): {first}")
        self.ran += len(todo)
        self.seconds += time.perf_counter() - t0

    def close(self):
        self.say(f"  {self.ran} runs run now")
        if self.client is not None:
            try:
                workers = len(self.client.scheduler_info().get("workers", {}))
                self.say(f"  {self.ran} runs in {self.seconds:.1f} s: "
                         f"{self.ran / max(self.seconds, 1e-9):.1f} runs/s on {workers} workers")
            except Exception:  # no scheduler to ask any more
                pass
            self.client.close()
            if self.cluster is not None:
                self.cluster.close()


def quota(budget, have, rounds, rnd):
    """Points to add after round `rnd` so that the rest of the budget is spread evenly over
    the rounds left (all of it spent by the last round)."""
    left = rounds - 1 - rnd
    return 0 if left <= 0 else max(0, -(-(budget - have) // left))


def refine(runner, args, mc_plants, defaults, say):
    """The rounds: per law its points, rows, and one record per round (points, runs, front,
    hypervolume and its change)."""
    laws = args.laws
    pts = {law: sweep_grid.initial_points(law, defaults[law])[:args.budget] for law in laws}
    new = {law: list(range(len(pts[law]))) for law in laws}
    rows = {law: [] for law in laws}
    ref, hv, rounds = {}, {}, []
    limit = kb_limit(mc_plants, args.step)
    for rnd in range(args.rounds):
        batch = [r for law in laws for i in new[law]
                 for r in sweep_grid.runs_of(sweep_grid.SMOOTH, law, pts[law][i], i, mc_plants,
                                             default=(rnd == 0 and i == len(pts[law]) - 1))]
        if not batch:
            break
        say(f"  round {rnd}: {len(batch)} runs ({', '.join(f'{law} {len(new[law])}' for law in laws if new[law])} "
            "gain points)")
        got = runner.rows(batch)
        for law in laws:
            rows[law] += [r for r in got if r["law"] == law]
            fr = sweep_front.front(sweep_front.points(rows[law]))
            if fr and law not in ref:
                ref[law] = sweep_front.reference(fr)
            h = sweep_front.hypervolume(fr, ref[law]) if law in ref else 0.0
            change = abs(h - hv[law]) / hv[law] if hv.get(law) else ""
            rounds.append({"law": law, "round": rnd, "new_points": len(new[law]), "points": len(pts[law]),
                           "runs": len(rows[law]), "front_points": len(fr), "on_edge": len(on_edge(fr, pts[law])),
                           "hypervolume": float(f"{h:.4g}"), "change": float(f"{change:.2g}") if change != "" else ""})
            hv[law] = h
            add = sweep_front.refinements(fr, pts[law], quota(args.budget, len(pts[law]), args.rounds, rnd), limit)
            new[law] = list(range(len(pts[law]), len(pts[law]) + len(add)))
            pts[law] += add
    return rows, rounds


def kb_limit(mc_plants, step):
    """The sampled-data bound on a velocity gain at the start (beta = the plant's start
    value) for the least inertia among the plants: refinement does not extend Kb past it."""
    beta0 = cosim.start_values("SphericalMotor")["q0[2]"]
    return min(inertia.gain_bound(p["Ia"], p["Ic"], beta0, step) for p in mc_plants)


def on_edge(fr, known):
    """The front points with a gain at the largest or smallest value run for that gain."""
    out = []
    for p in fr:
        for g, v in sweep_front.gains_of(p).items():
            values = [k[g] for k in known if g in k]
            if v in (min(values), max(values)):
                out.append(p)
                break
    return out


def heldout(runner, args, rows, nominal, say):
    """The comparisons at equal error and the dominances where fronts share no error level
    (all points, and sliding-mode design points only): chosen on the selection plants,
    evaluated on held-out plants. -> {"all": {...}, "design": {...}}"""
    from smcstudy.sweep import compare as sc
    from smcstudy.sweep import dominance as sd
    sel = {law: sc.Table(rows[law]) for law in args.laws}
    plans, doms = {}, {}
    for key, design in (("all", False), ("design", True)):
        comps, fronts, dropped = sc.plan(sel, args.laws, design)
        apart = sc.apart(fronts, args.laws)
        resampled = sc.resampled_fronts(sel, args.laws, design)
        plans[key] = (comps, sc.selection_resamples(sel, args.laws, comps, design, resampled),
                      {"dropped": dropped, "apart": apart,
                       "without_front": [law for law in args.laws if not fronts[law]]})
        d = sd.plan(sel, fronts, apart)
        doms[key] = (d, sd.resamples(sel, d, design, resampled))
    need = {}
    for comps, res in [p[:2] for p in plans.values()] + list(doms.values()):
        for law, ps in sc.needed(comps, res).items():
            need.setdefault(law, set()).update(ps)
    if not args.heldout or not need:
        return {k: {"rows": [], "dominance": [], "planned": len(c), **d} for k, (c, _, d) in plans.items()}, []
    plants = sweep_grid.plants(args.heldout, args.seed + sweep_grid.HELDOUT_SEED_OFFSET, nominal,
                               sweep_grid.HELDOUT_SEEDS)
    by_point = {law: {int(r["point"]): r for r in rows[law]} for law in args.laws}
    runs = [r for law in args.laws for i in sorted(need.get(law, ()))
            for r in sweep_grid.runs_of(sweep_grid.HELDOUT, law, sweep_front.gains_of(by_point[law][i]), i, plants,
                                        by_point[law][i]["default"])]
    say(f"  held-out plants: {len(runs)} runs ({sum(len(v) for v in need.values())} gain points x {len(plants)} "
        "plant and seed pairs)")
    got = runner.rows(runs)
    held = {law: sc.Table([r for r in got if r["law"] == law]) for law in need}
    out = {}
    for key, (comps, res, facts) in plans.items():
        out[key] = {"rows": sc.evaluate(held, comps, res), "dominance": sd.evaluate(held, *doms[key]),
                    "planned": len(comps), **facts}
    return sc.decide(out), got


def robustness(runner, laws, rows, mc_plants):
    """Each law's default and knee point under the held disturbance, on the same plants."""
    from smcstudy.sweep import report as sweep_report
    runs = []
    for law in laws:
        agg = sweep_front.points(rows[law])
        chosen = [p for p in agg if p["default"]] + [sweep_report.knee(sweep_front.front(agg))]
        for p in chosen:
            if p is not None:
                runs += sweep_grid.runs_of(sweep_grid.HELD, law, sweep_front.gains_of(p), p["point"], mc_plants,
                                           p["default"])
    return runner.rows(list({r["run_id"]: r for r in runs}.values()))


def run(args, say=print):
    cfg = sweep_grid.config(args.laws, args.mc, args.seed, args.budget, args.rounds, args.drive, args.step,
                            args.actuator, args.heldout)
    cfg["heldout_plants"] = args.heldout
    done = prepare(args.work, cfg, args.fresh)
    plant = cosim.start_values("SphericalMotor")
    mc_plants = sweep_grid.plants(args.mc, args.seed, plant)
    say(f"  sweep {cfg['id']}: {len(done)} runs done before; per law {args.budget} gain points x "
        f"{args.mc} plants over {args.rounds} rounds, each run that tracks with its conditioning probe")
    runner = Runner(args, done, say)
    try:
        rows, rounds = refine(runner, args, mc_plants, defaults(), say)
        comparisons, held_rows = heldout(runner, args, rows, plant, say)
        held = robustness(runner, args.laws, rows, mc_plants)
    finally:
        runner.close()
    order = [r["run_id"] for law in args.laws for r in rows[law]] + [r["run_id"] for r in held_rows + held]
    args.out.mkdir(parents=True, exist_ok=True)
    rewrite(args.work / "runs.csv", args.out / "runs.csv", order)
    (args.out / "config.json").write_text((args.work / "config.json").read_text())
    write_rounds(args.out / "rounds.csv", rounds)
    return {"rows": [r for law in args.laws for r in rows[law]], "held": held, "heldout": held_rows,
            "comparisons": comparisons, "rounds": rounds, "mc": args.mc, "budget": args.budget,
            "heldout_plants": args.heldout, "kb_limit": kb_limit(mc_plants, args.step), "laws": args.laws,
            "drive": args.drive, "out": args.out, "step": args.step, "actuator": args.actuator,
            "ran": runner.ran, "seconds": runner.seconds}


def rewrite(src, dst, order):
    """dst: exactly the sweep's runs of src, in run order: the same bytes on every rerun."""
    raw = read_rows(src)
    with open(dst, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=FIELDS, extrasaction="ignore")
        w.writeheader()
        w.writerows(raw[i] for i in order)


def write_rounds(path, rounds):
    keys = ["law", "round", "new_points", "points", "runs", "front_points", "on_edge", "hypervolume", "change"]
    with open(path, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=keys)
        w.writeheader()
        w.writerows(rounds)


def _typed(row):
    out = {}
    for k, v in row.items():
        if k in TEXT:
            out[k] = v
        elif k == "default":
            out[k] = v == "True"
        else:
            out[k] = float(v) if v not in ("", None) else math.nan
    return out


def main(argv):
    args = parse(argv)
    try:
        result = run(args)
    except LostRuns as e:
        raise SystemExit(f"sweep: {e}")
    if not args.no_report:
        from smcstudy.sweep import report as sweep_report
        sweep_report.write(result, args.out)
    ok = np.mean([r["status"] == "ok" for r in result["rows"]])
    print(f"  {len(result['rows'])} runs in {args.out / 'runs.csv'}; {100 * ok:.1f}% tracked the step")


if __name__ == "__main__":
    main(sys.argv[1:])
