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

Persistence. :class:`AlertLog` appends every alert as one JSON line (fsync per line, so a
killed node loses nothing that was reported) and reloads the last alert of every wheel on
restart. Every line is range-checked; a bad one, or a truncated last line (a crash in the middle
of a write), is moved to ``<log>.quarantine`` with a warning; a file that is not an alert log
is refused untouched; the log rotates by size or age; a failed write (full disk) goes to a
bounded backlog, retried (docs/decisions.md D42). NaN is written as null.
"""

from __future__ import annotations

import dataclasses
import json
import math
import os
import stat
import warnings
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass
from enum import IntEnum
from pathlib import Path
from types import TracebackType
from typing import Any

from polywear_ros.core.errors import InputError
from polywear_ros.io.files import FILE_MODE, append_exact, open_append, replace_atomically
from polywear_ros.programs.monitoring.limits import LimitCheck

__all__ = [
    "Alert",
    "AlertLevel",
    "AlertLog",
    "AlertLogStatus",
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


_LEVELS = frozenset(int(x) for x in AlertLevel)
_INT64_MIN = -(2**63)
_INT64_MAX = 2**63 - 1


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
        runout_lower_m: Lower bound of the run-out's interval, m (NaN: no interval).
        runout_upper_m: Upper bound, m (NaN: no interval).
        dominant_order_level_lower_db: Lower bound of the dominant order's level, dB re 1 um.
        dominant_order_level_upper_db: Its upper bound, dB re 1 um.
        interval_confidence: Two-sided confidence of the interval (NaN: none).
        model_id: The FRF model's identified values when it was calibrated (``""``: the
            configured model).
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
    runout_lower_m: float = math.nan
    runout_upper_m: float = math.nan
    dominant_order_level_lower_db: float = math.nan
    dominant_order_level_upper_db: float = math.nan
    interval_confidence: float = math.nan
    model_id: str = ""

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
    def from_json(cls, text: str, wheel_ok: Callable[[str], bool] | None = None) -> Alert:
        """Parse and range-check a line written by :meth:`to_json` (D42).

        Null floats become NaN; unknown keys are ignored (a newer writer). Checked: ``level``
        is an :class:`AlertLevel`, ``data_level`` 0..2, integers are JSON integers within
        int64 (``1e309`` is not), floats are finite numbers or null, strings are strings,
        ``changed`` is a boolean, ``time_s`` is finite, and the wheel id is accepted by
        ``wheel_ok``.

        Args:
            text: One JSON line.
            wheel_ok: Optional check of the wheel id (the configured map or pattern).

        Returns:
            The alert.

        Raises:
            ValueError: If the text is not such a JSON object (the message says which field).
        """
        rec = json.loads(text)
        if not isinstance(rec, dict):
            raise ValueError("not a JSON object")
        kwargs: dict[str, Any] = {}
        for f in dataclasses.fields(cls):
            if f.name not in rec:
                continue
            v = rec[f.name]
            kind = f.type if isinstance(f.type, str) else getattr(f.type, "__name__", "")
            if kind == "float":
                if v is None:
                    v = math.nan
                elif isinstance(v, bool) or not isinstance(v, (int, float)):
                    raise ValueError(f"{f.name} {v!r:.40} is not a number")
                else:
                    v = float(v)
                    if not math.isfinite(v):
                        raise ValueError(f"{f.name} {v!r} is not finite")
            elif kind == "int":
                if isinstance(v, bool) or not isinstance(v, int):
                    raise ValueError(f"{f.name} {v!r:.40} is not an integer")
                if not _INT64_MIN <= v <= _INT64_MAX:
                    raise ValueError(f"{f.name} {v:.3g} is outside int64")
            elif kind == "bool":
                if not isinstance(v, bool):
                    raise ValueError(f"{f.name} {v!r:.40} is not a boolean")
            elif not isinstance(v, str):
                raise ValueError(f"{f.name} {v!r:.40} is not a string")
            kwargs[f.name] = v
        for key in ("wheel_id", "level", "reason", "time_s"):
            if key not in kwargs:
                raise ValueError(f"missing {key!r}")
        if kwargs["level"] not in _LEVELS:
            raise ValueError(f"level {kwargs['level']} is not an AlertLevel (0..3)")
        if not 0 <= kwargs.get("data_level", 0) <= 2:
            raise ValueError(f"data_level {kwargs['data_level']} is not a data level (0..2)")
        if not math.isfinite(kwargs["time_s"]):
            raise ValueError("time_s is null (a finite time is required)")
        if wheel_ok is not None and not wheel_ok(kwargs["wheel_id"]):
            raise ValueError(f"wheel id {kwargs['wheel_id']!r:.40} is not a configured wheel")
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
        runout_lower_m: float = math.nan,
        runout_upper_m: float = math.nan,
        dominant_order_level_lower_db: float = math.nan,
        dominant_order_level_upper_db: float = math.nan,
        interval_confidence: float = math.nan,
        model_id: str = "",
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
            runout_lower_m: Lower bound of the run-out's interval, m (NaN: none).
            runout_upper_m: Upper bound, m.
            dominant_order_level_lower_db: Lower bound of the dominant order's level, dB.
            dominant_order_level_upper_db: Its upper bound, dB.
            interval_confidence: The interval's two-sided confidence.
            model_id: The calibrated model's identified values ("" configured model).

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
        # the ratio each threshold is judged on: the estimate's (point policy) or the
        # interval's lower bound for ERROR and upper bound for WARN (D45)
        r_error, r_warn = check.decision_ratios()
        raw = 2 if r_error >= 1.0 else (1 if r_warn >= warn else 0)
        thresholds = {1: warn, 2: 1.0}
        judged = {1: r_warn, 2: r_error}
        held = self._data_level
        while held > raw and judged[held] < thresholds[held] * (1.0 - self.hysteresis):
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
            runout_lower_m=float(runout_lower_m),
            runout_upper_m=float(runout_upper_m),
            dominant_order_level_lower_db=float(dominant_order_level_lower_db),
            dominant_order_level_upper_db=float(dominant_order_level_upper_db),
            interval_confidence=float(interval_confidence),
            model_id=str(model_id),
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


@dataclass(frozen=True)
class AlertLogStatus:
    """How the alert log's writes are going (the node's ``log`` status on /diagnostics).

    Attributes:
        ok: The last write succeeded and nothing waits in the backlog.
        message: Human-readable state (the error, the backlog, the losses).
        backlog_lines: Lines kept in memory, waiting for the disk.
        lost_lines: Lines dropped since the start because the backlog was full.
        write_errors: Failed write attempts since the start.
    """

    ok: bool
    message: str
    backlog_lines: int
    lost_lines: int
    write_errors: int


#: The first bytes of every line :meth:`Alert.to_json` writes (the log's signature).
_SIGNATURE = b'{"wheel_id":'
#: A longer line is not one of ours (a reason is a sentence; the whole alert is < 2 kB).
_MAX_LINE_BYTES = 65536


class AlertLog:
    """Append-only JSONL alert log with restart recovery (module docstring, D42).

    Restore. The file must be the node's own log: a directory, or a file whose first line is
    neither a JSON object with ``wheel_id``, ``level`` and ``time_s`` nor the start of one
    (``{"wheel_id":``, a crash during the very first write), is refused and never written to.
    Every line is range-checked (:meth:`Alert.from_json`); a bad line, or a truncated last
    line, is appended to ``<log>.quarantine`` and the log is rewritten without it (through a
    temporary file and a rename), with an :class:`AlertLogWarning` and a text in
    :attr:`restore_warnings`. The good lines are restored. States missing from the current
    file are taken from the newest rotated file ``<log>.1``.

    Rotation. Before a line that would take the file past ``max_bytes`` (0: never), or when
    the alert's time is ``max_age_s`` (0: never) after the file was started (the caller's
    clock), the file is renamed ``<log>.1`` (``.1`` to ``.2``, ... up to ``keep``; the oldest
    is deleted) and the new file starts with the last alert of every wheel, so that the
    current file alone restores every state.

    Full disk. A failed write (ENOSPC, EFBIG, EIO) is cut back off the file and never
    raised: the line joins an in-memory backlog of at most ``backlog_lines`` lines (the
    oldest dropped and counted in :attr:`status` ``lost_lines`` beyond), retried before the
    next line and on :meth:`retry`. The in-memory states always follow the alerts.

    Files are created with mode 0640 whatever the umask (:mod:`polywear_ros.io.files`).

    Args:
        path: The log file (created with its parent directories if missing).
        max_bytes: Size that starts a new file, bytes (0: never).
        max_age_s: Age of the current file (alert time since its first line) that starts a
            new file, s (0: never).
        keep: Rotated files kept (``<log>.1`` newest .. ``<log>.<keep>``; 0: none kept).
        backlog_lines: Lines kept in memory while the disk refuses writes (>= 1).
        wheel_ok: Optional check of restored wheel ids (the configured map or pattern); a
            line of another wheel is quarantined.

    Raises:
        InputError: Named ``alert_log``: the path is not an alert log (directory, other
            format), or it cannot be opened for appending, or a bad option.
    """

    def __init__(
        self,
        path: str | Path,
        *,
        max_bytes: int = 0,
        max_age_s: float = 0.0,
        keep: int = 5,
        backlog_lines: int = 10000,
        wheel_ok: Callable[[str], bool] | None = None,
    ) -> None:
        self.path = Path(path)
        if int(max_bytes) < 0:
            raise InputError("alert_log_max_bytes", max_bytes, "a size >= 0 bytes (0: never)")
        if not (math.isfinite(float(max_age_s)) and float(max_age_s) >= 0.0):
            raise InputError("alert_log_max_age_s", max_age_s, "an age >= 0 s (0: never)")
        if int(keep) < 0:
            raise InputError("alert_log_keep", keep, "a count >= 0")
        if int(backlog_lines) < 1:
            raise InputError("alert_log_backlog_lines", backlog_lines, "a count >= 1")
        self.max_bytes = int(max_bytes)
        self.max_age_s = float(max_age_s)
        self.keep = int(keep)
        self.backlog_max = int(backlog_lines)
        self.wheel_ok = wheel_ok
        self.restore_warnings: list[str] = []
        self._last: dict[str, Alert] = {}
        self._backlog: deque[tuple[float, bytes]] = deque()
        self._lost = 0
        self._errors = 0
        self._error = ""
        self._fd = -1
        self._closed = False
        _check_is_alert_log(self.path)
        try:
            self.path.parent.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise InputError(
                "alert_log", str(self.path), f"a file in a writable folder ({exc.strerror})"
            ) from exc
        self._first_time = math.nan
        if self.path.exists():
            self._restore()
        try:
            self._fd = open_append(self.path)
        except OSError as exc:
            raise InputError(
                "alert_log", str(self.path), f"a writable file ({exc.strerror})"
            ) from exc
        self._size = os.fstat(self._fd).st_size
        self._snapshot_size = 0

    # -- restore ------------------------------------------------------------------------------

    def _warn(self, text: str) -> None:
        self.restore_warnings.append(text)
        warnings.warn(text, AlertLogWarning, stacklevel=3)

    def _restore(self) -> None:
        alerts, good, bad = _scan(self.path, self.wheel_ok)
        for start, what, reason, _ in bad:
            self._warn(f"{self.path}: {what} at byte {start} quarantined ({reason})")
        if bad:
            self._quarantine(good, bad)
        elif good and not good[-1].endswith(b"\n"):
            # the last line is complete JSON but its newline was lost: add it
            try:
                fd = open_append(self.path)
                try:
                    append_exact(fd, b"\n")
                finally:
                    os.close(fd)
            except OSError as exc:
                self._warn(f"{self.path}: newline not added ({exc.strerror})")
        for alert in alerts:
            self._last[alert.wheel_id] = alert
        current = set(self._last)
        if alerts:
            self._first_time = alerts[0].time_s
        older = self.path.with_name(self.path.name + ".1")
        if older.is_file():
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", AlertLogWarning)  # read-only, already rotated
                previous = _scan(older, self.wheel_ok)[0]
            for alert in previous:  # the newest state of each wheel the current file lacks
                if alert.wheel_id not in current:
                    self._last[alert.wheel_id] = alert

    def _quarantine(self, good: list[bytes], bad: list[tuple[int, str, str, bytes]]) -> None:
        qpath = self.path.with_name(self.path.name + ".quarantine")
        text = b"".join(raw if raw.endswith(b"\n") else raw + b"\n" for *_, raw in bad)
        try:
            fd = open_append(qpath)
            try:
                append_exact(fd, text)
            finally:
                os.close(fd)
        except OSError as exc:
            # the bad lines stay in the log (skipped again at the next start), nothing is lost
            self._warn(f"{qpath}: not written ({exc.strerror}); the bad line(s) stay in the log")
            return
        body = b"".join(raw if raw.endswith(b"\n") else raw + b"\n" for raw in good)
        mode = stat.S_IMODE(self.path.stat().st_mode) & FILE_MODE
        try:
            replace_atomically(self.path, lambda fh: fh.write(body), mode=mode)
        except OSError as exc:
            self._warn(
                f"{self.path}: not rewritten without the quarantined line(s) ({exc.strerror})"
            )

    @staticmethod
    def read(
        path: str | Path, repair: bool = False, wheel_ok: Callable[[str], bool] | None = None
    ) -> list[Alert]:
        """All readable alerts of a log, in order.

        A line that does not pass :meth:`Alert.from_json` is skipped with an
        :class:`AlertLogWarning` ("truncated last line" for a last line without its newline,
        else "corrupt line"); with ``repair`` it is moved to the quarantine file (the
        :class:`AlertLog` restore, which also refuses a file that is not an alert log).

        Args:
            path: The log file.
            repair: Quarantine the bad lines (rewrite the log without them).
            wheel_ok: Optional check of the wheel ids.

        Returns:
            The alerts.

        Raises:
            InputError: With ``repair``, if the path is not an alert log.
        """
        if repair:
            log = AlertLog(path, wheel_ok=wheel_ok)
            log.close()
        alerts, _, bad = _scan(Path(path), wheel_ok)
        for start, what, reason, _ in bad:
            warnings.warn(
                f"{path}: {what} at byte {start} skipped ({reason})", AlertLogWarning, stacklevel=2
            )
        return alerts

    # -- writing ------------------------------------------------------------------------------

    def append(self, alert: Alert) -> bool:
        """Write one alert (one line; fsync before returning), or keep it in the backlog.

        Never raises on an I/O error (class docstring: full disk); see :attr:`status`.

        Args:
            alert: The alert.

        Returns:
            True when the line (and any backlog before it) is on disk.
        """
        self._last[alert.wheel_id] = alert
        if len(self._backlog) >= self.backlog_max:
            self._backlog.popleft()
            self._lost += 1
        self._backlog.append((float(alert.time_s), (alert.to_json() + "\n").encode("utf-8")))
        return self.retry()

    def retry(self) -> bool:
        """Write the backlog (on a timer while the disk refuses writes).

        Returns:
            True when nothing is left in the backlog.
        """
        if self._closed:
            return not self._backlog
        if self._fd < 0:  # a rotation could not reopen the file
            if not self._backlog:
                return True
            try:
                self._fd = open_append(self.path)
                self._size = os.fstat(self._fd).st_size
            except OSError as exc:
                self._errors += 1
                self._error = f"{exc.strerror or exc} (errno {exc.errno})"
                return False
        while self._backlog:
            time_s, line = self._backlog[0]
            try:
                if self._due(time_s, len(line)):
                    self._rotate(time_s)
                append_exact(self._fd, line)
            except OSError as exc:
                self._errors += 1
                self._error = f"{exc.strerror or exc} (errno {exc.errno})"
                return False
            self._backlog.popleft()
            self._size += len(line)
            if math.isnan(self._first_time):
                self._first_time = time_s
        self._error = ""
        return True

    def _due(self, time_s: float, n: int) -> bool:
        if self._size <= self._snapshot_size:
            return False  # nothing but the snapshot: a new file would not be smaller
        if self.max_bytes and self._size + n > self.max_bytes:
            return True
        return bool(
            self.max_age_s
            and math.isfinite(self._first_time)
            and math.isfinite(time_s)
            and time_s - self._first_time >= self.max_age_s
        )

    def _rotate(self, time_s: float) -> None:
        """Rename the current file to ``.1`` (shifting the older ones) and start a new one."""
        os.close(self._fd)
        self._fd = -1
        name = self.path.name
        try:
            if self.keep == 0:
                self.path.unlink()
            else:
                for i in range(self.keep - 1, 0, -1):
                    src = self.path.with_name(f"{name}.{i}")
                    if src.exists():
                        src.replace(self.path.with_name(f"{name}.{i + 1}"))
                self.path.replace(self.path.with_name(f"{name}.1"))
        finally:
            self._fd = open_append(self.path)
            self._size = os.fstat(self._fd).st_size
        # the wheels with lines in the backlog get them right after the snapshot
        pending = {json.loads(line)["wheel_id"] for _, line in self._backlog}
        snapshot = b"".join(
            (a.to_json() + "\n").encode("utf-8")
            for w, a in sorted(self._last.items())
            if w not in pending
        )
        self._first_time = time_s
        self._snapshot_size = self._size
        if snapshot:  # a failure here leaves the wheels to <log>.1 at the next restore
            append_exact(self._fd, snapshot)
        self._size += len(snapshot)
        self._snapshot_size = self._size

    @property
    def status(self) -> AlertLogStatus:
        """The state of the writes (for /diagnostics)."""
        n = len(self._backlog)
        if self._error:
            message = f"{self.path}: write failed: {self._error}; {n} line(s) in the backlog"
        elif n:
            message = f"{self.path}: {n} line(s) in the backlog"
        else:
            message = f"{self.path}: written"
        if self._lost:
            message += f"; {self._lost} line(s) lost (backlog of {self.backlog_max} full)"
        return AlertLogStatus(not self._error and n == 0, message, n, self._lost, self._errors)

    def last_states(self) -> dict[str, Alert]:
        """The last alert of every wheel in the log (including this session's appends).

        Returns:
            Mapping wheel_id -> Alert.
        """
        return dict(self._last)

    def close(self) -> None:
        """Write what the backlog holds if the disk allows, and close the file."""
        if self._closed:
            return
        if self._backlog and not self.retry():
            warnings.warn(
                f"{self.path}: closed with {len(self._backlog)} line(s) not written "
                f"({self._error})",
                AlertLogWarning,
                stacklevel=2,
            )
        self._closed = True
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> AlertLog:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()


def _check_is_alert_log(path: Path) -> None:
    """Refuse a path that is not an alert log (nothing is opened for writing)."""
    expected = (
        "a JSONL alert log (lines of JSON objects with wheel_id, level, time_s) or a new file"
    )
    if path.exists() and not path.is_file():
        kind = "a directory" if path.is_dir() else "not a regular file"
        raise InputError("alert_log", str(path), f"{expected}; it is {kind}")
    if not path.exists():
        return
    try:
        with path.open("rb") as fh:
            head = fh.read(_MAX_LINE_BYTES + 1)
    except OSError as exc:
        raise InputError("alert_log", str(path), f"{expected} ({exc.strerror})") from exc
    first = head.lstrip(b" \t\r\n").split(b"\n", 1)[0].strip()
    if not first:
        return  # empty
    if first.startswith(_SIGNATURE):
        return
    try:
        rec = json.loads(first.decode("utf-8"))
    except (ValueError, UnicodeDecodeError):
        rec = None
    if isinstance(rec, dict) and {"wheel_id", "level", "time_s"} <= rec.keys():
        return
    raise InputError(
        "alert_log", str(path), f"{expected}; its first line is {first[:60]!r} (left untouched)"
    )


def _scan(
    path: Path, wheel_ok: Callable[[str], bool] | None
) -> tuple[list[Alert], list[bytes], list[tuple[int, str, str, bytes]]]:
    """The alerts, the good raw lines and the bad ones (byte offset, what, why, raw line)."""
    data = path.read_bytes()
    alerts: list[Alert] = []
    good: list[bytes] = []
    bad: list[tuple[int, str, str, bytes]] = []
    pos = 0
    for raw in data.splitlines(keepends=True):
        start = pos
        pos += len(raw)
        line = raw.strip()
        if not line:
            continue
        try:
            if len(line) > _MAX_LINE_BYTES:
                raise ValueError(f"a line of {len(line)} bytes (at most {_MAX_LINE_BYTES})")
            alerts.append(Alert.from_json(line.decode("utf-8"), wheel_ok))
            good.append(raw)
        except (ValueError, UnicodeDecodeError, TypeError, RecursionError) as exc:
            truncated = pos == len(data) and not raw.endswith(b"\n")
            what = "truncated last line" if truncated else "corrupt line"
            bad.append((start, what, str(exc)[:200], raw))
    return alerts, good, bad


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
