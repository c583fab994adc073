"""The seed's tracking test as an example history in the condition store (issue 13 item 6).

``data/table5_1_history.yaml`` holds the order-19 levels of the seed's Table 5-1 tracking test
(its source and conventions are in the file). :func:`load_example` writes them into a store: the
measurements as estimates (source ``example:table5-1``), the re-profiling of test 2 as a
``reprofile`` event with the measured level after it, which is also the new profile's first
estimate (0 km after the re-profiling). Level L (dB re 1 um) -> run-out 2 x 10^(L/20) um, the
run-out of a pure harmonic (seed Eq. 5-3). :func:`example_limit_m` is the run-out at the level
at which that depot re-profiled (test 1, 21.51 dB).
"""

from __future__ import annotations

import math
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import yaml

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.store import ConditionStore, EstimateRecord, EventRecord

__all__ = ["EXAMPLE_FILE", "example_limit_m", "level_to_runout_m", "load_example", "read_example"]

#: installed under share/polywear_ros/data (setup.py); the source tree's data/ without ROS
EXAMPLE_FILE = share_dir() / "data" / "table5_1_history.yaml"
SOURCE = "example:table5-1"


def level_to_runout_m(level_db: float) -> float:
    """Run-out of a pure harmonic whose level is ``level_db`` dB re 1 um, m (2 x amplitude)."""
    return 2.0 * 10.0 ** (level_db / 20.0) * 1e-6


def read_example(path: str | Path | None = None) -> dict[str, Any]:
    """The example file as a mapping (default :data:`EXAMPLE_FILE`).

    Raises:
        InputError: The file cannot be read or lacks a key.
    """
    p = Path(path) if path is not None else EXAMPLE_FILE
    try:
        doc = yaml.safe_load(p.read_text())
    except (OSError, yaml.YAMLError) as exc:
        raise InputError("example history", str(p), f"a readable YAML file ({exc})") from exc
    for key in ("vehicle", "wheel", "order", "measurements", "reprofilings", "limit_level_db"):
        if not isinstance(doc, dict) or key not in doc:
            raise InputError(f"{p}: {key}", None, "the example history's keys")
    return doc


def example_limit_m(path: str | Path | None = None) -> float:
    """The example's limit as a run-out, m (module docstring)."""
    return level_to_runout_m(float(read_example(path)["limit_level_db"]))


def _time_s(date: str) -> float:
    return datetime.fromisoformat(date).replace(tzinfo=UTC).timestamp()


def load_example(store: ConditionStore, path: str | Path | None = None) -> int:
    """Write the example history into a store (idempotent).

    Args:
        store: The store.
        path: The example file (default :data:`EXAMPLE_FILE`).

    Returns:
        Estimate rows added.
    """
    doc = read_example(path)
    vehicle, wheel, order = str(doc["vehicle"]), str(doc["wheel"]), int(doc["order"])

    def record(m: dict[str, Any]) -> EstimateRecord:
        t = _time_s(str(m["date"]))
        level = float(m["level_db"])
        levels = tuple(level if o == order else math.nan for o in range(1, 41))
        return EstimateRecord(
            vehicle_id=vehicle,
            wheel_id=wheel,
            source=SOURCE,
            window_ns=round(t * 1e9),
            time_s=t,
            odometer_km=float(m["odometer_km"]),
            runout_m=level_to_runout_m(level),
            dominant_order=order,
            dominant_order_level_db=level,
            order_levels_db=levels,
            level="",
        )

    rows = [record(m) for m in doc["measurements"]]
    rows += [record(r) for r in doc["reprofilings"]]
    added = store.write_estimates(rows)
    for r in doc["reprofilings"]:
        level = float(r["level_db"])
        store.add_event(
            EventRecord(
                vehicle_id=vehicle,
                wheel_id=wheel,
                kind="reprofile",
                odometer_km=float(r["odometer_km"]),
                time_s=_time_s(str(r["date"])),
                source=SOURCE,
                measured_runout_m=level_to_runout_m(level),
                measured_levels_db=tuple(level if o == order else math.nan for o in range(1, 41)),
                detail=str(r.get("note", "")),
            )
        )
    return added
