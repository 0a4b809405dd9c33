"""The study side of smc-fmu: the FMUs driven from outside, by job.

- `core`: the co-simulation master (`cosim`), the metrics, the controllers' gains and a thin
  FMI 2.0 / 3.0 slave over fmpy.
- `study`: the comparison study, its yardstick and the summary.
- `sweep`: the gain sweep on Dask: grid, fronts, worker, report.
- `engines`: the SSP / OSP files and container FMUs, libcosim and Ecos.
- `reports`: README's and docs/'s generated blocks, the capability table.
- `bench`: the sweep and platform benchmarks.

One command line: `python -m smcstudy --help`."""

import os
import pathlib

# The crate's version (Cargo.toml; fmu-tests/test_cli.py holds them equal).
__version__ = "0.2.1"


def _root():
    """The smc-fmu checkout the package works in (its FMUs in target/, results/ beside):
    $SMCSTUDY_ROOT if set; else the checkout this package lies in (an editable install, or
    PYTHONPATH=scripts); else the current directory (a plain `pip install ./scripts`, run
    from the checkout)."""
    if os.environ.get("SMCSTUDY_ROOT"):
        return pathlib.Path(os.environ["SMCSTUDY_ROOT"]).resolve()
    here = pathlib.Path(__file__).resolve().parents[2]
    if (here / "modelDescription").is_dir():
        return here
    return pathlib.Path.cwd().resolve()


ROOT = _root()


def crate_version():
    """The crate's version, from Cargo.toml: every FMU, the cross-check tree and the FMU set carry it."""
    import re
    return re.search(r'^version = "([^"]+)"', (ROOT / "Cargo.toml").read_text(), re.M).group(1)
