"""The files of one submission folder, in the rules' formats: the CSVs of appendix B (comma
separated, quoted header, the first column time, C floating-point literals: Python's
shortest round-trip repr, so each number reads back bit for bit), the _ref.opt lines and the
ReadMe."""

import numpy as np

FLOAT = repr  # the shortest decimal that reads back as the same double


def number(x):
    x = float(x)
    return "0" if x == 0 else FLOAT(x)


def csv_text(times, table, steps=False):
    """A CSV of `table` (name -> values at `times`). With steps, value k holds over
    [t_k, t_k+1): where it changes, a communication point gets two rows, the value before it
    and the value after it; the last row is the value held up to the stop time."""
    names = list(table)
    values = np.column_stack([np.asarray(table[n], float) for n in names])
    lines = [",".join(f'"{n}"' for n in ["time"] + names)]

    def row(t, k):
        lines.append(",".join([number(t)] + [number(x) for x in values[k]]))

    last = len(times) - 1
    for k, t in enumerate(times):
        if steps and k == last:
            row(t, k - 1)
            break
        if steps and k > 0 and (values[k] != values[k - 1]).any():
            row(t, k - 1)
        row(t, k)
    return "\n".join(lines) + "\n"


def opt_text(case):
    """_ref.opt: the four required elements and the reference's spacing."""
    rows = [("StartTime", case.times[0]), ("StopTime", case.stop), ("StepSize", case.step),
            ("RelTol", 1e-6), ("OutputIntervalLength", case.step)]
    return "".join(f"{k}, {number(v)}\n" for k, v in rows)


def readme_text(case, kind, version):
    what = {"cs": "Co-Simulation", "me": "Model Exchange"}[kind]
    return "\n".join([
        f"# {case.model} (FMI 2.0 {what}), smc-fmu {version}",
        "",
        f"{description(case.model)}",
        "",
        f"- Experiment: from {number(case.times[0])} s to {number(case.stop)} s, communication step "
        f"{number(case.step)} s, the FMU's start values for every parameter.",
        *[f"- {n}" for n in case.notes],
        "- Row 0 of the reference is the output after initialization; row k+1 the output at t_k+1 after "
        "fmi2DoStep(t_k, h) with the inputs of t_k, read before the inputs of t_k+1 are set.",
        "- The reference was not computed by this FMU: see docs/conformance.md of smc-fmu for how the "
        "folder is made (`python -m smcstudy cross-check`).",
        "",
    ])


def description(model):
    from fmpy import read_model_description
    from smcstudy.core import cosim
    return read_model_description(str(cosim.fmu(model))).description
