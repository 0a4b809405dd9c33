"""Committed result rows, rerun now and written as the main job writes them: a sample of
results/sweep/runs.csv (through the sweep's worker code and the laws' container FMUs) and
of results/metrics.csv (through the study's master). As a script it prints the rerun lines,
so a test can run it in a process whose CPU dispatch is narrowed (NumPy's
NPY_DISABLE_CPU_FEATURES, glibc's GLIBC_TUNABLES hwcaps) and compare the bytes.

    python rerun_rows.py sweep RUN_ID...      python rerun_rows.py study CONTROLLER/SCENARIO..."""

import csv
import pathlib
import sys
import tempfile

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE.parent / "scripts"))

from smcstudy.core import cosim  # noqa: E402
from smcstudy.study import study  # noqa: E402
from smcstudy.sweep import replay  # noqa: E402

SWEEP_ROWS = cosim.ROOT / "results" / "sweep" / "runs.csv"
STUDY_ROWS = cosim.ROOT / "results" / "metrics.csv"


committed = replay.read_csv  # (the file's lines, its rows as dicts)
line_of = replay.line_of  # a row as the main job writes it


def sweep_lines(run_ids, workdir):
    """The rerun lines of the sweep rows `run_ids`, in that order."""
    return replay.lines(SWEEP_ROWS.parent, run_ids, workdir)


def study_lines(keys):
    """The rerun lines of the study rows `keys` ("controller/scenario")."""
    lines, _ = committed(STUDY_ROWS)
    header = next(csv.reader(lines[:1]))
    out = []
    for key in keys:
        c, s = key.split("/")
        _, row = study.metrics_row(c, s, cosim.SCENARIOS[s])
        out.append(line_of(row, header))
    return out


def main(argv):
    kind, keys = argv[0], argv[1:]
    if kind == "sweep":
        with tempfile.TemporaryDirectory() as d:
            print("\n".join(sweep_lines(keys, d)))
    else:
        print("\n".join(study_lines(keys)))


if __name__ == "__main__":
    main(sys.argv[1:])
