"""Every FMI 2.0 FMU carries linux64 (glibc 2.17 baseline) and win64 binaries, every FMI 3.0
FMU x86_64-linux, x86_64-windows and aarch64-linux; the win64 DLL runs for real under Wine
and the aarch64 library under qemu, through a C importer built from the same source for
every platform and both FMI versions, and they give the x86_64 Linux results."""

import functools
import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from smcstudy.core import cosim, models

from conftest import fmu_path

ROOT = pathlib.Path(__file__).resolve().parent.parent
WORK = ROOT / "target" / "platforms"
HARNESS = ROOT / "fmu-tests" / "harness" / "loop.c"
GLIBC_MAX = (2, 17)
CONTROLLERS = models.CONTROLLERS
FMUS = models.ALL
# glibc's own libraries (libpthread and libdl are separate files before glibc 2.34) and
# libgcc_s: present on every glibc system.
LINUX_SYSTEM = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
                "ld-linux-x86-64.so.2", "libgcc_s.so.1"}
# DLLs that ship with Windows (no libgcc, libwinpthread or libstdc++ DLL).
WINDOWS_SYSTEM = {"kernel32.dll", "advapi32.dll", "msvcrt.dll", "ntdll.dll", "userenv.dll", "ws2_32.dll"}
# The scenarios whose plant parameters are all Reals (the C importer sets Reals only; the
# band-limited kind of uncertain_smooth is an Integer), from the one place they are set.
SCENARIOS = {s: p for s, p in cosim.SCENARIOS.items() if all(isinstance(v, float) for v in p.values())}


def fmu_file(name, fmi=2):
    return fmu_path(name) if fmi == 2 else fmu_path(name).parent / "3.0" / f"{name}.fmu"


def unpack(name, fmi=2):
    d = WORK / f"{name}_fmi{fmi}"
    if d.exists():
        shutil.rmtree(d)
    with zipfile.ZipFile(fmu_file(name, fmi)) as z:
        z.extractall(d)
    return d


# Where each platform's library is in an FMU of each FMI version.
FOLDERS = {(2, "linux64"): "linux64", (2, "win64"): "win64",
           (3, "linux64"): "x86_64-linux", (3, "win64"): "x86_64-windows", (3, "aarch64"): "aarch64-linux"}


def objdump(tool, path):
    return subprocess.run([tool, "-p", str(path)], check=True, capture_output=True, text=True).stdout


def exported(path, prefix):
    """The functions named prefix* the Linux library exports (its dynamic symbol table)."""
    out = subprocess.run(["objdump", "-T", str(path)], check=True, capture_output=True, text=True).stdout
    return {line.split()[-1] for line in out.splitlines() if " .text" in line and line.split()[-1].startswith(prefix)}


def fmi2_functions(path):
    return exported(path, "fmi2")


# Every function of the FMI 3.0 API (fmi3FunctionTypes.h of FMI 3.0): all are exported, the
# ones of what the FMU does not provide refusing with fmi3Error.
FMI3_FUNCTIONS = set("""
GetVersion SetDebugLogging InstantiateModelExchange InstantiateCoSimulation InstantiateScheduledExecution
FreeInstance EnterInitializationMode ExitInitializationMode EnterEventMode Terminate Reset
GetFloat32 GetFloat64 GetInt8 GetUInt8 GetInt16 GetUInt16 GetInt32 GetUInt32 GetInt64 GetUInt64 GetBoolean
GetString GetBinary GetClock SetFloat32 SetFloat64 SetInt8 SetUInt8 SetInt16 SetUInt16 SetInt32 SetUInt32
SetInt64 SetUInt64 SetBoolean SetString SetBinary SetClock GetNumberOfVariableDependencies
GetVariableDependencies GetFMUState SetFMUState FreeFMUState SerializedFMUStateSize SerializeFMUState
DeserializeFMUState GetDirectionalDerivative GetAdjointDerivative EnterConfigurationMode
ExitConfigurationMode GetIntervalDecimal GetIntervalFraction GetShiftDecimal GetShiftFraction
SetIntervalDecimal SetIntervalFraction SetShiftDecimal SetShiftFraction EvaluateDiscreteStates
UpdateDiscreteStates EnterContinuousTimeMode CompletedIntegratorStep SetTime SetContinuousStates
GetContinuousStateDerivatives GetEventIndicators GetContinuousStates GetNominalsOfContinuousStates
GetNumberOfEventIndicators GetNumberOfContinuousStates EnterStepMode GetOutputDerivatives DoStep
ActivateModelPartition""".split())


