"""The same closed loop in two published orchestrations besides the study's own master:
an SSP file per controller (simulated by fmpy.ssp) and a container FMU per controller
(built with fmpy's container FMU tooling, simulated by fmpy.simulate_fmu).

Both wire the FMUs by their interface names: plant q[i], dq[i] -> controller q[i], dq[i];
controller tau[i] -> plant tau[i]."""

import copy
import json
import os
import pathlib
import shutil
import tempfile
import uuid
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Configuration, Connection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssv

from smcstudy.core import drive as drive_variant
from smcstudy.core.cosim import FMU_DIR, PARASITIC_PORTS, SCENARIOS, STEP, STOP, fmu, scenario_parameters
from smcstudy.core.slave import vec

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
OSP_ANNOTATIONS = "http://opensimulationplatform.com/SSP/OSPAnnotations"
ET.register_namespace("ssd", SSD)
ET.register_namespace("osp", OSP_ANNOTATIONS)
ET.register_namespace("ssc", SSC)
ET.register_namespace("ssv", SSV)

# (start element, connector) -> (end element, connector)
WIRES = [("plant", n, "controller", n) for n in vec("q") + vec("dq")] + \
        [("controller", n, "plant", n) for n in vec("tau")]
PLANT_PORTS = {"input": vec("tau"), "output": vec("q") + vec("dq") + vec("tau_dist")}
CONTROLLER_PORTS = {"input": vec("q") + vec("dq"), "output": vec("tau") + vec("S") + vec("q_ref")}
# With the drive: the Actuator and the Sensor at their defaults between controller and plant
# (docs/spec.md section 6), wired as the study's master wires them.
DRIVE_PORTS = {model.lower(): {"input": ins, "output": outs} for model, (ins, outs) in PARASITIC_PORTS.items()}
DRIVE_WIRES = [("plant", n, "sensor", n) for n in vec("q") + vec("dq")] + \
    [("sensor", m, "controller", n) for m, n in zip(vec("q_meas") + vec("dq_meas"), vec("q") + vec("dq"))] + \
    [("controller", n, "actuator", m) for n, m in zip(vec("tau"), vec("tau_cmd"))] + \
    [("actuator", n, "plant", n) for n in vec("tau")]


def _component(parent, name, source, ports, parameter_sets=()):
    c = ET.SubElement(parent, f"{{{SSD}}}Component", name=name, source=source,
                      type="application/x-fmu-sharedlibrary")
    connectors = ET.SubElement(c, f"{{{SSD}}}Connectors")
    for kind, names in ports.items():
        for n in names:
            conn = ET.SubElement(connectors, f"{{{SSD}}}Connector", name=n, kind=kind)
            ET.SubElement(conn, f"{{{SSC}}}Real")
    if parameter_sets:
        bindings = ET.SubElement(c, f"{{{SSD}}}ParameterBindings")
        for resource in parameter_sets:
            ET.SubElement(bindings, f"{{{SSD}}}ParameterBinding", source=resource)


def _parameter_set(name, values):
    root = ET.Element(f"{{{SSV}}}ParameterSet", version="1.0", name=name)
    params = ET.SubElement(root, f"{{{SSV}}}Parameters")
    for n, v in values.items():
        p = ET.SubElement(params, f"{{{SSV}}}Parameter", name=n)
        # The parameter's own type: an SSV Real for an Integer (disturbance_kind) is refused.
        ET.SubElement(p, f"{{{SSV}}}{'Integer' if isinstance(v, int) else 'Real'}", value=repr(v))
    return root


def ssp_path(controller, drive=False):
    return FMU_DIR / f"{controller}_{'drive_' if drive else ''}loop.ssp"


def ssv_resource(scenario):
    return f"resources/{scenario}.ssv"


