"""The reproduce page: one self-contained ``index.html`` with the rows, notes and PNG figures.

:func:`reproduce` runs the entries (:mod:`polywear_ros.programs.reproduce.entries`) and writes
the page with :class:`polywear_ros.programs.report.HtmlReport` (relative PNG paths, inline CSS,
no external assets) plus ``rows.json`` with every row.
"""

from __future__ import annotations

import json
import sys
from collections.abc import Callable, Sequence
from dataclasses import asdict
from pathlib import Path

from polywear_ros.programs.report import HtmlReport, new_figure
from polywear_ros.programs.reproduce.registry import (
    Entry,
    EntryResult,
    Row,
    run_entries,
    select_entries,
)

__all__ = ["ROW_HEADER", "reproduce", "row_cells", "write_page"]

ROW_HEADER = ("quantity", "unit", "seed", "ours", "difference", "reason", "seed source")


def _difference(row: Row) -> str:
    if row.difference is None:
        return "-"
    rel = "" if row.relative is None else f" ({100 * row.relative:+.1f} %)"
    return f"{row.difference:+.4g}{rel}"


def row_cells(row: Row) -> list[str]:
    """The cells of one row on the page (in :data:`ROW_HEADER` order)."""
    return [
        row.quantity,
        row.unit,
        row.seed_text,
        row.ours_text,
        _difference(row),
        row.reason or "-",
        row.source,
    ]


def write_page(results: Sequence[EntryResult], folder: str | Path, subtitle: str = "") -> Path:
    """Write ``index.html``, the PNGs and ``rows.json`` into ``folder``.

    Args:
        results: The entries' results.
        folder: Output folder (created).
        subtitle: Line under the title.

    Returns:
        The path of ``index.html``.
    """
    report = HtmlReport(folder, "Seed results reproduced (polywear reproduce)", subtitle)
    report.section("Summary")
    summary = [
        [
            r.entry.name,
            r.entry.reference,
            "full" if r.full else "short",
            f"{r.seconds:.1f}",
            sum(row.ours is not None for row in r.rows),
            len(r.rows),
        ]
        for r in results
    ]
    report.table(
        ["entry", "seed reference", "version", "time s", "rows with a number", "rows"],
        summary,
        "Entries (a row without a number states its reason)",
    )
    records = []
    for r in results:
        e = r.entry
        report.section(f"{e.name}: {e.title}")
        report.text(f"Seed: {e.reference}. How ours is computed: {e.method}")
        report.text(f"Short version: {e.short}. Full version (--full): {e.full}.")
        report.table(list(ROW_HEADER), [row_cells(row) for row in r.rows])
        for value in e.seed_values:
            report.text(f"Seed text, line {value.line}: \u201c{value.quote}\u201d")
        if r.outcome is not None:
            for note in r.outcome.notes:
                report.text(note)
            for caption, header, rows in r.outcome.tables:
                report.table(list(header), [list(x) for x in rows], caption)
            for fig in r.outcome.figures:
                figure = new_figure(8.0, 4.5)
                fig.draw(figure)
                report.figure(figure, f"{e.name}__{fig.name}", fig.caption)
        records += [asdict(row) for row in r.rows]
    path = report.write()
    (Path(folder) / "rows.json").write_text(json.dumps(records, indent=1), encoding="utf-8")
    return path


def reproduce(
    folder: str | Path,
    *,
    only: str | None = None,
    full: bool = False,
    entries: Sequence[Entry] | None = None,
    log: Callable[[str], None] | None = None,
) -> tuple[Path, list[EntryResult]]:
    """Run the entries and write the page.

    Args:
        folder: Output folder.
        only: One entry name (None: all).
        full: Seed-scale versions.
        entries: The registry (default: every entry of ``entries.ENTRIES``).
        log: Progress lines (default: stderr).

    Returns:
        (``index.html``, the results).

    Raises:
        InputError: ``only`` names no entry.
    """
    if entries is None:
        from polywear_ros.programs.reproduce.entries import ENTRIES  # noqa: PLC0415

        entries = ENTRIES
    chosen = select_entries(entries, only)
    results = run_entries(chosen, full=full, log=log or (lambda s: print(s, file=sys.stderr)))
    version = "full (seed-scale)" if full else "short (CI)"
    names = only or "all entries"
    return write_page(results, folder, f"polywear reproduce: {names}, {version} versions"), results
