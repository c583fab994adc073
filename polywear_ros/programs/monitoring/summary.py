"""What the pipeline says about a wheel, as plain values: ``polywear analyze`` and /diagnostics.

Pure Python, no ROS. Two views of one wheel's last result:

- :func:`rotation_record`: the rolling angle's and the distance's sources, the axle's effective
  rolling radius (distance / angle) with its 1-sigma and the window's speed range, from a
  :class:`~polywear_ros.programs.monitoring.pipeline.WheelUpdate` (JSON-ready: unknown numbers
  are None; ``polywear analyze --json``, the demo's HTML report);
- :func:`wheel_status_values`: the key-value entries of the wheel's ``<node>: wheel <id>``
  status on /diagnostics, from its :class:`~polywear_ros.programs.monitoring.alerts.Alert` (the
  node publishes them as they are; numbers as ``%.6g`` text, ``nan`` when unknown).

SI units: m, m/s.
"""

from __future__ import annotations

import math

from polywear_ros.programs.monitoring.alerts import Alert
from polywear_ros.programs.monitoring.pipeline import WheelUpdate

__all__ = [
    "INTERVAL_KEYS",
    "ROTATION_KEYS",
    "ROTATION_SOURCES",
    "interval_record",
    "rotation_record",
    "wheel_status_values",
]

#: The values of ``rotation_source`` (docs: :class:`~.pipeline.AxleRotation`).
ROTATION_SOURCES = ("encoder", "search", "speed", "prior", "none")

#: The keys of :func:`rotation_record`, in order.
ROTATION_KEYS = (
    "effective_radius_m",
    "effective_radius_std_m",
    "rotation_source",
    "distance_source",
    "speed_mps",
    "speed_min_mps",
    "speed_max_mps",
    "rotation_reason",
)

#: The keys of :func:`interval_record`, in order.
INTERVAL_KEYS = (
    "runout_lower_m",
    "runout_upper_m",
    "interval_confidence",
    "interval_source",
    "order_level_db",
    "level_lower_db",
    "level_upper_db",
)

# why the rotation is unknown when the pipeline gave no reason of its own
_DEFAULT_REASON = {
    "speed": "rotation_source speed: the angle is speed / nominal radius",
    "prior": "no encoder and no wheel-locked rotation found",
    "none": "no rolling angle",
}


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def rotation_record(update: WheelUpdate) -> dict[str, float | str | None]:
    """The rotation, distance and speed of a wheel's last window (module docstring).

    Args:
        update: The wheel's last update.

    Returns:
        ``effective_radius_m`` and ``effective_radius_std_m`` (m, None when unknown: the angle
        came neither from an encoder nor from the search), ``rotation_source`` (one of
        :data:`ROTATION_SOURCES`; ``"none"`` for an external OOR), ``distance_source`` (None for
        an external OOR), ``speed_mps``, ``speed_min_mps``, ``speed_max_mps`` (the window's
        mean, lowest and highest speed, m/s, None when unknown) and ``rotation_reason`` (why
        the effective radius is unknown; None when it is known).
    """
    rot = update.rotation
    if rot is None:
        return {
            "effective_radius_m": None,
            "effective_radius_std_m": None,
            "rotation_source": "none",
            "distance_source": None,
            "speed_mps": _num(update.speed_mps),
            "speed_min_mps": _num(update.speed_min_mps),
            "speed_max_mps": _num(update.speed_max_mps),
            "rotation_reason": "no rotation: the OOR came from outside the pipeline",
        }
    radius = _num(rot.effective_radius_m)
    reason = None
    if radius is None:
        reason = rot.reason or _DEFAULT_REASON.get(rot.source, "unknown")
    return {
        "effective_radius_m": radius,
        "effective_radius_std_m": None if radius is None else _num(rot.effective_radius_std_m),
        "rotation_source": rot.source,
        "distance_source": rot.distance_source,
        "speed_mps": _num(update.speed_mps),
        "speed_min_mps": _num(update.speed_min_mps),
        "speed_max_mps": _num(update.speed_max_mps),
        "rotation_reason": reason,
    }


def interval_record(update: WheelUpdate) -> dict[str, object]:
    """The intervals of a wheel's last estimate (JSON-ready; D44).

    Args:
        update: The wheel's last update.

    Returns:
        ``runout_lower_m``, ``runout_upper_m`` (m), ``interval_confidence`` (two-sided),
        ``interval_source`` (``"noise"``, ``"noise+calibration"``, ``"noise+prior"``), and the
        per-order lists ``order_level_db``, ``level_lower_db``, ``level_upper_db`` (orders
        1..m, dB re 1 um; None for an order that is not observable); None (and empty lists)
        when the update has no interval (``intervals`` off, an external OOR).
    """
    est, iv = update.estimate, update.interval
    levels = [] if est is None else [_num(x) for x in est.order_level_db]
    if iv is None:
        return {
            "runout_lower_m": None,
            "runout_upper_m": None,
            "interval_confidence": None,
            "interval_source": None,
            "order_level_db": levels,
            "level_lower_db": [],
            "level_upper_db": [],
        }
    return {
        "runout_lower_m": _num(iv.runout_lower_m),
        "runout_upper_m": _num(iv.runout_upper_m),
        "interval_confidence": iv.confidence,
        "interval_source": iv.source,
        "order_level_db": levels,
        "level_lower_db": [_num(x) for x in iv.level_lower_db],
        "level_upper_db": [_num(x) for x in iv.level_upper_db],
    }


def wheel_status_values(alert: Alert) -> dict[str, str]:
    """The key-value entries of a wheel's /diagnostics status (module docstring).

    Args:
        alert: The wheel's alert (the one published with the status).

    Returns:
        ``runout_m``, ``dominant_order``, ``distance_to_limit_m``, ``effective_radius_m``,
        ``effective_radius_std_m`` (m), ``rotation_source``, ``distance_source`` (``"none"``
        when the alert does not say: an external OOR, a log line from before the field),
        ``speed_min_mps`` and ``speed_max_mps`` (m/s); numbers as ``%.6g`` text, ``nan`` when
        unknown.
    """
    return {
        "runout_m": f"{alert.runout_m:.6g}",
        "dominant_order": str(int(alert.dominant_order)),
        "distance_to_limit_m": f"{alert.distance_to_limit_m:.6g}",
        "effective_radius_m": f"{alert.effective_radius_m:.6g}",
        "effective_radius_std_m": f"{alert.effective_radius_std_m:.6g}",
        "rotation_source": alert.rotation_source or "none",
        "distance_source": alert.distance_source or "none",
        "speed_min_mps": f"{alert.speed_min_mps:.6g}",
        "speed_max_mps": f"{alert.speed_max_mps:.6g}",
    }
