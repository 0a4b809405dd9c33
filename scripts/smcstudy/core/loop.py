"""A closed loop in a container FMU (FMI 2.0 Co-Simulation: plant, controller and, with the
drive, Actuator and Sensor, stepped inside it by fmpy's container runtime), run from
Python with every step in compiled code: fmpy loads the FMU and makes the set-up calls,
native.smc_loop makes the fmi2DoStep and fmi2GetReal calls of the whole run in one call
and writes the outputs asked for into one array. The sweep's workers and the study's
runs use it."""

import ctypes
import hashlib
import pathlib

import numpy as np
from fmpy import read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
    fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE, calloc, free

from smcstudy import native
from smcstudy.native import FFI


class FMUFailed(Exception):
    """The FMU of a run failed (an error status or Discard): a result, recorded with its
    reason. Anything else a task raises (a worker without the FMUs, a lost scheduler) is
    not a result: the task fails, and the client leaves its runs undone."""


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
        self._reads = {}
        plant = pathlib.Path(unzip_dir) / "resources" / "SphericalMotor" / "binaries" / "linux64" / "SphericalMotor.so"
        # Which plant this is: the disturbances a worker keeps are those of one plant binary.
        self.plant = hashlib.sha256(plant.read_bytes()).hexdigest() if plant.is_file() else str(unzip_dir)
        self.filled = 0  # rows of the last run's trace (all, or up to a failure)
        self._out, self._buffers = None, {}
        self.state = "fresh"  # fresh, used (reset before the next run), failed (replaced)
        self.fmu.instantiate(callbacks=self.callbacks)

    def _set(self, values):
        """All Integer values in one call, all Real ones in another."""
        ints = [(self.vr[n], int(v)) for n, v in values.items() if self.type[n] == "Integer"]
        reals = [(self.vr[n], float(v)) for n, v in values.items() if self.type[n] != "Integer"]
        for setter, pairs in ((self.fmu.setInteger, ints), (self.fmu.setReal, reals)):
            if pairs:
                setter([vr for vr, _ in pairs], [v for _, v in pairs])

    def reads(self, names):
        """The value references of `names`, as the compiled loop takes them (made once)."""
        names = tuple(names)
        if names not in self._reads:
            self._reads[names] = FFI.new(f"unsigned int[{len(names)}]", [self.vr[n] for n in names])
        return self._reads[names]

    def run(self, start_values, stop, step, names):
        """The variables `names` at t_k = k step, k = 0..n (n = stop / step), one row each;
        FMUFailed on an FMU error (self.trace() then holds the rows up to it)."""
        try:
            return self._run(start_values, stop, step, self.reads(names))
        except FMUFailed:
            raise
        except Exception as e:  # fmpy's checked calls: an FMU error status
            raise FMUFailed(f"{type(e).__name__}: {e}") from e

    def _run(self, start_values, stop, step, vr):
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
        out = self._steps(round(stop / step), step, vr)
        self.state = "used"
        return out

    def _steps(self, n, step, vr):
        """n steps in native.smc_loop: one call, the trace of the outputs `vr` written into one array."""
        nout = len(vr)
        if self._buffers.get(nout, np.empty(0)).shape != (n + 1, nout):
            self._buffers[nout] = np.empty((n + 1, nout))  # one per trace shape, reused run after run
        self._out = self._buffers[nout]
        status, which = FFI.new("int *"), FFI.new("int *")
        self.filled = native.lib().smc_loop(*self._fns, FFI.cast("void *", self.fmu.component), n, step,
                                            vr, nout, FFI.cast("double *", FFI.from_buffer(self._out)),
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
