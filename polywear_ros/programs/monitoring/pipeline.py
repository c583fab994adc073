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

from polywear_ros.core.bounds import (
    MAX_CHANNEL_NAME_CHARS,
    MAX_CHANNELS,
    MAX_DISTANCE_M,
    MAX_ORDERS,
    MAX_RUNOUT_M,
    bounded_count,
    bounded_float,
    check_block_fields,
)
from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.validation import positive_float
from polywear_ros.programs.monitoring.alerts import Alert, AlertLog, AlertTracker
from polywear_ros.programs.monitoring.calibrate import (
    CALIBRATED_PARAMETERS,
    OnlineCalibration,
    widened_covariance,
)
from polywear_ros.programs.monitoring.channels import (
    ChannelMap,
    ChannelSpec,
    axle_partner,
    channel_id_problem,
    parse_wheel_id,
)
from polywear_ros.programs.monitoring.config import MonitorConfig, resolve_path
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
from polywear_ros.programs.monitoring.rotation import (
    RotationMemory,
    RotationSearch,
    TrackSpeed,
    prior_angle,
    warm_start,
)
from polywear_ros.programs.monitoring.trust import (
    OorTrustDecision,
    untrusted_oor_decision,
)
from polywear_ros.programs.monitoring.uncertainty import (
    OorInterval,
    ParameterUncertainty,
    oor_intervals,
)
from polywear_ros.programs.monitoring.window import BlockRejectedError, WheelWindow

__all__ = ["AxleRotation", "BlockResult", "ExternalOor", "MonitorPipeline", "WheelUpdate"]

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
class AxleRotation:
    """Where one window's rolling angle came from, and what it says about the axle.

    Attributes:
        source: ``"encoder"`` (the axle's JointState), ``"search"`` (found in the vibration,
            :mod:`~polywear_ros.programs.monitoring.rotation`), ``"speed"`` (speed / nominal
            radius, ``rotation_source: speed``), ``"prior"`` (no encoder and no wheel-locked
            rotation found: the speed / nominal radius angle is used and the rotation is
            unknown) or ``"none"`` (``rotation_source: encoder`` without encoder data: no
            estimate).
        angle_id: Windows with the same id share one angle (``"common"``, or the axle).
        effective_radius_m: Distance / angle over the window, m (NaN unless encoder or
            search).
        effective_radius_std_m: Its 1-sigma, m (the angle's and the distance's).
        distance_source: ``"sleeper passing"`` (the speed from the sleeper-passing line and
            ``sleeper_spacing_m`` in this steady window), ``"sleeper passing (calibrated
            before)"`` (the speed changes: the speed signal scaled by the calibration of the
            last steady windows), ``"sleeper passing (speed changing)"`` (no calibration yet:
            the line's speed, with the group-delay bound ``response_group_delay_s`` in its
            uncertainty) or ``"speed signal"`` (then within ``speed_signal_tolerance``).
        speed_mps: Mean speed of the window, m/s (the speed signal corrected by the
            sleeper-passing line when found).
        speed_min_mps: Lowest speed in the window, m/s.
        speed_max_mps: Highest speed in the window, m/s.
        rate_scale: Angle rate over speed signal / nominal radius (NaN unless search).
        lock_db: SNR of the strongest tracked order (search), dB (NaN otherwise).
        reason: Why the rotation is unknown ("" when known).
        window_start_s: Time of the window's first sample, s (the blocks' clock).
        window_end_s: Time of its last sample, s.
    """

    source: str
    angle_id: str
    effective_radius_m: float = math.nan
    effective_radius_std_m: float = math.nan
    distance_source: str = "speed signal"
    speed_mps: float = math.nan
    speed_min_mps: float = math.nan
    speed_max_mps: float = math.nan
    rate_scale: float = math.nan
    lock_db: float = math.nan
    reason: str = ""
    window_start_s: float = math.nan
    window_end_s: float = math.nan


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
        rotation: Where the window's angle came from and the axle's effective radius (None
            for an external OOR).
        speed_min_mps: Lowest speed of the window, m/s.
        speed_max_mps: Highest speed of the window, m/s.
        model_id: The FRF model's identified values when it was calibrated online
            (``CalibrationResult.model_id``), "" for the configured model.
        interval: The estimate's run-out and level intervals (None: ``intervals`` off, or
            an external OOR; :mod:`~polywear_ros.programs.monitoring.uncertainty`).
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
    rotation: AxleRotation | None = None
    speed_min_mps: float = math.nan
    speed_max_mps: float = math.nan
    model_id: str = ""
    interval: OorInterval | None = None