@pytest.mark.parametrize("name", FMUS)
def test_every_fmi3_fmu_has_the_three_platforms_and_exports_every_fmi3_function(name):
    d = unpack(name, 3)
    libs = {p: d / "binaries" / FOLDERS[3, p] / f"{name}.{'dll' if p == 'win64' else 'so'}"
            for p in ("linux64", "win64", "aarch64")}
    assert all(p.is_file() for p in libs.values()), libs
    wanted = {"fmi3" + f for f in FMI3_FUNCTIONS}
    assert len(wanted) == 75  # docs/using.md says so
    assert exported(libs["linux64"], "fmi3") == wanted
    assert exported(libs["aarch64"], "fmi3") == wanted
    text = objdump("x86_64-w64-mingw32-objdump", libs["win64"])
    table = text.split("[Ordinal/Name Pointer] Table")[-1].split("\n\n")[0]
    exports = set(re.findall(r"\]\s+(\w+)", table))
    assert exports == wanted | fmi2_functions(libs["linux64"])
    # One library per platform: the FMI 3.0 FMU carries the FMI 2.0 FMU's x86_64 builds.
    d2 = unpack(name, 2)
    assert libs["linux64"].read_bytes() == (d2 / "binaries" / "linux64" / f"{name}.so").read_bytes()
    assert libs["win64"].read_bytes() == (d2 / "binaries" / "win64" / f"{name}.dll").read_bytes()
    text = objdump("objdump", libs["aarch64"])
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", text)}
    assert set(re.findall(r"NEEDED\s+(\S+)", text)) <= LINUX_SYSTEM | {"ld-linux-aarch64.so.1"}
    assert versions and max(versions) <= GLIBC_MAX, max(versions)


@pytest.mark.parametrize("name", FMUS)
def test_every_fmu_has_linux64_and_win64_binaries(name):
    with zipfile.ZipFile(fmu_path(name)) as z:
        names = set(z.namelist())
    assert {f"binaries/linux64/{name}.so", f"binaries/win64/{name}.dll"} <= names


@pytest.mark.parametrize("name", FMUS)
def test_linux64_needs_glibc_2_17_at_most_and_only_system_libraries(name):
    so = unpack(name) / "binaries" / "linux64" / f"{name}.so"
    text = objdump("objdump", so)
    needed = set(re.findall(r"NEEDED\s+(\S+)", text))
    versions = {tuple(int(x) for x in v.split(".")) for v in re.findall(r"GLIBC_([0-9.]+)", text)}
    assert needed <= LINUX_SYSTEM, needed - LINUX_SYSTEM
    assert versions and max(versions) <= GLIBC_MAX, max(versions)
    print(f"{name}.so: needs {sorted(needed)}, newest glibc symbol version {'.'.join(map(str, max(versions)))}")


@pytest.mark.parametrize("name", FMUS)
def test_win64_exports_exactly_the_fmi_functions_and_imports_only_system_dlls(name):
    d = unpack(name)
    text = objdump("x86_64-w64-mingw32-objdump", d / "binaries" / "win64" / f"{name}.dll")
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", text)}
    # Per imported DLL its functions, for docs/platforms.md, which says what the DLL needs.
    WORK.mkdir(parents=True, exist_ok=True)
    per_dll = re.findall(r"DLL Name: (\S+)\n(.*?)(?:\n\n|\Z)", text, re.S)
    listing = [f"{dll}: " + " ".join(sorted(set(re.findall(r"^\s+[0-9a-f]+\s+\d+\s+(\w+)", body, re.M))))
               for dll, body in per_dll]
    (WORK / "win64-imports.txt").write_text("\n".join(sorted(listing)) + "\n")
    table = text.split("[Ordinal/Name Pointer] Table")[-1].split("\n\n")[0]
    exports = set(re.findall(r"\]\s+(\w+)", table))
    assert imports <= WINDOWS_SYSTEM, imports - WINDOWS_SYSTEM
    fmi2 = {e for e in exports if e.startswith("fmi2")}
    assert fmi2 == fmi2_functions(d / "binaries" / "linux64" / f"{name}.so")
    assert len(fmi2) == 44  # 34 common and Co-Simulation, 10 Model Exchange (docs/using.md says so)
    # The same DLL serves the FMI 3.0 FMU: besides the fmi2 functions only fmi3 ones.
    assert all(e.startswith("fmi3") for e in exports - fmi2)


