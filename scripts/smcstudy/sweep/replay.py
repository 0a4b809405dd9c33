"""Committed rows of a sweep rerun through the worker's code outside Dask: each row's run
(its gains, plant and disturbance) run again in the sweep's container and written as
runs.csv writes it. The loop and the metrics may change how they compute, never what a
row says: fmu-tests/test_sweep_replay.py compares the lines of every sweep with the committed ones."""

import csv
import io
import json
import pathlib
import zipfile

from smcstudy.core import cosim
from smcstudy.core import drive as drive_variant
from smcstudy.engines import orchestrations
from smcstudy.sweep import grid as sweep_grid
from smcstudy.sweep import runner as sweep
from smcstudy.sweep import worker as sweep_worker

# What the sweep sets on a run; the rest of a row is what the run measured.
INPUTS = ("run_id", "scenario", "law", "point", "default", "mc", "plant") + tuple(sweep_grid.GAINS) \
    + ("Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth")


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


def line_of(row, fields=None):
    """A row as a CSV of `fields` (default: runs.csv's) writes it (the csv module's quoting,
    no line end)."""
    buf = io.StringIO(newline="")
    csv.DictWriter(buf, fieldnames=fields or sweep.FIELDS, extrasaction="ignore").writerow(row)
    return buf.getvalue().rstrip("\r\n")


def read_csv(path):
    """(a committed CSV's lines, its rows as dicts)."""
    lines = path.read_text().splitlines()
    return lines, list(csv.DictReader(lines))


def committed(folder):
    """(runs.csv's lines, its rows as dicts) of the sweep in `folder`."""
    return read_csv(folder / "runs.csv")


def containers(folder, laws, workdir):
    """{law: the unpacked container of the sweep in `folder`} (its loop kind, step and Actuator)."""
    config = json.loads((folder / "config.json").read_text())
    actuator = {k: config[k] for k in drive_variant.SETTABLE if k in config}
    dirs = {}
    for law in sorted(set(laws)):
        d = pathlib.Path(workdir) / f"{folder.name}-{law}"
        if not (d / "modelDescription.xml").exists():  # never unpack over a library already loaded
            with zipfile.ZipFile(orchestrations.build_container(law, config["drive"], config["step"], actuator)) as z:
                z.extractall(d)
        dirs[law] = d
    return config, dirs


def lines(folder, run_ids, workdir):
    """The rows `run_ids` of the sweep in `folder` rerun now, in that order, as runs.csv lines."""
    _, rows = committed(folder)
    by_id = {r["run_id"]: r for r in rows}
    picked = [by_id[i] for i in run_ids]
    config, dirs = containers(folder, [r["law"] for r in picked], workdir)
    target = [cosim.start_values(config["laws"][0])[f"step_target[{i}]"] for i in (1, 2, 3)]
    return [line_of(sweep_worker.run_one(run_of(r), config["stop"], config["step"], target, dirs)) for r in picked]
