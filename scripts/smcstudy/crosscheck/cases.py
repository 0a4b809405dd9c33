"""What each model's cross-check case is: its input trajectory and its reference result,
computed by the independent references in fmu-tests/ (plant_reference, controller_reference,
parasitic_reference: written from docs/spec.md, not from the Rust code), never by the FMU.

Where a result is read. An importer's Co-Simulation loop sets the inputs of t_k, calls
fmi2DoStep(t_k, h) and records the outputs at t_k+1, before it sets the inputs of t_k+1 (fmpy,
and the loop the rules' Compliance Checker runs). So row 0 is the output after initialization
with the inputs of t_0, and row k+1 the output at t_k+1 from the inputs of t_k and the state
after the step: for the controllers that is the value the references compute below, not the one
the same model gives once the inputs of t_k+1 are set; the Sensor reports there the sample it
took of the inputs of t_k (docs/spec.md section 6).

Inputs. The plant's and the Actuator's inputs are torques held over each step: steps at the
communication points, written as two rows at the same time (the rules' example), the value
after the step holding until the next one. The controllers' and the Sensor's inputs are the
angles and rates of a closed loop, continuous, one row per communication point: an importer
that interpolates linearly and one that holds the last row read the same values there. The
sign laws' sign(S) and the Sensor's rounding are then evaluated on exactly those numbers; the
margins (the smallest |S| and the smallest distance to a rounding boundary) say how far they
are from flipping."""

import functools
import math
import sys
from dataclasses import dataclass, field

import numpy as np

from smcstudy.core import cosim

sys.path.insert(0, str(cosim.ROOT / "fmu-tests"))  # the references live beside the tests that use them
import controller_reference as cref  # noqa: E402
import parasitic_reference as aref  # noqa: E402
import plant_reference as pref  # noqa: E402

# fmpy's cross-check runs a Co-Simulation FMU at its default experiment's step (1 ms),
# doubled until there are at most 1000 steps, and compares on 1000 points spread evenly
# over the reference: 999 steps of 1 ms put those points on the reference's own rows. (With
# 1000 steps a period-2 torque resampled between its rows loses its peaks, and fmpy counted
# 73% of an exact result as outliers.)
CONTROL_STOP, CONTROL_STEP = 0.999, 1e-3
PLANT_STOP, PLANT_STEP = 1.0, 1e-3  # smooth: the resampling does not matter
SENSOR_STOP = CONTROL_STOP
LOOP_LAW = "SMC"  # the closed loop whose torque and angles drive the Actuator and the Sensor


@dataclass
class Case:
    model: str
    kinds: tuple  # "cs", "me"
    step: float
    stop: float
    times: np.ndarray  # the communication points
    inputs: dict  # name -> values at the communication points (steps: held over [t_k, t_k+1))
    steps: bool  # inputs written as steps (two rows at each communication point)
    reference: dict  # name -> values at the communication points
    notes: list = field(default_factory=list)  # the ReadMe's lines on this case


def grid(stop, step):
    n = round(stop / step)
    return np.round(np.arange(n + 1) * step, 12)


def starts(model):
    """The model's parameters at their declared start values (the modelDescription's), as
    the references name them: "K[1..3]" -> K, a list."""
    from fmpy import read_model_description
    md = read_model_description(str(cosim.fmu(model)))
    out = {}
    for v in md.modelVariables:
        if v.causality != "parameter":
            continue
        value = {"Boolean": lambda x: x == "true", "Integer": int}.get(v.type, float)(v.start)
        base, _, index = v.name.partition("[")
        if index:
            out.setdefault(base, []).append(value)
        else:
            out[base] = value
    return out


def vec(name):
    return [f"{name}[{i}]" for i in (1, 2, 3)]


def columns(prefix, values):
    return {n: np.asarray(values)[:, i] for i, n in enumerate(vec(prefix))}


def plant():
    """The plant under a torque that takes a new constant value every 50 ms (the scripted
    torque of fmu-tests), from rest at the start values."""
    p = starts("SphericalMotor")
    times = grid(PLANT_STOP, PLANT_STEP)
    tau = np.array([pref.scripted_torque(t) for t in times])
    x = pref.simulate(times, pref.scripted_torque, p["Ia"], p["Ic"], tuple(p["q0"]), tuple(p["dq0"]))
    energy = [pref.kinetic_energy(p["Ia"], p["Ic"], r[:3], r[3:]) for r in x]
    ref = {**columns("q", x[:, :3]), **columns("dq", x[:, 3:]), "energy": np.array(energy)}
    notes = ["Inputs: tau, a new constant value every 50 ms (a sine of the interval's index per axis), "
             "held: steps at communication points.",
             "Reference: fmu-tests/plant_reference.py (scipy DOP853 at rtol 1e-12 on each interval where the "
             "torque is constant), the same for Co-Simulation and Model Exchange."]
    return Case("SphericalMotor", ("cs", "me"), PLANT_STEP, PLANT_STOP, times, columns("tau", tau), True, ref,
                notes)


@functools.lru_cache(maxsize=None)  # SMC's feeds its own case, the Actuator's and the Sensor's
def recorded_loop(law, stop):
    """The study's nominal closed loop of `law` (the FMUs, fmpy master): its angles, rates
    and torque at the communication points, the inputs of the cases below (not modified)."""
    return cosim.closed_loop(law, cosim.SCENARIOS["nominal"], stop=stop, step=CONTROL_STEP)


