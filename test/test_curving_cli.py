"""``polywear curving``: the seed 5.4.3 study as CSV, figures and index.html."""

from __future__ import annotations

import csv
from pathlib import Path

import pytest

from polywear_ros.cli.main import main


def test_polywear_curving_writes_indices_figures_and_page(
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    out = tmp_path / "curving"
    assert main(["curving", "--out", str(out), "--no-oor"]) == 0
    printed = capsys.readouterr().out
    assert "without OOR" in printed
    assert "contact lost no" in printed
    for name in (
        "index.html",
        "summary.csv",
        "samples_without_OOR.csv",
        "y_sum.png",
        "y_over_q.png",
        "load_reduction.png",
        "vertical_force.png",
        "cab_lateral.png",
        "cab_vertical.png",
    ):
        assert (out / name).is_file(), name
    with (out / "summary.csv").open(encoding="utf-8") as fh:
        rows = {r["index"]: r for r in csv.DictReader(fh)}
    assert float(rows["y_over_q_outer_max_2m"]["without_OOR"]) < 0.8
    assert float(rows["load_reduction_inner_max_2m"]["without_OOR"]) < 0.6
    assert float(rows["y_over_q_outer_max"]["limit"]) == 0.8
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "Table 5-2" in page
    assert "y_over_q.png" in page
