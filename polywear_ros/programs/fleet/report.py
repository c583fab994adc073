"""``polywear fleet report``: the fleet's wheels from the condition store as HTML + PNG (D36).

``<out>/index.html``: the fleet table, every wheel ranked by its distance to the run-out limit
(:func:`~polywear_ros.programs.fleet.history.forecast_wheel`; 0 km first, then ascending, wheels
without a forecast last, ties by vehicle and wheel), with the interval of the distance, the
run-out, the dominant order and its level, the alert level, and when and at what odometer the
wheel was last seen (the interval is the forecast's 90 % prediction interval with the
growth-law error, D47; its lower end the earliest credible km); each vehicle links to
``<out>/vehicle_<id>.html``, a page with one figure per wheel
(``<out>/img/<vehicle>_<wheel>.png``, drawn on one reused figure per process): run-out against
odometer with the limit line, the fitted trend since the last re-profiling, the forecast
interval of the limit's odometer (the shaded band) and the re-profilings (recorded: solid
lines, detected: dashed), and the dominant order's level against odometer. Self-contained:
no script, no external resource.
"""

from __future__ import annotations

import html
import math
import re
from collections.abc import Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from polywear_ros.core.errors import InputError
from polywear_ros.io.store import ConditionStore, EstimateRecord, EventRecord
from polywear_ros.programs.fleet.history import FORECAST_WINDOW_KM, WheelForecast, forecast_wheel

__all__ = ["FleetRow", "rank_wheels", "write_fleet_report"]

_STYLE = (
    "body{font-family:sans-serif;margin:1.5em;max-width:1100px}"
    "table{border-collapse:collapse}td,th{border:1px solid #bbb;padding:3px 7px;"
    "text-align:right}th{background:#eee}td.l{text-align:left}"
    "img{max-width:100%;height:auto}figure{margin:1em 0}"
    ".ERROR{background:#f6c6c6}.WARN{background:#fbe7b5}.STALE{background:#ddd}"
)


@dataclass(frozen=True)
class FleetRow:
    """One wheel of the fleet table.

    Attributes:
        forecast: The wheel's forecast.
        estimates: Its estimates (all, by odometer).
        events: Its events.
    """

    forecast: WheelForecast
    estimates: tuple[EstimateRecord, ...]
    events: tuple[EventRecord, ...]


def _rank_key(row: FleetRow) -> tuple[float, str, str]:
    d = row.forecast.distance_to_limit_km
    return (d if math.isfinite(d) else math.inf, row.forecast.vehicle_id, row.forecast.wheel_id)


def rank_wheels(
    store: ConditionStore,
    limit_m: float,
    *,
    model: str = "exponential",
    min_points: int = 3,
) -> list[FleetRow]:
    """Every wheel of the store with its forecast, ranked (module docstring).

    Args:
        store: The store.
        limit_m: The run-out limit, m.
        model: The forecast model.
        min_points: Fewest estimates for a forecast.

    Returns:
        The rows, most urgent first.
    """
    rows: list[FleetRow] = []
    estimates = store.estimates()
    events = store.events()
    by_wheel: dict[tuple[str, str], list[EstimateRecord]] = {}
    for r in estimates:
        by_wheel.setdefault((r.vehicle_id, r.wheel_id), []).append(r)
    ev_by_wheel: dict[tuple[str, str], list[EventRecord]] = {}
    for e in events:
        ev_by_wheel.setdefault((e.vehicle_id, e.wheel_id), []).append(e)
    for key, rs in by_wheel.items():
        evs = ev_by_wheel.get(key, [])
        fc = forecast_wheel(rs, evs, limit_m, model=model, min_points=min_points)
        rows.append(FleetRow(fc, tuple(rs), tuple(evs)))
    rows.sort(key=_rank_key)
    return rows


def _safe(name: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]", "_", name)


def _png_name(fc: WheelForecast) -> str:
    return f"{_safe(fc.vehicle_id)}_{_safe(fc.wheel_id)}.png"


def _km(x: float, digits: int = 0) -> str:
    return f"{x:,.{digits}f}" if math.isfinite(x) else ("inf" if x == math.inf else "-")


def _date(t: float) -> str:
    return datetime.fromtimestamp(t, tz=UTC).strftime("%Y-%m-%d %H:%M UTC")


def _interval(fc: WheelForecast) -> str:
    if not math.isfinite(fc.lower_km):
        return "-"
    return f"{_km(fc.lower_km)} - {_km(fc.upper_km)}"


