"""Sensor faults of the axle-box channels: detection per block and what happens to the data.

Pure numpy/scipy, no ROS. :class:`SensorFaultDetector` checks every block of the monitored
channels (rows of one AxleBoxAcceleration block, m/s^2) before the pipeline's windows see them,
with a small per-channel state (:class:`ChannelHealth`) where a test needs history.

Faults and what is done (docs/decisions.md D24):

- ``frozen``: the block is constant (zero peak-to-peak, not all zero). Left out.
- ``dropout``: the block is all exact zeros, or holds a run of at least
  ``dropout_min_run`` identical samples away from the block's extremes (a held value, a
  missing stretch filled with a constant). Left out.
- ``clipping``: at least ``clip_min_samples`` samples within ``clip_tolerance`` (relative to
  the block's peak magnitude) of the block's maximum or minimum (a flat top), or any sample
  at ``range_fraction`` of a configured ``sensor_range_mps2``. Left out.
- ``spikes``: samples whose second difference ``x[k-1] - 2 x[k] + x[k+1]`` (a high-pass without
  a filter transient, median ~0) is more than ``spike_mad`` robust standard deviations
  (1.4826 x its median absolute value) in magnitude. At most ``spike_max_repaired`` spikes of
  at most ``spike_max_width`` samples are repaired (linear interpolation of the neighbours),
  else the block is left out.
- ``dead``: variance but no vibration (the sensor is off the box or unpowered: electrical noise
  only). The block's spectral amplitude ratio to its peers (below) in ``dead_band_hz`` (the
  vehicle-vibration band) is under ``dead_ratio``. Left out.
- ``gain``: the EWMA (``ewma_alpha``) of the log of the ratio in ``band_hz`` is off by more
  than ``gain_factor`` after ``warmup_blocks`` blocks. Untrusted: left out of the estimate (no
  alert from it) until the EWMA is back within the factor.
- ``polarity``: the two boxes of an axle (wheel ids ``<N>L``/``<N>R``) move together at low
  frequency (one vertical track, the axle bounce); the EWMA'd (``polarity_alpha``)
  cross-spectrum's median cosine over ``polarity_band_hz`` below ``polarity_cos`` after the
  warm-up is a sign disagreement (cleared when it is back above 0). The channel that disagrees
  with the majority is found from the history (``polarity_history_s``): the signed peak of the
  band-passed (2-20 Hz) cross-correlation, within ``polarity_max_lag_s``, with the channels of
  the other axle(s) of its bogie (the same rails reach them delayed by the wheelbase over the
  speed), median over them; the channel with the negative median is flipped. Until that
  decides (1.5 s of history), both channels are untrusted.

Spectral ratio to the peers: Hann-windowed block spectra, per bin in ``band_hz`` the channel's
power over the median of its peers' (the other usable channels of the block, at least
``min_peers``), then the median over the bins, square-rooted (an amplitude ratio). The median
over bins is what makes it a gain and not a vibration level: a polygonal wheel raises a few
bins (its orders), not the median.

Measured on clean data of the model generator (demo_data.simulate_channels and
acquisition_chain, config/locomotive.yaml, 6 s records at 30, 50, 70, 70, 100 and 120 km/h,
seeds 53, 11, 7, 41, 61, 29; polygons on 4L (order 8, 0.2 mm), 3L/3R (order 12), 2L/2R (order
19), none, none, 1L/1R (order 21); 2784 channel blocks of 0.1 s after the first 0.2 s, the
simulation's start transient): spike statistic at most 5.3 robust standard deviations; at most
2 samples at a block extreme; at most 2 identical consecutive samples; the dead test's ratio
(10-60 Hz) at least 0.32; the gain's ratio (10-400 Hz) 0.63-1.78 per block, its EWMA 0.82-1.31
after 10 blocks; the axle L/R median cosine (EWMA 0.1, after 10 blocks) at least 0.71, except
-0.07 on axle 4 at 30 km/h where 4L alone carries an in-band polygon (a flip there is not
seen); the signed cross-correlation peak between the axles of a bogie at least 0.27 (2-60 Hz;
the zero-lag correlation is negative, median -0.35: the wheelbase delays the track). In the
2-60 Hz band-power ratio first proposed, an in-band polygon (orders 8-16 at 50 km/h) reads 6.8x
its peers: hence the median over bins. docs/decisions.md D24 has the rest.

All thresholds (:class:`FaultThresholds`) are assumptions with the margins stated there.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
import scipy.signal as sps

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.channels import axle_partner, parse_wheel_id

__all__ = [
    "ACTION_LEFT_OUT",
    "ACTION_REPAIRED",
    "ACTION_UNTRUSTED",
    "BlockHealth",
    "ChannelHealth",
    "ChannelStats",
    "FaultReport",
    "FaultThresholds",
    "SensorFaultDetector",
    "channel_diagnostic_name",
    "channel_status",
]

FloatArray = npt.NDArray[np.float64]

ACTION_REPAIRED = "repaired"
"""Spikes interpolated; the block goes on to the window."""
ACTION_LEFT_OUT = "left out"
"""The block is not used; the channel's window restarts (no hole is bridged)."""
ACTION_UNTRUSTED = "untrusted"
"""Gain or polarity: the channel's data are kept from the estimate (no alert) until it recovers."""

