"""Every CSV file in results/ is valid CSV: pandas reads it, and the csv module finds on
every line exactly the header's number of fields."""

import csv

import pandas as pd
import pytest

from smcstudy.core import cosim

FILES = sorted((cosim.ROOT / "results").rglob("*.csv"))


def test_there_are_result_csv_files():
    names = {f.name for f in FILES}
    assert {"metrics.csv", "runs.csv", "points.csv", "comparison.csv", "rounds.csv"} <= names, names


@pytest.mark.parametrize("path", FILES, ids=[str(f.relative_to(cosim.ROOT)) for f in FILES])
def test_a_results_csv_reads_back(path):
    frame = pd.read_csv(path)
    with open(path, newline="") as f:
        rows = list(csv.reader(f, strict=True))
    header = rows[0]
    bad = [i for i, r in enumerate(rows[1:], 2) if len(r) != len(header)]
    assert not bad, f"{path}: lines {bad[:5]} do not have the header's {len(header)} fields"
    assert list(frame.columns) == header and len(frame) == len(rows) - 1
