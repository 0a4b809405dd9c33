"""The answer lines across the gain sweeps (study/drive_answer.py) on sweep folders written
here, whose sides are known, and on the committed results."""

import csv

from smcstudy.study import drive_answer, study

EQUAL = ["set", "law_a", "law_b", "median_ratio", "resolved"]
DOMINANCE = ["set", "law_a", "law_b", "error_ratio", "median_ratio", "resolved"]


def sweep(folder, equal=(), dominance=(), fronts=()):
    """A sweep folder with these held-out rows ((A, B, ratios..., resolved)) and front laws."""
    folder.mkdir()
    for name, head, rows in (("comparison.csv", EQUAL, equal), ("dominance.csv", DOMINANCE, dominance)):
        with open(folder / name, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(head)
            for r in rows:
                w.writerow(["all", *r])
            w.writerow(["design", "X", "Y"] + ["0.5"] * (len(head) - 4) + ["True"])  # another set: ignored
    with open(folder / "points.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["law", "on_front"])
        for law in fronts:
            w.writerow([law, "True"])
        w.writerow(["Other", "False"])
    return folder


def test_sides_at_equal_error_and_by_dominance(tmp_path):
    d = sweep(tmp_path / "d", equal=[("A", "B", "0.5", "True"), ("A", "B", "0.8", "False"),  # A ahead at both levels
                                     ("B", "C", "0.5", "False"), ("B", "C", "2.0", "False")],  # mixed: no side
              dominance=[("C", "A", "0.5", "1.5", "False"),  # less error, more chattering: no side
                         ("D", "B", "0.5", "0.5", "True"),  # D ahead
                         ("E", "D", "2.0", "3.0", "False")])  # both above 1: D ahead
    v = drive_answer.verdicts(d)
    assert v[("A", "B")][:2] == ("A", True)
    assert v[("B", "C")][0] is None and v[("A", "C")][0] is None
    assert v[("B", "D")][:2] == ("D", True) and v[("D", "E")][:2] == ("D", False)
    assert v[("D", "E")][3] == [1 / 3.0]  # D's chattering over E's
    assert set(drive_answer.leaders(v)) == {"D"}  # A is not ahead of C
    assert drive_answer.leaders(v)["D"][:2] == (2, 1)


def test_the_lines_name_leaders_fronts_and_flips(tmp_path):
    ideal = sweep(tmp_path / "ideal", equal=[("A", "B", "0.1", "True")], fronts=["A", "B"])
    flipped = sweep(tmp_path / "flipped", equal=[("A", "B", "3.0", "False")], fronts=["A", "B"])
    lone = sweep(tmp_path / "lone", fronts=["A"])
    none = sweep(tmp_path / "none")
    best, differs = drive_answer.lines([("case 1", flipped), ("case 2", lone), ("case 3", none)], ideal)
    assert best.startswith(drive_answer.HEADS[0]) and differs.startswith(drive_answer.HEADS[1])
    assert "case 1: B ahead in its one pair (0 resolved; chattering ratio 0.33-0.33)" in best
    assert "case 2: only A has a front, nothing to compare" in best
    assert "case 3: no law has a front" in best
    assert "A ahead in its one pair (1 resolved; chattering ratio 0.1-0.1)" in differs
    assert "ratio with the drive is" not in differs  # A is not ahead with the drive
    assert "A ahead of B in the ideal loop (resolved; chattering ratio 0.1-0.1), B ahead with the drive at " \
           "case 1." in differs
    same = sweep(tmp_path / "same", equal=[("A", "B", "0.2", "False")], fronts=["A", "B"])
    differs = drive_answer.lines([("c", same)], ideal)[1]
    assert "No pair tested in both changes side" in differs
    assert "Against the same law by the same test, the chattering ratio with the drive is 2 to 2 times the ideal " \
           "loop's for A." in differs
    # By another test (dominance with the drive, equal error in the ideal loop): not compared.
    other = sweep(tmp_path / "other", dominance=[("A", "B", "0.5", "0.2", "False")], fronts=["A", "B"])
    assert "times the ideal" not in drive_answer.lines([("c", other)], ideal)[1]


def test_the_summary_holds_the_answer_of_the_committed_sweeps():
    cases = [(study.drive_setting(h, a), study.RESULTS / study.drive_folder(h, a)) for h, a in study.DRIVE_CASES]
    lines = drive_answer.lines(cases, study.RESULTS / "sweep")
    text = (study.RESULTS / "summary.md").read_text()
    results_page = (study.RESULTS.parent / "docs" / "results.md").read_text()
    for line in lines:
        assert line in text.splitlines() and line in results_page.splitlines(), line[:80]


def test_readmes_answer_table_is_the_committed_sweeps():
    """README's answer table, made again from the committed sweeps, is the block to the byte
    (less its stamp), and every row fits the front page."""
    from smcstudy.reports import readme
    from smcstudy.study import answer
    args = study.sweep.parse([])
    drives = [study.sweep.parse(study.drive_sweep_options(args, h, a)) for h, a in study.DRIVE_CASES]
    block = readme.block("answer").splitlines()
    assert block[:-1] == answer.block(study.answer_cases(args, drives))


def test_the_readme_lines_give_one_resolved_verdict_a_line_and_count_the_rest(tmp_path):
    """answer.rows on a sweep folder with known verdicts: a pair resolved at two levels makes
    one line (the narrower lead, turned to the law ahead over the other), a dominance says
    'less error and less chattering' (never 'at equal error'), the rest is counted."""
    from smcstudy.study import answer
    d = tmp_path / "s"
    d.mkdir()
    head = ["set", "law_a", "law_b", "median_ratio", "sel_ci_low", "sel_ci_high", "verdict", "less_chattering"]
    rows = [["all", "A", "B", "4.0", "2.0", "8.0", "resolved", "B"],  # B ahead: 0.25 (0.125-0.5)
            ["all", "A", "B", "2.0", "1.6", "2.5", "resolved", "B"],  # the narrower lead: 0.5 (0.4-0.625)
            ["all", "A", "C", "0.5", "0.3", "1.2", "undecided", ""],
            ["all", "B", "C", "1.0", "0.5", "2.0", "not resolved", ""],
            ["design", "A", "C", "0.1", "0.05", "0.2", "resolved", "A"]]  # another set: not on the front page
    for name, extra in (("comparison.csv", rows), ("dominance.csv", [["all", "D", "A", "0.1", "0.05", "0.2", "resolved", ""]])):
        with open(d / name, "w", newline="") as f:
            w = csv.writer(f)
            w.writerow(head)
            w.writerows(extra)
    lines = answer.rows("loop", "s9", d)
    assert lines == ["| [loop][s9] | B chatters less than A at equal error | 0.5 (0.4-0.62) |",
                     "|  | D has less error and less chattering than A | 0.1 (0.05-0.2) |",
                     "|  | the other 2: 1 undecided, 1 not resolved | |"]
    empty = tmp_path / "e"
    empty.mkdir()
    assert answer.rows("loop", "s9", empty) == ["| [loop][s9] | no test: no law has a front (a point tracking on 95% "
                                                "of the plants) | |"]
    fronts = sweep(tmp_path / "f", fronts=["A", "B"])
    assert answer.rows("loop", "s9", fronts) == ["| [loop][s9] | no test: no equal-error pair or dominance among A, B | |"]
    assert answer.rows("loop", "s9", sweep(tmp_path / "one", fronts=["A"])) == ["| [loop][s9] | no test: only A has a front | |"]