class _WheelCanvas:
    """One figure reused for every wheel's PNG (D36, D47).

    The axes, their ticks and the fixed artists are made once and updated; only the wheel's own
    marks (trend, band, re-profilings, legend) are made per wheel. A new figure per wheel
    rebuilt every tick and text (the ticks' drawing took most of 0.3-0.8 s per figure).
    """

    def __init__(self) -> None:
        # fixed margins, not the constrained layout: a fleet has hundreds of these figures
        self.fig = Figure(figsize=(8.0, 5.2))
        FigureCanvasAgg(self.fig)
        self.ax1, self.ax2 = self.fig.subplots(2, 1, sharex=True)
        self.fig.subplots_adjust(left=0.11, right=0.98, top=0.94, bottom=0.1, hspace=0.08)
        # the title as figure text: an axes title is placed by a tight-bbox search at each draw
        self.title = self.fig.text(0.5, 0.96, "", ha="center", va="bottom", fontsize=9)
        (self.points,) = self.ax1.plot([], [], "o", ms=3.5, color="C0", label="estimates")
        self.limit = self.ax1.axhline(1.0, color="C3", lw=1.2)
        (self.trend,) = self.ax1.plot([], [], "-", color="C1", lw=1.2, label="fitted trend")
        (self.levels,) = self.ax2.plot([], [], "s", ms=3.0, color="C2")
        self.ax1.set_ylabel("run-out, mm")
        self.ax2.set_ylabel("dominant order level,\ndB re 1 um")
        self.ax2.set_xlabel("odometer, km")
        for ax in (self.ax1, self.ax2):
            ax.grid(alpha=0.3)
        self.marks: list[Any] = []

    def draw(self, row: FleetRow, path: Path) -> None:
        """Draw one wheel (run-out and level against odometer, limit, trend, interval)."""
        fc = row.forecast
        ax1, ax2 = self.ax1, self.ax2
        for artist in self.marks:
            artist.remove()
        self.marks = []
        odo = np.array([r.odometer_km for r in row.estimates])
        runout = np.array([r.runout_m for r in row.estimates]) * 1e3
        level = np.array([r.dominant_order_level_db for r in row.estimates])
        self.points.set_data(odo, runout)
        self.levels.set_data(odo, level)
        self.limit.set_ydata([fc.limit_m * 1e3, fc.limit_m * 1e3])
        self.limit.set_label(f"limit {fc.limit_m * 1e3:g} mm")
        since = fc.since_km if math.isfinite(fc.since_km) else float(odo.min())
        handles: list[Any] = [self.points, self.limit]
        if math.isfinite(fc.forecast.slope):
            end = fc.limit_odometer_km if math.isfinite(fc.limit_odometer_km) else fc.last_km
            xs = np.linspace(since, max(end, fc.last_km), 100)
            self.trend.set_data(xs, fc.trend_runout_m(xs) * 1e3)
            self.trend.set_visible(True)
            handles.append(self.trend)
        else:
            self.trend.set_data([], [])
            self.trend.set_visible(False)
        if math.isfinite(fc.lower_km):
            finite = math.isfinite(fc.upper_km)
            hi = fc.last_km + (fc.upper_km if finite else 2 * fc.lower_km + 1e3)
            band = ax1.axvspan(
                fc.last_km + fc.lower_km,
                hi,
                color="C1",
                alpha=0.18,
                label=f"{fc.forecast.confidence:.0%} interval of the limit",
            )
            self.marks.append(band)
            handles.append(band)
        for e in row.events:
            if e.kind in ("reprofile", "detected"):
                style = "-" if e.kind == "reprofile" else "--"
                for ax in (ax1, ax2):
                    self.marks.append(ax.axvline(e.odometer_km, color="k", ls=style, lw=0.9))
        for ax in (ax1, ax2):
            ax.relim(visible_only=True)
            ax.autoscale_view()
        self.title.set_text(
            f"{fc.vehicle_id} {fc.wheel_id}: run-out and dominant order (re-profilings: "
            "solid recorded, dashed detected)"
        )
        # a fixed corner: loc="best" searches the data for the emptiest place at each draw
        self.marks.append(ax1.legend(handles=handles, fontsize=7, loc="upper left"))
        # zlib level 1: about 0.1-0.2 s less per figure than the default 6, files ~30 % larger
        self.fig.savefig(path, dpi=80, pil_kwargs={"compress_level": 1})


def _draw_wheels(rows: Sequence[FleetRow], paths: Sequence[Path]) -> int:
    """Draw the wheels' PNGs on one reused figure; how many."""
    canvas = _WheelCanvas()
    for row, path in zip(rows, paths, strict=True):
        canvas.draw(row, path)
    return len(rows)


def _page(title: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        '<link rel="icon" href="data:,">'
        f"<title>{html.escape(title)}</title><style>{_STYLE}</style></head>"
        f"<body><h1>{html.escape(title)}</h1>{body}</body></html>\n"
    )


