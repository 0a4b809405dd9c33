"""SphericalMotor.fmu as an FMI 2.0 Model Exchange FMU under fmpy's own solvers: CVode and
Euler against the independent scipy reference and against the Co-Simulation plant, the
disturbance's hold boundaries hit as time events with exactly the splitmix64 values, and
the coordinate singularity reported by the event indicator and ended with
terminateSimulation."""

import math

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2Discard, fmi2LastSuccessfulTime

import plant_reference as ref
from conftest import HERE
from make_reference import PLANT_RUN
from smcstudy.core.slave import Slave, vec

Q, DQ = vec("q"), vec("dq")
# What the tests ask of the solvers: CVode at rtol 1e-12 within 1e-7 rad (1e-5 rad/s) of the
# reference (the error scales with rtol: this 1-s run amplifies it about 100-fold); explicit
# Euler at h = 1e-5 s within 1e-2 rad, its error falling tenfold from h = 1e-4 s (first order).
CVODE_RTOL, CVODE_TOL, CVODE_RATE_TOL = 1e-12, 1e-7, 1e-5
EULER_STEP, EULER_TOL = 1e-5, 1e-2


def torque_input():
    """The scripted torque (a new value every 50 ms) as an fmpy input table, each change a
    repeated time so that fmpy treats it as a time event."""
    rows = []
    for k in range(round(PLANT_RUN["stop"] / 0.05)):
        t0, t1 = k * 0.05, (k + 1) * 0.05
        u = ref.scripted_torque(t0)
        rows += [(t0, *u), (t1, *u)]
    return np.array(rows, dtype=[("time", float)] + [(n, float) for n in vec("tau")])


def run_me(plant_fmu, solver, extra=None, **kw):
    start = {"disturbance_std": PLANT_RUN["std"], "disturbance_hold": PLANT_RUN["hold"],
             "disturbance_seed": PLANT_RUN["seed"], **dict(zip(vec("dq0"), PLANT_RUN["dq0"])), **(extra or {})}
    messages = []
    r = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver=solver, stop_time=PLANT_RUN["stop"],
                     start_values=start, input=torque_input(), output=Q + DQ + vec("tau_dist"),
                     logger=lambda *a: messages.append(a), **{"output_interval": 0.01, **kw})
    return r, messages


def problems(messages):
    """The warnings and errors logged, but those at fmpy CVode's steps past the stop time (it
    steps past the last output point and interpolates back; docs/conformance.md)."""
    return [m for m in messages if m[2] != 0 and not (m[2] == 1 and b"after stopTime" in m[-1])]


def at(result, times, names):
    """The values at `times` (the last row with that time: after an event there)."""
    rows = []
    for t in times:
        i = np.flatnonzero(np.isclose(result["time"], t, rtol=0, atol=1e-12))[-1]
        rows.append([result[n][i] for n in names])
    return np.array(rows)


@pytest.fixture(scope="module")
def reference():
    return np.loadtxt(HERE / "reference" / "plant_scripted.csv", delimiter=",", skiprows=1)


def test_the_fmu_declares_model_exchange_beside_co_simulation(plant_fmu):
    md = read_model_description(str(plant_fmu))
    assert md.modelExchange is not None and md.coSimulation is not None
    assert md.numberOfEventIndicators == 1
    states = [d.variable.derivative.name for d in md.derivatives]
    assert states == Q + DQ
    assert [d.variable.name for d in md.derivatives] == DQ + vec("ddq")


def test_cvode_matches_the_reference_and_the_co_simulation_plant(plant_fmu, reference):
    r, messages = run_me(plant_fmu, "CVode", relative_tolerance=CVODE_RTOL)
    assert problems(messages) == []
    got = at(r, reference[:, 0], Q + DQ)
    err = np.abs(got - reference[:, 1:7]).max(axis=0)
    print(f"CVode (rtol {CVODE_RTOL}) vs reference: max |q| {err[:3].max():.3e} rad, max |dq| {err[3:].max():.3e} rad/s")
    assert err[:3].max() < CVODE_TOL and err[3:].max() < CVODE_RATE_TOL
    cs = co_simulation(plant_fmu)
    d = np.abs(got - cs).max(axis=0)
    print(f"CVode vs the Co-Simulation plant (RK4, 1e-4 s substeps): max |q| {d[:3].max():.3e} rad")
    assert d[:3].max() < CVODE_TOL


def co_simulation(plant_fmu, extra=None):
    """The same run through the Co-Simulation interface, at the reference's times."""
    s = Slave(plant_fmu)
    try:
        s.start({"disturbance_std": PLANT_RUN["std"], "disturbance_hold": PLANT_RUN["hold"],
                 "disturbance_seed": PLANT_RUN["seed"], **dict(zip(vec("dq0"), PLANT_RUN["dq0"])), **(extra or {})})
        tau = s.vrs(vec("tau"))
        n, h = round(PLANT_RUN["stop"] / PLANT_RUN["step"]), PLANT_RUN["step"]
        rows = []
        for k in range(n + 1):
            if k % 10 == 0:
                rows.append(list(s.get(Q + DQ)))
            if k < n:
                s.fmu.setReal(tau, list(ref.scripted_torque(k * h)))
                s.fmu.doStep(k * h, h)
        return np.array(rows)
    finally:
        s.close()