def controller(law):
    p = dict(cref.DEFAULTS, **starts(law))
    loop = recorded_loop(law, CONTROL_STOP)
    times, q, dq = loop["time"], loop["q"], loop["dq"]
    rows = controller_rows(law, p, times, q, dq)
    tau, e, S = (np.array([r[i] for r in rows]) for i in range(3))
    inputs = {**columns("q", q), **columns("dq", dq)}
    for name in ("q_ref_in", "dq_ref_in", "ddq_ref_in"):
        inputs.update(columns(name, np.zeros((len(times), 3))))  # unused: the start value reference = 1 (step)
    margin = float(np.abs(S).min())
    rounding = np.finfo(float).eps * float(max(np.abs(dq).max(), (np.array(p["lambda"]) * np.abs(e)).max()))
    notes = [f"Inputs: q and dq of the study's nominal closed loop of {law} (fmpy master, h = {CONTROL_STEP} s), "
             "one row per communication point; the external reference inputs are 0 (unused: the step "
             "reference is the start value).",
             "Reference: fmu-tests/controller_reference.py on those inputs, the law's integral state "
             "advanced per sample as docs/spec.md says; row k+1 is the output after the step from t_k."]
    if law != "SaturationSMC":  # the boundary layer's law has no sign(S)
        notes.append(f"Smallest |S| over the rows and axes: {margin:.3g} rad/s, {margin / rounding:.2g} times the "
                     "rounding of its largest term (2^-52 |term|): no input read to its last bit flips sign(S).")
    ref = {**columns("tau", tau), **columns("e", e), **columns("S", S)}
    return Case(law, ("cs",), CONTROL_STEP, CONTROL_STOP, times, inputs, False, ref, notes)


def controller_rows(law, p, times, q, dq):
    """(tau, e, S) as an importer records them: row 0 after initialization, row k+1 after the
    step from t_k (inputs of t_k, the integral state after that step, time t_k+1)."""
    integral, v = np.zeros(3), np.zeros(3)

    def out(k, t):
        r = cref.reference(int(p["reference"]), t, p, q[0], None)
        return cref.torque(law, p, q[k], dq[k], r, integral, v)

    rows = [out(0, times[0])]
    h = times[1] - times[0]
    for k in range(len(times) - 1):
        _, e, S = out(k, times[k])
        integral = integral + e * h
        if law == "SuperTwistingSMC":
            v = v - np.array(p["k2"]) * cref.sign(S) * h
        rows.append(out(k, times[k + 1]))
    return rows


def actuator():
    p = starts("Actuator")
    loop = recorded_loop(LOOP_LAW, CONTROL_STOP)
    times, cmd = loop["time"], loop["tau"]
    out = np.column_stack([aref.actuator(times, cmd[:-1, i], int(p["order"]), p["mu"], p["delay"],
                                         p["tau_limit"], p["rate_limit"]) for i in range(3)])
    notes = [f"Inputs: tau_cmd, the torque {LOOP_LAW} commands in the study's nominal closed loop "
             f"(h = {CONTROL_STEP} s), held over each step: steps at the communication points.",
             "Reference: fmu-tests/parasitic_reference.py (the exact solution of the lag with the command held), "
             "at the start values (order 2, mu 2 ms, no delay, no limits)."]
    return Case("Actuator", ("cs",), CONTROL_STEP, CONTROL_STOP, times, columns("tau_cmd", cmd), True,
                columns("tau", out), notes)


def sensor():
    p = starts("Sensor")
    loop = recorded_loop(LOOP_LAW, SENSOR_STOP)
    times, q, dq = loop["time"], loop["q"], loop["dq"]
    kw = dict(counts=int(p["counts"]), noise_q=p["noise_q"], noise_dq=p["noise_dq"], seed=int(p["seed"]),
              delay=int(p["delay"]), velocity=int(p["velocity"]), filter=p["filter"])
    samples = aref.sensor(times, q, dq, **kw)
    rows = np.vstack([samples[:1], samples[:-1]])  # row k+1: sample k, of the inputs of t_k
    d = 2 * math.pi / kw["counts"]
    margin = float(np.abs(np.abs(q / d) % 1.0 - 0.5).min() * d)
    notes = [f"Inputs: q and dq of the study's nominal closed loop of {LOOP_LAW} (h = {CONTROL_STEP} s), one row "
             "per communication point.",
             "Reference: fmu-tests/parasitic_reference.py at the start values (4096 counts, no noise, the rate "
             "from the quantized angle through the 2 ms filter); row k+1 is sample k, of the inputs of t_k, "
             "taken by the step from t_k and read after it (row 0: sample 0, after initialization).",
             f"Smallest distance of an input angle to a rounding boundary: {margin:.3g} rad."]
    ref = {**columns("q_meas", rows[:, :3]), **columns("dq_meas", rows[:, 3:])}
    return Case("Sensor", ("cs",), CONTROL_STEP, SENSOR_STOP, times, {**columns("q", q), **columns("dq", dq)},
                False, ref, notes)


# One maker per model, in the order of the tree.
CASES = [plant] + [functools.partial(controller, law) for law in cosim.CONTROLLERS] + [actuator, sensor]
