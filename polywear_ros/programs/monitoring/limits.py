"""Re-profiling limits for wheel OOR: the depot run-out limit and order/speed-dependent limits.

Pure numpy, no ROS. SI inside (m, m/s); speeds in km/h appear only in a limits file column named
``speed_kmh`` and in reason texts.

- Depot limit (seed 5.3, Figure 5-11): the wheel is re-profiled when its radius run-out
  (max - min) exceeds 0.2 mm, "specified by the local locomotive depot based on their practical
  experiences". WARN from a configurable fraction of it (0.8 by default).
- Order- and speed-dependent limits (seed 5.4.4, conclusion (5) of chapter 5): the effects
  study gives, per speed and OOR order, the sinusoidal run-out at which a dynamic index reaches
  its limit (UIC 518 maximum vertical wheel-rail force 200 kN, EN 14363 minimum 49 kN; e.g. the
  8th order at 70 km/h: 0.24 mm for 200 kN, 0.16 mm for 49 kN, because 39.6 Hz is the P2
  resonance). Such a table is read from a limits file (schema below) and applied to the run-out
  of each order alone, 2 r_O for an order amplitude r_O (a sinusoid's run-out is twice its
  amplitude, seed 5.4.4).

Limits file schema (one row per speed and order; CSV or YAML with the same field names):

- ``speed_kmh`` or ``speed_mps`` (exactly one of the two; the name is the unit): running speed > 0.
- ``order``: OOR order, integer >= 1.
- ``runout_limit_m``: run-out threshold of that order alone, in m (> 0, < 5 mm).
- ``criterion`` (optional): what the threshold protects, e.g. ``min vertical force 49 kN``;
  quoted in the alert reason.

CSV: a header line with those names, ``#`` comment lines allowed. YAML: a mapping with key
``order_speed_limits`` holding a list of mappings with those keys. Several rows with the same
order at different speeds form that order's limit curve; between the table's speeds the limit
is interpolated linearly (or the nearest speed's, ``interpolation="nearest"``); outside the
table's speed range the limit of the nearest end speed holds (documented assumption: the effects
study should cover the line speeds). An order without rows has no order limit (the depot limit
still applies). A duplicated (speed, order) pair is an error.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Literal, Protocol

import numpy as np
import numpy.typing as npt
import yaml

from polywear_ros.core.errors import ConfigError, InputError

__all__ = [
    "ALERT_POLICIES",
    "DEFAULT_DEPOT_RUNOUT_M",
    "DEFAULT_WARN_FRACTION",
    "LimitCheck",
    "OorIntervalLike",
    "OorLike",
    "OrderSpeedLimits",
    "RunoutLimits",
    "alert_level",
    "evaluate",
    "load_order_speed_limits",
]

DEFAULT_DEPOT_RUNOUT_M = 0.2e-3
"""Depot re-profiling run-out limit, seed 5.3 (Figure 5-11): 0.2 mm."""

ALERT_POLICIES = ("upper_warn", "interval", "point")
"""The alert policies (:func:`alert_level`, D45); the first is the default."""

DEFAULT_WARN_FRACTION = 0.8
"""WARN from 80 % of a limit."""

FloatArray = npt.NDArray[np.float64]
_REF_M = 1e-6
_MAX_PLAUSIBLE_LIMIT_M = 5e-3


class OorLike(Protocol):
    """What :func:`evaluate` reads from an estimate (:class:`~.estimate.OorEstimate` has it).

    ``order_level_db`` is orders 1..m in dB re 1 um (NaN: unknown, ignored). An object may also
    have a boolean ``resolved`` mask (orders not resolved are ignored by the order limits).
    """

    @property
    def runout_m(self) -> float:
        """Radius run-out of the wheel, m."""
        ...

    @property
    def order_level_db(self) -> npt.ArrayLike:
        """Order levels of orders 1..m, dB re 1 um."""
        ...


class OorIntervalLike(Protocol):
    """What :func:`evaluate` reads of an interval (:class:`~.uncertainty.OorInterval`)."""

    @property
    def confidence(self) -> float:
        """Two-sided confidence."""
        ...

    @property
    def runout_lower_m(self) -> float:
        """Lower run-out bound, m."""
        ...

    @property
    def runout_upper_m(self) -> float:
        """Upper run-out bound, m."""
        ...

    @property
    def level_lower_db(self) -> npt.ArrayLike:
        """Lower level bounds of orders 1..m, dB re 1 um."""
        ...

    @property
    def level_upper_db(self) -> npt.ArrayLike:
        """Upper level bounds, dB re 1 um."""
        ...


@dataclass(frozen=True)
class OrderSpeedLimits:
    """Order- and speed-dependent run-out thresholds (module docstring, limits file schema).

    Attributes:
        speeds_mps: Table speeds, increasing, shape ``(s,)``.
        orders: Table orders, increasing, shape ``(o,)``.
        runout_limit_m: Thresholds in m, shape ``(s, o)``; NaN where the table has no row.
        criterion: Criterion texts, shape ``(s, o)`` (object array, "" when not given).
        source: Where the table came from (file name), for messages.
        interpolation: ``"linear"`` or ``"nearest"`` in speed.
    """

    speeds_mps: FloatArray
    orders: npt.NDArray[np.int64]
    runout_limit_m: FloatArray
    criterion: npt.NDArray[np.object_]
    source: str = "<table>"
    interpolation: Literal["linear", "nearest"] = "linear"

    @classmethod
    def from_rows(
        cls,
        rows: list[tuple[float, int, float, str]],
        source: str = "<table>",
        interpolation: Literal["linear", "nearest"] = "linear",
    ) -> OrderSpeedLimits:
        """Build the table from ``(speed_mps, order, runout_limit_m, criterion)`` rows.

        Args:
            rows: The rows (validated by the caller or by :func:`load_order_speed_limits`).
            source: Name of the origin, for messages.
            interpolation: ``"linear"`` or ``"nearest"`` in speed.

        Returns:
            The table.

        Raises:
            InputError: On no rows, a duplicated (speed, order) pair or a bad interpolation.
        """
        if interpolation not in ("linear", "nearest"):
            raise InputError("interpolation", interpolation, "'linear' or 'nearest'")
        if not rows:
            raise InputError(source, "no rows", "at least one (speed, order, limit) row")
        speeds = np.unique([r[0] for r in rows])
        orders = np.unique([int(r[1]) for r in rows]).astype(np.int64)
        table = np.full((speeds.size, orders.size), np.nan)
        crit = np.full((speeds.size, orders.size), "", dtype=object)
        for v, o, lim, c in rows:
            i = int(np.searchsorted(speeds, v))
            j = int(np.searchsorted(orders, int(o)))
            if np.isfinite(table[i, j]):
                raise InputError(
                    source, f"speed {v * 3.6:g} km/h, order {o} twice", "one row per speed/order"
                )
            table[i, j] = lim
            crit[i, j] = c
        return cls(speeds, orders, table, crit, source, interpolation)

    def at_speed(self, speed_mps: float) -> tuple[npt.NDArray[np.int64], FloatArray, list[str]]:
        """Thresholds of every table order at a speed (interpolated, clamped at the ends).

        Args:
            speed_mps: Running speed in m/s (> 0).

        Returns:
            ``(orders, runout_limit_m, criterion)``; orders without any row are left out.

        Raises:
            InputError: If the speed is not a finite number > 0.
        """
        v = float(speed_mps)
        if not math.isfinite(v) or v <= 0.0:
            raise InputError("speed_mps", speed_mps, "a finite speed > 0 m/s")
        out_o: list[int] = []
        out_l: list[float] = []
        out_c: list[str] = []
        for j, order in enumerate(self.orders):
            have = np.isfinite(self.runout_limit_m[:, j])
            sp = self.speeds_mps[have]
            lim = self.runout_limit_m[have, j]
            crit = self.criterion[have, j]
            nearest = int(np.argmin(np.abs(sp - v)))
            if self.interpolation == "nearest" or sp.size == 1:
                value = float(lim[nearest])
            else:
                value = float(np.interp(v, sp, lim))
            out_o.append(int(order))
            out_l.append(value)
            out_c.append(str(crit[nearest]))
        return np.asarray(out_o, dtype=np.int64), np.asarray(out_l), out_c


@dataclass(frozen=True)
class RunoutLimits:
    """The limits a wheel is checked against.

    Attributes:
        depot_runout_m: Depot run-out limit in m (0.2 mm, seed 5.3).
        warn_fraction: WARN at this fraction of any limit, in (0, 1).
        order_speed: Optional order/speed thresholds (from the effects study).
    """

    depot_runout_m: float = DEFAULT_DEPOT_RUNOUT_M
    warn_fraction: float = DEFAULT_WARN_FRACTION
    order_speed: OrderSpeedLimits | None = field(default=None)

    def __post_init__(self) -> None:
        d = float(self.depot_runout_m)
        if not math.isfinite(d) or not 0.0 < d < _MAX_PLAUSIBLE_LIMIT_M:
            raise InputError(
                "depot_runout_m",
                self.depot_runout_m,
                "a run-out in m between 0 and 5e-3 (0.2 mm = 2e-4)",
            )
        w = float(self.warn_fraction)
        if not math.isfinite(w) or not 0.0 < w < 1.0:
            raise InputError("warn_fraction", self.warn_fraction, "a fraction in (0, 1)")


@dataclass(frozen=True)
class LimitCheck:
    """Result of :func:`evaluate`; unpacks as ``level, reason, limit_m = evaluate(...)``.

    Attributes:
        level: 0 OK, 1 WARN, 2 ERROR (the ReprofilingAlert constants).
        reason: Which limit decides and how, e.g. ``"run-out 0.25 mm >= depot limit 0.20 mm"``.
        limit_m: The deciding limit in m (the criterion with the highest value / limit).
        value_m: The run-out compared with it (whole wheel, or one order's 2 r_O), m.
        ratio: value_m / limit_m.
        warn_fraction: The WARN fraction used.
        order: The deciding order, 0 for the depot (whole-wheel) limit.
        ratio_lower: The largest lower bound / limit over the criteria (the interval's lower
            run-out or order run-out; ``ratio`` without an interval).
        ratio_upper: The largest upper bound / limit over the criteria.
        policy: :data:`ALERT_POLICIES`: ``"point"`` (``ratio`` decides WARN and ERROR),
            ``"upper_warn"`` (``ratio`` ERROR, ``ratio_upper`` WARN) or ``"interval"``
            (``ratio_lower`` ERROR, ``ratio_upper`` WARN; docs/decisions.md D45).
    """

    level: int
    reason: str
    limit_m: float
    value_m: float
    ratio: float
    warn_fraction: float
    order: int = 0
    ratio_lower: float = math.nan
    ratio_upper: float = math.nan
    policy: str = "point"

    def decision_ratios(self) -> tuple[float, float]:
        """(ratio against the ERROR threshold 1, ratio against the WARN threshold).

        ``(ratio, ratio)`` under the point policy or without bounds, ``(ratio, ratio_upper)``
        under ``upper_warn``, ``(ratio_lower, ratio_upper)`` under ``interval``.
        """
        if self.policy == "point" or math.isnan(self.ratio_lower) or math.isnan(self.ratio_upper):
            return self.ratio, self.ratio
        if self.policy == "upper_warn":
            return self.ratio, self.ratio_upper
        return self.ratio_lower, self.ratio_upper

    def __iter__(self) -> Iterator[Any]:
        """Yield ``level, reason, limit_m``."""
        return iter((self.level, self.reason, self.limit_m))


def _mm(x: float) -> str:
    return f"{x * 1e3:.2f} mm"


def _level(ratio: float, warn: float, ratio_upper: float | None = None) -> int:
    """2 when ``ratio`` >= 1, 1 when ``ratio_upper`` (default ``ratio``) >= ``warn``, else 0."""
    if ratio >= 1.0:
        return 2
    if (ratio if ratio_upper is None else ratio_upper) >= warn:
        return 1
    return 0


def alert_level(
    ratio_lower: float, ratio: float, ratio_upper: float, warn: float, policy: str
) -> int:
    """The data level (0 OK, 1 WARN, 2 ERROR) of one check under a policy (D45).

    ``point``: ERROR at ratio >= 1, WARN at ratio >= warn. ``upper_warn`` (the default): ERROR
    when the estimate reaches the limit, WARN when the upper bound reaches warn (ratio_upper
    >= warn: the wheel may be near or over the limit), so never fewer alarms than ``point``.
    ``interval``: ERROR only when the lower bound reaches the limit (exceeded beyond the
    interval's doubt), WARN as ``upper_warn``. The ratios are value / limit.

    Args:
        ratio_lower: Lower bound / limit.
        ratio: Estimate / limit.
        ratio_upper: Upper bound / limit.
        warn: The WARN fraction.
        policy: One of :data:`ALERT_POLICIES`.

    Returns:
        The level.

    Raises:
        InputError: An unknown policy.
    """
    if policy == "point":
        return _level(ratio, warn)
    if policy == "upper_warn":
        return _level(ratio, warn, ratio_upper)
    if policy == "interval":
        return _level(ratio_lower, warn, ratio_upper)
    raise InputError("alert_policy", policy, "one of " + ", ".join(ALERT_POLICIES))


def evaluate(
    estimate: OorLike,
    limits: RunoutLimits,
    speed_mps: float,
    *,
    interval: OorIntervalLike | None = None,
    policy: str = "point",
) -> LimitCheck:
    """Check a wheel's OOR against the depot limit and the order/speed limits.

    Every criterion gives a ratio value / limit: the whole-wheel run-out against the depot limit,
    and for every order with a threshold at ``speed_mps`` that order's run-out 2 r_O
    (r_O = 1 um x 10^(L_O / 20) from ``order_level_db``; orders that are NaN or not
    ``resolved`` are skipped) against it. The criterion with the highest ratio decides:
    level 2 (ERROR) at ratio >= 1, 1 (WARN) at ratio >= ``warn_fraction``, else 0 (OK).
    With an ``interval`` the same criteria are taken at its bounds (the run-out's, and each
    order's run-out from its level bounds): ``ratio_lower`` and ``ratio_upper`` are the
    largest over the criteria, and under ``policy="interval"`` the level is
    :func:`alert_level` of them (ERROR on the lower bound, WARN on the upper, D45).

    Args:
        estimate: The OOR (an :class:`~.estimate.OorEstimate`, or anything :class:`OorLike`).
        limits: The limits.
        speed_mps: The running speed in m/s at which the order limits are taken (> 0; ignored
            when there are no order limits).
        interval: The estimate's interval (an :class:`~.uncertainty.OorInterval`), or None.
        policy: ``"point"`` or ``"interval"`` (without an interval both are the point rule).

    Returns:
        :class:`LimitCheck` (iterable as ``(level, reason, limit_m)``).

    Raises:
        InputError: A run-out that is not a finite number >= 0, or a bad speed with order limits.
    """
    runout = float(estimate.runout_m)
    if not math.isfinite(runout) or runout < 0.0:
        raise InputError("runout_m", estimate.runout_m, "a finite run-out >= 0 m")
    warn = limits.warn_fraction
    best = LimitCheck(
        level=0,
        reason="",
        limit_m=limits.depot_runout_m,
        value_m=runout,
        ratio=runout / limits.depot_runout_m,
        warn_fraction=warn,
        order=0,
    )
    if policy not in ALERT_POLICIES:
        raise InputError("alert_policy", policy, "one of " + ", ".join(ALERT_POLICIES))
    lower_ratio = upper_ratio = runout / limits.depot_runout_m
    if interval is not None:
        lower_ratio = float(interval.runout_lower_m) / limits.depot_runout_m
        upper_ratio = float(interval.runout_upper_m) / limits.depot_runout_m
    if limits.order_speed is not None:
        orders, lim, crit = limits.order_speed.at_speed(speed_mps)
        level_db = np.asarray(estimate.order_level_db, dtype=np.float64)
        resolved = getattr(estimate, "resolved", None)
        mask = np.ones(level_db.shape, dtype=bool) if resolved is None else np.asarray(resolved)
        inside = orders <= level_db.size
        orders, lim = orders[inside], lim[inside]
        crit = [c for c, k in zip(crit, inside, strict=True) if k]
        if orders.size:
            lv = level_db[orders - 1]
            ok = np.isfinite(lv) & mask[orders - 1]
            order_runout = np.where(ok, 2.0 * _REF_M * 10.0 ** (np.where(ok, lv, 0.0) / 20.0), 0.0)
            ratios = np.where(ok, order_runout / lim, -np.inf)
            if interval is not None:
                for bound, which in (
                    (interval.level_lower_db, "lower"),
                    (interval.level_upper_db, "upper"),
                ):
                    b_all = np.asarray(bound, dtype=np.float64).reshape(-1)
                    if b_all.size < level_db.size:  # no level bounds: the point
                        b_all = level_db
                    b = b_all[orders - 1]
                    fine = ok & np.isfinite(b)
                    r_b = np.where(
                        fine, 2.0 * _REF_M * 10.0 ** (np.where(fine, b, 0.0) / 20.0) / lim, 0.0
                    )
                    if which == "lower":
                        lower_ratio = max(lower_ratio, float(r_b.max(initial=0.0)))
                    else:
                        upper_ratio = max(upper_ratio, float(r_b.max(initial=0.0)))
            else:
                finite = np.where(ok, ratios, 0.0)
                lower_ratio = max(lower_ratio, float(finite.max(initial=0.0)))
                upper_ratio = max(upper_ratio, float(finite.max(initial=0.0)))
            j = int(np.argmax(ratios))
            if ok[j] and ratios[j] > best.ratio:
                best = LimitCheck(
                    level=0,
                    reason=crit[j],  # filled below
                    limit_m=float(lim[j]),
                    value_m=float(order_runout[j]),
                    ratio=float(ratios[j]),
                    warn_fraction=warn,
                    order=int(orders[j]),
                )
    upper_ratio = max(upper_ratio, best.ratio)
    lower_ratio = min(lower_ratio, best.ratio) if interval is None else lower_ratio
    level = alert_level(lower_ratio, best.ratio, upper_ratio, warn, policy)
    if best.order == 0:
        subject = f"run-out {_mm(best.value_m)}"
        target = f"depot limit {_mm(best.limit_m)}"
    else:
        subject = (
            f"order {best.order} run-out {_mm(best.value_m)} (amplitude {_mm(best.value_m / 2)})"
        )
        target = f"threshold {_mm(best.limit_m)} at {float(speed_mps) * 3.6:.0f} km/h"
        if best.reason:
            target += f" ({best.reason})"
    pct = f"{warn * 100:.0f} % of "
    if interval is not None and policy != "point":
        conf = f"{float(interval.confidence) * 100:.0f} %"
        bounds = (
            f" ({conf} interval of the wheel's run-out {_mm(float(interval.runout_lower_m))}"
            f"..{_mm(float(interval.runout_upper_m))})"
        )
        if level == 2 and lower_ratio >= 1.0:
            reason = f"{subject}{bounds}: lower bound >= {target}"
        elif level == 2:
            reason = f"{subject}{bounds} >= {target} (not beyond doubt: lower bound below it)"
        elif level == 1:
            reason = f"{subject}{bounds}: upper bound >= {pct}{target}"
        else:
            reason = f"{subject}{bounds}: upper bound < {pct}{target}"
    elif level == 2:
        reason = f"{subject} >= {target}"
    elif level == 1:
        reason = f"{subject} >= {pct}{target}"
    else:
        reason = f"{subject} < {pct}{target}"
    return LimitCheck(
        level,
        reason,
        best.limit_m,
        best.value_m,
        best.ratio,
        warn,
        best.order,
        ratio_lower=lower_ratio,
        ratio_upper=upper_ratio,
        policy=policy,
    )


# --------------------------------------------------------------------------------------------
# limits file
# --------------------------------------------------------------------------------------------

_FIELDS = ("order", "runout_limit_m")
_SPEED_FIELDS = {"speed_kmh": 1.0 / 3.6, "speed_mps": 1.0}


def _row(src: str, where: str, rec: dict[str, Any]) -> tuple[float, int, float, str]:
    keys = set(rec)
    speed_keys = [k for k in _SPEED_FIELDS if k in keys]
    if len(speed_keys) != 1:
        raise ConfigError(
            src, f"{where} speed", sorted(keys), "exactly one of speed_kmh, speed_mps"
        )
    missing = [k for k in _FIELDS if k not in keys]
    if missing:
        raise ConfigError(
            src,
            f"{where} {missing[0]}",
            None,
            "a value (columns: speed_kmh or speed_mps, order, runout_limit_m[, criterion])",
        )
    sk = speed_keys[0]
    try:
        v = float(rec[sk]) * _SPEED_FIELDS[sk]
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v) or v <= 0.0:
        raise ConfigError(src, f"{where} {sk}", rec[sk], "a finite speed > 0")
    raw_o = rec["order"]
    try:
        of = float(raw_o)
    except (TypeError, ValueError):
        of = math.nan
    if not math.isfinite(of) or of < 1 or of != int(of):
        raise ConfigError(src, f"{where} order", raw_o, "an integer order >= 1")
    try:
        lim = float(rec["runout_limit_m"])
    except (TypeError, ValueError):
        lim = math.nan
    if not math.isfinite(lim) or lim <= 0.0:
        raise ConfigError(src, f"{where} runout_limit_m", rec["runout_limit_m"], "a run-out > 0 m")
    if lim >= _MAX_PLAUSIBLE_LIMIT_M:
        raise ConfigError(
            src,
            f"{where} runout_limit_m",
            rec["runout_limit_m"],
            "a run-out in m below 5e-3 (is it in mm? 0.2 mm = 2e-4 m)",
        )
    crit = rec.get("criterion")
    return v, int(of), lim, "" if crit is None else str(crit).strip()


def load_order_speed_limits(
    path: str | Path, interpolation: Literal["linear", "nearest"] = "linear"
) -> OrderSpeedLimits:
    """Read an order/speed limits file (CSV or YAML; schema in the module docstring).

    Args:
        path: ``.csv`` file, or ``.yaml`` / ``.yml`` file.
        interpolation: ``"linear"`` (default) or ``"nearest"`` in speed.

    Returns:
        :class:`OrderSpeedLimits`.

    Raises:
        ConfigError: Unreadable file, unknown suffix, missing or bad fields (the message names
            the file, the line or entry, the field and the value), duplicated (speed, order).
    """
    p = Path(path)
    src = str(p)
    try:
        text = p.read_text(encoding="utf-8-sig")
    except OSError as exc:
        raise ConfigError(src, "file", src, f"a readable limits file ({exc.strerror})") from exc
    rows: list[tuple[float, int, float, str]] = []
    suffix = p.suffix.lower()
    if suffix == ".csv":
        lines = [
            (n, line)
            for n, line in enumerate(text.splitlines(), start=1)
            if line.strip() and not line.lstrip().startswith("#")
        ]
        if not lines:
            raise ConfigError(src, "header", None, "a header line and data rows")
        header = [h.strip() for h in next(csv.reader([lines[0][1]]))]
        for n, line in lines[1:]:
            cells = [c.strip() for c in next(csv.reader([line]))]
            if len(cells) != len(header):
                raise ConfigError(
                    src, f"line {n}", line, f"{len(header)} cells ({', '.join(header)})"
                )
            rec = {h: c for h, c in zip(header, cells, strict=True) if c != "" or h == "criterion"}
            rows.append(_row(src, f"line {n}", rec))
    elif suffix in (".yaml", ".yml"):
        try:
            doc = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ConfigError(src, "file", "invalid YAML", f"YAML ({exc})") from exc
        entries = doc.get("order_speed_limits") if isinstance(doc, dict) else None
        if not isinstance(entries, list):
            raise ConfigError(src, "order_speed_limits", None, "a list of rows")
        for i, rec in enumerate(entries):
            if not isinstance(rec, dict):
                raise ConfigError(src, f"order_speed_limits[{i}]", rec, "a mapping")
            rows.append(_row(src, f"order_speed_limits[{i}]", rec))
    else:
        raise ConfigError(src, "file", p.suffix, "a .csv, .yaml or .yml limits file")
    try:
        return OrderSpeedLimits.from_rows(rows, src, interpolation)
    except ConfigError:
        raise
    except InputError as exc:
        raise ConfigError(src, "rows", exc.value, exc.expected) from exc
