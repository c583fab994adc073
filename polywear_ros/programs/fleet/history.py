"""A wheel's history across runs, its re-profilings and its distance-to-limit forecast (D34).

Pure functions over the condition store's records (:mod:`polywear_ros.io.store`); no ROS.
Odometers in km (as stored), run-outs in m.

- :func:`detect_reprofilings`: a re-profiling that nobody recorded shows as a drop of the
  run-out: an estimate below ``drop_fraction`` times the largest run-out since the last
  re-profiling (the rule of the monitor pipeline, ``reprofile_drop_fraction``, D21: a re-profiled
  wheel keeps a small fraction of its run-out while consecutive estimates scatter by a few per
  cent). Each is an event of kind ``detected`` at the odometer of the first low estimate; a
  recorded ``reprofile`` within ``merge_km`` before it makes it redundant (it is not stored).
  Only a peak of at least ``min_peak_m`` counts (# assumption: 0.05 mm, a quarter of the
  depot limit: a healthy wheel's estimates scatter between 0.01 and 0.03 mm on the synthetic
  fleet, so their drops are noise, and no depot re-profiles a wheel that smooth).
- :func:`since_last_reprofiling`: the estimates after the wheel's latest re-profiling (recorded
  or detected; an estimate at the re-profiling's odometer belongs to the new profile).
- :func:`forecast_wheel`: :func:`~polywear_ros.programs.monitoring.forecast.distance_to_limit`
  over the estimates of the last :data:`FORECAST_WINDOW_KM` km of that history (at least
  ``min_points`` of them), the odometer as the running distance: the fitted trend, the distance
  left and its interval (the forecast's confidence, 90 % by default), the odometer where the
  limit is reached. A wheel whose latest estimate is at or above the limit has 0 km left.
  # assumption: the growth rate of ln(run-out) is about constant over 10,000 km. The seed's
  tracking test (Table 5-1) shows it is not over the whole life of a profile: the order-19
  level rose 0.254 dB per 1000 km over the first 27,400 km and 0.169 dB per 1000 km over the
  next 22,400 km (growth slows down), so an exponential fitted to everything since the
  re-profiling forecasts the limit too early, with an interval that misses it (measured on the
  synthetic fleet, D34: 0 of 18 wheels covered); over the last 10,000 km the rate changes by a
  few per cent only, and the interval held the true limit for 18 of 18.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from polywear_ros.core.errors import InputError
from polywear_ros.io.store import EstimateRecord, EventRecord
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.forecast import Forecast, distance_to_limit

__all__ = [
    "FORECAST_WINDOW_KM",
    "WheelForecast",
    "detect_reprofilings",
    "forecast_wheel",
    "last_reprofiling_km",
    "since_last_reprofiling",
]

REPROFILE_KINDS = ("reprofile", "detected")
#: Km of the most recent history the forecast fits (module docstring).
FORECAST_WINDOW_KM = MonitorConfig.forecast_window_m * 1e-3  # the monitor's forecast_window_m


@dataclass(frozen=True)
class WheelForecast:
    """The state and forecast of one wheel from its stored history.

    Attributes:
        vehicle_id: The vehicle.
        wheel_id: The wheel.
        n_points: Estimates since the last re-profiling used by the fit.
        since_km: Odometer of the last re-profiling, km (NaN: none stored).
        last_km: Odometer of the latest estimate, km.
        last_time_s: Its time, s since 1970 UTC (last seen).
        runout_m: Its run-out, m.
        dominant_order: Its dominant order.
        dominant_order_level_db: Its level, dB re 1 um.
        level: Its alert level name.
        limit_m: The run-out limit, m.
        distance_to_limit_km: Km left until the fitted trend reaches the limit (0 at or above,
            NaN unknown: no significant growth or too few points).
        lower_km: Lower bound of the interval of the km left (NaN unknown).
        upper_km: Upper bound (inf when the growth is not significant at that level).
        limit_odometer_km: Odometer where the trend reaches the limit, km (NaN unknown).
        forecast: The fit (:class:`Forecast`, distances in m of odometer).
    """

    vehicle_id: str
    wheel_id: str
    n_points: int
    since_km: float
    last_km: float
    last_time_s: float
    runout_m: float
    dominant_order: int
    dominant_order_level_db: float
    level: str
    limit_m: float
    distance_to_limit_km: float
    lower_km: float
    upper_km: float
    limit_odometer_km: float
    forecast: Forecast

    def trend_runout_m(self, odometer_km: np.ndarray) -> np.ndarray:
        """The fitted trend's run-out at the given odometers, m (NaN without a fit)."""
        fc = self.forecast
        x = np.asarray(odometer_km, dtype=np.float64) * 1e3
        if not (math.isfinite(fc.slope) and math.isfinite(fc.intercept)):
            return np.full(x.shape, math.nan)
        if fc.model == "exponential":
            return np.exp(fc.intercept + fc.slope * x)
        return fc.intercept + fc.slope * x


