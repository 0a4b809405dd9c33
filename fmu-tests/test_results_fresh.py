"""The committed results are those of the FMUs this checkout builds: a sample of the study's
closed loops, rerun now, gives the committed rows of results/metrics.csv character for
character (the sweep's rows: test_sweep.py). When it fails, the results are stale."""

import json

import pytest

import rerun_rows
from smcstudy.core import cosim
from smcstudy.study import study

COMMITTED = cosim.ROOT / "results" / "metrics.csv"
SAMPLE = [("SMC", "nominal"), ("FuzzySMC", "uncertain_smooth"), ("PDParallelSMC", "uncertain"),
          ("ComputedTorque", "uncertain_smooth")]


def stale(why):
    made_by = json.loads((cosim.ROOT / "results" / "fmus.json").read_text())
    now = study.fmu_digests()
    changed = sorted(k for k in now if made_by.get(k) != now[k])
    return (f"{why}: results/ (metrics.csv, metrics.md, summary.md, traces/, figures, sweep/) are stale; the FMUs "
            f"that differ from those that made them: {changed or 'none'}. Regenerate them with ./scripts/run.sh "
            "and commit results/.")


def test_the_results_were_made_by_the_fmus_this_checkout_builds():
    """The packaging is reproducible (test_reproducible.py), so the FMUs this checkout builds
    must be, byte for byte, those that made results/."""
    made_by = json.loads((cosim.ROOT / "results" / "fmus.json").read_text())
    assert made_by == study.fmu_digests(), stale("results/fmus.json names other FMUs")


@pytest.mark.parametrize("controller,scenario", SAMPLE)
def test_committed_study_rows_are_reproduced(controller, scenario):
    lines = COMMITTED.read_text().splitlines()
    want = [line for line in lines[1:] if line.startswith(f"{controller},{scenario},")]
    assert len(want) == 1, stale(f"no row for {controller} {scenario}")
    assert rerun_rows.study_lines([f"{controller}/{scenario}"]) == want, \
        stale(f"{controller} {scenario} differs from a rerun")
