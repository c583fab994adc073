"""A simulated reference on the measured track class, and each band's excess over its spread.

Pure numpy/scipy, no ROS (docs/decisions.md D41). The measured-vs-simulated comparison of
:mod:`.compare` set a measured record against one simulated record of a healthy vehicle on a
perfect track, so a healthy channel read tens of dB over it (the track's irregularity and the
rail's roughness were missing) and a polygonal wheel could not be told from a round one. Here the
reference is a *distribution*:

- **Track class.** Round wheels run on the long-wave irregularity spectrum (``track_spectrum``,
  FRA 5 by default) plus short-wave rail roughness, the ISO 3095:2013 limit + an offset
  (:func:`polywear_ros.physics.excitation.roughness.track_with_roughness`, D37/D38), at the
  measured speed, through the same acquisition chain (sensor noise, anti-alias low-pass,
  decimation) as the demo generator (:mod:`polywear_ros.programs.studies.demo_data`).
- **Unknown roughness.** A real rail's offset is not known to the monitor; the class states a
  range, ``[offset - range / 2, offset + range / 2]`` dB over ISO 3095 (default 5 +- 5 dB, i.e.
  0-10 dB: a ground rail is near the limit, a rail with corrugation onset 10 dB over it). The
  ``seeds`` random tracks of the reference take offsets evenly spread over that range (seed j:
  ``lo + (j + 1/2) range / seeds``), so the spread of the reference includes the class's range
  and not only the scatter of one rail.
- **Statistic.** Each seed's run is cut into windows of ``window_s`` (half-overlapping); each
  window gives the band levels of :mod:`.compare` (Welch PSD, band integral, dB re 1 m/s^2).
  Over all windows of all seeds, per channel and band: the mean level and the standard
  deviation in dB (a prediction spread for one measured window, which is what the monitor
  compares), floored at ``min_spread_db``.
- **Bands.** The base-10 one-third octave bands of :mod:`.compare` (from ``f_min_hz`` up to the
  Nyquist frequency) and order bands: order O of a wheel of radius r at speed V covers
  ``[(O - 1/2), (O + 1/2)] V / (2 pi r)`` Hz, orders 1 .. ``max_order`` (the OOR orders' bands).
- **Excess.** For a measured level L: ``z = (L - mean) / spread`` and the excess in dB over the
  upper edge of the spread, ``L - (mean + k spread)`` (``k_sigma``, default 3.5).
- **Cross-channel z.** Each axle box's level minus the median over the axle boxes of the same
  window (:func:`relative_levels`), against the reference's same statistic: ``z_relative``. It
  cancels what every axle shares (roughness level, track stiffness), which makes the
  track-class spread wide.
- **Decision rule** (docs/decisions.md D46, fixed before it was evaluated on new seeds): with at
  least 3 axle boxes a band is *above* when ``z_relative > k_relative`` (7.0) or
  ``z > k_shared`` (5.0: a polygon on every wheel, which the cross-channel z cancels); with
  fewer (or for a channel that is not an axle box) when ``z > k_sigma`` (3.5: D41's rule),
  and the comparison says so in ``rule``.

:class:`ReferenceCache` keeps one reference per speed bin (geometric bins of relative width
``bin_width``, default 4 %: the reference at the bin's centre speed, at most 2 % off the
measured speed), so the monitor simulates once per bin, not per window.
:func:`reference_from_records` builds the same statistic from recorded simulated data (the
offline ``polywear compare``).
"""

from __future__ import annotations

import dataclasses
import math
import re
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import numpy.typing as npt
from scipy import signal as sps

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_float
from polywear_ros.programs.monitoring.compare import band_levels_db, third_octave_bands_hz

__all__ = [
    "AXLEBOX_CHANNEL",
    "PERTURBED_PARAMETERS",
    "RULE_CROSS_CHANNEL",
    "RULE_TRACK_CLASS",
    "BandSet",
    "ReferenceBands",
    "ReferenceCache",
    "ReferenceComparator",
    "ReferenceComparison",
    "ReferenceTrackClass",
    "compare_channels_with_reference",
    "compare_with_reference",
    "comparison_bands",
    "reference_from_records",
    "relative_levels",
    "simulate_reference",
    "track_class_from_params",
    "window_band_levels",
]

FloatArray = npt.NDArray[np.float64]

#: Model parameters the reference samples within ``parameter_spread`` (dotted keys).
PERTURBED_PARAMETERS = ("track.kz_npm", "track.cz_nspm", "primary.kz_npm", "primary.cz_nspm")
#: Channels of the cross-channel statistic: the axle boxes (vertical).
AXLEBOX_CHANNEL = re.compile(r"^axle\d+_(left|right)_z$")
THIRD_OCTAVE = "third_octave"
ORDER = "order"
#: ``ReferenceComparison.rule`` of the D46 rule (cross-channel z or the wider track-class z).
RULE_CROSS_CHANNEL = "cross-channel"
#: Prefix of the fall-back rule's name (D41's ``z > k_sigma``), followed by the reason.
RULE_TRACK_CLASS = "track-class"


