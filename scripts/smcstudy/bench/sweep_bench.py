"""Benchmark of the gain sweep (not a test): rewrites docs/sweep.md's sweep-bench block (kept
in results/blocks/sweep-bench.md). All numbers come from this one run on this machine.
`--tiny` runs every part at its smallest and prints the block without writing it (the test
that the generator still runs).

1. One closed loop (8 s at 1 ms), one process, no Dask: the container FMU stepped inside
   C over the whole run (the C-ABI floor of this loop), the sweep's cffi loop, the same
   loop through fmpy's ctypes wrappers, the study's fmpy master, and the metrics.
2. The machine: the sweep's loop and the C-only loop in one process and in two at once.
3. The sweep itself on LocalClusters of 1 and 2 workers: runs per second, parallel
   efficiency, and what a 100x larger sweep takes per core."""

import multiprocessing as mp
import pathlib
import re
import shutil
import statistics
import sys
import tempfile
import time
import zipfile

import numpy as np

from smcstudy.core import cosim
from smcstudy.core.cli import Parser
from smcstudy.engines import orchestrations
from smcstudy.reports import readme
from smcstudy.sweep import sweep
from smcstudy.sweep import sweep_worker

LAWS = ["SMC", "FuzzySMC"]
REPS = 5
N, H = round(cosim.STOP / cosim.STEP), cosim.STEP
# Big enough that the set-up (uploading code and FMUs, first loads: about a second) is a
# small part of the wall time, which includes it; no held-out plants (the fronts' runs only).
SWEEP_ARGS = ["--budget", "12", "--rounds", "2", "--mc", "16", "--batch", "4", "--heldout", "0", "--no-report"]
TINY_ARGS = ["--laws", "SMC", "--budget", "2", "--rounds", "1", "--mc", "2", "--batch", "2", "--heldout", "0",
             "--no-report"]


def loop_for(law):
    d = pathlib.Path(tempfile.mkdtemp())
    path = orchestrations.container_path(law)
    if not path.is_file():  # the main job makes it; after packaging alone it is not there yet
        orchestrations.build_container(law)
    with zipfile.ZipFile(path) as z:
        z.extractall(d)
    return sweep_worker.Loop(d)


def start(loop):
    loop.run({}, H, H)  # leaves it used: the next start resets it
    f = loop.fmu
    f.reset()
    f.setupExperiment(startTime=0.0, stopTime=cosim.STOP)
    f.enterInitializationMode()
    f.exitInitializationMode()
    return f


def native(loop):
    """The container steps the whole run in C (its internal 1 ms steps): no Python per step."""
    f = start(loop)
    t0 = time.perf_counter()
    f.doStep(0.0, cosim.STOP)
    return time.perf_counter() - t0


def cffi_loop(loop):
    t0 = time.perf_counter()
    loop.run({}, cosim.STOP, H)
    return time.perf_counter() - t0


def ctypes_loop(loop):
    f = start(loop)
    vrs = list(loop.out_vr)
    t0 = time.perf_counter()
    out = np.empty((N + 1, len(vrs)))
    out[0] = f.getReal(vrs)
    for k in range(N):
        f.doStep(k * H, H)
        out[k + 1] = f.getReal(vrs)
    return time.perf_counter() - t0


def master(law):
    t0 = time.perf_counter()
    cosim.closed_loop(law)
    return time.perf_counter() - t0


def metrics_time(loop):
    trace = loop.run({}, cosim.STOP, H)
    target = np.array([1.0, 1.0 + np.pi / 4, 1.0])
    t0 = time.perf_counter()
    sweep_worker.evaluate(trace, H, target)
    return time.perf_counter() - t0


def per_run(laws=LAWS, reps=REPS):
    rows = {}
    for law in laws:
        loop = loop_for(law)
        for name, fn in [("container stepped in C over the whole run", lambda: native(loop)),
                         ("the sweep's loop: cffi, doStep + getReal of the outputs per step", lambda: cffi_loop(loop)),
                         ("the same loop through fmpy's ctypes wrappers", lambda: ctypes_loop(loop)),
                         ("the study's fmpy master (two FMUs, extracted per run)", lambda: master(law)),
                         ("metrics of one run", lambda: metrics_time(loop))]:
            rows.setdefault(name, {})[law] = statistics.median(fn() for _ in range(reps))
    return rows


def _scaling_worker(args):
    law, kind, reps = args
    loop = loop_for(law)
    fn = native if kind == "native" else cffi_loop
    fn(loop)
    return statistics.median(fn(loop) for _ in range(reps))


