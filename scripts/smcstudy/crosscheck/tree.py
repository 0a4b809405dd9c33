"""python -m smcstudy cross-check [--out DIR] [--check]: the FMI Cross-Check submission of every FMI 2.0
FMU and interface the project builds (rules 4.1, section 9.1.4 and 9.1.5), into
DIR/fmus/2.0/{cs,me}/{linux64,win64,darwin64}/smc-fmu/<version>/<Model>/ (default
target/cross-check). The same commit writes the same bytes (docs/conformance.md)."""

import functools
import pathlib
import re
import shutil
import sys

from smcstudy.core import cosim
from smcstudy.core.cli import Parser

OUT = cosim.ROOT / "target" / "cross-check"
TOOL = "smc-fmu"
PLATFORMS = ("darwin64", "linux64", "win64")  # every FMU carries all three binaries


def parse(argv):
    p = Parser(prog="python -m smcstudy cross-check", description=__doc__.split("\n\n")[0])
    p.add_argument("--out", type=pathlib.Path, default=OUT, help="the submission's root (fmus/ goes under it)")
    p.add_argument("--check", action="store_true",
                   help="then run the validator, fmpy's cross-check and the C importer (linux64, win64 under "
                        "Wine) on it and write the table of docs/conformance.md")
    a = p.parse_args(argv)
    if a.out.exists() and not a.out.is_dir():
        p.error(f"--out {a.out} is not a folder")
    if a.check:
        from smcstudy.crosscheck import checks
        if checks.missing_tools():
            p.error(f"--check needs {', '.join(checks.missing_tools())} (scripts/toolchains.sh test installs them)")
    missing = [m for m in MODELS if not (cosim.FMU_DIR / f"{m}.fmu").is_file()]
    if missing:
        p.error(f"{', '.join(missing)} not packaged in {cosim.FMU_DIR}: run `cargo run --release --bin package`")
    return a


MODELS = ["SphericalMotor"] + list(cosim.CONTROLLERS) + ["Actuator", "Sensor"]


@functools.lru_cache(maxsize=None)  # asked once per folder
def version():
    text = (cosim.ROOT / "Cargo.toml").read_text()
    return re.search(r'^version = "([^"]+)"', text, re.M).group(1)


def folder(root, kind, platform, model):
    return root / "fmus" / "2.0" / kind / platform / TOOL / version() / model


def write_case(root, case, say):
    from smcstudy.crosscheck import files
    inputs = files.csv_text(case.times, case.inputs, case.steps)
    ref = files.csv_text(case.times, case.reference)
    opt = files.opt_text(case)
    for kind in case.kinds:
        readme = files.readme_text(case, kind, version())
        for platform in PLATFORMS:
            d = folder(root, kind, platform, case.model)
            d.mkdir(parents=True, exist_ok=True)
            shutil.copyfile(cosim.FMU_DIR / f"{case.model}.fmu", d / f"{case.model}.fmu")
            for suffix, text in (("_in.csv", inputs), ("_ref.csv", ref), ("_ref.opt", opt)):
                (d / f"{case.model}{suffix}").write_text(text, newline="\n")
            (d / "ReadMe.md").write_text(readme, newline="\n")
    say(f"  {case.model}: {', '.join(case.kinds)} x {len(PLATFORMS)} platforms, "
        f"{len(case.times)} communication points, _in.csv {len(inputs) / 1e3:.0f} kB, _ref.csv {len(ref) / 1e3:.0f} kB")


def write(root, say=print):
    from smcstudy.crosscheck import cases
    fmus = root / "fmus"
    if fmus.exists():
        shutil.rmtree(fmus)  # nothing of an older tree survives (reproducible bytes)
    for make in cases.CASES:
        write_case(root, make(), say)
    return root


def main(argv):
    args = parse(argv)
    say = lambda s: print(s, flush=True)  # noqa: E731
    say(f"== the FMI Cross-Check submission into {args.out}")
    write(args.out, say)
    if args.check:
        from smcstudy.crosscheck import checks
        from smcstudy.reports import readme
        say("== the checks on it")
        rows, validation = checks.run_all(args.out, say)
        readme.replace_block("cross-check", checks.table(rows, validation))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