def _ordered(estimates: Sequence[EstimateRecord]) -> list[EstimateRecord]:
    return sorted(estimates, key=lambda r: (r.odometer_km, r.window_ns, r.source))


def last_reprofiling_km(events: Sequence[EventRecord], before_km: float = math.inf) -> float:
    """Odometer of the latest re-profiling (recorded or detected) at or before ``before_km``."""
    kms = [
        e.odometer_km for e in events if e.kind in REPROFILE_KINDS and e.odometer_km <= before_km
    ]
    return max(kms, default=math.nan)


def since_last_reprofiling(
    estimates: Sequence[EstimateRecord], events: Sequence[EventRecord]
) -> list[EstimateRecord]:
    """The estimates after the latest re-profiling, by odometer (all when none).

    An estimate at the re-profiling's odometer belongs to the new profile unless it is older
    than the event (a measurement just before the re-profiling, on the same day's odometer).
    """
    marks = [(e.odometer_km, e.time_s) for e in events if e.kind in REPROFILE_KINDS]
    rows = _ordered(estimates)
    if not marks:
        return rows
    km, t = max(marks)
    return [r for r in rows if r.odometer_km > km or (r.odometer_km == km and r.time_s >= t)]


def detect_reprofilings(
    estimates: Sequence[EstimateRecord],
    events: Sequence[EventRecord],
    *,
    drop_fraction: float = 0.5,
    merge_km: float = 100.0,
    min_peak_m: float = 0.05e-3,
    source: str = "detected",
) -> list[EventRecord]:
    """The re-profilings the run-out drop shows that are not stored yet (module docstring).

    Args:
        estimates: One wheel's estimates (any order).
        events: Its stored events (recorded and detected re-profilings restart the peak).
        drop_fraction: An estimate below this fraction of the peak since the last
            re-profiling is a re-profiling (0 < f < 1; the monitor's
            ``reprofile_drop_fraction``).
        merge_km: A stored re-profiling this many km or less before a drop explains it.
        min_peak_m: The smallest peak run-out whose drop counts, m.
        source: The events' source.

    Returns:
        New ``detected`` events, by odometer.

    Raises:
        InputError: A drop fraction outside (0, 1) or a negative ``merge_km``.
    """
    if not 0.0 < drop_fraction < 1.0:
        raise InputError("drop_fraction", drop_fraction, "a fraction in (0, 1)")
    if not merge_km >= 0.0:
        raise InputError("merge_km", merge_km, "km >= 0")
    stored = sorted(e.odometer_km for e in events if e.kind in REPROFILE_KINDS)
    out: list[EventRecord] = []
    peak = 0.0
    k = 0
    for r in _ordered(estimates):
        while k < len(stored) and stored[k] <= r.odometer_km:
            peak = 0.0  # a stored re-profiling restarts the peak
            k += 1
        if peak >= min_peak_m and r.runout_m < drop_fraction * peak:
            explained = any(r.odometer_km - merge_km <= s <= r.odometer_km for s in stored)
            if not explained:
                out.append(
                    EventRecord(
                        vehicle_id=r.vehicle_id,
                        wheel_id=r.wheel_id,
                        kind="detected",
                        odometer_km=r.odometer_km,
                        time_s=r.time_s,
                        source=source,
                        detail=(
                            f"run-out {r.runout_m * 1e3:.3f} mm < {drop_fraction:g} x peak "
                            f"{peak * 1e3:.3f} mm ({r.source})"
                        ),
                    )
                )
            peak = r.runout_m
            continue
        peak = max(peak, r.runout_m)
    return out