def write_ssp(controller, drive=False):
    """target/fmu/<controller>_loop.ssp: SystemStructure.ssd, both FMUs in resources/, and
    one parameter set per scenario (resources/<scenario>.ssv, named after the scenario, the
    plant's parameters by their names in the plant), bound to the plant component, the
    nominal one first. Engines that choose a named set (Ecos) take it by name; libcosim
    applies the first; fmpy.ssp applies none of its own accord (run_ssp passes one).
    `drive`: <controller>_drive_loop.ssp, with the Sensor and the Actuator at their defaults
    in the loop (DRIVE_WIRES)."""
    name = f"{controller}_{'drive_' if drive else ''}loop"
    root = ET.Element(f"{{{SSD}}}SystemStructureDescription", version="1.0", name=name)
    system = ET.SubElement(root, f"{{{SSD}}}System", name=name)
    elements = ET.SubElement(system, f"{{{SSD}}}Elements")
    # Component order is the order fmpy.ssp steps them in.
    _component(elements, "plant", "resources/SphericalMotor.fmu", PLANT_PORTS,
               [ssv_resource(s) for s in SCENARIOS])
    _component(elements, "controller", f"resources/{controller}.fmu", CONTROLLER_PORTS)
    if drive:
        for role, model in (("sensor", "Sensor"), ("actuator", "Actuator")):
            _component(elements, role, f"resources/{model}.fmu", DRIVE_PORTS[role])
    connections = ET.SubElement(system, f"{{{SSD}}}Connections")
    for a, ca, b, cb in DRIVE_WIRES if drive else WIRES:
        ET.SubElement(connections, f"{{{SSD}}}Connection", startElement=a, startConnector=ca,
                      endElement=b, endConnector=cb)
    experiment = ET.SubElement(root, f"{{{SSD}}}DefaultExperiment", startTime="0", stopTime=repr(STOP))
    # SSP 1.0 has no step size; libcosim reads it from its annotation, the others are told.
    note = ET.SubElement(ET.SubElement(experiment, f"{{{SSD}}}Annotations"), f"{{{SSC}}}Annotation",
                         type="com.opensimulationplatform")
    ET.SubElement(ET.SubElement(note, f"{{{OSP_ANNOTATIONS}}}Algorithm"), f"{{{OSP_ANNOTATIONS}}}FixedStepAlgorithm",
                  baseStepSize=repr(STEP))
    path = ssp_path(controller, drive)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("SystemStructure.ssd", ET.tostring(root, xml_declaration=True, encoding="UTF-8"))
        for model in ["SphericalMotor", controller] + (["Sensor", "Actuator"] if drive else []):
            z.write(fmu(model), f"resources/{model}.fmu")
        for scenario in SCENARIOS:
            ps = _parameter_set(scenario, scenario_parameters(scenario))
            z.writestr(ssv_resource(scenario), ET.tostring(ps, xml_declaration=True, encoding="UTF-8"))
    return path


def ssp_step(controller, drive=False):
    """The base step size the SSP file's OSP annotation gives."""
    with zipfile.ZipFile(ssp_path(controller, drive)) as z:
        root = ET.fromstring(z.read("SystemStructure.ssd"))
    return float(root.find(f".//{{{OSP_ANNOTATIONS}}}FixedStepAlgorithm").get("baseStepSize"))


def ssp_parameters(controller, scenario, drive=False):
    """The scenario's parameter set as stored in the SSP: {parameter name in the plant: value}."""
    ps = read_ssv(str(ssp_path(controller, drive)), resource=ssv_resource(scenario))
    return {p.name: int(p.value) if p.type == "Integer" else float(p.value) for p in ps.parameters}


