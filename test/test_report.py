"""The HTML report: figures saved as PNG and referenced, tables and text escaped."""

from __future__ import annotations

from pathlib import Path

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
