"""The FMI 3.0 plant (target/fmu/3.0/SphericalMotor.fmu) as a Model Exchange FMU under fmpy's
FMI 3.0 solvers: the scripted torque and the held disturbance through CVode, against the
FMI 2.0 Model Exchange run, the Co-Simulation plant and the independent scipy reference;
the hold boundaries as time events with the splitmix64 values; and the singularity as a
state event that ends the run where Co-Simulation stops."""

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu

import plant_reference as ref
from conftest import HERE
from make_reference import PLANT_RUN
from smcstudy.core.slave import vec
from test_model_exchange import (CVODE_RATE_TOL, CVODE_RTOL, CVODE_TOL, DQ, Q, at, co_simulation,
                                 co_simulation_stop, problems, run_me, torque_input)


@pytest.fixture(scope="module")
def plant3(plant_fmu):
    return plant_fmu.parent / "3.0" / "SphericalMotor.fmu"


def torque_input3():
    """The scripted torque of the FMI 2.0 tests as one array input."""
    t2 = torque_input()
    out = np.zeros(len(t2), dtype=[("time", float), ("tau", float, (3,))])
    out["time"] = t2["time"]
    out["tau"] = np.column_stack([t2[n] for n in vec("tau")])
    return out


def run_me3(plant3, solver, extra=None, **kw):
    start = {"disturbance_std": PLANT_RUN["std"], "disturbance_hold": PLANT_RUN["hold"],
             "disturbance_seed": PLANT_RUN["seed"], "dq0": list(PLANT_RUN["dq0"]), **(extra or {})}
    messages = []
    r = simulate_fmu(str(plant3), fmi_type="ModelExchange", solver=solver, stop_time=PLANT_RUN["stop"],
                     start_values=start, input=torque_input3(), output=["q", "dq", "tau_dist"],
                     logger=log_into(messages), debug_logging=True, **{"output_interval": 0.01, **kw})
    return r, messages


def log_into(messages):
    """An fmpy FMI 3.0 logger (loggingOn: FMI 3.0 logs nothing without it) that keeps the
    messages that are not the per-call trace (logCalls), which loggingOn also turns on."""
    def log(env, status, category, message):
        if category != b"logCalls":
            messages.append((env, b"SphericalMotor", status, category, message))
    return log



def at3(result, times):
    """q and dq at `times` (the last row with that time: after an event there)."""
    rows = []
    for t in times:
        i = np.flatnonzero(np.isclose(result["time"], t, rtol=0, atol=1e-12))[-1]
        rows.append(np.concatenate([result["q"][i], result["dq"][i]]))
    return np.array(rows)


def test_the_fmi3_plant_declares_model_exchange(plant3):
    md = read_model_description(str(plant3))
    assert md.modelExchange.modelIdentifier == "SphericalMotor" and md.coSimulation is not None
    assert [d.variable.name for d in md.derivatives] == ["dq", "ddq"]
    assert [d.variable.derivative.name for d in md.derivatives] == ["q", "dq"]
    assert md.numberOfContinuousStates == 6 and md.numberOfEventIndicators == 1
    assert [e.variable.name for e in md.eventIndicators] == ["singularity_indicator"]


def test_cvode_fmi3_equals_fmi2_model_exchange_co_simulation_and_the_reference(plant_fmu, plant3):
    """The held disturbance on (std 0.3 N.m, new every 10 ms), the scripted torque, CVode at
    rtol 1e-12: the FMI 3.0 run against the FMI 2.0 one (same solver, same tolerance), the
    Co-Simulation plant and the reference, all within CVODE_TOL (1e-7 rad)."""
    reference = np.loadtxt(HERE / "reference" / "plant_scripted.csv", delimiter=",", skiprows=1)
    r3, m3 = run_me3(plant3, "CVode", relative_tolerance=CVODE_RTOL)
    r2, m2 = run_me(plant_fmu, "CVode", relative_tolerance=CVODE_RTOL)
    assert problems(m3) == [] and problems(m2) == []
    got3, got2 = at3(r3, reference[:, 0]), at(r2, reference[:, 0], Q + DQ)
    d32 = np.abs(got3 - got2).max(axis=0)
    dref = np.abs(got3 - reference[:, 1:7]).max(axis=0)
    dcs = np.abs(got3 - co_simulation(plant_fmu)).max(axis=0)
    print(f"FMI 3.0 ME vs FMI 2.0 ME (CVode, rtol {CVODE_RTOL}, {len(reference)} points): max |q| "
          f"{d32[:3].max():.3e} rad, max |dq| {d32[3:].max():.3e} rad/s")
    print(f"FMI 3.0 ME vs reference: max |q| {dref[:3].max():.3e} rad; vs Co-Simulation: max |q| "
          f"{dcs[:3].max():.3e} rad")
    assert d32[:3].max() <= CVODE_TOL and d32[3:].max() <= CVODE_RATE_TOL
    assert dref[:3].max() < CVODE_TOL and dref[3:].max() < CVODE_RATE_TOL
    assert dcs[:3].max() < CVODE_TOL
    # The disturbance is on: without it the run differs.
    quiet, _ = run_me3(plant3, "CVode", extra={"disturbance_std": 0.0}, relative_tolerance=CVODE_RTOL)
    assert np.abs(at3(quiet, reference[:, 0]) - got3).max() > 1e3 * CVODE_TOL


