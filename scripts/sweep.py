"""The gain sweep on Dask: every law's attenuation gains on a grid (sweep_grid.py), each
point against the same Monte-Carlo plants, one closed loop per run in the law's container
FMU (sweep_worker.py), then the trade-off report (sweep_report.py).

By default an in-process LocalCluster uses this machine's cores; --scheduler ADDRESS runs
the same sweep on an existing cluster (the workers get the FMUs and the worker code from
this client). Rows are appended to results/sweep/runs.csv as runs finish; rerunning the
same sweep resumes (finished runs, failed ones included, are not repeated). A run whose
FMU fails is recorded with the reason; a run whose worker dies is rerun by Dask on another
worker, and recorded as failed if that keeps happening."""

import argparse
import csv
import json
import math
import pathlib
import sys
import threading
import time

import numpy as np

import cosim
import orchestrations
import summary
import sweep_grid

OUT = cosim.ROOT / "results" / "sweep"
SCRIPTS = pathlib.Path(__file__).resolve().parent
WORKER_CODE = ["metrics.py", "gains.py", "sweep_worker.py"]  # uploaded to the workers, in this order
FIELDS = (["run_id", "law", "point", "default", "mc"] + sweep_grid.GAINS
          + ["Ia", "Ic", "disturbance_std", "disturbance_seed", "status", "rise_time_mean", "overshoot_pct",
             "rms_error", "rms_error_late", "peak_torque", "chattering_tv", "hf_torque_rms", "seconds", "worker"])


def parse(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--scheduler", help="address of a running Dask scheduler (default: a LocalCluster here)")
    p.add_argument("--workers", type=int, default=None, help="LocalCluster workers (default: one per core)")
    p.add_argument("--laws", nargs="+", default=cosim.CONTROLLERS, choices=cosim.CONTROLLERS)
    p.add_argument("--scale", type=float, default=1.0, help="points per gain axis x this")
    p.add_argument("--mc", type=int, default=16, help="Monte-Carlo plants per gain point")
    p.add_argument("--seed", type=int, default=2016, help="seed of the Monte-Carlo draws")
    p.add_argument("--batch", type=int, default=4, help="runs per Dask task")
    p.add_argument("--out", type=pathlib.Path, default=OUT)
    p.add_argument("--fresh", action="store_true", help="discard the results of a different earlier sweep")
    p.add_argument("--no-report", action="store_true")
    return p.parse_args(argv)


def defaults():
    return {law: summary.start_values(law) for law in cosim.CONTROLLERS}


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
    if not path.exists():
        return {}
    with open(path, newline="") as f:
        return {r["run_id"]: r for r in csv.DictReader(f)}


class Writer:
    """Appends rows to runs.csv as they come, each run_id once."""

    def __init__(self, path, done):
        self.done = set(done)
        new = not path.exists() or path.stat().st_size == 0
        self.f = open(path, "a", newline="")
        self.w = csv.DictWriter(self.f, fieldnames=FIELDS, extrasaction="ignore")
        if new:
            self.w.writeheader()

    def write(self, rows):
        for r in rows:
            if r["run_id"] not in self.done:
                self.done.add(r["run_id"])
                self.w.writerow(r)
        self.f.flush()

    def close(self):
        self.f.close()


def client_for(args):
    from distributed import Client, LocalCluster
    if args.scheduler:
        return Client(args.scheduler), None
    cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True,
                           dashboard_address=None)
    return Client(cluster), cluster


def ship(client, laws):
    """Worker code and the laws' container FMUs, from this client to every worker."""
    import sweep_worker
    for name in WORKER_CODE:
        client.upload_file(str(SCRIPTS / name))
    files = {law: orchestrations.build_container(law).read_bytes() for law in laws}
    client.register_plugin(sweep_worker.LoopFMUs(files))


def submit(client, todo, batch, target):
    import sweep_worker
    futures = {}
    for i in range(0, len(todo), batch):
        chunk = todo[i:i + batch]
        f = client.submit(sweep_worker.run_batch, chunk, cosim.STOP, cosim.STEP, list(target), pure=False,
                          key=f"runs-{chunk[0]['run_id']}")
        futures[f] = chunk
    return futures


def collect(futures, writer):
    from distributed import as_completed
    for f in as_completed(list(futures)):
        try:
            rows = f.result()
        except Exception as e:  # the task never finished: its workers died (KilledWorker) or similar
            rows = [{**r, "status": f"failed: {type(e).__name__}: {e}"} for r in futures[f]]
        writer.write(rows)


def run(args, say=print):
    cfg = sweep_grid.config(args.laws, args.scale, args.mc, args.seed)
    done = prepare(args.out, cfg, args.fresh)
    plant = summary.start_values("SphericalMotor")
    all_runs = sweep_grid.runs(args.laws, args.scale, args.mc, args.seed, defaults(), plant)
    todo = [r for r in all_runs if r["run_id"] not in done]
    say(f"  sweep {cfg['id']}: {len(all_runs)} runs, {len(done)} done before, {len(todo)} to run")
    if todo:
        from distributed import progress
        client, cluster = client_for(args)
        try:
            ship(client, args.laws)
            t0 = time.perf_counter()
            target = [summary.start_values(args.laws[0])[f"step_target[{i}]"] for i in (1, 2, 3)]
            futures = submit(client, todo, args.batch, target)
            writer = Writer(args.out / "runs.csv", done)
            collector = threading.Thread(target=collect, args=(futures, writer))
            collector.start()
            progress(list(futures))
            collector.join()
            writer.close()
            wall = time.perf_counter() - t0
            say(f"\n  {len(todo)} runs in {wall:.1f} s: {len(todo) / wall:.1f} runs/s on "
                f"{len(client.scheduler_info()['workers'])} workers")
        finally:
            client.close()
            if cluster is not None:
                cluster.close()
    rows = read_rows(args.out / "runs.csv")
    missing = [r["run_id"] for r in all_runs if r["run_id"] not in rows]
    if missing:
        raise RuntimeError(f"{len(missing)} runs are missing from {args.out / 'runs.csv'}: {missing[:5]}")
    return [_typed(rows[r["run_id"]]) for r in all_runs]


def _typed(row):
    out = {}
    for k, v in row.items():
        if k in ("run_id", "law", "status", "worker"):
            out[k] = v
        elif k == "default":
            out[k] = v == "True"
        else:
            out[k] = float(v) if v not in ("", None) else math.nan
    return out


def main(argv):
    args = parse(argv)
    rows = run(args)
    if not args.no_report:
        import sweep_report
        sweep_report.write(rows, args.out)
    ok = np.mean([r["status"] == "ok" for r in rows])
    print(f"  {len(rows)} runs in {args.out / 'runs.csv'}; {100 * ok:.1f}% tracked the step")


if __name__ == "__main__":
    main(sys.argv[1:])
