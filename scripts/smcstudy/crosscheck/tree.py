"""The FMI Cross-Check submission of every FMI 2.0 FMU and interface the project builds
(rules 4.1, section 9.1.4 and 9.1.5), into
DIR/fmus/2.0/{cs,me}/{linux64,win64,darwin64}/smc-fmu/<version>/<Model>/ (default
target/cross-check). The same commit writes the same bytes (docs/conformance.md)."""

import functools
import shutil

from smcstudy import crate_version
from smcstudy.core import cosim

OUT = cosim.ROOT / "target" / "cross-check"
TOOL = "smc-fmu"
PLATFORMS = ("darwin64", "linux64", "win64")  # every FMU carries all three binaries


MODELS = ["SphericalMotor"] + list(cosim.CONTROLLERS) + ["Actuator", "Sensor"]


@functools.lru_cache(maxsize=None)  # asked once per folder
def version():
    return crate_version()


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
    # Nor the results an importer gave for another version's FMUs: results/<fmi>/<kind>/
    # <platform>/<tool>/<tool version>/smc-fmu/<version>/ (the validator counts them).
    for old in root.glob("results/*/*/*/*/*/smc-fmu/*"):
        if old.is_dir() and old.name != version():
            shutil.rmtree(old)
    for d in sorted(root.glob("results/**/"), key=lambda p: -len(p.parts)):  # and the folders left empty
        if d.is_dir() and not any(d.iterdir()):
            d.rmdir()
    for make in cases.CASES:
        write_case(root, make(), say)
    return root
