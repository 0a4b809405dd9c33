"""Benchmark of the gain sweep (not a test): rewrites docs/sweep.md's sweep-bench block (kept
in results/blocks/sweep-bench.md). All numbers come from this one run on this machine.
`--tiny` runs every part at its smallest and prints the block without writing it (the test
that the generator still runs).

1. A sweep run against its floor, per law and loop kind (ideal; the drive, with the
   Actuator and Sensor): a small sweep on a LocalCluster of one worker, wall time from the
   first task submitted to the last row (loop, probe, metrics, Dask scheduling and
   transfer; the worker has loaded the code and the containers before), per run; against the
   C-only loops each of those runs needs (its loop, and its probe if it tracked the step;
   each the container stepped inside C over the whole run by one fmi2DoStep), timed here on
   the same runs. R = sweep run / its C-only loops; each measured twice, alternately, the
   faster of each used.
2. One closed loop at the defaults (8 s at 1 ms), one process: the container in C, the
   sweep's compiled per-step loop, the same loop through fmpy's ctypes wrappers, the
   study's fmpy master, and the metrics.
3. The sweep on two workers: runs per second and parallel efficiency."""

import hashlib
import pathlib
import re
import shutil
import statistics
import sys
import tempfile
import time
import zipfile

import numpy as np

from smcstudy import ROOT
from smcstudy.core import conditioning
from smcstudy.core import cosim
from smcstudy.core.cli import Parser
from smcstudy.core.loop import Loop
from smcstudy.engines import orchestrations
from smcstudy.reports import readme
from smcstudy.sweep import replay
from smcstudy.sweep import runner as sweep
from smcstudy.sweep import worker as sweep_worker

LAWS = ["SMC", "FuzzySMC"]
REPS = 5
N, H = round(cosim.STOP / cosim.STEP), cosim.STEP
# Per law and loop kind: enough runs that the set-up (first loads) is a small part of the
# wall time, which includes it; no held-out plants (the fronts' runs only).
R_ARGS = ["--budget", "10", "--rounds", "2", "--mc", "24", "--batch", "4", "--heldout", "0", "--no-report"]
TWO_ARGS = ["--budget", "12", "--rounds", "2", "--mc", "16", "--batch", "4", "--heldout", "0", "--no-report"]
TINY_ARGS = ["--budget", "2", "--rounds", "1", "--mc", "2", "--batch", "2", "--heldout", "0", "--no-report"]
# The code whose cost the block measures: the block names their digest, and
# fmu-tests/test_docs.py fails when it is not theirs (the block is then stale).
CODE = ["smcstudy/native/native.c", "smcstudy/native/__init__.py", "smcstudy/core/loop.py", "smcstudy/sweep/worker.py",
        "smcstudy/engines/orchestrations.py",
        "smcstudy/core/metrics.py", "smcstudy/core/conditioning.py", "smcstudy/sweep/runner.py",
        "smcstudy/bench/sweep_bench.py"]
CODE_MARK = re.compile(r"<!-- measured code digest ([0-9a-f]{16}) -->")


def FULL(loop):
    return sweep_worker.outputs(loop.vr, "full")


def code_digest():
    h = hashlib.sha256()
    for f in CODE:
        h.update(f.encode() + b"\0" + (ROOT / "scripts" / f).read_bytes())
    return h.hexdigest()[:16]


def container_dir(law, drive=False):
    d = pathlib.Path(tempfile.mkdtemp())
    path = orchestrations.container_path(law, drive)
    if not path.is_file():  # the main job makes it; after packaging alone it is not there yet
        orchestrations.build_container(law, drive)
    with zipfile.ZipFile(path) as z:
        z.extractall(d)
    return d


def c_only(loop, values, stop=cosim.STOP):
    """The container steps the whole run inside C (its internal steps): one fmi2DoStep."""
    loop.run(values, H, H, FULL(loop))  # leaves it used: the next start resets it
    f = loop.fmu
    f.reset()
    f.setupExperiment(startTime=0.0, stopTime=stop)
    f.enterInitializationMode()
    loop._set(values)
    f.exitInitializationMode()
    t0 = time.perf_counter()
    try:
        f.doStep(0.0, stop)
    except Exception:  # a run that fails stops there, in C as in the sweep
        loop.state = "failed"
    return time.perf_counter() - t0


def sweep_once(args, workers):
    """(every row it ran, wall seconds from the first task submitted to the last row) of one
    fresh sweep on a LocalCluster."""
    out = pathlib.Path(tempfile.mkdtemp())
    try:
        a = sweep.parse(args + ["--workers", str(workers), "--out", str(out), "--work", str(out / "work"),
                                "--timings", str(out / "timings.csv")])
        result = sweep.run(a, say=lambda line: None)
        rows = list({r["run_id"]: r for r in result["rows"] + result["held"] + result["heldout"]}.values())
        assert len(rows) == result["ran"], (len(rows), result["ran"])
        return rows, result["seconds"]
    finally:
        shutil.rmtree(out, ignore_errors=True)


def floor_of_runs(law, drive, rows):
    """Seconds of the C-only loops every row needs (the run's, and its probe's if it tracked:
    sweep_worker.run_one probes only those), in this process."""
    loop = Loop(container_dir(law, drive))
    beta0 = float(loop.start[sweep_worker.PROBE_ANGLE])
    total = 0.0
    for row in rows:
        run = replay.run_of({k: str(v) for k, v in row.items()})
        total += c_only(loop, sweep_worker.start_values(run))
        if row["status"] == "ok":
            total += c_only(loop, sweep_worker.start_values(run, conditioning.probe_start(beta0)))
    return total