COMPILERS = {"linux64": ["gcc"], "win64": ["x86_64-w64-mingw32-gcc", "-static"], "aarch64": ["aarch64-linux-gnu-gcc"]}


@functools.lru_cache(maxsize=None)
def build_harness(platform, fmi):
    """The C importer for `platform`, driving FMI `fmi` (2, or 3 with -DFMI3)."""
    WORK.mkdir(parents=True, exist_ok=True)
    exe = WORK / f"loop_{platform}_fmi{fmi}{'.exe' if platform == 'win64' else ''}"
    flags = ["-O2", "-Wall", "-Wextra", "-Werror"] + (["-DFMI3"] if fmi == 3 else [])
    libs = [] if platform == "win64" else ["-ldl"]
    subprocess.run(COMPILERS[platform] + flags + ["-o", str(exe), str(HARNESS)] + libs, check=True)
    return exe


def wine_path(p):
    return "Z:" + str(p).replace("/", "\\")


def ports(names, fmi):
    """FMI 2.0: the scalars as named; FMI 3.0: the arrays they belong to."""
    return names if fmi == 2 else list(dict.fromkeys(n.split("[")[0] for n in names))


def config(controller, scenario, platform, fmi=2, drive=False):
    """The C importer's config file; `drive`: with the Sensor and the Actuator (their start
    values) in the loop."""
    windows = platform == "win64"
    models = ("SphericalMotor", controller) + (("Sensor", "Actuator") if drive else ())
    dirs = {n: unpack(n, fmi) for n in models}
    lib = {n: (d / "binaries" / FOLDERS[fmi, platform] / (n + (".dll" if windows else ".so")))
           for n, d in dirs.items()}
    mds = {n: read_model_description(str(fmu_file(n, fmi))) for n in dirs}
    vr = {n: {v.name: v.valueReference for v in md.modelVariables} for n, md in mds.items()}
    path = (lambda p: wine_path(p)) if windows else str
    # FMI 2.0: the scalars q[1] .. dq[3]; FMI 3.0: the arrays q and dq.
    meas = ports(cosim.Q + cosim.DQ, fmi)
    tau = ports(cosim.TAU, fmi)
    p, c = vr["SphericalMotor"], vr[controller]
    listed = lambda key, m, names: f"{key} {len(names)} " + " ".join(str(m[n]) for n in names)
    lines = [f"plant {path(lib['SphericalMotor'])} {mds['SphericalMotor'].guid}",
             f"controller {path(lib[controller])} {mds[controller].guid}",
             listed("plant_out", p, meas), listed("plant_in", p, tau), listed("controller_in", c, meas),
             listed("controller_out", c, tau), "steps 8000", "step 0.001"]
    for n in models[2:]:
        ins, outs = cosim.PARASITIC_PORTS[n]
        lines += [f"{n.lower()} {path(lib[n])} {mds[n].guid}", listed(f"{n.lower()}_in", vr[n], ports(ins, fmi)),
                  listed(f"{n.lower()}_out", vr[n], ports(outs, fmi))]
    lines += [f"plant_param {p[k]} {v!r}" for k, v in SCENARIOS[scenario].items()]
    f = WORK / f"{controller}_{scenario}_{platform}_fmi{fmi}{'_drive' if drive else ''}.cfg"
    f.write_text("\n".join(lines) + "\n")
    return f


def wine():
    from smcstudy.crosscheck import checks  # one lookup of Wine for the package and the tests
    return checks.wine() or pytest.fail("Wine is not installed (scripts/toolchains.sh test installs it)")


@pytest.fixture(scope="module", autouse=True)
def fresh_difference_files():
    """Each run writes its own difference files (they are appended to per case)."""
    for name in ("wine-vs-linux", "fmi3-wine-vs-linux", "fmi3-aarch64-vs-x86_64", "drive-wine-vs-linux",
                 "drive-fmi3-wine-vs-linux"):
        (WORK / f"{name}.txt").unlink(missing_ok=True)


def run_importer(platform, fmi, cfg, out):
    """Runs the C importer for `platform` (under Wine / qemu where needed) on config file
    `cfg`, writing its trace to `out`; the finished process."""
    exe = build_harness(platform, fmi)
    arg = wine_path if platform == "win64" else str
    env = dict(os.environ, WINEPREFIX=str(ROOT / "target" / "wineprefix"), WINEDEBUG="-all")
    runner = {"linux64": [], "win64": [wine()], "aarch64": [qemu(), "-L", "/usr/aarch64-linux-gnu"]}[platform]
    return subprocess.run(runner + [str(exe), arg(cfg), arg(out)], capture_output=True, text=True, env=env,
                          timeout=900)


