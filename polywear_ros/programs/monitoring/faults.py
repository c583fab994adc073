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

import numba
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


@numba.njit(cache=True, error_model="numpy")
def _peer_ratio_kernel(own: FloatArray) -> FloatArray:
    """Per row: the median over bins of its power over the median of the other rows' (numba).

    Per bin one sort: leaving out the row of rank r, the remaining element j is the sorted
    element j (j < r) or j + 1, and the peers' median is the mean of the two middle ones of
    those (the middle one twice for an odd count). A ratio 0 / 0 is NaN, and a row with a NaN
    ratio has a NaN median (as ``numpy.median``). test/test_monitoring_faults_kernel.py has the
    numpy form.
    """
    m, n_bins = own.shape
    n_others = m - 1
    lo_j, hi_j = (n_others - 1) // 2, n_others // 2
    ratio = np.empty((m, n_bins))
    rank = np.empty(m, dtype=np.int64)
    for b in range(n_bins):
        col = own[:, b].copy()
        order = np.argsort(col)
        ranked = col[order]
        for k in range(m):
            rank[order[k]] = k
        for i in range(m):
            lo = lo_j if lo_j < rank[i] else lo_j + 1
            hi = hi_j if hi_j < rank[i] else hi_j + 1
            ratio[i, b] = own[i, b] / (0.5 * (ranked[lo] + ranked[hi]))
    out = np.empty(m)
    for i in range(m):
        row = ratio[i]
        if np.isnan(row).any():
            out[i] = np.nan
            continue
        srt = np.sort(row)
        half = n_bins // 2
        out[i] = srt[half] if n_bins % 2 else (srt[half - 1] + srt[half]) / 2.0
    return out


def _peer_ratio(power: FloatArray, rows: npt.NDArray[np.int64], min_peers: int) -> FloatArray:
    """Per row of ``rows``: sqrt of the median over bins of its power / its peers' median power.

    NaN for the other rows, and for all when fewer than ``min_peers`` peers or 3 bins.
    """
    out = np.full(power.shape[0], math.nan)
    m = rows.size
    if power.shape[1] < 3 or m < min_peers + 1:
        return out
    r = _peer_ratio_kernel(np.ascontiguousarray(power[rows], dtype=np.float64))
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


