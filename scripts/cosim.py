"""The co-simulation master of the study, on fmpy's FMU2Slave API: plant and one controller
FMU in a closed loop, Gauss-Seidel (plant outputs -> controller inputs -> controller
outputs -> plant inputs -> step both). A Jacobi variant reproduces the schedule of
fmpy.ssp (every component steps on the values of the previous round) for comparison."""

import pathlib

import numpy as np

from slave import Slave, vec

ROOT = pathlib.Path(__file__).resolve().parent.parent
FMU_DIR = ROOT / "target" / "fmu"

CONTROLLERS = ["SMC", "SaturationSMC", "PDParallelSMC", "FuzzySMC"]
# SPEC section 5: plant parameters of the two scenarios (the controllers keep their model).
SCENARIOS = {
    "nominal": {},
    "uncertain": {"Ia": 0.013, "Ic": 0.012, "disturbance_std": 0.3},
}
STOP, STEP = 8.0, 1e-3

Q, DQ, TAU = vec("q"), vec("dq"), vec("tau")
PLANT_OUT = Q + DQ + vec("tau_dist")
CTRL_OUT = TAU + vec("S") + vec("q_ref")


def fmu(name):
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: run `cargo run --release --bin package`")
    return path


def closed_loop(controller, plant_params=None, controller_params=None, stop=STOP, step=STEP,
                scheme="gauss-seidel"):
    """Runs the loop and returns the trace at every communication point t_k = k step,
    k = 0..n: time, q, dq, tau_dist (plant), tau, S, q_ref (controller)."""
    n = round(stop / step)
    plant = Slave(fmu("SphericalMotor"), name="plant").start(plant_params or {})
    ctrl = Slave(fmu(controller), name="controller").start(controller_params or {})
    try:
        p_out, c_out = plant.vrs(PLANT_OUT), ctrl.vrs(CTRL_OUT)
        c_in, p_in = ctrl.vrs(Q + DQ), plant.vrs(TAU)
        rows = np.empty((n + 1, 1 + len(PLANT_OUT) + len(CTRL_OUT)))
        if scheme == "gauss-seidel":
            for k in range(n + 1):
                t = k * step
                y = plant.fmu.getReal(p_out)
                ctrl.fmu.setReal(c_in, y[:6])
                u = ctrl.fmu.getReal(c_out)
                rows[k, 0], rows[k, 1:10], rows[k, 10:] = t, y, u
                if k < n:
                    plant.fmu.setReal(p_in, u[:3])
                    plant.fmu.doStep(t, step)
                    ctrl.fmu.doStep(t, step)
        elif scheme == "jacobi":
            # fmpy.ssp: connector values start at 0; each round every component takes its
            # inputs from them, steps, and offers its outputs; connections apply after.
            tau, meas = [0.0] * 3, [0.0] * 6
            for k in range(n + 1):
                t = k * step
                y, u = plant.fmu.getReal(p_out), ctrl.fmu.getReal(c_out)
                rows[k, 0], rows[k, 1:10], rows[k, 10:] = t, y, u
                if k < n:
                    plant.fmu.setReal(p_in, tau)
                    plant.fmu.doStep(t, step)
                    ctrl.fmu.setReal(c_in, meas)
                    ctrl.fmu.doStep(t, step)
                    meas = list(plant.fmu.getReal(p_out))[:6]
                    tau = list(ctrl.fmu.getReal(c_out))[:3]
        else:
            raise ValueError(scheme)
    finally:
        plant.close()
        ctrl.close()
    return {
        "time": rows[:, 0], "q": rows[:, 1:4], "dq": rows[:, 4:7], "tau_dist": rows[:, 7:10],
        "tau": rows[:, 10:13], "S": rows[:, 13:16], "q_ref": rows[:, 16:19],
    }


TRACE_COLUMNS = ["time"] + Q + vec("q_ref") + DQ + TAU + vec("S") + vec("tau_dist")


def trace_table(r):
    return np.column_stack([r["time"], r["q"], r["q_ref"], r["dq"], r["tau"], r["S"], r["tau_dist"]])
