"""The SphericalMotor FMU under fmpy, against the independent numpy/scipy reference."""

import math

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu

import plant_reference as ref
from make_reference import PLANT_RUN
from smcstudy.core.slave import Slave, vec
from conftest import HERE

Q, DQ = vec("q"), vec("dq")


@pytest.fixture
def plant(plant_fmu):
    s = Slave(plant_fmu)
    yield s
    s.close()


def test_fmpy_validation_finds_no_problem(plant_fmu):
    assert validate_fmu(str(plant_fmu)) == []


def test_default_experiment_simulates_without_warnings(plant_fmu):
    messages = []
    result = simulate_fmu(str(plant_fmu), logger=lambda *a: messages.append(a), debug_logging=False)
    assert result["time"][-1] == pytest.approx(8.0)
    # At rest with no torque the rotor stays where it started.
    assert np.allclose(result["q[2]"], math.pi / 4)
    assert messages == []


def test_scripted_torque_matches_independent_reference(plant):
    table = np.loadtxt(HERE / "reference" / "plant_scripted.csv", delimiter=",", skiprows=1)
    plant.start({"disturbance_std": PLANT_RUN["std"], "disturbance_hold": PLANT_RUN["hold"],
                 "disturbance_seed": PLANT_RUN["seed"], **dict(zip(vec("dq0"), PLANT_RUN["dq0"]))})
    tau = plant.vrs(vec("tau"))
    n = round(PLANT_RUN["stop"] / PLANT_RUN["step"])
    rows = []
    for k in range(n + 1):
        t = k * PLANT_RUN["step"]
        if k % 10 == 0:
            rows.append([t] + list(plant.get(Q + DQ)))
        if k < n:
            plant.fmu.setReal(tau, list(ref.scripted_torque(t)))
            plant.fmu.doStep(t, PLANT_RUN["step"])
    got = np.array(rows)
    assert got.shape == table.shape
    assert np.max(np.abs(got[:, 1:4] - table[:, 1:4])) < 1e-8  # rad
    assert np.max(np.abs(got[:, 4:7] - table[:, 4:7])) < 1e-7  # rad/s
    # The trace is not trivial: the rotor moved.
    assert np.max(np.abs(table[:, 1:4] - table[0, 1:4])) > 0.1


def test_energy_is_conserved_without_torque(plant):
    plant.start({"dq0[1]": 1.3, "dq0[2]": -0.8, "dq0[3]": 2.1})
    e0 = plant.get(["energy"])[0]
    assert e0 == pytest.approx(ref.kinetic_energy(0.010, 0.016, [0, math.pi / 4, 0], [1.3, -0.8, 2.1]), rel=1e-14)
    for k in range(10000):
        plant.fmu.doStep(k * 1e-3, 1e-3)
    e1 = plant.get(["energy"])[0]
    assert abs(e1 - e0) / e0 < 1e-9


def test_disturbance_equals_python_splitmix64(plant):
    std, hold, seed = 0.3, 0.01, 12345
    plant.start({"disturbance_std": std, "disturbance_hold": hold, "disturbance_seed": seed})
    d = plant.vrs(vec("tau_dist"))
    t, h = 0.0, 0.0025  # four communication steps per hold interval
    for k in range(200):
        got = plant.fmu.getReal(d)
        expect = ref.disturbance(std, seed, math.floor(t / hold + 1e-9))
        assert ref.to_rounding(got, expect, std), f"t = {t}: {list(got)} against {list(expect)}"
        plant.fmu.doStep(t, h)
        t = (k + 1) * h
    # A couple of literal outputs of splitmix64 for seed 0, as published with the algorithm.
    assert ref.splitmix64(0, 0) == 0xE220A8397B1DCDAF


def test_serialized_state_continues_identically(plant_fmu, plant):
    plant.start({"dq0[1]": 0.5, "disturbance_std": 0.3})
    tau = plant.vrs(vec("tau"))
    plant.fmu.setReal(tau, [0.01, 0.02, -0.01])
    for k in range(100):
        plant.fmu.doStep(k * 1e-3, 1e-3)
    state = plant.fmu.getFMUstate()
    data = plant.fmu.serializeFMUstate(state)
    plant.fmu.freeFMUstate(state)

    def run(s):
        out = []
        for k in range(100, 300):
            s.fmu.doStep(k * 1e-3, 1e-3)
            out.append(s.get(Q + DQ + vec("tau_dist")))
        return out

    first = run(plant)
    other = Slave(plant_fmu, name="restored")
    try:
        other.start()
        restored = other.fmu.deSerializeFMUstate(data)
        other.fmu.setFMUstate(restored)
        other.fmu.freeFMUstate(restored)
        assert run(other) == first  # bit-identical
    finally:
        other.close()
    # And in the same instance, after going on elsewhere.
    again = plant.fmu.deSerializeFMUstate(data)
    plant.fmu.setFMUstate(again)
    plant.fmu.freeFMUstate(again)
    assert run(plant) == first


def run_grid(plant_fmu, steps):
    s = Slave(plant_fmu)
    try:
        s.start({"dq0[1]": 0.4, "dq0[3]": -0.6, "disturbance_std": 0.3})
        tau = s.vrs(vec("tau"))
        t, out = 0.0, {}
        for h in steps:
            s.fmu.setReal(tau, list(ref.scripted_torque(t)))
            s.fmu.doStep(t, h)
            t += h
            out[round(t, 9)] = np.array(s.get(Q + DQ))
        return out
    finally:
        s.close()


def test_variable_step_agrees_with_fixed_step(plant_fmu):
    rng = np.random.default_rng(7)
    fixed = [0.001] * 500
    variable = []
    for _block in range(10):  # torque changes every 50 ms: keep those points in the grid
        cuts = np.sort(rng.uniform(0.0, 0.05, size=12))
        pts = np.concatenate([[0.0], cuts, [0.05]])
        variable += list(np.diff(pts))
    a, b = run_grid(plant_fmu, fixed), run_grid(plant_fmu, variable)
    common = [t for t in b if t in a]
    assert len(common) >= 10
    for t in common:
        assert np.max(np.abs(a[t] - b[t])) < 1e-9, t


def test_bad_input_is_an_error_with_a_logged_message(plant):
    plant.start()
    with pytest.raises(FMICallException):
        plant.fmu.setReal(plant.vrs(["tau[1]"]), [float("nan")])
    status, category, message = plant.messages[-1]
    assert status == 3 and category == "logStatusError"
    assert "tau[1]" in message and "finite" in message


def test_singularity_is_discarded_with_last_successful_time(plant):
    plant.start({"q0[2]": 0.01, "dq0[2]": -1.0})
    with pytest.raises(FMICallException) as e:
        plant.fmu.doStep(0.0, 0.1)
    assert e.value.status == 2  # fmi2Discard
    t = plant.fmu.getRealStatus(2)  # fmi2LastSuccessfulTime
    assert 0.009 < t < 0.0101
    assert "singular" in plant.messages[-1][2]
