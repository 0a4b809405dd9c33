"""The co-simulation master of the study, on fmpy's FMU2Slave API: plant and one controller
FMU in a closed loop, Gauss-Seidel (plant outputs -> controller inputs -> controller
outputs -> plant inputs -> step both). Two Jacobi variants reproduce the schedules of
fmpy.ssp and of the co-simulation engines (every component steps on the values of the
previous round) for comparison."""

import pathlib

import numpy as np
from fmpy import read_model_description

from smcstudy.core import models
from smcstudy.core.slave import Slave, Slave3, vec

from smcstudy import ROOT
FMU_DIR = ROOT / "target" / "fmu"

CONTROLLERS = models.CONTROLLERS
# The band-limited disturbance (the plant's disturbance_kind = 1): the torque it needs is
# smooth, so chattering is compared in the scenarios without the held disturbance.
BAND_LIMITED = {"disturbance_kind": 1, "disturbance_bandwidth": 2.0}
_UNCERTAIN = {"Ia": 0.013, "Ic": 0.012, "disturbance_std": 0.3}
# docs/spec.md section 5: the plant parameters of each scenario (the controllers keep their
# model); the one place they are set: the study, the sweep, the loop references, the SSP,
# OSP and container orchestrations and the engines all take them from here.
SCENARIOS = {
    "nominal": {},
    "uncertain": _UNCERTAIN,
    "uncertain_smooth": {**_UNCERTAIN, **BAND_LIMITED},
}
# Where chattering is compared; the held disturbance ("uncertain") is for the error.
CHATTER_SCENARIOS = ("nominal", "uncertain_smooth")
STOP, STEP = 8.0, 1e-3

Q, DQ, TAU = vec("q"), vec("dq"), vec("tau")
PLANT_OUT = Q + DQ + vec("tau_dist")
CTRL_OUT = TAU + vec("S") + vec("q_ref")


def scenario_parameters(scenario):
    """Every plant parameter any scenario changes, with its value in `scenario` (the plant's
    start value where the scenario keeps it): what a parameter file of the scenario holds."""
    names = sorted({n for values in SCENARIOS.values() for n in values})
    kind = {"Integer": int, "Real": float}
    start = {v.name: kind[v.type](v.start) for v in read_model_description(str(fmu("SphericalMotor"))).modelVariables
             if v.name in names}
    return {n: type(start[n])(SCENARIOS[scenario].get(n, start[n])) for n in names}


def start_values(name):
    """The start value of every variable of model `name`, by variable name: from its source XML,
    which the FMI 2.0 FMU carries verbatim (so known before anything is packaged)."""
    md = read_model_description(str(ROOT / "modelDescription" / f"{name}.xml"))
    out = {}
    for v in md.modelVariables:
        if v.start is not None:
            out[v.name] = {"true": 1.0, "false": 0.0}.get(str(v.start).lower(), None)
            if out[v.name] is None:
                out[v.name] = float(v.start)
    return out