def forecast_wheel(
    estimates: Sequence[EstimateRecord],
    events: Sequence[EventRecord],
    limit_m: float,
    *,
    model: str = "exponential",
    min_points: int = 3,
    confidence: float = 0.9,
    window_km: float = FORECAST_WINDOW_KM,
    interval: str = "growth_law",
) -> WheelForecast:
    """The wheel's distance-to-limit forecast from its history since the last re-profiling.

    Args:
        estimates: One wheel's estimates (any order; at least one).
        events: Its events.
        limit_m: The run-out limit, m (> 0).
        model: ``"exponential"`` or ``"linear"`` (:func:`distance_to_limit`).
        min_points: Fewest estimates for a forecast (>= 2).
        confidence: The interval's level in (0, 1).
        window_km: Km of the most recent history fitted (inf: all since the re-profiling);
            extended back to the last ``min_points`` estimates when it holds fewer.
        interval: ``"growth_law"`` (the prediction interval with the growth-law error, D47)
            or ``"fit"`` (the fit's parameter uncertainty only, as before D47).

    Returns:
        :class:`WheelForecast` (``n_points``: the estimates fitted).

    Raises:
        InputError: No estimate, a bad limit, model, min_points or confidence.
    """
    if not estimates:
        raise InputError("estimates", "none", "at least one estimate of the wheel")
    if not window_km > 0.0:
        raise InputError("window_km", window_km, "km > 0 (inf: the whole history)")
    rows = since_last_reprofiling(estimates, events)  # empty: re-profiled after the last
    last = _ordered(estimates)[-1]
    since = last_reprofiling_km(events)
    d = np.array([r.odometer_km * 1e3 for r in rows], dtype=np.float64)
    y = np.array([r.runout_m for r in rows], dtype=np.float64)
    nan = math.nan
    if d.size >= 2 and np.ptp(d) > 0.0:
        # the monitor's forecast (one function): the window selected by distance_to_limit
        fc = distance_to_limit(
            d,
            y,
            limit_m,
            model,  # type: ignore[arg-type]
            min_points=max(2, min_points),
            confidence=confidence,
            window_m=window_km * 1e3,
            interval=interval,  # type: ignore[arg-type]
        )
    else:
        if not (math.isfinite(limit_m) and limit_m > 0.0):
            raise InputError("limit_m", limit_m, "a run-out limit > 0 m")
        fc = Forecast(nan, nan, nan, nan, model, nan, nan, int(d.size), confidence, interval)
    n_fit = fc.n_points if d.size >= 2 and np.ptp(d) > 0.0 else int(d.size)
    if rows and rows[-1].runout_m >= limit_m:
        # read at or above the limit: 0 km left; the interval still says how far the true
        # crossing may be (the estimate scatters, D47); "fit": [0, 0] as before D47
        keep_upper = interval == "growth_law" and math.isfinite(fc.lower_m)
        upper = fc.upper_m if keep_upper else 0.0
        left, lower = 0.0, 0.0
    elif math.isfinite(fc.upper_m) or (n_fit == 2 and math.isfinite(fc.distance_to_limit_m)):
        # two points (min_points=2): the trend through them, without an interval
        left, lower, upper = fc.distance_to_limit_m, fc.lower_m, fc.upper_m
    else:  # growth not significant: the trend says nothing
        left, lower, upper = nan, nan, math.inf
    rows = rows[len(rows) - n_fit :] if rows else rows
    last_km = rows[-1].odometer_km if rows else last.odometer_km
    return WheelForecast(
        vehicle_id=last.vehicle_id,
        wheel_id=last.wheel_id,
        n_points=len(rows),
        since_km=since,
        last_km=last.odometer_km,
        last_time_s=last.time_s,
        runout_m=last.runout_m,
        dominant_order=last.dominant_order,
        dominant_order_level_db=last.dominant_order_level_db,
        level=last.level,
        limit_m=float(limit_m),
        distance_to_limit_km=left * 1e-3,
        lower_km=lower * 1e-3,
        upper_km=upper * 1e-3,
        limit_odometer_km=last_km + left * 1e-3 if math.isfinite(left) else nan,
        forecast=fc,
    )