def run_ssp(controller, scenario="nominal", stop=STOP, step=STEP):
    """fmpy.ssp on the SSP file. fmpy.ssp steps every component on the connector values of
    the previous round (they start at 0), i.e. a Jacobi schedule; its row k holds the
    values after step k. Returns q and tau after each step."""
    path = ssp_path(controller)
    # fmpy.ssp takes a system-level set: the bound set's names under the component's.
    params = read_ssv(str(path), resource=ssv_resource(scenario))
    for p in params.parameters:
        p.name = f"plant.{p.name}"
    r = simulate_ssp(str(path), stop_time=stop, step_size=step, parameter_set=params)
    q = np.column_stack([r[f"plant.q[{i}]"] for i in (1, 2, 3)])
    tau = np.column_stack([r[f"controller.tau[{i}]"] for i in (1, 2, 3)])
    return r["time"], q, tau


def container_path(controller, drive=False, step=STEP, actuator=None):
    """target/fmu/ at the study's step and the Actuator's defaults; the sweep's own
    otherwise (target/sweep/containers/)."""
    stem = f"{controller}_{'drive_' if drive else ''}loop"
    if step == STEP and not actuator:
        return FMU_DIR / f"{stem}_container.fmu"
    tag = (f"_h{step * 1e3:g}ms" if step != STEP else "") + drive_variant.tag(actuator or {})
    return FMU_DIR.parent / "sweep" / "containers" / f"{stem}{tag}_container.fmu"


def _as_float64(v):
    # fmpy's container configuration writes the connector's own type; its runtime wants
    # the FMI 3 name for FMI 2 Reals.
    c = copy.copy(v)
    c.type = "Float64"
    return c


