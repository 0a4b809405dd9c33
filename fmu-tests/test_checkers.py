"""Every packaged FMU through two independent checkers: fmpy's validation and the FMU
Manipulation Toolbox checker (XSD schema of the FMI 2.0 standard plus semantic rules).
A deliberately broken copy shows that both can fail."""

import pathlib
import shutil
import subprocess
import sys
import zipfile

import pytest
from fmpy.validation import validate_fmu

from conftest import fmu_path
from smcstudy.core import models

FMUS = models.ALL
FMUTOOL = pathlib.Path(sys.executable).with_name("fmutool")


def fmutool_check(path):
    r = subprocess.run([str(FMUTOOL), "-input", str(path), "-check"], capture_output=True, text=True, timeout=120)
    return r.stdout + r.stderr


@pytest.mark.parametrize("name", FMUS)
def test_fmu_manipulation_toolbox_finds_the_fmu_compliant(name):
    out = fmutool_check(fmu_path(name))
    assert "This FMU seems to be compliant with FMI-2.0." in out, out
    assert "No semantic error against the FMI-2 standard." in out, out
    assert "ERROR" not in out, out


def test_both_checkers_catch_a_broken_model_description(tmp_path):
    src = fmu_path("SphericalMotor")
    broken = tmp_path / "SphericalMotor.fmu"
    with zipfile.ZipFile(src) as zin, zipfile.ZipFile(broken, "w") as zout:
        for item in zin.infolist():
            data = zin.read(item.filename)
            if item.filename == "modelDescription.xml":
                # An output dropped from ModelStructure/Outputs: an error in the standard.
                text = data.decode()
                assert '<Unknown index="16" dependencies="16"/>' in text
                text = text.replace('<Unknown index="16" dependencies="16"/>', "", 1)
                data = text.encode()
            zout.writestr(item, data)
    assert validate_fmu(str(broken)) != []
    out = fmutool_check(broken)
    assert "ERROR" in out and "No semantic error" not in out, out
