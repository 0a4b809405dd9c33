"""A thin convenience wrapper over fmpy's FMU2Slave: variables by name, a recording
logger, and the usual set-up sequence."""

import shutil
import tempfile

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