_MAD_TO_SIGMA = 1.4826
_XCORR_BAND_HZ = (2.0, 20.0)

#: Fault kind -> /diagnostics level (1 WARN: a passing fault, the data were handled; 2 ERROR:
#: the sensor needs attention).
_LEVEL = {
    "spikes": 1,
    "clipping": 1,
    "dropout": 1,
    "frozen": 2,
    "dead": 2,
    "gain": 2,
    "polarity": 2,
}


@dataclass(frozen=True)
class FaultThresholds:
    """Thresholds of the fault tests (module docstring; measured spreads there).

    Attributes:
        sensor_range_mps2: The sensor's range, m/s^2 (0: unknown, only flat tops are found).
        range_fraction: A sample at this fraction of the range or above is clipped.
        clip_tolerance: Samples within this fraction of the block's peak magnitude of its
            maximum (minimum) are at the extreme (1e-6: about 8 float32 steps).
        clip_min_samples: Samples at one extreme that make a flat top (clean data: at most 2;
            4 is twice that).
        dropout_min_run: Identical consecutive samples that make a dropout (clean float32
            data: at most 2; 10 samples are 2 ms at 5 kHz).
        spike_mad: Spike threshold in robust standard deviations of the second difference
            (clean data: at most 5.3; 12 is 2.3 times that).
        spike_max_width: Widest spike, samples (an electrical spike is one or a few samples;
            a wider event is not repaired).
        spike_max_repaired: Most spikes in a block that are repaired; more leave the block out
            (interpolation over many holes would be invented data).
        band_hz: Band of the gain's spectral ratio to the peers, Hz (10 Hz: the lowest bin of
            a 0.1 s block; to 400 Hz the track and the P2 modes dominate the sensor noise).
        dead_band_hz: Band of the dead test's spectral ratio, Hz: the vehicle-vibration band
            (track, P2, bogie modes; measured 0.4-8 m/s^2 RMS at 30-120 km/h), where electrical
            noise is far below the vibration (0.05 m/s^2 white noise: 0.003 m/s^2 a 10 Hz bin).
            At 10-400 Hz a white noise of 0.5 m/s^2 matches the vibration's upper bins and the
            median over bins would not see it.
        dead_ratio: A block whose spectral amplitude ratio (``dead_band_hz``) is below this is
            dead (clean: at least 0.32 per block, 6 times this; a 0.3 gain reads 0.096 or
            more, a wrong gain and not a dead sensor).
        gain_factor: The EWMA'd ratio above this or below its inverse is a wrong gain (clean:
            0.82-1.31, 1.5 times inside the factor; a 0.3 or 3 gain reads 0.25-0.39 or
            2.5-3.9).
        ewma_alpha: Weight of a new block in the EWMAs (0.2: about 5 blocks, 0.5 s).
        warmup_blocks: Blocks of a channel (a pair) before gain (polarity) is judged (10: 1 s
            of 0.1 s blocks; before that the EWMA's first blocks weigh too much: the clean L/R
            cosine read down to -0.37 within the first 10 blocks, 0.03 after).
        polarity_band_hz: Band of the L/R cosine, Hz (above 60 Hz the two wheels' own OOR and
            the roll modes decorrelate the ends: measured cosines near 0 at 10-200 Hz).
        polarity_alpha: Weight of a new block in the pair's EWMA cross-spectrum (0.1: about
            10 blocks; channels without a common input, the uncorrelated synthetic data of
            test/monitor_synth.py, then read median cosines of -0.31 to 0.26 over 4 x 30 s;
            with 0.2 they reached -0.49).
        polarity_cos: A pair's median cosine below this is a sign disagreement; the flag
            clears when the cosine is back above 0 (clean, alpha 0.1, after the warm-up: at
            least 0.71, or -0.07 for one wheel's in-band polygon at 30 km/h; a flip of the
            clean pairs reads -0.7 or below).
        polarity_history_s: History kept for the majority vote, s.
        polarity_max_lag_s: Largest lag of the cross-correlation with the other axles, s (the
            vehicle's axle distance over the speed: 2.8 m at 30 km/h is 0.34 s).
        axles_per_bogie: Axles of a bogie; axles ``k*n+1 .. k*n+n`` share one (the
            locomotive's two two-axle bogies: 1-2, 3-4).
        min_peers: Fewest peers of the spectral tests (the median of fewer is not robust).
    """

    sensor_range_mps2: float = 0.0
    range_fraction: float = 0.999
    clip_tolerance: float = 1.0e-6
    clip_min_samples: int = 4
    dropout_min_run: int = 10
    spike_mad: float = 12.0
    spike_max_width: int = 5
    spike_max_repaired: int = 3
    band_hz: tuple[float, float] = (10.0, 400.0)
    dead_band_hz: tuple[float, float] = (10.0, 60.0)
    dead_ratio: float = 0.05
    gain_factor: float = 2.0
    ewma_alpha: float = 0.2
    warmup_blocks: int = 10
    polarity_band_hz: tuple[float, float] = (10.0, 60.0)
    polarity_alpha: float = 0.1
    polarity_cos: float = -0.5
    polarity_history_s: float = 3.0
    polarity_max_lag_s: float = 1.5
    axles_per_bogie: int = 2
    min_peers: int = 3

    def __post_init__(self) -> None:
        """Validate.

        Raises:
            InputError: A threshold out of its range.
        """
        checks = {
            "sensor_range_mps2": self.sensor_range_mps2 >= 0.0,
            "range_fraction": 0.0 < self.range_fraction <= 1.0,
            "clip_tolerance": 0.0 <= self.clip_tolerance < 0.1,
            "clip_min_samples": self.clip_min_samples >= 2,
            "dropout_min_run": self.dropout_min_run >= 3,
            "spike_mad": self.spike_mad > 0.0,
            "spike_max_width": self.spike_max_width >= 1,
            "spike_max_repaired": self.spike_max_repaired >= 0,
            "band_hz": 0.0 <= self.band_hz[0] < self.band_hz[1],
            "dead_band_hz": 0.0 <= self.dead_band_hz[0] < self.dead_band_hz[1],
            "dead_ratio": 0.0 < self.dead_ratio < 1.0,
            "gain_factor": self.gain_factor > 1.0,
            "ewma_alpha": 0.0 < self.ewma_alpha <= 1.0,
            "warmup_blocks": self.warmup_blocks >= 1,
            "polarity_band_hz": 0.0 <= self.polarity_band_hz[0] < self.polarity_band_hz[1],
            "polarity_alpha": 0.0 < self.polarity_alpha <= 1.0,
            "polarity_cos": -1.0 < self.polarity_cos < 0.0,
            "polarity_history_s": self.polarity_history_s > 0.0,
            "polarity_max_lag_s": self.polarity_max_lag_s > 0.0,
            "axles_per_bogie": self.axles_per_bogie >= 1,
            "min_peers": self.min_peers >= 1,
        }
        for name, ok in checks.items():
            value = getattr(self, name)
            if not ok or not all(math.isfinite(float(v)) for v in np.ravel(value)):
                raise InputError(name, value, "a value in the range of FaultThresholds")


