"""The store's records of the monitoring pipeline's updates (ingest and the monitor node).

Odometer of an estimate = the run's odometer start (km) + the update's running distance (the
blocks' ``distance_m`` at the window centre, m). Its window key is the update's time in ns (the
time of the window's last block, the bag's or the node's clock), unique per wheel and source.
"""

from __future__ import annotations

import math

from polywear_ros.core.errors import InputError
from polywear_ros.io.store import EstimateRecord, EventRecord
from polywear_ros.programs.monitoring.alerts import AlertLevel
from polywear_ros.programs.monitoring.pipeline import WheelUpdate

__all__ = ["alert_events", "estimate_record"]


def estimate_record(
    update: WheelUpdate, vehicle_id: str, source: str, odometer_start_km: float
) -> EstimateRecord:
    """The :class:`EstimateRecord` of a pipeline update (module docstring).

    Args:
        update: The update.
        vehicle_id: The vehicle.
        source: ``bag:<name>`` or ``live:<node>``.
        odometer_start_km: The vehicle's odometer at the run's distance 0, km.

    Returns:
        The record (the run-out interval from the update's interval, D44; NaN without one).

    Raises:
        InputError: A non-finite odometer start or running distance.
    """
    if not math.isfinite(odometer_start_km):
        raise InputError("odometer_start_km", odometer_start_km, "a finite odometer in km")
    if not math.isfinite(update.distance_m):
        raise InputError(
            f"{source}: wheel {update.wheel_id} distance_m",
            update.distance_m,
            "a running distance (blocks with distance_m, or a speed)",
        )
    est = update.estimate
    levels = tuple(float(x) for x in est.order_level_db) if est is not None else ()
    rot = update.rotation
    iv = update.interval
    return EstimateRecord(
        vehicle_id=vehicle_id,
        wheel_id=update.wheel_id,
        source=source,
        window_ns=round(update.time_s * 1e9),
        time_s=float(update.time_s),
        odometer_km=float(odometer_start_km) + float(update.distance_m) * 1e-3,
        runout_m=float(update.runout_m),
        dominant_order=int(update.dominant_order),
        dominant_order_level_db=float(update.dominant_order_level_db),
        order_levels_db=levels,
        level=AlertLevel(update.alert.level).name,
        speed_mps=float(update.speed_mps),
        speed_min_mps=float(update.speed_min_mps),
        speed_max_mps=float(update.speed_max_mps),
        runout_low_m=math.nan if iv is None else float(iv.runout_lower_m),
        runout_high_m=math.nan if iv is None else float(iv.runout_upper_m),
        effective_radius_m=math.nan if rot is None else float(rot.effective_radius_m),
        effective_radius_std_m=math.nan if rot is None else float(rot.effective_radius_std_m),
    )


def alert_events(records: list[EstimateRecord], source: str = "ingest") -> list[EventRecord]:
    """The alert changes of one wheel's estimates in odometer order (the first level is one).

    Args:
        records: One wheel's estimates.
        source: The events' source.

    Returns:
        One ``alert`` event per change of ``level``.
    """
    out: list[EventRecord] = []
    previous = ""
    for r in sorted(records, key=lambda r: (r.odometer_km, r.window_ns, r.source)):
        if r.level and r.level != previous:
            out.append(
                EventRecord(
                    vehicle_id=r.vehicle_id,
                    wheel_id=r.wheel_id,
                    kind="alert",
                    odometer_km=r.odometer_km,
                    time_s=r.time_s,
                    source=source,
                    level=r.level,
                    detail=f"{previous or 'none'} -> {r.level} at run-out "
                    f"{r.runout_m * 1e3:.3f} mm ({r.source})",
                )
            )
            previous = r.level
    return out
