"""Runs of a committed sweep replayed through the worker's loop outside Dask: each row's
run (its gains, plant and disturbance) is run again and every field it writes compared
with the committed one, as the CSV holds it. The loop and the metrics may change how they
compute, never what a row says: fmu-tests/test_sweep_replay.py replays a sample of every
sweep."""

import csv
import io
import json
import random
import tempfile
import zipfile

from smcstudy.core import cosim
from smcstudy.core import drive as drive_variant
from smcstudy.engines import orchestrations
from smcstudy.sweep import sweep
from smcstudy.sweep import sweep_worker

# What the sweep sets on a run; the rest of a row is what the run measured.
INPUTS = ("run_id", "scenario", "law", "point", "default", "mc", "plant") + tuple(sweep.sweep_grid.GAINS) \
    + ("Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth")
# Written by the worker but kept out of the tables (timings.csv).
UNTABLED = ("seconds", "worker")


def run_of(row):
    """The run a committed row was made from, typed as the grid makes it."""
    run = {k: row[k] for k in ("run_id", "scenario", "law")}
    run["default"] = row["default"] == "True"
    for k in ("point", "mc", "plant", "disturbance_seed", "disturbance_kind"):
        run[k] = int(float(row[k]))
    for k in INPUTS:
        if k not in run:
            run[k] = float(row[k])
    return run


def as_csv(row):
    """A row's fields as runs.csv writes them."""
    buf = io.StringIO()
    w = csv.DictWriter(buf, fieldnames=sweep.FIELDS, extrasaction="ignore", lineterminator="\n")
    w.writerow(row)
    return next(csv.reader([buf.getvalue()]))


def sample(folder, n, seed=0):
    """`n` committed rows of the sweep in `folder` (seeded), with its config."""
    config = json.loads((folder / "config.json").read_text())
    with open(folder / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    return config, random.Random(seed).sample(rows, min(n, len(rows)))


def replay(folder, n, seed=0):
    """[(run_id, field, committed, now)] of every field that differs in `n` replayed rows."""
    config, rows = sample(folder, n, seed)
    actuator = {k: config[k] for k in drive_variant.SETTABLE if k in config}
    dirs = {}
    for law in sorted({r["law"] for r in rows}):
        d = tempfile.mkdtemp(prefix=f"replay-{law}-")
        with zipfile.ZipFile(orchestrations.build_container(law, config["drive"], config["step"], actuator)) as z:
            z.extractall(d)
        dirs[law] = d
    target = [cosim.start_values(config["laws"][0])[f"step_target[{i}]"] for i in (1, 2, 3)]
    diffs = []
    for row in rows:
        now = sweep_worker.run_one(run_of(row), config["stop"], config["step"], target, dirs)
        for field, (a, b) in zip(sweep.FIELDS, zip(as_csv(row), as_csv(now))):
            if a != b:
                diffs.append((row["run_id"], field, a, b))
    return diffs