def test_euler_matches_the_reference_to_first_order(plant_fmu, reference):
    # fmpy's Euler takes one step per output interval.
    errors = []
    for h in (10 * EULER_STEP, EULER_STEP):
        r, messages = run_me(plant_fmu, "Euler", step_size=h, output_interval=h)
        assert messages == []
        errors.append(np.abs(at(r, reference[:, 0], Q) - reference[:, 1:4]).max())
        print(f"Euler (h = {h} s) vs reference: max |q| {errors[-1]:.3e} rad")
    assert errors[1] < EULER_TOL
    assert 5 < errors[0] / errors[1] < 20, errors


def test_the_hold_boundaries_are_time_events_with_the_splitmix_values(plant_fmu):
    r, _ = run_me(plant_fmu, "CVode", relative_tolerance=1e-8, record_events=True)
    hold, n = PLANT_RUN["hold"], round(PLANT_RUN["stop"] / PLANT_RUN["hold"])
    for k in range(n):
        t = k * hold
        # Every boundary is in the result, at exactly k T in double precision.
        rows = np.flatnonzero(r["time"] == t)
        assert len(rows) >= 1, f"no result row at t = {t!r}"
        after = rows[-1]
        want = ref.disturbance(PLANT_RUN["std"], PLANT_RUN["seed"], k)
        got = np.array([r[f"tau_dist[{i}]"][after] for i in (1, 2, 3)])
        assert ref.to_rounding(got, want, PLANT_RUN["std"]), (k, got, want)
        if k > 0:
            # Just before the boundary the previous value still holds.
            before = np.array([r[f"tau_dist[{i}]"][rows[0]] for i in (1, 2, 3)])
            prev = ref.disturbance(PLANT_RUN["std"], PLANT_RUN["seed"], k - 1)
            assert ref.to_rounding(before, prev, PLANT_RUN["std"]), k


def test_the_singularity_is_an_event_that_ends_the_simulation(plant_fmu):
    messages = []
    r = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver="CVode", stop_time=0.1,
                     start_values={"q0[2]": 0.01, "dq0[2]": -1.0}, output=Q, relative_tolerance=1e-8,
                     logger=lambda *a: messages.append(a))
    # beta = 0.01 - t reaches |sin beta| = 2e-6 (the indicator's zero) at t = 0.01 - 2e-6, up
    # to the solver's root finding: the run ends there, not at 0.1 s.
    end = r["time"][-1]
    assert end == pytest.approx(0.01 - 2e-6, abs=1e-7), end
    assert abs(math.sin(r["q[2]"][-1])) == pytest.approx(2e-6, rel=1e-3)
    texts = [m[-1].decode() if isinstance(m[-1], bytes) else str(m[-1]) for m in messages]
    assert any("terminateSimulation" in t and "singular" in t for t in texts), texts


def co_simulation_stop(plant_fmu, start):
    """Where the Co-Simulation plant, stepped at 1 ms from `start`, stops (the last good
    time of its discarded step)."""
    cs = Slave(plant_fmu).start(start)
    t = 0.0
    try:
        while t < 0.2:
            cs.fmu.doStep(t, 1e-3)
            t += 1e-3
    except FMICallException as e:
        assert e.status == fmi2Discard
    stop = cs.fmu.getRealStatus(fmi2LastSuccessfulTime)
    cs.close()
    return stop


@pytest.mark.parametrize("solver", ["CVode", "Euler"])
def test_model_exchange_stops_where_co_simulation_stops(plant_fmu, solver):
    """From beta = 0.0505 at -1 rad/s (output every 1 ms): CVode locates the indicator's
    root; fmpy's Euler only sees its sign change at a step. Both stop where the
    Co-Simulation plant's step is discarded (its last good time), not at the stop time."""
    start = {"q0[2]": 0.0505, "dq0[2]": -1.0}
    cs_stop = co_simulation_stop(plant_fmu, start)
    messages = []
    r = simulate_fmu(str(plant_fmu), fmi_type="ModelExchange", solver=solver, stop_time=0.2,
                     output_interval=1e-3, step_size=1e-4, start_values=start, output=Q,
                     relative_tolerance=1e-8, logger=lambda *a: messages.append(a))
    end = r["time"][-1]
    assert cs_stop == pytest.approx(0.0505, abs=1e-4)
    assert end == pytest.approx(cs_stop, abs=1e-3), (end, cs_stop)
    texts = [m[-1].decode() if isinstance(m[-1], bytes) else str(m[-1]) for m in messages]
    assert any("Euler angles are singular" in t for t in texts), texts


def test_the_band_limited_disturbance_agrees_between_model_exchange_and_co_simulation(plant_fmu, reference):
    """disturbance_kind = 1: Model Exchange evaluates the multisine at the solver's times,
    Co-Simulation at each RK4 substep's midpoint; the two runs agree within CVODE_TOL."""
    band = {"disturbance_kind": 1, "disturbance_bandwidth": 2.0}
    r, messages = run_me(plant_fmu, "CVode", extra=band, relative_tolerance=CVODE_RTOL)
    assert problems(messages) == []
    got = at(r, reference[:, 0], Q + DQ)
    cs = co_simulation(plant_fmu, band)
    d = np.abs(got - cs).max(axis=0)
    print(f"band-limited: CVode vs the Co-Simulation plant: max |q| {d[:3].max():.3e} rad, |dq| {d[3:].max():.3e} rad/s")
    assert d[:3].max() < CVODE_TOL and d[3:].max() < CVODE_RATE_TOL
    # The disturbance itself is on: the run differs from the held one.
    held = co_simulation(plant_fmu)
    assert np.abs(held - cs).max() > 1e3 * CVODE_TOL
