"""The controller FMUs under fmpy against the independent numpy reference of the laws and
of the Mamdani engine (controller_reference.py)."""

import itertools
import math
import zlib

import numpy as np
import pytest
from fmpy.validation import validate_fmu

import controller_reference as ref
from conftest import fmu_path
from smcstudy.core import models
from smcstudy.core.slave import Slave, vec

CONTROLLERS = models.CONTROLLERS
LAW_PARAMS = {"SMC": ["K"], "SaturationSMC": ["K", "phi"], "PDParallelSMC": ["Ka", "Kb"],
              "FuzzySMC": ["Ka", "Kf", "Ge", "Gde", "use_equivalent", "fuzzy_resolution"],
              "SuperTwistingSMC": ["k1", "k2"]}
ARRAYS = {"lambda", "tau_max", "step_target", "sine_offset", "sine_amplitude", "K", "phi", "Ka", "Kb", "Kf", "k1", "k2"}


def fmu_values(params, law):
    """The FMU start values for a parameter dict (arrays expanded to name[i])."""
    keys = ["lambda", "Ia_hat", "Ic_hat", "surface", "tau_max", "reference", "step_target", "step_time",
            "sine_offset", "sine_amplitude", "sine_frequency"] + LAW_PARAMS[law]
    out = {}
    for k in keys:
        if k in ARRAYS:
            out.update(zip(vec(k), params[k]))
        else:
            out[k] = params[k]
    return out


@pytest.mark.parametrize("name", CONTROLLERS)
def test_fmpy_validation_finds_no_problem(name):
    assert validate_fmu(str(fmu_path(name))) == []


def cases(law):
    # A seed fixed per law (str hash() is salted per process): the cases replay exactly.
    rng = np.random.default_rng(zlib.crc32(law.encode()))
    gains = [dict(ref.DEFAULTS),
             dict(ref.DEFAULTS, **{"lambda": [2.0, 7.5, 3.0], "K": [0.4, 1.3, 2.0], "phi": [0.05, 0.3, 2.0],
                                   "Ka": [0.0, 0.3, 0.05], "Kb": [0.5, 0.1, 1.0], "Kf": [1.5, 0.2, 0.9],
                                   "Ge": 0.7, "Gde": 1.8, "use_equivalent": True, "fuzzy_resolution": 301,
                                   "Ia_hat": 0.013, "Ic_hat": 0.012, "tau_max": [0.8, 0.0, 0.3],
                                   "k1": [0.2, 1.1, 0.5], "k2": [30.0, 4.0, 0.0]})]
    for p, surface, mode in itertools.product(gains, (1, 2), (0, 1, 2)):
        p = dict(p, surface=surface, reference=mode, step_time=0.004 if mode == 1 else 0.0)
        # Two communication points: t = 0 and t = h, with new measurements at each.
        q = rng.uniform([-0.5, 0.4, -0.5], [1.5, 2.0, 1.5], size=(2, 3))
        dq = rng.uniform(-2.0, 2.0, size=(2, 3))
        ext = rng.uniform(-1.0, 1.0, size=(2, 3, 3))
        yield p, q, dq, ext


@pytest.mark.parametrize("law", CONTROLLERS)
def test_torque_grid_matches_numpy_laws(law):
    h = 0.007
    n = 0
    for p, q, dq, ext in cases(law):
        s = Slave(fmu_path(law))
        try:
            s.start(fmu_values(p, law))
            integral, v = np.zeros(3), np.zeros(3)
            for k, t in enumerate([0.0, h]):
                inputs = dict(zip(vec("q") + vec("dq") + vec("q_ref_in") + vec("dq_ref_in") + vec("ddq_ref_in"),
                                  list(q[k]) + list(dq[k]) + list(ext[k].ravel())))
                s.set(inputs)
                got = np.array(s.get(vec("tau") + vec("e") + vec("S") + vec("q_ref")))
                r = ref.reference(p["reference"], t, p, q[0], ext[k])
                tau, e, S = ref.torque(law, p, q[k], dq[k], r, integral, v)
                want = np.concatenate([tau, e, S, r[0]])
                assert np.allclose(got, want, rtol=1e-12, atol=1e-14), (law, p["surface"], p["reference"], t, got - want)
                integral = integral + e * h
                v = v - np.array(p["k2"]) * np.sign(S) * h  # super-twisting's forward Euler
                s.fmu.doStep(t, h)
                n += 1
        finally:
            s.close()
    assert n == 24


