"""Re-profiling alerts: per-wheel state machine with hysteresis and STALE, and a persisted log.

Pure Python/numpy, no ROS, no wall clock: every time is passed in by the caller (the node's
clock, or the bag's time on replay), in s.

States (the ReprofilingAlert constants): OK 0, WARN 1, ERROR 2, STALE 3.

Hysteresis. A :class:`~.limits.LimitCheck` gives the ratio of the deciding value to its limit
(run-out / depot limit, or an order's run-out / its threshold). The level rises as soon as the
ratio reaches a threshold (WARN at ``warn_fraction``, ERROR at 1), and falls only when the ratio
drops below the threshold times ``1 - hysteresis`` (default 0.05: an ERROR at 0.2 mm clears
below 0.19 mm, a WARN at 0.16 mm below 0.152 mm). An estimate that scatters around a threshold
by less than that band therefore raises once and never flaps.

STALE. :meth:`AlertStateMachine.check_stale` turns a wheel STALE when no data came for
``stale_timeout_s`` (data: an update, or :meth:`AlertStateMachine.touch` for a block that gives
no estimate yet); :meth:`AlertStateMachine.mark_stale` at once, with a reason (a frozen or dead
sensor, :mod:`~polywear_ros.programs.monitoring.faults`); the next data update leaves STALE (the
hysteresis level is remembered).

Persistence. :class:`AlertLog` appends every alert as one JSON line (flush and fsync per line,
so a killed node loses nothing that was reported) and reloads the last alert of every wheel on
restart; a truncated last line (a crash in the middle of a write) is dropped with a warning and
the file repaired, a corrupt line elsewhere is skipped with a warning. NaN is written as null.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import warnings
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path
from types import TracebackType
from typing import Any

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.limits import LimitCheck

__all__ = [
    "Alert",
    "AlertLevel",
    "AlertLog",
    "AlertLogWarning",
    "AlertStateMachine",
    "AlertTracker",
]


class AlertLevel(IntEnum):
    """Alert levels, the constants of the ReprofilingAlert message."""

    OK = 0
    WARN = 1
    ERROR = 2
    STALE = 3


class AlertLogWarning(UserWarning):
    """A line of an alert log could not be read (truncated or corrupt) and was skipped."""


@dataclass(frozen=True)
class Alert:
    """One alert of one wheel (maps onto ReprofilingAlert, plus the state needed to restore).

    Attributes:
        wheel_id: Wheel, e.g. ``"1L"``.
        level: 0 OK, 1 WARN, 2 ERROR, 3 STALE.
        reason: Human-readable reason (which limit, the values; or the STALE timeout).
        time_s: Time of the alert, s (the caller's clock).
        runout_m: Run-out of the wheel, m (NaN if unknown).
        runout_limit_m: The deciding limit, m.
        dominant_order: Dominant order (0 if unknown).
        dominant_order_level_db: Its level, dB re 1 um.
        speed_mps: Running speed, m/s (the window's mean).
        distance_to_limit_m: Forecast distance left until the limit, m (NaN if unknown).
        source: ``"estimated"``, ``"measured"`` or ``"simulated"``.
        ratio: Value / limit of the deciding criterion (NaN for STALE).
        data_level: The hysteresis level from the data (0..2); equals ``level`` unless STALE.
        last_data_time_s: Time of the last data update, s (NaN before any).
        changed: The level differs from the wheel's previous alert.
        speed_min_mps: Lowest speed in the estimate's window, m/s (NaN if unknown).
        speed_max_mps: Highest speed in the estimate's window, m/s (NaN if unknown).
        effective_radius_m: Effective rolling radius of the wheel's axle (distance / angle), m
            (NaN if unknown: no encoder and no wheel-locked rotation found).
        effective_radius_std_m: Its 1-sigma uncertainty, m (NaN if unknown).
        rotation_source: Where the window's rolling angle came from (``"encoder"``,
            ``"search"``, ``"speed"``, ``"prior"``, ``"none"``; ``""`` when not from the
            pipeline's own estimate, e.g. an external OOR or an older log line).
        distance_source: Where the window's distance came from (``"sleeper passing"``, ...,
            ``"speed signal"``: :class:`~polywear_ros.programs.monitoring.pipeline.
            AxleRotation`; ``""`` when unknown).
    """

    wheel_id: str
    level: int
    reason: str
    time_s: float
    runout_m: float = math.nan
    runout_limit_m: float = math.nan
    dominant_order: int = 0
    dominant_order_level_db: float = math.nan
    speed_mps: float = math.nan
    distance_to_limit_m: float = math.nan
    source: str = ""
    ratio: float = math.nan
    data_level: int = 0
    last_data_time_s: float = math.nan
    changed: bool = False
    speed_min_mps: float = math.nan
    speed_max_mps: float = math.nan
    effective_radius_m: float = math.nan
    effective_radius_std_m: float = math.nan
    rotation_source: str = ""
    distance_source: str = ""

    def to_json(self) -> str:
        """One JSON line (no newline); NaN and inf floats become null.

        Returns:
            The JSON text.
        """
        rec = {
            k: (None if isinstance(v, float) and not math.isfinite(v) else v)
            for k, v in dataclasses.asdict(self).items()
        }
        return json.dumps(rec, separators=(",", ":"), allow_nan=False)

    @classmethod
    def from_json(cls, text: str) -> Alert:
        """Parse a line written by :meth:`to_json` (null floats become NaN; unknown keys ignored).

        Args:
            text: One JSON line.

        Returns:
            The alert.

        Raises:
            ValueError: If the text is not a JSON object with at least wheel_id, level, time_s.
        """
        rec = json.loads(text)
        if not isinstance(rec, dict):
            raise ValueError("not a JSON object")
        kwargs: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            if f.name not in rec:
                continue
            v = rec[f.name]
            if f.type in ("float", float):
                v = math.nan if v is None else float(v)
            elif f.type in ("int", int):
                v = int(v)
            elif f.type in ("bool", bool):
                v = bool(v)
            else:
                v = str(v)
            kwargs[f.name] = v
        for key in ("wheel_id", "level", "reason", "time_s"):
            if key not in kwargs:
                raise ValueError(f"missing {key!r}")
        return cls(**kwargs)


def _mm(x: float) -> str:
    return f"{x * 1e3:.3f} mm"


class AlertStateMachine:
    """Alert state of one wheel (module docstring: hysteresis, STALE).

    Args:
        wheel_id: The wheel.
        hysteresis: Relative band below a threshold that must be crossed to lower the level
            (0 <= hysteresis < 1; 0.05 default).
        stale_timeout_s: Time without data after which the wheel is STALE, s (> 0).
        start_time_s: Optional time from which the STALE clock runs before the first data (a
            wheel that never reports becomes STALE); by default the clock starts at the first
            data.

    Raises:
        InputError: On a bad hysteresis or timeout.
    """

    def __init__(
        self,
        wheel_id: str,
        hysteresis: float = 0.05,
        stale_timeout_s: float = 60.0,
        start_time_s: float | None = None,
    ) -> None:
        h = float(hysteresis)
        if not math.isfinite(h) or not 0.0 <= h < 1.0:
            raise InputError("hysteresis", hysteresis, "a fraction in [0, 1)")
        to = float(stale_timeout_s)
        if not math.isfinite(to) or to <= 0.0:
            raise InputError("stale_timeout_s", stale_timeout_s, "a time > 0 s")
        self.wheel_id = str(wheel_id)
        self.hysteresis = h
        self.stale_timeout_s = to
        self._data_level = 0
        self._level = 0
        self._last_data_time = math.nan if start_time_s is None else float(start_time_s)
        self._last: Alert | None = None

    @property
    def level(self) -> int:
        """The current level (0..3)."""
        return self._level

    @property
    def last_alert(self) -> Alert | None:
        """The last alert produced (or restored), None before any."""
        return self._last

    def restore(self, alert: Alert) -> None:
        """Continue from a persisted alert of this wheel (restart of the node).

        Args:
            alert: The wheel's last alert (e.g. from :meth:`AlertLog.last_states`).

        Raises:
            InputError: If the alert belongs to another wheel.
        """
        if alert.wheel_id != self.wheel_id:
            raise InputError("alert.wheel_id", alert.wheel_id, f"the wheel {self.wheel_id!r}")
        self._level = int(alert.level)
        self._data_level = int(alert.data_level)
        self._last_data_time = float(alert.last_data_time_s)
        self._last = alert

    def update(
        self,
        check: LimitCheck,
        time_s: float,
        *,
        runout_m: float | None = None,
        dominant_order: int = 0,
        dominant_order_level_db: float = math.nan,
        speed_mps: float = math.nan,
        distance_to_limit_m: float = math.nan,
        source: str = "estimated",
        speed_min_mps: float = math.nan,
        speed_max_mps: float = math.nan,
        effective_radius_m: float = math.nan,
        effective_radius_std_m: float = math.nan,
        rotation_source: str = "",
        distance_source: str = "",
    ) -> Alert:
        """Feed a new limit check (new data) and get the wheel's alert.

        Args:
            check: Result of :func:`~.limits.evaluate` for the new estimate.
            time_s: Time of the data, s.
            runout_m: The wheel's run-out, m (default: the check's value when the depot limit
                decides, else NaN; pass the estimate's run-out).
            dominant_order: Dominant order of the estimate.
            dominant_order_level_db: Its level, dB re 1 um.
            speed_mps: Speed of the data, m/s.
            distance_to_limit_m: Forecast distance to the limit, m.
            source: Origin of the OOR (``"estimated"``, ``"measured"``, ``"simulated"``).
            speed_min_mps: Lowest speed of the data's window, m/s.
            speed_max_mps: Highest speed of the data's window, m/s.
            effective_radius_m: Effective rolling radius of the wheel's axle, m.
            effective_radius_std_m: Its 1-sigma uncertainty, m.
            rotation_source: Where the window's rolling angle came from ("" unknown).
            distance_source: Where the window's distance came from ("" unknown).

        Returns:
            The alert (``changed`` says whether the level moved).

        Raises:
            InputError: If ``time_s`` is not finite or the check's ratio is NaN.
        """
        t = float(time_s)
        if not math.isfinite(t):
            raise InputError("time_s", time_s, "a finite time in s")
        r = float(check.ratio)
        if math.isnan(r):
            raise InputError("check.ratio", check.ratio, "a number (value / limit)")
        warn = float(check.warn_fraction)
        raw = 2 if r >= 1.0 else (1 if r >= warn else 0)
        thresholds = {1: warn, 2: 1.0}
        held = self._data_level
        while held > raw and r < thresholds[held] * (1.0 - self.hysteresis):
            held -= 1
        new = max(raw, held)
        reason = check.reason
        if new > raw:
            name = AlertLevel(new).name
            clear = thresholds[new] * (1.0 - self.hysteresis)
            reason += (
                f"; {name} held (hysteresis): clears below {clear * 100:.0f} % of the limit "
                f"({_mm(clear * check.limit_m)})"
            )
        previous = self._level
        self._data_level = new
        self._level = new
        self._last_data_time = t
        rout = (check.value_m if check.order == 0 else math.nan) if runout_m is None else runout_m
        alert = Alert(
            wheel_id=self.wheel_id,
            level=new,
            reason=reason,
            time_s=t,
            runout_m=float(rout),
            runout_limit_m=float(check.limit_m),
            dominant_order=int(dominant_order),
            dominant_order_level_db=float(dominant_order_level_db),
            speed_mps=float(speed_mps),
            distance_to_limit_m=float(distance_to_limit_m),
            source=str(source),
            ratio=r,
            data_level=new,
            last_data_time_s=t,
            changed=self._last is None or new != previous,
            speed_min_mps=float(speed_min_mps),
            speed_max_mps=float(speed_max_mps),
            effective_radius_m=float(effective_radius_m),
            effective_radius_std_m=float(effective_radius_std_m),
            rotation_source=str(rotation_source),
            distance_source=str(distance_source),
        )
        self._last = alert
        return alert

    def touch(self, time_s: float) -> None:
        """Data of the wheel arrived that gives no estimate yet (a block inside a hop).

        Restarts the STALE clock only: the level, the alert and the log are unchanged (a wheel
        that is STALE leaves it at its next update). Without this a wheel whose estimates are
        further apart than ``stale_timeout_s`` (a long hop at low speed) would turn STALE while
        its data keep coming. Not persisted: after a restart the clock runs from the last
        logged alert.

        Args:
            time_s: Time of the data, s (same clock as the updates); NaN is ignored.
        """
        t = float(time_s)
        if math.isfinite(t) and not (t <= self._last_data_time):
            self._last_data_time = t

    def check_stale(self, now_s: float) -> Alert | None:
        """Turn STALE when no data came for ``stale_timeout_s`` (an alert once, at the change).

        Args:
            now_s: The current time, s (same clock as the updates).

        Returns:
            The STALE alert when the wheel just became STALE, else None.

        Raises:
            InputError: If ``now_s`` is not finite.
        """
        now = float(now_s)
        if not math.isfinite(now):
            raise InputError("now_s", now_s, "a finite time in s")
        if self._level == AlertLevel.STALE or math.isnan(self._last_data_time):
            return None
        silent = now - self._last_data_time
        if silent < self.stale_timeout_s:
            return None
        return self._stale(
            now,
            f"no data for {silent:.1f} s (timeout {self.stale_timeout_s:g} s); last level "
            f"{AlertLevel(self._data_level).name}",
        )

    def mark_stale(self, time_s: float, reason: str) -> Alert | None:
        """Turn STALE now, with a reason (a sensor fault: the wheel's data are not usable).

        Unlike :meth:`check_stale` this does not wait for ``stale_timeout_s``; the wheel leaves
        STALE at its next data update, as after a timeout.

        Args:
            time_s: The current time, s.
            reason: Why (e.g. the channel's fault); the last data level is appended.

        Returns:
            The STALE alert when the wheel just became STALE, else None (it already was).

        Raises:
            InputError: If ``time_s`` is not finite.
        """
        now = float(time_s)
        if not math.isfinite(now):
            raise InputError("time_s", time_s, "a finite time in s")
        if self._level == AlertLevel.STALE:
            return None
        return self._stale(now, f"{reason}; last level {AlertLevel(self._data_level).name}")

    def _stale(self, now: float, reason: str) -> Alert:
        last = self._last
        self._level = int(AlertLevel.STALE)
        alert = Alert(
            wheel_id=self.wheel_id,
            level=int(AlertLevel.STALE),
            reason=reason,
            time_s=now,
            runout_m=last.runout_m if last else math.nan,
            runout_limit_m=last.runout_limit_m if last else math.nan,
            dominant_order=last.dominant_order if last else 0,
            dominant_order_level_db=last.dominant_order_level_db if last else math.nan,
            speed_mps=last.speed_mps if last else math.nan,
            distance_to_limit_m=last.distance_to_limit_m if last else math.nan,
            source=last.source if last else "",
            ratio=math.nan,
            data_level=self._data_level,
            last_data_time_s=self._last_data_time,
            changed=True,
            # what the last data said about the window (kept, like the run-out)
            speed_min_mps=last.speed_min_mps if last else math.nan,
            speed_max_mps=last.speed_max_mps if last else math.nan,
            effective_radius_m=last.effective_radius_m if last else math.nan,
            effective_radius_std_m=last.effective_radius_std_m if last else math.nan,
            rotation_source=last.rotation_source if last else "",
            distance_source=last.distance_source if last else "",
        )
        self._last = alert
        return alert


class AlertLog:
    """Append-only JSONL alert log with restart recovery (module docstring).

    Args:
        path: The log file (created with its parent directories if missing).

    Raises:
        InputError: If the file cannot be opened for appending.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._last: dict[str, Alert] = {}
        self.path.parent.mkdir(parents=True, exist_ok=True)
        if self.path.exists():
            for alert in self.read(self.path, repair=True):
                self._last[alert.wheel_id] = alert
        try:
            self._fh = self.path.open("a", encoding="utf-8")
        except OSError as exc:
            raise InputError("path", str(self.path), f"a writable file ({exc.strerror})") from exc

    @staticmethod
    def read(path: str | Path, repair: bool = False) -> list[Alert]:
        """All readable alerts of a log, in order.

        A last line without its newline that does not parse is a truncated write: it is skipped
        with an :class:`AlertLogWarning` (and, with ``repair``, cut off the file so that the
        next append starts on a clean line). Any other unreadable line is skipped with a warning.

        Args:
            path: The log file.
            repair: Truncate a partial last line from the file.

        Returns:
            The alerts.
        """
        p = Path(path)
        data = p.read_bytes()
        out: list[Alert] = []
        pos = 0
        for raw in data.splitlines(keepends=True):
            start = pos
            pos += len(raw)
            line = raw.strip()
            if not line:
                continue
            try:
                out.append(Alert.from_json(line.decode("utf-8")))
            except (ValueError, UnicodeDecodeError, TypeError) as exc:
                truncated = pos == len(data) and not raw.endswith(b"\n")
                what = "truncated last line" if truncated else "corrupt line"
                warnings.warn(
                    f"{p}: {what} at byte {start} skipped ({exc})", AlertLogWarning, stacklevel=2
                )
                if truncated and repair:
                    with p.open("r+b") as fh:
                        fh.truncate(start)
                        fh.flush()
                        os.fsync(fh.fileno())
        if repair and data and not data.endswith(b"\n") and out and p.stat().st_size == len(data):
            # last line complete JSON but the newline was lost: add it
            with p.open("ab") as fh:
                fh.write(b"\n")
                fh.flush()
                os.fsync(fh.fileno())
        return out

    def append(self, alert: Alert) -> None:
        """Write one alert (one line; flush and fsync before returning).

        Args:
            alert: The alert.
        """
        self._fh.write(alert.to_json() + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self._last[alert.wheel_id] = alert

    def last_states(self) -> dict[str, Alert]:
        """The last alert of every wheel in the log (including this session's appends).

        Returns:
            Mapping wheel_id -> Alert.
        """
        return dict(self._last)

    def close(self) -> None:
        """Close the file."""
        if not self._fh.closed:
            self._fh.close()

    def __enter__(self) -> AlertLog:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


class AlertTracker:
    """Alert state machines of all wheels, restored from and written to an :class:`AlertLog`.

    Args:
        hysteresis: See :class:`AlertStateMachine`.
        stale_timeout_s: See :class:`AlertStateMachine`.
        log: Optional log: the machines start from its last state per wheel, and every alert
            produced is appended (``changes_only``: only alerts whose level changed).
        changes_only: Log only level changes (the node still publishes every alert).
    """

    def __init__(
        self,
        hysteresis: float = 0.05,
        stale_timeout_s: float = 60.0,
        log: AlertLog | None = None,
        changes_only: bool = False,
    ) -> None:
        self.hysteresis = hysteresis
        self.stale_timeout_s = stale_timeout_s
        self.log = log
        self.changes_only = changes_only
        self._machines: dict[str, AlertStateMachine] = {}
        if log is not None:
            for wheel, alert in log.last_states().items():
                self.machine(wheel).restore(alert)

    def machine(self, wheel_id: str) -> AlertStateMachine:
        """The state machine of a wheel (created on first use).

        Args:
            wheel_id: The wheel.

        Returns:
            Its :class:`AlertStateMachine`.
        """
        m = self._machines.get(wheel_id)
        if m is None:
            m = AlertStateMachine(wheel_id, self.hysteresis, self.stale_timeout_s)
            self._machines[wheel_id] = m
        return m

    def _emit(self, alert: Alert) -> Alert:
        if self.log is not None and (alert.changed or not self.changes_only):
            self.log.append(alert)
        return alert

    def update(self, wheel_id: str, check: LimitCheck, time_s: float, **info: Any) -> Alert:
        """:meth:`AlertStateMachine.update` of one wheel, logged.

        Args:
            wheel_id: The wheel.
            check: Its limit check.
            time_s: Time of the data, s.
            **info: Keyword arguments of :meth:`AlertStateMachine.update`.

        Returns:
            The alert.
        """
        return self._emit(self.machine(wheel_id).update(check, time_s, **info))

    def touch(self, wheel_id: str, time_s: float) -> None:
        """:meth:`AlertStateMachine.touch` of one wheel (data without an estimate).

        Args:
            wheel_id: The wheel.
            time_s: Time of the data, s.
        """
        self.machine(wheel_id).touch(time_s)

    def mark_stale(self, wheel_id: str, time_s: float, reason: str) -> Alert | None:
        """:meth:`AlertStateMachine.mark_stale` of one wheel (a sensor fault), logged.

        Args:
            wheel_id: The wheel.
            time_s: The current time, s.
            reason: Why.

        Returns:
            The STALE alert when the wheel just became STALE, else None.
        """
        a = self.machine(wheel_id).mark_stale(time_s, reason)
        return None if a is None else self._emit(a)

    def check_stale(self, now_s: float) -> list[Alert]:
        """:meth:`AlertStateMachine.check_stale` of every wheel; the new STALE alerts, logged.

        Args:
            now_s: The current time, s.

        Returns:
            Alerts of the wheels that just became STALE.
        """
        out = []
        for m in self._machines.values():
            a = m.check_stale(now_s)
            if a is not None:
                out.append(self._emit(a))
        return out

    def states(self) -> dict[str, Alert]:
        """Last alert of every known wheel.

        Returns:
            Mapping wheel_id -> Alert (wheels without any alert yet are left out).
        """
        return {w: m.last_alert for w, m in self._machines.items() if m.last_alert is not None}
