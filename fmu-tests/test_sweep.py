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
import sysconfig
import time

import numpy as np
import pytest

from smcstudy.core import cosim
from smcstudy.core import gains
from smcstudy.core import metrics
from smcstudy.sweep import runner as sweep
from smcstudy.sweep import grid as sweep_grid

from conftest import cli, cli_env

DASK = os.path.join(os.path.dirname(sys.executable), "dask")
DASK_CMD = [sys.executable, "-S", DASK]
ARGS = ["--laws", "SMC", "SaturationSMC", "--mc", "4", "--budget", "24", "--rounds", "3", "--batch", "1",
        "--heldout", "0"]
LIMIT = 240  # s, for anything the test waits for


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def bare_env():
    """No path to the project's code: the workers must get it from the client. They run under
    `python -S` (DASK_CMD) with the venv's packages on PYTHONPATH: without `site`, the .pth file
    of the editable install of smcstudy (scripts/venv.sh) is not read."""
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = sysconfig.get_paths()["purelib"]
    return env


@pytest.fixture
def cluster(tmp_path):
    port = free_port()
    address = f"tcp://127.0.0.1:{port}"
    procs = [subprocess.Popen([*DASK_CMD, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              cwd=tmp_path, env=bare_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    time.sleep(1.0)
    workers = []
    for name in ("a", "b"):
        d = tmp_path / f"worker-{name}"
        d.mkdir()
        # No nanny: a killed worker stays dead (a nanny would start a new one).
        w = subprocess.Popen([*DASK_CMD, "worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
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
    plants = sweep_grid.plants(args.mc, args.seed, cosim.start_values("SphericalMotor"))
    return [r["run_id"] for law in args.laws
            for i, p in enumerate(sweep_grid.initial_points(law, sweep.defaults()[law]))
            for r in sweep_grid.runs_of(sweep_grid.SMOOTH, law, p, i, plants)]


def test_sweep_on_a_real_cluster_survives_a_killed_worker(cluster, tmp_path):
    address, workers = cluster
    out, work = tmp_path / "sweep", tmp_path / "work"
    timings = tmp_path / "timings.csv"
    cmd = cli("sweep", "--scheduler", address, "--out", str(out), "--work", str(work),
              "--timings", str(timings), "--no-report") + ARGS
    ids = round0_ids()
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=cli_env())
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
    killed_at = len(rows_in(work / "runs.csv"))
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
    again = subprocess.run(cmd, capture_output=True, text=True, timeout=LIMIT, env=cli_env())
    assert again.returncode == 0, again.stdout + again.stderr
    assert f"{len(got)} runs done before" in again.stdout and "  0 runs run now" in again.stdout
    assert (out / "runs.csv").read_bytes() == before


def test_sweep_runs_equal_the_study_master(tmp_path):
    """A few runs of a (local-cluster) sweep, redone by cosim.closed_loop with the same plant
    and gains: the same metrics (the container steps the same FMUs in the same order)."""
    out = tmp_path / "sweep"
    args = sweep.parse(["--laws", "SaturationSMC", "FuzzySMC", "--mc", "2", "--budget", "1", "--rounds", "1",
                        "--out", str(out), "--work", str(tmp_path / "work"), "--timings", str(tmp_path / "t.csv"),
                        "--no-report", "--workers", "2", "--heldout", "0"])
    rows = sweep.run(args)["rows"]
    target = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
    ok = [r for r in rows if not r["status"].startswith("failed")]  # runs with metrics
    picked = [ok[0], ok[len(ok) // 2], ok[-1]]
    assert len({r["law"] for r in picked}) == 2
    for r in picked:
        plant = {k: r[k] for k in ("Ia", "Ic", "disturbance_std", "disturbance_bandwidth")}
        plant["disturbance_seed"] = int(r["disturbance_seed"])
        plant["disturbance_kind"] = int(r["disturbance_kind"])
        values = {v: r[g] for g in gains.GAINS if not math.isnan(r[g]) for v in gains.variables(g)}
        m = metrics.resolved_row(metrics.compute(cosim.closed_loop(r["law"], plant, values), target))
        for k in ("rms_error_late", "chattering_rms", "chattering_tv", "peak_torque", "rise_time_mean"):
            assert r[k] == m[k], (r["run_id"], k, r[k], m[k])


def test_drive_sweep_runs_equal_the_study_master_with_the_drive(tmp_path):
    """Runs of a --drive sweep, redone by cosim.closed_loop with the Actuator and Sensor at
    their defaults: the applied torque's metrics, the command's chattering and the rate RMS."""
    args = sweep.parse(["--drive", "--laws", "SMC", "--mc", "2", "--budget", "9", "--rounds", "1",
                        "--out", str(tmp_path / "sweep"), "--work", str(tmp_path / "work"),
                        "--timings", str(tmp_path / "t.csv"), "--no-report", "--workers", "2", "--heldout", "0"])
    rows = [r for r in sweep.run(args)["rows"] if r["status"] == "ok"]
    target = np.array([cosim.start_values("SMC")[f"step_target[{i}]"] for i in (1, 2, 3)])
    assert rows
    for r in (rows[0], rows[-1]):
        plant = {k: r[k] for k in ("Ia", "Ic", "disturbance_std", "disturbance_bandwidth")}
        plant.update(disturbance_seed=int(r["disturbance_seed"]), disturbance_kind=int(r["disturbance_kind"]))
        loop = cosim.closed_loop("SMC", plant, {v: r["K"] for v in gains.variables("K")},
                                 parasitics={"Actuator": {}, "Sensor": {}})
        applied = metrics.compute({**loop, "tau": loop["tau_in"]}, target)
        late = loop["time"] >= metrics.STEP_WINDOW - 1e-12
        want = {"rms_error_late": applied["rms_error_late"], "chattering_rms": applied["chattering_rms"],
                "chattering_command": metrics.compute(loop, target)["chattering_rms"],
                "rate_rms": metrics.rate_rms(loop["tau_in"], cosim.STEP, late)}
        for k, v in want.items():
            assert r[k] == metrics.resolved(v), (r["run_id"], k, r[k], v)
        assert r["chattering_command"] > r["chattering_rms"]  # the actuator's lags filter the command


def test_a_half_written_row_is_cut_and_its_run_redone(tmp_path):
    """A client killed while writing leaves half a row; resuming cuts it."""
    path = tmp_path / "runs.csv"
    path.write_text("run_id,status\nSMC/0/0,ok\nSMC/0/1,o")
    sweep.drop_partial_line(path)
    assert path.read_text() == "run_id,status\nSMC/0/0,ok\n"
    assert list(sweep.read_rows(path)) == ["SMC/0/0"]
    sweep.drop_partial_line(path)  # a complete file is left alone
    assert path.read_text() == "run_id,status\nSMC/0/0,ok\n"


SMALL = ["--laws", "SMC", "--mc", "2", "--budget", "2", "--rounds", "1", "--batch", "1", "--no-report",
         "--heldout", "0"]


def sweep_cmd(address, out, extra=()):
    return cli("sweep", "--scheduler", address, "--out", str(out), "--work", str(out) + "-work",
               "--timings", str(out) + "-timings.csv") + SMALL + list(extra)


def test_a_second_sweep_on_the_same_cluster_runs_like_the_first(cluster, tmp_path):
    """The worker plugin registered again must not unpack the FMUs over the libraries the
    worker processes have loaded (that crashed every worker): both sweeps finish, equal."""
    address, _ = cluster
    outs = [tmp_path / "first", tmp_path / "second"]
    for out in outs:
        r = subprocess.run(sweep_cmd(address, out), capture_output=True, text=True, timeout=LIMIT, env=cli_env())
        assert r.returncode == 0, r.stdout + r.stderr
    assert (outs[0] / "runs.csv").read_bytes() == (outs[1] / "runs.csv").read_bytes()


def test_a_lost_scheduler_leaves_its_runs_undone(tmp_path):
    """The scheduler killed mid-sweep: the sweep stops with a one-line error, no row records
    the lost runs as results, and a rerun on a new cluster runs exactly the rest."""
    out, work = tmp_path / "sweep", tmp_path / "work"
    bigger = ["--laws", "SMC", "SaturationSMC", "--mc", "8", "--budget", "4", "--rounds", "1", "--batch", "1",
              "--no-report", "--heldout", "0", "--work", str(work)]
    first = _ClusterProcs(tmp_path / "c1")
    try:
        cmd = cli("sweep", "--scheduler", first.address, "--out", str(out),
                  "--timings", str(tmp_path / "t.csv")) + bigger
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=cli_env())
        t0 = time.monotonic()
        while len(rows_in(work / "runs.csv")) < 4:
            assert p.poll() is None, p.communicate()
            assert time.monotonic() - t0 < LIMIT
            time.sleep(0.02)
        first.procs[0].kill()  # the scheduler
        _, err = p.communicate(timeout=LIMIT)
    finally:
        first.close()
    assert p.returncode != 0
    # Dask's client logs its lost connection; the sweep ends with its own one line.
    last = err.strip().splitlines()[-1]
    assert "Traceback" not in err and last.startswith("sweep: ") and "lost" in last, err
    rows = rows_in(work / "runs.csv")
    # Only the FMUs' own failures are results (the singularity), never the lost connection.
    infra = ("ancelled", "scheduler", "KilledWorker", "CommClosed", "connection")
    assert not [r for r in rows if any(w in r["status"] for w in infra)], [r["status"] for r in rows]
    second = _ClusterProcs(tmp_path / "c2")
    try:
        cmd[cmd.index("--scheduler") + 1] = second.address
        again = subprocess.run(cmd, capture_output=True, text=True, timeout=LIMIT, env=cli_env())
    finally:
        second.close()
    assert again.returncode == 0, again.stdout + again.stderr
    assert f"{len(rows)} runs done before" in again.stdout
    got = [r["run_id"] for r in rows_in(out / "runs.csv")]
    assert len(got) == len(set(got))


class _ClusterProcs:
    """A scheduler and two workers (with nannies) on 127.0.0.1."""

    def __init__(self, d):
        d.mkdir()
        port = free_port()
        self.address = f"tcp://127.0.0.1:{port}"
        self.procs = [subprocess.Popen([*DASK_CMD, "scheduler", "--host", "127.0.0.1", "--port", str(port),
                                        "--no-dashboard"], cwd=d, env=bare_env(),
                                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
        time.sleep(1.0)
        for name in ("a", "b"):
            self.procs.append(subprocess.Popen(
                [*DASK_CMD, "worker", self.address, "--nthreads", "1", "--no-dashboard", "--name", name,
                 "--local-directory", str(d / name)], cwd=d, env=bare_env(),
                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))

    def close(self):
        for p in self.procs:
            p.kill()
            p.wait(timeout=30)


def test_resume_redoes_rows_that_do_not_belong_to_the_sweep(tmp_path):
    """Rows of a sweep with another seed (no config.json to tell), a row cut short in the
    middle and a line opened with a stray quote: each of those runs is redone, the rest kept."""
    local = ["--laws", "SMC", "--mc", "2", "--budget", "2", "--rounds", "1", "--workers", "1", "--no-report",
             "--timings", str(tmp_path / "t.csv"), "--heldout", "0"]
    seven, other = tmp_path / "seven", tmp_path / "other"

    def at(d):
        return ["--out", str(d), "--work", str(d / "work")]
    sweep.run(sweep.parse(local + at(seven) + ["--seed", "7"]))
    sweep.run(sweep.parse(local + at(other) + ["--seed", "2016"]))
    want = (seven / "runs.csv").read_bytes()
    lines = (other / "work" / "runs.csv").read_text().splitlines()
    ids = [line.split(",")[0] for line in lines[1:]]
    # The other seed's rows, one of them cut short and one opened by a quote.
    lines[2] = lines[2][: len(lines[2]) // 2]
    lines[3] = '"' + lines[3]
    (seven / "work" / "runs.csv").write_text("\n".join(lines) + "\n")
    (seven / "work" / "config.json").unlink()
    say = []
    sweep.run(sweep.parse(local + at(seven) + ["--seed", "7"]), say=say.append)
    assert (seven / "runs.csv").read_bytes() == want
    assert any(f"{len(ids) - 2} runs done before" in s for s in say), say
    assert any(f"  {len(ids)} runs run now" in s for s in say), say


@pytest.mark.parametrize("bad", [["--mc", "0"], ["--mc", "-1"], ["--workers", "0"], ["--batch", "0"],
                                 ["--seed", "-1"], ["--budget", "0"], ["--rounds", "0"], ["--mc", "x"],
                                 ["--heldout", "1"], ["--heldout", "-2"], ["--step", "0"], ["--step", "0.0003"],
                                 ["--step", "0.02"], ["--mu", "0.01"], ["--drive", "--mu", "0"],
                                 ["--drive", "--mu", "2"]])
def test_bad_options_end_in_one_line_before_anything_is_written(tmp_path, bad):
    out = tmp_path / "sweep"
    cmd = cli("sweep", "--out", str(out), "--work", str(tmp_path / "work"), "--no-report") + bad
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=60, env=cli_env())
    assert r.returncode == 2, r.stdout + r.stderr
    assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
    assert not out.exists() and not (tmp_path / "work").exists()