@dataclass(frozen=True)
class FaultReport:
    """One fault of one channel in one block.

    Attributes:
        channel: The channel.
        kind: ``clipping``, ``dropout``, ``spikes``, ``frozen``, ``dead``, ``gain`` or
            ``polarity``.
        detail: What was measured (values with units).
        action: :data:`ACTION_REPAIRED`, :data:`ACTION_LEFT_OUT` or :data:`ACTION_UNTRUSTED`,
            with the reason after a colon.
        level: /diagnostics level: 1 WARN, 2 ERROR.
    """

    channel: str
    kind: str
    detail: str
    action: str
    level: int


@dataclass(frozen=True)
class ChannelStats:
    """The statistics of one channel in one block (NaN: not computed).

    Attributes:
        spike_sigma: Largest second-difference deviation, robust standard deviations.
        at_extreme: Samples at the block's maximum or minimum (the larger count).
        longest_run: Longest run of identical consecutive samples (1 when the block has fewer
            than ``dropout_min_run`` - 1 equal neighbours).
        dead_ratio: Spectral amplitude ratio to the peers in the dead test's band.
        peer_ratio: Spectral amplitude ratio to the peers in this block (the gain's band).
        gain_ewma: EWMA of the ratio (the gain estimate).
        pair_cos: EWMA'd median cosine with the axle partner.
    """

    spike_sigma: float = math.nan
    at_extreme: int = 0
    longest_run: int = 0
    dead_ratio: float = math.nan
    peer_ratio: float = math.nan
    gain_ewma: float = math.nan
    pair_cos: float = math.nan


