"""The closed loop as an OSP system structure (OspSystemStructure.xml, the configuration
format of libcosim, the Open Simulation Platform's engine), per controller and scenario.

target/fmu/<controller>_loop_osp/ holds copies of both FMUs and one folder per scenario,
<scenario>/OspSystemStructure.xml, which names the FMUs by relative path (../*.fmu): the
folder can be moved as a whole, and a scenario is chosen by the folder (or file) given to
libcosim. Wiring and step size are those of the SSP files (orchestrations.WIRES, STEP).
With the drive, <controller>_drive_loop_osp/ also holds the Sensor and the Actuator at their
defaults, wired as <controller>_drive_loop.ssp (orchestrations.DRIVE_WIRES)."""

import shutil
import xml.etree.ElementTree as ET

from smcstudy.core.cosim import FMU_DIR, SCENARIOS, STEP, fmu, scenario_parameters
from smcstudy.engines.orchestrations import DRIVE_WIRES, WIRES

OSP = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
ET.register_namespace("", OSP)


def folder(controller, drive=False):
    return FMU_DIR / f"{controller}_{'drive_' if drive else ''}loop_osp"


def config_path(controller, scenario, drive=False):
    return folder(controller, drive) / scenario / "OspSystemStructure.xml"


def members(controller, drive=False):
    """(simulator name, model) of the loop, in the SSP files' component order."""
    return [("plant", "SphericalMotor"), ("controller", controller)] \
        + ([("sensor", "Sensor"), ("actuator", "Actuator")] if drive else [])


def _el(parent, tag, text=None, **attrs):
    e = ET.SubElement(parent, f"{{{OSP}}}{tag}", **attrs)
    if text is not None:
        e.text = text
    return e


def _structure(controller, scenario, drive):
    root = ET.Element(f"{{{OSP}}}OspSystemStructure", version="0.1")
    _el(root, "StartTime", "0.0")
    _el(root, "BaseStepSize", repr(STEP))
    _el(root, "Algorithm", "fixedStep")
    sims = _el(root, "Simulators")
    plant = _el(sims, "Simulator", name="plant", source="../SphericalMotor.fmu", stepSize=repr(STEP))
    values = _el(plant, "InitialValues")
    for name, value in scenario_parameters(scenario).items():
        kind = "Integer" if isinstance(value, int) else "Real"
        _el(_el(values, "InitialValue", variable=name), kind, value=repr(value))
    for name, model in members(controller, drive)[1:]:
        _el(sims, "Simulator", name=name, source=f"../{model}.fmu", stepSize=repr(STEP))
    conns = _el(root, "Connections")
    for a, ca, b, cb in DRIVE_WIRES if drive else WIRES:
        c = _el(conns, "VariableConnection")
        _el(c, "Variable", simulator=a, name=ca)
        _el(c, "Variable", simulator=b, name=cb)
    ET.indent(root)
    return ET.tostring(root, xml_declaration=True, encoding="UTF-8")


def write_osp(controller, drive=False):
    """Writes the controller's OSP folder; returns {scenario: path of its config file}."""
    d = folder(controller, drive)
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    for _, model in members(controller, drive):
        shutil.copyfile(fmu(model), d / f"{model}.fmu")
    out = {}
    for scenario in SCENARIOS:
        path = config_path(controller, scenario, drive)
        path.parent.mkdir()
        path.write_bytes(_structure(controller, scenario, drive) + b"\n")
        out[scenario] = path
    return out
