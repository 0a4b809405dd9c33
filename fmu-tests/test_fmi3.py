"""The FMI 3.0 Co-Simulation FMUs (target/fmu/3.0/): valid for fmpy and the FMU Manipulation
Toolbox, the same interface as the FMI 2.0 FMUs (each FMI 3.0 array is the FMI 2.0
scalars q[1], q[2], ... with their value references), the default experiment runs with
nothing logged, the closed loop through fmpy's FMI 3.0 API equals the FMI 2.0 loop bit for
bit, and what is not provided refuses with a logged reason."""

import ctypes
import re
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from smcstudy.core import cosim, models
from conftest import fmu_path
from smcstudy.core.slave import Slave3
from test_checkers import fmutool_check

FMUS = models.ALL


def fmu3(name):
    path = fmu_path(name).parent / "3.0" / f"{name}.fmu"
    assert path.is_file(), path
    return path


@pytest.mark.parametrize("name", FMUS)
def test_fmpy_and_the_toolbox_find_every_fmi3_fmu_valid(name):
    assert validate_fmu(str(fmu3(name))) == []
    out = fmutool_check(fmu3(name))
    assert "This FMU seems to be compliant with FMI-3.0." in out, out
    assert "No semantic error against the FMI-3 standard." in out and "ERROR" not in out, out


def test_both_checkers_catch_a_broken_fmi3_model_description(tmp_path):
    broken = tmp_path / "SMC.fmu"
    with zipfile.ZipFile(fmu3("SMC")) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                # Two variables with one value reference: an error in the standard.
                text = data.decode()
                assert 'name="dq" valueReference="3"' in text
                data = text.replace('name="dq" valueReference="3"', 'name="dq" valueReference="0"', 1).encode()
            zout.writestr(item, data)
    assert validate_fmu(str(broken)) != []
    assert "ERROR" in fmutool_check(broken)


def flatten(v):
    """The FMI 2.0 scalar names and start values of FMI 3.0 variable v, in row-major order."""
    dims = [int(d.start) for d in v.dimensions]
    starts = v.start.split() if v.start is not None else [None] * max(1, int(np.prod(dims)) if dims else 1)
    if not dims:
        return [(v.name, starts[0] if starts else None)]
    if len(dims) == 1:
        names = [f"{v.name}[{i + 1}]" for i in range(dims[0])]
    else:
        names = [f"{v.name}[{i + 1},{j + 1}]" for i in range(dims[0]) for j in range(dims[1])]
    assert len(starts) == len(names), v.name
    return list(zip(names, starts))


@pytest.mark.parametrize("name", FMUS)
def test_the_fmi3_interface_is_the_fmi2_interface_as_arrays(name):
    md2, md3 = read_model_description(str(fmu_path(name))), read_model_description(str(fmu3(name)))
    assert (md3.fmiVersion, md3.guid, md3.modelName) == ("3.0", md2.guid, md2.modelName)
    assert md3.coSimulation.modelIdentifier == md2.coSimulation.modelIdentifier == name
    by2 = {v.name: v for v in md2.modelVariables}
    seen = []
    types = {"Float64": "Real", "Int32": "Integer", "Boolean": "Boolean"}
    for v in md3.modelVariables:
        if v.causality == "independent":
            assert (v.name, v.type, v.unit) == ("time", "Float64", "s")
            assert v.valueReference == len(md2.modelVariables)
            continue
        for k, (scalar, start) in enumerate(flatten(v)):
            s = by2[scalar]
            seen.append(scalar)
            # The element's FMI 2.0 value reference is the array's plus its index.
            assert s.valueReference == v.valueReference + k, scalar
            assert (types[v.type], v.causality, v.variability, v.initial) == (s.type, s.causality, s.variability,
                                                                              s.initial), scalar
            num = lambda x: None if x is None else float(x)  # noqa: E731 (fmpy keeps the text)
            assert (v.unit, num(v.min), num(v.max)) == (s.unit, num(s.min), num(s.max)), scalar
            if s.start is not None:
                assert float({"true": 1, "false": 0}.get(start, start)) == float(
                    {"true": 1, "false": 0}.get(s.start, s.start)), scalar
    assert seen == [v.name for v in md2.modelVariables]
    # The dependencies are the FMI 2.0 ones as arrays (the union over the elements:
    # providesPerElementDependencies = false): inputs, and for the plant, whose one
    # ModelStructure serves Model Exchange too, the continuous states.
    def as_arrays(unknowns):
        out = {}
        for u in unknowns:
            out.setdefault(u.variable.name.split("[")[0], set()).update(d.name.split("[")[0] for d in u.dependencies)
        return out
    # FMI 3.0 adds time where the FMI 2.0 source's annotation names the unknown as
    # depending on it (FMI 2.0 has no time variable to list).
    text = zipfile.ZipFile(fmu_path(name)).read("modelDescription.xml").decode()
    by_vr = {v.valueReference: v.name.split("[")[0] for v in md2.modelVariables}
    timed = {by_vr[int(vr)] for vr in re.findall(r'<DependsOnTime valueReference="(\d+)"', text)}

    def with_time(deps):
        return {n: d | {"time"} if n in timed else d for n, d in deps.items()}
    out3 = {u.variable.name: {d.name for d in u.dependencies} for u in md3.outputs}
    assert out3 == with_time(as_arrays(md2.outputs))
    der3 = {u.variable.name: {d.name for d in u.dependencies} for u in md3.derivatives}
    assert der3 == with_time(as_arrays(md2.derivatives))
    assert (timed == {"tau_dist", "ddq"}) == (name == "SphericalMotor")
    if md2.modelExchange is not None:
        assert md3.modelExchange.modelIdentifier == name and list(der3) == ["dq", "ddq"]
        assert [u.variable.name for u in md3.eventIndicators] == ["singularity_indicator"]
        assert md3.numberOfEventIndicators == md2.numberOfEventIndicators == 1
    else:
        assert md3.modelExchange is None and der3 == {}


