"""What the gain sweep runs: per law its attenuation gains, each gain point against the
same Monte-Carlo plants (common random numbers: every law meets the same plants), in
rounds that refine each law's front where it lies; then the points the comparisons choose,
again on a fresh set of held-out plants.

Round 0 is a coarse log-spaced grid of each law's gains plus the FMU's default gains (for
PDParallelSMC also the Kb scan at its default Ka, which locates its sampled-data failures:
those runs are on the same plants and count like any other). Every later round spends an
equal share of what is left of the law's budget (sweep_front.refinements): every law runs
exactly BUDGET gain points over exactly ROUNDS rounds. Gains are decimals (core/decimals):
the same numbers on every machine."""

import hashlib
import json
import pathlib

import numpy as np

from smcstudy.core import cosim
from smcstudy.core import decimals
from smcstudy.core.gains import GAINS, variables

PACKAGE = pathlib.Path(__file__).resolve().parents[1]  # smcstudy/
# law -> {gain: (low, high, points)} of round 0; every gain is set on all three axes.
GRIDS = {
    "SMC": {"K": (0.03, 10.0, 8)},
    "SaturationSMC": {"K": (0.1, 10.0, 4), "phi": (0.01, 30.0, 5)},
    "PDParallelSMC": {"Ka": (0.01, 3.0, 4), "Kb": (0.01, 10.0, 4)},
    "FuzzySMC": {"Ka": (0.01, 3.0, 3), "Kf": (0.05, 10.0, 3), "Ge": (0.3, 10.0, 2)},
    "SuperTwistingSMC": {"k1": (0.03, 3.0, 4), "k2": (0.3, 100.0, 5)},
}
# PDParallelSMC's Kb scan at its default Ka (round 0): where its failures begin.
SCAN_KB = (1.0, 10.0, 7)
# Gain points per law over all rounds (round 0 included), the same for every law, and the
# number of rounds (round 0 included): every law spends exactly BUDGET x plants runs.
BUDGET = 28
ROUNDS = 4
# How far refinement may extend a gain past the round-0 grid (docs/sweep.md): a switching
# gain or K, Ka up to 10 N.m (6x the largest torque the step needs) and down to 1e-3 N.m
# (300x below the disturbance's largest std); phi, Kb, Kf, Ge over four decades about
# their grid (k1, k2 of SuperTwistingSMC likewise). Kb and K/phi are also held below the sampled-data bound (sweep_front).
BOUNDS = {"K": (1e-3, 10.0), "Ka": (1e-3, 10.0), "phi": (1e-3, 300.0), "Kb": (1e-3, 100.0),
          "Kf": (5e-3, 100.0), "Ge": (0.03, 100.0), "k1": (3e-3, 30.0), "k2": (0.03, 1000.0)}

# Monte-Carlo plants: Ia, Ic each within +-30% of nominal, disturbance std in [0, 0.3] N.m,
# a disturbance seed each. The fronts use the band-limited disturbance (chattering is
# compared where the needed torque is smooth); the held one is for the robustness runs.
SPREAD, DIST_MAX = 0.3, 0.3
SMOOTH, HELD, HELDOUT = "smooth", "held", "heldout"
KIND = {SMOOTH: cosim.BAND_LIMITED, HELDOUT: cosim.BAND_LIMITED,
        HELD: {"disturbance_kind": 0, "disturbance_bandwidth": 2.0}}
# The held-out plants (another seed): at least 64, each with several disturbance seeds.
HELDOUT_PLANTS, HELDOUT_SEEDS, HELDOUT_SEED_OFFSET = 64, 2, 1


def initial_points(law, defaults):
    """[{gain: value}] of round 0: the grid (outer product), PDParallelSMC's Kb scan, and,
    last, the FMU's defaults."""
    names = list(GRIDS[law])
    axes = [decimals.logspace(*GRIDS[law][n]) for n in names]
    mesh = np.meshgrid(*[np.arange(len(a)) for a in axes], indexing="ij")
    points = [{n: axes[j][int(m.flat[i])] for j, (n, m) in enumerate(zip(names, mesh))} for i in range(mesh[0].size)]
    points += [p for p in scan_points(law, defaults) if p not in points]
    default = {n: decimals.short(defaults[variables(n)[0]]) for n in names}
    return [p for p in points if p != default] + [default]