def ratios(laws, sweep_args, reps=2):
    """{(law, drive): (runs, runs probed, sweep ms per run, its C-only loops ms per run)}. The host's load
    on the other vCPU moves either by tens of percent from minute to minute: each is
    measured `reps` times, alternating with the other, and the faster of each is used."""
    out = {}
    for law in laws:
        for drive in (False, True):
            args = sweep_args + ["--laws", law] + (["--drive"] if drive else [])
            walls, floors = [], []
            for _ in range(reps):
                rows, wall = sweep_once(args, 1)
                walls.append(wall)
                floors.append(floor_of_runs(law, drive, rows))
            probed = sum(r["status"] == "ok" for r in rows)
            out[(law, drive)] = (len(rows), probed, 1e3 * min(walls) / len(rows), 1e3 * min(floors) / len(rows))
    return out


def ctypes_loop(loop):
    loop.run({}, H, H, FULL(loop))
    f = loop.fmu
    f.reset()
    f.setupExperiment(startTime=0.0, stopTime=cosim.STOP)
    f.enterInitializationMode()
    f.exitInitializationMode()
    vrs = list(loop.reads(FULL(loop)))
    t0 = time.perf_counter()
    out = np.empty((N + 1, len(vrs)))
    out[0] = f.getReal(vrs)
    for k in range(N):
        f.doStep(k * H, H)
        out[k + 1] = f.getReal(vrs)
    return time.perf_counter() - t0


def timed(fn):
    t0 = time.perf_counter()
    fn()
    return time.perf_counter() - t0


def per_loop(laws, reps):
    target = np.array([cosim.start_values(laws[0])[f"step_target[{i}]"] for i in (1, 2, 3)])
    rows = {}
    for law in laws:
        loop = Loop(container_dir(law))
        trace = loop.run({}, cosim.STOP, H, FULL(loop))
        for name, fn in [("container stepped in C over the whole run", lambda: c_only(loop, {})),
                         ("the sweep's loop: compiled, doStep + getReal of the outputs per step",
                          lambda: timed(lambda: loop.run({}, cosim.STOP, H, FULL(loop)))),
                         ("the same loop through fmpy's ctypes wrappers", lambda: ctypes_loop(loop)),
                         ("the study's fmpy master (two FMUs, extracted per run)",
                          lambda: timed(lambda: cosim.closed_loop(law))),
                         ("metrics of one run", lambda: timed(lambda: sweep_worker.evaluate(trace, H, target)))]:
            rows.setdefault(name, {})[law] = statistics.median(fn() for _ in range(reps))
    return rows


def report(r, loops, two):
    lines = ["Measured by `python -m smcstudy bench-sweep` (scripts/smcstudy/bench/sweep_bench.py; one run, this "
             "machine).", "",
             "| a sweep run on 1 worker | runs | of them probed | sweep run [ms] | its C-only loops [ms] | R |", "|---|---|---|---|---|---|"]
    for (law, drive), (n, probed, run, floor) in r.items():
        lines.append(f"| {law}, {'drive' if drive else 'ideal'} loop | {n} | {probed} | {run:.1f} | {floor:.1f} | "
                     f"{run / floor:.2f} |")
    lines.append("")
    lines += [f"- {law}, {'drive' if drive else 'ideal'} loop: sweep run / its C-only loops (its loop, and its probe "
              f"if it tracked) = {run / floor:.2f}" for (law, drive), (n, probed, run, floor) in r.items()]
    laws = list(next(iter(loops.values())))
    lines += ["", "| one closed loop at the defaults, 8 s at 1 ms, one process | "
              + " | ".join(f"{law} [ms]" for law in laws) + " |", "|---|" + "---|" * len(laws)]
    for name, v in loops.items():
        lines.append(f"| {name} | " + " | ".join(f"{1e3 * v[law]:.1f}" for law in laws) + " |")
    (n1, s1), (n2, s2) = two[1], two[2]
    r1, r2 = n1 / s1, n2 / s2
    lines += ["", f"- The sweep of every law ({n2} runs) on 2 workers: {r2:.1f} runs/s; on 1 worker {r1:.1f} runs/s; "
              f"parallel efficiency {100 * r2 / (2 * r1):.0f}% (runs per second with 2 / twice those with 1)."]
    return lines


def parse(argv):
    p = Parser(prog="python -m smcstudy bench-sweep", description=__doc__.split("\n\n")[0])
    p.add_argument("--tiny", action="store_true", help="every part at its smallest; print, write nothing")
    return p.parse_args(argv)


def main(argv=()):
    args = parse(argv)
    laws, reps = (LAWS[:1], 1) if args.tiny else (LAWS, REPS)
    r = ratios(laws, TINY_ARGS if args.tiny else R_ARGS, 1 if args.tiny else 2)
    loops = per_loop(laws, reps)
    two_args = (TINY_ARGS + ["--laws", "SMC"]) if args.tiny else TWO_ARGS
    two = {}
    for w in (1, 2):
        rows, wall = sweep_once(two_args, w)
        two[w] = (len(rows), wall)
    text = "\n".join(report(r, loops, two) + [f"<!-- measured code digest {code_digest()} -->"]) + "\n"
    if not args.tiny:
        readme.replace_block("sweep-bench", text)
    print(text)


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
