"""README's "The answer": one short line per gain sweep, read from its held-out evaluations
(drive_answer.verdicts): the law ahead of every law it meets there, how many of those pairs
resolve, and its closest pair's chattering ratio with the 95% interval that includes the
selection, linked to the sweep's own tables. Lines stay within the front page's width."""

import csv

from smcstudy.study import drive_answer

WIDTH = 120  # README's longest line (fmu-tests/test_docs.py)


def _closest(folder, law):
    """The row of `law`'s pairs with its largest chattering ratio (its narrowest lead), as
    (other law, ratio, low, high) with the ratio taken as `law` over the other."""
    best = None
    for name in ("comparison.csv", "dominance.csv"):
        path = folder / name
        if not path.exists():
            continue
        with open(path, newline="") as f:
            for r in csv.DictReader(f):
                if r["set"] != "all" or law not in (r["law_a"], r["law_b"]):
                    continue
                ratio, lo, hi = float(r["median_ratio"]), float(r["sel_ci_low"]), float(r["sel_ci_high"])
                other = r["law_b"] if r["law_a"] == law else r["law_a"]
                if r["law_b"] == law:  # the file's ratio is the other law's over this one
                    ratio, lo, hi = 1 / ratio, 1 / hi, 1 / lo
                if best is None or ratio > best[1]:
                    best = (other, ratio, lo, hi)
    return best


def row(label, ref, folder):
    """One sweep's verdict as a table row, at most WIDTH characters."""
    v, front = drive_answer.verdicts(folder), drive_answer.fronted(folder)
    head = f"| [{label}][{ref}] | "
    if not front:
        return head + "none: no gain scored on every plant | | | |"
    lead = drive_answer.leaders(v)
    if not lead:
        what = f"none: only {', '.join(front)} scored on every plant" if not v else "none"
        return head + what + " | | | |"
    law, (n, k, _) = max(lead.items(), key=lambda item: (item[1][0], item[1][1]))
    other, ratio, lo, hi = _closest(folder, law)
    return head + f"{law} | {k} of {n} | {other} | {ratio:.2g} ({lo:.2g}-{hi:.2g}) |"


def block(cases):
    """cases: [(label, link name, sweep folder, its path from README)]. The block's lines."""
    out = ["| loop | ahead of every law it meets | resolved | closest | its chattering ratio (95%) |",
           "|---|---|---|---|---|"]
    out += [row(label, ref, folder) for label, ref, folder, _ in cases]
    out += [""] + [f"[{ref}]: {path}/summary.md" for _, ref, _, path in cases]
    too_long = [x for x in out if len(x) > WIDTH]
    if too_long:
        raise ValueError(f"answer lines over {WIDTH} characters: {too_long}")
    return out
