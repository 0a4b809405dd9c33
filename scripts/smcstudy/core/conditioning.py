"""The conditioning probe of a closed loop: the same run with beta's start moved by one ulp.

A loop whose metrics then move by more than PROBE_TOL (relative), or whose outcome changes,
is ill-conditioned: at the resolution the comparisons use its numbers are set by rounding,
not by the law, and it is not scored. A loop that comes within SINGULAR_SIN of the Euler
angles' singularity is near-singular, and not scored either. A well-conditioned loop moves
by 0 or one unit of the 5th digit kept (metrics.SIGNIFICANT); a sliding loop whose switching
pattern is chaotic moves its chattering figures by up to a few percent (FuzzySMC with a
strong fuzzy term: 1-3% was measured), which still resolves the comparisons (their
intervals span 10% and more); a tumbling rotor moves them by O(1). PROBE_TOL = 5% sits
between."""

import math
import re

PROBED = ("rms_error_late", "rms_error", "chattering_rms", "chattering_tv", "chattering_rms_step",
          "rise_time_mean", "peak_torque", "torque_tv")
PROBE_TOL = 0.05
# Near-singular: |sin beta| below this anywhere in the run (det H = Ia^2 Ic sin^2 beta is
# then 100x below its value at beta = pi/2).
SINGULAR_SIN = 0.1
WELL, ILL, NEAR = "well-conditioned", "ill-conditioned", "near-singular"
# A sweep run that did not track is never scored, whatever its probe would say: it is not probed.
UNPROBED = "not probed"


def probe_start(beta0):
    """beta's start for the probe: the next double above it."""
    return math.nextafter(float(beta0), math.inf)


def outcome(status):
    """ok, not tracked, or the time a failure stopped the run."""
    m = re.search(r"at t = ([0-9.eE+-]+)", status)
    return f"failed at {m.group(1)}" if status.startswith("failed") and m else status


def spread(a, b):
    """The largest relative change of the PROBED metrics between two runs, each (status,
    metrics, ...); 1.0 if their outcomes differ."""
    if outcome(a[0]) != outcome(b[0]):
        return 1.0
    worst = 0.0
    for k in PROBED:
        x, y = a[1].get(k, math.nan), b[1].get(k, math.nan)
        if math.isnan(x) or math.isnan(y):
            continue
        scale = max(abs(x), abs(y))
        if scale > 0:
            worst = max(worst, abs(x - y) / scale)
    return worst


def unprobed():
    """{condition, probe_spread} of a sweep run that did not track (not tracked, or failed)."""
    return {"condition": UNPROBED, "probe_spread": math.nan}


def condition(main, probe):
    """{condition, probe_spread} of a run and its probe, each (status, metrics, {min_sin_beta})."""
    s = spread(main, probe)
    cls = ILL if s > PROBE_TOL else NEAR if main[2]["min_sin_beta"] < SINGULAR_SIN else WELL
    return {"condition": cls, "probe_spread": float(f"{s:.2g}")}
