"""``polywear compare <measured bag> <simulated bag> [--json] [--out DIR]``: the offline comparison.

The measured bag's ``/polywear/axlebox/measured`` and the simulated bag's
``/polywear/axlebox/simulated`` (or, for a bag from the demo generator run with healthy wheels,
its ``/polywear/axlebox/measured``) AxleBoxAcceleration blocks are joined per channel. The
simulated record becomes the reference of
:func:`~polywear_ros.programs.monitoring.reference.reference_from_records`: the mean and spread of
its windows' band levels, per channel and band (one-third octave bands and the OOR order bands at
its speed; docs/decisions.md D41). The measured channels it shares are then compared together
with :func:`~polywear_ros.programs.monitoring.reference.compare_channels_with_reference`: the band
levels, the track-class z and the excess over the spread's upper edge, the cross-channel z
(``z_relative``) and the D46 decision (``above``; ``rule`` says which rule decided: with fewer
than 3 axle boxes shared, D41's ``z > k_sigma``). One recorded simulated run is one random
track, so its spread is the window-to-window scatter only; the monitor's simulated reference
(several tracks, the roughness and parameter range) is wider.

Output: a table per channel (or ``--json``: one JSON object), and with ``--out DIR`` the JSON
(``compare.json``) and an HTML page (``index.html``, the figure of
:func:`~polywear_ros.programs.monitoring.reference_report.reference_figure`).

Errors (one line, exit 2): a missing or unreadable bag, a bag without the topic, no channel in
common, different sample rates, speeds more than ``comparison_speed_tolerance`` apart, or too
little data for two windows.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass
from pathlib import Path
from typing import TextIO

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.io.bags import open_bag
from polywear_ros.io.typestore import AXLEBOX_TYPE, decode_axlebox
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.reference import (
    ReferenceComparison,
    ReferenceTrackClass,
    compare_channels_with_reference,
    reference_from_records,
)

__all__ = ["BagRecord", "compare_bags_offline", "read_axlebox_record", "run"]

MEASURED_TOPIC = "/polywear/axlebox/measured"
SIMULATED_TOPIC = "/polywear/axlebox/simulated"


@dataclass(frozen=True)
class BagRecord:
    """The joined AxleBoxAcceleration blocks of a bag's topic.

    Attributes:
        channels: Channel names.
        data: Samples, shape ``(channels, n)``, m/s^2.
        sample_rate_hz: Rate, Hz.
        speed_mps: Mean block speed (weighted by samples), m/s.
        topic: The topic read.
    """

    channels: tuple[str, ...]
    data: npt.NDArray[np.float64]
    sample_rate_hz: float
    speed_mps: float
    topic: str


def read_axlebox_record(bag: str | Path, topics: tuple[str, ...]) -> BagRecord:
    """Join the blocks of the first of ``topics`` the bag has (same channels and rate).

    Args:
        bag: The bag (folder or storage file).
        topics: Topics to look for, in order.

    Returns:
        :class:`BagRecord`.

    Raises:
        BagError: The bag cannot be opened or a block does not decode.
        InputError: No such topic, blocks whose channels or rate change, or no finite speed.
    """
    if not Path(bag).exists():
        raise InputError("bag", str(bag), "an existing bag folder or .mcap/.db3 file")
    with open_bag(bag) as reader:
        have = reader.topics
        topic = next((t for t in topics if have.get(t) == AXLEBOX_TYPE), None)
        if topic is None:
            raise InputError(
                f"{bag}: topics", sorted(have), f"one of {', '.join(topics)} (AxleBoxAcceleration)"
            )
        parts: list[npt.NDArray[np.float64]] = []
        speeds: list[float] = []
        weights: list[int] = []
        channels: tuple[str, ...] = ()
        rate = math.nan
        for _, _, _, raw in reader.messages([topic]):
            block = decode_axlebox(raw)
            if not parts:
                channels, rate = block.channels, block.sample_rate_hz
            elif block.channels != channels or block.sample_rate_hz != rate:
                raise InputError(
                    f"{bag}: {topic}",
                    f"channels {list(block.channels)} at {block.sample_rate_hz:g} Hz",
                    f"the first block's {list(channels)} at {rate:g} Hz in every block",
                )
            parts.append(block.data.astype(np.float64))
            if math.isfinite(block.speed_mps) and block.speed_mps > 0:
                speeds.append(block.speed_mps)
                weights.append(block.data.shape[1])
    if not parts:
        raise InputError(f"{bag}: {topic}", "no blocks", "AxleBoxAcceleration blocks")
    if not speeds:
        raise InputError(f"{bag}: {topic}", "no block speed", "blocks with speed_mps > 0")
    return BagRecord(
        channels,
        np.concatenate(parts, axis=1),
        float(rate),
        float(np.average(speeds, weights=weights)),
        topic,
    )


def compare_bags_offline(
    measured_bag: str | Path,
    simulated_bag: str | Path,
    *,
    track_class: ReferenceTrackClass | None = None,
    radius_m: float | None = None,
    speed_tolerance: float | None = None,
) -> tuple[list[ReferenceComparison], BagRecord, BagRecord]:
    """Compare a measured bag with a recorded simulated bag (module docstring).

    Args:
        measured_bag: The measured bag.
        simulated_bag: The simulated (reference) bag.
        track_class: Window, bands and statistic (default: the monitor's defaults).
        radius_m: Wheel rolling radius (default: the monitor's ``nominal_radius_m``), m.
        speed_tolerance: Largest relative speed difference (default: the monitor's
            ``comparison_speed_tolerance``).

    Returns:
        ``(comparisons, measured, simulated)``: one comparison per shared channel.

    Raises:
        InputError: Incompatible bags (module docstring).
        BagError: A bag cannot be read.
    """
    from polywear_ros.io.schemas import MONITOR

    tc = track_class or ReferenceTrackClass()
    cfg = MonitorConfig()
    r = cfg.nominal_radius_m if radius_m is None else float(radius_m)
    tol = (
        next(p.default for p in MONITOR if p.name == "comparison_speed_tolerance")
        if speed_tolerance is None
        else float(speed_tolerance)
    )
    meas = read_axlebox_record(measured_bag, (MEASURED_TOPIC,))
    sim = read_axlebox_record(simulated_bag, (SIMULATED_TOPIC, MEASURED_TOPIC))
    if meas.sample_rate_hz != sim.sample_rate_hz:
        raise InputError(
            f"{simulated_bag}: sample_rate_hz",
            sim.sample_rate_hz,
            f"the measured bag's {meas.sample_rate_hz:g} Hz",
        )
    if abs(meas.speed_mps - sim.speed_mps) > tol * max(meas.speed_mps, sim.speed_mps):
        raise InputError(
            f"{simulated_bag}: speed",
            f"{sim.speed_mps * 3.6:.1f} km/h",
            f"within {100 * tol:g} % of the measured bag's {meas.speed_mps * 3.6:.1f} km/h",
        )
    shared = [c for c in meas.channels if c in sim.channels]
    if not shared:
        raise InputError(
            f"{simulated_bag}: channels", list(sim.channels), f"some of {list(meas.channels)}"
        )
    rows = [sim.channels.index(c) for c in shared]
    try:
        ref = reference_from_records(
            [sim.data[rows]],
            shared,
            sim.sample_rate_hz,
            sim.speed_mps,
            radius_m=r,
            track_class=tc,
            source=f"recorded {simulated_bag} ({sim.topic})",
        )
    except InputError as exc:
        raise InputError(f"{simulated_bag}: {exc.input_name}", exc.value, exc.expected) from exc
    try:
        # all shared channels together: the cross-channel z and the D46 rule need the boxes
        out = compare_channels_with_reference(
            meas.data[[meas.channels.index(c) for c in shared]],
            shared,
            meas.sample_rate_hz,
            meas.speed_mps,
            ref,
            radius_m=r,
            window_s=tc.window_s,
        )
    except InputError as exc:
        raise InputError(f"{measured_bag}: {exc.input_name}", exc.value, exc.expected) from exc
    return out, meas, sim


def _table(comparisons: list[ReferenceComparison]) -> str:
    from polywear_ros.programs.monitoring.reference_report import (
        REFERENCE_HEADER,
        reference_rows,
    )

    rows = [list(REFERENCE_HEADER), *reference_rows(comparisons)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(REFERENCE_HEADER))]
    return "\n".join("  ".join(v.ljust(w) for v, w in zip(r, widths, strict=True)) for r in rows)


def run(
    measured_bag: str,
    simulated_bag: str,
    *,
    as_json: bool,
    out_dir: str | None,
    out: TextIO | None = None,
) -> int:
    """The ``compare`` subcommand (errors propagate as PolywearError: exit 2 in the CLI).

    Args:
        measured_bag: The measured bag.
        simulated_bag: The simulated bag.
        as_json: Print one JSON object instead of the table.
        out_dir: Folder for ``compare.json`` and ``index.html`` (None: none).
        out: Output stream (stdout).

    Returns:
        0.
    """
    out = out or sys.stdout
    comparisons, meas, sim = compare_bags_offline(measured_bag, simulated_bag)
    doc = {
        "measured_bag": str(measured_bag),
        "simulated_bag": str(simulated_bag),
        "measured_speed_mps": meas.speed_mps,
        "simulated_speed_mps": sim.speed_mps,
        "sample_rate_hz": meas.sample_rate_hz,
        "channels": [c.to_dict() for c in comparisons],
    }
    text = json.dumps(doc, indent=1)
    if out_dir is not None:
        from polywear_ros.programs.monitoring.reference_report import (
            REFERENCE_HEADER,
            reference_figure,
            reference_rows,
            rule_text,
        )
        from polywear_ros.programs.report import HtmlReport

        folder = Path(out_dir)
        report = HtmlReport(
            folder, "Measured against simulated", f"polywear compare {measured_bag} {simulated_bag}"
        )
        (folder / "compare.json").write_text(text + "\n", encoding="utf-8")
        report.section("Band levels against the reference spread")
        report.text(
            f"Reference: {comparisons[0].source}, {sim.speed_mps * 3.6:.1f} km/h; measured "
            f"{meas.speed_mps * 3.6:.1f} km/h. Spread: the standard deviation of the reference "
            f"windows' band levels (dB); z = (measured - mean) / spread. " + rule_text(comparisons)
        )
        report.table(list(REFERENCE_HEADER), reference_rows(comparisons))
        report.figure(
            reference_figure(comparisons),
            "compare_bands",
            "Measured band levels (dB re 1 m/s^2) against the reference mean and its spread "
            "(shaded: mean +- k spread); red: bands above the spread",
        )
        report.links(["compare.json"])
        report.write()
    print(text if as_json else _table(comparisons), file=out)
    return 0
