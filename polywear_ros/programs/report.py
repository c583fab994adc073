"""Results as files: matplotlib figures (PNG) and one self-contained HTML page that shows them.

Engineers would rather look at an order spectrum than read one: every command that produces
results writes its data (CSV/NPZ/JSON, by the caller) and, through :class:`HtmlReport`, the
figures and tables on one page. The page refers to the PNG files beside it by relative path, so
the output folder can be copied or archived as a whole.

:meth:`HtmlReport.axle_rotation_table` adds the monitoring pipeline's per-axle view (the rolling
angle's and the distance's sources, the effective rolling radius +- 1 sigma and the window's
speed range) from the per-wheel records of ``polywear analyze --json``
(:func:`axle_rotation_rows`).
"""

from __future__ import annotations

import datetime as dt
import html
import math
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["AXLE_ROTATION_HEADER", "HtmlReport", "axle_rotation_rows", "new_figure"]

#: Columns of :func:`axle_rotation_rows` (without the truth columns).
AXLE_ROTATION_HEADER = (
    "axle",
    "wheels",
    "effective radius mm (\u00b1 1 sigma)",
    "rotation source",
    "distance source",
    "speed km/h (min-max)",
    "note",
)
_AXLE_RE = re.compile(r"^(\d+)[LR]$")


def _finite(x: Any) -> float | None:
    return float(x) if isinstance(x, int | float) and math.isfinite(x) else None


def _one(values: Sequence[Any]) -> str:
    """The value shared by an axle's wheels, or all of them joined by " / " if they differ."""
    texts = list(dict.fromkeys("-" if v is None or v == "" else str(v) for v in values))
    return " / ".join(texts)


def axle_rotation_rows(
    wheels: Sequence[Mapping[str, Any]], true_radius_m: Mapping[int, float] | None = None
) -> list[list[str]]:
    """One row per axle from per-wheel records of ``polywear analyze --json``.

    The wheels ``<N>L``/``<N>R`` of axle N share its rolling angle, so they share one row (a
    value that differs between them is shown as ``left / right``); any other wheel id is a row
    of its own.

    Args:
        wheels: Records with ``wheel_id``, ``effective_radius_m``, ``effective_radius_std_m``
            (m, None unknown), ``rotation_source``, ``distance_source``, ``speed_min_mps``,
            ``speed_max_mps`` (m/s) and ``rotation_reason``.
        true_radius_m: Optional axle -> the true effective radius, m (a generated bag's
            truth): adds the columns "true mm" and "error %".

    Returns:
        Rows of text: the columns of :data:`AXLE_ROTATION_HEADER` (radius in mm with 3
        decimals, ``\u00b1`` its 1-sigma with 3, speeds in km/h with 1; "-" unknown; the note is the
        reason an effective radius is unknown), then the truth columns when given.
    """
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for w in wheels:
        wid = str(w.get("wheel_id", ""))
        m = _AXLE_RE.match(wid)
        groups.setdefault(m.group(1) if m else wid, []).append(w)
    rows = []
    for axle in sorted(groups, key=lambda a: (not a.isdigit(), int(a) if a.isdigit() else 0, a)):
        ws = groups[axle]
        radii: list[str | None] = []
        for w in ws:
            r, sd = _finite(w.get("effective_radius_m")), _finite(w.get("effective_radius_std_m"))
            if r is None:
                radii.append(None)
            else:
                radii.append(f"{r * 1e3:.3f}" + ("" if sd is None else f" \u00b1 {sd * 1e3:.3f}"))
        speeds: list[str | None] = []
        for w in ws:
            lo, hi = _finite(w.get("speed_min_mps")), _finite(w.get("speed_max_mps"))
            speeds.append(None if lo is None or hi is None else f"{lo * 3.6:.1f}-{hi * 3.6:.1f}")
        reasons = [w.get("rotation_reason") for w in ws]
        row = [
            axle,
            " ".join(str(w.get("wheel_id", "")) for w in ws),
            _one(radii),
            _one([w.get("rotation_source") for w in ws]),
            _one([w.get("distance_source") for w in ws]),
            _one(speeds),
            _one(reasons) if any(reasons) else "",
        ]
        if true_radius_m is not None:
            truth = true_radius_m.get(int(axle)) if axle.isdigit() else None
            est = [_finite(w.get("effective_radius_m")) for w in ws]
            known = [r for r in est if r is not None]
            if truth is None:
                row += ["-", "-"]
            else:
                err = "-" if not known else f"{(known[0] / truth - 1.0) * 100:+.4f}"
                row += [f"{truth * 1e3:.3f}", err]
        rows.append(row)
    return rows


def new_figure(width_in: float = 8.0, height_in: float = 4.5, **kwargs: Any) -> Figure:
    """A matplotlib figure on the non-interactive Agg canvas (no display needed).

    Args:
        width_in: Width, inches.
        height_in: Height, inches.
        **kwargs: Passed to :class:`matplotlib.figure.Figure`.

    Returns:
        The figure (draw on ``fig.add_subplot(...)``).
    """
    figure = Figure(figsize=(width_in, height_in), layout="constrained", **kwargs)
    FigureCanvasAgg(figure)
    return figure


