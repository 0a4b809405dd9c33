import os
import pathlib
import sys

import pytest

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "scripts"))
FMU_DIR = HERE.parent / "target" / "fmu"
SCRIPTS = HERE.parent / "scripts"
# The subprocesses (`python -m smcstudy`, Dask's workers) find the package too, installed or not:
# a plain `pytest fmu-tests` works as docs/tests.md says.
os.environ["PYTHONPATH"] = os.pathsep.join([str(SCRIPTS)] + [p for p in [os.environ.get("PYTHONPATH")] if p])


def cli(*args):
    """The study side's command line, `python -m smcstudy ARGS`, as a subprocess argv."""
    return [sys.executable, "-m", "smcstudy", *args]


def cli_env(env=None):
    """`env` (default: this process's) with the smcstudy package on PYTHONPATH."""
    env = dict(os.environ if env is None else env)
    env["PYTHONPATH"] = str(SCRIPTS) + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def fmu_path(name: str) -> pathlib.Path:
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release --bin package` first")
    return path


@pytest.fixture(scope="session")
def plant_fmu():
    return fmu_path("SphericalMotor")
