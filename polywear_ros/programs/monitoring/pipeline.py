"""Per-wheel monitoring pipeline shared by the ``monitor`` node and ``polywear analyze``.

Pure numpy, no ROS: blocks of axle-box acceleration come in as arrays, frozen dataclasses come
out. SI units; times in s (the caller's clock), distances in m.

The chain for every wheel (DESIGN.md section 6, monitoring/):

1. :class:`ChannelMap`: which acceleration channel belongs to which wheel, and the wheel's
   rolling radius. Entries ``"axle2_left_z=2L"`` or ``"axle2_left_z=2L:0.62"`` (radius in m);
   with no entries a channel named ``axle<N>_<left|right>_z`` maps to wheel ``<N>L``/``<N>R``
   with the nominal radius (other channels are ignored).
2. :class:`WheelWindow`: a sliding window of whole blocks holding at least
   ``window_revolutions`` wheel revolutions. A new estimate is made every
   ``hop_revolutions`` revolutions of new data once the window is full. The window is
   emptied (split) when a block does not continue the previous one: a gap or an overlap of more
   than ``gap_tolerance`` sample periods between the expected and the actual first-sample time,
   or a sample-rate change (relative change above 1e-6). A block with a NaN/inf sample or
   without a speed > 0 is rejected (:class:`BlockRejectedError`) and empties the windows it touches.
3. :func:`~polywear_ros.programs.monitoring.estimate.estimate_oor` through an FRF callable of the
   wheel (:data:`FrfProvider`, pluggable). Two providers are built in:

   - :class:`ModelFrf` (the default, ``frf_kind: model``): the dynamics model's linearized
     FRF of axle-box acceleration per OOR,
     ``frequency_response(model, V_bin, f_grid, "oor", ["axlebox_acceleration"])`` (or
     ``"oor_<wheel>"``, one wheel excited, with ``frf_excitation: per_wheel``). It is computed
     once per speed bin (``frf_speed_bin_mps`` wide; evaluated at the bin centre) on a uniform
     frequency grid (``frf_df_hz`` steps from 0 to just above the highest order's frequency at
     the bin's top speed) and cached; the value of order O at speed V is the grid FRF
     interpolated linearly (real and imaginary parts) at f = V O / (2 pi r) (Eq. 5-4). The
     frequency dependence (resonances) is thus exact to the grid step, while the dependence on
     speed other than through f (the equilibrium creepages) is taken at the bin centre.
     A wheel id the model does not have is mapped to the model wheel on the same side of axle
     ``((N - 1) mod n_axles) + 1`` (e.g. the single wheelset's 1L for 2L), or as given in
     ``model_wheels`` (``"2L=1L"``).
     Coupled inversion (the default with the model FRF): every wheel's OOR order O reaches
     every axle box at the same frequency (the rigid axle carries the other wheel's order with
     0.2-0.7 of the direct amplitude; the bogie frame the other axle's), and the wheels of one
     vehicle share the rolling angle (same radius and speed). The due windows holding the
     same blocks are therefore estimated together
     (:func:`~polywear_ros.programs.monitoring.estimate.
     estimate_oor_groups`: one angle resampling) and inverted per order through the matrix
     ``H[i, j]`` of axle box i per OOR of wheel j alone (``"oor_<wheel>"`` excitations,
     :meth:`ModelFrf.for_wheels`): the whole vehicle when every wheel of the model is
     monitored under its own id, else the two wheels of the axle when both are mapped (same
     radius, same blocks). A wheel without its partner is inverted alone through the FRF of
     ``frf_excitation`` (which then applies only there); so is every wheel with the analytic
     FRF. A partner that is not due itself is estimated with the due wheel without an update.
   - :class:`AnalyticSdofFrf` (``frf_kind: analytic_sdof``): a test and diagnostic FRF, NOT a
     vehicle model: the acceleration of a mass on a spring-damper whose base follows the radius
     deviation, ``H = -(2 pi f)^2 (1 + 2 i zeta f/f0) / (1 - (f/f0)^2 + 2 i zeta f/f0)``. It lets
     a synthetic bag be built and inverted exactly (tests), or a bag be screened without a
     model.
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

:class:`ComparisonBuffer` collects measured and simulated blocks of a channel and compares
them (:func:`~polywear_ros.programs.monitoring.compare.compare_acceleration`) when both hold
``comparison_window_s`` of data at speeds within ``comparison_speed_tolerance`` of each other.
"""