@dataclass
class _Section:
    title: str
    parts: list[str] = field(default_factory=list)


class HtmlReport:
    """Collects figures, tables and text into ``<folder>/index.html``.

    Args:
        folder: Output folder (created); figures are written into it as PNG.
        title: Page title.
        subtitle: A line under the title (e.g. the command and its inputs).
    """

    def __init__(self, folder: str | Path, title: str, subtitle: str = "") -> None:
        self.folder = Path(folder)
        self.folder.mkdir(parents=True, exist_ok=True)
        self.title = title
        self.subtitle = subtitle
        self._sections: list[_Section] = []

    def section(self, title: str) -> None:
        """Start a new section with a heading."""
        self._sections.append(_Section(title))

    def _current(self) -> _Section:
        if not self._sections:
            self.section("Results")
        return self._sections[-1]

    def text(self, paragraph: str) -> None:
        """Add a paragraph (plain text, escaped)."""
        self._current().parts.append(f"<p>{html.escape(paragraph)}</p>")

    def figure(self, figure: Figure, name: str, caption: str, dpi: int = 110) -> Path:
        """Save a figure as ``<name>.png`` and show it with a caption.

        Args:
            figure: The matplotlib figure.
            name: File stem (letters, digits, ``_``, ``-``).
            caption: What the figure shows, with units.
            dpi: Resolution of the PNG.

        Returns:
            The PNG path.
        """
        path = self.folder / f"{name}.png"
        figure.savefig(path, dpi=dpi)
        self._current().parts.append(
            f'<figure><img src="{html.escape(path.name)}" alt="{html.escape(caption)}">'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>"
        )
        return path

    def table(
        self, header: Sequence[str], rows: Sequence[Sequence[Any]], caption: str = ""
    ) -> None:
        """Add a table (cells formatted with ``str``; floats with 4 significant digits)."""

        def cell(value: Any) -> str:
            text = f"{value:.4g}" if isinstance(value, float) else str(value)
            return html.escape(text)

        head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
        body = "".join(
            "<tr>" + "".join(f"<td>{cell(v)}</td>" for v in row) + "</tr>" for row in rows
        )
        cap = f"<caption>{html.escape(caption)}</caption>" if caption else ""
        self._current().parts.append(
            f"<table>{cap}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"
        )

    def axle_rotation_table(
        self,
        wheels: Sequence[Mapping[str, Any]],
        true_radius_m: Mapping[int, float] | None = None,
        caption: str = "Per axle: effective rolling radius (distance / angle) \u00b1 1 sigma, "
        "where the rolling angle and the distance came from, and the window's speed range",
    ) -> None:
        """Add the per-axle table of :func:`axle_rotation_rows`.

        Args:
            wheels: Per-wheel records of ``polywear analyze --json``.
            true_radius_m: Optional axle -> true effective radius, m (adds "true mm", "error
                %").
            caption: Table caption.
        """
        header = list(AXLE_ROTATION_HEADER)
        if true_radius_m is not None:
            header += ["true mm", "error %"]
        self.table(header, axle_rotation_rows(wheels, true_radius_m), caption)

    def links(self, files: Sequence[str | Path], caption: str = "Data files") -> None:
        """List data files (relative to the report folder) as links."""
        items = "".join(
            f'<li><a href="{html.escape(str(Path(f).name))}">{html.escape(str(Path(f).name))}'
            "</a></li>"
            for f in files
        )
        self._current().parts.append(f"<p>{html.escape(caption)}:</p><ul>{items}</ul>")

    def write(self) -> Path:
        """Write ``index.html`` and return its path."""
        stamp = dt.datetime.now(dt.UTC).strftime("%Y-%m-%d %H:%M UTC")
        sections = "".join(
            f"<section><h2>{html.escape(s.title)}</h2>{''.join(s.parts)}</section>"
            for s in self._sections
        )
        page = (
            '<!DOCTYPE html><html lang="en"><head><meta charset="utf-8">'
            f"<title>{html.escape(self.title)}</title><style>"
            "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222}"
            "figure{margin:1em 0}img{max-width:100%;border:1px solid #ddd}"
            "figcaption{font-size:90%;color:#555}table{border-collapse:collapse;margin:1em 0}"
            "td,th{border:1px solid #ccc;padding:3px 8px;text-align:right}"
            "th{background:#f3f3f3}caption{text-align:left;font-weight:bold}"
            "</style></head><body>"
            f"<h1>{html.escape(self.title)}</h1><p>{html.escape(self.subtitle)}</p>"
            f"{sections}<hr><p><small>polywear_ros, written {stamp}</small></p></body></html>"
        )
        path = self.folder / "index.html"
        path.write_text(page, encoding="utf-8")
        return path
