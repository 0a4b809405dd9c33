"""Thin convenience wrappers over fmpy's FMU2Slave and FMU3Slave: variables by name (the
FMI 2.0 scalar names, `q[1]`, for both), a recording logger, and the usual set-up sequence.
`get_real(sel)` / `set_real(sel, values)` take what `vrs(names)` returned, so one master
runs either version."""

import re
import shutil

from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave, fmi2CallbackFunctions, fmi2CallbackLoggerTYPE, \
    fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE
from fmpy.fmi2 import calloc, free


class Slave:
    def __init__(self, path, name="instance", unzip_dir=None):
        self.md = read_model_description(str(path))
        self._own_dir = unzip_dir is None
        self.dir = unzip_dir or extract(str(path))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.type = {v.name: v.type for v in self.md.modelVariables}
        self.messages = []

        def log(env, instance, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi2CallbackLoggerTYPE(log)
        self.callbacks = fmi2CallbackFunctions()
        self.callbacks.logger = self._logger
        self.callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
        self.callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
        self.fmu = FMU2Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        self.fmu.instantiate(callbacks=self.callbacks)

    def start(self, params=None, start_time=0.0, stop_time=None):
        self.fmu.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.fmu.enterInitializationMode()
        self.set(params or {})
        self.fmu.exitInitializationMode()
        return self

    def set(self, values):
        for name, value in values.items():
            t = self.type[name]
            if t == "Real":
                self.fmu.setReal([self.vr[name]], [value])
            elif t == "Integer":
                self.fmu.setInteger([self.vr[name]], [int(value)])
            else:
                self.fmu.setBoolean([self.vr[name]], [bool(value)])

    def get(self, names):
        return self.fmu.getReal([self.vr[n] for n in names])

    def vrs(self, names):
        return [self.vr[n] for n in names]

    def get_real(self, sel):
        return self.fmu.getReal(sel)

    def set_real(self, sel, values):
        self.fmu.setReal(sel, values)

    def close(self):
        try:
            self.fmu.terminate()
        except Exception:
            pass
        self.fmu.freeInstance()
        if self._own_dir:
            shutil.rmtree(self.dir, ignore_errors=True)


def vec(name, n=3):
    return [f"{name}[{i}]" for i in range(1, n + 1)]


class Slave3(Slave):
    """The FMI 3.0 FMU of a model through fmpy's FMU3Slave, with `Slave`'s interface. FMI 3.0
    variables are arrays: a scalar name `q[2]` is element 2 of `q`; `vrs(names)` needs whole
    arrays in order (q[1], q[2], q[3], ...) and gives their value references and the number
    of values. Closing is `Slave.close`."""

    def __init__(self, path, name="instance", unzip_dir=None):
        # Not Slave.__init__: that one instantiates through FMI 2.0.
        from fmpy.fmi3 import FMU3Slave, fmi3LogMessageCallback
        self.md = read_model_description(str(path))
        self._own_dir = unzip_dir is None
        self.dir = unzip_dir or extract(str(path))
        self.var = {v.name: v for v in self.md.modelVariables}
        self.messages = []

        def log(env, status, category, message):
            self.messages.append((status, category.decode(), message.decode()))

        self._logger = fmi3LogMessageCallback(log)
        self.fmu = FMU3Slave(guid=self.md.guid, unzipDirectory=self.dir,
                             modelIdentifier=self.md.coSimulation.modelIdentifier, instanceName=name)
        # FMI 3.0: loggingOn = false silences the FMU, errors included, and true turns on
        # every category, the per-call trace too: on, then the trace off.
        self.fmu.instantiate(loggingOn=True, logMessage=self._logger)
        self.fmu.setDebugLogging(False, ["logCalls"])

    def _element(self, name):
        """(variable, 0-based element index or None for a whole variable)."""
        if name in self.var:
            return self.var[name], None
        m = re.fullmatch(r"(.+)\[([0-9, ]+)\]", name)
        v = self.var[m.group(1)]
        idx = [int(i) - 1 for i in m.group(2).split(",")]
        dims = [int(d.start) for d in v.dimensions]
        flat = idx[0] if len(idx) == 1 else idx[0] * dims[1] + idx[1]
        return v, flat

    def _size(self, v):
        n = 1
        for d in v.dimensions:
            n *= int(d.start)
        return n

    def start(self, params=None, start_time=0.0, stop_time=None):
        self.fmu.enterInitializationMode(startTime=start_time, stopTime=stop_time)
        self.set(params or {})
        self.fmu.exitInitializationMode()
        return self

    def _accessors(self, v):
        return {"Float64": (self.fmu.getFloat64, self.fmu.setFloat64, float),
                "Int32": (self.fmu.getInt32, self.fmu.setInt32, int),
                "Boolean": (self.fmu.getBoolean, self.fmu.setBoolean, bool)}[v.type]

    def set(self, values):
        for name, value in values.items():
            v, i = self._element(name)
            get, put, conv = self._accessors(v)
            if i is None:
                # A scalar, or a whole array given as a list.
                given = list(value) if v.dimensions else [value]
                put([v.valueReference], [conv(x) for x in given])
            else:
                # An element of an array: FMI 3.0 sets whole arrays.
                current = get([v.valueReference], self._size(v))
                current[i] = conv(value)
                put([v.valueReference], current)

    def vrs(self, names):
        out, k = [], 0
        while k < len(names):
            v, i = self._element(names[k])
            whole = [names[k]] if i is None else [_element_name(v, j) for j in range(self._size(v))]
            if names[k:k + len(whole)] != whole:
                raise ValueError(f"{names[k:k + len(whole)]}: FMI 3.0 reads whole arrays, in order")
            out.append(v.valueReference)
            k += len(whole)
        return out, k

    def get(self, names):
        return self.get_real(self.vrs(names))

    def get_real(self, sel):
        vrs, n = sel
        return self.fmu.getFloat64(vrs, n)

    def set_real(self, sel, values):
        self.fmu.setFloat64(sel[0], list(values))



def _element_name(v, j):
    """The FMI 2.0 scalar name of element j (0-based, row-major) of FMI 3.0 array v."""
    dims = [int(d.start) for d in v.dimensions]
    if len(dims) == 1:
        return f"{v.name}[{j + 1}]"
    return f"{v.name}[{j // dims[1] + 1},{j % dims[1] + 1}]"
