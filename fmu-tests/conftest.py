import pathlib
import sys

import pytest

HERE = pathlib.Path(__file__).parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent / "scripts"))
FMU_DIR = HERE.parent / "target" / "fmu"


def fmu_path(name: str) -> pathlib.Path:
    path = FMU_DIR / f"{name}.fmu"
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `cargo run --release --bin package` first")
    return path


@pytest.fixture(scope="session")
def plant_fmu():
    return fmu_path("SphericalMotor")
