"""Which law attenuates chattering best with the drive, and where the ideal loop's answer
differs: read from the gain sweeps' held-out evaluations (comparison.csv at equal error,
dominance.csv where fronts share no error level; the 'all' set), not written by hand.

A law is ahead of another in a sweep when every tested row of the pair says so: at equal
error the smaller median chattering ratio, by dominance both median ratios (error and
chattering) below 1. A row without a test (a point at the floor, or a pair not at equal error
on the held-out plants) sides with no law. 'Resolved' is the sweep's own verdict (its Holm p
and definedness with their Monte-Carlo errors, docs/sweep.md)."""

import csv

# The openings of this module's lines: the README's front page picks them (summary.front_page).
HEADS = ("- **Best at equal error with the drive.**", "- **Where the ideal loop's answer differs.**")


def _rows(folder, name):
    path = folder / name
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return [r for r in csv.DictReader(f) if r["set"] == "all" and tested(r)]


def tested(row):
    """A row with a test: not at the floor and at equal error on the held-out plants (a row
    without a p has no ratio to side with; rows of files without the column all count)."""
    p = row.get("p")
    return p is None or (p not in ("", "nan") and float(p) == float(p))


def _side(row, dominance):
    """The law ahead in one row, or None (mixed, or a ratio of exactly 1)."""
    a, b = row["law_a"], row["law_b"]
    ratios = [float(row["error_ratio"]), float(row["median_ratio"])] if dominance else [float(row["median_ratio"])]
    if all(r < 1 for r in ratios):
        return a
    if all(r > 1 for r in ratios):
        return b
    return None


def verdicts(folder):
    """{(law, law) sorted: (the law ahead or None, resolved, kind, [chattering ratios ahead/behind])}."""
    out = {}
    for name, dominance in (("comparison.csv", False), ("dominance.csv", True)):
        for row in _rows(folder, name):
            pair = tuple(sorted((row["law_a"], row["law_b"])))
            side = _side(row, dominance)
            ratio = float(row["median_ratio"])
            ahead_ratio = 1 / ratio if side == row["law_b"] else ratio  # B ahead: ratio > 1
            prev = out.get(pair)
            if prev is None:
                out[pair] = (side, row["resolved"] == "True", name.split(".")[0], [ahead_ratio])
            else:
                same = prev[0] if prev[0] == side else None
                out[pair] = (same, prev[1] or row["resolved"] == "True", prev[2], prev[3] + [ahead_ratio])
    return out


def fronted(folder):
    """The laws with a front in the sweep (a gain point tracked on 95% of the selection plants)."""
    path = folder / "points.csv"
    if not path.exists():
        return []
    with open(path, newline="") as f:
        return sorted({r["law"] for r in csv.DictReader(f) if r["on_front"] == "True"})


def leaders(v):
    """Laws ahead in every pair they are tested in: {law: (pairs, resolved ones, its
    chattering ratios against the others)}."""
    laws = {law for pair in v for law in pair}
    out = {}
    for law in sorted(laws):
        mine = [x for pair, x in v.items() if law in pair]
        if all(x[0] == law for x in mine):
            out[law] = (len(mine), sum(x[1] for x in mine), [r for x in mine for r in x[3]])
    return out


def _pairs(n):
    return "its one pair" if n == 1 else f"all {n} of its pairs"


def _led(lead):
    return "; ".join(f"{law} ahead in {_pairs(n)} ({k} resolved; chattering ratio "
                     f"{min(r):.2g}-{max(r):.2g})" for law, (n, k, r) in lead.items()) \
        or "no law ahead in all its pairs"


def _case(setting, folder):
    v, front = verdicts(folder), fronted(folder)
    if not front:
        return f"{setting}: no law has a front (no gain point tracked on 95% of the plants)"
    if not v:
        return f"{setting}: only {', '.join(front)} {'has a front' if len(front) == 1 else 'have fronts'}, nothing to compare"
    return f"{setting}: {_led(leaders(v))}"


def _flips(ideal, drives):
    out = []
    for pair, (side, resolved, _, ratios) in sorted(ideal.items()):
        if side is None:
            continue
        where = [s for s, v in drives if pair in v and v[pair][0] not in (None, side)]
        if where:
            other = pair[1] if side == pair[0] else pair[0]
            out.append(f"{side} ahead of {other} in the ideal loop ({'resolved' if resolved else 'not resolved'}; "
                       f"chattering ratio {min(ratios):.2g}-{max(ratios):.2g}), {other} ahead with the drive at "
                       + "; ".join(where))
    return out


def _factors(ideal, drives):
    """Per law ahead of another in the ideal loop and with the drive, by the same test (equal
    error, or dominance): its chattering ratio against that law with the drive over the
    ideal loop's, over every such pair and drive sweep."""
    out = {}
    for pair, (side, _, kind, ratios) in ideal.items():
        for _, v in drives:
            if side is not None and pair in v and v[pair][0] == side and v[pair][2] == kind:
                out.setdefault(side, []).extend(d / i for d in v[pair][3] for i in ratios)
    if not out:
        return ""
    return " Against the same law by the same test, the chattering ratio with the drive is " + ", ".join(
        f"{min(f):.2g} to {max(f):.2g} times the ideal loop's for {law}" for law, f in sorted(out.items())) + "."


def lines(cases, ideal_folder):
    """cases: [(the drive's setting as a phrase, its sweep folder)]; ideal_folder: the ideal
    loop's sweep. The summary's (and README's) answer lines."""
    drives = [(s, verdicts(f)) for s, f in cases]
    ideal = verdicts(ideal_folder)
    best = HEADS[0] + " Per drive sweep, the laws ahead of every law they were tested against on the held-out " \
        "plants (smaller median chattering at equal error, or smaller median error and chattering where fronts " \
        "share no level): " + " | ".join(_case(s, f) for s, f in cases) + "."
    ideal_said = _led(leaders(ideal))
    flips = _flips(ideal, drives)
    differs = HEADS[1] + f" The ideal loop's sweep (`results/sweep/`): {ideal_said}.{_factors(ideal, drives)} " \
        + ("Pairs whose side changes with the drive: " + " | ".join(flips) + "." if flips
           else "No pair tested in both changes side with the drive.")
    return [best, differs]