@dataclass(frozen=True)
class ReferenceTrackClass:
    """The track class and the statistic of a simulated reference (module docstring).

    Attributes:
        track_spectrum: Long-wave vertical irregularity spectrum (``fra5``, ...).
        roughness_offset_db: Centre of the rail roughness range, dB over the ISO 3095 limit.
        roughness_range_db: Full width of that range, dB (0: one offset).
        seeds: Random tracks (seeds) of the reference.
        base_seed: Track seed of the first reference run (seed j uses ``base_seed + j``).
        parameter_spread: Relative range of the model parameters the reference samples: the
            track's vertical stiffness and damping and the primary suspension's vertical
            stiffness and damping each times a factor in [1 - s, 1 + s] (0: the nominal model).
        healthy_runout_m: Radius run-out of the reference's healthy wheels, m (orders 1-40,
            amplitudes as 1/O, random phases; 0: round wheels).
        duration_s: Simulated seconds per seed.
        window_s: Seconds of one compared window (the measured windows' length).
        noise_rms_mps2: RMS of the band-limited sensor noise added to the reference, m/s^2.
        lowpass_hz: -3 dB frequency of the anti-alias low-pass, Hz (at most 0.4 x the rate).
        f_min_hz: Lowest one-third octave band edge, Hz.
        max_order: Highest OOR order band.
        k_sigma: Upper edge of the spread in standard deviations (the track-class z's threshold
            where the cross-channel z does not exist; the shaded band of the figures).
        k_relative: Threshold of the cross-channel z (D46).
        k_shared: Threshold of the track-class z when the cross-channel z exists (D46).
        min_spread_db: Floor of the spread, dB.
        bin_width: Relative width of the speed bins of :class:`ReferenceCache`.
    """

    track_spectrum: str = "fra5"
    roughness_offset_db: float = 5.0
    roughness_range_db: float = 10.0
    seeds: int = 8
    base_seed: int = 9001
    parameter_spread: float = 0.3
    healthy_runout_m: float = 3.0e-5
    duration_s: float = 4.0
    window_s: float = 2.0
    noise_rms_mps2: float = 0.05
    lowpass_hz: float = 2000.0
    f_min_hz: float = 5.0
    max_order: int = 40
    k_sigma: float = 3.5
    k_relative: float = 7.0
    k_shared: float = 5.0
    min_spread_db: float = 1.0
    bin_width: float = 0.04

    def __post_init__(self) -> None:
        if self.seeds < 2:
            raise InputError("reference_seeds", self.seeds, "at least 2 random tracks")
        positive_float("reference_duration_s", self.duration_s)
        positive_float("comparison_window_s", self.window_s)
        if self.window_s > self.duration_s:
            raise InputError(
                "reference_duration_s",
                self.duration_s,
                f"at least comparison_window_s = {self.window_s} s",
            )
        if not (math.isfinite(self.roughness_range_db) and self.roughness_range_db >= 0):
            raise InputError("reference_roughness_range_db", self.roughness_range_db, "dB >= 0")
        positive_float("reference_k_sigma", self.k_sigma)
        positive_float("ReferenceTrackClass.k_relative", self.k_relative)
        positive_float("ReferenceTrackClass.k_shared", self.k_shared)
        if not (math.isfinite(self.min_spread_db) and self.min_spread_db >= 0):
            raise InputError("reference_min_spread_db", self.min_spread_db, "dB >= 0")
        if not (0 <= self.parameter_spread < 1):
            raise InputError(
                "reference_parameter_spread", self.parameter_spread, "a fraction in [0, 1)"
            )
        if not (math.isfinite(self.healthy_runout_m) and 0 <= self.healthy_runout_m < 1e-3):
            raise InputError("reference_healthy_runout_m", self.healthy_runout_m, "m in [0, 1e-3)")
        if not (0 < self.bin_width < 0.5):
            raise InputError("reference_speed_bin_width", self.bin_width, "a fraction in (0, 0.5)")

    def roughness_offsets_db(self) -> FloatArray:
        """The roughness offset of every seed, dB over ISO 3095 (evenly over the range)."""
        lo = self.roughness_offset_db - 0.5 * self.roughness_range_db
        return lo + (np.arange(self.seeds) + 0.5) * self.roughness_range_db / self.seeds

    def parameter_factors(self) -> list[dict[str, float]]:
        """The model parameter factors of every seed: a Latin hypercube over [1 - s, 1 + s].

        Each of :data:`PERTURBED_PARAMETERS` takes every one of the ``seeds`` strata once, in an
        order drawn from ``base_seed`` (so the seeds cover each parameter's range evenly).
        """
        rng = np.random.default_rng([self.base_seed, 41])
        n, s = self.seeds, self.parameter_spread
        centres = 1.0 - s + (np.arange(n) + 0.5) * 2.0 * s / n
        cols = {name: centres[rng.permutation(n)] for name in PERTURBED_PARAMETERS}
        return [{name: float(cols[name][j]) for name in PERTURBED_PARAMETERS} for j in range(n)]


@dataclass(frozen=True)
class BandSet:
    """The compared bands: one-third octave bands, then order bands.

    Attributes:
        kind: ``"third_octave"`` or ``"order"`` per band.
        label: ``"31.5 Hz"`` / ``"order 19"`` per band.
        number: The base-10 band index k, or the order O, per band.
        lower_hz: Lower edges, Hz.
        upper_hz: Upper edges, Hz.
        centre_hz: Centres, Hz (10^(k/10), or O V / (2 pi r)).
    """

    kind: tuple[str, ...]
    label: tuple[str, ...]
    number: npt.NDArray[np.int64]
    lower_hz: FloatArray
    upper_hz: FloatArray
    centre_hz: FloatArray

    @property
    def size(self) -> int:
        """Number of bands."""
        return len(self.kind)


def comparison_bands(
    speed_mps: float,
    radius_m: float,
    sample_rate_hz: float,
    *,
    f_min_hz: float = 5.0,
    max_order: int = 40,
) -> BandSet:
    """One-third octave bands in [f_min_hz, fs / 2] and order bands 1..max_order below fs / 2.

    Args:
        speed_mps: Running speed, m/s.
        radius_m: Wheel rolling radius, m.
        sample_rate_hz: Sample rate, Hz.
        f_min_hz: Lowest one-third octave edge, Hz.
        max_order: Highest order band.

    Returns:
        :class:`BandSet`.

    Raises:
        InputError: A speed, radius or rate not > 0.
    """
    v = positive_float("speed_mps", speed_mps)
    r = positive_float("radius_m", radius_m)
    fs = positive_float("sample_rate_hz", sample_rate_hz)
    k, centre, lo, hi = third_octave_bands_hz(f_min_hz, 0.5 * fs)
    f_rot = v / (2.0 * math.pi * r)
    orders = np.arange(1, int(max_order) + 1, dtype=np.int64)
    orders = orders[(orders + 0.5) * f_rot <= 0.5 * fs]
    of = orders.astype(np.float64)
    kind = (THIRD_OCTAVE,) * k.size + (ORDER,) * orders.size
    label = tuple(f"{c:.4g} Hz" for c in centre) + tuple(f"order {o}" for o in orders)
    return BandSet(
        kind=kind,
        label=label,
        number=np.concatenate((k, orders)),
        lower_hz=np.concatenate((lo, (of - 0.5) * f_rot)),
        upper_hz=np.concatenate((hi, (of + 0.5) * f_rot)),
        centre_hz=np.concatenate((centre, of * f_rot)),
    )