def scaling(law="SMC", reps=2 * REPS):
    """Time per run of each loop alone, and with two processes running it at once."""
    out = {}
    ctx = mp.get_context("spawn")
    for kind in ("native", "cffi"):
        with ctx.Pool(1) as p:
            alone = p.map(_scaling_worker, [(law, kind, reps)])[0]
        with ctx.Pool(2) as p:
            pair = statistics.mean(p.map(_scaling_worker, [(law, kind, reps)] * 2))
        out[kind] = (alone, pair, alone / pair)
    return out


def throughput(workers, sweep_args=SWEEP_ARGS):
    out = pathlib.Path(tempfile.mkdtemp())
    try:
        args = sweep.parse(sweep_args + ["--workers", str(workers), "--out", str(out), "--work", str(out / "work")])
        lines = []
        sweep.run(args, say=lines.append)
        m = re.search(r"(\d+) runs in ([\d.]+) s", "\n".join(lines))
        return int(m.group(1)), float(m.group(2))
    finally:
        shutil.rmtree(out, ignore_errors=True)


def report(rows, scale, thr, reps, default_runs):
    (n1, s1), (n2, s2) = thr[1], thr[2]
    r1, r2 = n1 / s1, n2 / s2
    native_t = rows["container stepped in C over the whole run"]
    laws = list(native_t)
    lines = ["Measured by `python -m smcstudy bench-sweep` (scripts/smcstudy/bench/sweep_bench.py; one run, this "
             "machine).", "",
             "| one closed loop, 8 s at 1 ms, one process | " + " | ".join(f"{law} [ms]" for law in laws) + " |",
             "|---|" + "---|" * len(laws)]
    for name, v in rows.items():
        lines.append(f"| {name} | " + " | ".join(f"{1e3 * v[law]:.1f}" for law in laws) + " |")
    lines += ["", "| this machine, SMC loop | alone [ms per run] | two processes at once [ms per run, each] | "
              "speed of each of the two, relative |", "|---|---|---|---|"]
    for kind, label in (("native", "C only (the container over the whole run)"), ("cffi", "the sweep's loop")):
        a, p, rel = scale[kind]
        lines.append(f"| {label} | {1e3 * a:.1f} | {1e3 * p:.1f} | {rel:.2f} |")
    eff = r2 / (2 * r1)
    per_run_1 = s1 / n1
    lines += ["", "| the sweep on a LocalCluster (wall time from shipping the code and FMUs to the last row) | runs | "
              "wall [s] | runs per second |", "|---|---|---|---|",
              *[f"| {w} worker{'s' if w > 1 else ''}, run {i // 2 + 1} | {n} | {s:.1f} | {n / s:.1f} |"
                for i, (w, (n, s)) in enumerate(reps)], "",
              f"- The faster run of each: 1 worker {r1:.1f} runs/s, 2 workers {r2:.1f} runs/s.",
              f"- Parallel efficiency from 1 to 2 workers: {100 * eff:.0f}% (runs per second with 2 / twice those with "
              f"1). The machine itself gives {100 * scale['native'][2]:.0f}% to the C-only loop and "
              f"{100 * scale['cffi'][2]:.0f}% to the sweep's loop when two processes run it at once, without Dask.",
              f"- Per run with 1 worker: {1e3 * per_run_1:.1f} ms, {per_run_1 / native_t['SMC']:.1f}x the C-only loop "
              f"of SMC ({1e3 * native_t['SMC']:.1f} ms) measured here.",
              f"- The default sweep's fronts (at most {default_runs} runs) at the 1-worker rate takes {default_runs / r1 / 60:.1f} min "
              f"per core; a 100x larger one {100 * default_runs / r1 / 3600:.1f} h per core "
              f"({100 * default_runs / r2 / 3600:.1f} h on this machine's 2 workers)."]
    return lines


def parse(argv):
    p = Parser(prog="python -m smcstudy bench-sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--tiny", action="store_true", help="every part at its smallest; print, write nothing")
    return p.parse_args(argv)


def main(argv=()):
    args = parse(argv)
    laws, reps = (LAWS[:1], 1) if args.tiny else (LAWS, REPS)
    rows = per_run(laws, reps)
    scale = scaling(reps=1 if args.tiny else 2 * REPS)
    # The host's load on the other vCPU moves these by tens of percent from run to run: each
    # twice, alternating, and the faster of the two is used.
    sweep_args = TINY_ARGS if args.tiny else SWEEP_ARGS
    reps_thr = [(w, throughput(w, sweep_args)) for _ in range(1 if args.tiny else 2) for w in (1, 2)]
    thr = {w: max((t for v, t in reps_thr if v == w), key=lambda t: t[0] / t[1]) for w in (1, 2)}
    cfg = sweep.parse([])
    default_runs = len(cfg.laws) * cfg.budget * cfg.mc  # the fronts' budget, at most
    text = "\n".join(report(rows, scale, thr, reps_thr, default_runs)) + "\n"
    if not args.tiny:
        readme.replace_block("sweep-bench", text)
    print(text)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
