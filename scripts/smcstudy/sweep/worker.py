"""Worker side of the gain sweep: one closed loop per task, in the container FMU of the
law (plant and controller stepped Gauss-Seidel inside one FMU, as the study's master does,
bit for bit), and its metrics; then the same loop again with the initial angle beta moved by
one ulp (the conditioning probe, core/conditioning): a run whose metrics move beyond its
tolerance is ill-conditioned, its numbers set by rounding, not by the law; a run that
comes near the Euler angles' singularity is near-singular. Neither is scored.

The container FMUs and the compiled loop (smcstudy.native) travel from the client to every
worker inside a Dask worker plugin, are extracted once per worker and loaded and
instantiated once per worker process (core/loop.Loop); a run resets the instance and runs
it, all its steps in one call into compiled code."""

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

from smcstudy import native
from smcstudy.core import conditioning
from smcstudy.core.loop import FMUFailed, Loop
from smcstudy.core import gains
from smcstudy.core import inertia
from smcstudy.core import metrics

PLUGIN = "smc-fmu-loops"
# The trace's columns: q, the applied torque, tau_dist and the controller's command. Without
# the drive the applied torque is the command; with it (the container exposes actuator.tau)
# it is the actuator's output.
# What a loop reads each step: "full" all four, "main" all but tau_dist (known from an
# earlier run of the same disturbance: Disturbances), "probe" q and the applied torque (its
# metrics need no more). Reading tau_dist makes the plant evaluate its deferred outputs,
# about a fifth of a step's cost.
READS = {"full": ("plant.q", "applied", "plant.tau_dist", "controller.tau"),
         "main": ("plant.q", "applied", "controller.tau"),
         "probe": ("plant.q", "applied")}


def outputs(names, kind="full"):
    drive = "actuator.tau[1]" in names
    applied = "actuator.tau" if drive else "controller.tau"
    # Without the drive the command is the applied torque: a "main" run reads it once.
    kept = READS["probe"] if kind == "main" and not drive else READS[kind]
    return [f"{applied if n == 'applied' else n}[{i}]" for n in kept for i in (1, 2, 3)]
PLANT_PARAMETERS = ("Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth")
PROBE_ANGLE = "plant.q0[2]"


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


class Disturbances:
    """The tau_dist traces a worker process has read, by plant and disturbance. The plant's
    disturbance is a function of time and its disturbance parameters alone (docs/spec.md,
    the plant), whatever the loop does: the first complete run of a disturbance reads it,
    the later ones (other gains, other laws) take it from here and read only q and the
    torques. fmu-tests/test_sweep_replay.py holds the rows equal to those read every run."""
    LIMIT = 512  # traces kept (8 s at 0.25 ms: 0.8 MB each)

    def __init__(self):
        self.traces = {}

    @staticmethod
    def key(the_loop, run, n, step):
        return (the_loop.plant, run["disturbance_std"], run["disturbance_seed"], run["disturbance_kind"],
                run["disturbance_bandwidth"], n, step)

    def get(self, key):
        return self.traces.get(key)

    def keep(self, key, tau_dist):
        if len(self.traces) >= self.LIMIT:
            self.traces.pop(next(iter(self.traces)))  # the oldest
        self.traces[key] = tau_dist.copy()


_disturbances = Disturbances()


def with_disturbance(trace, known):
    """A "main" trace [q, applied, command] (without the drive [q, applied]) as a "full" one
    [q, applied, tau_dist, command]."""
    command = trace[:, 6:9] if trace.shape[1] > 6 else trace[:, 3:6]
    return np.column_stack([trace[:, :6], known[:len(trace)], command])


def measure(the_loop, values, run, stop, step, target, facts=True):
    """One closed loop -> (status, metrics, trajectory facts; {} unless `facts`). Without
    `facts` (the probe) it reads only q and the applied torque."""
    n = round(stop / step)
    key = Disturbances.key(the_loop, run, n, step)
    known = _disturbances.get(key) if facts else None
    kind = "probe" if not facts else "main" if known is not None else "full"
    try:
        trace = the_loop.run(values, stop, step, outputs(the_loop.vr, kind))
    except FMUFailed as e:  # an FMU error or Discard: recorded with its reason, on one line
        if not facts:
            return "failed: " + " ".join(str(e).split()), {}, {}
        part = the_loop.trace()
        part = with_disturbance(part, known) if kind == "main" else part
        return "failed: " + " ".join(str(e).split()), {}, trajectory(part, run, step, False)
    if kind == "main":
        trace = with_disturbance(trace, known)
    elif kind == "full":
        _disturbances.keep(key, trace[:, 6:9])
    m, tracked = evaluate(trace, step, np.asarray(target), probe=not facts)
    return ("ok" if tracked else "not tracked"), m, trajectory(trace, run, step) if facts else {}


def run_one(run, stop, step, target, dirs=None):
    """The task: one run of the sweep and, if it tracked, its probe -> its row (the run's fields, status,
    metrics, conditioning; the wall time and the worker in `seconds` and `worker`, which
    the tables leave out)."""
    t0 = time.perf_counter()
    row = dict(run)
    the_loop = loop(run["law"], dirs)  # no FMUs here is not a result: the task fails
    beta0 = float(the_loop.start[PROBE_ANGLE])
    main = measure(the_loop, start_values(run), run, stop, step, target)
    row["status"] = main[0]
    row.update(main[1])
    row.update(main[2])
    if main[0] == "ok":  # only a run that tracked can be scored: only it needs its probe
        probe = measure(the_loop, start_values(run, conditioning.probe_start(beta0)), run, stop, step, target, False)
        row.update(conditioning.condition(main, probe))
    else:
        row.update(conditioning.unprobed())
    row["seconds"] = time.perf_counter() - t0
    row["worker"] = get_worker().address if dirs is None else "local"
    return row


def run_batch(runs, stop, step, target):
    return [run_one(r, stop, step, target) for r in runs]