from __future__ import annotations

import math
import re
from collections import deque
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.validation import positive_float
from polywear_ros.programs.monitoring.alerts import Alert, AlertLog, AlertTracker
from polywear_ros.programs.monitoring.compare import (
    AccelerationComparisonResult,
    compare_acceleration,
)
from polywear_ros.programs.monitoring.estimate import FrfFunction, OorEstimate, estimate_oor_groups
from polywear_ros.programs.monitoring.forecast import Forecast, distance_to_limit
from polywear_ros.programs.monitoring.limits import (
    LimitCheck,
    RunoutLimits,
    evaluate,
    load_order_speed_limits,
)

__all__ = [
    "AnalyticSdofFrf",
    "BlockRejectedError",
    "BlockResult",
    "ChannelMap",
    "ChannelSpec",
    "ComparisonBuffer",
    "ExternalOor",
    "FrfProvider",
    "ModelFrf",
    "MonitorConfig",
    "MonitorPipeline",
    "WheelUpdate",
    "WheelWindow",
    "build_frf_provider",
    "default_wheel_of_channel",
    "diagnostic_name",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

_TWO_PI = 2.0 * math.pi
_RATE_TOLERANCE = 1e-6
_CHANNEL_RE = re.compile(r"^axle(\d+)_(left|right)_z$")
_WHEEL_RE = re.compile(r"^(\d+)([LR])$")


# --------------------------------------------------------------------------------------------
# configuration
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class MonitorConfig:
    """The pipeline's settings (the node's parameters, :data:`polywear_ros.io.schemas.MONITOR`).

    Attributes mirror the parameters of the same names (config/monitor.yaml describes each).
    """

    channel_map: tuple[str, ...] = ()
    nominal_radius_m: float = 0.625
    window_revolutions: int = 16
    hop_revolutions: int = 8
    gap_tolerance: float = 0.5
    max_order: int = 40
    samples_per_revolution: int = 256
    min_snr_db: float = 10.0
    frf_kind: str = "model"
    model_config: str = "config/locomotive.yaml"
    frf_excitation: str = "oor"
    model_wheels: tuple[str, ...] = ()
    frf_speed_bin_mps: float = 0.5
    frf_df_hz: float = 0.25
    frf_f0_hz: float = 80.0
    frf_zeta: float = 0.2
    depot_runout_limit_m: float = 2.0e-4
    warn_fraction: float = 0.8
    hysteresis: float = 0.05
    limits_file: str = ""
    limits_interpolation: str = "linear"
    stale_timeout_s: float = 60.0
    alert_log: str = ""
    log_changes_only: bool = False
    forecast_model: str = "exponential"
    forecast_min_points: int = 3
    reprofile_drop_fraction: float = 0.5
    comparison_window_s: float = 2.0
    comparison_speed_tolerance: float = 0.05
    comparison_f_min_hz: float = 5.0
    source: str = "estimated"

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> MonitorConfig:
        """Build from validated parameters (unknown names ignored, missing ones default).

        Args:
            params: Parameter name -> value (e.g. ``PolywearNode.params``).

        Returns:
            The config.
        """
        names = set(cls.__dataclass_fields__)
        values: dict[str, Any] = {}
        for k, v in params.items():
            if k in names:
                values[k] = tuple(v) if isinstance(v, list) else v
        return cls(**values)

    def limits(self, base_dir: str | Path | None = None) -> RunoutLimits:
        """The limits: depot run-out, WARN fraction and the order/speed limits file if set.

        Args:
            base_dir: Folder a relative ``limits_file`` is resolved against (else the working
                directory).

        Returns:
            :class:`~polywear_ros.programs.monitoring.limits.RunoutLimits`.

        Raises:
            ConfigError: A bad limits file or limit values.
        """
        table = None
        if self.limits_file:
            path = resolve_path(self.limits_file, base_dir)
            table = load_order_speed_limits(
                path, "nearest" if self.limits_interpolation == "nearest" else "linear"
            )
        try:
            return RunoutLimits(self.depot_runout_limit_m, self.warn_fraction, table)
        except InputError as exc:
            raise ConfigError(
                "<monitor parameters>", exc.input_name, exc.value, exc.expected
            ) from exc


def resolve_path(path: str | Path, base_dir: str | Path | None = None) -> Path:
    """A configured path: absolute, or relative to the working directory, else to ``base_dir``.

    Args:
        path: The configured path.
        base_dir: Second folder to look in (e.g. the package share folder).

    Returns:
        The first existing candidate, else the path as given.
    """
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists() or base_dir is None:
        return p
    q = Path(base_dir) / p
    return q if q.exists() else p


# --------------------------------------------------------------------------------------------
# channel map
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class ChannelSpec:
    """One acceleration channel of a wheel.

    Attributes:
        channel: Channel name in the blocks (``axle2_left_z``).
        wheel_id: Wheel (``2L``).
        radius_m: Rolling radius of the wheel, m.
    """

    channel: str
    wheel_id: str
    radius_m: float


def default_wheel_of_channel(channel: str) -> str | None:
    """Wheel id of a channel named ``axle<N>_<left|right>_z`` (``axle2_left_z`` -> ``2L``).

    Args:
        channel: Channel name.

    Returns:
        The wheel id, or None for any other name.
    """
    m = _CHANNEL_RE.match(channel)
    if m is None:
        return None
    return f"{int(m.group(1))}{'L' if m.group(2) == 'left' else 'R'}"


def diagnostic_name(wheel_id: str) -> str:
    """The /diagnostics status name of a wheel: ``2L`` -> ``polywear/axle2/left/oor``.

    Args:
        wheel_id: Wheel id (``<axle><L|R>``; other ids give ``polywear/<id>/oor``).

    Returns:
        The name.
    """
    m = _WHEEL_RE.match(wheel_id)
    if m is None:
        return f"polywear/{wheel_id}/oor"
    return f"polywear/axle{int(m.group(1))}/{'left' if m.group(2) == 'L' else 'right'}/oor"


@dataclass(frozen=True)
class ChannelMap:
    """Channel -> wheel and radius (module docstring, step 1).

    Attributes:
        entries: Explicit channels (empty: the ``axle<N>_<side>_z`` naming rule).
        nominal_radius_m: Radius of channels without their own, m.
    """

    entries: tuple[ChannelSpec, ...] = ()
    nominal_radius_m: float = 0.625

    @classmethod
    def parse(
        cls, items: Sequence[str], nominal_radius_m: float, source: str = "<ros parameters>"
    ) -> ChannelMap:
        """Parse ``"channel=wheel"`` or ``"channel=wheel:radius_m"`` entries.

        Args:
            items: The entries (parameter ``channel_map``).
            nominal_radius_m: Default radius, m.
            source: Named in errors.

        Returns:
            The map.

        Raises:
            ConfigError: A malformed entry, a bad radius or a channel given twice.
        """
        r0 = float(nominal_radius_m)
        out: list[ChannelSpec] = []
        seen: set[str] = set()
        for item in items:
            chan, sep, rest = str(item).partition("=")
            wheel, sep2, radius = rest.partition(":")
            chan, wheel = chan.strip(), wheel.strip()
            if not sep or not chan or not wheel:
                raise ConfigError(
                    source,
                    "channel_map",
                    item,
                    "entries 'channel=wheel' or 'channel=wheel:radius_m'",
                )
            r = r0
            if sep2:
                try:
                    r = float(radius)
                except ValueError:
                    r = math.nan
                if not (math.isfinite(r) and 0.1 <= r <= 2.0):
                    raise ConfigError(
                        source, "channel_map", item, "a radius in m between 0.1 and 2 after ':'"
                    )
            if chan in seen:
                raise ConfigError(source, "channel_map", item, "each channel once")
            seen.add(chan)
            out.append(ChannelSpec(chan, wheel, r))
        return cls(tuple(out), r0)

    def spec(self, channel: str) -> ChannelSpec | None:
        """The wheel of a channel, or None when the channel is not monitored."""
        if self.entries:
            return next((e for e in self.entries if e.channel == channel), None)
        wheel = default_wheel_of_channel(channel)
        return None if wheel is None else ChannelSpec(channel, wheel, self.nominal_radius_m)

    def wheel_ids(self) -> tuple[str, ...]:
        """Wheels of the explicit entries (empty with the naming rule)."""
        return tuple(dict.fromkeys(e.wheel_id for e in self.entries))


# --------------------------------------------------------------------------------------------
# FRF providers
# --------------------------------------------------------------------------------------------

FrfProvider = Callable[[ChannelSpec], FrfFunction]
"""``provider(channel_spec) -> frf``; ``frf(orders, speed_mps)`` is the complex axle-box
acceleration per radius deviation (m/s^2 per m) of that wheel at each order (the
:data:`~polywear_ros.programs.monitoring.estimate.FrfFunction` of :func:`estimate_oor`)."""


@dataclass(frozen=True)
class AnalyticSdofFrf:
    """Test/diagnostic FRF: a single-degree-of-freedom base-excited oscillator (module docstring).

    Not a vehicle model; never the default.

    Attributes:
        radius_m: Rolling radius (f = V O / (2 pi r)), m.
        f0_hz: Natural frequency, Hz.
        zeta: Damping ratio.
    """

    radius_m: float
    f0_hz: float = 80.0
    zeta: float = 0.2

    def __call__(self, orders: FloatArray, speed_mps: float) -> ComplexArray:
        """H at the orders for the speed (m/s^2 per m)."""
        f = np.asarray(orders, dtype=np.float64) * float(speed_mps) / (_TWO_PI * self.radius_m)
        r = f / self.f0_hz
        t = (1.0 + 2j * self.zeta * r) / (1.0 - r * r + 2j * self.zeta * r)
        return np.asarray(-((_TWO_PI * f) ** 2) * t, dtype=np.complex128)


class ModelFrf:
    """The dynamics model's axle-box acceleration FRF, cached per speed bin (module docstring).

    Args:
        model: A model from :func:`polywear_ros.physics.dynamics.load_model`.
        excitation: ``"oor"`` (every wheel, in phase) or ``"per_wheel"`` (``"oor_<wheel>"``).
        speed_bin_mps: Width of a speed bin, m/s.
        df_hz: Frequency grid step, Hz.
        model_wheels: Overrides ``"wheel=model_wheel"``.

    Raises:
        ConfigError: A bad override or a model wheel the model does not have.
    """

    def __init__(
        self,
        model: Any,
        excitation: str = "oor",
        speed_bin_mps: float = 0.5,
        df_hz: float = 0.25,
        model_wheels: Sequence[str] = (),
    ) -> None:
        self.model = model
        self.excitation = excitation
        self.speed_bin_mps = positive_float("frf_speed_bin_mps", speed_bin_mps)
        self.df_hz = positive_float("frf_df_hz", df_hz)
        self.wheel_ids: tuple[str, ...] = tuple(model.wheel_ids)
        self.axle_ends: tuple[str, ...] = tuple(model.axle_end_ids())
        self._override: dict[str, str] = {}
        for item in model_wheels:
            w, sep, mw = str(item).partition("=")
            if not sep or mw.strip() not in self.wheel_ids:
                raise ConfigError(
                    "<monitor parameters>",
                    "model_wheels",
                    item,
                    "entries 'wheel=model_wheel' with a model wheel among "
                    + ", ".join(self.wheel_ids),
                )
            self._override[w.strip()] = mw.strip()
        # (speed bin, excitation) -> (frequency grid, H of every axle end (ends, nf))
        self._cache: dict[tuple[int, str], tuple[FloatArray, ComplexArray]] = {}

    def model_wheel(self, wheel_id: str) -> str:
        """The model wheel whose FRF stands for ``wheel_id`` (module docstring, step 3)."""
        if wheel_id in self._override:
            return self._override[wheel_id]
        if wheel_id in self.wheel_ids:
            return wheel_id
        m = _WHEEL_RE.match(wheel_id)
        axles = sorted({int(w[:-1]) for w in self.wheel_ids if _WHEEL_RE.match(w)})
        if m is not None and axles:
            axle = axles[(int(m.group(1)) - 1) % len(axles)]
            candidate = f"{axle}{m.group(2)}"
            if candidate in self.wheel_ids:
                return candidate
        return self.wheel_ids[0]

    def _table(
        self, speed_mps: float, f_needed_hz: float, excitation: str
    ) -> tuple[FloatArray, ComplexArray]:
        from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415 - numba, lazily

        k = math.floor(speed_mps / self.speed_bin_mps)
        entry = self._cache.get((k, excitation))
        if entry is None or entry[0][-1] < f_needed_hz:
            # up to the highest order's frequency at the bin's top speed, 5 % margin
            v_top = (k + 1) * self.speed_bin_mps
            f_top = 1.05 * f_needed_hz * v_top / max(speed_mps, 1e-9)
            grid = np.arange(math.ceil(f_top / self.df_hz) + 1, dtype=np.float64)
            grid *= self.df_hz
            h = frequency_response(
                self.model,
                (k + 0.5) * self.speed_bin_mps,
                grid,
                excitation,
                ["axlebox_acceleration"],
            )["axlebox_acceleration"]
            entry = (grid, np.asarray(h, dtype=np.complex128))
            self._cache[(k, excitation)] = entry
        return entry

    def for_channel(self, spec: ChannelSpec) -> FrfFunction:
        """The FRF function of one channel's wheel (an :data:`FrfProvider`)."""
        mw = self.model_wheel(spec.wheel_id)
        row = self.axle_ends.index(mw) if mw in self.axle_ends else self.wheel_ids.index(mw)
        excitation = "oor" if self.excitation == "oor" else f"oor_{mw}"
        radius = spec.radius_m

        def frf(orders: FloatArray, speed_mps: float) -> ComplexArray:
            o = np.asarray(orders, dtype=np.float64)
            f = o * float(speed_mps) / (_TWO_PI * radius)
            grid, h = self._table(float(speed_mps), float(f.max()), excitation)
            hr = h[row]
            return np.asarray(
                np.interp(f, grid, hr.real) + 1j * np.interp(f, grid, hr.imag), dtype=np.complex128
            )

        return frf

    __call__ = for_channel

    def for_wheels(self, specs: Sequence[ChannelSpec]) -> FrfFunction | None:
        """The coupled FRF of several wheels (an axle, the vehicle; module docstring, step 3).

        ``frf(orders, speed) -> (m, k, k)``: element ``[O - 1, i, j]`` is the acceleration of
        the axle box of ``specs[i]``'s model wheel per OOR of ``specs[j]``'s model wheel alone
        (``frequency_response(..., "oor_<wheel>", ["axlebox_acceleration"])``), at the
        frequency V O / (2 pi r) of the first spec's radius (a rigid axle: one rolling angle).

        Args:
            specs: The channels of the wheels.

        Returns:
            The FRF, or None when two specs stand for the same model wheel or a model wheel
            has no axle box.
        """
        mws = [self.model_wheel(s.wheel_id) for s in specs]
        if len(set(mws)) != len(mws) or any(mw not in self.axle_ends for mw in mws):
            return None
        rows = [self.axle_ends.index(mw) for mw in mws]
        excitations = [f"oor_{mw}" for mw in mws]
        radius = specs[0].radius_m

        def frf(orders: FloatArray, speed_mps: float) -> ComplexArray:
            o = np.asarray(orders, dtype=np.float64)
            f = o * float(speed_mps) / (_TWO_PI * radius)
            out = np.empty((o.size, len(rows), len(rows)), dtype=np.complex128)
            for j, exc in enumerate(excitations):
                grid, h = self._table(float(speed_mps), float(f.max()), exc)
                for i, row in enumerate(rows):
                    hr = h[row]
                    out[:, i, j] = np.interp(f, grid, hr.real) + 1j * np.interp(f, grid, hr.imag)
            return out

        return frf


def build_frf_provider(config: MonitorConfig, base_dir: str | Path | None = None) -> FrfProvider:
    """The FRF provider the config names (``frf_kind``).

    Args:
        config: The pipeline config.
        base_dir: Folder a relative ``model_config`` is also looked up in.

    Returns:
        ``provider(channel_spec) -> frf(orders, speed_mps)``.

    Raises:
        ConfigError: An unknown kind or a bad model config.
    """
    if config.frf_kind == "analytic_sdof":
        f0, zeta = float(config.frf_f0_hz), float(config.frf_zeta)
        return lambda spec: AnalyticSdofFrf(spec.radius_m, f0, zeta)
    if config.frf_kind == "model":
        from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba, lazily

        model = load_model(resolve_path(config.model_config, base_dir))
        return ModelFrf(
            model,
            config.frf_excitation,
            config.frf_speed_bin_mps,
            config.frf_df_hz,
            config.model_wheels,
        ).for_channel
    raise ConfigError(
        "<monitor parameters>", "frf_kind", config.frf_kind, "'model' or 'analytic_sdof'"
    )


# --------------------------------------------------------------------------------------------
# sliding window of one wheel
# --------------------------------------------------------------------------------------------


class BlockRejectedError(InputError):
    """A block the pipeline cannot use (NaN/inf samples, no speed, bad shape)."""


@dataclass(frozen=True)
class _Segment:
    t0_s: float
    samples: FloatArray
    speed_mps: float
    distance_m: float  # at the first sample (the odometer when the block had none)


class WheelWindow:
    """Sliding window of whole blocks of one wheel's channel (module docstring, step 2).

    Args:
        spec: The channel and wheel.
        window_revolutions: Revolutions the window holds before an estimate.
        hop_revolutions: New revolutions between estimates.
        gap_tolerance: Allowed mismatch of a block's start time, in sample periods.
    """

    def __init__(
        self,
        spec: ChannelSpec,
        window_revolutions: int,
        hop_revolutions: int,
        gap_tolerance: float = 0.5,
    ) -> None:
        self.spec = spec
        self.window_revolutions = int(window_revolutions)
        self.hop_revolutions = int(hop_revolutions)
        self.gap_tolerance = float(gap_tolerance)
        self._segments: deque[_Segment] = deque()
        self._revs: deque[float] = deque()
        self._rate = math.nan
        self._next_t = math.nan
        self._new_revs = 0.0
        self.odometer_m = 0.0
        self.splits = 0
        self.last_split_reason = ""

    @property
    def revolutions(self) -> float:
        """Revolutions held."""
        return float(sum(self._revs))

    def reset(self, reason: str) -> None:
        """Empty the window (a gap, a rate change, a rejected block)."""
        if self._segments:
            self.splits += 1
        self.last_split_reason = reason
        self._segments.clear()
        self._revs.clear()
        self._new_revs = 0.0
        self._next_t = math.nan

    def add(
        self,
        t0_s: float,
        sample_rate_hz: float,
        samples: FloatArray,
        speed_mps: float,
        distance_m: float,
    ) -> bool:
        """Append a block; split first when it does not continue the window.

        Args:
            t0_s: Time of the first sample, s.
            sample_rate_hz: Sample rate, Hz.
            samples: The channel's samples, m/s^2 (finite).
            speed_mps: Block speed, m/s (> 0).
            distance_m: Running distance at the first sample, m (NaN: odometer).

        Returns:
            True when an estimate is due (window full and ``hop_revolutions`` new).
        """
        n = samples.size
        if self._segments:
            if abs(sample_rate_hz - self._rate) > _RATE_TOLERANCE * self._rate:
                self.reset(f"sample rate changed from {self._rate:g} to {sample_rate_hz:g} Hz")
            elif abs(t0_s - self._next_t) > self.gap_tolerance / sample_rate_hz:
                what = "gap" if t0_s > self._next_t else "overlap"
                self.reset(
                    f"{what} of {abs(t0_s - self._next_t):.6g} s before the block at {t0_s:.6f} s"
                )
        self._rate = float(sample_rate_hz)
        duration = n / self._rate
        d = float(distance_m) if math.isfinite(distance_m) else self.odometer_m
        self.odometer_m = d + speed_mps * duration
        revs = speed_mps * duration / (_TWO_PI * self.spec.radius_m)
        self._segments.append(_Segment(float(t0_s), samples, float(speed_mps), d))
        self._revs.append(revs)
        self._new_revs += revs
        self._next_t = float(t0_s) + duration
        # drop the oldest blocks while the rest still holds a full window
        while len(self._revs) > 1 and sum(self._revs) - self._revs[0] >= self.window_revolutions:
            self._segments.popleft()
            self._revs.popleft()
        full = sum(self._revs) >= self.window_revolutions
        if full and self._new_revs >= self.hop_revolutions:
            self._new_revs = 0.0
            return True
        return False

    def layout(self) -> tuple[Any, ...]:
        """The blocks held: rate, radius, start time, length and speed of each.

        Windows with the same layout share the rolling angle.
        """
        return (
            self._rate,
            self.spec.radius_m,
            *((s.t0_s, s.samples.size, s.speed_mps) for s in self._segments),
        )

    def samples(self) -> FloatArray:
        """The window's samples, m/s^2."""
        return np.concatenate([s.samples for s in self._segments])

    def centre_distance(self) -> float:
        """Running distance at the centre of the window, m (as :meth:`arrays`)."""
        segs = list(self._segments)
        sizes = np.array([s.samples.size for s in segs], dtype=np.float64)
        n = float(sizes.sum())
        t_mid = 0.5 * (n - 1) / self._rate
        block_t0 = np.cumsum([0.0, *sizes[:-1]]) / self._rate
        k = int(np.searchsorted(block_t0, t_mid, side="right")) - 1
        return float(segs[k].distance_m + segs[k].speed_mps * (t_mid - block_t0[k]))

    def arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float, float]:
        """The window as arrays.

        Returns:
            ``(time_s, acceleration, speed per block, block centre times, mean speed,
            distance at the window centre)``; times relative to the window's first sample.
        """
        segs = list(self._segments)
        sizes = [s.samples.size for s in segs]
        n = int(sum(sizes))
        # times relative to the window's first sample (an epoch stamp would cost precision)
        time = np.arange(n, dtype=np.float64) / self._rate
        acc = np.concatenate([s.samples for s in segs])
        speeds = np.array([s.speed_mps for s in segs])
        starts = np.cumsum([0, *sizes[:-1]])
        centres = (starts + 0.5 * np.asarray(sizes)) / self._rate
        # distance at the centre of the window (linear in time between block starts)
        t_mid = 0.5 * (time[0] + time[-1])
        d0 = np.array([s.distance_m for s in segs])
        block_t0 = starts / self._rate
        k = int(np.searchsorted(block_t0, t_mid, side="right")) - 1
        dist = float(d0[k] + speeds[k] * (t_mid - block_t0[k]))
        v_mean = float(np.average(speeds, weights=np.asarray(sizes, dtype=np.float64)))
        return time, acc, speeds, centres, v_mean, dist