def window_band_levels(
    data_mps2: npt.ArrayLike, sample_rate_hz: float, window_s: float, bands: BandSet
) -> FloatArray:
    """Band levels of every half-overlapping window of every channel.

    Each window's PSD is the Welch estimate of :func:`polywear_ros.programs.monitoring.compare.
    compare_acceleration` (Hann, 50 % overlap, segments of the largest power of two <= 2 fs
    samples and <= the window).

    Args:
        data_mps2: Accelerations, shape ``(channels, n)``, m/s^2.
        sample_rate_hz: Rate, Hz.
        window_s: Window length, s.
        bands: The bands.

    Returns:
        Levels in dB re 1 m/s^2, shape ``(channels, windows, bands)`` (no window when the record
        is shorter than one window).

    Raises:
        InputError: Not a finite 2-d array, or a window shorter than 16 samples.
    """
    x = np.asarray(data_mps2, dtype=np.float64)
    if x.ndim != 2 or not np.all(np.isfinite(x)):
        raise InputError("data_mps2", f"shape {x.shape}", "finite m/s^2, shape (channels, n)")
    fs = positive_float("sample_rate_hz", sample_rate_hz)
    n_win = round(positive_float("window_s", window_s) * fs)
    if n_win < 16:
        raise InputError("window_s", window_s, f"at least 16 samples at {fs:g} Hz")
    hop = max(1, n_win // 2)
    starts = np.arange(0, x.shape[1] - n_win + 1, hop)
    if starts.size == 0:
        return np.zeros((x.shape[0], 0, bands.size))
    idx = starts[:, None] + np.arange(n_win)[None, :]
    seg = 1 << math.floor(math.log2(min(n_win, 2.0 * fs)))
    f, p = sps.welch(
        x[:, idx], fs=fs, window="hann", nperseg=seg, detrend="constant", scaling="density", axis=-1
    )
    flat = p.reshape(-1, f.size)
    levels = np.stack([band_levels_db(f, row, bands.lower_hz, bands.upper_hz) for row in flat])
    return levels.reshape(x.shape[0], starts.size, bands.size)


@dataclass(frozen=True)
class ReferenceBands:
    """The reference's band statistic per channel (module docstring).

    Attributes:
        speed_mps: Speed of the reference, m/s.
        channels: Channel names, one per row.
        bands: The bands (order bands at ``speed_mps``).
        mean_db: Mean band level over all windows, dB re 1 m/s^2, shape ``(channels, bands)``.
        spread_db: Standard deviation of the band level (floored), dB, same shape.
        n_windows: Windows the statistic is over.
        k_sigma: Upper edge of the spread in spreads.
        source: What made the reference (``"simulated track class"``, the bag path).
        roughness_offsets_db: The seeds' roughness offsets over ISO 3095, dB (empty for a bag).
        relative_mean_db: Mean of the cross-channel level (a channel's band level minus the
            median over the axle-box channels in the same window), dB, shape
            ``(channels, bands)``; NaN for the other channels or with fewer than 3 axle boxes.
        relative_spread_db: Its standard deviation (floored), dB.
        k_relative: Threshold of the cross-channel z (D46).
        k_shared: Threshold of the track-class z beside the cross-channel z (D46).
    """

    speed_mps: float
    channels: tuple[str, ...]
    bands: BandSet
    mean_db: FloatArray
    spread_db: FloatArray
    n_windows: int
    k_sigma: float
    source: str
    roughness_offsets_db: FloatArray
    relative_mean_db: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    relative_spread_db: FloatArray = field(default_factory=lambda: np.zeros((0, 0)))
    k_relative: float = 7.0
    k_shared: float = 5.0

    @property
    def upper_db(self) -> FloatArray:
        """Upper edge of the spread, mean + k spread, dB."""
        return self.mean_db + self.k_sigma * self.spread_db

    @property
    def lower_db(self) -> FloatArray:
        """Lower edge of the spread, mean - k spread, dB."""
        return self.mean_db - self.k_sigma * self.spread_db

    def row(self, channel: str) -> int:
        """Row of a channel.

        Raises:
            InputError: The reference has no such channel.
        """
        try:
            return self.channels.index(channel)
        except ValueError:
            raise InputError(
                "channel", channel, f"a channel of the reference ({', '.join(self.channels)})"
            ) from None


def _group_rows(channels: Sequence[str]) -> npt.NDArray[np.int64]:
    """Rows of the axle-box channels (:data:`AXLEBOX_CHANNEL`)."""
    return np.array(
        [i for i, c in enumerate(channels) if AXLEBOX_CHANNEL.match(str(c))], dtype=np.int64
    )


def relative_levels(levels: FloatArray, channels: Sequence[str]) -> FloatArray:
    """Cross-channel levels: each axle box's level minus the median over the axle boxes.

    The median is taken per window and band over the axle-box channels; what all axles share
    (the rail roughness level, the track's stiffness and damping, the speed) cancels, a polygon
    on one axle does not (it moves the median of 8 channels little).

    Args:
        levels: Band levels, shape ``(channels, windows, bands)``, dB.
        channels: Channel names of the rows.

    Returns:
        Same shape, dB; NaN for the rows that are not axle boxes, and everywhere with fewer than
        3 axle-box channels.
    """
    out = np.full(levels.shape, np.nan)
    rows = _group_rows(channels)
    if rows.size >= 3:
        finite = np.where(np.isfinite(levels[rows]), levels[rows], np.nan)
        med = np.nanmedian(finite, axis=0)
        out[rows] = finite - med[None]
    return out


def _statistic(levels: FloatArray, min_spread_db: float) -> tuple[FloatArray, FloatArray]:
    """Mean and floored standard deviation over axis 1 of (channels, windows, bands) dB."""
    finite = np.where(np.isfinite(levels), levels, np.nan)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)  # all-NaN rows: NaN, as wanted
        mean = np.nanmean(finite, axis=1)
        std = np.nanstd(finite, axis=1, ddof=1) if levels.shape[1] > 1 else np.zeros_like(mean)
    return mean, np.maximum(np.nan_to_num(std, nan=0.0), min_spread_db)


