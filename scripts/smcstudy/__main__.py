"""The study side's one command line: `smcstudy <command> [options]`, or
`python -m smcstudy <command> [options]` (installed by `pip install -e ./scripts`, as
scripts/venv.sh does; or with `scripts/` on PYTHONPATH).

    study          the comparison study and the gain sweep into results/ (the main job's)
    sweep          the gain sweep alone, here or on a Dask cluster (--scheduler ADDRESS)
    engines        one loop in libcosim or Ecos
    capabilities   the capability table of docs/platforms.md from the packaged FMUs
    block          rewrite a generated block of README.md or docs/ from a file
    bench-sweep    the sweep benchmark (docs/sweep.md)
    bench-platforms  the closed loop in the C importer, linux64 and win64 under Wine
    prediction     the describing-function prediction of chattering against the loop
    parasitic      every law with the Actuator and Sensor FMUs in the loop, against the ideal loop
    cross-check    the FMI Cross-Check submission of the FMUs (target/cross-check, docs/conformance.md)
    checkers       fmuCheck and fmusim on every FMU (--tools DIR), the table of docs/conformance.md
    firmware       the laws as firmware: replayed on the host and an emulated Cortex-M4F, in the loop, and their cost (docs/firmware.md)
    dist           the downloadable FMU set with SHA256SUMS, the docs as HTML and the CHANGELOG (target/dist)

Each command has its own --help."""

import sys

COMMANDS = {
    "study": ("smcstudy.study.study", "main"),
    "sweep": ("smcstudy.sweep.runner", "main"),
    "engines": ("smcstudy.engines.engines", "main"),
    "capabilities": ("smcstudy.reports.capabilities", "main"),
    "block": ("smcstudy.reports.readme", "main"),
    "bench-sweep": ("smcstudy.bench.sweep_bench", "main"),
    "bench-platforms": ("smcstudy.bench.platform_bench", "main"),
    "prediction": ("smcstudy.chatter.prediction", "main"),
    "parasitic": ("smcstudy.chatter.parasitic", "main"),
    "cross-check": ("smcstudy.crosscheck.command", "main"),
    "dist": ("smcstudy.reports.dist", "main"),
    "checkers": ("smcstudy.crosscheck.external", "main"),
    "firmware": ("smcstudy.firmware.command", "main"),
}


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0 if argv else 2
    name, rest = argv[0], argv[1:]
    if name not in COMMANDS:
        sys.stderr.write(f"smcstudy: error: unknown command '{name}' (one of {', '.join(COMMANDS)})\n")
        return 2
    import importlib
    module, function = COMMANDS[name]
    return getattr(importlib.import_module(module), function)(rest) or 0


def console():
    """The console script `smcstudy` (scripts/pyproject.toml)."""
    sys.exit(main(sys.argv[1:]))


if __name__ == "__main__":
    console()
