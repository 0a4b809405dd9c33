"""The committed sweeps against a rerun of their rows: each sweep's sample rerun through the
worker's code gives the committed lines, a disturbance's cached tau_dist included, and every
committed row follows the probe rule. Apart from test_sweep.py (the cluster and its faults),
so that pytest's workers share the two files."""

import pytest

from smcstudy.core import cosim
from smcstudy.sweep import runner as sweep

import rerun_rows


def test_committed_sweep_rows_are_reproduced_byte_for_byte(tmp_path):
    """A few committed rows of results/sweep/runs.csv (fronts, held-out, held), rerun with
    the FMUs built from this checkout and written as the sweep writes them: the same bytes,
    twice. If this fails, the committed results are stale: rerun the main job
    (./scripts/run.sh)."""
    lines, rows = rerun_rows.committed(rerun_rows.SWEEP_ROWS)
    ids = sample_ids(rows)
    want = [next(x for x in lines if x.startswith(i + ",")) for i in ids]
    for _ in range(2):
        got = rerun_rows.sweep_lines(ids, tmp_path)
        for i, g, w in zip(ids, got, want):
            assert g == w, f"{i}: the committed row differs from a rerun with these FMUs; regenerate results/"


def sample_ids(rows):
    """First, middle and last run of each kind (front, held-out, held disturbance)."""
    kinds = [[r for r in rows if r["run_id"].startswith(p)] for p in ("smooth/", "heldout/", "held/")]
    return [k[i]["run_id"] for k in kinds if k for i in (0, len(k) // 2, -1)]


SWEEPS = sorted(p.parent.name for p in (cosim.ROOT / "results").glob("sweep*/runs.csv"))


def disturbance_group(rows, size=4):
    """Rows of one disturbance over other gains and laws, a failed one among them if the
    sweep has one: the worker reads tau_dist in the first and takes it from its cache in the
    others (worker.Disturbances), a run cut short included."""
    key = lambda r: (r["disturbance_std"], r["disturbance_seed"], r["disturbance_kind"], r["disturbance_bandwidth"])
    failed = next((r for r in rows if r["status"].startswith("failed")), rows[len(rows) // 3])
    same = [r for r in rows if key(r) == key(failed) and r["run_id"] != failed["run_id"]]
    return [r["run_id"] for r in same[:size - 1]] + [failed["run_id"]]


@pytest.mark.parametrize("folder", SWEEPS)
def test_every_committed_sweep_reproduces_its_rows(folder, tmp_path):
    """Each committed sweep (the ideal loop's and every drive's, at its own step and Actuator)
    rerun on a sample of its rows, in one process as a worker runs them: the first, middle
    and last of each kind and a group sharing one disturbance, whose tau_dist the worker
    reads once and then takes from its cache: the same lines as committed."""
    lines, rows = rerun_rows.replay.committed(cosim.ROOT / "results" / folder)
    ids = list(dict.fromkeys(sample_ids(rows) + disturbance_group(rows)))
    want = [next(x for x in lines if x.startswith(i + ",")) for i in ids]
    got = rerun_rows.replay.lines(cosim.ROOT / "results" / folder, ids, tmp_path)
    bad = [(i, g, w) for i, g, w in zip(ids, got, want) if g != w]
    assert not bad, f"{folder}: {len(bad)} rows differ from a rerun, first {bad[0]}; regenerate results/"


@pytest.mark.parametrize("folder", SWEEPS)
def test_a_committed_run_is_probed_exactly_when_it_tracked(folder):
    """The probe runs only where it can change what is scored: a run that tracked has a
    condition from its probe, one that did not track or failed is "not probed" (never scored
    either way), and no unprobed run is scored."""
    from smcstudy.core import conditioning
    from smcstudy.sweep import front
    _, rows = rerun_rows.replay.committed(cosim.ROOT / "results" / folder)
    probed = (conditioning.WELL, conditioning.ILL, conditioning.NEAR)
    bad = [r["run_id"] for r in rows if (r["condition"] in probed) != (r["status"] == "ok")
           or (r["condition"] == conditioning.UNPROBED) != (r["probe_spread"] == "nan")]
    assert not bad, f"{folder}: {len(bad)} rows probed against the rule, first {bad[0]}"
    typed = [sweep._typed(r) for r in rows]
    assert not any(front.scored(r) for r in typed if r["condition"] == conditioning.UNPROBED)