@dataclass(frozen=True)
class BlockHealth:
    """What the check of one block gave.

    Attributes:
        data: The block, spikes repaired, shape ``(n_rows, n)``, m/s^2 (a copy).
        usable: Per row: the block may go to the channel's window.
        trusted: Per row: the channel is not under a gain/polarity flag.
        reports: The faults found.
        stats: Per row, the statistics.
    """

    data: FloatArray
    usable: tuple[bool, ...]
    trusted: tuple[bool, ...]
    reports: tuple[FaultReport, ...]
    stats: tuple[ChannelStats, ...]


class ChannelHealth:
    """The state of one channel between blocks (gain EWMA, flags, history).

    Attributes:
        channel: The channel.
        blocks: Blocks that entered the gain EWMA.
        log_gain: EWMA of the log spectral amplitude ratio (NaN before any).
        gain_flag: A wrong gain is flagged.
        polarity_flag: A wrong polarity is flagged.
        history: The last usable blocks, ``(block index, samples)``.
        history_samples: Samples in ``history``.
    """

    def __init__(self, channel: str) -> None:
        self.channel = channel
        self.blocks = 0
        self.log_gain = math.nan
        self.gain_flag = False
        self.polarity_flag = False
        self.history: deque[tuple[int, FloatArray]] = deque()
        self.history_samples = 0

    def reset_gain(self) -> None:
        """Forget the gain EWMA (the block length changed)."""
        self.blocks = 0
        self.log_gain = math.nan


class _PairState:
    """EWMA'd cross-spectrum of the two boxes of an axle."""

    def __init__(self) -> None:
        self.blocks = 0
        self.cross: npt.NDArray[np.complex128] | None = None
        self.power: FloatArray | None = None  # (2, bins)
        self.flagged = False
        self.verdict: tuple[bool, bool] = (False, False)  # flipped (left, right)
        self.detail = ""


def channel_diagnostic_name(channel: str) -> str:
    """The /diagnostics status name of a channel: ``polywear/channel/<channel>``.

    Args:
        channel: The channel name.

    Returns:
        The name.
    """
    return f"polywear/channel/{channel}"


def channel_status(channel: str, reports: Sequence[FaultReport]) -> tuple[int, str, dict[str, str]]:
    """The /diagnostics status of one channel from its reports of a block.

    Args:
        channel: The channel.
        reports: All reports of the block (those of other channels are ignored).

    Returns:
        ``(level, message, values)``: level 0 OK without a fault, else the highest fault
        level; the message names the faults and the actions; the values the details
        (``<kind>`` and ``<kind>_action``).
    """
    own = [r for r in reports if r.channel == channel]
    if not own:
        return 0, "OK: no sensor fault", {}
    level = max(r.level for r in own)
    name = "ERROR" if level >= 2 else "WARN"
    message = f"{name}: " + "; ".join(f"{r.kind} ({r.action})" for r in own)
    values: dict[str, str] = {}
    for r in own:
        values[r.kind] = r.detail
        values[f"{r.kind}_action"] = r.action
    return level, message, values


def _longest_runs(x: FloatArray, min_run: int) -> tuple[npt.NDArray[np.int64], FloatArray]:
    """Longest run of identical consecutive samples per row, and the run's value.

    Rows that cannot hold a run of ``min_run`` report 1 (or less than ``min_run``).
    """
    n_rows, n = x.shape
    lengths = np.ones(n_rows, dtype=np.int64)
    values = x[:, 0].copy() if n else np.zeros(n_rows)
    if n < 2:
        return lengths, values
    same = np.diff(x, axis=1) == 0.0
    # a row needs min_run - 1 equal neighbours somewhere to hold a run of min_run
    for i in np.flatnonzero(same.sum(axis=1) >= min_run - 1).tolist():
        edges = np.flatnonzero(np.diff(np.concatenate(([0], same[i].astype(np.int8), [0]))))
        starts, stops = edges[::2], edges[1::2]
        k = int(np.argmax(stops - starts))
        lengths[i] = int(stops[k] - starts[k]) + 1
        values[i] = x[i, starts[k]]
    return lengths, values


def _runs(mask: npt.NDArray[np.bool_]) -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    """Starts and stops (exclusive) of the True runs of a 1-D mask."""
    edges = np.flatnonzero(np.diff(np.concatenate(([0], mask.astype(np.int8), [0]))))
    return edges[::2], edges[1::2]


def _bogie_mate(wheel: str, other: str, axles_per_bogie: int) -> bool:
    """Whether ``other`` is a wheel of another axle of ``wheel``'s bogie (axles in order)."""
    a, b = parse_wheel_id(wheel), parse_wheel_id(other)
    if a is None or b is None or a[0] == b[0]:
        return False
    return (a[0] - 1) // axles_per_bogie == (b[0] - 1) // axles_per_bogie


