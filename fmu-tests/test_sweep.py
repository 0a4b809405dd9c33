"""The gain sweep on a real Dask cluster: a `dask scheduler` and two `dask worker`
processes on 127.0.0.1 that see neither the project's code nor its FMUs (they get both
from the client); one worker is killed in the middle; every run must be in the results
exactly once, and a rerun must resume with nothing left to do. Sweep runs are checked
against the same runs done by the study's master."""

import csv
import io
import math
import os
import signal
import socket
import subprocess
import sys
import time

import numpy as np
import pytest

import cosim
import gains
import orchestrations
import sweep_worker
import metrics
import sweep
import sweep_grid
import summary

SCRIPTS = os.path.join(os.path.dirname(__file__), "..", "scripts")
DASK = os.path.join(os.path.dirname(sys.executable), "dask")
ARGS = ["--laws", "SMC", "SaturationSMC", "--mc", "4", "--budget", "24", "--rounds", "3", "--batch", "1"]
LIMIT = 240  # s, for anything the test waits for


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bare_env():
    """No path to the project's code: the workers must get it from the client."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    return env


@pytest.fixture
def cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([DASK, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              cwd=tmp_path, env=bare_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    time.sleep(1.0)
    workers = []
    for name in ("a", "b"):
        d = tmp_path / f"worker-{name}"
        d.mkdir()
        # No nanny: a killed worker stays dead (a nanny would start a new one).
        w = subprocess.Popen([DASK, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                              "--name", name, "--local-directory", str(d)],
                             cwd=d, env=bare_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        workers.append(w)
    procs += workers
    try:
        yield address, workers
    finally:
        for p in procs:
            p.kill()
            p.wait(timeout=30)


def rows_in(path):
    """The complete rows of a CSV file another process may be appending to."""
    if not path.exists():
        return []
    text = path.read_text()
    complete = text[:text.rfind("\n") + 1]
    return list(csv.DictReader(io.StringIO(complete, newline="")))


def round0_ids():
    args = sweep.parse(ARGS)
    plants = sweep_grid.plants(args.mc, args.seed, summary.start_values("SphericalMotor"))
    return [r["run_id"] for law in args.laws
            for i, p in enumerate(sweep_grid.initial_points(law, sweep.defaults()[law]))
            for r in sweep_grid.runs_of(sweep_grid.SMOOTH, law, p, i, plants)]


def test_sweep_on_a_real_cluster_survives_a_killed_worker(cluster, tmp_path):
    address, workers = cluster
    out = tmp_path / "sweep"
    timings = tmp_path / "timings.csv"
    cmd = [sys.executable, os.path.join(SCRIPTS, "sweep.py"), "--scheduler", address, "--out", str(out),
           "--timings", str(timings), "--no-report"] + ARGS
    ids = round0_ids()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    t0 = time.monotonic()
    # Kill worker a once both workers have written rows and a sixth of the runs are done,
    # while the rest are queued or running.
    while True:
        done = rows_in(timings)
        if len(done) >= len(ids) // 6 and len({r["worker"] for r in done}) == 2:
            break
        assert p.poll() is None, p.stdout.read()
        assert time.monotonic() - t0 < LIMIT, "the sweep does not progress on both workers"
        time.sleep(0.05)
    workers[0].send_signal(signal.SIGKILL)
    killed_at = len(rows_in(out / "runs.csv"))
    log, _ = p.communicate(timeout=LIMIT)
    assert p.returncode == 0, log
    rows = rows_in(out / "runs.csv")
    got = [r["run_id"] for r in rows]
    assert len(got) == len(set(got)), "every run exactly once"
    assert set(ids) <= set(got), "every run of round 0"
    assert killed_at < len(got)
    assert len({r["worker"] for r in rows_in(timings)}) == 2  # a's rows before the kill, b finished the rest
    assert "worker" not in rows[0] and "seconds" not in rows[0], "no wall times or workers in the table"
    # The runs of the killed worker were rerun, not lost or recorded as failed.
    assert not [r for r in rows if "KilledWorker" in r["status"]]
    # Rerunning resumes: nothing left to do, the file byte for byte unchanged.
    before = (out / "runs.csv").read_bytes()
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=LIMIT)
    assert again.returncode == 0, again.stdout + again.stderr
    assert f"{len(got)} runs done before" in again.stdout and "  0 runs run now" in again.stdout
    assert (out / "runs.csv").read_bytes() == before


def test_sweep_runs_equal_the_study_master(tmp_path):
    """A few runs of a (local-cluster) sweep, redone by cosim.closed_loop with the same plant
    and gains: the same metrics (the container steps the same FMUs in the same order)."""
    out = tmp_path / "sweep"
    args = sweep.parse(["--laws", "SaturationSMC", "FuzzySMC", "--mc", "2", "--budget", "1", "--rounds", "1",
                        "--out", str(out), "--timings", str(tmp_path / "t.csv"), "--no-report", "--workers", "2"])
    rows = sweep.run(args)["rows"]
    target = np.array([summary.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
    ok = [r for r in rows if r["status"] == "ok"]
    picked = [ok[0], ok[len(ok) // 2], ok[-1]]
    assert len({r["law"] for r in picked}) == 2
    for r in picked:
        plant = {k: r[k] for k in ("Ia", "Ic", "disturbance_std", "disturbance_bandwidth")}
        plant["disturbance_seed"] = int(r["disturbance_seed"])
        plant["disturbance_kind"] = int(r["disturbance_kind"])
        values = {v: r[g] for g in gains.GAINS if not math.isnan(r[g]) for v in gains.variables(g)}
        m = metrics.compute(cosim.closed_loop(r["law"], plant, values), target)
        for k in ("rms_error_late", "chattering_rms", "chattering_tv", "peak_torque", "rise_time_mean"):
            assert r[k] == m[k], (r["run_id"], k, r[k], m[k])


def test_a_half_written_row_is_cut_and_its_run_redone(tmp_path):
    """A client killed while writing leaves half a row; resuming cuts it."""
    path = tmp_path / "runs.csv"
    path.write_text("run_id,status\nSMC/0/0,ok\nSMC/0/1,o")
    sweep.drop_partial_line(path)
    assert path.read_text() == "run_id,status\nSMC/0/0,ok\n"
    assert list(sweep.read_rows(path)) == ["SMC/0/0"]
    sweep.drop_partial_line(path)  # a complete file is left alone
    assert path.read_text() == "run_id,status\nSMC/0/0,ok\n"


COMMITTED = cosim.ROOT / "results" / "sweep" / "runs.csv"


def test_committed_sweep_rows_are_reproduced_byte_for_byte(tmp_path):
    """A few committed rows of results/sweep/runs.csv (fronts, held, scan), rerun with the
    FMUs built from this checkout and written as the sweep writes them: the same bytes. If
    this fails, the committed results are stale: rerun the main job (./scripts/run.sh)."""
    with open(COMMITTED, newline="") as f:
        lines = f.read().splitlines()
    rows = list(csv.DictReader(lines))
    kinds = [[r for r in rows if r["run_id"].startswith(p)] for p in ("smooth/", "held/", "scan/")]
    picked = [k[i] for k in kinds if k for i in (0, len(k) // 2, -1)]
    dirs = {}
    for law in {r["law"] for r in picked}:
        import zipfile
        d = tmp_path / law
        with zipfile.ZipFile(orchestrations.build_container(law)) as z:
            z.extractall(d)
        dirs[law] = d
    target = [summary.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)]
    for r in picked:
        run = sweep._typed({k: r[k] for k in sweep.FIELDS[:sweep.FIELDS.index("status")]})
        run["default"] = r["default"] == "True"
        for k in ("point", "mc", "disturbance_seed", "disturbance_kind"):
            run[k] = int(run[k])
        got = [_line(sweep_worker.run_one(run, cosim.STOP, cosim.STEP, target, dirs)) for _ in range(2)]
        want = lines[[i for i, x in enumerate(lines) if x.startswith(r["run_id"] + ",")][0]]
        assert got[0] == got[1], "a rerun in one process gives the same bytes"
        assert got[0] == want, (f"{r['run_id']}: the committed row differs from a rerun with these FMUs; "
                                "regenerate results/ with ./scripts/run.sh")


def _line(row):
    buf = io.StringIO(newline="")
    csv.DictWriter(buf, fieldnames=sweep.FIELDS, extrasaction="ignore").writerow(row)
    return buf.getvalue().rstrip("\r\n")
