"""The closed loop as an OSP system structure (OspSystemStructure.xml, the configuration
format of libcosim, the Open Simulation Platform's engine), per controller and scenario.

target/fmu/<controller>_loop_osp/ holds copies of both FMUs and one folder per scenario,
<scenario>/OspSystemStructure.xml, which names the FMUs by relative path (../*.fmu): the
folder can be moved as a whole, and a scenario is chosen by the folder (or file) given to
libcosim. Wiring and step size are those of the SSP files (orchestrations.WIRES, STEP)."""

import shutil
import xml.etree.ElementTree as ET

from smcstudy.core.cosim import FMU_DIR, SCENARIOS, STEP, fmu, scenario_parameters
from smcstudy.engines.orchestrations import WIRES

OSP = "http://opensimulationplatform.com/MSMI/OSPSystemStructure"
ET.register_namespace("", OSP)


def folder(controller):
    return FMU_DIR / f"{controller}_loop_osp"


def config_path(controller, scenario):
    return folder(controller) / scenario / "OspSystemStructure.xml"


def _el(parent, tag, text=None, **attrs):
    e = ET.SubElement(parent, f"{{{OSP}}}{tag}", **attrs)
    if text is not None:
        e.text = text
    return e


def _structure(controller, scenario):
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
    _el(sims, "Simulator", name="controller", source=f"../{controller}.fmu", stepSize=repr(STEP))
    conns = _el(root, "Connections")
    for a, ca, b, cb in WIRES:
        c = _el(conns, "VariableConnection")
        _el(c, "Variable", simulator=a, name=ca)
        _el(c, "Variable", simulator=b, name=cb)
    ET.indent(root)
    return ET.tostring(root, xml_declaration=True, encoding="UTF-8")


def write_osp(controller):
    """Writes the controller's OSP folder; returns {scenario: path of its config file}."""
    d = folder(controller)
    shutil.rmtree(d, ignore_errors=True)
    d.mkdir(parents=True)
    for name in ("SphericalMotor", controller):
        shutil.copyfile(fmu(name), d / f"{name}.fmu")
    out = {}
    for scenario in SCENARIOS:
        path = config_path(controller, scenario)
        path.parent.mkdir()
        path.write_bytes(_structure(controller, scenario) + b"\n")
        out[scenario] = path
    return out
