"""The closed loop in two co-simulation engines, from the project's own files: libcosim
(Open Simulation Platform; package libcosimpy) from the OSP system structure or from the
SSP file, and Ecos (package ecospy) from the SSP file.

Each run returns q of the plant at every communication point k = 0..n and tau_used: the
torque on the plant's input during step k (from t_k to t_k+1), k = 0..n-1. The engines log
that torque differently: libcosim's observer samples the plant's input at t_k+1 as the
value the step to t_k+1 used; Ecos reads it at t_k as the value just set for the next step.

Both engines use a Jacobi schedule after an exchange of outputs at initialization; the
study's master reproduces it as cosim.closed_loop(..., scheme="jacobi-exchanged", clock=
CLOCK[engine]), CLOCK being each engine's time arithmetic.

Engine problems handled here:
- the ecospy wheel links libtbb.so.12 but does not ship it: the PyPI package `tbb` does
  (in <venv>/lib); it is loaded by path, globally, before ecospy;
- libcosimpy's sample read-out trims as many samples as it finds step number 0 in, from the
  end: read from step 0, it loses the last one, which is read on its own;
- Ecos does not stop when an FMU returns fmi2Error: it logs the FMU's message at debug
  level and steps on (the FMU then refuses every call, so its outputs freeze). run_ecos
  reads Ecos's log (its stdout) and raises on such a message;
- libcosim ends the process (std::terminate) when an FMU fails during initialization; a
  failed step makes its step call return false, which run_libcosim raises on;
- neither wheel ships the proxy-FMU executable libcosim needs for out-of-process runs, so
  every FMU runs in the engine's process."""

import contextlib
import ctypes
import os
import pathlib
import sys
import tempfile
import time

import numpy as np

from smcstudy.engines import osp
from smcstudy.core.cosim import CONTROLLERS, SCENARIOS, STEP, STOP
from smcstudy.engines.orchestrations import ssp_parameters, ssp_path, ssp_step
from smcstudy.core.slave import vec

Q, TAU = vec("q"), vec("tau")
SOURCES = {"libcosim-osp": "libcosim, OSP file", "libcosim-ssp": "libcosim, SSP file", "ecos-ssp": "Ecos, SSP file"}
CLOCK = {"libcosim-osp": "nanoseconds", "libcosim-ssp": "nanoseconds", "ecos-ssp": "accumulated"}


def _libcosim_execution(controller, scenario, source, step, log_level, drive=False):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    # Its default level prints every FMU message (it instantiates them with loggingOn).
    log_output_level(getattr(CosimLogLevel, log_level.upper()))
    if source == "osp":
        if step != STEP:
            raise ValueError(f"the OSP files step at {STEP} s, not {step} s")
        return CosimExecution.from_osp_config_file(str(osp.config_path(controller, scenario, drive)))
    if step != ssp_step(controller, drive):
        raise ValueError(f"the SSP file steps at {ssp_step(controller, drive)} s, not {step} s")
    ex = CosimExecution.from_ssp_file(str(ssp_path(controller, drive)))
    # Its C API applies the first parameter set bound to a component (nominal); another
    # scenario's set, read from the same SSP, is given as initial values.
    if scenario != next(iter(SCENARIOS)):
        plant = ex.slave_index_from_instance_name("plant")
        refs = _references(ex, plant)
        for name, value in ssp_parameters(controller, scenario, drive).items():
            set_initial = ex.integer_initial_value if isinstance(value, int) else ex.real_initial_value
            assert set_initial(plant, refs[name], value), name
    return ex


def _references(ex, index):
    return {v.name.decode(): v.reference for v in ex.slave_variables(index)}


def _samples(observer, index, ref, n):
    """Samples of steps 0..n (see the module note on the read-out)."""
    _, steps, head = observer.time_series_real_samples(index, ref, from_step=0, sample_count=n + 1)
    _, last_step, last = observer.time_series_real_samples(index, ref, from_step=n, sample_count=1)
    got = list(steps) + list(last_step)
    if got != list(range(n + 1)):
        raise RuntimeError(f"libcosim returned steps {got[:3]}..{got[-3:]}, not 0..{n}")
    return list(head) + list(last)


def run_libcosim(controller, scenario="nominal", source="osp", stop=STOP, step=STEP, record=True,
                 log_level="warning", drive=False):
    from libcosimpy.CosimEnums import CosimVariableType
    from libcosimpy.CosimObserver import CosimObserver
    n = round(stop / step)
    t0 = time.perf_counter()
    ex = _libcosim_execution(controller, scenario, source, step, log_level, drive)
    plant = ex.slave_index_from_instance_name("plant")
    refs = _references(ex, plant)
    if record:
        observer = CosimObserver.create_time_series()
        assert ex.add_observer(observer)
        for name in Q + TAU:
            assert observer.start_time_series(plant, refs[name], CosimVariableType.REAL), name
    if not ex.step(n):
        raise RuntimeError(f"libcosim ({source}) stopped: {ex.status()}")
    wall = time.perf_counter() - t0
    if not record:
        return {"wall": wall}
    cols = [_samples(observer, plant, refs[name], n) for name in Q + TAU]
    trace = np.array(cols).T
    return {"q": trace[:, :3], "tau_used": trace[1:, 3:], "wall": wall}


def _ecos():
    """ecospy, with the libtbb.so.12 its wheel lacks loaded first from the `tbb` package."""
    if "ecospy" not in sys.modules:
        tbb = pathlib.Path(sys.prefix) / "lib" / "libtbb.so.12"
        if sys.platform.startswith("linux"):
            if not tbb.is_file():
                raise FileNotFoundError(f"{tbb} is missing: the PyPI package tbb provides it")
            ctypes.CDLL(str(tbb), mode=ctypes.RTLD_GLOBAL)
    import ecospy
    return ecospy


