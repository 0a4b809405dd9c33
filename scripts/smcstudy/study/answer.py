"""README's "The answer": per gain sweep, one line per resolved verdict of its held-out
evaluation (the 'all' set: comparison.csv at equal error, dominance.csv where fronts share
no error level), each with its chattering ratio and the 95% interval that includes the
selection, then one line counting what is undecided and not resolved; linked to the sweep's
own tables. The equal-error comparisons of one pair at several levels make one line (the
level with the narrowest lead). Lines stay within the front page's width."""

import csv

from smcstudy.study import drive_answer

WIDTH = 120  # README's longest line (fmu-tests/test_docs.py)


def _rows(folder, name):
    path = folder / name
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(f) if r["set"] == "all"]


def resolved_lines(folder):
    """[(what, its ratio (low-high))] of the resolved tests, the law ahead first."""
    pairs = {}
    for r in _rows(folder, "comparison.csv"):
        if r["verdict"] != "resolved":
            continue
        ahead = r["less_chattering"]
        other = r["law_b"] if ahead == r["law_a"] else r["law_a"]
        ratio, lo, hi = float(r["median_ratio"]), float(r["sel_ci_low"]), float(r["sel_ci_high"])
        if ahead == r["law_b"]:  # the file's ratio is A over B: turned to the law ahead over the other
            ratio, lo, hi = 1 / ratio, 1 / hi, 1 / lo
        key = (ahead, other)
        if key not in pairs or ratio > pairs[key][0]:
            pairs[key] = (ratio, lo, hi)
    out = [(f"{a} chatters less than {b} at equal error", v) for (a, b), v in sorted(pairs.items())]
    for r in _rows(folder, "dominance.csv"):
        if r["verdict"] == "resolved":
            v = (float(r["median_ratio"]), float(r["sel_ci_low"]), float(r["sel_ci_high"]))
            out.append((f"{r['law_a']} has less error and less chattering than {r['law_b']}", v))
    return out


def counts(folder):
    """(tests, undecided, not resolved) of the 'all' set."""
    rows = _rows(folder, "comparison.csv") + _rows(folder, "dominance.csv")
    return (len(rows), sum(r["verdict"] == "undecided" for r in rows),
            sum(r["verdict"] == "not resolved" for r in rows))


def rows(label, ref, folder):
    """One sweep's lines of the table."""
    head = f"[{label}][{ref}]"
    n, u, nr = counts(folder)
    out = []
    for what, (ratio, lo, hi) in resolved_lines(folder):
        out.append(f"| {head} | {what} | {ratio:.2g} ({lo:.2g}-{hi:.2g}) |")
        head = ""
    if out:
        rest = f"the other {u + nr}: {u} undecided, {nr} not resolved"
    elif n:
        rest = f"none resolved of {n} test{'s' if n > 1 else ''}: {u} undecided, {nr} not resolved"
    else:
        rest = untested(drive_answer.fronted(folder))
    return out + [f"| {head} | {rest} | |"]


def untested(fronts):
    """Why a sweep has no test, from the laws with a front."""
    if not fronts:
        return "no test: no law has a front (a point tracking on 95% of the plants)"
    if len(fronts) == 1:
        return f"no test: only {fronts[0]} has a front"
    return f"no test: no equal-error pair or dominance among {', '.join(fronts)}"


def block(cases):
    """cases: [(label, link name, sweep folder, its path from README)]. The block's lines."""
    out = ["| loop | resolved on the held-out plants | chattering ratio, ahead / other (95%) |", "|---|---|---|"]
    for label, ref, folder, _ in cases:
        out += rows(label, ref, folder)
    out += [""] + [f"[{ref}]: {path}/summary.md" for _, ref, _, path in cases]
    too_long = [x for x in out if len(x) > WIDTH]
    if too_long:
        raise ValueError(f"answer lines over {WIDTH} characters: {too_long}")
    return out
