"""Worker side of the gain sweep: one closed loop per task, in the container FMU of the
law (plant and controller stepped Gauss-Seidel inside one FMU, as the study's master does,
bit for bit), and its metrics; then the same loop again with the initial angle beta moved by
one ulp (the conditioning probe, core/conditioning): a run whose metrics move beyond its
tolerance is ill-conditioned, its numbers set by rounding, not by the law; a run that
comes near the Euler angles' singularity is near-singular. Neither is scored.

The container FMUs travel from the client to every worker inside a Dask worker plugin, are
extracted once per worker and loaded and instantiated once per worker process; a run
resets the instance and runs it. fmpy loads the FMU and makes the set-up calls; the loop
calls its C functions through cffi: per step one fmi2DoStep and one fmi2GetReal of q, the
applied torque, tau_dist and the command."""

import ctypes
import hashlib
import io
import math
import os
import pathlib
import shutil
import time
import zipfile

import numpy as np
from distributed import WorkerPlugin, get_worker
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
    fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free

from smcstudy import native
from smcstudy.native import FFI
from smcstudy.core import conditioning
from smcstudy.core import gains
from smcstudy.core import inertia
from smcstudy.core import metrics

PLUGIN = "smc-fmu-loops"
# The trace's columns: q, the applied torque, tau_dist and the controller's command. Without
# the drive the applied torque is the command; with it (the container exposes actuator.tau)
# it is the actuator's output.
def outputs(names):
    applied = "actuator.tau" if "actuator.tau[1]" in names else "controller.tau"
    return [f"{n}[{i}]" for n in ("plant.q", applied, "plant.tau_dist", "controller.tau") for i in (1, 2, 3)]
WARNING = 1  # fmi2OK = 0, fmi2Warning = 1; Discard, Error, Fatal end the run
PLANT_PARAMETERS = ("Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth")
PROBE_ANGLE = "plant.q0[2]"


class FMUFailed(Exception):
    """The FMU of a run failed (an error status or Discard): a result, recorded with its
    reason. Anything else a task raises (a worker without the FMUs, a lost scheduler) is
    not a result: the task fails, and the client leaves its runs undone."""


class LoopFMUs(WorkerPlugin):
    """Carries the container FMUs {law: bytes} to each worker and extracts them there, each
    into a folder named by its content's digest: a later sweep on the same workers (the
    plugin registered again) never unpacks over a library a worker process has loaded; it
    finds the same FMU already there, or a changed one in a new folder."""
    name = PLUGIN

    def __init__(self, files, native_lib):
        self.files, self.native = files, native_lib
        self.dirs = {}

    def setup(self, worker):
        root = pathlib.Path(worker.local_directory) / PLUGIN
        for law, data in self.files.items():
            self.dirs[law] = _unpack(root / law / hashlib.sha256(data).hexdigest()[:16],
                                     lambda tmp, data=data: zipfile.ZipFile(io.BytesIO(data)).extractall(tmp))
        d = _unpack(root / "native" / hashlib.sha256(self.native).hexdigest()[:16],
                    lambda tmp: (tmp / "libsmcnative.so").write_bytes(self.native))
        native.load(d / "libsmcnative.so")
        self.files, self.native = {}, b""  # unpacked: the bytes are not needed any more


def _unpack(d, write):
    """Folder `d`, filled by write(tmp) once: a later plugin with the same bytes finds it."""
    if not (d / ".extracted").exists():
        tmp = d.with_name(d.name + f".tmp{os.getpid()}")
        tmp.mkdir(parents=True, exist_ok=True)
        write(tmp)
        (tmp / ".extracted").touch()
        try:
            tmp.rename(d)
        except OSError:  # another process of this worker got there first
            shutil.rmtree(tmp, ignore_errors=True)
    return d