@numba.njit(cache=True)
def _block_statistics(
    x: FloatArray, clip_tolerance: float, min_run: int, range_level: float
) -> tuple[
    FloatArray,
    FloatArray,
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    npt.NDArray[np.int64],
    FloatArray,
    npt.NDArray[np.int64],
    FloatArray,
    FloatArray,
]:
    """The block-local statistics of every row (numba; the numpy forms in the comments).

    Returns:
        ``(hi, lo, n_hi, n_lo, run_len, run_val, in_range, mad, dev_max)``: the row's maximum and
        minimum; the samples within ``clip_tolerance`` x its peak magnitude of them; the
        longest run of identical consecutive samples and its value (the first of the longest; 1
        and the first sample for a row with fewer than ``min_run - 1`` equal neighbours);
        the samples at or above ``range_level`` in magnitude (0 when ``range_level`` <= 0);
        the median and the maximum of the second difference's magnitude (NaN under 3
        samples).
    """
    n_rows, n = x.shape
    hi = np.empty(n_rows)
    lo = np.empty(n_rows)
    n_hi = np.zeros(n_rows, dtype=np.int64)
    n_lo = np.zeros(n_rows, dtype=np.int64)
    run_len = np.ones(n_rows, dtype=np.int64)
    run_val = np.empty(n_rows)
    in_range = np.zeros(n_rows, dtype=np.int64)
    mad = np.full(n_rows, np.nan)
    dev_max = np.full(n_rows, np.nan)
    dev = np.empty(max(n - 2, 0))
    for i in range(n_rows):
        row = x[i]
        top = row[0]
        bottom = row[0]
        for j in range(1, n):
            top = max(top, row[j])
            bottom = min(bottom, row[j])
        hi[i] = top
        lo[i] = bottom
        tol = clip_tolerance * max(abs(top), abs(bottom))
        for j in range(n):
            if row[j] >= top - tol:  # x >= (hi - tol)
                n_hi[i] += 1
            if row[j] <= bottom + tol:  # x <= (lo + tol)
                n_lo[i] += 1
            if range_level > 0.0 and abs(row[j]) >= range_level:
                in_range[i] += 1
        # runs of equal neighbours (np.diff(x) == 0), the first longest one
        equal = 0
        best = 0
        best_start = 0
        length = 0
        for j in range(n - 1):
            if row[j + 1] - row[j] == 0.0:
                equal += 1
                length += 1
                if length > best:
                    best = length
                    best_start = j + 1 - length
            else:
                length = 0
        run_val[i] = row[0]
        if n >= 2 and equal >= min_run - 1 and best > 0:
            run_len[i] = best + 1
            run_val[i] = row[best_start]
        if n >= 3:
            for j in range(n - 2):
                dev[j] = abs(row[j] - 2.0 * row[j + 1] + row[j + 2])  # |x[:-2] - 2 x[1:-1] + x[2:]|
            mad[i] = np.median(dev)
            dev_max[i] = dev.max()
    return hi, lo, n_hi, n_lo, run_len, run_val, in_range, mad, dev_max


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
        self._band_key: tuple[int, float] | None = None
        self._band_masks: tuple[
            npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]
        ] = (np.zeros(0, dtype=bool),) * 3
        self._layouts: dict[
            tuple[tuple[str, ...], tuple[str, ...]], list[tuple[int, int, str]]
        ] = {}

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
        if x.shape[1] < 1:
            raise InputError("data", "0 samples per row", "at least 1 sample per row")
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
        # the statistics, per row (NaN / 0: not computed)
        st_spike = np.full(n_rows, math.nan)
        st_dead = np.full(n_rows, math.nan)
        st_peer = np.full(n_rows, math.nan)
        st_gain = [math.nan] * n_rows
        st_cos = [math.nan] * n_rows

        def report(i: int, kind: str, detail: str, action: str) -> None:
            reports.append(FaultReport(names[i], kind, detail, action, _LEVEL[kind]))

        # -- block-local tests: frozen, dropout, clipping, spikes ------------------------------
        # every statistic for all rows at once; only the rows with a finding are visited
        hi, lo, n_hi, n_lo, run_len, run_val, in_range, mad, dev_max = _block_statistics(
            x,
            th.clip_tolerance,
            th.dropout_min_run,
            th.range_fraction * th.sensor_range_mps2 if th.sensor_range_mps2 > 0.0 else 0.0,
        )
        tol = th.clip_tolerance * np.maximum(np.abs(hi), np.abs(lo))
        at_extreme = np.maximum(n_hi, n_lo)
        constant = hi == lo
        run_at_extreme = (np.abs(run_val - hi) <= tol) | (np.abs(run_val - lo) <= tol)
        long_run = run_len >= th.dropout_min_run
        flat_top = (at_extreme >= th.clip_min_samples) | (long_run & run_at_extreme)
        left = f"{ACTION_LEFT_OUT}: the block is not the vibration; the window restarts"
        for i in np.flatnonzero(constant | (in_range > 0) | flat_top | long_run).tolist():
            usable[i] = False
            if constant[i]:
                if hi[i] == 0.0:
                    report(i, "dropout", f"all {n} samples are 0 m/s^2", left)
                else:
                    report(i, "frozen", f"all {n} samples are {hi[i]:.6g} m/s^2", left)
            elif in_range[i] > 0:
                report(
                    i,
                    "clipping",
                    f"{int(in_range[i])} samples at the sensor range "
                    f"{th.sensor_range_mps2:g} m/s^2",
                    left,
                )
            elif flat_top[i]:
                side = "maximum" if n_hi[i] >= n_lo[i] else "minimum"
                value = hi[i] if n_hi[i] >= n_lo[i] else lo[i]
                report(
                    i,
                    "clipping",
                    f"{int(at_extreme[i])} samples at the block {side} {value:.6g} m/s^2 "
                    f"(flat top)",
                    left,
                )
            else:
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
            scale = _MAD_TO_SIGMA * mad
            with np.errstate(divide="ignore", invalid="ignore"):
                worst = np.where(scale > 0.0, dev_max / scale, math.nan)
            st_spike = np.where(usable & (scale > 0.0), worst, math.nan)
            for i in np.flatnonzero(usable & (worst > th.spike_mad)).tolist():
                sigma = np.abs(x[i, :-2] - 2.0 * x[i, 1:-1] + x[i, 2:]) / scale[i]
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
        sel, psel, dsel = self._bands(n, fs)
        spectra = np.fft.rfft((x - x.mean(axis=1, keepdims=True)) * self._window, axis=1)
        power = np.abs(spectra) ** 2
        ok = np.flatnonzero(usable)
        dead = _peer_ratio(power[:, dsel], ok, th.min_peers)
        st_dead[ok] = dead[ok]
        for i in np.flatnonzero(usable & (dead < th.dead_ratio)).tolist():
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
        st_peer[usable] = ratio[usable]
        bound = math.log(th.gain_factor)
        a = th.ewma_alpha
        keep = th.polarity_history_s * fs
        usable_list = usable.tolist()
        ratio_list = ratio.tolist()
        for i in range(n_rows):
            h = self.health(names[i])
            r = ratio_list[i]
            if usable_list[i] and math.isfinite(r) and r > 0.0:
                lg = math.log(r)
                h.log_gain = lg if h.blocks == 0 else (1.0 - a) * h.log_gain + a * lg
                h.blocks += 1
                if h.blocks >= th.warmup_blocks:
                    h.gain_flag = abs(h.log_gain) > bound
            if math.isfinite(h.log_gain):
                st_gain[i] = math.exp(h.log_gain)
            if usable_list[i]:
                h.history.append((self._block, x[i].copy()))
                h.history_samples += n
            while h.history and h.history_samples - h.history[0][1].size >= keep:
                h.history_samples -= h.history.popleft()[1].size
        # -- polarity of the axles' pairs --------------------------------------------------------
        # every pair's averaged spectra (the block's cross-spectra of all pairs at once), then
        # one median over all pairs (a median per pair was most of this check's time on a
        # 26-channel vehicle), then the decisions
        wheels = [str(w) for w in wheel_ids]
        layout = self._pair_layout(names, wheels)
        pairs = [self._pairs.setdefault((names[i], names[j]), _PairState()) for i, j, _ in layout]
        in_band = int(psel.sum())
        is_updated = [
            in_band >= 1 and bool(usable_list[i] and usable_list[j]) for i, j, _ in layout
        ]
        cos_all: list[float] = []
        upd = [k for k, u in enumerate(is_updated) if u]
        if upd:
            band = np.flatnonzero(psel)
            li = np.array([layout[k][0] for k in upd], dtype=np.int64)
            ri = np.array([layout[k][1] for k in upd], dtype=np.int64)
            xc = spectra[li][:, band] * np.conj(spectra[ri][:, band])  # (pairs, bins)
            pp = np.stack([power[li][:, band], power[ri][:, band]], axis=1)  # (pairs, 2, bins)
            a_p = th.polarity_alpha
            going: list[int] = []  # rows of upd whose EWMA goes on
            old_cross: list[npt.NDArray[np.complex128]] = []
            old_power: list[FloatArray] = []
            for r, k in enumerate(upd):
                pc, pw = pairs[k].cross, pairs[k].power
                if pc is None or pw is None or pc.shape != xc[r].shape:
                    # a new pair, or the band changed: the EWMA restarts
                    pairs[k].cross, pairs[k].power, pairs[k].blocks = xc[r], pp[r], 0
                else:
                    going.append(r)
                    old_cross.append(pc)
                    old_power.append(pw)
            if going:
                new_cross = (1.0 - a_p) * np.stack(old_cross) + a_p * xc[going]
                new_power = (1.0 - a_p) * np.stack(old_power) + a_p * pp[going]
                for q, r in enumerate(going):
                    pairs[upd[r]].cross, pairs[upd[r]].power = new_cross[q], new_power[q]
            # every updated pair holds its EWMA now
            cross_now = np.stack([np.asarray(pairs[k].cross) for k in upd])
            power_now = np.stack([np.asarray(pairs[k].power) for k in upd])
            for k in upd:
                pairs[k].blocks += 1
            with np.errstate(divide="ignore", invalid="ignore"):
                cos_rows = cross_now.real / np.sqrt(power_now[:, 0] * power_now[:, 1])
            cos_all = np.median(cos_rows, axis=1).tolist()
        medians = iter(cos_all)
        pending = [(i, j, wid, pairs[k], is_updated[k]) for k, (i, j, wid) in enumerate(layout)]
        for i, j, wid, pair, updated in pending:
            if updated:
                cos = float(next(medians))
                st_cos[i] = st_cos[j] = cos
                if pair.blocks >= th.warmup_blocks and math.isfinite(cos):
                    if cos < th.polarity_cos and (not pair.flagged or all(pair.verdict)):
                        # (re)vote until one channel is found (the history fills meanwhile)
                        pair.flagged = True
                        pair.verdict, pair.detail = self._vote(
                            names[i], names[j], wid, names, wheels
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
            tuple(usable.tolist()),
            tuple(trusted.tolist()),
            tuple(reports),
            tuple(
                ChannelStats(*row)
                for row in zip(
                    st_spike.tolist(),
                    at_extreme.tolist(),
                    run_len.tolist(),
                    st_dead.tolist(),
                    st_peer.tolist(),
                    st_gain,
                    st_cos,
                    strict=True,
                )
            ),
        )

    def _bands(
        self, n: int, fs: float
    ) -> tuple[npt.NDArray[np.bool_], npt.NDArray[np.bool_], npt.NDArray[np.bool_]]:
        """The bins of the gain, polarity and dead bands for blocks of ``n`` samples (cached)."""
        key = (n, fs)
        if self._band_key != key:
            th = self.thresholds
            freqs = np.fft.rfftfreq(n, 1.0 / fs)
            self._band_masks = (
                (freqs >= th.band_hz[0]) & (freqs <= th.band_hz[1]),
                (freqs >= th.polarity_band_hz[0]) & (freqs <= th.polarity_band_hz[1]),
                (freqs >= th.dead_band_hz[0]) & (freqs <= th.dead_band_hz[1]),
            )
            self._window = np.hanning(n)
            self._band_key = key
        return self._band_masks

    def _pair_layout(self, names: list[str], wheels: list[str]) -> list[tuple[int, int, str]]:
        """``(row of the left box, row of the right box, left wheel id)`` of each axle (cached)."""
        key = (tuple(names), tuple(wheels))
        found = self._layouts.get(key)
        if found is None:
            row_of = {w: i for i, w in enumerate(wheels)}
            found = []
            for i, wid in enumerate(wheels):
                parsed = parse_wheel_id(wid)
                partner = axle_partner(wid)
                if parsed is None or parsed[1] != "L" or partner not in row_of:
                    continue
                found.append((i, row_of[str(partner)], wid))
            if len(self._layouts) > 64:
                self._layouts.clear()
            self._layouts[key] = found
        return found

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