def scan_points(law, defaults):
    """The gain points of the Kb scan ({} for the other laws)."""
    if law != "PDParallelSMC":
        return []
    return [{"Ka": decimals.short(defaults["Ka[1]"]), "Kb": kb} for kb in decimals.logspace(*SCAN_KB)]


def plants(count, seed, nominal, seeds_per_plant=1):
    """`count` Monte-Carlo plants from `seed`, each with `seeds_per_plant` disturbance seeds:
    [{Ia, Ic, disturbance_std, disturbance_seed, plant}] (plant: the index of the inertias
    and std, shared by a plant's seeds: the unit a bootstrap resamples)."""
    rng = np.random.Generator(np.random.PCG64(seed))
    out = []
    for p in range(count):
        ia = float(nominal["Ia"] * rng.uniform(1 - SPREAD, 1 + SPREAD))
        ic = float(nominal["Ic"] * rng.uniform(1 - SPREAD, 1 + SPREAD))
        std = float(rng.uniform(0.0, DIST_MAX))
        for _ in range(seeds_per_plant):
            out.append({"Ia": ia, "Ic": ic, "disturbance_std": std,
                        "disturbance_seed": int(rng.integers(0, 2**31 - 1)), "plant": p})
    return out


def heldout_plants(seed, nominal):
    return plants(HELDOUT_PLANTS, seed + HELDOUT_SEED_OFFSET, nominal, HELDOUT_SEEDS)


def runs_of(scenario, law, point, index, mc_plants, default=False):
    """The runs of one gain point: one per Monte-Carlo plant."""
    return [{"run_id": f"{scenario}/{law}/{index}/{m}", "scenario": scenario, "law": law, "point": index,
             "default": default, "mc": m, **{g: point.get(g, float("nan")) for g in GAINS}, **plant,
             **KIND[scenario]}
            for m, plant in enumerate(mc_plants)]


def fmu_digest(laws, drive=False):
    """The FMUs' contents: results of other builds are not resumed."""
    h = hashlib.sha256()
    for name in ["SphericalMotor"] + list(laws) + (["Actuator", "Sensor"] if drive else []):
        h.update(cosim.fmu(name).read_bytes())
    return h.hexdigest()[:16]


# The code that turns a run into its row: a change to it makes the earlier rows another sweep's.
ROW_CODE = ("sweep/worker.py", "core/loop.py", "native/native.c", "native/__init__.py", "core/metrics.py",
            "core/conditioning.py", "core/inertia.py", "core/gains.py")


def code_digest():
    h = hashlib.sha256()
    for name in ROW_CODE:
        h.update((PACKAGE / name).read_bytes())
    return h.hexdigest()[:16]


def config(laws, mc, seed, budget=BUDGET, rounds=ROUNDS, drive=False, step=cosim.STEP, actuator=None,
           heldout=HELDOUT_PLANTS):
    """What identifies a sweep's runs (a resumed sweep must have the same), as run: its
    held-out plants [count, disturbance seeds each, seed offset] included."""
    c = {"laws": laws, "mc": mc, "seed": seed, "grids": {k: GRIDS[k] for k in laws}, "budget": budget,
         "rounds": rounds, "bounds": BOUNDS, "scan_kb": SCAN_KB, "fmus": fmu_digest(laws, drive), "drive": drive,
         "spread": SPREAD, "dist_max": DIST_MAX, "kinds": KIND, "stop": cosim.STOP, "step": step,
         "heldout": [heldout, HELDOUT_SEEDS, HELDOUT_SEED_OFFSET], "code": code_digest()}
    c.update(actuator or {})  # only what is set: the sweeps at the Actuator's defaults keep their ids
    c["id"] = hashlib.sha256(json.dumps(c, sort_keys=True).encode()).hexdigest()[:16]
    return c
