"""The committed results are those of the FMUs this checkout builds: a sample of the study's
closed loops, rerun now, gives the committed rows of results/metrics.csv character for
character (the sweep's rows: test_sweep.py). When it fails, the results are stale."""

import json

import pytest

import rerun_rows
from smcstudy.core import cosim
from smcstudy.reports import stamp

COMMITTED = cosim.ROOT / "results" / "metrics.csv"
SAMPLE = [("SMC", "nominal"), ("FuzzySMC", "uncertain_smooth"), ("PDParallelSMC", "uncertain"),
          ("ComputedTorque", "uncertain_smooth")]


STAMP = cosim.ROOT / "results" / "stamp.json"


def stale(why):
    made_by = json.loads(STAMP.read_text())["fmus"]
    now = stamp.fmu_digests()
    changed = sorted(k for k in now if made_by.get(k) != now[k])
    return (f"{why}: results/ (metrics.csv, metrics.md, summary.md, traces/, figures, sweep/) are stale; the FMUs "
            f"that differ from those that made them: {changed or 'none'}. Regenerate them with ./scripts/run.sh "
            "and commit results/.")


def test_the_results_were_made_by_the_fmus_this_checkout_builds():
    """The packaging is reproducible (test_reproducible.py), so the FMUs this checkout builds
    must be, byte for byte, those that made results/."""
    made_by = json.loads(STAMP.read_text())
    assert made_by["fmus"] == stamp.fmu_digests(), stale("results/stamp.json names other FMUs")
    assert made_by["digest"] == stamp.digest(), stale("results/stamp.json's digest is not its FMUs'")


def test_every_file_the_main_job_wrote_is_the_one_committed():
    """results/stamp.json lists each file the main job wrote with its SHA-256: a file edited or
    regenerated apart from the job no longer matches, and every committed file under results/
    is listed there or carries its own stamp line (the benchmarks' blocks)."""
    import hashlib
    import subprocess
    made = json.loads(STAMP.read_text())["files"]
    results = cosim.ROOT / "results"
    for name, sha in made.items():
        assert hashlib.sha256((results / name).read_bytes()).hexdigest() == sha, stale(f"results/{name} changed")
    tracked = subprocess.run(["git", "ls-files", "results"], cwd=cosim.ROOT, capture_output=True, text=True,
                             check=True).stdout.split()
    for f in tracked:
        name = f.removeprefix("results/")
        if name in made or name == "stamp.json":
            continue
        carried = stamp.of((cosim.ROOT / f).read_text(errors="replace"))
        assert carried is not None, f"{f} is neither in results/stamp.json nor stamped"


@pytest.mark.parametrize("controller,scenario", SAMPLE)
def test_committed_study_rows_are_reproduced(controller, scenario):
    lines = COMMITTED.read_text().splitlines()
    want = [line for line in lines[1:] if line.startswith(f"{controller},{scenario},")]
    assert len(want) == 1, stale(f"no row for {controller} {scenario}")
    assert rerun_rows.study_lines([f"{controller}/{scenario}"]) == want, \
        stale(f"{controller} {scenario} differs from a rerun")