def test_fuzzy_lookup_table_matches_numpy_engine():
    """F over e in [-0.1, 0.1] x de in [-1, 1] (11 x 11), read through the FMU: with
    Ka = 0, Kf = 1, no equivalent term and no limit, tau = F(e, de)."""
    s = Slave(fmu_path("FuzzySMC"))
    try:
        s.start({"reference": 0, "Ka[1]": 0.0, "Kf[1]": 1.0})
        table = np.zeros((11, 11))
        for i, e in enumerate(np.linspace(-0.1, 0.1, 11)):
            for j, de in enumerate(np.linspace(-1.0, 1.0, 11)):
                s.set({"q[1]": e, "dq[1]": de})
                table[i, j] = s.get(["tau[1]"])[0]
        want = np.array([[ref.fuzzy(e, de) for de in np.linspace(-1, 1, 11)] for e in np.linspace(-0.1, 0.1, 11)])
        assert np.max(np.abs(table - want)) < 1e-9
        assert table[5, 5] == 0.0  # F(0, 0) = 0
        assert np.allclose(table, -table[::-1, ::-1], atol=1e-12)  # odd
        assert table[10, 5] < -1.0 and table[0, 5] > 1.0  # negative feedback
    finally:
        s.close()


def test_fuzzy_reference_engine_passes_the_spec_check():
    # docs/spec.md section 4: e = -0.06664, de = -0.6 gives mu_NM ~ 1, mu_NB = 0, mu_N = 0.5.
    assert ref.mu_e("NM", -0.06664) == pytest.approx(1.0, abs=1e-3)
    assert ref.mu_e("NB", -0.06664) == 0.0
    assert ref.mu_de("N", -0.6) == pytest.approx(0.5)
    assert ref.fuzzy(0.0, 0.0) == pytest.approx(0.0, abs=1e-15)


@pytest.mark.parametrize("law", CONTROLLERS)
def test_bad_parameters_are_errors_with_messages(law):
    from fmpy.fmi1 import FMICallException
    s = Slave(fmu_path(law))
    try:
        s.fmu.setupExperiment(startTime=0.0)
        s.fmu.enterInitializationMode()
        with pytest.raises(FMICallException):
            s.set({"surface": 3})
        assert s.messages[-1][1] == "logStatusError" and "surface" in s.messages[-1][2]
    finally:
        s.close()


@pytest.mark.parametrize("name", models.ALL)
def test_fmpy_simulate_default_experiment_logs_nothing(name):
    from fmpy import read_model_description, simulate_fmu
    messages = []
    md = read_model_description(str(fmu_path(name)))
    result = simulate_fmu(str(fmu_path(name)), logger=lambda *a: messages.append(a))
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    assert messages == []


def test_super_twisting_integral_over_many_steps_and_through_the_fmu_state():
    """v = -k2 sum sgn(S_k) h against the numpy law over 300 random samples, and the FMU state
    carries v: a state saved at step 100 and restored at step 200 replays steps 100..200."""
    law, h = "SuperTwistingSMC", 1e-3
    p = dict(ref.DEFAULTS, reference=0, k1=[0.5, 0.9, 0.2], k2=[20.0, 5.0, 40.0])
    rng = np.random.default_rng(30)
    q = rng.uniform([-0.5, 0.4, -0.5], [1.5, 2.0, 1.5], size=(300, 3))
    dq = rng.uniform(-2.0, 2.0, size=(300, 3))
    names = vec("q") + vec("dq")
    s = Slave(fmu_path(law))
    try:
        s.start(fmu_values(p, law))
        v, got, want, saved = np.zeros(3), [], [], None
        zero = [np.zeros(3)] * 3
        for k in range(300):
            if k == 100:
                saved = s.fmu.getFMUstate()
            s.set(dict(zip(names, list(q[k]) + list(dq[k]))))
            got.append(s.get(vec("tau")))
            tau, _, S = ref.torque(law, p, q[k], dq[k], zero, np.zeros(3), v)
            want.append(tau)
            v = v - np.array(p["k2"]) * np.sign(S) * h
            s.fmu.doStep(k * h, h)
        assert np.allclose(got, want, rtol=1e-12, atol=1e-12)
        s.fmu.setFMUstate(saved)
        again = []
        for k in range(100, 200):
            s.set(dict(zip(names, list(q[k]) + list(dq[k]))))
            again.append(s.get(vec("tau")))
            s.fmu.doStep(k * h, h)
        assert np.array_equal(np.array(again), np.array(got[100:200]))
        s.fmu.freeFMUstate(saved)
    finally:
        s.close()
