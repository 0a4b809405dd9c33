"""The conditioning probe (core/conditioning.py): a loop that tumbles through the Euler
angles' singularity is classed as not well-conditioned and is not scored; a smooth tracking
loop is well-conditioned, its probe moving no metric at the digits kept."""

import numpy as np

from smcstudy.core import conditioning
from smcstudy.study import study


def test_a_smooth_tracking_loop_is_well_conditioned():
    _, m = study.measured("SaturationSMC", {})
    assert m["status"] == "ok" and m["condition"] == conditioning.WELL, m
    assert m["probe_spread"] <= 1e-4 and m["min_sin_beta"] > conditioning.SINGULAR_SIN


def test_a_tumbling_loop_is_not_scored():
    """SaturationSMC with a thick layer (phi = 30) under the band-limited disturbance: the
    rotor tumbles through gimbal lock; the probe or the singularity bound finds it."""
    pp = study.SCENARIOS["uncertain_smooth"]
    _, m = study.measured("SaturationSMC", pp, {f"phi[{i}]": 30.0 for i in (1, 2, 3)})
    assert not study.scored(m), m
    assert m["condition"] in (conditioning.ILL, conditioning.NEAR) or m["status"] != "ok"


def test_the_spread_is_relative_and_an_outcome_change_is_total():
    a = ("ok", {"rms_error_late": 1.0, "chattering_rms": 2.0}, {"min_sin_beta": 0.9})
    b = ("ok", {"rms_error_late": 1.0001, "chattering_rms": 2.0}, {"min_sin_beta": 0.9})
    assert np.isclose(conditioning.spread(a, b), 1e-4 / 1.0001)
    assert conditioning.condition(a, b)["condition"] == conditioning.WELL
    c = ("ok", {"rms_error_late": 1.1, "chattering_rms": 2.0}, {"min_sin_beta": 0.9})
    assert conditioning.condition(a, c)["condition"] == conditioning.ILL
    failed = ("failed: fmi2DoStep at t = 1.2 failed", {}, {"min_sin_beta": 0.0})
    again = ("failed: fmi2DoStep at t = 1.3 failed", {}, {"min_sin_beta": 0.0})
    assert conditioning.spread(failed, again) == 1.0 and conditioning.spread(failed, failed) == 0.0
    near = ("ok", a[1], {"min_sin_beta": 0.05})
    assert conditioning.condition(near, near)["condition"] == conditioning.NEAR
