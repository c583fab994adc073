"""The registry of seed results: what the seed says, what we compute, and why they differ.

An :class:`Entry` is one seed table, figure or statement: its reference (table/figure/section;
the seed text, ``/work/shared/reference/000_db6cdff8b5e9f8e9.txt``, has no page numbers, so the
line of that file is given instead), the seed's values with the quoted source line
(:class:`SeedValue`), how ours is computed (a function of ``full: bool`` calling the library)
and the models it needs. :func:`run_entries` runs the chosen entries and turns each into
:class:`Row` s (ours and the seed's side by side, the difference, the reason), notes and
figures. An entry whose models do not exist yet (:attr:`Entry.requires`) is not run: each of
its rows carries the stated reason (which model is missing), and once a model of that name is
registered with :func:`polywear_ros.physics.dynamics.model_names` the entry runs (the hook).
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from polywear_ros.core.errors import InputError

__all__ = [
    "SEED_TEXT",
    "Entry",
    "EntryResult",
    "Figure",
    "Outcome",
    "Requirement",
    "Row",
    "SeedValue",
    "missing_models",
    "registered_model",
    "run_entries",
    "select_entries",
]

SEED_TEXT = Path("/work/shared/reference/000_db6cdff8b5e9f8e9.txt")
"""The seed dissertation's text (line numbers of :class:`SeedValue` refer to it)."""


@dataclass(frozen=True)
class SeedValue:
    """One value the seed gives, with its source.

    Attributes:
        key: Short key the entry's computation fills (unique within the entry).
        quantity: What it is, in words.
        unit: Unit of ``value`` ("-" if none).
        value: The seed's number (None for a statement without a number, e.g. "only order 8").
        text: The seed's value as written (e.g. ``"59 Hz"``, ``"order 8 only"``).
        line: Line of :data:`SEED_TEXT` that holds it.
        quote: A verbatim excerpt of that line (checked by the tests).
    """

    key: str
    quantity: str
    unit: str
    value: float | None
    text: str
    line: int
    quote: str


@dataclass(frozen=True)
class Row:
    """One line of the page: the seed's value and ours.

    Attributes:
        entry: Entry name.
        quantity: What it is.
        unit: Unit.
        seed_text: The seed's value as written.
        seed_value: The seed's number (None if none).
        ours: Our number (None if not computed: then ``reason`` says why).
        ours_text: Ours as shown (with uncertainty or a qualitative result).
        difference: ours - seed (None if either is missing).
        relative: (ours - seed) / seed (None if either is missing or seed is 0).
        reason: Why they differ (a docs/decisions.md entry) or why ours is missing.
        source: Seed reference and line.
    """

    entry: str
    quantity: str
    unit: str
    seed_text: str
    seed_value: float | None
    ours: float | None
    ours_text: str
    difference: float | None
    relative: float | None
    reason: str
    source: str

    @property
    def complete(self) -> bool:
        """True if the row has a number of ours, or a stated reason."""
        has_number = self.ours is not None and math.isfinite(self.ours)
        return has_number or bool(self.reason.strip())


@dataclass(frozen=True)
class Figure:
    """A figure to put on the page (drawn by :mod:`polywear_ros.programs.reproduce.page`).

    Attributes:
        name: File stem.
        caption: What it shows, with units.
        draw: Draws on a matplotlib figure (argument: the figure).
    """

    name: str
    caption: str
    draw: Callable[[Any], None]


@dataclass(frozen=True)
class Outcome:
    """What an entry's computation returns.

    Attributes:
        values: Ours per :attr:`SeedValue.key` (a number, or None with a reason in
            ``reasons``).
        texts: Optional display text per key (e.g. ``"order 8, 9, 10"``).
        reasons: Per key, why ours differs or is missing (override the entry's reasons).
        notes: Paragraphs for the page (settings, sensitivity numbers).
        figures: Figures.
        tables: (caption, header, rows) tables (e.g. a sensitivity run).
    """

    values: dict[str, float | None]
    texts: dict[str, str] = field(default_factory=dict)
    reasons: dict[str, str] = field(default_factory=dict)
    notes: tuple[str, ...] = ()
    figures: tuple[Figure, ...] = ()
    tables: tuple[tuple[str, tuple[str, ...], tuple[tuple[Any, ...], ...]], ...] = ()


@dataclass(frozen=True)
class Requirement:
    """A model (or model feature) an entry needs.

    Attributes:
        name: Short name (e.g. ``"wheelset_imbalance"``).
        description: What is missing, in words (the stated reason on the page).
        available: True once the project has it (the hook: the entry then runs).
    """

    name: str
    description: str
    available: Callable[[], bool]


def registered_model(name: str) -> Callable[[], bool]:
    """A check that the dynamics registry has a model called ``name``.

    Args:
        name: Model name (``model:`` key of a parameter file).

    Returns:
        The check.
    """

    def check() -> bool:
        from polywear_ros.physics.dynamics import model_names  # noqa: PLC0415 - numba on demand

        return name in model_names()

    return check


