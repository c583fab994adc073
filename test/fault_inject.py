"""Sensor faults injected into (model-generated) axle-box acceleration, for the fault tests.

Every helper returns a new float64 array ``(n_channels, n)`` in m/s^2 with one channel (row)
changed in the sample range ``[start, stop)`` (default: the whole record), the rest unchanged.
They model the sensor, not the detector: each does what the named fault does to a signal.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt
import scipy.signal as sps

__all__ = [
    "add_spikes",
    "clip",
    "flip_polarity",
    "freeze",
    "hold",
    "replace_by_noise",
    "scale_gain",
    "zero",
]

FloatArray = npt.NDArray[np.float64]


def _copy(data: npt.ArrayLike) -> FloatArray:
    return np.array(data, dtype=np.float64, copy=True)


def clip(
    data: npt.ArrayLike, row: int, range_mps2: float, start: int = 0, stop: int | None = None
) -> FloatArray:
    """Saturate a channel at +-``range_mps2`` (the sensor's range), m/s^2."""
    out = _copy(data)
    out[row, start:stop] = np.clip(out[row, start:stop], -range_mps2, range_mps2)
    return out


def zero(data: npt.ArrayLike, row: int, start: int = 0, stop: int | None = None) -> FloatArray:
    """A dropout that the acquisition fills with zeros."""
    out = _copy(data)
    out[row, start:stop] = 0.0
    return out


def hold(data: npt.ArrayLike, row: int, start: int, stop: int) -> FloatArray:
    """A missing stretch that the acquisition fills by holding the last sample."""
    out = _copy(data)
    out[row, start:stop] = out[row, max(start - 1, 0)]
    return out


def add_spikes(
    data: npt.ArrayLike, row: int, positions: npt.ArrayLike, amplitude_mps2: float, width: int = 1
) -> FloatArray:
    """Electrical spikes: ``amplitude_mps2`` added over ``width`` samples at each position."""
    out = _copy(data)
    for p in np.asarray(positions, dtype=np.int64).reshape(-1):
        out[row, p : p + width] += amplitude_mps2
    return out


def freeze(data: npt.ArrayLike, row: int, start: int = 0, stop: int | None = None) -> FloatArray:
    """The channel stuck at its value at ``start``."""
    out = _copy(data)
    out[row, start:stop] = out[row, start]
    return out


def replace_by_noise(  # noqa: PLR0917 - the fault's parameters
    data: npt.ArrayLike,
    row: int,
    rms_mps2: float,
    rng: np.random.Generator,
    start: int = 0,
    stop: int | None = None,
    sample_rate_hz: float = 5000.0,
    lowpass_hz: float = 2000.0,
) -> FloatArray:
    """A dead sensor: electrical noise only (white, through the anti-alias low-pass), m/s^2 RMS."""
    out = _copy(data)
    n = out[row, start:stop].size
    sos = sps.butter(4, lowpass_hz, btype="low", output="sos", fs=sample_rate_hz)
    noise = sps.sosfilt(sos, rng.standard_normal(n))
    out[row, start:stop] = noise * (rms_mps2 / np.sqrt(np.mean(noise**2)))
    return out


def scale_gain(
    data: npt.ArrayLike, row: int, gain: float, start: int = 0, stop: int | None = None
) -> FloatArray:
    """A wrong sensitivity: the channel times ``gain``."""
    out = _copy(data)
    out[row, start:stop] *= gain
    return out


def flip_polarity(
    data: npt.ArrayLike, row: int, start: int = 0, stop: int | None = None
) -> FloatArray:
    """A sensor mounted upside down (or wired reversed): the channel's sign flipped."""
    return scale_gain(data, row, -1.0, start, stop)
