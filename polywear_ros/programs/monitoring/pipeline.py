"""Per-wheel monitoring pipeline shared by the ``monitor`` node and ``polywear analyze``.

Pure numpy, no ROS: blocks of axle-box acceleration come in as arrays, frozen dataclasses come
out. SI units; times in s (the caller's clock), distances in m.

The chain for every wheel (docs/architecture.md section 4.9):

1. :class:`~polywear_ros.programs.monitoring.channels.ChannelMap`: which acceleration channel
   belongs to which wheel, and the wheel's rolling radius.
2. :class:`~polywear_ros.programs.monitoring.window.WheelWindow`: a sliding window of whole
   blocks holding at least ``window_revolutions`` wheel revolutions, split at gaps and rate
   changes. A block with a NaN/inf sample or without a speed > 0 is rejected
   (:class:`~polywear_ros.programs.monitoring.window.BlockRejectedError`) and empties the
   windows it touches. Before a block enters a window, its channels are checked for sensor
   faults (:mod:`~polywear_ros.programs.monitoring.faults`, ``fault_detection``): spikes are
   repaired; a clipped, dropped-out, frozen, dead or spiky block is left out and the window
   restarts; a channel under a gain or polarity flag stays out (no estimate, no alert) until the
   flag clears; a frozen or dead channel turns its wheel STALE at once
   (:meth:`~polywear_ros.programs.monitoring.alerts.AlertTracker.mark_stale`). The reports are
   :attr:`BlockResult.faults`.
3. :func:`~polywear_ros.programs.monitoring.estimate.estimate_oor` through an FRF callable of the
   wheel (:data:`~polywear_ros.programs.monitoring.frf.FrfProvider`, pluggable; the model's FRF
   :class:`~polywear_ros.programs.monitoring.frf.ModelFrf` by default, the test/diagnostic
   :class:`~polywear_ros.programs.monitoring.frf.AnalyticSdofFrf` on request).
   Coupled inversion (the default with the model FRF): every wheel's OOR order O reaches
   every axle box at the same frequency (the rigid axle carries the other wheel's order with
   0.2-0.7 of the direct amplitude; the bogie frame the other axle's), and the wheels of one
   vehicle share the rolling angle (same radius and speed). The due windows holding the
   same blocks are therefore estimated together
   (:func:`~polywear_ros.programs.monitoring.estimate.
   estimate_oor_groups`: one angle resampling) and inverted per order through the matrix
   ``H[i, j]`` of axle box i per OOR of wheel j alone (``"oor_<wheel>"`` excitations,
   :meth:`~polywear_ros.programs.monitoring.frf.ModelFrf.for_wheels`): the whole vehicle when
   every wheel of the model is monitored under its own id, else the two wheels of the axle when
   both are mapped (same radius, same blocks). A wheel without its partner is inverted alone
   through the FRF of ``frf_excitation`` (which then applies only there); so is every wheel
   with the analytic FRF. A partner that is not due itself is estimated with the due wheel
   without an update.
4. :func:`~polywear_ros.programs.monitoring.limits.evaluate` against the depot run-out limit and the
   optional order/speed limits.
5. :class:`~polywear_ros.programs.monitoring.alerts.AlertTracker`: hysteresis, STALE, persisted log.
6. :func:`~polywear_ros.programs.monitoring.forecast.distance_to_limit` over the wheel's run-out
   history
   against running distance since the last re-profiling. The distance of an estimate is the
   block's ``distance_m`` at the window centre when the blocks carry it, else the wheel's own
   odometer (speed integrated over the blocks seen). A re-profiling is recognised when the
   run-out drops below ``reprofile_drop_fraction`` times the largest run-out of the history
   (# assumption: a re-profiled wheel has a small fraction of the run-out it had, while the
   scatter of consecutive estimates is a few per cent); the history then restarts.
   A wheel whose check is at or above its limit has 0 m left; a trend whose growth is not
   significant at the forecast's 90 % level (infinite upper bound, or fewer than 3 points)
   gives NaN (unknown), not a number read from noise.

External OOR (an ``OorProfile`` of the oor_estimator's measured mode) enters at step 4 through
:meth:`MonitorPipeline.process_oor`.

The settings are :class:`~polywear_ros.programs.monitoring.config.MonitorConfig`.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.validation import positive_float
from polywear_ros.programs.monitoring.alerts import Alert, AlertLog, AlertTracker
from polywear_ros.programs.monitoring.channels import ChannelMap, ChannelSpec, axle_partner
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.encoder import EncoderBuffer, EncoderMap
from polywear_ros.programs.monitoring.estimate import FrfFunction, OorEstimate, estimate_oor_groups
from polywear_ros.programs.monitoring.faults import (
    FaultReport,
    FaultThresholds,
    SensorFaultDetector,
)
from polywear_ros.programs.monitoring.forecast import Forecast, distance_to_limit
from polywear_ros.programs.monitoring.frf import FrfProvider, ModelFrf, build_frf_provider
from polywear_ros.programs.monitoring.limits import LimitCheck, RunoutLimits, evaluate
from polywear_ros.programs.monitoring.window import BlockRejectedError, WheelWindow

__all__ = ["BlockResult", "ExternalOor", "MonitorPipeline", "WheelUpdate"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class ExternalOor:
    """An OOR from elsewhere (an OorProfile), in the form :func:`evaluate` reads.

    Attributes:
        runout_m: Run-out, m.
        order_level_db: Orders 1..m, dB re 1 um.
        dominant_order: Dominant order (0 unknown).
        dominant_order_level_db: Its level, dB re 1 um.
    """

    runout_m: float
    order_level_db: FloatArray
    dominant_order: int = 0
    dominant_order_level_db: float = math.nan


@dataclass(frozen=True)
class WheelUpdate:
    """One new estimate (or external OOR) of a wheel and what it led to.

    Attributes:
        wheel_id: The wheel.
        channel: Its channel ("" for an external OOR).
        time_s: Time of the update, s (the caller's clock).
        speed_mps: Mean speed of the window, m/s.
        distance_m: Running distance of the estimate, m.
        runout_m: Run-out, m.
        dominant_order: Dominant order.
        dominant_order_level_db: Its level, dB re 1 um.
        check: The limit check.
        forecast: The distance-to-limit forecast.
        distance_to_limit_m: Distance left until the limit, m (0 at or above, NaN unknown).
        alert: The wheel's alert.
        estimate: The estimate (None for an external OOR).
    """

    wheel_id: str
    channel: str
    time_s: float
    speed_mps: float
    distance_m: float
    runout_m: float
    dominant_order: int
    dominant_order_level_db: float
    check: LimitCheck
    forecast: Forecast
    distance_to_limit_m: float
    alert: Alert
    estimate: OorEstimate | None = field(default=None, repr=False)


@dataclass(frozen=True)
class BlockResult:
    """What one block gave.

    Attributes:
        updates: New estimates (one per wheel whose window became due).
        rejected: Channels whose samples were rejected, with the reason.
        splits: Channels whose window was split, with the reason.
        ignored: Channels that map to no wheel.
        faults: Sensor faults found in the block, with the action taken
            (:mod:`~polywear_ros.programs.monitoring.faults`).
        stale: Wheels the faults turned STALE in this block (frozen or dead channel).
    """

    updates: tuple[WheelUpdate, ...] = ()
    rejected: tuple[tuple[str, str], ...] = ()
    splits: tuple[tuple[str, str], ...] = ()
    ignored: tuple[str, ...] = ()
    faults: tuple[FaultReport, ...] = ()
    stale: tuple[Alert, ...] = ()


class MonitorPipeline:
    """All wheels: windows, estimates, limits, alerts and forecasts (module docstring).

    Args:
        config: The settings.
        frf_provider: FRF of a channel's wheel (default: :func:`build_frf_provider`).
        limits: The limits (default: ``config.limits(base_dir)``).
        log: Alert log (default: ``config.alert_log`` if set, else none). Its last states are
            restored.
        base_dir: Folder relative files are also looked up in.

    Raises:
        ConfigError: Bad settings, limits file, model config or channel map.
    """

    def __init__(
        self,
        config: MonitorConfig,
        frf_provider: FrfProvider | None = None,
        limits: RunoutLimits | None = None,
        log: AlertLog | None = None,
        base_dir: str | Path | None = None,
    ) -> None:
        self.config = config
        self.channel_map = ChannelMap.parse(config.channel_map, config.nominal_radius_m)
        self.frf_provider = frf_provider or build_frf_provider(config, base_dir)
        self.limits = limits or config.limits(base_dir)
        if log is None and config.alert_log:
            log = AlertLog(config.alert_log)
        self.log = log
        self.tracker = AlertTracker(
            config.hysteresis, config.stale_timeout_s, log, config.log_changes_only
        )
        self._windows: dict[str, WheelWindow] = {}
        self._frfs: dict[str, FrfFunction] = {}
        self._axle_frfs: dict[tuple[str, ...], FrfFunction | None] = {}
        self._history: dict[str, list[tuple[float, float]]] = {}
        self.latest: dict[str, WheelUpdate] = {}
        self.encoder_map = EncoderMap.parse(config.encoder_joint_map)
        self.encoders = EncoderBuffer(config.encoder_max_gap_s)
        self.faults: SensorFaultDetector | None = None
        if config.fault_detection:
            try:
                thresholds = FaultThresholds(sensor_range_mps2=config.sensor_range_mps2)
            except InputError as exc:
                raise ConfigError(
                    "<monitor parameters>", exc.input_name, exc.value, exc.expected
                ) from exc
            self.faults = SensorFaultDetector(thresholds)

    # -- windows ------------------------------------------------------------------------------

    def _window(self, spec: ChannelSpec) -> WheelWindow:
        w = self._windows.get(spec.channel)
        if w is None:
            w = WheelWindow(
                spec,
                self.config.window_revolutions,
                self.config.hop_revolutions,
                self.config.gap_tolerance,
            )
            self._windows[spec.channel] = w
        return w

    def process_block(  # noqa: PLR0917 - a block's fields
        self,
        channels: Sequence[str],
        data: npt.ArrayLike,
        sample_rate_hz: float,
        stamp_s: float,
        speed_mps: float,
        distance_m: float = math.nan,
        now_s: float | None = None,
    ) -> BlockResult:
        """Feed one AxleBoxAcceleration block.

        Args:
            channels: Channel names, one per row of ``data``.
            data: Samples, shape ``(n_channels, n)``, m/s^2.
            sample_rate_hz: Sample rate, Hz.
            stamp_s: Time of the first sample, s.
            speed_mps: Block-mean speed, m/s (the message's, or from a speed topic).
            distance_m: Running distance at the first sample, m (NaN if unknown).
            now_s: Time of the alert updates (the node's clock); default: the block's end.

        Returns:
            :class:`BlockResult`.

        Raises:
            BlockRejectedError: The block as a whole is unusable (shape, rate, stamp or speed); the
                windows of its channels are emptied first. Channels with NaN/inf samples are
                rejected one by one in the result instead, sensor faults reported in
                ``faults``.
        """
        arr = np.asarray(data, dtype=np.float64)
        specs = [self.channel_map.spec(str(c)) for c in channels]
        ignored = tuple(str(c) for c, s in zip(channels, specs, strict=True) if s is None)
        used = [(i, s) for i, s in enumerate(specs) if s is not None]

        def reject(name: str, value: Any, expected: str) -> BlockRejectedError:
            for _, s in used:
                self._window(s).reset(f"block rejected: {name}")
            return BlockRejectedError(name, value, expected)

        if arr.ndim != 2 or arr.shape[0] != len(channels) or arr.shape[1] < 1:
            raise reject(
                "data",
                f"array of shape {arr.shape}",
                f"shape ({len(channels)}, samples_per_channel >= 1)",
            )
        fs, v, t0 = float(sample_rate_hz), float(speed_mps), float(stamp_s)
        if not (math.isfinite(fs) and fs > 0.0):
            raise reject("sample_rate_hz", sample_rate_hz, "a finite rate > 0 Hz")
        if not math.isfinite(t0):
            raise reject("stamp", stamp_s, "a finite time")
        if not (math.isfinite(v) and v > 0.0):
            raise reject(
                "speed_mps",
                speed_mps,
                "a finite speed > 0 m/s (from the block or /polywear/vehicle/speed)",
            )
        n = arr.shape[1]
        now = t0 + n / fs if now_s is None else float(now_s)
        updates: list[WheelUpdate] = []
        rejected: list[tuple[str, str]] = []
        splits: list[tuple[str, str]] = []
        due: list[WheelWindow] = []
        repaired, excluded, faults, stale = self._check_faults(used, arr, fs, now)
        for i, spec in used:
            row = arr[i]
            window = self._window(spec)
            bad = ~np.isfinite(row)
            if bad.any():
                k = int(np.flatnonzero(bad)[0])
                reason = f"sample {k} is {float(row[k])!r} (finite values expected)"
                window.reset(f"block rejected: {reason}")
                rejected.append((spec.channel, reason))
                continue
            if i in excluded:
                # left out: the window restarts (a hole in time is never bridged); no touch,
                # the wheel has no usable data
                window.reset(excluded[i])
                continue
            before = window.splits
            due_now = window.add(t0, fs, repaired.get(i, row).copy(), v, float(distance_m))
            # data came: the STALE clock restarts even between estimates (alerts.touch)
            self.tracker.touch(spec.wheel_id, now)
            if window.splits != before:
                splits.append((spec.channel, window.last_split_reason))
            if due_now:
                due.append(window)
        updates.extend(self._estimate_due(due, now))
        return BlockResult(tuple(updates), tuple(rejected), tuple(splits), ignored, faults, stale)

    def _check_faults(
        self,
        used: Sequence[tuple[int, ChannelSpec]],
        arr: FloatArray,
        fs: float,
        now_s: float,
    ) -> tuple[dict[int, FloatArray], dict[int, str], tuple[FaultReport, ...], tuple[Alert, ...]]:
        """Sensor faults of the block's finite mapped rows (module faults).

        Returns:
            ``(repaired rows, rows left out with the reason, the reports, the wheels turned
            STALE)``: a row with spikes repaired goes on repaired; a clipped, dropped-out,
            frozen, dead or spiky row, and every row of a channel under a gain or polarity flag
            (its estimate is not trusted), is left out; a frozen or dead channel turns its wheel
            STALE at once with the fault as the reason.
        """
        if self.faults is None:
            return {}, {}, (), ()
        rows = [(i, s) for i, s in used if np.isfinite(arr[i]).all()]
        if not rows:
            return {}, {}, (), ()
        health = self.faults.check(
            [s.channel for _, s in rows],
            [s.wheel_id for _, s in rows],
            arr[[i for i, _ in rows]],
            fs,
        )
        repaired: dict[int, FloatArray] = {}
        excluded: dict[int, str] = {}
        stale: list[Alert] = []
        for k, (i, spec) in enumerate(rows):
            own = [r for r in health.reports if r.channel == spec.channel]
            if not own:
                continue
            what = "; ".join(f"{r.kind}: {r.detail}" for r in own)
            if health.usable[k] and health.trusted[k]:
                repaired[i] = health.data[k]
                continue
            excluded[i] = f"sensor fault ({what})"
            if any(r.kind in ("frozen", "dead") for r in own):
                a = self.tracker.mark_stale(
                    spec.wheel_id, now_s, f"channel {spec.channel}: sensor fault ({what})"
                )
                if a is not None:
                    stale.append(a)
        return repaired, excluded, health.reports, tuple(stale)

    def process_encoder(
        self,
        names: Sequence[str],
        stamp_s: float,
        position_rad: npt.ArrayLike,
    ) -> tuple[int, ...]:
        """Feed one ``sensor_msgs/JointState`` of the axle encoders.

        Joints that map to no axle (``encoder_joint_map``, module
        :mod:`~polywear_ros.programs.monitoring.encoder`) are ignored. The angles are used by
        the windows of the axle's wheels (``rotation_source`` auto or encoder).

        Args:
            names: Joint names.
            stamp_s: Time of the message, s (the blocks' clock).
            position_rad: One angle per joint, rad (unwrapped).

        Returns:
            The axles updated.

        Raises:
            InputError: Names and positions of different lengths, a non-finite stamp or angle.
        """
        pos = np.asarray(position_rad, dtype=np.float64).reshape(-1)
        if pos.size != len(names):
            raise InputError(
                "position", f"{pos.size} values for {len(names)} joints", "one per joint name"
            )
        done = []
        for name, phi in zip(names, pos, strict=True):
            axle = self.encoder_map.axle(str(name))
            if axle is not None:
                self.encoders.add(axle, float(stamp_s), float(phi))
                done.append(axle)
        return tuple(done)

    def _frf(self, spec: ChannelSpec) -> FrfFunction:
        f = self._frfs.get(spec.channel)
        if f is None:
            f = self.frf_provider(spec)
            self._frfs[spec.channel] = f
        return f

    def _model_frf(self) -> ModelFrf | None:
        owner = getattr(self.frf_provider, "__self__", self.frf_provider)
        return owner if isinstance(owner, ModelFrf) else None

    def _group_frf(self, specs: Sequence[ChannelSpec]) -> FrfFunction | None:
        key = tuple(s.channel for s in specs)
        if key not in self._axle_frfs:
            model = self._model_frf()
            self._axle_frfs[key] = None if model is None else model.for_wheels(specs)
        return self._axle_frfs[key]

    def _coupled(
        self, window: WheelWindow, layouts: Mapping[str, tuple[Any, ...]]
    ) -> tuple[list[WheelWindow], FrfFunction] | None:
        """The windows inverted together with ``window`` (itself first), with their FRF.

        Only with the model FRF, and only windows holding the same blocks at the same radius
        (one rolling angle). The whole vehicle when every wheel of the model is monitored
        under its own id (the model's FRF couples every wheel's OOR to every axle box: the
        other axles of the bogie too); else the other wheel of the axle (the rigid axle);
        else None (the wheel alone).
        """
        model = self._model_frf()
        other = axle_partner(window.spec.wheel_id)
        if model is None or other is None:
            return None
        layout = layouts[window.spec.channel]
        same = [w for w in self._windows.values() if layouts[w.spec.channel] == layout]
        by_wheel: dict[str, WheelWindow] = {}
        for w in same:
            by_wheel.setdefault(w.spec.wheel_id, w)
        if window.spec.wheel_id in model.axle_ends and all(
            wid in by_wheel for wid in model.axle_ends
        ):
            group = [
                window,
                *(by_wheel[wid] for wid in model.axle_ends if wid != window.spec.wheel_id),
            ]
        else:
            if other not in by_wheel:
                return None
            group = [window, by_wheel[other]]
        frf = self._group_frf([w.spec for w in group])
        return None if frf is None else (group, frf)

    def _estimate_due(self, due: Sequence[WheelWindow], now_s: float) -> list[WheelUpdate]:
        """Estimates of the due windows, batched by angle grid, coupled per axle.

        Windows holding the same blocks at the same radius share the rolling angle: their
        channels go through one :func:`estimate_oor_groups` call (one resampling). Within it,
        the two wheels of an axle are inverted together (2 x 2 per order) when the FRF is the
        model's; a wheel without its partner, or with the analytic FRF, alone. A partner that
        is not due itself is estimated with it, but gives no update.
        """
        if not due:
            return []
        c = self.config
        # layout -> (windows in the batch, groups of batch indices with their FRF)
        batches: dict[
            tuple[Any, ...], tuple[list[WheelWindow], list[tuple[tuple[int, ...], FrfFunction]]]
        ] = {}
        placed: set[str] = set()
        layouts = {ch: w.layout() for ch, w in self._windows.items()}
        for w in due:
            if w.spec.channel in placed:
                continue
            wins, groups = batches.setdefault(layouts[w.spec.channel], ([], []))
            coupled = self._coupled(w, layouts)
            if coupled is not None and not any(g.spec.channel in placed for g in coupled[0]):
                members, frf = coupled
                groups.append((tuple(range(len(wins), len(wins) + len(members))), frf))
                wins.extend(members)
                placed.update(g.spec.channel for g in members)
            else:
                groups.append(((len(wins),), self._frf(w.spec)))
                wins.append(w)
                placed.add(w.spec.channel)
        results: dict[str, tuple[OorEstimate, float, float]] = {}
        for wins, groups in batches.values():
            time, _, speeds, centres, v_mean, _ = wins[0].arrays()
            acc = np.stack([w.samples() for w in wins])
            ests = estimate_oor_groups(
                time,
                acc,
                speeds,
                wins[0].spec.radius_m,
                groups,
                c.max_order,
                samples_per_revolution=c.samples_per_revolution,
                min_revolutions=min(4, max(2, c.window_revolutions)),
                min_snr_db=c.min_snr_db,
                speed_time_s=centres,
            )
            for w, est in zip(wins, ests, strict=True):
                results[w.spec.channel] = (est, v_mean, w.centre_distance())
        out = []
        for w in due:
            est, v_mean, dist = results[w.spec.channel]
            out.append(
                self._update(
                    w.spec.wheel_id,
                    w.spec.channel,
                    est,
                    now_s,
                    est.speed_mps or v_mean,
                    dist,
                    est.dominant_order,
                    est.dominant_order_level_db,
                    c.source,
                    est,
                )
            )
        return out

    # -- external OOR -------------------------------------------------------------------------

    def process_oor(  # noqa: PLR0917 - the OorProfile fields
        self,
        wheel_id: str,
        runout_m: float,
        order_level_db: npt.ArrayLike,
        dominant_order: int,
        time_s: float,
        speed_mps: float = math.nan,
        distance_m: float = math.nan,
        source: str = "measured",
    ) -> WheelUpdate:
        """Feed an OOR estimated elsewhere (OorProfile of oor_estimator's measured mode).

        Args:
            wheel_id: The wheel.
            runout_m: Run-out, m (finite, >= 0).
            order_level_db: Orders 1..m, dB re 1 um (NaN allowed: unknown orders).
            dominant_order: Dominant order (0 unknown).
            time_s: Time of the update, s.
            speed_mps: Speed, m/s (needed > 0 with order/speed limits).
            distance_m: Running distance, m (NaN: the history is not extended).
            source: Source text of the alert.

        Returns:
            The update.

        Raises:
            InputError: A bad run-out, levels or speed.
        """
        levels = np.asarray(order_level_db, dtype=np.float64).reshape(-1)
        dom = int(dominant_order)
        dom_db = float(levels[dom - 1]) if 0 < dom <= levels.size else math.nan
        if self.limits.order_speed is not None:
            positive_float("speed_mps", speed_mps, "a speed > 0 m/s (order/speed limits)")
        oor = ExternalOor(float(runout_m), levels, dom, dom_db)
        return self._update(
            wheel_id,
            "",
            oor,
            float(time_s),
            float(speed_mps),
            float(distance_m),
            dom,
            dom_db,
            source,
            None,
        )

    # -- limits, forecast, alert ----------------------------------------------------------------

    def _update(  # noqa: PLR0917
        self,
        wheel: str,
        channel: str,
        oor: Any,
        now_s: float,
        speed: float,
        dist: float,
        dom: int,
        dom_db: float,
        source: str,
        est: OorEstimate | None,
    ) -> WheelUpdate:
        speed_for_limits = speed if math.isfinite(speed) and speed > 0 else 1.0
        check = evaluate(oor, self.limits, speed_for_limits)
        runout = float(oor.runout_m)
        hist = self._history.setdefault(wheel, [])
        if math.isfinite(dist):
            peak = max((r for _, r in hist), default=0.0)
            if hist and runout < self.config.reprofile_drop_fraction * peak:
                hist.clear()  # re-profiled: the trend restarts
            hist.append((dist, runout))
        fc = self._forecast(hist)
        # a trend whose slope is not significantly > 0 (infinite upper bound) says nothing
        trend = fc.distance_to_limit_m if math.isfinite(fc.upper_m) else math.nan
        left = 0.0 if check.ratio >= 1.0 else trend
        alert = self.tracker.update(
            wheel,
            check,
            now_s,
            runout_m=runout,
            dominant_order=dom,
            dominant_order_level_db=dom_db,
            speed_mps=speed,
            distance_to_limit_m=left,
            source=source,
        )
        upd = WheelUpdate(
            wheel, channel, now_s, speed, dist, runout, dom, dom_db, check, fc, left, alert, est
        )
        self.latest[wheel] = upd
        return upd

    def _forecast(self, hist: list[tuple[float, float]]) -> Forecast:
        d = np.array([h[0] for h in hist], dtype=np.float64)
        r = np.array([h[1] for h in hist], dtype=np.float64)
        model = "linear" if self.config.forecast_model == "linear" else "exponential"
        if d.size < 2:
            return Forecast(
                math.nan, math.nan, math.nan, math.nan, model, math.nan, math.nan, int(d.size), 0.9
            )
        try:
            return distance_to_limit(
                d,
                r,
                self.limits.depot_runout_m,
                model,  # type: ignore[arg-type]
                min_points=max(2, self.config.forecast_min_points),
            )
        except PolywearError:
            return Forecast(
                math.nan, math.nan, math.nan, math.nan, model, math.nan, math.nan, int(d.size), 0.9
            )

    def check_stale(self, now_s: float) -> list[Alert]:
        """Wheels that just became STALE (no data for ``stale_timeout_s``)."""
        return self.tracker.check_stale(now_s)

    def states(self) -> dict[str, Alert]:
        """The last alert of every known wheel (restored ones included)."""
        return self.tracker.states()

    def close(self) -> None:
        """Close the alert log."""
        if self.log is not None:
            self.log.close()
