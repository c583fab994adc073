"""Figures and tables of the comparison against the reference spread (docs/decisions.md D41, D46).

:func:`reference_figure` draws, per channel, the measured band levels against the reference's
mean with its spread (mean +- k spread as a shaded band), one-third octave bands and order bands
in two panels, and in a third the order bands' track-class z and cross-channel z against the
decision rule's thresholds; it marks the bands the rule flags. :func:`reference_rows` gives the
per channel summary table, :func:`rule_text` the sentence that states the rule. Used by
``polywear compare --out`` and the demo's HTML report.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from polywear_ros.programs.monitoring.reference import (
    ORDER,
    RULE_CROSS_CHANNEL,
    ReferenceComparison,
)
from polywear_ros.programs.report import new_figure

__all__ = ["REFERENCE_HEADER", "reference_figure", "reference_rows", "rule_text"]

#: Columns of :func:`reference_rows`.
REFERENCE_HEADER = (
    "channel",
    "speed km/h",
    "reference km/h",
    "windows",
    "largest z (band)",
    "largest cross-channel z (band)",
    "bands flagged",
    "largest excess dB",
    "rule",
)


def rule_text(comparisons: Sequence[ReferenceComparison]) -> str:
    """One sentence stating the decision rule(s) the comparisons used (D46).

    Args:
        comparisons: The channels' comparisons.

    Returns:
        The sentence (empty for no comparisons).
    """
    parts = []
    cross = [c for c in comparisons if c.rule == RULE_CROSS_CHANNEL]
    if cross:
        c = cross[0]
        parts.append(
            f"A band of an axle box is flagged when its cross-channel z (the box's level minus "
            f"the median over the axle boxes, against the reference's same statistic) exceeds "
            f"{c.k_relative:g} or its track-class z exceeds {c.k_shared:g} (docs/decisions.md "
            f"D46; {len(cross)} channel(s))."
        )
    others = sorted({c.rule for c in comparisons if c.rule != RULE_CROSS_CHANNEL})
    for rule in others:
        n = sum(c.rule == rule for c in comparisons)
        k = next(c.k_sigma for c in comparisons if c.rule == rule)
        parts.append(f"Rule {rule or 'track-class'}: flagged when z > {k:g} ({n} channel(s)).")
    return " ".join(parts)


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
        zr = np.where(np.isfinite(c.z_relative), c.z_relative, -np.inf)
        jr = int(np.argmax(zr)) if zr.size else 0
        has_rel = bool(zr.size and np.isfinite(zr[jr]))
        above = [c.bands.label[i] for i in np.flatnonzero(c.above)]
        rows.append(
            [
                c.channel,
                f"{c.speed_mps * 3.6:.1f}",
                f"{c.reference_speed_mps * 3.6:.1f}",
                str(c.n_windows),
                f"{c.z[j]:.1f} ({c.bands.label[j]})" if z.size else "-",
                f"{c.z_relative[jr]:.1f} ({c.bands.label[jr]})" if has_rel else "-",
                ", ".join(above[:8]) + (f" (+{len(above) - 8})" if len(above) > 8 else "")
                if above
                else "none",
                f"{np.nanmax(c.excess_db):+.1f}" if c.excess_db.size else "-",
                c.rule or "track-class",
            ]
        )
    return rows


def reference_figure(comparisons: Sequence[ReferenceComparison]) -> Figure:
    """Measured band levels against the reference band with its spread, per channel.

    Args:
        comparisons: The channels' comparisons (one row of three panels each).

    Returns:
        The figure: left one-third octave bands over frequency, middle order bands over order;
        levels in dB re 1 m/s^2; the shaded band is mean +- k_sigma spread; right: the order
        bands' track-class z and cross-channel z with the rule's thresholds (dashed); red
        markers: bands the decision rule flags (D46).
    """
    n = max(1, len(comparisons))
    fig = new_figure(15.0, 2.2 * n + 0.6)
    axes = fig.subplots(n, 3, squeeze=False)
    for row, c in enumerate(comparisons):
        _z_panel(axes[row][2], c, first=row == 0, last=row == n - 1)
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
            ax.plot(x[up], c.measured_db[sel][up], "o", ms=5, color="C3", label="flagged")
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


def _z_panel(ax: Axes, c: ReferenceComparison, *, first: bool, last: bool) -> None:
    """The order bands' z and cross-channel z against the decision rule's thresholds."""
    order = np.array([k == ORDER for k in c.bands.kind])
    x = c.bands.number[order].astype(float)
    ax.plot(x, c.z[order], "o-", ms=2.5, lw=1.0, color="C0", label="track-class z")
    if c.z_relative.size and np.any(np.isfinite(c.z_relative[order])):
        ax.plot(x, c.z_relative[order], "s-", ms=2.5, lw=1.0, color="C1", label="cross-channel z")
    if c.rule == RULE_CROSS_CHANNEL and math.isfinite(c.k_relative):
        ax.axhline(c.k_relative, color="C1", ls="--", lw=0.8, label=f"k cross {c.k_relative:g}")
        ax.axhline(c.k_shared, color="C0", ls="--", lw=0.8, label=f"k track {c.k_shared:g}")
    else:
        ax.axhline(c.k_sigma, color="C0", ls="--", lw=0.8, label=f"k track {c.k_sigma:g}")
    up = c.above[order]
    ax.plot(x[up], c.z[order][up], "o", ms=5, color="C3", label="flagged")
    ax.grid(True, alpha=0.3)
    ax.set_ylabel("z")
    if last:
        ax.set_xlabel("order")
    ax.set_title(f"order bands' z, rule: {c.rule or 'track-class'}", fontsize=7)
    if first:
        ax.legend(fontsize=6, loc="upper right")