def reference_from_records(
    records: Sequence[npt.ArrayLike],
    channels: Sequence[str],
    sample_rate_hz: float,
    speed_mps: float,
    *,
    radius_m: float,
    track_class: ReferenceTrackClass | None = None,
    source: str = "recorded",
    roughness_offsets_db: npt.ArrayLike = (),
) -> ReferenceBands:
    """The reference statistic of recorded (or just simulated) records of the same channels.

    Args:
        records: One array ``(channels, n)`` per random track (or one recorded bag), m/s^2.
        channels: Channel names of the rows.
        sample_rate_hz: Rate of the records, Hz.
        speed_mps: Speed of the records, m/s (the order bands).
        radius_m: Wheel rolling radius, m.
        track_class: Window length, bands, ``k_sigma``, ``min_spread_db`` (default: defaults).
        source: Named in the result.
        roughness_offsets_db: The records' roughness offsets (metadata).

    Returns:
        :class:`ReferenceBands`.

    Raises:
        InputError: No record, rows that are not the channels, or no complete window.
    """
    tc = ReferenceTrackClass() if track_class is None else track_class
    if not records:
        raise InputError("records", 0, "at least one record")
    bands = comparison_bands(
        speed_mps, radius_m, sample_rate_hz, f_min_hz=tc.f_min_hz, max_order=tc.max_order
    )
    parts = []
    for rec in records:
        arr = np.asarray(rec, dtype=np.float64)
        if arr.ndim != 2 or arr.shape[0] != len(channels):
            raise InputError("records", f"shape {arr.shape}", f"({len(channels)} channels, n)")
        parts.append(window_band_levels(arr, sample_rate_hz, tc.window_s, bands))
    levels = np.concatenate(parts, axis=1)
    if levels.shape[1] < 2:
        raise InputError(
            "records", f"{levels.shape[1]} window(s)", f"at least 2 windows of {tc.window_s} s"
        )
    mean, spread = _statistic(levels, tc.min_spread_db)
    rel_mean, rel_spread = _statistic(relative_levels(levels, channels), tc.min_spread_db)
    rel_spread = np.where(np.isfinite(rel_mean), rel_spread, np.nan)
    return ReferenceBands(
        speed_mps=float(speed_mps),
        channels=tuple(str(c) for c in channels),
        bands=bands,
        mean_db=mean,
        spread_db=spread,
        n_windows=int(levels.shape[1]),
        k_sigma=tc.k_sigma,
        source=source,
        roughness_offsets_db=np.asarray(roughness_offsets_db, dtype=np.float64),
        relative_mean_db=rel_mean,
        relative_spread_db=rel_spread,
        k_relative=tc.k_relative,
        k_shared=tc.k_shared,
    )


def simulate_reference(
    model: Any,
    speed_mps: float,
    track_class: ReferenceTrackClass | None = None,
    *,
    sample_rate_hz: float = 5000.0,
) -> ReferenceBands:
    """Simulate round wheels on ``seeds`` random tracks of the class and take the statistic.

    Each seed runs the demo generator's simulation (:func:`polywear_ros.programs.studies.
    demo_data.simulate_channels`: the model at ``dt = 1e-4`` s, output at 10 kHz, chunks of
    2 s) with zero OOR on a random ``track_spectrum`` track (seed ``base_seed + j``) plus ISO 3095
    roughness at the seed's offset, then its acquisition chain (noise ``noise_rms_mps2``, 4th
    order Butterworth at ``lowpass_hz``, decimation to ``sample_rate_hz``). Cost: about 0.17 s
    per simulated second on one core (bench/bench_compare.py), i.e. about 4 s for the default
    6 seeds x 4 s.

    Args:
        model: The monitor's dynamics model (:func:`polywear_ros.physics.dynamics.load_model`).
        speed_mps: Speed, m/s.
        track_class: The class and statistic (default: :class:`ReferenceTrackClass`).
        sample_rate_hz: Rate of the measured data, Hz (a divisor of 10 kHz).

    Returns:
        :class:`ReferenceBands` with the model's axle-box and body channels.

    Raises:
        InputError: Settings the generator rejects (named as its parameter).
        ModelError: The simulation failed.
    """
    from polywear_ros.core.errors import ConfigError  # noqa: PLC0415
    from polywear_ros.programs.studies.demo_data import (  # noqa: PLC0415
        DemoBagConfig,
        acquisition_chain,
        simulate_channels,
        wheel_profiles,
    )

    tc = ReferenceTrackClass() if track_class is None else track_class
    v = positive_float("speed_mps", speed_mps)
    fs = positive_float("sample_rate_hz", sample_rate_hz)
    start = 20.0
    length = start + v * tc.duration_s + 20.0
    offsets = tc.roughness_offsets_db()
    factors = tc.parameter_factors()
    records = []
    channels: tuple[str, ...] = ()
    for j, offset in enumerate(offsets):
        try:
            cfg = DemoBagConfig.from_params(
                {
                    "duration_s": tc.duration_s,
                    "speed_kmh": v * 3.6,
                    "sample_rate_hz": fs,
                    "lowpass_hz": min(tc.lowpass_hz, 0.4 * fs),
                    "noise_rms_mps2": tc.noise_rms_mps2,
                    "track_spectrum": tc.track_spectrum,
                    "track_seed": tc.base_seed + j,
                    "track_length_m": length,
                    "start_distance_m": start,
                    "polygon_wheels": [],
                    "polygon_runout_m": 0.0,
                    "healthy_runout_m": tc.healthy_runout_m,
                    "seed": tc.base_seed + j,
                    "rail_roughness": "iso3095",
                    "rail_roughness_offset_db": float(offset),
                },
                "<reference>",
            )
        except ConfigError as exc:
            raise InputError(exc.parameter, exc.value, exc.expected) from exc
        changes = {
            name.replace(".", "__"): float(model.parameters[name]) * f
            for name, f in factors[j].items()
        }
        seed_model = model.with_parameters(**changes) if tc.parameter_spread > 0 else model
        wheels = wheel_profiles(cfg, tuple(model.wheel_ids))
        run = simulate_channels(cfg, seed_model, wheels, False)
        channels = run.channels
        rng = np.random.default_rng([tc.base_seed + j, 1])
        records.append(acquisition_chain(run.data, cfg, rng).astype(np.float64))
    radius = float(model.parameters["wheelset.radius_m"])
    return reference_from_records(
        records,
        channels,
        fs,
        v,
        radius_m=radius,
        track_class=tc,
        source=f"simulated: {tc.track_spectrum} + ISO 3095 "
        f"{offsets[0]:+.3g}..{offsets[-1]:+.3g} dB, "
        f"parameters +-{100 * tc.parameter_spread:.0f} %, healthy wheels "
        f"{tc.healthy_runout_m * 1e3:.3g} mm, {tc.seeds} seeds at {v * 3.6:.1f} km/h",
        roughness_offsets_db=offsets,
    )


