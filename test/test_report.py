"""The HTML report: figures saved as PNG and referenced, tables and text escaped."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np

from polywear_ros.programs.report import HtmlReport, new_figure


def test_report_writes_page_with_figure_and_table(tmp_path: Path) -> None:
    report = HtmlReport(tmp_path / "out", "Order spectrum <test>", "polywear test")
    report.section("Spectrum")
    figure = new_figure()
    axes = figure.add_subplot()
    orders = np.arange(1, 41)
    axes.bar(orders, 20 * np.log10(orders))
    png = report.figure(figure, "spectrum", "Order level, dB re 1 um")
    report.table(["order", "level (dB)"], [[19, 20.0], [8, 3.25]], caption="Orders")
    report.text("a < b & c")
    page = report.write().read_text()
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert 'src="spectrum.png"' in page
    assert "Order spectrum &lt;test&gt;" in page
    assert "a &lt; b &amp; c" in page
    assert "<td>19</td><td>20</td>" in page
    assert "<td>3.25</td>" in page


def test_axle_rotation_table_one_row_per_axle(tmp_path: Path) -> None:
    """The per-axle table: both wheels of an axle in one row, unknown radius with its reason."""
    from polywear_ros.programs.report import AXLE_ROTATION_HEADER, axle_rotation_rows

    def wheel(wid: str, r: float | None, src: str, reason: str | None = None) -> dict[str, Any]:
        return {
            "wheel_id": wid,
            "effective_radius_m": r,
            "effective_radius_std_m": None if r is None else 3.6e-5,
            "rotation_source": src,
            "distance_source": "sleeper passing",
            "speed_mps": 19.44,
            "speed_min_mps": 19.40,
            "speed_max_mps": 19.50,
            "rotation_reason": reason,
        }

    wheels = [
        wheel("2R", 0.60752, "encoder"),
        wheel("1L", 0.6062507, "search"),
        wheel("1R", 0.6062507, "search"),
        wheel("2L", 0.60752, "encoder"),
        wheel("3L", None, "prior", "no line stands out"),
        wheel("3R", None, "prior", "no line stands out"),
    ]
    rows = axle_rotation_rows(wheels, {1: 0.60625, 2: 0.6075, 4: 0.63})
    assert [r[0] for r in rows] == ["1", "2", "3"]
    assert rows[0][:7] == [
        "1",
        "1L 1R",
        "606.251 \u00b1 0.036",
        "search",
        "sleeper passing",
        "69.8-70.2",
        "",
    ]
    assert rows[0][7:] == ["606.250", "+0.0001"]
    assert rows[1][1] == "2R 2L"
    assert rows[1][3] == "encoder"
    assert rows[2][2] == "-"
    assert rows[2][6] == "no line stands out"
    assert rows[2][7:] == ["-", "-"]  # no truth for axle 3
    mixed = axle_rotation_rows([wheel("4L", 0.63, "encoder"), wheel("4R", None, "prior", "x")])
    assert mixed[0][3] == "encoder / prior"
    assert len(mixed[0]) == len(AXLE_ROTATION_HEADER)
    report = HtmlReport(tmp_path / "out", "axles")
    report.axle_rotation_table(wheels, {1: 0.60625})
    page = report.write().read_text(encoding="utf-8")
    assert "<th>effective radius mm (\u00b1 1 sigma)</th>" in page
    assert "<th>true mm</th><th>error %</th>" in page
    assert "<td>606.251 \u00b1 0.036</td><td>search</td><td>sleeper passing</td>" in page
    assert "<td>69.8-70.2</td>" in page


def test_demo_report_has_the_axle_table(tmp_path: Path) -> None:
    """The demo's page (cli/demo.py) shows the per-axle table of the offline analyze records."""
    import json

    from polywear_ros.cli.demo import _report, _Taps, _true_radii

    bag = tmp_path / "bag"
    bag.mkdir()
    (bag / "truth.json").write_text(json.dumps({"axles": {"1": {"effective_radius_m": 0.6}}}))
    record = {
        "wheel_id": "1L",
        "effective_radius_m": 0.6003,
        "effective_radius_std_m": 4e-5,
        "rotation_source": "encoder",
        "distance_source": "sleeper passing (calibrated before)",
        "speed_min_mps": 10.0,
        "speed_max_mps": 12.0,
        "rotation_reason": None,
    }
    page = _report(
        tmp_path / "out",
        ("1L",),
        _Taps(),
        [],
        true_profiles={},
        notes=[],
        subtitle="test",
        offline={"1L": record},
        true_radius_m=_true_radii(bag),
    ).read_text(encoding="utf-8")
    assert "Axles: rolling angle and effective radius" in page
    assert (
        "<td>1</td><td>1L</td><td>600.300 \u00b1 0.040</td><td>encoder</td>"
        "<td>sleeper passing (calibrated before)</td><td>36.0-43.2</td><td></td>"
        "<td>600.000</td><td>+0.0500</td>"
    ) in page
    assert _true_radii(tmp_path / "missing") is None