def _bound(interval: OorInterval | None, name: str, order: int) -> float:
    """An order's level bound of an interval, dB (NaN: none)."""
    if interval is None:
        return math.nan
    values = getattr(interval, name)
    return float(values[order - 1]) if 0 < order <= len(values) else math.nan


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
        calibration_in_background: Run the online FRF calibration's fits in a worker thread
            (the monitor node: a block never waits for a fit; the fit is adopted at the first
            block after it finished, :attr:`OnlineCalibration.adopted` records which);
            default False: in the block that makes it due (deterministic: ``polywear
            analyze``, the tests). docs/decisions.md D46.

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
        *,
        calibration_in_background: bool = False,
    ) -> None:
        self.config = config
        self.calibration_in_background = bool(calibration_in_background)
        self.channel_map = ChannelMap.parse(config.channel_map, config.nominal_radius_m)
        self.frf_provider = frf_provider or build_frf_provider(config, base_dir)
        self.limits = limits or config.limits(base_dir)
        if config.history_max_points < config.forecast_min_points:
            raise ConfigError(
                "<monitor parameters>",
                "history_max_points",
                config.history_max_points,
                f"at least forecast_min_points ({config.forecast_min_points})",
            )
        if log is None and config.alert_log:
            log = AlertLog(
                config.alert_log,
                max_bytes=config.alert_log_max_bytes,
                max_age_s=config.alert_log_max_age_s,
                keep=config.alert_log_keep,
                backlog_lines=config.alert_log_backlog_lines,
                wheel_ok=self.wheel_known,
            )
        self.log = log
        self.tracker = AlertTracker(
            config.hysteresis, config.stale_timeout_s, log, config.log_changes_only
        )
        self._windows: dict[str, WheelWindow] = {}
        self._specs: dict[tuple[str, ...], list[ChannelSpec | None]] = {}
        self._frfs: dict[str, FrfFunction] = {}
        self._axle_frfs: dict[tuple[str, ...], FrfFunction | None] = {}
        self._history: dict[str, list[tuple[float, float]]] = {}
        self.latest: dict[str, WheelUpdate] = {}
        # (V_true / V_signal, its relative 1-sigma) from the last steady windows
        self._speed_calibration: tuple[float, float] | None = None
        # running mean of the speed signal's relative scatter squared over the windows
        self._speed_scatter_var: float | None = None
        # (radius, channels of an axle) -> its last lock: the next window's phase tracking
        # starts there (RotationSearch.axle, start) unless a full search is due (_warm_start)
        self._rotation_memory: dict[tuple[float, tuple[str, ...]], RotationMemory] = {}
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
        self.model_id = ""
        self.online: OnlineCalibration | None = self._online_calibration()
        # wheel -> the level of its last trusted evidence (D50); a restored state counts
        self._trusted_level: dict[str, int] = {
            w: int(a.data_level) for w, a in self.tracker.states().items()
        }
        # intervals (D44): the FRF parameters' uncertainty and the models at +1-sigma
        self._file_uncertainty = self._calibration_file_uncertainty(base_dir)
        self._uncertainty: tuple[Any, ParameterUncertainty | None] = (object(), None)
        self._variants: tuple[Any, list[ModelFrf]] = (object(), [])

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
        # the sizing fields against their physical bounds before anything is allocated (D43)
        if len(channels) > MAX_CHANNELS:
            raise BlockRejectedError(
                "channels", f"{len(channels)} channels", f"at most {MAX_CHANNELS} in one block"
            )
        names = tuple(str(c)[: MAX_CHANNEL_NAME_CHARS + 1] for c in channels)
        specs = self._specs.get(names)
        if specs is None:  # a block's channels are looked up once per channel list
            specs = [self.channel_map.spec(c) for c in names]
            if len(self._specs) > 16:
                self._specs.clear()
            self._specs[names] = specs
        ignored = tuple(c for c, s in zip(names, specs, strict=True) if s is None)
        used = [(i, s) for i, s in enumerate(specs) if s is not None]

        def reject(name: str, value: Any, expected: str) -> BlockRejectedError:
            for _, s in used:
                window = self._windows.get(s.channel)  # a rejected block creates no window
                if window is not None:
                    window.reset(f"block rejected: {name}")
            return BlockRejectedError(name, value, expected)

        raw = np.asarray(data)  # no copy of an array; the float64 copy comes after the checks
        if raw.ndim != 2 or raw.shape[0] != len(channels) or raw.shape[1] < 1:
            raise reject(
                "data",
                f"array of shape {raw.shape}",
                f"shape ({len(channels)}, samples_per_channel >= 1)",
            )
        if raw.dtype.kind not in "fiu":
            raise reject("data", f"array of dtype {raw.dtype}", "real numbers")
        try:
            check_block_fields(
                n_channels=len(channels),
                samples_per_channel=raw.shape[1],
                sample_rate_hz=sample_rate_hz,
                speed_mps=speed_mps,
                distance_m=distance_m,
            )
        except InputError as exc:
            raise reject(exc.input_name, exc.value, exc.expected) from exc
        fs, v, t0 = float(sample_rate_hz), float(speed_mps), float(stamp_s)
        if not math.isfinite(t0):
            raise reject("stamp", stamp_s, "a finite time")
        if not (math.isfinite(v) and v > 0.0):
            raise reject(
                "speed_mps",
                speed_mps,
                "a finite speed > 0 m/s (from the block or /polywear/vehicle/speed)",
            )
        arr = raw.astype(np.float64, copy=False)
        # a channel named like a wheel's but of an axle outside the configured range (D43)
        bad_ids = [(c, reason) for c in ignored if (reason := channel_id_problem(c)) is not None]
        ignored = tuple(c for c in ignored if c not in {b for b, _ in bad_ids})
        if self.online is not None:
            self._online_block(used, arr, fs, v)
        n = arr.shape[1]
        now = t0 + n / fs if now_s is None else float(now_s)
        updates: list[WheelUpdate] = []
        rejected: list[tuple[str, str]] = list(bad_ids)
        splits: list[tuple[str, str]] = []
        due: list[WheelWindow] = []
        finite: list[bool] = np.isfinite(arr).all(axis=1).tolist()  # type: ignore[assignment]
        repaired, excluded, faults, stale = self._check_faults(used, arr, fs, now, finite)
        for i, spec in used:
            row = arr[i]
            window = self._window(spec)
            if not finite[i]:
                k = int(np.flatnonzero(~np.isfinite(row))[0])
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
        updates.extend(self._estimate_due(self._realign(due), now))
        return BlockResult(tuple(updates), tuple(rejected), tuple(splits), ignored, faults, stale)

    def _realign(self, due: list[WheelWindow]) -> list[WheelWindow]:
        """The due windows, less those that just refilled out of step with the vehicle.

        A window that restarted (a sensor fault left a block out, a gap) is full again a
        window's length later and would then be due on its own schedule, a fraction of a hop
        away from the other windows over the same blocks: each of those blocks would start a
        rotation search and an estimate of the whole vehicle, two per hop. Such a window takes
        the hop count of a window over the same blocks that went on, and is due with it (its
        first estimate after the restart comes up to one hop later). A window with no such
        peer, or whose peers are due in this block too, stays due.
        """
        refilled = [w for w in due if w.just_filled]
        if not refilled:
            return due
        due_now = {id(w) for w in due}
        layouts: dict[int, tuple[Any, ...]] = {}
        keep: list[WheelWindow] = []
        for w in due:
            if not w.just_filled:
                keep.append(w)
                continue
            lay = layouts.setdefault(id(w), w.layout())
            peers = [
                o
                for o in self._windows.values()
                if o is not w and o.full and not o.just_filled and o.layout() == lay
            ]
            if not peers or any(id(o) in due_now for o in peers):
                keep.append(w)
                continue
            w.align_hop(peers[0])
        return keep

    def _check_faults(
        self,
        used: Sequence[tuple[int, ChannelSpec]],
        arr: FloatArray,
        fs: float,
        now_s: float,
        finite: Sequence[bool],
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
        rows = [(i, s) for i, s in used if finite[i]]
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
        with_reports = {r.channel for r in health.reports}
        for k, (i, spec) in enumerate(rows):
            if spec.channel not in with_reports:
                continue
            own = [r for r in health.reports if r.channel == spec.channel]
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

    # -- online re-calibration (calibrate.OnlineCalibration; docs/decisions.md D40) ----------

    def _online_calibration(self) -> OnlineCalibration | None:
        model = self._model_frf()
        if not self.config.online_calibration or model is None:
            return None
        from polywear_ros.physics.excitation.roughness import iso3095_spectrum  # noqa: PLC0415

        return OnlineCalibration(
            model.model,
            iso3095_spectrum(0.0),
            first_s=self.config.online_calibration_first_s,
            interval_s=self.config.online_calibration_interval_s,
            background=self.calibration_in_background,
        )

    def _online_block(
        self, used: Sequence[tuple[int, ChannelSpec]], arr: FloatArray, fs: float, v: float
    ) -> None:
        """Feed the block's axle-box rows; swap the FRF when a fit is accepted.

        In the background mode the block's rows are only buffered (and, when a fit is due,
        snapshotted for the worker); the swap happens in the first block after a fit finished.
        """
        model = self._model_frf()
        if self.online is None or model is None:
            return
        rows: list[int] = []
        wheels: list[str] = []
        for i, spec in used:
            mw = model.model_wheel(spec.wheel_id)
            if mw in model.axle_ends and mw not in wheels:
                rows.append(i)
                wheels.append(mw)
        if not rows:
            return
        new = self.online.add(wheels, arr[rows], fs, v)
        if new is None or self.online.result is None:
            return
        self.frf_provider = ModelFrf(
            new, model.excitation, model.speed_bin_mps, model.df_hz, self.config.model_wheels
        ).for_channel
        self._frfs.clear()
        self._axle_frfs.clear()
        self.model_id = self.online.result.model_id

    # -- intervals (uncertainty.oor_interval; docs/decisions.md D44) --------------------------

    def _calibration_file_uncertainty(
        self, base_dir: str | Path | None
    ) -> ParameterUncertainty | None:
        """The widened covariance of a calibrated model file (``<model>.calibration.json``)."""
        if self.config.frf_kind != "model" or not self.config.intervals:
            return None
        import json  # noqa: PLC0415

        try:
            side = Path(f"{resolve_path(self.config.model_config, base_dir)}.calibration.json")
            if not side.is_file():
                return None
            rec = json.loads(side.read_text(encoding="utf-8"))
            names = tuple(rec["parameters"])
            cov = rec.get("covariance_widened_log_params_and_offset_db")
            source = "calibration"
            if cov is None:  # a file written before D44: the fit's own (too narrow) covariance
                cov, source = rec["covariance_log_params_and_offset_db"], "calibration-unwidened"
            k = len(names)
            return ParameterUncertainty(names, np.asarray(cov, dtype=np.float64)[:k, :k], source)
        except (OSError, ValueError, KeyError, TypeError, InputError, ConfigError) as exc:
            raise ConfigError(
                "<monitor parameters>",
                "model_config",
                self.config.model_config,
                f"a readable calibration record beside the model ({exc})",
            ) from exc

    def _parameter_uncertainty(self, model: ModelFrf) -> ParameterUncertainty | None:
        """The online calibration's widened covariance, else the file's, else the prior."""
        result = None if self.online is None else self.online.result
        if self._uncertainty[0] is result and (result is not None or self._uncertainty[1]):
            return self._uncertainty[1]
        if result is not None:
            cov, _ = widened_covariance(result)
            k = len(result.parameters)
            names = tuple(p.name for p in result.parameters)
            pu = ParameterUncertainty(names, cov[:k, :k], "calibration")
        elif self._file_uncertainty is not None:
            pu = self._file_uncertainty
        else:
            items = model.model.rebuild_items()
            names = tuple(n for n in CALIBRATED_PARAMETERS if n in items)
            pu = ParameterUncertainty.prior(names, self.config.interval_prior_range)
        self._uncertainty = (result, pu)
        return pu

    def _variant_models(self, model: ModelFrf, pu: ParameterUncertainty) -> list[ModelFrf]:
        """The model with each parameter at +1-sigma (its log), cached per model."""
        held = self._variants[0]
        if not (isinstance(held, tuple) and held[0] is model and held[1] is pu):
            key = (model, pu)
            items = model.model.rebuild_items()
            out = []
            for name, step in zip(pu.names, pu.steps, strict=True):
                value = float(items[name]) * math.exp(float(step))
                out.append(model.with_parameters(**{name.replace(".", "__"): value}))
            self._variants = (key, out)
        return self._variants[1]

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
        self, window: WheelWindow, keys: Mapping[str, tuple[Any, ...]]
    ) -> tuple[list[WheelWindow], FrfFunction] | None:
        """The windows inverted together with ``window`` (itself first), with their FRF.

        Only with the model FRF, and only windows with the same angle key (the same blocks at
        the same radius and one rolling angle). The whole vehicle when every wheel of the
        model is monitored under its own id (the model's FRF couples every wheel's OOR to
        every axle box: the other axles of the bogie too); else the other wheel of the axle
        (the rigid axle); else None (the wheel alone).
        """
        model = self._model_frf()
        other = axle_partner(window.spec.wheel_id)
        if model is None or other is None:
            return None
        key = keys[window.spec.channel]
        same = [w for w in self._windows.values() if keys.get(w.spec.channel) == key]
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

    def _rotations(
        self, members: Sequence[WheelWindow], samples: FloatArray | None = None
    ) -> tuple[dict[str, AxleRotation], dict[str, FloatArray]]:
        """Every window's rolling angle for windows holding the same blocks (one layout).

        Per axle: the encoder's angle when it covers the window (``rotation_source`` auto or
        encoder), else the rotation found in the vibration (auto or search), else the prior
        (speed / nominal radius; the rotation is then unknown). The speed signal's error comes
        from the sleeper-passing line when it stands out (``sleeper_spacing_m`` > 0). When
        every axle's angle is known and they agree to a quarter of the order resolution (one
        wheel size on the whole vehicle), they are merged into one common angle, so that the
        whole vehicle can be inverted together as with one rolling angle.

        ``samples`` are the members' samples stacked (one row each, in order), or None to
        stack them here.

        Returns:
            ``(rotation by channel, angle by angle id)``; a channel whose angle id is not in
            the second dict (source ``"none"``) gets no estimate.
        """
        c = self.config
        w0 = members[0]
        time, _, speeds, centres, _, _ = w0.arrays()
        r_nom = w0.spec.radius_m
        phi_p, v_smooth = prior_angle(time, speeds, centres, r_nom, distance_m=w0.signal_distance())
        axles: dict[str, list[int]] = {}
        for i, w in enumerate(members):
            parsed = parse_wheel_id(w.spec.wheel_id)
            axles.setdefault(w.spec.channel if parsed is None else str(parsed[0]), []).append(i)
        search: RotationSearch | None = None
        search_error = ""
        track = TrackSpeed(False, 1.0, math.nan, math.nan, -math.inf, "not searched")
        if c.rotation_source in ("auto", "search"):
            try:
                search = RotationSearch(
                    np.stack([w.samples() for w in members]) if samples is None else samples,
                    phi_p,
                    max_order=c.max_order,
                    tolerance=c.rotation_prior_tolerance,
                )
            except InputError as exc:
                search_error = f"no rotation search: {exc}"
        if search is not None and c.sleeper_spacing_m > 0.0:
            track = search.track_speed(
                r_nom,
                c.sleeper_spacing_m,
                speed_tolerance=1.5 * c.speed_signal_tolerance,
                min_lock_db=c.rotation_min_lock_db,
            )
        v_mean = float(v_smooth.mean())
        # the speed's change over the window, from a quadratic least-squares trend of the
        # values (the smoothing curve keeps some of the signal's noise, which is not a change)
        v_arr = np.asarray(speeds, dtype=np.float64)
        if v_arr.size >= 3:
            trend = np.polynomial.Polynomial.fit(centres, v_arr, 2)(time)
            change = float(trend.max() - trend.min()) / v_mean
        else:
            change = float(v_smooth.max() - v_smooth.min()) / v_mean
        # |dV/dt| / V over the window: a line's phase lags its excitation by the response's group
        # delay, so while the speed changes a rate read from the vibration is off by up to
        # response_group_delay_s times this
        rate = abs(float(v_smooth[-1] - v_smooth[0])) / (float(time[-1] - time[0]) * v_mean)
        lag_rel = c.response_group_delay_s * rate
        # relative noise of the speed signal's mean over the window: the values' scatter (from
        # their successive differences, std / sqrt 2: a smooth trend does not enter, and a
        # smoothing curve would absorb part of the noise) over the square root of their number
        # A window holds a few tens of values, so its own scatter is itself uncertain by some
        # 15-30 %: the larger of it and the running mean over the windows is used.
        scatter = float(np.std(np.diff(v_arr))) / math.sqrt(2.0) / v_mean if v_arr.size > 2 else 0.0
        run_var = self._speed_scatter_var
        run_var = scatter**2 if run_var is None else 0.8 * run_var + 0.2 * scatter**2
        self._speed_scatter_var = run_var
        signal_noise = max(scatter, math.sqrt(run_var)) / math.sqrt(max(1, v_arr.size))
        steady = change < c.speed_steady_change
        held = self._speed_calibration
        if track.found and steady:
            # calibrate: the running mean of the steady windows' speed-signal error
            if held is None:
                held = (track.scale, track.scale_std / track.scale)
            else:
                held = (0.7 * held[0] + 0.3 * track.scale, track.scale_std / track.scale)
            self._speed_calibration = held
            c_v, c_v_rel = track.scale, track.scale_std / track.scale
            distance_source = "sleeper passing"
        elif held is not None and (track.found or c.sleeper_spacing_m > 0.0):
            # the speed changes: the line drifts with the track's response, the signal's
            # error does not (a scale factor): the last calibration holds, and the distance is
            # the calibrated signal's integral, as noisy as the signal's mean over the window
            c_v, c_v_rel = held[0], math.hypot(held[1], signal_noise)
            distance_source = "sleeper passing (calibrated before)"
        elif track.found:
            # the speed changes and nothing is held: the line's speed with the group-delay bound
            c_v = track.scale
            c_v_rel = math.hypot(track.scale_std / track.scale, lag_rel)
            distance_source = "sleeper passing (speed changing)"
        else:
            # a uniform error within +- tolerance: sigma = tolerance / sqrt(3)
            c_v = 1.0
            c_v_rel = math.hypot(c.speed_signal_tolerance / math.sqrt(3.0), signal_noise)
            distance_source = "speed signal"
        v = c_v * v_smooth
        speed = (float(v.mean()), float(v.min()), float(v.max()))
        distance = c_v * r_nom * float(phi_p[-1])
        t_abs = w0.start_time_s + time
        found: dict[str, tuple[FloatArray, str, float, float, float, str]] = {}
        for axle, idx in axles.items():
            angle: FloatArray | None = None
            source, rel_std, scale, lock, reason = "prior", math.nan, math.nan, math.nan, ""
            if c.rotation_source in ("auto", "encoder") and axle.isdigit():
                enc, enc_std, why = self.encoders.angle_at(int(axle), t_abs)
                if enc is not None and enc[-1] > 0.0:
                    angle, source, rel_std = enc, "encoder", enc_std / float(enc[-1])
                else:
                    reason = why or "encoder angle not increasing"
            if angle is None and search is not None:
                memory_key = (r_nom, tuple(members[i].spec.channel for i in idx))
                last = self._rotation_memory.get(memory_key)
                fit = search.axle(
                    idx,
                    track_lines=(track.line_order,) if track.found else (),
                    min_lock_db=c.rotation_min_lock_db,
                    other_axles=tuple(v for k, v in axles.items() if k != axle),
                    start=warm_start(
                        last,
                        float(t_abs[0]),
                        float(time[-1] - time[0]),
                        v_mean,
                        full_search_every=c.rotation_full_search_every,
                        speed_change=c.speed_steady_change,
                    ),
                )
                if fit.locked:
                    warm = fit.warm_started and last is not None
                    self._rotation_memory[memory_key] = RotationMemory(
                        fit.rate_scale,
                        fit.orders_used,
                        float(t_abs[0]),
                        last.warm_windows + 1 if warm and last is not None else 0,
                        v_mean,
                    )
                else:
                    self._rotation_memory.pop(memory_key, None)
                if fit.locked:
                    angle, source = np.asarray(fit.angle_rad), "search"
                    rel_std = math.hypot(fit.rate_scale_std / fit.rate_scale, lag_rel)
                    scale, lock, reason = fit.rate_scale, fit.lock_db, ""
                else:
                    reason = "; ".join(x for x in (reason, fit.reason) if x)
            elif angle is None and search_error:
                reason = "; ".join(x for x in (reason, search_error) if x)
            if angle is None:
                source = "none" if c.rotation_source == "encoder" else "prior"
                angle = phi_p
            found[axle] = (angle, source, rel_std, scale, lock, reason)
        # one wheel size over the vehicle: a common angle (the whole-vehicle inversion)
        n_rev = float(phi_p[-1]) / (2.0 * math.pi)
        totals = [float(a[-1]) for a, src, *_ in found.values() if src in ("encoder", "search")]
        known = len(totals) == len(found)
        agree = known and (max(totals) / min(totals) - 1.0) < 0.25 / (c.max_order * n_rev)
        common = agree or all(src == "prior" for _, src, *_ in found.values())
        angles: dict[str, FloatArray] = {}
        if common:
            angles["common"] = np.mean([a for a, *_ in found.values()], axis=0)
        rotations: dict[str, AxleRotation] = {}
        for axle, (angle, source, rel_std, scale, lock, reason) in found.items():
            angle_id = "common" if common else axle
            if not common and source != "none":
                angles[angle_id] = angle
            r_eff = r_std = math.nan
            if source in ("encoder", "search"):
                r_eff = distance / float(angle[-1])
                r_std = r_eff * math.hypot(c_v_rel, rel_std)
            rot = AxleRotation(
                source,
                angle_id,
                r_eff,
                r_std,
                distance_source,
                *speed,
                scale,
                lock,
                reason,
                float(t_abs[0]),
                float(t_abs[-1]),
            )
            for i in axles[axle]:
                rotations[members[i].spec.channel] = rot
        return rotations, angles

    def _estimate_due(self, due: Sequence[WheelWindow], now_s: float) -> list[WheelUpdate]:
        """Estimates of the due windows, batched by rolling angle, coupled per axle or vehicle.

        Windows holding the same blocks at the same radius share the speed; with
        ``rotation_source`` other than ``speed`` each axle's angle is found first
        (:meth:`_rotations`), and windows with the same angle go through one
        :func:`estimate_oor_groups` call (one resampling). Within it, the two wheels of an
        axle (or the whole vehicle, on one common angle) are inverted together when the FRF is
        the model's; a wheel without its partner, or with the analytic FRF, alone. A partner
        that is not due itself is estimated with it, but gives no update.
        """
        if not due:
            return []
        c = self.config
        layouts = {ch: w.layout() for ch, w in self._windows.items()}
        rotations: dict[str, AxleRotation] = {}
        angles: dict[tuple[Any, ...], FloatArray] = {}
        keys: dict[str, tuple[Any, ...]] = {}
        # each layout's windows' samples stacked once (the search and the estimates share them)
        stacked: dict[Any, tuple[FloatArray, dict[str, int]]] = {}

        def layout_samples(layout: Any) -> tuple[FloatArray, dict[str, int]]:
            found = stacked.get(layout)
            if found is None:
                members = [w for w in self._windows.values() if layouts[w.spec.channel] == layout]
                rows = {w.spec.channel: i for i, w in enumerate(members)}
                found = (np.stack([w.samples() for w in members]), rows)
                stacked[layout] = found
            return found

        if c.rotation_source == "speed":
            keys = {ch: (lay, "common") for ch, lay in layouts.items()}
        else:
            for layout in dict.fromkeys(layouts[w.spec.channel] for w in due):
                members = [w for w in self._windows.values() if layouts[w.spec.channel] == layout]
                found, by_id = self._rotations(members, layout_samples(layout)[0])
                rotations.update(found)
                for ch, r in found.items():
                    if r.angle_id in by_id:
                        keys[ch] = (layout, r.angle_id)
                for angle_id, angle in by_id.items():
                    angles[(layout, angle_id)] = angle
        # key -> (windows in the batch, groups of batch indices with their FRF)
        batches: dict[
            tuple[Any, ...], tuple[list[WheelWindow], list[tuple[tuple[int, ...], FrfFunction]]]
        ] = {}
        placed: set[str] = set()
        model = self._model_frf() if c.intervals else None
        pu = None if model is None else self._parameter_uncertainty(model)
        variant_models = [] if model is None or pu is None else self._variant_models(model, pu)
        # per batch key: each group's FRF under each variant model (None: no model variants)
        variant_frfs: dict[tuple[Any, ...], list[list[FrfFunction] | None]] = {}
        for w in due:
            if w.spec.channel in placed or w.spec.channel not in keys:
                continue
            wins, groups = batches.setdefault(keys[w.spec.channel], ([], []))
            per_group = variant_frfs.setdefault(keys[w.spec.channel], [])
            coupled = self._coupled(w, keys)
            if coupled is not None and not any(g.spec.channel in placed for g in coupled[0]):
                members, frf = coupled
                groups.append((tuple(range(len(wins), len(wins) + len(members))), frf))
                wins.extend(members)
                placed.update(g.spec.channel for g in members)
                coupled_variants = [v.for_wheels([g.spec for g in members]) for v in variant_models]
                per_group.append(
                    None
                    if any(f is None for f in coupled_variants)
                    else [f for f in coupled_variants if f is not None]
                )
            else:
                groups.append(((len(wins),), self._frf(w.spec)))
                wins.append(w)
                placed.add(w.spec.channel)
                per_group.append([v.for_channel(w.spec) for v in variant_models])
        results: dict[str, tuple[OorEstimate, float, float]] = {}
        intervals: dict[str, OorInterval] = {}
        for key, (wins, groups) in batches.items():
            per_group = variant_frfs.get(key, [])
            with_model = bool(variant_models) and all(g is not None for g in per_group)
            frf_variants: list[list[FrfFunction]] = []
            if with_model:
                frf_variants = [
                    [g[v] for g in per_group if g is not None] for v in range(len(variant_models))
                ]
            time, _, speeds, centres, v_mean, _ = wins[0].arrays()
            all_samples, rows = layout_samples(key[0])
            acc = all_samples[[rows[w.spec.channel] for w in wins]]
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
                angle_rad=angles.get(key),
                frf_variants=frf_variants,
            )
            wanted = []
            for w, est in zip(wins, ests, strict=True):
                results[w.spec.channel] = (est, v_mean, w.centre_distance())
                if c.intervals and w in due:
                    wanted.append((w.spec.channel, est))
            if wanted:
                found_intervals = oor_intervals(
                    [est for _, est in wanted],
                    parameters=pu if with_model else None,
                    confidence=c.interval_confidence,
                    samples=c.interval_samples,
                )
                intervals.update(zip([ch for ch, _ in wanted], found_intervals, strict=True))
        out = []
        for w in due:
            if w.spec.channel not in results:
                continue  # rotation_source encoder without encoder data: no estimate
            est, v_mean, dist = results[w.spec.channel]
            rot = rotations.get(w.spec.channel)
            if rot is None:
                speeds = np.asarray(w.arrays()[2])
                speed = (v_mean, float(speeds.min()), float(speeds.max()))
                rot = AxleRotation("speed", "common", speed_mps=v_mean)
            else:
                speed = (rot.speed_mps, rot.speed_min_mps, rot.speed_max_mps)
            out.append(
                self._update(
                    w.spec.wheel_id,
                    w.spec.channel,
                    est,
                    now_s,
                    speed[0],
                    dist,
                    est.dominant_order,
                    est.dominant_order_level_db,
                    c.source,
                    est,
                    rotation=rot,
                    speed_range=(speed[1], speed[2]),
                    interval=intervals.get(w.spec.channel),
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
        *,
        trusted: bool = True,
        interval: OorInterval | None = None,
    ) -> WheelUpdate:
        """Feed an OOR estimated elsewhere (OorProfile of oor_estimator's measured mode).

        An untrusted OOR (``trusted=False``, D50) updates the wheel but not its trusted level;
        check it with :meth:`oor_trust_decision` first.

        Args:
            wheel_id: The wheel.
            runout_m: Run-out, m (finite, >= 0).
            order_level_db: Orders 1..m, dB re 1 um (NaN allowed: unknown orders).
            dominant_order: Dominant order (0 unknown).
            time_s: Time of the update, s.
            speed_mps: Speed, m/s (needed > 0 with order/speed limits).
            distance_m: Running distance, m (NaN: the history is not extended).
            source: Source text of the alert.
            trusted: From a trusted source (the allow-list, D50): it sets the trusted level.
            interval: The OOR's interval (the OorProfile's interval fields), judged by
                ``alert_policy`` as the pipeline's own (D45); None: the point alone.

        Returns:
            The update.

        Raises:
            InputError: A bad run-out, levels, speed or interval.
        """
        wheel_id, oor = self._external_oor(
            wheel_id, runout_m, order_level_db, dominant_order, speed_mps, distance_m, interval
        )
        return self._update(
            wheel_id,
            "",
            oor,
            float(time_s),
            float(speed_mps),
            float(distance_m),
            oor.dominant_order,
            oor.dominant_order_level_db,
            source,
            None,
            trusted=trusted,
            interval=interval,
        )

    def oor_trust_decision(
        self,
        wheel_id: str,
        runout_m: float,
        order_level_db: npt.ArrayLike,
        dominant_order: int,
        speed_mps: float = math.nan,
    ) -> OorTrustDecision:
        """Whether an external OOR from an untrusted source may be used (D50).

        It may raise the wheel's level or keep it, never lower it below the level of the
        wheel's last trusted evidence (:mod:`~polywear_ros.programs.monitoring.trust`). Nothing
        is changed: feed an accepted profile with ``process_oor(..., trusted=False)``.

        Args:
            wheel_id: The wheel.
            runout_m: Run-out, m.
            order_level_db: Orders 1..m, dB re 1 um.
            dominant_order: Dominant order (0 unknown).
            speed_mps: Speed, m/s (needed > 0 with order/speed limits).

        Returns:
            The decision.

        Raises:
            InputError: The same bad inputs as :meth:`process_oor`.
        """
        wheel_id, oor = self._external_oor(
            wheel_id, runout_m, order_level_db, dominant_order, speed_mps, math.nan, None
        )
        speed = float(speed_mps)
        check = evaluate(oor, self.limits, speed if math.isfinite(speed) and speed > 0 else 1.0)
        return untrusted_oor_decision(wheel_id, int(check.level), self._trusted_level.get(wheel_id))

    def _external_oor(  # noqa: PLR0917 - the OorProfile fields
        self,
        wheel_id: str,
        runout_m: float,
        order_level_db: npt.ArrayLike,
        dominant_order: int,
        speed_mps: float,
        distance_m: float,
        interval: OorInterval | None,
    ) -> tuple[str, ExternalOor]:
        """A checked wheel id and the external OOR (the checks of :meth:`process_oor`)."""
        wheel_id = self.channel_map.check_wheel(str(wheel_id)[: MAX_CHANNEL_NAME_CHARS + 1])
        if np.size(order_level_db) > MAX_ORDERS:
            raise InputError(
                "order_level_db", f"{np.size(order_level_db)} orders", f"at most {MAX_ORDERS}"
            )
        levels = np.asarray(order_level_db, dtype=np.float64).reshape(-1)
        dom = bounded_count("dominant_order", dominant_order, MAX_ORDERS)
        bounded_float(
            "runout_m",
            runout_m,
            0.0,
            MAX_RUNOUT_M,
            unit="m",
            reason="a worn wheel's run-out is at most a few mm",
        )
        bounded_float(
            "distance_m", distance_m, -MAX_DISTANCE_M, MAX_DISTANCE_M, unit="m", allow_nan=True
        )
        dom_db = float(levels[dom - 1]) if 0 < dom <= levels.size else math.nan
        if interval is not None:
            lo = bounded_float(
                "runout_lower_m", interval.runout_lower_m, 0.0, MAX_RUNOUT_M, unit="m"
            )
            hi = bounded_float(
                "runout_upper_m", interval.runout_upper_m, lo, MAX_RUNOUT_M, unit="m"
            )
            if not lo <= float(runout_m) <= hi:
                raise InputError(
                    "runout_m", runout_m, f"within its interval [{lo:.6g}, {hi:.6g}] m"
                )
            for name in ("level_lower_db", "level_upper_db"):
                if np.size(getattr(interval, name)) not in (0, levels.size):
                    raise InputError(
                        name, f"{np.size(getattr(interval, name))} orders", f"{levels.size}"
                    )
        if self.limits.order_speed is not None:
            positive_float("speed_mps", speed_mps, "a speed > 0 m/s (order/speed limits)")
        return wheel_id, ExternalOor(float(runout_m), levels, dom, dom_db)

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
        *,
        rotation: AxleRotation | None = None,
        speed_range: tuple[float, float] = (math.nan, math.nan),
        trusted: bool = True,
        interval: OorInterval | None = None,
    ) -> WheelUpdate:
        speed_for_limits = speed if math.isfinite(speed) and speed > 0 else 1.0
        check = evaluate(
            oor, self.limits, speed_for_limits, interval=interval, policy=self.config.alert_policy
        )
        runout = float(oor.runout_m)
        hist = self._history.setdefault(wheel, [])
        if math.isfinite(dist):
            peak = max((r for _, r in hist), default=0.0)
            if hist and runout < self.config.reprofile_drop_fraction * peak:
                hist.clear()  # re-profiled: the trend restarts
            hist.append((dist, runout))
            if len(hist) > self.config.history_max_points:  # bounded (D42): the newest kept
                del hist[: len(hist) - self.config.history_max_points]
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
            speed_min_mps=speed_range[0],
            speed_max_mps=speed_range[1],
            effective_radius_m=math.nan if rotation is None else rotation.effective_radius_m,
            effective_radius_std_m=(
                math.nan if rotation is None else rotation.effective_radius_std_m
            ),
            rotation_source="" if rotation is None else rotation.source,
            distance_source="" if rotation is None else rotation.distance_source,
            runout_lower_m=math.nan if interval is None else interval.runout_lower_m,
            runout_upper_m=math.nan if interval is None else interval.runout_upper_m,
            dominant_order_level_lower_db=_bound(interval, "level_lower_db", dom),
            dominant_order_level_upper_db=_bound(interval, "level_upper_db", dom),
            interval_confidence=math.nan if interval is None else interval.confidence,
            model_id=self.model_id,
        )
        upd = WheelUpdate(
            wheel,
            channel,
            now_s,
            speed,
            dist,
            runout,
            dom,
            dom_db,
            check,
            fc,
            left,
            alert,
            est,
            rotation,
            speed_range[0],
            speed_range[1],
            self.model_id,
            interval,
        )
        self.latest[wheel] = upd
        if trusted:  # the level an untrusted profile may not lower (D50)
            self._trusted_level[wheel] = int(alert.data_level)
        return upd

    def seed_history(self, wheel_id: str, history: Sequence[tuple[float, float]]) -> None:
        """Start a wheel's forecast history from stored estimates (the condition store, D34).

        Args:
            wheel_id: The wheel.
            history: ``(distance_m, runout_m)`` pairs since its last re-profiling, in this
                run's distance frame (earlier runs at negative distances), oldest first.

        Raises:
            InputError: A non-finite distance or run-out.
        """
        pairs = [(float(d), float(r)) for d, r in history]
        for d, r in pairs:
            if not (math.isfinite(d) and math.isfinite(r)):
                raise InputError(f"history of {wheel_id}", (d, r), "finite (distance, run-out)")
        self._history[wheel_id] = pairs[-self.config.history_max_points :]

    def monitored_rows(self, channels: Sequence[str]) -> list[int]:
        """The rows of a block whose channels map to a configured wheel (D43).

        The comparison buffers and the track-class reference keep state per channel name; only
        channels that the pipeline itself would monitor may create it, so that a rogue block of
        made-up names cannot grow that state (an axle outside 1..64 or a name outside an
        explicit ``channel_map`` maps to no wheel).

        Args:
            channels: The block's channel names.

        Returns:
            Their indices, in order, of the channels with a wheel.
        """
        return [
            i
            for i, c in enumerate(channels)
            if len(str(c)) <= MAX_CHANNEL_NAME_CHARS and self.channel_map.spec(str(c)) is not None
        ]

    def wheel_known(self, wheel_id: str) -> bool:
        """A wheel id of the configuration: in an explicit ``channel_map``, else ``<axle><L|R>``.

        Args:
            wheel_id: The wheel id (e.g. of a restored alert-log line).

        Returns:
            True when the id is one the pipeline can produce.
        """
        if self.channel_map.entries:
            return any(e.wheel_id == wheel_id for e in self.channel_map.entries)
        return parse_wheel_id(wheel_id) is not None

    def distance_to_limit(self, wheel_id: str) -> float:
        """The wheel's distance to the limit from its history alone, m (NaN unknown).

        The forecast an update would report without a new estimate: 0 when its latest
        run-out is at or above the depot limit, NaN when the growth is not significant.
        """
        hist = self._history.get(wheel_id, [])
        if hist and hist[-1][1] >= self.limits.depot_runout_m:
            return 0.0
        fc = self._forecast(hist)
        return fc.distance_to_limit_m if math.isfinite(fc.upper_m) else math.nan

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
                window_m=self.config.forecast_window_m,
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
        """Close the alert log and stop the online calibration's worker thread, if any."""
        if self.online is not None:
            self.online.close()
        if self.log is not None:
            self.log.close()