class ReferenceCache:
    """One :func:`simulate_reference` per speed bin (module docstring).

    Bins are geometric: bin i holds the speeds within a factor ``(1 + w)^(+-1/2)`` of its centre
    ``(1 + w)^i`` m/s (w = ``bin_width``); the reference is simulated at the centre.

    Args:
        model: The monitor's dynamics model, or a callable without arguments that loads it
            (called on the first simulation, so that a node starts without the model).
        track_class: The class and statistic.
        sample_rate_hz: Rate of the measured data, Hz.
    """

    def __init__(
        self, model: Any, track_class: ReferenceTrackClass, *, sample_rate_hz: float = 5000.0
    ) -> None:
        self._model = model
        self.track_class = track_class
        self.sample_rate_hz = float(sample_rate_hz)
        self._cache: dict[tuple[int, float], ReferenceBands] = {}

    @property
    def model(self) -> Any:
        """The dynamics model (loaded on first use when a loader was given)."""
        if callable(self._model) and not hasattr(self._model, "wheel_ids"):
            self._model = self._model()
        return self._model

    def bin_speed_mps(self, speed_mps: float) -> float:
        """The centre speed of the bin holding ``speed_mps``, m/s."""
        v = positive_float("speed_mps", speed_mps)
        step = math.log1p(self.track_class.bin_width)
        return math.exp(round(math.log(v) / step) * step)

    def get(self, speed_mps: float, sample_rate_hz: float | None = None) -> ReferenceBands:
        """The reference of the bin of ``speed_mps`` (simulated on the first request).

        Args:
            speed_mps: Measured speed, m/s.
            sample_rate_hz: Rate of the measured data (default: the cache's), Hz.

        Returns:
            :class:`ReferenceBands` at the bin's centre speed.
        """
        fs = self.sample_rate_hz if sample_rate_hz is None else float(sample_rate_hz)
        centre = self.bin_speed_mps(speed_mps)
        key = self._key(speed_mps, fs)
        if key not in self._cache:
            self._cache[key] = simulate_reference(
                self.model, centre, self.track_class, sample_rate_hz=fs
            )
        return self._cache[key]

    def _key(self, speed_mps: float, sample_rate_hz: float) -> tuple[int, float]:
        centre = self.bin_speed_mps(speed_mps)
        return (round(math.log(centre) / math.log1p(self.track_class.bin_width)), sample_rate_hz)

    def has(self, speed_mps: float, sample_rate_hz: float | None = None) -> bool:
        """True if the bin of ``speed_mps`` is simulated."""
        fs = self.sample_rate_hz if sample_rate_hz is None else float(sample_rate_hz)
        return self._key(speed_mps, fs) in self._cache

    def __len__(self) -> int:
        return len(self._cache)


@dataclass(frozen=True)
class ReferenceComparison:
    """One channel's measured band levels against the reference's spread.

    Attributes:
        channel: Channel name.
        speed_mps: Measured speed, m/s.
        reference_speed_mps: Speed of the reference (its bin centre), m/s.
        bands: The bands (order bands at the measured speed).
        measured_db: Measured band levels (mean over the compared windows), dB re 1 m/s^2.
        reference_mean_db: Reference mean, dB re 1 m/s^2.
        reference_spread_db: Reference spread (standard deviation, floored), dB.
        z: ``(measured - mean) / spread`` per band.
        excess_db: Measured level over the spread's upper edge (mean + k spread), dB
            (negative: inside).
        above: ``z > k`` per band.
        k_sigma: The k of the upper edge.
        n_windows: Measured windows averaged.
        source: The reference's source.
        z_relative: z of the cross-channel level (:func:`relative_levels`) against the
            reference's, per band (NaN: not an axle box, or compared alone).
        relative_excess_db: The cross-channel level over its upper edge (mean + k_relative
            spread), dB.
        end_time_s: Time of the last measured sample of the compared window, s (NaN: not
            given); the stamp of the outputs made from it.
        rule: The decision rule ``above`` used (:data:`RULE_CROSS_CHANNEL`, or
            :data:`RULE_TRACK_CLASS` with the reason in parentheses; D46).
        above_track_class: D41's rule alone, ``z > k_sigma`` per band (reported beside it).
        k_relative: Threshold of the cross-channel z (NaN when the rule is the fall-back).
        k_shared: Threshold of the track-class z beside it (NaN when the rule is the fall-back).
    """

    channel: str
    speed_mps: float
    reference_speed_mps: float
    bands: BandSet
    measured_db: FloatArray
    reference_mean_db: FloatArray
    reference_spread_db: FloatArray
    z: FloatArray
    excess_db: FloatArray
    above: npt.NDArray[np.bool_]
    k_sigma: float
    n_windows: int
    source: str
    z_relative: FloatArray = field(default_factory=lambda: np.zeros(0))
    relative_excess_db: FloatArray = field(default_factory=lambda: np.zeros(0))
    end_time_s: float = math.nan
    rule: str = ""
    above_track_class: npt.NDArray[np.bool_] = field(
        default_factory=lambda: np.zeros(0, dtype=bool)
    )
    k_relative: float = math.nan
    k_shared: float = math.nan

    @property
    def any_above(self) -> bool:
        """True if any band is above the reference's spread."""
        return bool(np.any(self.above))

    def to_dict(self) -> dict[str, Any]:
        """Plain values (JSON): per band kind, label, centre, levels, z, excess, above."""
        return {
            "channel": self.channel,
            "speed_mps": self.speed_mps,
            "reference_speed_mps": self.reference_speed_mps,
            "k_sigma": self.k_sigma,
            "n_windows": self.n_windows,
            "source": self.source,
            "any_above": self.any_above,
            "rule": self.rule,
            "k_relative": _num(self.k_relative),
            "k_shared": _num(self.k_shared),
            "bands": [
                {
                    "kind": self.bands.kind[i],
                    "label": self.bands.label[i],
                    "centre_hz": float(self.bands.centre_hz[i]),
                    "measured_db": _num(self.measured_db[i]),
                    "reference_mean_db": _num(self.reference_mean_db[i]),
                    "reference_spread_db": _num(self.reference_spread_db[i]),
                    "z": _num(self.z[i]),
                    "excess_db": _num(self.excess_db[i]),
                    "z_relative": _num(self.z_relative[i]) if self.z_relative.size else None,
                    "relative_excess_db": _num(self.relative_excess_db[i])
                    if self.relative_excess_db.size
                    else None,
                    "above": bool(self.above[i]),
                    "above_track_class": bool(self.above_track_class[i])
                    if self.above_track_class.size
                    else None,
                }
                for i in range(self.bands.size)
            ],
        }


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(float(x)) else None