def _peer_ratio(power: FloatArray, rows: npt.NDArray[np.int64], min_peers: int) -> FloatArray:
    """Per row of ``rows``: sqrt of the median over bins of its power / its peers' median power.

    NaN for the other rows, and for all when fewer than ``min_peers`` peers or 3 bins.
    """
    out = np.full(power.shape[0], math.nan)
    m = rows.size
    if power.shape[1] < 3 or m < min_peers + 1:
        return out
    # the median of the other m - 1 rows per bin, from one sort: leaving out the row of rank r,
    # the remaining element j is the sorted element j (j < r) or j + 1
    own = power[rows]
    order = np.argsort(own, axis=0)
    ranked = np.take_along_axis(own, order, axis=0)
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.arange(m)[:, None], axis=0)
    n_others = m - 1
    lo_j, hi_j = (n_others - 1) // 2, n_others // 2
    lo = np.where(lo_j < rank, lo_j, lo_j + 1)
    hi = np.where(hi_j < rank, hi_j, hi_j + 1)
    peers = 0.5 * (np.take_along_axis(ranked, lo, axis=0) + np.take_along_axis(ranked, hi, axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.median(own / peers, axis=1)
    out[rows] = np.where(np.isfinite(r), np.sqrt(np.abs(r)), math.nan)
    return out


def _peak_xcorr(a: FloatArray, b: FloatArray, max_lag: int) -> float:
    """Normalized cross-correlation of ``a`` and ``b`` at its largest magnitude within the lags."""
    r = sps.correlate(a, b, mode="full", method="fft")
    lags = np.arange(-b.size + 1, a.size)
    r = r[np.abs(lags) <= max_lag]
    den = math.sqrt(float(np.dot(a, a)) * float(np.dot(b, b)))
    if r.size == 0 or den <= 0.0:
        return math.nan
    return float(r[int(np.argmax(np.abs(r)))] / den)


class SensorFaultDetector:
    """Per-block sensor-fault tests of the monitored channels (module docstring).

    Args:
        thresholds: The thresholds (default :class:`FaultThresholds`).
    """

    def __init__(self, thresholds: FaultThresholds | None = None) -> None:
        self.thresholds = thresholds or FaultThresholds()
        self.channels: dict[str, ChannelHealth] = {}
        self._pairs: dict[tuple[str, str], _PairState] = {}
        self._block = 0
        self._rate = math.nan
        self._window: FloatArray = np.zeros(0)

    def health(self, channel: str) -> ChannelHealth:
        """The state of a channel (created on first use).

        Args:
            channel: The channel.

        Returns:
            Its :class:`ChannelHealth`.
        """
        h = self.channels.get(channel)
        if h is None:
            h = ChannelHealth(channel)
            self.channels[channel] = h
        return h

    def check(
        self,
        channels: Sequence[str],
        wheel_ids: Sequence[str],
        data: npt.ArrayLike,
        sample_rate_hz: float,
    ) -> BlockHealth:
        """Check one block of the monitored channels.

        Args:
            channels: Channel names, one per row.
            wheel_ids: The wheel of each row (``<N>L``/``<N>R`` pair the axle's boxes).
            data: Samples, shape ``(n_rows, n)``, m/s^2, finite.
            sample_rate_hz: Sample rate, Hz (> 0).

        Returns:
            :class:`BlockHealth`.

        Raises:
            InputError: A shape that does not match the names, non-finite samples or a bad
                rate.
        """
        th = self.thresholds
        x = np.array(data, dtype=np.float64, copy=True)
        if x.ndim != 2 or x.shape[0] != len(channels) or len(wheel_ids) != len(channels):
            raise InputError(
                "data", f"array of shape {x.shape}", f"shape ({len(channels)}, n), one per name"
            )
        if not np.isfinite(x).all():
            raise InputError("data", "non-finite samples", "finite samples (m/s^2)")
        fs = float(sample_rate_hz)
        if not (math.isfinite(fs) and fs > 0.0):
            raise InputError("sample_rate_hz", sample_rate_hz, "a finite rate > 0 Hz")
        if fs != self._rate:
            self._rate = fs
            for h in self.channels.values():
                h.reset_gain()
                h.history.clear()
                h.history_samples = 0
            self._pairs.clear()
        self._block += 1
        n_rows, n = x.shape
        names = [str(c) for c in channels]
        reports: list[FaultReport] = []
        usable = np.ones(n_rows, dtype=bool)
        stats: list[dict[str, float]] = [{} for _ in range(n_rows)]

        def report(i: int, kind: str, detail: str, action: str) -> None:
            reports.append(FaultReport(names[i], kind, detail, action, _LEVEL[kind]))

        # -- block-local tests: frozen, dropout, clipping, spikes ------------------------------
        hi, lo = x.max(axis=1), x.min(axis=1)
        peak = np.maximum(np.abs(hi), np.abs(lo))
        tol = th.clip_tolerance * peak
        n_hi = np.sum(x >= (hi - tol)[:, None], axis=1)
        n_lo = np.sum(x <= (lo + tol)[:, None], axis=1)
        at_extreme = np.maximum(n_hi, n_lo)
        run_len, run_val = _longest_runs(x, th.dropout_min_run)
        in_range = (
            np.sum(np.abs(x) >= th.range_fraction * th.sensor_range_mps2, axis=1)
            if th.sensor_range_mps2 > 0.0
            else np.zeros(n_rows, dtype=np.int64)
        )
        left = f"{ACTION_LEFT_OUT}: the block is not the vibration; the window restarts"
        for i in range(n_rows):
            stats[i]["at_extreme"] = float(at_extreme[i])
            stats[i]["longest_run"] = float(run_len[i])
            if hi[i] == lo[i]:
                usable[i] = False
                if hi[i] == 0.0:
                    report(i, "dropout", f"all {n} samples are 0 m/s^2", left)
                else:
                    report(i, "frozen", f"all {n} samples are {hi[i]:.6g} m/s^2", left)
                continue
            run_at_extreme = abs(run_val[i] - hi[i]) <= tol[i] or abs(run_val[i] - lo[i]) <= tol[i]
            if in_range[i] > 0:
                usable[i] = False
                report(
                    i,
                    "clipping",
                    f"{int(in_range[i])} samples at the sensor range "
                    f"{th.sensor_range_mps2:g} m/s^2",
                    left,
                )
            elif at_extreme[i] >= th.clip_min_samples or (
                run_len[i] >= th.dropout_min_run and run_at_extreme
            ):
                usable[i] = False
                side = "maximum" if n_hi[i] >= n_lo[i] else "minimum"
                value = hi[i] if n_hi[i] >= n_lo[i] else lo[i]
                report(
                    i,
                    "clipping",
                    f"{int(at_extreme[i])} samples at the block {side} {value:.6g} m/s^2 "
                    f"(flat top)",
                    left,
                )
            elif run_len[i] >= th.dropout_min_run:
                usable[i] = False
                report(
                    i,
                    "dropout",
                    f"{int(run_len[i])} identical samples ({run_len[i] / fs * 1e3:.3g} ms) at "
                    f"{run_val[i]:.6g} m/s^2",
                    left,
                )
        if n >= 3:
            # the second difference of the vibration has a median of ~0 (a high-pass): its
            # median absolute value is the MAD (one median per row instead of two)
            d2 = x[:, :-2] - 2.0 * x[:, 1:-1] + x[:, 2:]
            dev = np.abs(d2)
            scale = _MAD_TO_SIGMA * np.median(dev, axis=1)
            with np.errstate(divide="ignore", invalid="ignore"):
                worst = np.where(scale > 0.0, dev.max(axis=1) / scale, math.nan)
            for i in np.flatnonzero(usable & (scale > 0.0)).tolist():
                stats[i]["spike_sigma"] = float(worst[i])
            for i in np.flatnonzero(usable & (worst > th.spike_mad)).tolist():
                sigma = dev[i] / scale[i]
                bad = np.zeros(n, dtype=bool)
                bad[1:-1] = sigma > th.spike_mad
                if not bad.any():
                    continue
                # a spike at k moves the second difference at k-1, k and k+1 (by A, -2A, A):
                # a run of w + 2 samples is a spike w samples wide; all of them are repaired
                starts, stops = _runs(bad)
                widths = np.maximum(stops - starts - 2, 1)
                detail = (
                    f"{starts.size} spike(s), up to {float(sigma.max()):.3g} robust sigma of the "
                    f"second difference (threshold {th.spike_mad:g}), widest "
                    f"{int(widths.max())} sample(s)"
                )
                if starts.size <= th.spike_max_repaired and int(widths.max()) <= th.spike_max_width:
                    good = ~bad
                    idx = np.arange(n)
                    x[i, bad] = np.interp(idx[bad], idx[good], x[i, good])
                    report(
                        i,
                        "spikes",
                        detail,
                        f"{ACTION_REPAIRED}: few and short, interpolated from the neighbours",
                    )
                else:
                    usable[i] = False
                    report(
                        i,
                        "spikes",
                        detail,
                        f"{ACTION_LEFT_OUT}: more than {th.spike_max_repaired} spikes or wider "
                        f"than {th.spike_max_width} samples (a repair would invent data)",
                    )
        # -- spectral tests against the peers: dead, gain ---------------------------------------
        freqs = np.fft.rfftfreq(n, 1.0 / fs)
        sel = (freqs >= th.band_hz[0]) & (freqs <= th.band_hz[1])
        psel = (freqs >= th.polarity_band_hz[0]) & (freqs <= th.polarity_band_hz[1])
        if self._window.size != n:
            self._window = np.hanning(n)
        spectra = np.fft.rfft((x - x.mean(axis=1, keepdims=True)) * self._window, axis=1)
        power = np.abs(spectra) ** 2
        dsel = (freqs >= th.dead_band_hz[0]) & (freqs <= th.dead_band_hz[1])
        ok = np.flatnonzero(usable)
        dead = _peer_ratio(power[:, dsel], ok, th.min_peers)
        for i in ok.tolist():
            stats[i]["dead_ratio"] = float(dead[i])
            if math.isfinite(dead[i]) and dead[i] < th.dead_ratio:
                usable[i] = False
                report(
                    i,
                    "dead",
                    f"spectral amplitude {dead[i]:.3g} of the other axle boxes' median at "
                    f"{th.dead_band_hz[0]:g}-{th.dead_band_hz[1]:g} Hz (threshold "
                    f"{th.dead_ratio:g}): noise without vibration",
                    f"{ACTION_LEFT_OUT}: no vibration to estimate from",
                )
        ratio = _peer_ratio(power[:, sel], np.flatnonzero(usable), th.min_peers)
        for i in np.flatnonzero(usable).tolist():
            stats[i]["peer_ratio"] = float(ratio[i])
        bound = math.log(th.gain_factor)
        for i in range(n_rows):
            h = self.health(names[i])
            if usable[i] and math.isfinite(ratio[i]) and ratio[i] > 0.0:
                lg = math.log(ratio[i])
                a = th.ewma_alpha
                h.log_gain = lg if h.blocks == 0 else (1.0 - a) * h.log_gain + a * lg
                h.blocks += 1
                if h.blocks >= th.warmup_blocks:
                    h.gain_flag = abs(h.log_gain) > bound
            if math.isfinite(h.log_gain):
                stats[i]["gain_ewma"] = math.exp(h.log_gain)
            if usable[i]:
                h.history.append((self._block, x[i].copy()))
                h.history_samples += n
            keep = th.polarity_history_s * fs
            while h.history and h.history_samples - h.history[0][1].size >= keep:
                h.history_samples -= h.history.popleft()[1].size
        # -- polarity of the axles' pairs --------------------------------------------------------
        # first every pair's averaged spectra, then one median over all pairs (a median per
        # pair was most of this check's time on a 26-channel vehicle), then the decisions
        row_of = {w: i for i, w in enumerate(str(w) for w in wheel_ids)}
        pending: list[tuple[int, int, str, _PairState, bool]] = []
        cos_rows: list[FloatArray] = []
        for i, wid in enumerate(str(w) for w in wheel_ids):
            parsed = parse_wheel_id(wid)
            partner = axle_partner(wid)
            if parsed is None or parsed[1] != "L" or partner not in row_of:
                continue
            j = row_of[str(partner)]
            key = (names[i], names[j])
            pair = self._pairs.setdefault(key, _PairState())
            updated = bool(usable[i] and usable[j] and psel.sum() >= 1)
            if updated:
                xc = spectra[i, psel] * np.conj(spectra[j, psel])
                pp = np.stack([power[i, psel], power[j, psel]])
                a = th.polarity_alpha
                if pair.cross is None or pair.power is None or pair.cross.shape != xc.shape:
                    pair.cross, pair.power, pair.blocks = xc, pp, 0
                else:
                    pair.cross = (1.0 - a) * pair.cross + a * xc
                    pair.power = (1.0 - a) * pair.power + a * pp
                pair.blocks += 1
                with np.errstate(divide="ignore", invalid="ignore"):
                    cos_rows.append(pair.cross.real / np.sqrt(pair.power[0] * pair.power[1]))
            pending.append((i, j, wid, pair, updated))
        medians = iter(
            np.median(np.stack(cos_rows), axis=1).tolist()
            if cos_rows and len({r.size for r in cos_rows}) == 1
            else [float(np.median(r)) for r in cos_rows]
        )
        for i, j, wid, pair, updated in pending:
            if updated:
                cos = float(next(medians))
                stats[i]["pair_cos"] = stats[j]["pair_cos"] = cos
                if pair.blocks >= th.warmup_blocks and math.isfinite(cos):
                    if cos < th.polarity_cos and (not pair.flagged or all(pair.verdict)):
                        # (re)vote until one channel is found (the history fills meanwhile)
                        pair.flagged = True
                        pair.verdict, pair.detail = self._vote(
                            names[i], names[j], wid, names, [str(w) for w in wheel_ids]
                        )
                        pair.detail = (
                            f"left/right median cosine {cos:.3g} at "
                            f"{th.polarity_band_hz[0]:g}-{th.polarity_band_hz[1]:g} Hz (threshold "
                            f"{th.polarity_cos:g}); {pair.detail}"
                        )
                    elif cos >= 0.0:
                        pair.flagged = False
            for k, flipped in ((i, pair.verdict[0]), (j, pair.verdict[1])):
                self.health(names[k]).polarity_flag = pair.flagged and flipped
        trusted = np.ones(n_rows, dtype=bool)
        for i in range(n_rows):
            h = self.health(names[i])
            if h.gain_flag and math.isfinite(h.log_gain):
                trusted[i] = False
                report(
                    i,
                    "gain",
                    f"spectral amplitude {math.exp(h.log_gain):.3g} x the other axle boxes' "
                    f"median (EWMA of {h.blocks} blocks; limits {1 / th.gain_factor:.3g}-"
                    f"{th.gain_factor:g})",
                    f"{ACTION_UNTRUSTED}: a wrong gain scales the OOR; no estimate or alert from "
                    "it until it is back within the limits",
                )
            if h.polarity_flag:
                trusted[i] = False
                found = next((k for k in self._pairs if names[i] in k), None)
                detail = self._pairs[found].detail if found is not None else "sign disagreement"
                report(
                    i,
                    "polarity",
                    detail,
                    f"{ACTION_UNTRUSTED}: a flipped sign breaks the coupled inversion; no estimate "
                    "or alert from it until the sign agrees",
                )
        return BlockHealth(
            x,
            tuple(bool(u) for u in usable),
            tuple(bool(t) for t in trusted),
            tuple(reports),
            tuple(
                ChannelStats(
                    s.get("spike_sigma", math.nan),
                    int(s.get("at_extreme", 0)),
                    int(s.get("longest_run", 0)),
                    s.get("dead_ratio", math.nan),
                    s.get("peer_ratio", math.nan),
                    s.get("gain_ewma", math.nan),
                    s.get("pair_cos", math.nan),
                )
                for s in stats
            ),
        )

    def _contiguous(self, a: str, b: str) -> tuple[FloatArray, FloatArray] | None:
        """The latest common consecutive blocks of two channels' histories."""
        ha = dict(self.health(a).history)
        hb = dict(self.health(b).history)
        common = sorted(set(ha) & set(hb))
        if not common:
            return None
        run = [common[-1]]
        for k in reversed(common[:-1]):
            if k != run[-1] - 1:
                break
            run.append(k)
        run.reverse()
        return np.concatenate([ha[k] for k in run]), np.concatenate([hb[k] for k in run])

    def _vote(
        self, left: str, right: str, left_wheel: str, names: Sequence[str], wheel_ids: Sequence[str]
    ) -> tuple[tuple[bool, bool], str]:
        """Which of an axle's two channels has the sign the other axles disagree with."""
        th = self.thresholds
        sos = sps.butter(2, _XCORR_BAND_HZ, btype="bandpass", output="sos", fs=self._rate)
        max_lag = round(th.polarity_max_lag_s * self._rate)
        others = [
            c
            for c, w in zip(names, wheel_ids, strict=True)
            if _bogie_mate(left_wheel, w, th.axles_per_bogie)
        ]
        medians = []
        for c in (left, right):
            peaks = []
            for o in others:
                pair = self._contiguous(c, o)
                if pair is None or pair[0].size < 0.5 * th.polarity_history_s * self._rate:
                    continue
                ya, yb = sps.sosfiltfilt(sos, pair[0]), sps.sosfiltfilt(sos, pair[1])
                peaks.append(_peak_xcorr(ya, yb, max_lag))
            good = [p for p in peaks if math.isfinite(p)]
            medians.append(float(np.median(good)) if good else math.nan)
        m_l, m_r = medians
        if math.isfinite(m_l) and math.isfinite(m_r) and (m_l < 0.0) != (m_r < 0.0):
            flipped = (m_l < 0.0, m_r < 0.0)
            name = left if m_l < 0.0 else right
            return flipped, (
                f"{name} disagrees with the other axles (median signed cross-correlation peak "
                f"{left} {m_l:.3g}, {right} {m_r:.3g})"
            )
        return (True, True), (
            f"which of {left}/{right} is flipped is undetermined (median signed "
            f"cross-correlation peak with the other axles {m_l:.3g}, {m_r:.3g}): both untrusted"
        )
