"""What the gain sweep runs: per law a grid of its attenuation gains, each point against the
same Monte-Carlo plants (common random numbers: every law meets the same plants).

Grids are log-spaced: every gain spans decades. Each reaches from the chattering end (a
large switching gain, a thin boundary layer) to the sluggish end (a switching gain below
the disturbance, a thick layer, a weak linear or fuzzy term), so each law's trade-off front
is bounded on both sides; the report shows both ends per law. The default gains of each
FMU are one more point of its grid."""

import hashlib
import json

import numpy as np

import cosim
from gains import GAINS, variables

# law -> {gain: (low, high, points)}; every gain is set on all three axes.
GRIDS = {
    "SMC": {"K": (0.03, 10.0, 12)},
    "SaturationSMC": {"K": (0.1, 10.0, 6), "phi": (0.01, 30.0, 7)},
    "PDParallelSMC": {"Ka": (0.01, 3.0, 6), "Kb": (0.01, 10.0, 7)},
    # Ge (the fuzzy input gain on e) matters: at the default gains, uncertain plant, Ge 0.1 to
    # 10 moves the RMS error 2-8 s from 1.3e-2 to 2.4e-3 rad (chattering TV 60 to 90 N.m/s).
    "FuzzySMC": {"Ka": (0.01, 3.0, 5), "Kf": (0.05, 10.0, 6), "Ge": (0.3, 10.0, 4)},
}

# Monte-Carlo plants: Ia, Ic each within +-30% of nominal, disturbance std in [0, 0.3] N.m,
# a disturbance seed each.
SPREAD, DIST_MAX = 0.3, 0.3


def axis(low, high, points, scale=1.0):
    return [float(x) for x in np.geomspace(low, high, max(2, round(points * scale)))]


def gain_points(law, scale=1.0, defaults=None):
    """[{gain: value}] for `law`: the grid (outer product) and, last, the FMU's defaults."""
    names = list(GRIDS[law])
    axes = [axis(*GRIDS[law][n], scale=scale) for n in names]
    mesh = np.meshgrid(*axes, indexing="ij")
    points = [{n: float(m.flat[i]) for n, m in zip(names, mesh)} for i in range(mesh[0].size)]
    if defaults is not None:
        points.append({n: defaults[variables(n)[0]] for n in names})
    return points


def plants(count, seed, nominal):
    """`count` Monte-Carlo plants from `seed`: [{Ia, Ic, disturbance_std, disturbance_seed}]."""
    rng = np.random.Generator(np.random.PCG64(seed))
    out = []
    for _ in range(count):
        out.append({
            "Ia": float(nominal["Ia"] * rng.uniform(1 - SPREAD, 1 + SPREAD)),
            "Ic": float(nominal["Ic"] * rng.uniform(1 - SPREAD, 1 + SPREAD)),
            "disturbance_std": float(rng.uniform(0.0, DIST_MAX)),
            "disturbance_seed": int(rng.integers(0, 2**31 - 1)),
        })
    return out


def runs(laws, scale, mc, seed, defaults, nominal_plant):
    """Every run of the sweep: dicts with run_id, law, point, gains, mc and the plant."""
    mc_plants = plants(mc, seed, nominal_plant)
    out = []
    for law in laws:
        points = gain_points(law, scale, defaults[law])
        for p, gains in enumerate(points):
            for m, plant in enumerate(mc_plants):
                out.append({"run_id": f"{law}/{p}/{m}", "law": law, "point": p,
                            "default": p == len(points) - 1, "mc": m,
                            **{g: gains.get(g, float("nan")) for g in GAINS}, **plant})
    return out


def fmu_digest(laws):
    """The FMUs' contents: results of other builds are not resumed."""
    h = hashlib.sha256()
    for name in ["SphericalMotor"] + list(laws):
        h.update(cosim.fmu(name).read_bytes())
    return h.hexdigest()[:16]


def config(laws, scale, mc, seed):
    """What identifies a sweep's runs: a resumed sweep must have the same."""
    c = {"laws": laws, "scale": scale, "mc": mc, "seed": seed, "grids": {k: GRIDS[k] for k in laws},
         "fmus": fmu_digest(laws),
         "spread": SPREAD, "dist_max": DIST_MAX, "stop": cosim.STOP, "step": cosim.STEP}
    c["id"] = hashlib.sha256(json.dumps(c, sort_keys=True).encode()).hexdigest()[:16]
    return c