def compare_with_reference(
    measured_mps2: npt.ArrayLike,
    sample_rate_hz: float,
    speed_mps: float,
    channel: str,
    reference: ReferenceBands,
    *,
    radius_m: float,
    window_s: float = 2.0,
) -> ReferenceComparison:
    """A channel's record against the reference: band levels, z, excess over the spread.

    The record is cut into the reference's windows (``window_s``, half-overlapping); every
    window is compared, and the result holds the window whose largest z is highest for each
    band (a polygon is flagged if any window shows it) -- with one window, that window. The
    order bands are taken at the measured speed and set against the reference's same orders;
    the one-third octave bands are the same frequencies. One channel alone has no cross-channel
    z, so ``above`` is D41's ``z > k_sigma`` (``rule`` says so); use
    :func:`compare_channels_with_reference` for the D46 rule.

    Args:
        measured_mps2: The channel's acceleration, m/s^2, shape ``(n,)``.
        sample_rate_hz: Rate, Hz.
        speed_mps: Measured speed, m/s.
        channel: Channel name (a channel of the reference).
        reference: The reference.
        radius_m: Wheel rolling radius, m (the order bands).
        window_s: Window length, s (the reference's).

    Returns:
        :class:`ReferenceComparison` (``measured_db`` is the mean over windows; ``z``,
        ``excess_db`` and ``above`` are those of the worst window per band).

    Raises:
        InputError: Bad record, no complete window, a channel the reference lacks, or bands
            that do not match the reference's.
    """
    row = reference.row(channel)
    x = np.asarray(measured_mps2, dtype=np.float64).reshape(1, -1)
    bands, cols = _at_speed(reference.bands, speed_mps, radius_m, sample_rate_hz)
    mean, spread = reference.mean_db[row, cols], reference.spread_db[row, cols]
    levels = window_band_levels(x, sample_rate_hz, window_s, bands)[0]
    if levels.shape[0] == 0:
        raise InputError(
            "measured_mps2", f"{x.shape[1]} samples", f"at least one window of {window_s} s"
        )
    z_all = (levels - mean[None, :]) / spread[None, :]
    worst = np.nanargmax(np.where(np.isfinite(z_all), z_all, -np.inf), axis=0)
    z = z_all[worst, np.arange(bands.size)]
    with np.errstate(invalid="ignore"):
        measured = np.mean(levels, axis=0)
    k = reference.k_sigma
    excess = levels[worst, np.arange(bands.size)] - (mean + k * spread)
    return ReferenceComparison(
        channel=str(channel),
        speed_mps=float(speed_mps),
        reference_speed_mps=reference.speed_mps,
        bands=bands,
        measured_db=measured,
        reference_mean_db=mean,
        reference_spread_db=spread,
        z=z,
        excess_db=excess,
        above=np.asarray(z > k),
        k_sigma=k,
        n_windows=int(levels.shape[0]),
        source=reference.source,
        rule=f"{RULE_TRACK_CLASS} (one channel compared alone)",
        above_track_class=np.asarray(z > k),
    )


def _worst(z_all: FloatArray) -> npt.NDArray[np.int64]:
    """Window of the largest finite z per band (first window where none is finite)."""
    return np.asarray(np.argmax(np.where(np.isfinite(z_all), z_all, -np.inf), axis=0))