def _fleet_table(rows: Sequence[FleetRow]) -> str:
    head = (
        "<tr><th>rank</th><th>vehicle</th><th>wheel</th><th>to limit, km</th>"
        "<th>90 % interval, km (earliest - latest)</th><th>run-out, mm</th><th>dominant order</th>"
        "<th>level, dB re 1 um</th><th>alert</th><th>last seen</th><th>odometer, km</th>"
        "<th>estimates since re-profiling</th></tr>"
    )
    body = []
    for k, row in enumerate(rows, 1):
        fc = row.forecast
        v = html.escape(fc.vehicle_id)
        dist = fc.distance_to_limit_km
        body.append(
            f'<tr class="{html.escape(fc.level)}" data-vehicle="{v}" '
            f'data-wheel="{html.escape(fc.wheel_id)}" '
            f'data-distance-km="{dist if math.isfinite(dist) else "inf"}">'
            f"<td>{k}</td>"
            f'<td class="l"><a href="vehicle_{_safe(fc.vehicle_id)}.html">{v}</a></td>'
            f'<td class="l">{html.escape(fc.wheel_id)}</td><td>{_km(dist)}</td>'
            f"<td>{_interval(fc)}</td><td>{fc.runout_m * 1e3:.3f}</td>"
            f"<td>{fc.dominant_order}</td><td>{_km(fc.dominant_order_level_db, 1)}</td>"
            f'<td class="l">{html.escape(fc.level)}</td><td>{_date(fc.last_time_s)}</td>'
            f"<td>{_km(fc.last_km, 1)}</td><td>{fc.n_points}</td></tr>"
        )
    return f'<table id="ranking">{head}{"".join(body)}</table>'


def write_fleet_report(
    store: ConditionStore,
    out: str | Path,
    *,
    limit_m: float,
    model: str = "exponential",
    min_points: int = 3,
    workers: int = 1,
) -> Path:
    """Write the fleet report (module docstring).

    Args:
        store: The store.
        out: Output folder (created).
        limit_m: The run-out limit, m (the depot limit of the monitor config).
        model: The forecast model (``forecast_model``).
        min_points: Fewest estimates for a forecast (``forecast_min_points``).
        workers: Processes drawing the figures (>= 1; 1: in this process).

    Returns:
        The path of ``index.html``.

    Raises:
        InputError: ``workers`` < 1.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise InputError("workers", workers, "an integer >= 1")
    folder = Path(out)
    (folder / "img").mkdir(parents=True, exist_ok=True)
    rows = rank_wheels(store, limit_m, model=model, min_points=min_points)
    note = (
        f"<p>{len({r.forecast.vehicle_id for r in rows})} vehicles, {len(rows)} wheels, "
        f"store {html.escape(store.url.split('@')[-1])}. Distance to limit: km of running "
        f"left until the {model} trend of the run-out since the wheel's last re-profiling "
        f"reaches the depot limit of {limit_m * 1e3:g} mm (0: at or above it; '-': no "
        f"significant growth or fewer than {min_points} estimates, over the last "
        f"{FORECAST_WINDOW_KM:,.0f} km of it), with its 90 % prediction interval: the fit's "
        "scatter and the error of the growth law, calibrated on training growth laws and "
        "checked on others (docs/decisions.md D34, D47). The interval's lower end is the "
        "earliest credible km left; 'inf': growth not significant. Levels: the dominant "
        "order's, dB re 1 um (seed Eq. 5-3).</p>"
    )
    (folder / "index.html").write_text(_page("Fleet wheel condition", note + _fleet_table(rows)))
    by_vehicle: dict[str, list[FleetRow]] = {}
    for row in rows:
        by_vehicle.setdefault(row.forecast.vehicle_id, []).append(row)
    jobs = [
        (
            row,
            folder / "img" / f"{_safe(row.forecast.vehicle_id)}_{_safe(row.forecast.wheel_id)}.png",
        )
        for row in rows
    ]
    if workers == 1:
        _draw_wheels([row for row, _ in jobs], [path for _, path in jobs])
    else:  # one reused figure per worker, each drawing a contiguous share of the wheels
        share = -(-len(jobs) // workers)
        chunks = [jobs[k : k + share] for k in range(0, len(jobs), share)]
        with ProcessPoolExecutor(max_workers=workers) as pool:
            futures = [
                pool.submit(_draw_wheels, [r for r, _ in part], [p for _, p in part])
                for part in chunks
            ]
            for future in futures:
                future.result()
    for vehicle, vrows in by_vehicle.items():
        parts = ['<p><a href="index.html">fleet table</a></p>', _fleet_table(vrows)]
        for row in sorted(vrows, key=lambda r: r.forecast.wheel_id):
            fc = row.forecast
            name = _png_name(fc)
            caption = (
                f"{vehicle} {fc.wheel_id}: run-out (mm) and dominant-order level (dB re 1 um) "
                f"against odometer (km); limit {limit_m * 1e3:g} mm; to limit "
                f"{_km(fc.distance_to_limit_km)} km (interval {_interval(fc)} km)"
            )
            parts.append(
                f'<figure><img src="img/{html.escape(name)}" alt="{html.escape(caption)}">'
                f"<figcaption>{html.escape(caption)}</figcaption></figure>"
            )
        (folder / f"vehicle_{_safe(vehicle)}.html").write_text(
            _page(f"Vehicle {vehicle}", "".join(parts))
        )
    return folder / "index.html"
