"""python -m smcstudy checkers --tools DIR: the community's own checkers on every FMU, the FMU
Compliance Checker (fmuCheck, FMI 2.0) and the Reference-FMUs' fmusim (FMI 2.0 and 3.0, CS and
ME), and their reports as the checkers table of docs/conformance.md. DIR holds
bin/fmuCheck.linux64 and bin/fmusim (built for linux64); the test command never needs them.
fmuCheck runs with its default options and with each cross-check case's inputs and options
(target/cross-check, written by `python -m smcstudy cross-check` first)."""

import pathlib
import re
import subprocess
import sys
import tempfile

from smcstudy.core import cosim, models
from smcstudy.core.cli import Parser
from smcstudy.crosscheck import tree
from smcstudy.reports import readme

TIMEOUT = 600  # s, one checker run


def case_dir(kind, model):
    return tree.folder(tree.OUT, kind, "linux64", model)


def options(kind, model):
    """The cross-check case's StepSize and StopTime (its _ref.opt)."""
    text = (case_dir(kind, model) / f"{model}_ref.opt").read_text()
    opt = dict(line.split(", ") for line in text.splitlines() if line)
    return opt["StepSize"], opt["StopTime"]


def run(cmd, cwd):
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=TIMEOUT, cwd=cwd)
    return r.returncode, r.stdout + r.stderr


def fmucheck(tools, model, kind, with_inputs):
    """(label, verdict) of one fmuCheck run; its summary counts every warning and error."""
    fmu = cosim.fmu(model)
    cmd = [str(tools / "fmuCheck.linux64"), "-k", kind]
    label = "defaults"
    if with_inputs:
        step, stop = options(kind, model)
        cmd += ["-i", str(case_dir(kind, model) / f"{model}_in.csv"), "-h", step, "-s", stop]
        label = f"cross-check inputs, -h {step} -s {stop}"
    elif kind == "me":
        cmd += ["-i", str(case_dir(kind, model) / f"{model}_in.csv")]
        label = "cross-check inputs, default options"
    with tempfile.TemporaryDirectory() as d:
        code, out = run(cmd + ["-o", str(pathlib.Path(d) / "out.csv"), str(fmu)], d)
    counts = [int(n) for n in re.findall(r"\t(\d+) (?:warning\(s\) and error\(s\)|Warning\(s\)|Error\(s\))", out)]
    finished = "Simulation finished successfully" in out
    clean = code == 0 and len(counts) == 3 and sum(counts) == 0 and finished
    verdict = "clean" if clean else (f"exit {code}; FMU {counts[0] if counts else '?'}, checker "
                                     f"{counts[1:] if len(counts) == 3 else '?'} warnings/errors; "
                                     f"{'finished' if finished else 'not finished'}")
    return label, verdict


def fmusim(tools, model, fmi, kind, solver=None):
    fmu = cosim.fmu(model, fmi)
    with tempfile.TemporaryDirectory() as d:
        log = pathlib.Path(d) / "log.txt"
        cmd = [str(tools / "fmusim"), "--interface-type", kind, "--logging-on", "--log-level", "warning",
               "--log-file", str(log), "--output-file", str(pathlib.Path(d) / "out.csv")]
        cmd += ["--solver", solver] if solver else []
        code, out = run(cmd + [str(fmu)], d)
        logged = [ln for ln in (log.read_text().splitlines() if log.exists() else []) if ln.strip()]
        rows = len((pathlib.Path(d) / "out.csv").read_text().splitlines()) - 1 if (pathlib.Path(d) / "out.csv").exists() else 0
    label = f"default experiment{', ' + solver if solver else ''}"
    clean = code == 0 and not logged and rows > 0
    verdict = "clean" if clean else f"exit {code}, {len(logged)} lines logged, {rows} rows: {(logged or [out])[0][:80]}"
    return label, f"{verdict} ({rows} rows)" if clean else verdict


def rows(tools):
    out = []
    for model in models.ALL:
        kinds = ["cs"] + (["me"] if model == models.PLANT else [])
        for kind in kinds:
            for with_inputs in (False, True):
                out.append(("fmuCheck", "2.0", kind, model, *fmucheck(tools, model, kind, with_inputs)))
        for fmi in (2, 3):
            for kind in kinds:
                for solver in ([None] if kind == "cs" else ["euler", "cvode"]):
                    out.append(("fmusim", f"{fmi}.0", kind, model, *fmusim(tools, model, fmi, kind, solver)))
    return out


def table(found):
    clean = sum(r[-1].startswith("clean") for r in found)
    lines = [f"`python -m smcstudy checkers --tools DIR` ran the FMU Compliance Checker (fmuCheck, FMI Library "
             f"2.0.3) and the Reference-FMUs' fmusim (v0.0.39) on every packaged FMU: {clean} of {len(found)} "
             "runs clean (exit 0, nothing logged as warning or error, the run finished).", "",
             "| checker | FMI | interface | FMU | run | report |", "|---|---|---|---|---|---|"]
    lines += [f"| {c} | {v} | {k.upper()} | {m} | {label} | {verdict} |" for c, v, k, m, label, verdict in found]
    return "\n".join(lines)


def main(argv):
    p = Parser(prog="python -m smcstudy checkers", description=__doc__.split("\n\n")[0])
    p.add_argument("--tools", type=pathlib.Path, required=True, help="the folder with bin/fmuCheck.linux64, bin/fmusim")
    p.add_argument("--print", action="store_true", help="print the table instead of rewriting its block")
    a = p.parse_args(argv)
    tools = a.tools / "bin"
    missing = [t for t in ("fmuCheck.linux64", "fmusim") if not (tools / t).is_file()]
    if missing:
        p.error(f"{', '.join(missing)} not in {tools}")
    if not case_dir("cs", models.PLANT).is_dir():
        p.error(f"no cross-check tree in {tree.OUT}: run `python -m smcstudy cross-check` first")
    readme.emit("checkers", table(rows(tools)), a.print)


if __name__ == "__main__":
    main(sys.argv[1:])