@dataclass(frozen=True)
class Entry:
    """One seed result.

    Attributes:
        name: Short name (``--only NAME``).
        title: Title on the page.
        reference: Seed table/figure/section.
        seed_values: The seed's values.
        method: How ours is computed (one paragraph).
        short: What the short (CI) version runs.
        full: What ``--full`` runs and its expected time on this 2-core machine.
        compute: ``compute(full)`` -> :class:`Outcome`; None if nothing can be computed.
        reasons: Default reason per key (docs/decisions.md entries).
        requires: What the entry needs that may not exist yet; a missing one makes every
            row a stated reason.
    """

    name: str
    title: str
    reference: str
    seed_values: tuple[SeedValue, ...]
    method: str
    short: str
    full: str
    compute: Callable[[bool], Outcome] | None
    reasons: dict[str, str] = field(default_factory=dict)
    requires: tuple[Requirement, ...] = ()

    def __post_init__(self) -> None:
        if self.compute is None and not self.requires:
            raise InputError(f"entry {self.name}: requires", (), "the missing models' names")
        keys = [v.key for v in self.seed_values]
        if len(set(keys)) != len(keys) or not keys:
            raise InputError(f"entry {self.name}: seed_values", keys, "unique keys, one or more")


@dataclass(frozen=True)
class EntryResult:
    """An entry after its run.

    Attributes:
        entry: The entry.
        rows: One row per seed value.
        outcome: The computation's outcome (None if not run).
        seconds: Wall time of the computation (s).
        full: Whether the full version ran.
    """

    entry: Entry
    rows: tuple[Row, ...]
    outcome: Outcome | None
    seconds: float
    full: bool


def missing_models(entry: Entry) -> list[Requirement]:
    """The requirements of ``entry`` that the project does not meet yet.

    Args:
        entry: The entry.

    Returns:
        The missing requirements (empty: the entry can run).
    """
    return [r for r in entry.requires if not r.available()]


def select_entries(entries: Sequence[Entry], only: str | None = None) -> list[Entry]:
    """The entries to run: all, or the one named ``only``.

    Args:
        entries: The registry.
        only: An entry name, or None for all.

    Returns:
        The entries.

    Raises:
        InputError: ``only`` names no entry.
    """
    if only is None:
        return list(entries)
    chosen = [e for e in entries if e.name == only]
    if not chosen:
        names = ", ".join(e.name for e in entries)
        raise InputError("--only", only, f"an entry name among {names}")
    return chosen


def _row(
    entry: Entry, value: SeedValue, outcome: Outcome | None, missing: Sequence[Requirement]
) -> Row:
    source = f"{entry.reference}; seed text line {value.line}"
    if missing:
        reason = "; ".join(f"{m.description} ({m.name})" for m in missing)
        return Row(
            entry.name,
            value.quantity,
            value.unit,
            value.text,
            value.value,
            None,
            "not computed",
            None,
            None,
            f"not computed: needs {reason}",
            source,
        )
    assert outcome is not None
    ours = outcome.values.get(value.key)
    if ours is not None and not math.isfinite(ours):
        ours = None
    reason = outcome.reasons.get(value.key, entry.reasons.get(value.key, ""))
    if ours is None and not reason:
        reason = "not computed by this version of the entry"
    text = outcome.texts.get(value.key, "-" if ours is None else f"{ours:.4g}")
    diff = rel = None
    if ours is not None and value.value is not None:
        diff = ours - value.value
        rel = diff / value.value if value.value != 0 else None
    return Row(
        entry.name,
        value.quantity,
        value.unit,
        value.text,
        value.value,
        ours,
        text,
        diff,
        rel,
        reason,
        source,
    )


def run_entries(
    entries: Sequence[Entry],
    *,
    full: bool = False,
    log: Callable[[str], None] | None = None,
) -> list[EntryResult]:
    """Run the entries (short or full versions) and build their rows.

    Args:
        entries: The entries to run.
        full: Run the seed-scale versions.
        log: Called with one line per entry (name, time).

    Returns:
        One :class:`EntryResult` per entry, in order.
    """
    results = []
    for entry in entries:
        missing = missing_models(entry)
        if entry.compute is None and not missing:
            missing = [  # met, but nothing computes it yet
                Requirement(
                    r.name, f"a computation in this entry once {r.description} exists", r.available
                )
                for r in entry.requires
            ]
        outcome = None
        start = time.perf_counter()
        if entry.compute is not None and not missing:
            outcome = entry.compute(full)
        seconds = time.perf_counter() - start
        rows = tuple(_row(entry, v, outcome, missing) for v in entry.seed_values)
        results.append(EntryResult(entry, rows, outcome, seconds, full))
        if log is not None:
            state = (
                "computed" if outcome is not None else "needs " + ", ".join(m.name for m in missing)
            )
            log(f"{entry.name}: {state} ({seconds:.1f} s)")
    return results