def run_loop(controller, scenario, platform, fmi, drive=False):
    """The C importer's closed loop for `platform` (with the drive's FMUs); its trace."""
    cfg = config(controller, scenario, platform, fmi, drive)
    out = cfg.with_suffix(".txt")
    r = run_importer(platform, fmi, cfg, out)
    assert r.returncode == 0, (platform, fmi, r.stdout, r.stderr)
    assert "closed loop, states and handles: ok" in r.stdout, (platform, fmi, r.stdout)
    return np.loadtxt(out)


def qemu():
    q = shutil.which("qemu-aarch64-static") or shutil.which("qemu-aarch64")
    if not q:
        pytest.fail("qemu-user-static is not installed (scripts/toolchains.sh test installs it)")
    return q


def compare(a, b, what, controller, scenario):
    """Writes the differences of trace b against the x86_64 Linux trace a and checks them."""
    assert a.shape == b.shape == (8001, 7)
    dq, dtau = np.abs(a[:, 1:4] - b[:, 1:4]).max(), np.abs(a[:, 4:] - b[:, 4:]).max()
    with open(WORK / f"{what}.txt", "a") as f:
        f.write(f"{controller} {scenario}: max |q_{what}| = {dq:.3e} rad, max |tau_{what}| = {dtau:.3e} N.m, "
                f"identical rows {int((a == b).all(axis=1).sum())}/8001\n")
    assert dq <= 1e-12 and dtau <= 1e-9


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_win64_closed_loop_under_wine_equals_linux64(controller, scenario, fmi):
    a = run_loop(controller, scenario, "linux64", fmi)
    b = run_loop(controller, scenario, "win64", fmi)
    compare(a, b, "wine-vs-linux" if fmi == 2 else "fmi3-wine-vs-linux", controller, scenario)


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_aarch64_closed_loop_under_qemu_equals_x86_64(controller, scenario):
    a = run_loop(controller, scenario, "linux64", 3)
    b = run_loop(controller, scenario, "aarch64", 3)
    compare(a, b, "fmi3-aarch64-vs-x86_64", controller, scenario)


def test_fmi2_and_fmi3_c_loops_are_identical():
    """The C importer gives the same trace through either FMI version's API."""
    for c in CONTROLLERS:
        assert np.array_equal(run_loop(c, "uncertain", "linux64", 2), run_loop(c, "uncertain", "linux64", 3)), c


@pytest.mark.parametrize("fmi", [2, 3])
@pytest.mark.parametrize("controller", CONTROLLERS)
def test_the_c_importers_loop_with_the_drive_is_the_masters_and_win64_equals_linux64(controller, fmi):
    """controller -> Actuator -> plant -> Sensor -> controller in the C importer: the master's
    four-FMU Gauss-Seidel loop bit for bit on linux64 (the same libraries, the same calls),
    and the win64 build under Wine as close to it as the two-FMU loops are."""
    a = run_loop(controller, "uncertain", "linux64", fmi, drive=True)
    m = cosim.closed_loop(controller, SCENARIOS["uncertain"], fmi=fmi, parasitics={"Actuator": {}, "Sensor": {}})
    assert np.array_equal(a[:, 1:4], m["q"]) and np.array_equal(a[:, 4:], m["tau"])
    assert not np.array_equal(a, run_loop(controller, "uncertain", "linux64", fmi))  # the drive is in the loop
    b = run_loop(controller, "uncertain", "win64", fmi, drive=True)
    compare(a, b, "drive-wine-vs-linux" if fmi == 2 else "drive-fmi3-wine-vs-linux", controller, "uncertain")


def test_the_c_importer_refuses_a_drive_fmu_without_its_ports(tmp_path):
    cfg = tmp_path / "drive.cfg"
    lines = [ln for ln in config("SMC", "nominal", "linux64", 2, drive=True).read_text().splitlines()
             if not ln.startswith("actuator_out")]
    cfg.write_text("\n".join(lines) + "\n")
    r = run_importer("linux64", 2, cfg, tmp_path / "trace.txt")
    assert r.returncode == 3 and "actuator: its _in and _out value references are needed" in r.stderr, r.stderr
    assert not (tmp_path / "trace.txt").exists()