def build_container(controller, drive=False, step=STEP, actuator=None):
    """target/fmu/<controller>_loop_container.fmu: plant and controller inside one FMI 2.0
    Co-Simulation FMU, stepped at 1 ms (at `step` if given; with the drive and `actuator`,
    {name: value} of drive_variant.SETTABLE, each exposed as actuator.<name> with that start
    value: both then in container_path's folder). It exposes the plant's parameters Ia, Ic,
    disturbance_std, disturbance_seed, disturbance_kind, disturbance_bandwidth and the initial
    angles q0 (plant.*: the sweep's conditioning probe moves q0), every Real parameter of the controller
    (controller.*: its gains), the loop's signals, and the controller's outputs. `drive`:
    <controller>_drive_loop_container.fmu, with the Sensor and the Actuator at their defaults
    in the loop, which also exposes the applied torque actuator.tau."""
    names = ["SphericalMotor", controller] + (["Sensor", "Actuator"] if drive else [])
    roles = ["plant", "controller"] + (["sensor", "actuator"] if drive else [])
    mds = {r: read_model_description(str(fmu(n))) for r, n in zip(roles, names)}
    comps = {r: (Component(name=r, filename=fmu(n), modelDescription=mds[r]),
                 {v.name: v for v in mds[r].modelVariables}) for r, n in zip(roles, names)}
    actuator = drive_variant.checked(actuator or {})
    if actuator and not drive:
        raise ValueError(f"{', '.join(actuator)}: the Actuator's, only with the drive")
    stem = container_path(controller, drive, step, actuator).stem.removesuffix("_container")
    token = "{" + str(uuid.uuid5(uuid.NAMESPACE_URL, f"smc-fmu/{stem}_container")) + "}"
    md = ModelDescription(fmiVersion="2.0", modelName=stem, instantiationToken=token,
                          description=f"SphericalMotor closed loop with {controller}"
                          + (", the Actuator and the Sensor" if drive else "") + " (container FMU)",
                          variableNamingConvention="structured")
    md.guid = token
    # Each component steps once per communication step: the controller samples at `step`.
    md.coSimulation = CoSimulation(modelIdentifier="container_fmu", fixedInternalStepSize=step)
    md.defaultExperiment = DefaultExperiment(startTime="0", stopTime=repr(STOP), stepSize=repr(step))
    units = {}
    for m in mds.values():
        for u in m.unitDefinitions:
            units.setdefault(u.name, u)
    md.unitDefinitions = list(units.values())
    # The container runtime reserves value reference 0 for time: declare it, unmapped.
    md.modelVariables.append(ModelVariable(type="Real", variability="continuous", causality="independent",
                                           name="time", description="Simulation time"))
    mappings = {}

    def expose(role, name, start=None):
        component, src = comps[role][0], comps[role][1][name]
        v = ModelVariable(type=src.type, variability=src.variability, causality=src.causality,
                          name=f"{role}.{src.name}", initial=src.initial,
                          start=src.start if start is None else start, description=src.description)
        v.unit = src.unit
        md.modelVariables.append(v)
        mappings[v] = [(component, src)]
        if v.causality == "output":
            md.outputs.append(Unknown(variable=v))
            md.initialUnknowns.append(Unknown(variable=v))

    for n in ["Ia", "Ic", "disturbance_std", "disturbance_seed", "disturbance_kind", "disturbance_bandwidth"] \
            + vec("q0"):
        expose("plant", n)
    for v in mds["controller"].modelVariables:
        if v.causality == "parameter" and v.type == "Real":
            expose("controller", v.name)
    for n in PLANT_PORTS["output"]:
        expose("plant", n)
    for n in CONTROLLER_PORTS["output"]:
        expose("controller", n)
    if drive:
        for n in vec("tau"):
            expose("actuator", n)
    for name, value in actuator.items():
        expose("actuator", name, repr(value))  # the runtime sets it at instantiation
    # Plant -> controller first: the runtime applies connections in order after each step,
    # so the controller's torque is read after its inputs are fresh (Gauss-Seidel).
    connections = [Connection(startElement=comps[a][0], startConnectors=[_as_float64(comps[a][1][ca])],
                              endElement=comps[b][0], endConnectors=[_as_float64(comps[b][1][cb])])
                   for a, ca, b, cb in (DRIVE_WIRES if drive else WIRES)]
    config = Configuration(parallelDoStep=False, modelDescription=md, components=[c for c, _ in comps.values()],
                           connections=connections, variableMappings=mappings)
    path = container_path(controller, drive, step, actuator)
    path.parent.mkdir(parents=True, exist_ok=True)
    unzip = pathlib.Path(tempfile.mkdtemp())
    # Written beside and moved into place: another process reading the container meanwhile
    # (a sweep's client, a parallel test) sees the old file or the new one, never half of one.
    tmp = path.with_name(f"{path.stem}.tmp{os.getpid()}.fmu")
    try:
        create_container_fmu(config, unzip, tmp)
        compact_configuration(tmp)
        os.replace(tmp, path)
    finally:
        shutil.rmtree(unzip, ignore_errors=True)
        tmp.unlink(missing_ok=True)
    return path


CONFIGURATION = "resources/container.json"


def compact_configuration(path):
    """Rewrites the container's configuration without indentation (the same JSON value).
    fmpy's runtime reads it a byte per read() call at every fmi2Instantiate: indented, that
    took 20 ms per instance, a third of a sweep run that fails and needs a new one."""
    with zipfile.ZipFile(path) as z:
        entries = [(info, z.read(info)) for info in z.infolist()]
    with zipfile.ZipFile(path, "w") as z:
        for info, data in entries:
            if info.filename == CONFIGURATION:
                data = json.dumps(json.loads(data), separators=(",", ":")).encode()
            z.writestr(info, data)


def run_container(controller, scenario="nominal", stop=STOP, step=STEP, drive=False):
    """q and the controller's tau (with the drive also the applied torque) at every step."""
    start = {f"plant.{k}": v for k, v in SCENARIOS[scenario].items()}
    names = vec("plant.q") + vec("controller.tau") + (vec("actuator.tau") if drive else [])
    r = simulate_fmu(str(container_path(controller, drive)), stop_time=stop, step_size=step, output_interval=step,
                     start_values=start, output=names)
    out = [np.column_stack([r[n] for n in names[k:k + 3]]) for k in range(0, len(names), 3)]
    return (r["time"], *out)
