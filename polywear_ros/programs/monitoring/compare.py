"""Measured against simulated axle-box acceleration: RMS, one-third octave band levels, correlation.

Pure numpy/scipy, no ROS. The result maps field by field onto the ``AccelerationComparison``
message (docs/architecture.md 5.2). Seed 5.3.2 (Figure 5-16) compares the axle-box acceleration of
wheel 2L in time and frequency: similar peak amplitudes, the OOR resonance at 60-100 Hz present
in both but lower in the simulation; band levels and their correlation quantify exactly that.

Bands. Base-10 one-third octave bands (IEC 61260 / ANSI S1.11 base-10 system): band k has the
exact centre frequency f_k = 10^(k/10) Hz (nominal 10, 12.5, 16, 20, 25, 31.5, 40, 50, 63, 80,
100 Hz ... for k = 10, 11, ...) and the edges 10^((k - 1/2)/10) and 10^((k + 1/2)/10) Hz. The
band level is ``L_k = 10 log10( integral over the band of the PSD / (1 m/s^2)^2 )`` in
dB re 1 m/s^2: the band's mean square. The PSD is the one-sided Welch estimate
(``scipy.signal.welch``, Hann window, 50 % overlap, mean removed, density scaling: its sum times
the line spacing is the signal's mean square); line j covers [f_j - df/2, f_j + df/2] and a band
takes each line by the share of that interval inside it (the rule of seed Eq. 5-2 in
frequency), so the band mean squares add up to the mean square of the signal between the outer
band edges.

:class:`ComparisonBuffer` collects measured and simulated blocks of a channel (the monitor
node's streams) and compares them when both hold ``comparison_window_s`` of data at speeds
within ``comparison_speed_tolerance`` of each other.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt
from scipy import signal as sps

from polywear_ros.core.bounds import MAX_CHANNELS
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, positive_float

__all__ = [
    "AccelerationComparisonResult",
    "ComparisonBuffer",
    "band_levels_db",
    "compare_acceleration",
    "third_octave_bands_hz",
]

FloatArray = npt.NDArray[np.float64]

_ACCELERATION = "finite accelerations in m/s^2"
_MIN_SAMPLES = 16  # fewest samples of a record compared


def third_octave_bands_hz(
    f_min_hz: float, f_max_hz: float
) -> tuple[npt.NDArray[np.int64], FloatArray, FloatArray, FloatArray]:
    """Base-10 one-third octave bands whose edges lie inside [f_min_hz, f_max_hz].

    Args:
        f_min_hz: Lowest lower band edge allowed, Hz (> 0).
        f_max_hz: Highest upper band edge allowed, Hz (> f_min_hz).

    Returns:
        ``(k, centre_hz, lower_hz, upper_hz)``: band indices and the exact centre and edge
        frequencies 10^(k/10), 10^((k -+ 1/2)/10) Hz, increasing; empty when no band fits.

    Raises:
        InputError: If the limits are not positive and increasing.
    """
    lo = positive_float("f_min_hz", f_min_hz)
    hi = positive_float("f_max_hz", f_max_hz)
    if hi <= lo:
        raise InputError("f_max_hz", f_max_hz, f"a frequency above f_min_hz = {lo} Hz")
    k_lo = math.ceil(10.0 * math.log10(lo) + 0.5 - 1e-9)
    k_hi = math.floor(10.0 * math.log10(hi) - 0.5 + 1e-9)
    k = np.arange(k_lo, k_hi + 1, dtype=np.int64)
    kf = k.astype(np.float64)
    return k, 10.0 ** (kf / 10.0), 10.0 ** ((kf - 0.5) / 10.0), 10.0 ** ((kf + 0.5) / 10.0)


def band_levels_db(
    frequency_hz: npt.ArrayLike,
    psd: npt.ArrayLike,
    lower_hz: npt.ArrayLike,
    upper_hz: npt.ArrayLike,
    reference: float = 1.0,
) -> FloatArray:
    """Integrate an evenly spaced one-sided PSD over bands (line shares at the edges), in dB.

    Args:
        frequency_hz: Line frequencies, evenly spaced, shape ``(n,)``.
        psd: One-sided PSD in unit^2/Hz, shape ``(n,)``.
        lower_hz: Lower band edges, shape ``(b,)``.
        upper_hz: Upper band edges, shape ``(b,)``.
        reference: Reference value of the level (1 m/s^2 for acceleration).

    Returns:
        ``10 log10(band mean square / reference^2)``, shape ``(b,)``; -inf for an empty band.

    Raises:
        InputError: On mismatched shapes or fewer than 2 lines.
    """
    f = np.asarray(frequency_hz, dtype=np.float64)
    p = np.asarray(psd, dtype=np.float64)
    if f.ndim != 1 or f.shape != p.shape or f.size < 2:
        raise InputError("psd", f"shape {p.shape}", f"the shape of frequency_hz {f.shape}, >= 2")
    lo = np.asarray(lower_hz, dtype=np.float64)
    hi = np.asarray(upper_hz, dtype=np.float64)
    df = float(f[1] - f[0])
    line_lo, line_hi = f - 0.5 * df, f + 0.5 * df
    overlap = np.minimum(hi[:, None], line_hi[None, :]) - np.maximum(lo[:, None], line_lo[None, :])
    energy = np.clip(overlap, 0.0, None) @ p  # share * df * psd
    with np.errstate(divide="ignore"):
        return np.asarray(10.0 * np.log10(energy / reference**2), dtype=np.float64)


@dataclass(frozen=True)
class AccelerationComparisonResult:
    """Measured against simulated acceleration of one channel (AccelerationComparison message).

    Attributes:
        channel: Channel name (e.g. ``axle1_left_z``).
        speed_mps: Running speed of both records in m/s.
        measured_rms_mps2: RMS of the measured acceleration about its mean, m/s^2.
        simulated_rms_mps2: RMS of the simulated acceleration about its mean, m/s^2.
        band_index: Base-10 band indices k, shape ``(b,)``.
        band_center_hz: Exact band centres 10^(k/10) Hz, shape ``(b,)``.
        measured_band_db: Measured band levels, dB re 1 m/s^2, shape ``(b,)``.
        simulated_band_db: Simulated band levels, dB re 1 m/s^2, shape ``(b,)``.
        correlation: Pearson correlation of the two band-level spectra (dB) over the bands where
            both are finite; NaN with fewer than 2 such bands or a constant spectrum.
        level_difference_db: Mean of simulated minus measured band level over those bands, dB.
    """

    channel: str
    speed_mps: float
    measured_rms_mps2: float
    simulated_rms_mps2: float
    band_index: npt.NDArray[np.int64]
    band_center_hz: FloatArray
    measured_band_db: FloatArray
    simulated_band_db: FloatArray
    correlation: float
    level_difference_db: float


def _welch(x: FloatArray, fs: float, nperseg: int | None) -> tuple[FloatArray, FloatArray]:
    if nperseg is None:
        seg = 1 << math.floor(math.log2(min(x.size, 2.0 * fs)))  # df <= 1 Hz when possible
    else:
        if isinstance(nperseg, bool) or not isinstance(nperseg, int) or nperseg < 16:
            raise InputError("nperseg", nperseg, "an integer >= 16")
        seg = min(int(nperseg), x.size)
    f, p = sps.welch(x, fs=fs, window="hann", nperseg=seg, detrend="constant", scaling="density")
    return np.asarray(f, dtype=np.float64), np.asarray(p, dtype=np.float64)


def compare_acceleration(
    measured_mps2: npt.ArrayLike,
    simulated_mps2: npt.ArrayLike,
    measured_sample_rate_hz: float,
    simulated_sample_rate_hz: float | None = None,
    *,
    speed_mps: float = math.nan,
    channel: str = "",
    f_min_hz: float = 5.0,
    f_max_hz: float | None = None,
    nperseg: int | None = None,
) -> AccelerationComparisonResult:
    """Compare measured with simulated acceleration of the same channel at the same speed.

    Both records are reduced to their RMS about the mean and to base-10 one-third octave band
    levels (module docstring); the bands are those whose edges lie in [f_min_hz, f_max_hz]
    (default upper limit: the lower of the two Nyquist frequencies). The records may differ in
    length and sample rate. The correlation says whether the spectra have the same shape
    (e.g. the OOR resonance in the same bands), the level difference whether the simulation is
    too low or too high (seed 5.3.2).

    Args:
        measured_mps2: Measured acceleration in m/s^2, shape ``(n,)``.
        simulated_mps2: Simulated acceleration in m/s^2, shape ``(p,)``.
        measured_sample_rate_hz: Sample rate of the measured record, Hz.
        simulated_sample_rate_hz: Sample rate of the simulated record, Hz (default: the same).
        speed_mps: Running speed (metadata, copied into the result), m/s.
        channel: Channel name (metadata).
        f_min_hz: Lowest band edge, Hz.
        f_max_hz: Highest band edge, Hz (default: min of the Nyquist frequencies).
        nperseg: Welch segment length (default: the largest power of two <= min(n, 2 fs),
            i.e. a line spacing of 0.5-1 Hz when the record is long enough).

    Returns:
        :class:`AccelerationComparisonResult`.

    Raises:
        InputError: Non-finite or too short records, bad sample rates or band limits, or no
            band between the limits.
    """
    xm = finite_vector("measured_mps2", measured_mps2, _ACCELERATION, min_size=_MIN_SAMPLES)
    xs = finite_vector("simulated_mps2", simulated_mps2, _ACCELERATION, min_size=_MIN_SAMPLES)
    fs_m = positive_float("measured_sample_rate_hz", measured_sample_rate_hz)
    fs_s = (
        fs_m
        if simulated_sample_rate_hz is None
        else positive_float("simulated_sample_rate_hz", simulated_sample_rate_hz)
    )
    top = 0.5 * min(fs_m, fs_s) if f_max_hz is None else float(f_max_hz)
    if top > 0.5 * min(fs_m, fs_s) * (1 + 1e-12):
        raise InputError(
            "f_max_hz", f_max_hz, f"at most the Nyquist frequency {0.5 * min(fs_m, fs_s)} Hz"
        )
    k, centre, lo, hi = third_octave_bands_hz(f_min_hz, top)
    if k.size == 0:
        raise InputError("f_min_hz", f_min_hz, f"band limits that hold a band (f_max_hz = {top})")
    fm, pm = _welch(xm, fs_m, nperseg)
    fsim, psim = _welch(xs, fs_s, nperseg)
    lm = band_levels_db(fm, pm, lo, hi)
    ls = band_levels_db(fsim, psim, lo, hi)
    both = np.isfinite(lm) & np.isfinite(ls)
    corr = math.nan
    diff = math.nan
    if both.sum() >= 2:
        a, b = lm[both], ls[both]
        if np.std(a) > 0 and np.std(b) > 0:
            corr = float(np.corrcoef(a, b)[0, 1])
        diff = float(np.mean(b - a))
    elif both.any():
        diff = float(np.mean(ls[both] - lm[both]))
    return AccelerationComparisonResult(
        channel=str(channel),
        speed_mps=float(speed_mps),
        measured_rms_mps2=float(np.std(xm)),
        simulated_rms_mps2=float(np.std(xs)),
        band_index=k,
        band_center_hz=centre,
        measured_band_db=lm,
        simulated_band_db=ls,
        correlation=corr,
        level_difference_db=diff,
    )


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
        # (kind, channel) -> (rate, [samples], [speeds]), the most recently fed last; at most
        # 2 x MAX_CHANNELS records, so that a stream of made-up channel names cannot grow it
        # (the oldest record goes first; D43)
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
            self._buf.pop(key, None)
            self._buf[key] = (fs, blocks, speeds)
            while len(self._buf) > 2 * MAX_CHANNELS:
                del self._buf[next(iter(self._buf))]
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
