"""Figures and tables of the comparison against the reference spread (docs/decisions.md D41).

:func:`reference_figure` draws, per channel, the measured band levels against the reference's
mean with its spread (mean +- k spread as a shaded band), one-third octave bands and order bands
in two panels, and marks the bands above the spread. :func:`reference_rows` gives the per
channel summary table. Used by ``polywear compare --out`` and the demo's HTML report.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from polywear_ros.programs.monitoring.reference import ORDER, ReferenceComparison
from polywear_ros.programs.report import new_figure

__all__ = ["REFERENCE_HEADER", "reference_figure", "reference_rows"]

#: Columns of :func:`reference_rows`.
REFERENCE_HEADER = (
    "channel",
    "speed km/h",
    "reference km/h",
    "windows",
    "largest z (band)",
    "bands above the spread",
    "largest excess dB",
)


def reference_rows(comparisons: Sequence[ReferenceComparison]) -> list[list[str]]:
    """One row per channel: the largest z and the bands above the spread (module docstring).

    Args:
        comparisons: The channels' comparisons.

    Returns:
        Rows of :data:`REFERENCE_HEADER`.
    """
    rows = []
    for c in comparisons:
        z = np.where(np.isfinite(c.z), c.z, -np.inf)
        j = int(np.argmax(z)) if z.size else 0
        above = [c.bands.label[i] for i in np.flatnonzero(c.above)]
        rows.append(
            [
                c.channel,
                f"{c.speed_mps * 3.6:.1f}",
                f"{c.reference_speed_mps * 3.6:.1f}",
                str(c.n_windows),
                f"{c.z[j]:.1f} ({c.bands.label[j]})" if z.size else "-",
                ", ".join(above[:8]) + (f" (+{len(above) - 8})" if len(above) > 8 else "")
                if above
                else "none",
                f"{np.nanmax(c.excess_db):+.1f}" if c.excess_db.size else "-",
            ]
        )
    return rows


def reference_figure(comparisons: Sequence[ReferenceComparison]) -> Figure:
    """Measured band levels against the reference band with its spread, per channel.

    Args:
        comparisons: The channels' comparisons (one row of two panels each).

    Returns:
        The figure: left one-third octave bands over frequency, right order bands over order;
        levels in dB re 1 m/s^2; the shaded band is mean +- k spread; red markers: bands
        above the spread.
    """
    n = max(1, len(comparisons))
    fig = new_figure(11.0, 2.2 * n + 0.6)
    axes = fig.subplots(n, 2, squeeze=False)
    for row, c in enumerate(comparisons):
        order = np.array([k == ORDER for k in c.bands.kind])
        for col, sel in enumerate((~order, order)):
            ax = axes[row][col]
            x = c.bands.centre_hz[sel] if col == 0 else c.bands.number[sel].astype(float)
            mean, spread = c.reference_mean_db[sel], c.reference_spread_db[sel]
            ax.fill_between(
                x,
                mean - c.k_sigma * spread,
                mean + c.k_sigma * spread,
                color="0.8",
                step="mid",
                label=f"reference mean \u00b1 {c.k_sigma:g} spread",
            )
            ax.step(x, mean, where="mid", color="0.4", lw=1.0, label="reference mean")
            ax.plot(x, c.measured_db[sel], "o-", ms=2.5, lw=1.0, color="C0", label="measured")
            up = c.above[sel]
            ax.plot(x[up], c.measured_db[sel][up], "o", ms=5, color="C3", label="above")
            if col == 0:
                ax.set_xscale("log")
                ax.set_ylabel(f"{c.channel}\ndB re 1 m/s\u00b2")
            if row == n - 1:
                ax.set_xlabel("one-third octave band centre, Hz" if col == 0 else "order")
            if row == 0:
                ax.set_title(
                    "one-third octave bands" if col == 0 else "order bands (measured speed)"
                )
                if col == 1:
                    ax.legend(fontsize=7, loc="upper right")
            ax.grid(True, alpha=0.3)
    return fig
