"""Progress bars of the long runs (prediction iterations, demo-bag simulation, sweeps).

One tqdm configuration for every program: on stderr, gone when finished, and shown by default
only when stderr is a terminal, so that logs, CI output and piped JSON stay clean.
"""

from __future__ import annotations

import sys
from typing import Any

__all__ = ["progress_bar"]


def progress_bar(
    total: float, *, enabled: bool | None, desc: str, unit: str, unit_text: str | None = None
) -> Any:
    """A tqdm bar on stderr counting ``unit`` up to ``total``.

    Args:
        total: Count at the end (revolutions, iterations, simulated seconds, tasks).
        enabled: Show it; None shows it only when stderr is a terminal.
        desc: Text in front of the bar.
        unit: tqdm's unit (rates are shown per unit).
        unit_text: The word after ``n/total`` (default ``unit``), e.g. "s simulated".

    Returns:
        The tqdm bar (``update``, ``close``; a context manager).
    """
    from tqdm import tqdm  # noqa: PLC0415 - imported only while a long run starts

    disable = (not sys.stderr.isatty()) if enabled is None else not enabled
    text = unit if unit_text is None else unit_text
    return tqdm(
        total=total,
        desc=desc,
        unit=unit,
        file=sys.stderr,
        disable=disable,
        leave=False,
        bar_format="{l_bar}{bar}| {n:.0f}/{total:.0f} " + text + " [{elapsed}<{remaining}]",
    )
