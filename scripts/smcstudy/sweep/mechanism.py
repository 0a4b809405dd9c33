"""The sampled-data mechanism, computed per run: a linear gain k acting through the 1 ms
sample-and-hold on the axis of least inertia is stable only while h k < 2 lambda_min(H(q))
(core/inertia). For PDParallelSMC k is Kb (its S term is velocity feedback); for
SaturationSMC inside its boundary layer k is K / phi. The bound is evaluated at the start
attitude (where PDParallelSMC's failures happen, in the first steps) and at the target
attitude (where the steady window's chattering is measured); the runs' outcomes are set
against it: counts of the four cases and the AUC of the ratio h k / (2 lambda_min)."""

import math

from smcstudy.core import cosim
from smcstudy.core import inertia

LINEAR = {"PDParallelSMC": lambda r: r["Kb"], "SaturationSMC": lambda r: r["K"] / r["phi"]}
NAME = {"PDParallelSMC": "Kb", "SaturationSMC": "K/phi"}


def ratio(run, law, beta, step):
    """h k / (2 lambda_min(H)) of a run at attitude beta (> 1: the bound predicts instability)."""
    return step * LINEAR[law](run) / (2.0 * float(inertia.lambda_min(run["Ia"], run["Ic"], beta)))


def auc(pos, neg):
    """Probability that a positive case's score exceeds a negative one's (ties count half),
    by ranks; nan without both kinds."""
    if not pos or not neg:
        return math.nan
    scored = sorted([(x, 1) for x in pos] + [(x, 0) for x in neg])
    rank_sum, i = 0.0, 0
    while i < len(scored):
        j = i
        while j < len(scored) and scored[j][0] == scored[i][0]:
            j += 1
        mean_rank = (i + j + 1) / 2  # 1-based ranks i+1..j
        rank_sum += mean_rank * sum(1 for k in range(i, j) if scored[k][1])
        i = j
    n1, n0 = len(pos), len(neg)
    return (rank_sum - n1 * (n1 + 1) / 2) / (n1 * n0)


def confusion(x, y):
    """Counts of (predicted, observed) over runs: x the ratio, y the outcome."""
    c = {"both": 0, "predicted_only": 0, "observed_only": 0, "neither": 0}
    for xi, yi in zip(x, y):
        key = ("both" if yi else "predicted_only") if xi > 1 else ("observed_only" if yi else "neither")
        c[key] += 1
    pos = [xi for xi, yi in zip(x, y) if yi]
    neg = [xi for xi, yi in zip(x, y) if not yi]
    return {**c, "runs": len(x), "auc": auc(pos, neg)}


def failures(rows, beta0, step, law="PDParallelSMC"):
    """The bound at the start against the runs that failed."""
    mine = [r for r in rows if r["law"] == law]
    return confusion([ratio(r, law, beta0, step) for r in mine], [r["status"].startswith("failed") for r in mine])


def chattering(rows, beta, floor_factor, step, law="SaturationSMC"):
    """The bound at `beta` against the runs whose steady chattering is above floor_factor
    times their plant's floor (runs with metrics and a floor only)."""
    mine = [r for r in rows if r["law"] == law and not r["status"].startswith("failed")
            and not math.isnan(r["chattering_rms"]) and not math.isnan(r["floor_rms"])]
    return confusion([ratio(r, law, beta, step) for r in mine],
                     [r["chattering_rms"] > floor_factor * r["floor_rms"] for r in mine])
