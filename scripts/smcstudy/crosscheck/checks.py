"""The checks of a submission tree (docs/conformance.md): the community's validator
(fmpy.cross_check.validate_vendor_repo), fmpy's cross-check simulation (linux64), and the
project's C importer in its cross-check mode (fmu-tests/harness/xcheck.c) on every folder,
linux64 natively and win64 under Wine; each importer writes its results/ folders (rules
9.2.3, 9.2.4) beside fmus/. Then the table of model x platform x type x check."""

import os
import re
import shutil
import subprocess
import sys
import zipfile

from smcstudy.core import cosim
from smcstudy.crosscheck import tree

SOURCE = cosim.ROOT / "fmu-tests" / "harness" / "xcheck.c"
WORK = cosim.ROOT / "target" / "cross-check-work"
IMPORTER = "smc-fmu-xcheck"  # the C importer's tool name in results/
COMPILERS = {"linux64": ["gcc"], "win64": ["x86_64-w64-mingw32-gcc", "-static"]}
TIMEOUT = 120  # s per run: a hang is a finding


def wine():
    for w in ("/usr/lib/wine/wine64", shutil.which("wine64"), shutil.which("wine")):
        if w and os.path.exists(w):
            return w
    return None


def missing_tools():
    """What the checks need and this machine lacks (scripts/toolchains.sh test installs it)."""
    need = {"gcc": shutil.which("gcc"), "x86_64-w64-mingw32-gcc": shutil.which("x86_64-w64-mingw32-gcc"),
            "wine": wine()}
    return [k for k, v in need.items() if not v]


def build(platform):
    WORK.mkdir(parents=True, exist_ok=True)
    exe = WORK / f"xcheck_{platform}{'.exe' if platform == 'win64' else ''}"
    libs = ["-lm"] + ([] if platform == "win64" else ["-ldl"])
    subprocess.run(COMPILERS[platform] + ["-O2", "-Wall", "-Wextra", "-Werror", "-o", str(exe), str(SOURCE)] + libs,
                   check=True)
    return exe


def folders(root, platform=None):
    """Every model folder of the tree: (kind, platform, model, path)."""
    out = []
    for kind in ("cs", "me"):
        for p in tree.PLATFORMS:
            base = root / "fmus" / "2.0" / kind / p / tree.TOOL / tree.version()
            if (platform is None or p == platform) and base.is_dir():
                out += [(kind, p, d.name, d) for d in sorted(base.iterdir()) if d.is_dir()]
    return out


def result_folder(root, kind, platform, tool, tool_version, model):
    return (root / "results" / "2.0" / kind / platform / tool / tool_version / tree.TOOL / tree.version()
            / model)


def run_importer(root, platform, exe):
    """The C importer on every folder of `platform`: {(kind, model): "passed" / "failed"}."""
    windows = platform == "win64"
    path = (lambda p: "Z:" + str(p).replace("/", "\\")) if windows else str
    runner = [wine()] if windows else []
    env = dict(os.environ, WINEPREFIX=str(cosim.ROOT / "target" / "wineprefix"), WINEDEBUG="-all")
    out = {}
    for kind, p, model, d in folders(root, platform):
        unpacked = WORK / "fmus" / kind / p / model
        shutil.rmtree(unpacked, ignore_errors=True)
        zipfile.ZipFile(d / f"{model}.fmu").extractall(unpacked)
        res = result_folder(root, kind, p, IMPORTER, tree.version(), model)
        shutil.rmtree(res, ignore_errors=True)
        res.mkdir(parents=True)
        r = subprocess.run(runner + [str(exe), path(unpacked), path(d), path(res)], capture_output=True, text=True,
                           env=env, timeout=TIMEOUT)
        verdict = "passed" if (res / "passed").exists() else "failed"
        if (r.returncode == 0) != (verdict == "passed"):
            raise RuntimeError(f"the C importer's exit status {r.returncode} disagrees with its {verdict} file: "
                               f"{r.stderr}")
        out[kind, model] = verdict
    return out


def run_fmpy(root):
    """python -m fmpy.cross_check --simulate on the linux64 folders: {(kind, model): verdict}."""
    import fmpy
    WORK.mkdir(parents=True, exist_ok=True)
    results = root / "results" / "2.0"
    for kind in ("cs", "me"):
        shutil.rmtree(results / kind / "linux64" / "FMPy", ignore_errors=True)
    subprocess.run([sys.executable, "-m", "fmpy.cross_check", "--fmus_dir", str(root / "fmus"), "--simulate",
                    "--include", "linux64", "--result_dir", str(root.resolve() / "results"),
                    "--report", str(WORK / "fmpy-report.html")], check=True, capture_output=True, timeout=900)
    out = {}
    for kind, p, model, _ in folders(root, "linux64"):
        res = result_folder(root, kind, p, "FMPy", fmpy.__version__, model)
        out[kind, model] = next((v for v in ("passed", "failed", "rejected") if (res / v).exists()), "no result")
    return out


def validate(root):
    """fmpy.cross_check.validate_vendor_repo on the tree: (FMUs, results, problems)."""
    r = subprocess.run([sys.executable, "-m", "fmpy.cross_check.validate_vendor_repo", str(root)],
                       capture_output=True, text=True, timeout=900)
    counts = re.search(r"Validated (\d+) FMUs and (\d+) results", r.stdout)
    problems = re.search(r"(\d+) problems found", r.stdout)
    if not counts or not problems:
        raise RuntimeError(f"the validator printed no counts: {r.stdout}{r.stderr}")
    lines = [ln for ln in r.stdout.split("#" * 33)[-1].splitlines() if ln.strip()]
    return int(counts.group(1)), int(counts.group(2)), int(problems.group(1)), lines


def run_all(root, say=print):
    """Every check on the tree; the table's rows and the validator's counts."""
    exes = {p: build(p) for p in ("linux64", "win64")}
    c_importer = {p: run_importer(root, p, exe) for p, exe in exes.items()}
    say(f"  C importer: {sum(v == 'passed' for r in c_importer.values() for v in r.values())} of "
        f"{sum(len(r) for r in c_importer.values())} folders passed")
    fmpy_sim = run_fmpy(root)
    say(f"  fmpy cross-check: {sum(v == 'passed' for v in fmpy_sim.values())} of {len(fmpy_sim)} passed")
    fmus, results, problems, lines = validate(root)
    say(f"  validator: {problems} problems in {fmus} FMUs and {results} results")
    rows = []
    for kind, _, model, _ in folders(root, "linux64"):
        mine = [ln for ln in lines if f"/{kind}/" in ln and f"/{model}/" in ln]
        rows.append({"model": model, "type": kind, "problems": len(mine), "fmpy": fmpy_sim[kind, model],
                     "linux64": c_importer["linux64"][kind, model], "win64": c_importer["win64"][kind, model]})
    return rows, (fmus, results, problems, lines)


def table(rows, validation):
    fmus, results, problems, _ = validation
    lines = [f"`python -m fmpy.cross_check.validate_vendor_repo target/cross-check`: {problems} problems "
             f"({fmus} FMU folders, {results} result folders).", "",
             "| model | FMI type | validator (3 platforms) | linux64: fmpy cross-check --simulate | "
             "linux64: C importer | win64 under Wine: C importer | darwin64 |",
             "|---|---|---|---|---|---|---|"]
    for r in sorted(rows, key=lambda r: (r["type"], r["model"])):
        lines.append(f"| {r['model']} | {r['type']} | {r['problems']} problems | {r['fmpy']} | {r['linux64']} | "
                     f"{r['win64']} | validated, not run (no macOS here) |")
    return "\n".join(lines)