def compare_channels_with_reference(
    data_mps2: npt.ArrayLike,
    channels: Sequence[str],
    sample_rate_hz: float,
    speed_mps: float,
    reference: ReferenceBands,
    *,
    radius_m: float,
    window_s: float = 2.0,
) -> list[ReferenceComparison]:
    """All channels of a record against the reference: track-class and cross-channel z.

    Like :func:`compare_with_reference` per channel, plus the cross-channel statistic: every
    axle box's level minus the median over the axle boxes in the same window
    (:func:`relative_levels`) against the reference's same statistic, reported as
    ``z_relative``. The decision (docs/decisions.md D46): with at least 3 axle boxes in the
    record and the statistic in the reference, an axle box's band is above when
    ``z_relative > reference.k_relative`` or ``z > reference.k_shared``; otherwise (fewer
    boxes, a channel that is not an axle box, a reference without the statistic) when
    ``z > reference.k_sigma``, and ``rule`` names the fall-back and its reason.

    Args:
        data_mps2: Accelerations, shape ``(channels, n)``, m/s^2.
        channels: Channel names (each a channel of the reference).
        sample_rate_hz: Rate, Hz.
        speed_mps: Measured speed, m/s.
        reference: The reference.
        radius_m: Wheel rolling radius, m.
        window_s: Window length, s.

    Returns:
        One :class:`ReferenceComparison` per channel, in order.

    Raises:
        InputError: As :func:`compare_with_reference`.
    """
    x = np.asarray(data_mps2, dtype=np.float64)
    if x.ndim != 2 or x.shape[0] != len(channels):
        raise InputError("data_mps2", f"shape {x.shape}", f"({len(channels)} channels, n)")
    rows = [reference.row(str(c)) for c in channels]
    bands, cols = _at_speed(reference.bands, speed_mps, radius_m, sample_rate_hz)
    levels = window_band_levels(x, sample_rate_hz, window_s, bands)
    if levels.shape[1] == 0:
        raise InputError("data_mps2", f"{x.shape[1]} samples", f"a window of {window_s} s")
    rel = relative_levels(levels, channels)
    k = reference.k_sigma
    nb = np.arange(bands.size)
    n_boxes = int(_group_rows(channels).size)
    out = []
    for i, ch in enumerate(channels):
        r = rows[i]
        mean, spread = reference.mean_db[r, cols], reference.spread_db[r, cols]
        z_all = (levels[i] - mean[None, :]) / spread[None, :]
        w = _worst(z_all)
        z = z_all[w, nb]
        excess = levels[i][w, nb] - (mean + k * spread)
        if reference.relative_mean_db.size:
            rm, rs = reference.relative_mean_db[r, cols], reference.relative_spread_db[r, cols]
            with np.errstate(invalid="ignore"):
                zr_all = (rel[i] - rm[None, :]) / rs[None, :]
            wr = _worst(zr_all)
            zr = zr_all[wr, nb]
            xr = rel[i][wr, nb] - (rm + reference.k_relative * rs)
        else:
            zr = xr = np.full(bands.size, np.nan)
        track_class = np.isfinite(z) & (z > k)
        reason = _fallback_reason(str(ch), n_boxes, bool(np.any(np.isfinite(zr))))
        if reason:
            above, rule = track_class, f"{RULE_TRACK_CLASS} ({reason})"
            k_rel = k_sh = math.nan
        else:
            k_rel, k_sh = reference.k_relative, reference.k_shared
            with np.errstate(invalid="ignore"):
                above = (np.isfinite(zr) & (zr > k_rel)) | (np.isfinite(z) & (z > k_sh))
            rule = RULE_CROSS_CHANNEL
        out.append(
            ReferenceComparison(
                channel=str(ch),
                speed_mps=float(speed_mps),
                reference_speed_mps=reference.speed_mps,
                bands=bands,
                measured_db=np.mean(levels[i], axis=0),
                reference_mean_db=mean,
                reference_spread_db=spread,
                z=z,
                excess_db=excess,
                above=np.asarray(above),
                k_sigma=k,
                n_windows=int(levels.shape[1]),
                source=reference.source,
                z_relative=zr,
                relative_excess_db=xr,
                rule=rule,
                above_track_class=np.asarray(track_class),
                k_relative=k_rel,
                k_shared=k_sh,
            )
        )
    return out


def _fallback_reason(channel: str, n_boxes: int, has_relative: bool) -> str:
    """Why a channel's decision falls back to ``z > k_sigma`` ("" when it does not; D46)."""
    if not AXLEBOX_CHANNEL.match(channel):
        return "not an axle box"
    if n_boxes < 3:
        return f"fewer than 3 axle boxes: {n_boxes}"
    if not has_relative:
        return "no cross-channel statistic in the reference"
    return ""


def _at_speed(
    ref_bands: BandSet, speed_mps: float, radius_m: float, sample_rate_hz: float
) -> tuple[BandSet, npt.NDArray[np.int64]]:
    """The reference's bands with the order bands moved to ``speed_mps``; their columns."""
    v = positive_float("speed_mps", speed_mps)
    r = positive_float("radius_m", radius_m)
    nyquist = 0.5 * positive_float("sample_rate_hz", sample_rate_hz)
    f_rot = v / (2.0 * math.pi * r)
    order = np.array([k == ORDER for k in ref_bands.kind])
    n = ref_bands.number.astype(np.float64)
    lower = np.where(order, (n - 0.5) * f_rot, ref_bands.lower_hz)
    upper = np.where(order, (n + 0.5) * f_rot, ref_bands.upper_hz)
    centre = np.where(order, n * f_rot, ref_bands.centre_hz)
    cols = np.flatnonzero(upper <= nyquist * (1 + 1e-12))
    bands = BandSet(
        kind=tuple(ref_bands.kind[i] for i in cols),
        label=tuple(ref_bands.label[i] for i in cols),
        number=ref_bands.number[cols],
        lower_hz=lower[cols],
        upper_hz=upper[cols],
        centre_hz=centre[cols],
    )
    return bands, cols


