"""The closed loop in the co-simulation engines libcosim (from the OSP and the SSP files)
and Ecos (from the SSP file), against the study's own master on the engine's schedule,
and the engine behaviours docs/engines.md names."""

import os
import re
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from smcstudy.core import cosim
from smcstudy.engines import engines
from smcstudy.engines import orchestrations
from smcstudy.engines import osp

RUNS = [(c, s) for c in cosim.CONTROLLERS for s in cosim.SCENARIOS]
N = round(cosim.STOP / cosim.STEP)
from conftest import SCRIPTS, cli, cli_env


@pytest.fixture(scope="module")
def loop_files():
    for c in cosim.CONTROLLERS:
        orchestrations.write_ssp(c)
        osp.write_osp(c)


@pytest.fixture(scope="module")
def masters():
    """The master's jacobi-exchanged loops, per (controller, scenario, clock), made once."""
    cache = {}

    def get(controller, scenario, clock):
        key = controller, scenario, clock
        if key not in cache:
            cache[key] = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], scheme="jacobi-exchanged",
                                           clock=clock)
        return cache[key]
    return get


@pytest.mark.parametrize("engine", list(engines.SOURCES))
@pytest.mark.parametrize("controller,scenario", RUNS)
def test_engine_loop_equals_the_master_on_its_schedule(loop_files, masters, engine, controller, scenario):
    r = engines.run(engine, controller, scenario)
    assert r["q"].shape == (N + 1, 3) and r["tau_used"].shape == (N, 3)
    # Same FMUs, same schedule, same time arithmetic: the same numbers, bit for bit.
    ref = masters(controller, scenario, engines.CLOCK[engine])
    assert np.array_equal(r["q"], ref["q"])
    assert np.array_equal(r["tau_used"], ref["tau_in"][:-1])
    # The engine's time arithmetic alone (t and h in double) moves q by rounding only.
    uniform = masters(controller, scenario, "uniform")
    assert np.max(np.abs(r["q"] - uniform["q"])) < 1e-9


DRIVE = {"Actuator": {}, "Sensor": {}}


def osp_wires(root):
    ns = {"o": osp.OSP}
    return {tuple(x for v in c.findall("o:Variable", ns) for x in (v.get("simulator"), v.get("name")))
            for c in root.iter(f"{{{osp.OSP}}}VariableConnection")}


@pytest.mark.parametrize("engine", list(engines.SOURCES))
@pytest.mark.parametrize("controller", cosim.CONTROLLERS)
def test_the_drive_loop_in_an_engine_equals_the_masters_on_its_schedule(engine, controller):
    """<controller>_drive_loop.ssp and <controller>_drive_loop_osp/: the four FMUs wired as
    the master wires them; the engine's loop equals the master's four-FMU Jacobi loop bit for
    bit, and differs from the Gauss-Seidel one (the schedule is not a no-op)."""
    orchestrations.write_ssp(controller, drive=True)
    osp.write_osp(controller, drive=True)
    models = ("SphericalMotor", controller, "Sensor", "Actuator")
    with zipfile.ZipFile(orchestrations.ssp_path(controller, drive=True)) as z:
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
        for model in models:
            assert z.read(f"resources/{model}.fmu") == cosim.fmu(model).read_bytes()
    for model in models:
        assert (osp.folder(controller, True) / f"{model}.fmu").read_bytes() == cosim.fmu(model).read_bytes()
    wires = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
             for c in ssd.iter(f"{{{orchestrations.SSD}}}Connection")}
    assert wires == set(orchestrations.DRIVE_WIRES)
    for scenario in cosim.SCENARIOS:
        assert osp_wires(ET.parse(osp.config_path(controller, scenario, True)).getroot()) == wires
    for scenario in ("nominal", "uncertain"):
        r = engines.run(engine, controller, scenario, drive=True)
        ref = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], scheme="jacobi-exchanged",
                                clock=engines.CLOCK[engine], parasitics=DRIVE)
        assert np.array_equal(r["q"], ref["q"]) and np.array_equal(r["tau_used"], ref["tau_in"][:-1])
        gs = cosim.closed_loop(controller, cosim.SCENARIOS[scenario], parasitics=DRIVE)
        assert np.abs(ref["q"] - gs["q"]).max() > 0


def test_a_jacobi_loop_needs_both_drive_fmus():
    with pytest.raises(ValueError, match="both with a Jacobi scheme"):
        cosim.closed_loop("SMC", scheme="jacobi", parasitics={"Actuator": {}}, stop=0.01)