def test_the_hold_boundaries_are_time_events_in_fmi3_too(plant3):
    r, _ = run_me3(plant3, "CVode", relative_tolerance=1e-8, record_events=True)
    hold, n = PLANT_RUN["hold"], round(PLANT_RUN["stop"] / PLANT_RUN["hold"])
    for k in range(n):
        rows = np.flatnonzero(r["time"] == k * hold)
        assert len(rows) >= 1, f"no result row at t = {k * hold!r}"
        want = ref.disturbance(PLANT_RUN["std"], PLANT_RUN["seed"], k)
        assert ref.to_rounding(r["tau_dist"][rows[-1]], want, PLANT_RUN["std"]), k
        if k > 0:
            before = ref.disturbance(PLANT_RUN["std"], PLANT_RUN["seed"], k - 1)
            assert ref.to_rounding(r["tau_dist"][rows[0]], before, PLANT_RUN["std"]), k


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_fmi3_model_exchange_stops_where_co_simulation_stops(plant_fmu, plant3, solver):
    """From beta = 0.0505 at -1 rad/s: the FMI 3.0 ME run ends within 1e-3 s of the FMI 2.0
    Co-Simulation plant's last good time, with the singularity logged."""
    cs_stop = co_simulation_stop(plant_fmu, {"q0[2]": 0.0505, "dq0[2]": -1.0})
    messages = []
    r = simulate_fmu(str(plant3), fmi_type="ModelExchange", solver=solver, stop_time=0.2, output_interval=1e-3,
                     step_size=1e-4, start_values={"q0": [0.0, 0.0505, 0.0], "dq0": [0.0, -1.0, 0.0]},
                     output=["q"], relative_tolerance=1e-8, logger=log_into(messages), debug_logging=True)
    end = r["time"][-1]
    print(f"FMI 3.0 ME ({solver}) ends at {end:.6f} s, the Co-Simulation plant at {cs_stop:.6f} s")
    assert end == pytest.approx(cs_stop, abs=1e-3), (end, cs_stop)
    texts = [m[-1].decode() if isinstance(m[-1], bytes) else str(m[-1]) for m in messages]
    assert any("Euler angles are singular" in t for t in texts), texts


@pytest.mark.parametrize("version", ["2.0", "3.0"])
@pytest.mark.parametrize("h", [1e-5, 1e-4])
def test_fmpys_euler_loop_onto_the_pole_ends_at_the_event(plant_fmu, plant3, version, h):
    """Issue 29, review round 4, item 1: fmpy's own ME Euler loop reads the outputs (R,
    shaft, tau_dist, energy) at the state-event step before it enters Event Mode. They are
    defined there and read OK; the event update then ends the run with terminateSimulation,
    short of the stop time, with beta at the pole."""
    fmu = plant3 if version == "3.0" else plant_fmu
    start = {"q0": [0.0, 0.2, 0.0], "dq0": [0.0, -0.5, 0.0]}
    if version == "2.0":
        start = {f"{n}[{i + 1}]": v for n, x in start.items() for i, v in enumerate(x)}
    # A logger of the test's own: fmpy's native logging proxy keeps one global Python logger,
    # so with none here it would call the last test's (freed) one.
    messages = []
    logger = log_into(messages) if version == "3.0" else (lambda *a: messages.append(a))
    r = simulate_fmu(str(fmu), fmi_type="ModelExchange", solver="Euler", step_size=h, stop_time=0.5,
                     start_values=start, output_interval=1e-3, record_events=True, logger=logger,
                     debug_logging=version == "3.0")
    beta = r["q"][:, 1] if version == "3.0" else r["q[2]"]
    assert r["time"][-1] < 0.45, r["time"][-1]
    assert abs(np.sin(beta[-1])) < 1e-4, beta[-1]
    said = [(m[2], m[-1].decode()) for m in messages if m[2] != 0]
    assert len(said) == 1 and said[0][0] == 1 and "Euler angles are singular" in said[0][1], said