# --------------------------------------------------------------------------------------------
# results
# --------------------------------------------------------------------------------------------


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
    """

    updates: tuple[WheelUpdate, ...] = ()
    rejected: tuple[tuple[str, str], ...] = ()
    splits: tuple[tuple[str, str], ...] = ()
    ignored: tuple[str, ...] = ()


# --------------------------------------------------------------------------------------------
# the pipeline
# --------------------------------------------------------------------------------------------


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
                rejected one by one in the result instead.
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
            before = window.splits
            due_now = window.add(t0, fs, row.copy(), v, float(distance_m))
            # data came: the STALE clock restarts even between estimates (alerts.touch)
            self.tracker.touch(spec.wheel_id, now)
            if window.splits != before:
                splits.append((spec.channel, window.last_split_reason))
            if due_now:
                due.append(window)
        updates.extend(self._estimate_due(due, now))
        return BlockResult(tuple(updates), tuple(rejected), tuple(splits), ignored)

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
        m = _WHEEL_RE.match(window.spec.wheel_id)
        if model is None or m is None:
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
            other = f"{int(m.group(1))}{'R' if m.group(2) == 'L' else 'L'}"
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


# --------------------------------------------------------------------------------------------
# measured against simulated
# --------------------------------------------------------------------------------------------


class ComparisonBuffer:
    """Measured and simulated blocks of every channel, compared at the same speed.

    Args:
        window_s: Seconds of each record compared.
        speed_tolerance: Largest relative speed difference of the two records.
        f_min_hz: Lowest band edge of the comparison, Hz.
    """

    def __init__(
        self, window_s: float = 2.0, speed_tolerance: float = 0.05, f_min_hz: float = 5.0
    ) -> None:
        self.window_s = positive_float("comparison_window_s", window_s)
        self.speed_tolerance = float(speed_tolerance)
        self.f_min_hz = float(f_min_hz)
        # (kind, channel) -> (rate, [samples], [speeds], total samples)
        self._buf: dict[tuple[str, str], tuple[float, list[FloatArray], list[float]]] = {}

    def add(
        self,
        kind: str,
        channels: Sequence[str],
        data: npt.ArrayLike,
        sample_rate_hz: float,
        speed_mps: float,
    ) -> list[AccelerationComparisonResult]:
        """Add a block (``kind`` ``"measured"`` or ``"simulated"``); comparisons now due.

        Args:
            kind: ``"measured"`` or ``"simulated"``.
            channels: Channel names.
            data: Samples, shape ``(n_channels, n)``, m/s^2.
            sample_rate_hz: Rate, Hz.
            speed_mps: Block speed, m/s (a block without a finite speed > 0 is dropped).

        Returns:
            One result per channel whose two records are complete and at the same speed.
        """
        arr = np.asarray(data, dtype=np.float64)
        fs, v = float(sample_rate_hz), float(speed_mps)
        if not (math.isfinite(v) and v > 0 and math.isfinite(fs) and fs > 0) or arr.ndim != 2:
            return []
        out = []
        for i, ch in enumerate(channels):
            row = arr[i]
            if not np.all(np.isfinite(row)):
                continue
            key = (kind, str(ch))
            rate, blocks, speeds = self._buf.get(key, (fs, [], []))
            if rate != fs:
                blocks, speeds = [], []
            blocks.append(row.copy())
            speeds.append(v)
            self._buf[key] = (fs, blocks, speeds)
            res = self._try(str(ch))
            if res is not None:
                out.append(res)
        return out

    def _record(self, kind: str, ch: str) -> tuple[float, FloatArray, float] | None:
        item = self._buf.get((kind, ch))
        if item is None:
            return None
        fs, blocks, speeds = item
        n = sum(b.size for b in blocks)
        if n < self.window_s * fs:
            return None
        x = np.concatenate(blocks)[-round(self.window_s * fs) :]
        w = np.array([b.size for b in blocks], dtype=np.float64)
        return fs, x, float(np.average(speeds, weights=w))

    def _try(self, ch: str) -> AccelerationComparisonResult | None:
        m = self._record("measured", ch)
        s = self._record("simulated", ch)
        if m is None or s is None:
            # keep only the newest window of a complete record while waiting for the other
            for kind in ("measured", "simulated"):
                self._trim(kind, ch)
            return None
        if abs(m[2] - s[2]) > self.speed_tolerance * max(m[2], s[2]):
            for kind in ("measured", "simulated"):
                self._trim(kind, ch)
            return None
        self._buf.pop(("measured", ch), None)
        self._buf.pop(("simulated", ch), None)
        try:
            return compare_acceleration(
                m[1],
                s[1],
                m[0],
                s[0],
                speed_mps=0.5 * (m[2] + s[2]),
                channel=ch,
                f_min_hz=self.f_min_hz,
            )
        except InputError:
            return None

    def _trim(self, kind: str, ch: str) -> None:
        item = self._buf.get((kind, ch))
        if item is None:
            return
        fs, blocks, speeds = item
        keep = self.window_s * fs
        while len(blocks) > 1 and sum(b.size for b in blocks[1:]) >= keep:
            blocks.pop(0)
            speeds.pop(0)