class Loop:
    """One loaded container FMU and one instance of it; run() is one closed loop, from a
    reset instance (fmi2Reset: back to the state after instantiation), or a new one after
    a failed run."""

    def __init__(self, unzip_dir):
        md = read_model_description(str(pathlib.Path(unzip_dir) / "modelDescription.xml"))
        self.vr = {v.name: v.valueReference for v in md.modelVariables}
        self.type = {v.name: v.type for v in md.modelVariables}
        self.start = {v.name: v.start for v in md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append(message.decode(errors="replace"))

        self._logger = fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2CallbackFunctions(logger=self._logger,
                                               allocateMemory=fmi2CallbackAllocateMemoryTYPE(calloc),
                                               freeMemory=fmi2CallbackFreeMemoryTYPE(free))
        self.fmu = FMU2Slave(guid=md.guid, unzipDirectory=str(unzip_dir),
                             modelIdentifier=md.coSimulation.modelIdentifier, instanceName="loop")
        # The two functions of the loop, from the library fmpy loaded (it stays loaded as long as self.fmu).
        self._fns = [FFI.cast("void *", ctypes.cast(getattr(self.fmu.dll, f), ctypes.c_void_p).value)
                     for f in ("fmi2DoStep", "fmi2GetReal")]
        self.nout = len(outputs(self.vr))
        self.out_vr = FFI.new(f"unsigned int[{self.nout}]", [self.vr[n] for n in outputs(self.vr)])
        self.filled = 0  # rows of the last run's trace (all, or up to a failure)
        self._out = None
        self.state = "fresh"  # fresh, used (reset before the next run), failed (replaced)
        self.fmu.instantiate(callbacks=self.callbacks)

    def _set(self, values):
        """All Integer values in one call, all Real ones in another."""
        ints = [(self.vr[n], int(v)) for n, v in values.items() if self.type[n] == "Integer"]
        reals = [(self.vr[n], float(v)) for n, v in values.items() if self.type[n] != "Integer"]
        for setter, pairs in ((self.fmu.setInteger, ints), (self.fmu.setReal, reals)):
            if pairs:
                setter([vr for vr, _ in pairs], [v for _, v in pairs])

    def run(self, start_values, stop, step):
        """q, tau and tau_dist at t_k = k step, k = 0..n (n = stop / step); FMUFailed on an
        FMU error (self.trace() then holds the rows up to it)."""
        try:
            return self._run(start_values, stop, step)
        except FMUFailed:
            raise
        except Exception as e:  # fmpy's checked calls: an FMU error status
            raise FMUFailed(f"{type(e).__name__}: {e}") from e

    def _run(self, start_values, stop, step):
        self.messages.clear()
        f = self.fmu
        if self.state == "failed":
            # fmpy's container runtime does not recover from a failed step by fmi2Reset (its
            # next step then expects the old time): a new instance.
            f.fmi2FreeInstance(f.component)
            f.instantiate(callbacks=self.callbacks)
        elif self.state == "used":
            f.reset()
        self.state = "failed"
        f.setupExperiment(startTime=0.0, stopTime=stop)
        f.enterInitializationMode()
        self._set(start_values)
        f.exitInitializationMode()
        out = self._steps(round(stop / step), step)
        self.state = "used"
        return out

    def _steps(self, n, step):
        """n steps in native.smc_loop: one call, the trace written into one array."""
        if self._out is None or self._out.shape[0] != n + 1:
            self._out = np.empty((n + 1, self.nout))
        status, which = FFI.new("int *"), FFI.new("int *")
        self.filled = native.lib().smc_loop(*self._fns, FFI.cast("void *", self.fmu.component), n, step,
                                            self.out_vr, self.nout, FFI.cast("double *", FFI.from_buffer(self._out)),
                                            status, which)
        if status[0] != 0:
            t = (self.filled - 1) * step
            where = ("fmi2GetReal at t = 0", f"fmi2DoStep at t = {t:g}", f"fmi2GetReal at t = {t + step:g}")
            self.filled = max(self.filled, 0)
            raise FMUFailed(self._why(where[which[0]]))
        return self._out.copy()

    def trace(self):
        """The rows the last run filled."""
        return self._out[:self.filled].copy()

    def _why(self, where):
        return f"{where} failed: " + ("; ".join(self.messages[-3:]) or "no message")


_loops = {}


def loop(law, dirs=None):
    """The worker's loaded container FMU of `law` (loaded on first use), from the worker
    plugin's folders or from `dirs` {law: unzipped container} outside Dask; one per folder,
    so that a sweep with other FMUs loads those."""
    d = pathlib.Path((dirs or get_worker().plugins[PLUGIN].dirs)[law])
    if d not in _loops:
        _loops[d] = Loop(d)
    return _loops[d]


def start_values(run, probe_start=None):
    """The container's start values of a run; `probe_start`: beta's start moved to it."""
    v = {f"plant.{k}": run[k] for k in PLANT_PARAMETERS}
    for g in gains.GAINS:
        if not math.isnan(run[g]):
            v.update({f"controller.{name}": run[g] for name in gains.variables(g)})
    if probe_start is not None:
        v[PROBE_ANGLE] = probe_start
    return v


def evaluate(trace, step, target, probe=False):
    """The metrics of the applied torque, and the command's chattering (the same torque
    without the drive) and the applied torque's rate RMS over the late window; for the
    `probe`, only what conditioning.PROBED compares."""
    t = np.arange(len(trace)) * step
    m = metrics.compute({"time": t, "q": trace[:, :3], "tau": trace[:, 3:6]}, target)
    if probe:
        return metrics.resolved_row(m), metrics.tracked(t, trace[:, :3], target)
    late = t >= metrics.STEP_WINDOW - 1e-12
    same = np.array_equal(trace[:, 9:12], trace[:, 3:6])  # no drive: the command is the applied torque
    m["chattering_command"] = m["chattering_rms"] if same else \
        metrics.band_stats(metrics.highpass(trace[:, 9:12], step)[late], step)[0]
    m["rate_rms"] = metrics.rate_rms(trace[:, 3:6], step, late)
    return metrics.resolved_row(m), metrics.tracked(t, trace[:, :3], target)


_floors = {}


def floor_of(trace, run, step, complete):
    """The metric's floor of the run's disturbance (the chattering RMS of the torque that only
    cancels it): it depends on the disturbance alone, so it is computed once per disturbance
    and worker process."""
    if not complete:
        return math.nan  # a run cut short has no floor of its own (whatever ran before it)
    key = (run["disturbance_std"], run["disturbance_seed"], run["disturbance_kind"], run["disturbance_bandwidth"],
           len(trace), step)
    if key not in _floors:
        _floors[key] = metrics.floor(trace[:, 6:9], step)[0]
    return _floors[key]


def max_rate(x, step):
    """The largest |dx/dt| of a sampled signal, by differences (0 for one sample)."""
    return float(np.max(np.abs(np.diff(x, axis=0)))) / step if len(x) > 1 else 0.0


def trajectory(trace, run, step, complete=True):
    """What the (possibly partial) trace says of the run's conditioning and its plant: the
    least |sin beta|, the least eigenvalue of H(q) along it, the largest |tau_dist| and
    |d tau_dist / dt| and the metric's floor."""
    beta = trace[:, 1]
    return metrics.resolved_row({"min_sin_beta": float(np.min(np.abs(np.sin(beta)))),
                                 "lambda_min": float(np.min(inertia.lambda_min(run["Ia"], run["Ic"], beta))),
                                 "max_tau_dist": float(np.max(np.abs(trace[:, 6:9]))),
                                 "max_dtau_dist": max_rate(trace[:, 6:9], step),
                                 "floor_rms": floor_of(trace, run, step, complete)})


def measure(the_loop, values, run, stop, step, target, facts=True):
    """One closed loop -> (status, metrics, trajectory facts; {} unless `facts`)."""
    try:
        trace = the_loop.run(values, stop, step)
    except FMUFailed as e:  # an FMU error or Discard: recorded with its reason, on one line
        return "failed: " + " ".join(str(e).split()), {}, trajectory(the_loop.trace(), run, step, False) if facts else {}
    m, tracked = evaluate(trace, step, np.asarray(target), probe=not facts)
    return ("ok" if tracked else "not tracked"), m, trajectory(trace, run, step) if facts else {}


def run_one(run, stop, step, target, dirs=None):
    """The task: one run of the sweep and its probe -> its row (the run's fields, status,
    metrics, conditioning; the wall time and the worker in `seconds` and `worker`, which
    the tables leave out)."""
    t0 = time.perf_counter()
    row = dict(run)
    the_loop = loop(run["law"], dirs)  # no FMUs here is not a result: the task fails
    beta0 = float(the_loop.start[PROBE_ANGLE])
    main = measure(the_loop, start_values(run), run, stop, step, target)
    probe = measure(the_loop, start_values(run, conditioning.probe_start(beta0)), run, stop, step, target, False)
    row["status"] = main[0]
    row.update(main[1])
    row.update(main[2])
    row.update(conditioning.condition(main, probe))
    row["seconds"] = time.perf_counter() - t0
    row["worker"] = get_worker().address if dirs is None else "local"
    return row


def run_batch(runs, stop, step, target):
    return [run_one(r, stop, step, target) for r in runs]