def fmu(name, fmi=2):
    """The packaged FMU of model `name` in FMI version `fmi` (2: target/fmu, 3: target/fmu/3.0)."""
    path = (FMU_DIR if fmi == 2 else FMU_DIR / "3.0") / f"{name}.fmu"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo run --release --bin package`")
    return path


SCHEMES = ("gauss-seidel", "jacobi", "jacobi-exchanged")
CLOCKS = ("uniform", "nanoseconds", "accumulated")


def communication_points(n, step, clock="uniform"):
    """t_0..t_n and the step sizes h_0..h_{n-1} a master passes to fmi2DoStep:
    - uniform: t_k = k step, h = step (the study's master, fmpy);
    - nanoseconds: time kept as integer nanoseconds, t_k = k step_ns / 1e9 and
      h_k = t_{k+1} - t_k in double (libcosim);
    - accumulated: t_{k+1} = t_k + step in double, h = step (Ecos)."""
    if clock == "uniform":
        t = np.arange(n + 1) * step
        return t, np.full(n, step)
    if clock == "nanoseconds":
        ns = round(step * 1e9)
        t = np.array([k * ns / 1e9 for k in range(n + 1)])
        return t, np.diff(t)
    if clock == "accumulated":
        t = np.empty(n + 1)
        t[0] = 0.0
        for k in range(n):
            t[k + 1] = t[k] + step
        return t, np.full(n, step)
    raise ValueError(f"unknown clock {clock!r}: one of {CLOCKS}")


# The Actuator and Sensor FMUs with every parasitic effect off: the loop through them must
# equal the loop without them (docs/spec.md section 6).
IDEAL_PARASITICS = {"Actuator": {"mu": 0.0, "delay": 0.0, "rate_limit": 0.0, "tau_limit": 0.0},
                    "Sensor": {"counts": 0, "noise_q": 0.0, "noise_dq": 0.0, "delay": 0, "velocity": 0}}
# Their connections: the FMU, its inputs and its outputs.
PARASITIC_PORTS = {"Actuator": (vec("tau_cmd"), TAU), "Sensor": (Q + DQ, vec("q_meas") + vec("dq_meas"))}


def closed_loop(controller, plant_params=None, controller_params=None, stop=STOP, step=STEP,
                scheme="gauss-seidel", clock="uniform", fmi=2, parasitics=None, drive_substeps=1):
    """Runs the loop and returns the trace at every communication point t_k, k = 0..n: time, q, dq, tau_dist (plant), tau, S, q_ref (controller), and tau_in: the
    torque set on the plant for the step from t_k (row n: the one a further step would use).

    Schedules:
    - gauss-seidel (the study's): plant outputs -> controller inputs -> controller
      outputs -> plant inputs, then step both;
    - jacobi (fmpy.ssp): connector values start at 0; each round every component steps on
      them, then the outputs read after the steps become the next round's inputs;
    - jacobi-exchanged (libcosim, Ecos): as jacobi, but the outputs are first exchanged at
      initialization (controller inputs <- plant outputs, then plant torque <- the
      controller's torque on them), so the first step uses the Gauss-Seidel values.
    `clock` is the engine's time arithmetic (communication_points); `fmi` the FMI version of
    the FMUs (2 or 3: the same models through fmpy's FMU2Slave or FMU3Slave API).
    `parasitics`: {"Actuator": params, "Sensor": params} (both, or either with the
    gauss-seidel scheme) puts those FMUs in the loop: controller -> Actuator -> plant ->
    Sensor -> controller; then tau is the command and tau_in the applied torque. With the
    Jacobi schemes each of the four steps on what the others gave after the previous step
    (jacobi-exchanged: after one pass along the loop from the plant at initialization).
    `drive_substeps` N (gauss-seidel with parasitics): the controller samples and steps at
    `step`; the plant, the Actuator and the Sensor exchange and step N times in it, at step / N
    (the plant then holds the Actuator's output over step / N, not over the whole step)."""
    if scheme not in SCHEMES:
        raise ValueError(f"unknown scheme {scheme!r}: one of {SCHEMES}")
    parasitics = parasitics or {}
    if set(parasitics) - set(PARASITIC_PORTS) or (
            parasitics and scheme != "gauss-seidel" and set(parasitics) != set(PARASITIC_PORTS)):
        raise ValueError(f"parasitics: some of {sorted(PARASITIC_PORTS)} (both with a Jacobi scheme)")
    n = round(stop / step)
    kind = Slave if fmi == 2 else Slave3
    slaves = []
    try:
        plant = kind(fmu("SphericalMotor", fmi), name="plant").start(plant_params or {})
        slaves.append(plant)
        ctrl = kind(fmu(controller, fmi), name="controller").start(controller_params or {})
        slaves.append(ctrl)
        chain, drive = {}, {}
        for name, params in parasitics.items():
            slaves.append(kind(fmu(name, fmi), name=name.lower()).start(params))
            chain[name], drive[name] = _through(slaves[-1], *PARASITIC_PORTS[name]), slaves[-1]
        points = communication_points(n, step, clock)
        if drive_substeps != 1 and (scheme != "gauss-seidel" or not chain):
            raise ValueError("drive_substeps needs the gauss-seidel scheme and parasitics")
        rows = _run(plant, ctrl, points, scheme, chain, drive_substeps) if scheme == "gauss-seidel" or not chain \
            else _run_jacobi_drive(plant, ctrl, points, scheme, drive)
    finally:
        for s in slaves:
            s.close()
    return {
        "time": rows[:, 0], "q": rows[:, 1:4], "dq": rows[:, 4:7], "tau_dist": rows[:, 7:10],
        "tau": rows[:, 10:13], "S": rows[:, 13:16], "q_ref": rows[:, 16:19], "tau_in": rows[:, 19:22],
    }


def _through(slave, inputs, outputs):
    """A component between two others: sets its inputs, returns its outputs; and its step."""
    si, so = slave.vrs(inputs), slave.vrs(outputs)

    def through(x):
        slave.set_real(si, x)
        return list(slave.get_real(so))
    return through, slave.fmu.doStep


def _run(plant, ctrl, points, scheme, chain=None, substeps=1):
    chain = chain or {}
    actuate = chain.get("Actuator", (lambda x: x, None))[0]
    sense = chain.get("Sensor", (lambda x: x, None))[0]
    extra_steps = [step for _, step in chain.values()]
    times, steps = points
    n = len(steps)
    p_out, c_out = plant.vrs(PLANT_OUT), ctrl.vrs(CTRL_OUT)
    c_in, p_in = ctrl.vrs(Q + DQ), plant.vrs(TAU)
    get_p, get_c = plant.get_real, ctrl.get_real
    set_p, set_c = plant.set_real, ctrl.set_real
    rows = np.empty((n + 1, 1 + len(PLANT_OUT) + len(CTRL_OUT) + 3))
    gauss_seidel = scheme == "gauss-seidel"
    tau, meas = [0.0] * 3, [0.0] * 6
    if scheme == "jacobi-exchanged":
        meas = list(get_p(p_out))[:6]
        set_c(c_in, meas)
        tau = list(get_c(c_out))[:3]
    for k in range(n + 1):
        t = times[k]
        y = get_p(p_out)
        if gauss_seidel:
            set_c(c_in, sense(list(y[:6])))
        u = get_c(c_out)
        if gauss_seidel:
            tau = actuate(list(u[:3]))
        rows[k, 0], rows[k, 1:10], rows[k, 10:19], rows[k, 19:] = t, y, u, tau
        if k == n:
            break
        if substeps > 1:
            _substeps(plant, ctrl, (t, steps[k], substeps), u, tau, (actuate, sense, extra_steps), (p_out, p_in))
            continue
        set_p(p_in, tau)
        plant.fmu.doStep(t, steps[k])
        if not gauss_seidel:
            set_c(c_in, meas)
        ctrl.fmu.doStep(t, steps[k])
        for do_step in extra_steps:
            do_step(t, steps[k])
        if not gauss_seidel:
            # Both read after the steps, before any new input is set.
            meas = list(get_p(p_out))[:6]
            tau = list(get_c(c_out))[:3]
    return rows


def _substeps(plant, ctrl, when, u, tau, drive, ports):
    """One controller step of the drive exchanged finer: the controller steps once over h
    with its command u held; plant, Actuator and Sensor exchange and step N times over h / N."""
    t, h, n = when
    actuate, sense, extra_steps = drive
    p_out, p_in = ports
    ctrl.fmu.doStep(t, h)
    d = h / n
    for j in range(n):
        tj = t + j * d
        if j:
            sense(list(plant.get_real(p_out)[:6]))  # the Sensor's inputs at the substep
            tau = actuate(list(u[:3]))  # the Actuator's output now (its command held)
        plant.set_real(p_in, tau)
        plant.fmu.doStep(tj, d)
        for do_step in extra_steps:
            do_step(tj, d)


def _run_jacobi_drive(plant, ctrl, points, scheme, drive):
    """The four-FMU loop on a Jacobi schedule: each step every FMU's inputs are the outputs
    the others gave after the previous step (0 at first; jacobi-exchanged: the values of one
    pass plant -> Sensor -> controller -> Actuator -> plant at initialization)."""
    sensor, actuator = drive["Sensor"], drive["Actuator"]
    s_in, s_out = sensor.vrs(PARASITIC_PORTS["Sensor"][0]), sensor.vrs(PARASITIC_PORTS["Sensor"][1])
    a_in, a_out = actuator.vrs(PARASITIC_PORTS["Actuator"][0]), actuator.vrs(PARASITIC_PORTS["Actuator"][1])
    p_out, c_out = plant.vrs(PLANT_OUT), ctrl.vrs(CTRL_OUT)
    c_in, p_in = ctrl.vrs(Q + DQ), plant.vrs(TAU)
    times, steps = points
    n = len(steps)
    rows = np.empty((n + 1, 1 + len(PLANT_OUT) + len(CTRL_OUT) + 3))
    y, meas, cmd, applied = [0.0] * 6, [0.0] * 6, [0.0] * 3, [0.0] * 3
    if scheme == "jacobi-exchanged":
        y = list(plant.get_real(p_out))[:6]
        sensor.set_real(s_in, y)
        meas = list(sensor.get_real(s_out))
        ctrl.set_real(c_in, meas)
        cmd = list(ctrl.get_real(c_out))[:3]
        actuator.set_real(a_in, cmd)
        applied = list(actuator.get_real(a_out))
    for k in range(n + 1):
        t = times[k]
        rows[k, 0], rows[k, 1:10], rows[k, 10:19], rows[k, 19:] = t, plant.get_real(p_out), ctrl.get_real(c_out), applied
        if k == n:
            break
        plant.set_real(p_in, applied)
        sensor.set_real(s_in, y)
        ctrl.set_real(c_in, meas)
        actuator.set_real(a_in, cmd)
        for s in (plant, ctrl, sensor, actuator):
            s.fmu.doStep(t, steps[k])
        y, meas = list(plant.get_real(p_out))[:6], list(sensor.get_real(s_out))
        cmd, applied = list(ctrl.get_real(c_out))[:3], list(actuator.get_real(a_out))
    return rows


TRACE_COLUMNS = ["time"] + Q + vec("q_ref") + DQ + TAU + vec("S") + vec("tau_dist")


def trace_table(r):
    return np.column_stack([r["time"], r["q"], r["q_ref"], r["dq"], r["tau"], r["S"], r["tau_dist"]])
