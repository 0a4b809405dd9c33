"""The committed sweeps are the size and draw the study says (study.DRIVE_SWEEP): every drive
sweep has the ideal loop's plant counts, from its own seed, config.json records what ran, and
every point a comparison's selection resamples use in at least 5% of them ran on the held-out
plants (so 'undefined' means only that the selection moved)."""

import csv
import json

import pytest

from smcstudy.core import cosim
from smcstudy.study import study
from smcstudy.sweep import compare as sc
from smcstudy.sweep import dominance as sd
from smcstudy.sweep import grid as sweep_grid
from smcstudy.sweep import runner as sweep

FOLDERS = sorted(p.parent for p in (cosim.ROOT / "results").glob("sweep*/config.json"))


def rows_of(folder):
    with open(folder / "runs.csv", newline="") as f:
        return [sweep._typed(r) for r in csv.DictReader(f)]


@pytest.mark.parametrize("folder", FOLDERS, ids=lambda f: f.name)
def test_a_sweep_ran_what_its_config_records(folder):
    cfg = json.loads((folder / "config.json").read_text())
    rows = rows_of(folder)
    front = [r for r in rows if r["scenario"] == sweep_grid.SMOOTH]
    held = [r for r in rows if r["scenario"] == sweep_grid.HELDOUT]
    assert cfg["mc"] >= 32 and len({int(r["mc"]) for r in front}) == cfg["mc"]
    count, seeds, offset = cfg["heldout"]
    assert cfg["heldout_plants"] == count >= 64 and seeds == 2
    if not held:  # nothing to evaluate: no comparison and no dominance was planned
        for name in ("comparison.csv", "dominance.csv"):
            with open(folder / name, newline="") as f:
                assert not list(csv.DictReader(f)), name
        return
    assert len({int(r["plant"]) for r in held}) == count and len({int(r["mc"]) for r in held}) == count * seeds
    plants = sweep_grid.plants(count, cfg["seed"] + offset, cosim.start_values("SphericalMotor"), seeds)
    got = {int(r["mc"]): (r["Ia"], r["Ic"], r["disturbance_seed"]) for r in held}
    assert all(got[m] == (p["Ia"], p["Ic"], p["disturbance_seed"]) for m, p in enumerate(plants))


def test_the_drive_sweeps_draw_their_own_plants():
    ideal = json.loads((cosim.ROOT / "results" / "sweep" / "config.json").read_text())
    drives = [json.loads((f / "config.json").read_text()) for f in FOLDERS if f.name != "sweep"]
    assert len(drives) == len(study.DRIVE_CASES)
    seeds = {d["seed"] for d in drives}
    assert seeds == {ideal["seed"] + study.DRIVE_SEED_OFFSET}
    used = {ideal["seed"], ideal["seed"] + ideal["heldout"][2]}
    assert not seeds & used and not {s + 1 for s in seeds} & used


def test_every_point_chosen_in_5_percent_of_the_resamples_ran_on_the_held_out_plants():
    """The h = 1 ms drive sweep: its plans made again from its committed selection rows."""
    folder = cosim.ROOT / "results" / "sweep-drive"
    rows = rows_of(folder)
    laws = cosim.CONTROLLERS
    sel = {law: sc.Table([r for r in rows if r["scenario"] == sweep_grid.SMOOTH and r["law"] == law]) for law in laws}
    ran = {(r["law"], int(r["point"])) for r in rows if r["scenario"] == sweep_grid.HELDOUT}
    for design in (False, True):
        comps, fronts, _ = sc.plan(sel, laws, design)
        resampled = sc.resampled_fronts(sel, laws, design)
        need = sc.needed(comps, sc.selection_resamples(sel, laws, comps, design, resampled), 0.05)
        doms = sd.plan(sel, fronts, sc.apart(fronts, laws))
        for law, ps in sc.needed(doms, sd.resamples(sel, doms, design, resampled), 0.05).items():
            need.setdefault(law, set()).update(ps)
        missing = [(law, p) for law, ps in need.items() for p in ps if (law, p) not in ran]
        assert not missing, missing
