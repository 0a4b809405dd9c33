"""The study's closed loops in the law's container FMU (fmpy's container runtime steps plant
and controller Gauss-Seidel inside it), every step in compiled code (core/loop): the trace
cosim.closed_loop's master gives, bit for bit (fmu-tests/test_native.py), for a
fraction of its cost. Runs that need per-step control from Python (the Jacobi schedules,
the engines, the FMI 3.0 slaves) stay on the master."""

import pathlib
import tempfile
import zipfile

import numpy as np

from smcstudy.core import cosim
from smcstudy.core.loop import Loop
from smcstudy.core.slave import vec
from smcstudy.engines import orchestrations

SIGNALS = (("q", "plant.q"), ("dq", "plant.dq"), ("tau_dist", "plant.tau_dist"), ("tau", "controller.tau"),
           ("S", "controller.S"), ("q_ref", "controller.q_ref"))
NAMES = [n for _, base in SIGNALS for n in vec(base)]
_loops = {}


def loop(controller, drive=False, step=cosim.STEP, actuator=None):
    """This process's loaded container of `controller` (with the drive: the Actuator's
    `actuator` parameters set), built from the packaged FMUs the first time (a container
    left by an earlier build may hold other FMUs)."""
    # One container per set of the Actuator's names: their values are set on each run.
    key = (controller, drive, step, tuple(sorted(actuator or {})))
    if key not in _loops:
        d = pathlib.Path(tempfile.mkdtemp(prefix=f"container-{controller}-"))
        with zipfile.ZipFile(orchestrations.build_container(controller, drive, step, actuator)) as z:
            z.extractall(d)
        _loops[key] = Loop(d)
    return _loops[key]


def start_values(plant_params, controller_params, actuator=None):
    """The container's names of the plant's, the controller's and the Actuator's start values."""
    return {**{f"plant.{k}": v for k, v in (plant_params or {}).items()},
            **{f"controller.{k}": v for k, v in (controller_params or {}).items()},
            **{f"actuator.{k}": v for k, v in (actuator or {}).items()}}


def closed_loop(controller, plant_params=None, controller_params=None, stop=cosim.STOP, step=cosim.STEP,
                drive=False, actuator=None):
    """cosim.closed_loop's trace (Gauss-Seidel, FMI 2.0) from the container: time, q, dq,
    tau_dist, tau (the controller's command), S, q_ref and tau_in (the torque set on the
    plant for the step from t_k: the command, or with the drive the Actuator's output).
    `drive`: the Actuator and the Sensor in the loop, the Actuator's SETTABLE parameters
    `actuator` set (cosim.closed_loop's parasitics={"Actuator": actuator, "Sensor": {}})."""
    the_loop = loop(controller, drive, step, actuator)
    names = NAMES + (vec("actuator.tau") if drive else [])
    rows = the_loop.run(start_values(plant_params, controller_params, actuator), stop, step, names)
    out = {"time": np.arange(len(rows)) * step}
    for k, (name, _) in enumerate(SIGNALS):
        out[name] = rows[:, 3 * k:3 * k + 3]
    out["tau_in"] = rows[:, 18:21].copy() if drive else out["tau"].copy()
    return out
