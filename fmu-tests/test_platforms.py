"""Every FMU carries linux64 (glibc 2.17 baseline) and win64 binaries; the win64 DLL runs
for real under Wine, through a C importer built from the same source for both platforms,
and gives the Linux results."""

import os
import pathlib
import re
import shutil
import subprocess
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description

from conftest import fmu_path

ROOT = pathlib.Path(__file__).resolve().parent.parent
WORK = ROOT / "target" / "platforms"
HARNESS = ROOT / "fmu-tests" / "harness" / "loop.c"
GLIBC_MAX = (2, 17)
CONTROLLERS = ["SMC", "SaturationSMC", "PDParallelSMC", "FuzzySMC"]
FMUS = ["SphericalMotor"] + CONTROLLERS
# glibc's own libraries (libpthread and libdl are separate files before glibc 2.34) and
# libgcc_s: present on every glibc system.
LINUX_SYSTEM = {"libc.so.6", "libm.so.6", "libpthread.so.0", "libdl.so.2", "librt.so.1",
                "ld-linux-x86-64.so.2", "libgcc_s.so.1"}
# DLLs that ship with Windows (no libgcc, libwinpthread or libstdc++ DLL).
WINDOWS_SYSTEM = {"kernel32.dll", "advapi32.dll", "msvcrt.dll", "ntdll.dll", "userenv.dll", "ws2_32.dll"}
SCENARIOS = {"nominal": {}, "uncertain": {"Ia": 0.013, "Ic": 0.012, "disturbance_std": 0.3}}


def unpack(name):
    d = WORK / name
    if d.exists():
        shutil.rmtree(d)
    with zipfile.ZipFile(fmu_path(name)) as z:
        z.extractall(d)
    return d


def objdump(tool, path):
    return subprocess.run([tool, "-p", str(path)], check=True, capture_output=True, text=True).stdout


def fmi2_functions(path):
    """The fmi2 functions the Linux library exports (its dynamic symbol table)."""
    out = subprocess.run(["objdump", "-T", str(path)], check=True, capture_output=True, text=True).stdout
    return {line.split()[-1] for line in out.splitlines() if " .text" in line and line.split()[-1].startswith("fmi2")}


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
def test_win64_exports_exactly_the_fmi2_functions_and_imports_only_system_dlls(name):
    d = unpack(name)
    text = objdump("x86_64-w64-mingw32-objdump", d / "binaries" / "win64" / f"{name}.dll")
    imports = {m.lower() for m in re.findall(r"DLL Name: (\S+)", text)}
    table = text.split("[Ordinal/Name Pointer] Table")[-1].split("\n\n")[0]
    exports = set(re.findall(r"\]\s+(\w+)", table))
    assert imports <= WINDOWS_SYSTEM, imports - WINDOWS_SYSTEM
    assert exports == fmi2_functions(d / "binaries" / "linux64" / f"{name}.so")
    assert len(exports) == 34


def build_harness():
    WORK.mkdir(parents=True, exist_ok=True)
    linux, windows = WORK / "loop", WORK / "loop.exe"
    subprocess.run(["gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-o", str(linux), str(HARNESS), "-ldl"], check=True)
    subprocess.run(["x86_64-w64-mingw32-gcc", "-O2", "-Wall", "-Wextra", "-Werror", "-static", "-o", str(windows),
                    str(HARNESS)], check=True)
    return linux, windows


def wine_path(p):
    return "Z:" + str(p).replace("/", "\\")


def config(controller, scenario, windows):
    dirs = {n: unpack(n) for n in ("SphericalMotor", controller)}
    lib = {n: (d / "binaries" / ("win64" if windows else "linux64") / (n + (".dll" if windows else ".so")))
           for n, d in dirs.items()}
    vr = {n: {v.name: v.valueReference for v in read_model_description(str(fmu_path(n))).modelVariables}
          for n in dirs}
    guid = {n: read_model_description(str(fmu_path(n))).guid for n in dirs}
    path = (lambda p: wine_path(p)) if windows else str
    meas = [f"q[{i}]" for i in (1, 2, 3)] + [f"dq[{i}]" for i in (1, 2, 3)]
    tau = [f"tau[{i}]" for i in (1, 2, 3)]
    p, c = vr["SphericalMotor"], vr[controller]
    lines = [f"plant {path(lib['SphericalMotor'])} {guid['SphericalMotor']}",
             f"controller {path(lib[controller])} {guid[controller]}",
             "plant_out " + " ".join(str(p[n]) for n in meas), "plant_in " + " ".join(str(p[n]) for n in tau),
             "controller_in " + " ".join(str(c[n]) for n in meas),
             "controller_out " + " ".join(str(c[n]) for n in tau), "steps 8000", "step 0.001"]
    lines += [f"plant_param {p[k]} {v!r}" for k, v in SCENARIOS[scenario].items()]
    f = WORK / f"{controller}_{scenario}_{'win64' if windows else 'linux64'}.cfg"
    f.write_text("\n".join(lines) + "\n")
    return f


def wine():
    for w in ("/usr/lib/wine/wine64", shutil.which("wine64"), shutil.which("wine")):
        if w and os.path.exists(w):
            return w
    pytest.fail("Wine is not installed (scripts/toolchains.sh test installs it)")


@pytest.fixture(scope="module")
def harness():
    return build_harness()


@pytest.mark.parametrize("controller", CONTROLLERS)
@pytest.mark.parametrize("scenario", SCENARIOS)
def test_win64_closed_loop_under_wine_equals_linux64(harness, controller, scenario):
    linux, windows = harness
    traces = {}
    for plat, exe in (("linux64", [str(linux)]), ("win64", [wine(), str(windows)])):
        cfg = config(controller, scenario, plat == "win64")
        out = WORK / f"{controller}_{scenario}_{plat}.txt"
        arg = (lambda p: wine_path(p)) if plat == "win64" else str
        env = dict(os.environ, WINEPREFIX=str(ROOT / "target" / "wineprefix"), WINEDEBUG="-all")
        r = subprocess.run(exe + [arg(cfg), arg(out)], capture_output=True, text=True, env=env, timeout=600)
        assert r.returncode == 0, (plat, r.stdout, r.stderr)
        assert "closed loop, states and handles: ok" in r.stdout, (plat, r.stdout)
        traces[plat] = np.loadtxt(out)
    a, b = traces["linux64"], traces["win64"]
    assert a.shape == b.shape == (8001, 7)
    dq, dtau = np.abs(a[:, 1:4] - b[:, 1:4]).max(), np.abs(a[:, 4:] - b[:, 4:]).max()
    with open(WORK / "wine-vs-linux.txt", "a") as f:
        f.write(f"{controller} {scenario}: max |q_win64 - q_linux64| = {dq:.3e} rad, "
                f"max |tau_win64 - tau_linux64| = {dtau:.3e} N.m, identical rows {int((a == b).all(axis=1).sum())}/8001\n")
    assert dq <= 1e-12 and dtau <= 1e-9