class ReferenceComparator:
    """The monitor's comparison: measured blocks of all channels against the cached reference.

    Blocks are joined per channel set until ``window_s`` is complete; the window is then compared
    (:func:`compare_channels_with_reference`) with the reference of its speed bin. A bin's
    reference is simulated once (:class:`ReferenceCache`), in a background thread when
    ``background`` is set (the node's callbacks go on): the windows that complete while it runs
    wait (the newest ``max_waiting``; older ones are dropped and counted in :attr:`skipped`) and
    are compared with the first block after it is ready. :meth:`warm` starts bins ahead.

    Args:
        cache: The reference cache.
        radius_m: Wheel rolling radius, m.
        background: Simulate a missing reference in a thread.
    """

    def __init__(self, cache: ReferenceCache, *, radius_m: float, background: bool = True) -> None:
        import threading  # noqa: PLC0415

        self.cache = cache
        self.radius_m = positive_float("nominal_radius_m", radius_m)
        self.background = bool(background)
        self.skipped = 0
        self._blocks: list[FloatArray] = []
        self._speeds: list[float] = []
        self._key: tuple[tuple[str, ...], float] | None = None
        self._lock = threading.Lock()
        self._pending: set[float] = set()
        self._threading = threading
        self._waiting: list[tuple[FloatArray, tuple[str, ...], float, float, float]] = []
        self.ready: list[str] = []  # log lines of the bins simulated (the node logs them)
        self.max_waiting = 8
        self.error: str = ""
        self._closed = False
        self._threads: list[Any] = []

    def close(self, timeout_s: float = 30.0) -> None:
        """Start no more bins and wait up to ``timeout_s`` s for the running ones.

        A bin's simulation cannot be interrupted, and a (daemon) thread still in numba or LAPACK
        code while the interpreter finalizes can crash the process: a node's shutdown and a
        test's teardown call this so that a running bin ends first. The threads stay daemon
        threads, so that a bin that outlasts ``timeout_s`` cannot hold the process open after a
        SIGINT. Bins not yet started are skipped.
        """
        import time  # noqa: PLC0415

        self._closed = True
        deadline = time.monotonic() + float(timeout_s)
        for thread in list(self._threads):
            thread.join(max(0.0, deadline - time.monotonic()))
        self._threads = [th for th in self._threads if th.is_alive()]

    def warm(self, speeds_mps: Sequence[float], sample_rate_hz: float) -> None:
        """Start simulating the bins of ``speeds_mps`` (in the background thread when set)."""
        for v in speeds_mps:
            self._reference(float(v), float(sample_rate_hz))

    def add(
        self,
        channels: Sequence[str],
        data: npt.ArrayLike,
        sample_rate_hz: float,
        speed_mps: float,
        *,
        end_time_s: float = math.nan,
    ) -> list[ReferenceComparison]:
        """Add a measured block; the comparisons now due (one per channel of the reference).

        Args:
            channels: Channel names.
            data: Samples, shape ``(channels, n)``, m/s^2.
            sample_rate_hz: Rate, Hz.
            speed_mps: Block speed, m/s (a block without a finite speed > 0 is dropped).
            end_time_s: Time of the block's last sample, s; a window's comparisons carry that
                of its last block (``ReferenceComparison.end_time_s``), also when they wait.

        Returns:
            The comparisons of a completed window (empty while collecting or waiting).
        """
        arr = np.asarray(data, dtype=np.float64)
        fs, v = float(sample_rate_hz), float(speed_mps)
        ok = math.isfinite(v) and v > 0 and math.isfinite(fs) and fs > 0
        if not ok or arr.ndim != 2 or arr.shape[0] != len(channels) or not np.isfinite(arr).all():
            return []
        key = (tuple(str(c) for c in channels), fs)
        if key != self._key:
            self._key, self._blocks, self._speeds = key, [], []
        self._blocks.append(arr.copy())
        self._speeds.append(v)
        n = sum(b.shape[1] for b in self._blocks)
        need = round(self.cache.track_class.window_s * fs)
        if n < need:
            return []
        x = np.concatenate(self._blocks, axis=1)[:, -need:]
        speed = float(np.mean(self._speeds))
        self._blocks, self._speeds = [], []
        self._waiting.append((x, key[0], fs, speed, float(end_time_s)))
        if len(self._waiting) > self.max_waiting:
            self._waiting.pop(0)
            self.skipped += 1
        return self.flush()

    def flush(self) -> list[ReferenceComparison]:
        """Compare the waiting windows whose reference is ready (call it from a timer too)."""
        out: list[ReferenceComparison] = []
        still = []
        for item in self._waiting:
            ref = self._reference(item[3], item[2])
            if ref is None:
                still.append(item)
            else:
                out += self._compare(item, ref)
        self._waiting = still
        return out

    def _compare(
        self,
        item: tuple[FloatArray, tuple[str, ...], float, float, float],
        ref: ReferenceBands,
    ) -> list[ReferenceComparison]:
        x, names, fs, speed, end_s = item
        known = [i for i, c in enumerate(names) if c in ref.channels]
        if not known:
            return []
        try:
            compared = compare_channels_with_reference(
                x[known],
                [names[i] for i in known],
                fs,
                speed,
                ref,
                radius_m=self.radius_m,
                window_s=self.cache.track_class.window_s,
            )
        except InputError as exc:
            self.error = str(exc)
            return []
        return [dataclasses.replace(c, end_time_s=end_s) for c in compared]

    def _reference(self, speed: float, fs: float) -> ReferenceBands | None:
        centre = self.cache.bin_speed_mps(speed)
        if not self.background:
            return self.cache.get(speed, fs)
        with self._lock:
            if self.cache.has(centre, fs):
                return self.cache.get(centre, fs)
            if centre in self._pending:
                return None
            self._pending.add(centre)

        def work() -> None:
            import time  # noqa: PLC0415

            t0 = time.perf_counter()
            try:
                if self._closed:
                    return
                self.cache.get(centre, fs)
                self.ready.append(
                    f"reference at {centre * 3.6:.1f} km/h ready ({time.perf_counter() - t0:.1f} s)"
                )
            except Exception as exc:  # reported on the node, which goes on
                self.error = f"reference at {centre * 3.6:.1f} km/h failed: {exc}"
            finally:
                with self._lock:
                    self._pending.discard(centre)

        if self._closed:
            with self._lock:
                self._pending.discard(centre)
            return None
        thread = self._threading.Thread(target=work, daemon=True, name="polywear-reference")
        self._threads = [th for th in self._threads if th.is_alive()]
        self._threads.append(thread)
        thread.start()
        return None


def track_class_from_params(params: Mapping[str, Any], *, max_order: int) -> ReferenceTrackClass:
    """The reference settings of the monitor's parameters (``reference_*``, ``comparison_*``).

    Args:
        params: Validated monitor parameters (:data:`polywear_ros.io.schemas.MONITOR`).
        max_order: Highest OOR order band (the monitor's ``max_order``).

    Returns:
        :class:`ReferenceTrackClass`.

    Raises:
        InputError: A combination the class rejects (e.g. a duration under the window).
    """
    return ReferenceTrackClass(
        track_spectrum=str(params["reference_track_spectrum"]),
        roughness_offset_db=float(params["reference_roughness_offset_db"]),
        roughness_range_db=float(params["reference_roughness_range_db"]),
        seeds=int(params["reference_seeds"]),
        parameter_spread=float(params["reference_parameter_spread"]),
        healthy_runout_m=float(params["reference_healthy_runout_m"]),
        duration_s=float(params["reference_duration_s"]),
        window_s=float(params["comparison_window_s"]),
        noise_rms_mps2=float(params["reference_noise_rms_mps2"]),
        f_min_hz=float(params["comparison_f_min_hz"]),
        max_order=int(max_order),
        k_sigma=float(params["reference_k_sigma"]),
        bin_width=float(params["reference_speed_bin_width"]),
    )