@pytest.mark.parametrize("name", FMUS)
def test_the_default_experiment_runs_with_nothing_logged(name):
    messages = []
    result = simulate_fmu(str(fmu3(name)), logger=lambda *a: messages.append(a), debug_logging=False)
    md = read_model_description(str(fmu3(name)))
    assert result["time"][-1] == pytest.approx(float(md.defaultExperiment.stopTime))
    assert messages == []
    # The same logger does receive what the FMU logs with loggingOn (FMI 3.0 logs nothing
    # without it, 2.3.1): a refused start value.
    first = next(v for v in md.modelVariables
                 if v.causality == "parameter" and v.type == "Float64" and v.min and not v.dimensions)
    for logging in [False, True]:
        messages.clear()
        with pytest.raises(Exception):
            simulate_fmu(str(fmu3(name)), logger=lambda *a: messages.append(a), start_values={first.name: -1e9},
                         debug_logging=logging)
        said = any(b"below its minimum" in m[-1] for m in messages)
        assert said == logging and (logging or messages == []), messages
    outputs = [v.name for v in md.modelVariables if v.causality == "output"]
    assert all(np.isfinite(result[o]).all() for o in outputs)


@pytest.mark.parametrize("controller", cosim.CONTROLLERS)
@pytest.mark.parametrize("scenario", cosim.SCENARIOS)
def test_the_fmi3_closed_loop_equals_the_fmi2_loop_bit_for_bit(controller, scenario):
    params = cosim.SCENARIOS[scenario]
    a = cosim.closed_loop(controller, params, fmi=2)
    b = cosim.closed_loop(controller, params, fmi=3)
    assert a.keys() == b.keys()
    for k in a:
        assert a[k].shape == b[k].shape == (8001,) + a[k].shape[1:], k
        assert a[k].tobytes() == b[k].tobytes(), (k, np.abs(a[k] - b[k]).max())


def c_api(slave):
    """The FMU's library through ctypes, for calls fmpy wraps wrongly or not at all."""
    return slave.fmu.dll, slave.fmu.component


def test_variable_dependencies_are_those_of_the_model_structure():
    s = Slave3(fmu3("SMC")).start()
    try:
        lib, inst = c_api(s)
        md = s.md
        vr = {v.name: v.valueReference for v in md.modelVariables}
        n = ctypes.c_size_t()
        assert lib.fmi3GetNumberOfVariableDependencies(ctypes.c_void_p(inst), vr["tau"], ctypes.byref(n)) == 0
        k = n.value
        arrays = [(ctypes.c_size_t * k)(), (ctypes.c_uint32 * k)(), (ctypes.c_size_t * k)(), (ctypes.c_int * k)()]
        assert lib.fmi3GetVariableDependencies(ctypes.c_void_p(inst), vr["tau"], *arrays, ctypes.c_size_t(k)) == 0
        expected = next(u for u in md.outputs if u.variable.name == "tau").dependencies
        assert sorted(arrays[1]) == sorted(d.valueReference for d in expected)
        assert list(arrays[0]) == list(arrays[2]) == [0] * k and list(arrays[3]) == [5] * k  # fmi3Dependent
        # An input has no dependencies to give: refused with a message.
        assert lib.fmi3GetNumberOfVariableDependencies(ctypes.c_void_p(inst), vr["q"], ctypes.byref(n)) == 3
        assert "is not an output" in s.messages[-1][2]
    finally:
        s.close()


@pytest.mark.parametrize("call", ["fmi3EnterEventMode", "fmi3EnterConfigurationMode", "fmi3EnterContinuousTimeMode",
                                  "fmi3EvaluateDiscreteStates"])
def test_what_is_not_provided_refuses_with_a_logged_reason(call):
    s = Slave3(fmu3("SphericalMotor")).start()
    try:
        lib, inst = c_api(s)
        assert getattr(lib, call)(ctypes.c_void_p(inst)) == 3  # fmi3Error
        said = [m for m in s.messages if m[0] != 0]  # loggingOn: the informational ones too
        assert len(said) == 1 and said[0][0] == 3 and "not supported" in said[0][2], s.messages
    finally:
        s.close()