@pytest.mark.parametrize("controller", cosim.CONTROLLERS)
def test_osp_and_ssp_describe_the_same_loop(loop_files, controller):
    with zipfile.ZipFile(orchestrations.ssp_path(controller)) as z:
        ssd = ET.fromstring(z.read("SystemStructure.ssd"))
        ssv = {s: ET.fromstring(z.read(orchestrations.ssv_resource(s))) for s in cosim.SCENARIOS}
    ssp_wires = {(c.get("startElement"), c.get("startConnector"), c.get("endElement"), c.get("endConnector"))
                 for c in ssd.iter(f"{{{orchestrations.SSD}}}Connection")}
    assert ssp_wires == set(orchestrations.WIRES)
    assert orchestrations.ssp_step(controller) == cosim.STEP
    ns = {"o": osp.OSP}
    for s in cosim.SCENARIOS:
        root = ET.parse(osp.config_path(controller, s)).getroot()
        assert osp_wires(root) == ssp_wires
        assert float(root.find("o:BaseStepSize", ns).text) == cosim.STEP
        # Each value in its variable's own type: Real, or Integer (disturbance_kind).
        typed = {"Real": float, "Integer": int}
        initial = {v.get("variable"): typed[v[0].tag.split("}")[1]](v[0].get("value"))
                   for v in root.iter(f"{{{osp.OSP}}}InitialValue")}
        params = {p.get("name"): typed[p[0].tag.split("}")[1]](p[0].get("value"))
                  for p in ssv[s].iter(f"{{{orchestrations.SSV}}}Parameter")}
        want = cosim.scenario_parameters(s)
        assert initial == params == want
        assert {n: type(v) for n, v in initial.items()} == {n: type(v) for n, v in want.items()}
        assert type(want["disturbance_kind"]) is int
        assert ssv[s].get("name") == s
    # libcosim applies the first bound set: the nominal one.
    first = next(ssd.iter(f"{{{orchestrations.SSD}}}ParameterBinding")).get("source")
    assert first == orchestrations.ssv_resource("nominal")


def engine_process(*args):
    return subprocess.run(cli("engines", *args), capture_output=True, text=True, timeout=120, env=cli_env())


@pytest.mark.parametrize("engine", list(engines.SOURCES))
def test_engines_log_no_warning_at_their_most_verbose_level(loop_files, engine):
    for c in cosim.CONTROLLERS:
        p = engine_process(engine, c, "uncertain", "--stop", "0.01", "--log-level", "trace")
        out = p.stdout + p.stderr
        assert p.returncode == 0, out
        assert re.search(r"\[(trace|debug)\]", out), "the log level did not take"
        assert not re.search(r"\[(warn|warning|error|critical|fatal)\]", out, re.I), out
        # libcosim instantiates with loggingOn and shows the FMUs' events at trace level.
        if engine.startswith("libcosim"):
            for model in ("SphericalMotor", c):
                assert f"category=logEvents] fmi2Instantiate: {model} instantiated" in out, out


def test_ecos_steps_on_after_an_fmu_error_and_the_runner_raises(loop_files, monkeypatch):
    ecospy = engines._ecos()
    seen = {}
    init = ecospy.EcosSimulation.init

    def bad_init(self, *a, **k):
        self.set_real("plant::disturbance_hold", -1.0)  # below its minimum: fmi2Error
        seen["init"] = init(self, *a, **k)
        return seen["init"]

    monkeypatch.setattr(ecospy.EcosSimulation, "init", bad_init)
    with pytest.raises(RuntimeError, match="disturbance_hold"):
        engines.run("ecos-ssp", "SMC", "nominal", stop=0.01)
    assert seen["init"] is True  # Ecos itself reported success
    # and stepped on: the failed plant's outputs stay at their initial values.
    sim = ecospy.EcosSimulation(ssp_path=str(orchestrations.ssp_path("SMC")), step_size=cosim.STEP)
    try:
        sim.set_real("plant::disturbance_hold", -1.0)
        assert sim.init() is True
        q0 = sim.get_real("plant::q[2]")
        sim.step(10)
        assert sim.get_time() > 0 and sim.get_real("plant::q[2]") == q0
    finally:
        sim.free()


def test_libcosim_reports_a_failed_step(loop_files):
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimManipulator import CosimManipulator
    ex = CosimExecution.from_osp_config_file(str(osp.config_path("SMC", "nominal")))
    plant = ex.slave_index_from_instance_name("plant")
    m = CosimManipulator.create_override()
    ex.add_manipulator(m)
    assert ex.step(10)
    # Ic is a fixed parameter: setting it after initialization is fmi2Error.
    m.slave_real_values(plant, [engines._references(ex, plant)["Ic"]], [0.02])
    assert not ex.step(1)


def test_libcosim_ends_the_process_on_an_error_in_initialization(loop_files):
    code = ("import sys; sys.path.insert(0, %r); from smcstudy.engines import engines, osp\n"
            "from libcosimpy.CosimExecution import CosimExecution\n"
            "ex = CosimExecution.from_osp_config_file(str(osp.config_path('SMC', 'nominal')))\n"
            "p = ex.slave_index_from_instance_name('plant')\n"
            "ex.real_initial_value(p, engines._references(ex, p)['disturbance_hold'], -1.0)\n"
            "ex.step(1)\nprint('survived')\n") % str(SCRIPTS)
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert p.returncode != 0 and "survived" not in p.stdout
    assert "disturbance_hold" in p.stderr
