"""Results as files: matplotlib figures (PNG) and one self-contained HTML page that shows them.

Engineers would rather look at an order spectrum than read one: every command that produces
results writes its data (CSV/NPZ/JSON, by the caller) and, through :class:`HtmlReport`, the
figures and tables on one page. The page refers to the PNG files beside it by relative path, so
the output folder can be copied or archived as a whole.
"""

from __future__ import annotations

import datetime as dt
import html
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

__all__ = ["HtmlReport", "new_figure"]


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