@contextlib.contextmanager
def _native_stdout(path):
    """Sends what native code writes to stdout (file descriptor 1) to `path` meanwhile."""
    libc = ctypes.CDLL(None)
    sys.stdout.flush()
    saved = os.dup(1)
    with open(path, "wb") as f:
        os.dup2(f.fileno(), 1)
    try:
        yield
    finally:
        libc.fflush(None)
        os.dup2(saved, 1)
        os.close(saved)


ECOS_LEVELS = ["trace", "debug", "info", "warning", "error", "critical"]


def _ecos_log(path, log_level):
    """Ecos's log of a run: its lines at `log_level` or above are shown; an FMU error
    (which Ecos reports at debug level and steps on) raises."""
    lines = pathlib.Path(path).read_text(errors="replace").splitlines()
    shown = ECOS_LEVELS[ECOS_LEVELS.index(log_level):]
    for line in lines:
        if any(f"[{lvl}]" in line or f"[{lvl[:4]}]" in line for lvl in shown):
            print(line, flush=True)
    failed = [line for line in lines if "fmi2Error" in line or "fmi2Fatal" in line]
    if failed:
        raise RuntimeError("an FMU failed in Ecos (which does not stop for it):\n" + "\n".join(failed[:5]))


def run_ecos(controller, scenario="nominal", stop=STOP, step=STEP, record=True, log_level="warning", drive=False):
    ecospy = _ecos()
    if log_level not in ECOS_LEVELS:
        raise ValueError(f"Ecos log level {log_level!r}: one of {ECOS_LEVELS}")
    # At debug level Ecos prints the FMUs' error messages: caught to raise on them.
    level = ECOS_LEVELS[min(ECOS_LEVELS.index(log_level), 1)]
    ecospy.EcosLib.set_log_level({"warning": "warn"}.get(level, level))
    with tempfile.TemporaryDirectory() as tmp:
        log = pathlib.Path(tmp) / "ecos.log"
        with _native_stdout(log):
            r = _ecos_loop(ecospy, controller, scenario, round(stop / step), step, record, drive)
        _ecos_log(log, log_level)
    return r


def _ecos_loop(ecospy, controller, scenario, n, step, record, drive=False):
    names = [f"plant::{v}" for v in Q + TAU]
    t0 = time.perf_counter()
    sim = ecospy.EcosSimulation(ssp_path=str(ssp_path(controller, drive)), step_size=step)
    try:
        if not sim.init(parameter_set=scenario):
            raise RuntimeError(f"Ecos did not initialize: {ecospy.EcosLib.get_last_error()}")
        if not record:
            sim.step(n)
            sim.terminate()
            return {"wall": time.perf_counter() - t0}
        rows = np.empty((n + 1, len(names)))
        for k in range(n + 1):
            rows[k] = [sim.get_real(v) for v in names]
            if k < n:
                sim.step(1)
        wall = time.perf_counter() - t0
        sim.terminate()
    finally:
        sim.free()
    return {"q": rows[:, :3], "tau_used": rows[:-1, 3:], "wall": wall}


def run(engine, controller, scenario="nominal", stop=STOP, step=STEP, record=True, log_level="warning", drive=False):
    """One closed loop in `engine` (a key of SOURCES). log_level: the engine's own
    (trace, debug, info, warning, error). drive: the loop with the Actuator and the Sensor
    (<controller>_drive_loop.ssp, <controller>_drive_loop_osp/)."""
    if not stop >= step > 0:  # libcosim takes a negative step count as a very long run
        raise ValueError(f"stop {stop} s and step {step} s: at least one step")
    if engine in ("libcosim-osp", "libcosim-ssp"):
        return run_libcosim(controller, scenario, engine.split("-")[1], stop, step, record, log_level, drive)
    if engine == "ecos-ssp":
        return run_ecos(controller, scenario, stop, step, record, log_level, drive)
    raise ValueError(f"unknown engine {engine!r}: one of {list(SOURCES)}")


LOG_LEVELS = ("trace", "debug", "info", "warning", "error")
LONGEST = 1000.0  # [s]: a run of the command line ends in bounded time


def main(argv):
    from smcstudy.core.cli import Parser, whole_steps
    p = Parser(prog="python -m smcstudy engines", description="One closed loop in a co-simulation engine.")
    p.add_argument("engine", choices=list(SOURCES))
    p.add_argument("controller", choices=list(CONTROLLERS))
    p.add_argument("scenario", choices=list(SCENARIOS))
    p.add_argument("--stop", type=float, default=STOP,
                   help=f"[s]: a whole number of {STEP:g} s steps, at most {LONGEST:g} s (default {STOP:g})")
    p.add_argument("--log-level", default="warning", choices=LOG_LEVELS)
    p.add_argument("--drive", action="store_true", help="the loop with the Actuator and the Sensor")
    a = p.parse_args(argv)
    if not 0 < a.stop <= LONGEST or not whole_steps(a.stop, STEP):
        p.error(f"--stop must be in (0, {LONGEST:g}] s and a whole number of {STEP:g} s steps")
    r = run(a.engine, a.controller, a.scenario, stop=a.stop, log_level=a.log_level, drive=a.drive)
    print(f"{SOURCES[a.engine]}: {a.controller} {a.scenario}, {a.stop:g} s in {r['wall']:.3f} s; "
          f"q at the end {r['q'][-1].tolist()}", flush=True)


if __name__ == "__main__":
    main(sys.argv[1:])
