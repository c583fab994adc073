"""Wheel out-of-roundness (OOR) from measured axle-box acceleration (order tracking, FRF inversion).

Pure numpy/scipy, no ROS. SI units inside: time in s, speed in m/s, radius in m, angles in rad,
acceleration in m/s^2, radius deviations in m. Names carry the unit where it is not SI.

The chain (docs/architecture.md section 4.9; seed 5.3: the axle-box vibration at 70 km/h is
dominated by the OOR orders 12-20, i.e. at f = V O / C, Eq. 5-4):

1. :func:`rolling_angle`: phi(t) = integral of V(t) / r dt (cumulative trapezoid, phi(0) = 0,
   docs/conventions.md section 5). The speed may be given per sample or per block (interpolated).
2. :func:`angle_domain_resample`: the time signal is resampled uniformly in phi over whole
   revolutions (``samples_per_revolution`` points per turn at the theta cell centres
   ``2 pi (k + 1/2) / M`` of :func:`polywear_ros.physics.oor.profile.theta_grid`), after a
   zero-phase
   anti-alias low-pass in time when the angle grid is coarser than the time samples.
   This is what makes speed variation inside the window harmless: an order is a fixed number
   of cycles per turn whatever the speed.
3. :func:`synchronous_average`: the mean revolution (everything locked to the wheel's rotation)
   and the per-revolution residual (everything else: track irregularity, noise).
4. :func:`order_spectrum`: complex order coefficients of the mean revolution, in exactly the
   scaling and phase convention of :func:`polywear_ros.physics.oor.spectrum.order_coefficients`
   (``A sin(O theta + p)`` -> ``A exp(i p)``).
5. :func:`estimate_oor`: division by the model's FRF of axle-box acceleration to OOR,
   ``dr_O = a_O / H(O, V)`` (docs/conventions.md 10: an FRF is the complex ratio of the response
   coefficient to the OOR coefficient at the same order), the per-order signal to noise ratio and
   confidence, the reconstructed 4096-point profile, its run-out and dominant order.

Angle origin. Without a once-per-revolution reference the wheel angle is only known relative to
the first sample: theta = 0 is the material point under the contact at the first sample of the
window (phi(0) = 0). Levels, run-out and dominant order do not depend on that origin; the phase of
the profile does.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
from scipy import signal as sps

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, integer, positive_float
from polywear_ros.physics.oor.profile import GRID_SIZE

__all__ = [
    "DEFAULT_MIN_SNR_DB",
    "DEFAULT_SAMPLES_PER_REVOLUTION",
    "FrfFunction",
    "OorEstimate",
    "SynchronousAverage",
    "angle_domain_resample",
    "confidence_from_snr",
    "estimate_oor",
    "estimate_oor_batch",
    "estimate_oor_groups",
    "order_spectrum",
    "profile_from_coefficients",
    "rolling_angle",
    "synchronous_average",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
FrfFunction = Callable[[FloatArray, float], npt.ArrayLike]
"""``frf(order_array, speed_mps) -> complex array``: axle-box acceleration (m/s^2) per radius
deviation (m) at each order, for the running speed ``speed_mps``."""

DEFAULT_SAMPLES_PER_REVOLUTION = 256
"""Angle-domain points per wheel turn (orders up to 128 representable; 40 are used)."""

DEFAULT_MIN_SNR_DB = 10.0
"""An order enters the reconstructed profile when its SNR is at least this (confidence 0.91)."""

_TWO_PI = 2.0 * math.pi
_REF_M = 1e-6  # dB re 1 um (Eq. 5-3)
_ANTIALIAS_FRACTION = 0.8  # cut-off at 0.8 x the angle grid's Nyquist order
_ANTIALIAS_FILTER_ORDER = 8  # Butterworth, applied forward and backward (sosfiltfilt)
_SAMPLE_INTERVAL_TOLERANCE = 0.01  # relative; larger changes are a sample-rate change


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _finite_nd(values: npt.ArrayLike, name: str) -> FloatArray:
    try:
        a = np.asarray(values, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(name, values, "an array of real numbers") from exc
    if a.ndim < 1:
        raise InputError(name, "a scalar", "an array with samples along the last axis")
    bad = ~np.isfinite(a)
    if bad.any():
        k = np.unravel_index(int(np.flatnonzero(bad)[0]), a.shape)
        raise InputError(
            name, f"non-finite value {a[k]!r} at index {tuple(map(int, k))}", "finite numbers"
        )
    return a


def _strictly_increasing(a: FloatArray, name: str) -> FloatArray:
    d = np.diff(a)
    if np.any(d <= 0.0):
        k = int(np.flatnonzero(d <= 0.0)[0])
        raise InputError(
            name,
            f"{a[k + 1]!r} at index {k + 1} after {a[k]!r}",
            "strictly increasing values (no repeated or backward steps)",
        )
    return d


# --------------------------------------------------------------------------------------------
# 1. rolling angle
# --------------------------------------------------------------------------------------------


def _speed_per_sample(
    time_s: FloatArray, speed_mps: npt.ArrayLike, speed_time_s: npt.ArrayLike | None
) -> FloatArray:
    v = np.asarray(speed_mps, dtype=np.float64)
    n = time_s.size
    if v.ndim == 0:
        v = np.full(n, float(v))
    if v.ndim != 1 or v.size == 0:
        raise InputError("speed_mps", f"array of shape {v.shape}", "a number or a 1-D array")
    bad = ~np.isfinite(v) | (v <= 0.0)
    if bad.any():
        k = int(np.flatnonzero(bad)[0])
        raise InputError(
            "speed_mps", f"{v[k]!r} at index {k}", "finite speeds > 0 m/s (the wheel must roll)"
        )
    if speed_time_s is not None:
        ts = finite_vector("speed_time_s", speed_time_s, min_size=1)
        if ts.shape != v.shape:
            raise InputError(
                "speed_time_s", f"shape {ts.shape}", f"the shape of speed_mps {v.shape}"
            )
        if ts.size > 1:
            _strictly_increasing(ts, "speed_time_s")
        return np.interp(time_s, ts, v)
    if v.size == n:
        return v
    if n % v.size != 0:
        raise InputError(
            "speed_mps",
            f"{v.size} values for {n} samples",
            "one speed per sample, one per block of equal length (a divisor of the sample "
            "count), or speed_time_s giving the time of each speed value",
        )
    block = n // v.size
    centres = time_s.reshape(v.size, block).mean(axis=1)
    return np.interp(time_s, centres, v)


def rolling_angle(
    time_s: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    radius_m: float,
    speed_time_s: npt.ArrayLike | None = None,
) -> FloatArray:
    """Unwrapped rolling angle phi(t) = integral of V / r dt, phi(t_0) = 0 (docs/conventions.md 5).

    Pure rolling is assumed (omega = V / r, the nominal rolling radius); the cumulative
    trapezoid rule is exact for a speed that is linear between samples.

    Args:
        time_s: Sample times in s, shape ``(n,)``, strictly increasing.
        speed_mps: Running speed in m/s (> 0): a number, one value per sample (shape ``(n,)``),
            one value per block of equal length (shape ``(n_blocks,)`` with ``n_blocks``
            dividing ``n``; each value is placed at its block's mean time), or values at the
            times ``speed_time_s``. Block and timed values are interpolated linearly onto
            ``time_s`` and held constant beyond the first and last one.
        radius_m: Wheel rolling radius in m (> 0).
        speed_time_s: Optional times in s of the ``speed_mps`` values, shape of ``speed_mps``.

    Returns:
        phi in rad, shape ``(n,)``, phi[0] = 0, strictly increasing.

    Raises:
        InputError: Non-finite or non-increasing times, a speed that is not finite and > 0,
            a speed array that fits neither layout, a radius that is not > 0.
    """
    t = finite_vector("time_s", time_s, min_size=2)
    dt = _strictly_increasing(t, "time_s")
    r = positive_float("radius_m", radius_m)
    v = _speed_per_sample(t, speed_mps, speed_time_s)
    omega = v / r
    phi = np.empty_like(t)
    phi[0] = 0.0
    np.cumsum(0.5 * (omega[1:] + omega[:-1]) * dt, out=phi[1:])
    return phi


# --------------------------------------------------------------------------------------------
# 2. angle-domain resampling
# --------------------------------------------------------------------------------------------


@functools.lru_cache(maxsize=64)
def _antialias_sos(wn: float) -> FloatArray:
    """The anti-alias Butterworth sections for a normalized cut-off, cached.

    The design (``scipy.signal.butter``) took a third of a monitor estimate; the caller rounds
    ``wn`` to 5 significant digits (a 1e-5 relative shift of a cut-off near order 100, far above
    the orders used), so windows at one speed share one design.
    """
    # left writable: scipy's Cython filter takes a writable buffer (it does not modify it)
    return np.asarray(sps.butter(_ANTIALIAS_FILTER_ORDER, wn, output="sos"), dtype=np.float64)


@functools.lru_cache(maxsize=64)
def _antialias_zi(wn: float) -> FloatArray:
    """The step-response initial state of :func:`_antialias_sos` (``scipy.signal.sosfilt_zi``)."""
    return np.asarray(sps.sosfilt_zi(_antialias_sos(wn)), dtype=np.float64)


_FILTER_CHUNK = 256  # samples of all channels filtered at a time (a buffer that stays in cache)


@numba.njit(cache=True)
def _sosfiltfilt_kernel(sos: FloatArray, zi: FloatArray, x: FloatArray, edge: int) -> FloatArray:
    """``scipy.signal.sosfiltfilt(sos, x, axis=-1)`` of every row of ``x`` (numba).

    The same steps and the same arithmetic as scipy's (1.17): an odd extension of ``edge``
    samples at both ends, the sections run forward from ``zi`` times the first extended sample
    (direct form II transposed, as scipy's ``_sosfilt``), then backward from ``zi`` times the
    last output, the extension cut off. The channels are filtered side by side, a chunk of
    samples at a time copied to a small [sample, channel] buffer (the innermost loop runs over
    the channels and vectorizes; no array of the whole extended signal is made), the reason it
    is 3-4x faster than scipy's row-by-row loop on a vehicle's 26 channels.
    test/test_monitoring_antialias.py compares it with scipy.
    """
    n_ch, n = x.shape
    n_sec = sos.shape[0]
    n_ext = n + 2 * edge
    out = np.empty((n_ch, n))
    left = np.empty((edge, n_ch))  # the extensions, later their filtered values
    right = np.empty((edge, n_ch))
    for c in range(n_ch):
        for j in range(edge):
            left[j, c] = 2.0 * x[c, 0] - x[c, edge - j]
            right[j, c] = 2.0 * x[c, n - 1] - x[c, n - 2 - j]
    buf = np.empty((_FILTER_CHUNK, n_ch))
    z0 = np.empty((n_sec, n_ch))
    z1 = np.empty((n_sec, n_ch))
    cur = np.empty(n_ch)
    for direction in range(2):
        for c in range(n_ch):
            start = left[0, c] if direction == 0 else right[edge - 1, c]
            for s in range(n_sec):
                z0[s, c] = zi[s, 0] * start
                z1[s, c] = zi[s, 1] * start
        source = x if direction == 0 else out
        for first in range(0, n_ext, _FILTER_CHUNK):
            m = min(_FILTER_CHUNK, n_ext - first)
            for c in range(n_ch):
                for t in range(m):
                    j = first + t if direction == 0 else n_ext - 1 - first - t
                    if j < edge:
                        buf[t, c] = left[j, c]
                    elif j < edge + n:
                        buf[t, c] = source[c, j - edge]
                    else:
                        buf[t, c] = right[j - edge - n, c]
            for t in range(m):
                for c in range(n_ch):
                    cur[c] = buf[t, c]
                for s in range(n_sec):
                    b0, b1, b2, a1, a2 = sos[s, 0], sos[s, 1], sos[s, 2], sos[s, 4], sos[s, 5]
                    for c in range(n_ch):
                        xc = cur[c]
                        xn = b0 * xc + z0[s, c]
                        z0[s, c] = b1 * xc - a1 * xn + z1[s, c]
                        z1[s, c] = b2 * xc - a2 * xn
                        cur[c] = xn
                for c in range(n_ch):
                    buf[t, c] = cur[c]
            for c in range(n_ch):
                for t in range(m):
                    j = first + t if direction == 0 else n_ext - 1 - first - t
                    if j < edge:
                        left[j, c] = buf[t, c]
                    elif j < edge + n:
                        out[c, j - edge] = buf[t, c]
                    else:
                        right[j - edge - n, c] = buf[t, c]
    return out


def _antialias_filter(x: FloatArray, wn: float) -> FloatArray:
    """Zero-phase anti-alias low-pass of ``x`` along its last axis (``sosfiltfilt``'s result).

    Through :func:`_sosfiltfilt_kernel`; a signal no longer than scipy's default pad (3 x the
    filter's taps) goes to ``scipy.signal.sosfiltfilt`` itself (its error message).
    """
    sos = _antialias_sos(wn)
    taps = 2 * sos.shape[0] + 1 - min(int(np.sum(sos[:, 2] == 0)), int(np.sum(sos[:, 5] == 0)))
    edge = 3 * taps
    if x.shape[-1] <= edge:
        return np.asarray(sps.sosfiltfilt(sos, x, axis=-1), dtype=np.float64)
    rows = np.ascontiguousarray(x.reshape(-1, x.shape[-1]), dtype=np.float64)
    return _sosfiltfilt_kernel(sos, _antialias_zi(wn), rows, edge).reshape(x.shape)


def angle_domain_resample(
    signal: npt.ArrayLike,
    rolling_angle_rad: npt.ArrayLike,
    samples_per_revolution: int = DEFAULT_SAMPLES_PER_REVOLUTION,
    *,
    antialias: bool = True,
) -> FloatArray:
    """Resample a time signal uniformly in the rolling angle over the whole revolutions it spans.

    Output point ``j`` of revolution ``q`` is at phi = 2 pi (q0 + q + (j + 1/2) / M), with
    ``q0 = ceil(phi_0 / 2 pi)`` the first revolution boundary at or after the first sample and
    ``M = samples_per_revolution``: the cell centres of the theta grid, so that the order
    coefficients of a revolution follow the convention of
    :func:`polywear_ros.physics.oor.spectrum.order_coefficients`. Only whole revolutions inside
    [phi_0, phi_end] are returned. Interpolation is linear (``np.searchsorted`` on phi).

    Anti-aliasing. The input is assumed uniformly sampled in time. The angle grid's Nyquist
    order is M / 2. The smallest angle step of the input (the lowest speed) fixes the highest
    order the input can hold, pi / min(dphi). When that exceeds 0.8 M / 2, the signal is first
    low-pass filtered in time, zero-phase (8th-order Butterworth run forward and backward with
    ``scipy.signal.sosfiltfilt``, so the phase of every order is kept; -6 dB at the cut-off),
    with the cut-off at the frequency of order 0.8 M / 2 at the lowest speed. At a higher speed
    in the window the cut-off order is lower by V_min / V; keep the orders of interest below
    about half of it (with M = 256, orders <= 40 are untouched, < 1e-3 dB, for V_max / V_min
    up to 1.25). Otherwise (angle grid finer than the time samples) no filter is applied.

    Args:
        signal: Samples, shape ``(..., n)`` (time along the last axis; leading axes are channels
            sharing the same rolling angle), any unit (returned in the same unit).
        rolling_angle_rad: Unwrapped rolling angle of every sample in rad, shape ``(n,)``,
            strictly increasing (:func:`rolling_angle`).
        samples_per_revolution: M, points per turn (even, >= 8).
        antialias: Apply the low-pass filter described above when needed (default True).

    Returns:
        Array of shape ``(..., n_rev * M)``: the signal at the angle grid, revolution after
        revolution.

    Raises:
        InputError: Non-finite samples or angles, mismatched lengths, angles not strictly
            increasing, a bad M, or less than one whole revolution.
    """
    x = _finite_nd(signal, "signal")
    phi = finite_vector("rolling_angle_rad", rolling_angle_rad, min_size=2)
    m = integer("samples_per_revolution", samples_per_revolution, minimum=8)
    if m % 2:
        raise InputError("samples_per_revolution", samples_per_revolution, "an even integer >= 8")
    if x.shape[-1] != phi.size:
        raise InputError("signal", f"{x.shape[-1]} samples", f"one per rolling angle ({phi.size})")
    dphi = _strictly_increasing(phi, "rolling_angle_rad")
    q0 = math.ceil(phi[0] / _TWO_PI)
    n_rev = math.floor(phi[-1] / _TWO_PI) - q0
    if n_rev < 1:
        raise InputError(
            "rolling_angle_rad",
            f"a span of {(phi[-1] - phi[0]) / _TWO_PI:.3f} revolutions",
            "at least one whole revolution",
        )
    wn = _ANTIALIAS_FRACTION * (m / 2) * float(dphi.min()) / math.pi
    if antialias and wn < 1.0:
        x = _antialias_filter(x, float(f"{wn:.5g}"))
    grid = _TWO_PI * (q0 + (np.arange(n_rev * m, dtype=np.float64) + 0.5) / m)
    idx = np.clip(np.searchsorted(phi, grid, side="right") - 1, 0, phi.size - 2)
    w = (grid - phi[idx]) / dphi[idx]
    return np.asarray(x[..., idx] * (1.0 - w) + x[..., idx + 1] * w, dtype=np.float64)


# --------------------------------------------------------------------------------------------
# 3. synchronous averaging
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class SynchronousAverage:
    """Result of :func:`synchronous_average`.

    Attributes:
        mean_revolution: Mean over the revolutions, shape ``(..., M)``.
        residual: Every revolution minus the mean, shape ``(..., n_rev, M)``: the part of the
            signal not locked to the wheel's rotation (the noise estimate).
        residual_rms: RMS of the residual over all revolutions, shape ``(...)``.
        revolutions: Number of revolutions averaged, n_rev.
    """

    mean_revolution: FloatArray
    residual: FloatArray
    residual_rms: FloatArray
    revolutions: int


def synchronous_average(
    angle_signal: npt.ArrayLike, samples_per_revolution: int
) -> SynchronousAverage:
    """Time-synchronous (here: angle-synchronous) average over whole revolutions.

    Args:
        angle_signal: Angle-domain samples, shape ``(..., n_rev * M)``
            (:func:`angle_domain_resample`).
        samples_per_revolution: M, points per turn.

    Returns:
        :class:`SynchronousAverage` with the mean revolution and the per-revolution residual.

    Raises:
        InputError: Non-finite samples, a bad M, or a length that is not a whole number (>= 1)
            of revolutions.
    """
    x = _finite_nd(angle_signal, "angle_signal")
    m = integer("samples_per_revolution", samples_per_revolution, minimum=2)
    n = x.shape[-1]
    if n < m or n % m:
        raise InputError(
            "angle_signal", f"{n} samples", f"a whole number (>= 1) of revolutions of {m} samples"
        )
    revs = x.reshape(*x.shape[:-1], n // m, m)
    mean = revs.mean(axis=-2)
    residual = revs - mean[..., None, :]
    rms = np.sqrt(np.mean(residual**2, axis=(-2, -1)))
    return SynchronousAverage(
        mean_revolution=readonly_array(mean, None, copy=False),
        residual=readonly_array(residual, None, copy=False),
        residual_rms=readonly_array(np.asarray(rms, dtype=np.float64), None, copy=False),
        revolutions=n // m,
    )


# --------------------------------------------------------------------------------------------
# 4. order spectrum and its inverse
# --------------------------------------------------------------------------------------------


def order_spectrum(mean_revolution: npt.ArrayLike, max_order: int) -> ComplexArray:
    """Complex order coefficients of revolution(s) on the theta cell centres, orders 1..max_order.

    Same scaling and phase as :func:`polywear_ros.physics.oor.spectrum.order_coefficients`: a
    revolution ``A sin(O theta + p)`` sampled at ``theta_k = 2 pi (k + 1/2) / M`` gives
    ``A exp(i p)`` at order O; computed with one ``rfft`` along the last axis, so any leading
    axes (channels, revolutions) are transformed at once.

    Args:
        mean_revolution: Samples of one turn, shape ``(..., M)``, any unit.
        max_order: Highest order, 1 <= max_order <= M / 2.

    Returns:
        Complex array of shape ``(..., max_order)``, element ``O - 1`` for order O, in the unit
        of the input.

    Raises:
        InputError: Non-finite samples or a max_order outside 1..M/2.
    """
    x = _finite_nd(mean_revolution, "mean_revolution")
    n = x.shape[-1]
    mo = integer("max_order", max_order, minimum=1)
    if mo > n // 2:
        raise InputError("max_order", max_order, f"at most M/2 = {n // 2} for {n} samples a turn")
    spec = np.fft.rfft(x, axis=-1)[..., 1 : mo + 1]
    orders = np.arange(1, mo + 1)
    scale = np.full(mo, 2.0 / n)
    if n % 2 == 0 and mo == n // 2:
        scale[-1] = 1.0 / n
    return np.asarray(1j * scale * spec * np.exp(-1j * orders * (math.pi / n)))


def profile_from_coefficients(coefficients_m: npt.ArrayLike, n: int = GRID_SIZE) -> FloatArray:
    """Inverse of the order coefficients: dr(theta_k) = sum_O Im(c_O exp(i O theta_k)).

    Args:
        coefficients_m: Complex coefficients of orders 1..m, shape ``(m,)``, in m
            (convention of :func:`polywear_ros.physics.oor.spectrum.order_coefficients`), m < n / 2.
        n: Number of grid points (default 4096, the theta grid).

    Returns:
        Radius deviation in m at :func:`polywear_ros.physics.oor.profile.theta_grid` ``(n)``, mean
        0.

    Raises:
        InputError: Non-finite coefficients or too many orders for ``n``.
    """
    c = np.asarray(coefficients_m, dtype=np.complex128)
    if c.ndim != 1 or not np.all(np.isfinite(c)):
        raise InputError("coefficients_m", f"array of shape {c.shape}", "a finite 1-D array")
    nn = integer("n", n, minimum=4)
    if c.size >= nn // 2:
        raise InputError("coefficients_m", f"{c.size} orders", f"fewer than n/2 = {nn // 2}")
    orders = np.arange(1, c.size + 1)
    full = np.zeros(nn // 2 + 1, dtype=np.complex128)
    full[1 : c.size + 1] = c * (nn / 2j) * np.exp(1j * orders * (math.pi / nn))
    return np.fft.irfft(full, nn)


# --------------------------------------------------------------------------------------------
# 5. OOR estimate
# --------------------------------------------------------------------------------------------


def confidence_from_snr(snr: npt.ArrayLike) -> FloatArray:
    """Map a linear power signal-to-noise ratio to a 0..1 confidence: c = SNR / (1 + SNR).

    c is the share of the order's power that is signal. It has a direct reading: the noise
    can move the order level by about -10 log10(c) dB (c = 0.5 at 0 dB, 0.91 at 10 dB
    (0.41 dB), 0.99 at 20 dB (0.04 dB)).

    Args:
        snr: Linear SNR (power ratio) >= 0, inf allowed; any shape.

    Returns:
        Confidence in [0, 1], the shape of ``snr`` (1 for an infinite SNR).
    """
    s = np.asarray(snr, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        out = np.where(np.isinf(s), 1.0, s / (1.0 + s))
    return np.asarray(np.clip(np.nan_to_num(out, nan=0.0), 0.0, 1.0), dtype=np.float64)


@dataclass(frozen=True)
class OorEstimate:
    """OOR of one wheel estimated from axle-box acceleration (maps onto OorProfile).

    Array attributes are read-only; element ``O - 1`` is order O.

    Attributes:
        orders: Orders 1..max_order, shape ``(m,)``.
        radius_deviation_m: Reconstructed profile on the 4096-point theta grid, in m, built from
            the resolved orders only (the angle origin is the wheel position at the first sample).
        order_coefficients_m: Complex OOR coefficients a_O / H(O, V) in m (0 where the FRF is
            below its floor), shape ``(m,)``.
        order_level_db: Order spectrum 20 log10(|dr_O| / 1 um), Eq. 5-3, dB re 1 um; NaN where
            the FRF is below its floor (not observable). Unresolved orders keep their (noise
            dominated) level: read it with ``confidence``.
        runout_m: max - min of ``radius_deviation_m`` (0 when no order is resolved).
        dominant_order: The resolved order of largest amplitude (0 when none is resolved).
        dominant_order_level_db: Its level in dB re 1 um (NaN when none).
        snr_db: Per-order power SNR of the synchronous mean in dB: |a_O|^2 (noise power
            removed) over the residual variance per order divided by the revolutions averaged;
            -inf where no signal stands above the noise, inf for a noise-free signal.
        confidence: Per-order confidence in [0, 1], :func:`confidence_from_snr` of the SNR; 0
            where the FRF is below its floor.
        noise_level_db: Per-order noise floor of the estimate, dB re 1 um: the level of the
            noise of the synchronous mean, 10 log10(s_O^2 / n / |H|^2 / (1 um)^2) (the
            denominator of ``snr_db`` seen through the FRF); NaN where the FRF is below its
            floor. An order stands ``snr_db`` above it.
        resolved: Orders used in the profile: FRF above its floor and SNR >= ``min_snr_db``.
        frf_ok: Orders whose |H| is above the floor.
        acceleration_coefficients_mps2: Complex order coefficients a_O of the mean revolution.
        frf: The (direct) FRF H(O, V) used, averaged over the revolutions' speeds, complex,
            shape ``(m,)``.
        revolutions: Number of revolutions averaged.
        samples_per_revolution: Angle-domain points per turn.
        speed_mps: Mean speed over the averaged revolutions.
        speed_min_mps: Lowest revolution-mean speed.
        speed_max_mps: Highest revolution-mean speed.
        radius_m: The rolling radius used.
        frf_cross: With the per-axle (coupled) inversion of :func:`estimate_oor_groups`: the
            FRF from the partner wheel's OOR to this axle box (the direct one is ``frf``);
            None for a wheel inverted alone.
        coefficient_variants_m: With ``frf_variants`` of :func:`estimate_oor_groups`: the
            coefficients ``order_coefficients_m`` again through each variant FRF (the model at
            other parameter values), shape ``(variants, m)``, m (the base value where either
            FRF is below its floor); None without variants. The intervals'
            (:mod:`~polywear_ros.programs.monitoring.uncertainty`) model sensitivity.
    """

    orders: npt.NDArray[np.int64]
    radius_deviation_m: FloatArray
    order_coefficients_m: ComplexArray
    order_level_db: FloatArray
    runout_m: float
    dominant_order: int
    dominant_order_level_db: float
    snr_db: FloatArray
    confidence: FloatArray
    noise_level_db: FloatArray
    resolved: npt.NDArray[np.bool_]
    frf_ok: npt.NDArray[np.bool_]
    acceleration_coefficients_mps2: ComplexArray
    frf: ComplexArray
    revolutions: int
    samples_per_revolution: int
    speed_mps: float
    speed_min_mps: float
    speed_max_mps: float
    radius_m: float
    frf_cross: ComplexArray | None = None
    coefficient_variants_m: ComplexArray | None = None


def _check_time_uniform(time_s: FloatArray) -> float:
    dt = _strictly_increasing(time_s, "time_s")
    med = float(np.median(dt))
    dev = np.abs(dt - med) > _SAMPLE_INTERVAL_TOLERANCE * med
    if dev.any():
        k = int(np.flatnonzero(dev)[0])
        raise InputError(
            "time_s",
            f"sample interval {dt[k]!r} s at index {k + 1} against the median {med!r} s",
            "one sample rate within the window (uniform sampling; split the data at a "
            "sample-rate change or gap)",
        )
    return med


def _frf_values(
    frf_accel_per_oor: FrfFunction | npt.ArrayLike,
    orders: FloatArray,
    revolution_speeds: FloatArray,
    speed_points: int,
    width: int = 1,
) -> tuple[ComplexArray, ComplexArray | None]:
    """H at the orders: averaged over the revolutions' speeds, and per revolution.

    Shapes ``(m,)`` for one wheel (``width`` 1), ``(m, width, width)`` for a coupled group;
    the per-revolution H has a leading axis of the revolutions, and is None when H is one for
    the whole window (an array, or a speed that does not change by 0.1 %).
    """
    m = orders.size
    shape = (m,) if width == 1 else (m, width, width)
    what = f"shape ({m},) (orders 1..{m})" if width == 1 else f"shape {shape} (orders 1..{m})"
    if not callable(frf_accel_per_oor):
        h = np.asarray(frf_accel_per_oor, dtype=np.complex128)
        if h.shape != shape:
            raise InputError("frf_accel_per_oor", f"array of shape {h.shape}", what)
        return h, None
    v_lo, v_hi = float(revolution_speeds.min()), float(revolution_speeds.max())
    n_pts = 1 if (v_hi - v_lo) <= 1e-3 * v_hi else max(2, speed_points)
    speeds = np.array([0.5 * (v_lo + v_hi)]) if n_pts == 1 else np.linspace(v_lo, v_hi, n_pts)
    table = np.empty((speeds.size, *shape), dtype=np.complex128)
    for i, v in enumerate(speeds):
        try:
            hv = np.asarray(frf_accel_per_oor(orders, float(v)), dtype=np.complex128)
        except InputError:
            raise
        except Exception as exc:
            raise InputError(
                "frf_accel_per_oor", f"a callable that raised {exc!r}", "frf(orders, speed_mps)"
            ) from exc
        if hv.shape != shape:
            raise InputError(
                "frf_accel_per_oor", f"a result of shape {hv.shape}", f"{what} complex"
            )
        table[i] = hv
    if speeds.size == 1:
        return table[0], None
    # linear interpolation in speed for every revolution (real and imaginary parts)
    w = np.interp(revolution_speeds, speeds, np.arange(speeds.size, dtype=np.float64))
    i0 = np.clip(np.floor(w).astype(np.int64), 0, speeds.size - 2)
    f = (w - i0).reshape(-1, *([1] * len(shape)))
    per_rev = np.asarray(table[i0] * (1.0 - f) + table[i0 + 1] * f, dtype=np.complex128)
    return np.asarray(per_rev.mean(axis=0), dtype=np.complex128), per_rev


@dataclass(frozen=True)
class _Spectra:
    """What every channel of a batch shares (angle grid, speeds) and its order spectra."""

    acc: ComplexArray  # (n_ch, mo) order coefficients of the mean revolution
    res: ComplexArray  # (n_ch, n_rev, mo) order coefficients of the residual revolutions
    noise_var_mean: FloatArray  # (n_ch, mo) noise power of the mean, s_O^2 / n
    snr: FloatArray  # (n_ch, mo) acceleration-domain SNR (linear)
    snr_db: FloatArray
    rev_speeds: FloatArray
    n_rev: int
    m: int
    mo: int
    r: float


def _spectra(  # noqa: PLR0917
    time_s: npt.ArrayLike,
    acceleration_mps2: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    radius_m: float,
    max_order: int,
    samples_per_revolution: int,
    min_revolutions: int,
    speed_time_s: npt.ArrayLike | None,
    angle_rad: npt.ArrayLike | None = None,
) -> _Spectra:
    t = finite_vector("time_s", time_s, min_size=8)
    _check_time_uniform(t)
    a = _finite_nd(acceleration_mps2, "acceleration_mps2")
    if a.ndim != 2:
        raise InputError(
            "acceleration_mps2", f"array of shape {a.shape}", "shape (n_channels, n_samples)"
        )
    if a.shape[-1] != t.size:
        raise InputError(
            "acceleration_mps2", f"{a.shape[-1]} samples", f"one per time stamp ({t.size})"
        )
    r = positive_float("radius_m", radius_m)
    m = integer("samples_per_revolution", samples_per_revolution, minimum=8)
    mo = integer("max_order", max_order, minimum=1)
    if mo > m // 4:
        raise InputError(
            "max_order",
            max_order,
            f"at most samples_per_revolution / 4 = {m // 4} (anti-alias "
            "margin); raise samples_per_revolution",
        )
    min_rev = integer("min_revolutions", min_revolutions, minimum=2)
    if angle_rad is None:
        phi = rolling_angle(t, speed_mps, r, speed_time_s)
    else:
        phi = finite_vector("angle_rad", angle_rad, min_size=t.size)
        if phi.size != t.size:
            raise InputError("angle_rad", f"{phi.size} values", f"one per time stamp ({t.size})")
        _strictly_increasing(phi, "angle_rad")
        phi = phi - phi[0]
    revs_available = math.floor(phi[-1] / _TWO_PI)
    if revs_available < min_rev:
        raise InputError(
            "time_s",
            f"a window of {t[-1] - t[0]:.3f} s = {phi[-1] / _TWO_PI:.2f} wheel revolutions",
            f"at least {min_rev} whole revolutions (a longer window)",
        )
    # revolution-mean speeds (2 pi r over the time of each turn)
    bounds = _TWO_PI * np.arange(revs_available + 1, dtype=np.float64)
    t_bounds = np.interp(bounds, phi, t)
    rev_speeds = _TWO_PI * r / np.diff(t_bounds)
    ang = angle_domain_resample(a, phi, m)
    sa = synchronous_average(ang, m)
    n_rev = sa.revolutions
    acc = order_spectrum(sa.mean_revolution, mo)  # (n_ch, mo)
    res = order_spectrum(sa.residual, mo)  # (n_ch, n_rev, mo)
    noise_var_mean = np.sum(np.abs(res) ** 2, axis=-2) / ((n_rev - 1) * n_rev)
    signal_power = np.clip(np.abs(acc) ** 2 - noise_var_mean, 0.0, None)
    snr, snr_db = _snr(signal_power, noise_var_mean)
    return _Spectra(acc, res, noise_var_mean, snr, snr_db, rev_speeds, n_rev, m, mo, r)


def _snr(signal_power: FloatArray, noise_power: FloatArray) -> tuple[FloatArray, FloatArray]:
    with np.errstate(divide="ignore", invalid="ignore"):
        snr = np.where(
            noise_power > 0.0,
            signal_power / noise_power,
            np.where(signal_power > 0.0, np.inf, 0.0),
        )
        snr_db = 10.0 * np.log10(snr)
    return np.asarray(snr, dtype=np.float64), np.asarray(snr_db, dtype=np.float64)


def _floors(frf_floor_ratio: float, frf_floor_abs: float) -> tuple[float, float]:
    floor_ratio = float(frf_floor_ratio)
    if not (math.isfinite(floor_ratio) and 0.0 <= floor_ratio < 1.0):
        raise InputError("frf_floor_ratio", frf_floor_ratio, "a number in [0, 1)")
    floor_abs = float(frf_floor_abs)
    if not (math.isfinite(floor_abs) and floor_abs >= 0.0):
        raise InputError("frf_floor_abs", frf_floor_abs, "a finite number >= 0")
    return floor_ratio, floor_abs


def _invert_single(  # noqa: PLR0917
    sp: _Spectra,
    ch: int,
    h: ComplexArray,
    floor_ratio: float,
    floor_abs: float,
    h_rev: ComplexArray | None = None,
) -> tuple[ComplexArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]:
    """One wheel, dr = a / H: (coef, snr, snr_db, noise power of coef, frf_ok).

    With ``h_rev`` (H at each revolution's speed, shape (n_rev, m)) every revolution's order
    coefficients are divided by their own H before the average, and the noise is the scatter
    of the per-revolution dr (the speed changes in the window: |H| of an order can change by
    several dB between its first and last revolution when its frequency crosses a resonance).
    """
    mag = np.abs(h)
    finite = np.isfinite(h)
    peak = float(mag[finite].max()) if finite.any() else 0.0
    frf_ok = finite & (mag > max(floor_ratio * peak, floor_abs)) & (mag > 0.0)
    safe_h = np.where(frf_ok, h, 1.0)
    if h_rev is None:
        coef = np.where(frf_ok, sp.acc[ch] / safe_h, 0.0).astype(np.complex128)
        noise = sp.noise_var_mean[ch] / np.abs(safe_h) ** 2
        return coef, sp.snr[ch], sp.snr_db[ch], noise, frf_ok
    n = sp.n_rev
    ok_rev = frf_ok & np.all(np.isfinite(h_rev[:n]) & (np.abs(h_rev[:n]) > 0.0), axis=0)
    frf_ok = ok_rev
    a_rev = sp.res[ch] + sp.acc[ch][None, :]  # (n_rev, m): every revolution's coefficients
    dr_rev = np.where(frf_ok, a_rev / np.where(frf_ok, h_rev[:n], 1.0), 0.0)
    coef = np.asarray(dr_rev.mean(axis=0), dtype=np.complex128)
    noise_dr = np.sum(np.abs(dr_rev - coef) ** 2, axis=0) / ((n - 1) * n)
    sig = np.clip(np.abs(coef) ** 2 - noise_dr, 0.0, None)
    snr, snr_db = _snr(sig, noise_dr)
    snr = np.where(frf_ok, snr, sp.snr[ch])
    snr_db = np.where(frf_ok, snr_db, sp.snr_db[ch])
    noise = np.where(frf_ok, noise_dr, sp.noise_var_mean[ch])
    return coef, snr, snr_db, noise, frf_ok


def _invert_coupled(  # noqa: PLR0917
    sp: _Spectra,
    chans: Sequence[int],
    h: ComplexArray,
    floor_ratio: float,
    floor_abs: float,
    h_rev: ComplexArray | None = None,
) -> list[tuple[ComplexArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]]:
    """[dr_j] = H^-1 [a_i] per order for the wheels of one axle (``h`` shape (mo, k, k)).

    With ``h_rev`` (shape (n_rev, mo, k, k)) each revolution is inverted through its own H
    and the noise is the scatter of the per-revolution dr (as :func:`_invert_single`).
    """
    k = len(chans)
    finite = np.all(np.isfinite(h), axis=(1, 2))
    sv = np.zeros((h.shape[0], k))
    if finite.any():
        sv[finite] = np.linalg.svd(h[finite], compute_uv=False)
    peak = float(sv[:, 0].max()) if finite.any() else 0.0
    # conditioning: the weakest direction of H must stand above the floor (|H| of one wheel);
    # this also bounds the condition number s_max / s_min by 1 / frf_floor_ratio
    frf_ok = finite & (sv[:, -1] > max(floor_ratio * peak, floor_abs)) & (sv[:, -1] > 0.0)
    eye = np.eye(k, dtype=np.complex128)
    safe_h = np.where(frf_ok[:, None, None], h, eye)
    idx = list(chans)
    if h_rev is None:
        b = sp.acc[idx].T  # (mo, k)
        coef = np.linalg.solve(safe_h, b[..., None])[..., 0].T  # (k, mo)
        coef = np.where(frf_ok, coef, 0.0)
        # noise: covariance of the mean's order coefficients over the channels (the residuals
        # of the two axle boxes are correlated: the same track), mapped through H^-1
        e = sp.res[idx]  # (k, n_rev, mo)
        cov = np.einsum("iqo,jqo->oij", e, e.conj()) / ((sp.n_rev - 1) * sp.n_rev)
        hinv = np.linalg.inv(safe_h)
        cov_dr = np.einsum("oij,ojl,okl->oik", hinv, cov, hinv.conj())
        noise_dr = np.clip(np.real(np.einsum("oii->io", cov_dr)), 0.0, None)  # (k, mo)
    else:
        n = sp.n_rev
        hr = h_rev[:n]
        frf_ok = frf_ok & np.all(np.isfinite(hr), axis=(0, 2, 3))
        safe_rev = np.where(frf_ok[None, :, None, None], hr, eye)
        a_rev = sp.res[idx] + sp.acc[idx][:, None, :]  # (k, n_rev, mo)
        b_rev = np.moveaxis(a_rev, 0, -1)  # (n_rev, mo, k)
        dr_rev = np.linalg.solve(safe_rev, b_rev[..., None])[..., 0]  # (n_rev, mo, k)
        dr_rev = np.where(frf_ok[None, :, None], dr_rev, 0.0)
        coef = dr_rev.mean(axis=0).T  # (k, mo)
        e_dr = dr_rev - dr_rev.mean(axis=0)
        noise_dr = np.sum(np.abs(e_dr) ** 2, axis=0).T / ((n - 1) * n)  # (k, mo)
    out = []
    for j, ch in enumerate(chans):
        sig = np.clip(np.abs(coef[j]) ** 2 - noise_dr[j], 0.0, None)
        snr, snr_db = _snr(sig, noise_dr[j])
        # not invertible: the acceleration-domain SNR, as the single-wheel path reports it
        snr = np.where(frf_ok, snr, sp.snr[ch])
        snr_db = np.where(frf_ok, snr_db, sp.snr_db[ch])
        out.append(
            (
                np.asarray(coef[j], dtype=np.complex128),
                snr,
                snr_db,
                np.where(frf_ok, noise_dr[j], np.inf),
                frf_ok,
            )
        )
    return out


def _variant_coefficients(  # noqa: PLR0917
    sp: _Spectra,
    chans: Sequence[int],
    h: ComplexArray,
    h_rev: ComplexArray | None,
    ok: npt.NDArray[np.bool_],
    base: ComplexArray,
) -> ComplexArray:
    """The coefficients through a variant FRF, on the base inversion's orders (``ok``).

    Only the coefficients (no noise, SNR or conditioning: those stay the base's); where the
    variant is not finite or singular the base coefficients are kept. Shape (k, mo).
    """
    idx = list(chans)
    k = len(idx)
    if k == 1:
        if h_rev is None:
            good = ok & np.isfinite(h) & (np.abs(h) > 0.0)
            return np.where(good, sp.acc[idx[0]] / np.where(good, h, 1.0), base[0])[None, :]
        hr = h_rev[: sp.n_rev]
        good = ok & np.all(np.isfinite(hr) & (np.abs(hr) > 0.0), axis=0)
        a_rev = sp.res[idx[0]] + sp.acc[idx[0]][None, :]
        dr = np.where(good, a_rev / np.where(good, hr, 1.0), 0.0).mean(axis=0)
        return np.where(good, dr, base[0])[None, :]
    eye = np.eye(k, dtype=np.complex128)
    if h_rev is None:
        good = ok & np.all(np.isfinite(h), axis=(1, 2))
        safe = np.where(good[:, None, None], h, eye)
        try:
            coef = np.linalg.solve(safe, sp.acc[idx].T[..., None])[..., 0].T
        except np.linalg.LinAlgError:
            return base
        return np.where(good, coef, base)
    hr = h_rev[: sp.n_rev]
    good = ok & np.all(np.isfinite(hr), axis=(0, 2, 3))
    safe_rev = np.where(good[None, :, None, None], hr, eye)
    b_rev = np.moveaxis(sp.res[idx] + sp.acc[idx][:, None, :], 0, -1)  # (n_rev, mo, k)
    try:
        dr_rev = np.linalg.solve(safe_rev, b_rev[..., None])[..., 0]
    except np.linalg.LinAlgError:
        return base
    return np.where(good, dr_rev.mean(axis=0).T, base)


def _make_estimate(  # noqa: PLR0917
    sp: _Spectra,
    ch: int,
    inv: tuple[ComplexArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]],
    h_direct: ComplexArray,
    h_cross: ComplexArray | None,
    min_snr_db: float,
    grid_size: int,
    variants: ComplexArray | None = None,
) -> OorEstimate:
    coef, snr, snr_db, noise, frf_ok = inv
    orders = np.arange(1, sp.mo + 1)
    conf = np.where(frf_ok, confidence_from_snr(snr), 0.0)
    resolved = frf_ok & (snr_db >= float(min_snr_db))
    profile = profile_from_coefficients(np.where(resolved, coef, 0.0), grid_size)
    with np.errstate(divide="ignore"):
        level = np.where(frf_ok, 20.0 * np.log10(np.abs(coef) / _REF_M), np.nan)
        noise_db = np.where(frf_ok, 10.0 * np.log10(noise / _REF_M**2), np.nan)
    if resolved.any():
        amp = np.where(resolved, np.abs(coef), -1.0)
        dom = int(np.argmax(amp)) + 1
        dom_level = float(level[dom - 1])
    else:
        dom, dom_level = 0, math.nan
    n_rev = sp.n_rev
    return OorEstimate(
        orders=readonly_array(orders, None, copy=False),
        radius_deviation_m=readonly_array(profile, None, copy=False),
        order_coefficients_m=readonly_array(coef, None, copy=False),
        order_level_db=readonly_array(np.asarray(level, dtype=np.float64), None, copy=False),
        runout_m=float(profile.max() - profile.min()),
        dominant_order=dom,
        dominant_order_level_db=dom_level,
        snr_db=readonly_array(np.asarray(snr_db, dtype=np.float64).copy(), None, copy=False),
        confidence=readonly_array(np.asarray(conf, dtype=np.float64), None, copy=False),
        noise_level_db=readonly_array(np.asarray(noise_db, dtype=np.float64), None, copy=False),
        resolved=readonly_array(np.asarray(resolved, dtype=np.bool_), None, copy=False),
        frf_ok=readonly_array(np.asarray(frf_ok, dtype=np.bool_).copy(), None, copy=False),
        acceleration_coefficients_mps2=readonly_array(
            np.asarray(sp.acc[ch]).copy(), None, copy=False
        ),
        frf=readonly_array(np.asarray(h_direct, dtype=np.complex128).copy(), None, copy=False),
        revolutions=n_rev,
        samples_per_revolution=sp.m,
        speed_mps=float(sp.rev_speeds[:n_rev].mean()),
        speed_min_mps=float(sp.rev_speeds[:n_rev].min()),
        speed_max_mps=float(sp.rev_speeds[:n_rev].max()),
        radius_m=sp.r,
        frf_cross=None
        if h_cross is None
        else readonly_array(np.asarray(h_cross, dtype=np.complex128).copy(), None, copy=False),
        coefficient_variants_m=None
        if variants is None
        else readonly_array(np.asarray(variants, dtype=np.complex128), None, copy=False),
    )


def estimate_oor_groups(  # noqa: PLR0917 - the documented scipy.signal-like signature
    time_s: npt.ArrayLike,
    acceleration_mps2: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    radius_m: float,
    groups: Sequence[tuple[Sequence[int], FrfFunction | npt.ArrayLike]],
    max_order: int = 40,
    *,
    samples_per_revolution: int = DEFAULT_SAMPLES_PER_REVOLUTION,
    min_revolutions: int = 4,
    frf_floor_ratio: float = 1e-3,
    frf_floor_abs: float = 0.0,
    min_snr_db: float = DEFAULT_MIN_SNR_DB,
    speed_time_s: npt.ArrayLike | None = None,
    frf_speed_points: int = 5,
    grid_size: int = GRID_SIZE,
    angle_rad: npt.ArrayLike | None = None,
    frf_variants: Sequence[Sequence[FrfFunction | npt.ArrayLike]] = (),
) -> tuple[OorEstimate, ...]:
    """OOR of several wheels sharing one rolling angle, single or coupled per group.

    One angle resampling, synchronous average and order spectrum serve all channels
    (``acceleration_mps2`` of shape ``(n_channels, n)``, one time base, speed and radius: e.g.
    the axle boxes of the wheels of one axle, or of several axles at the same speed). The
    channels are split into ``groups``, each ``(channel indices, frf)``:

    - one channel: ``dr_O = a_O / H(O, V)`` with ``frf`` as for :func:`estimate_oor`;
    - k channels (the wheels of a rigid axle, whose OOR orders reach every axle box of the axle
      at the same frequency): ``frf(orders, speed) -> (m, k, k)`` complex (or such an array),
      element ``[O - 1, i, j]`` the acceleration of channel i's axle box per OOR of channel j's
      wheel; per order ``[a_i] = H [dr_j]`` is solved (``np.linalg.solve``). Conditioning: an
      order whose smallest singular value of H is at or below
      ``max(frf_floor_ratio * max_O s_max, frf_floor_abs)`` is not inverted (``frf_ok``
      False, confidence 0, as a small |H| of one wheel). The noise of ``dr`` is the covariance
      of the residual order coefficients of the k channels (correlated: one track) through
      H^-1; SNR and ``noise_level_db`` are those of ``dr`` (for k = 1 exactly the
      acceleration-domain SNR of :func:`estimate_oor`). ``OorEstimate.frf`` holds the direct
      term ``H[:, i, i]``, ``frf_cross`` the sum of the others of row i (for k = 2 the
      partner wheel's).

    A callable used by several groups is evaluated once.

    ``angle_rad`` (rad, one per sample, strictly increasing) gives the rolling angle directly
    (an axle encoder, or the rotation found in the vibration:
    :mod:`~polywear_ros.programs.monitoring.rotation`) instead of integrating ``speed_mps``
    over ``radius_m``; the radius then only sets the revolution speeds 2 pi r / T_rev handed to
    the FRF, whose order frequency V O / (2 pi r) = O / T_rev is exact whatever r is.

    ``frf_variants`` (optional): each variant is one FRF per group (the shapes of
    ``groups``' FRFs), e.g. the model at other parameter values; every group is inverted
    again through each variant (the spectra are shared: an inversion per order is all it
    costs) and the coefficients go to ``OorEstimate.coefficient_variants_m``.

    Returns:
        One :class:`OorEstimate` per channel, in channel order.

    Raises:
        InputError: As :func:`estimate_oor`; groups that do not cover every channel exactly
            once; an FRF of the wrong shape; a variant without one FRF per group.
    """
    sp = _spectra(
        time_s,
        acceleration_mps2,
        speed_mps,
        radius_m,
        max_order,
        samples_per_revolution,
        min_revolutions,
        speed_time_s,
        angle_rad,
    )
    floor_ratio, floor_abs = _floors(frf_floor_ratio, frf_floor_abs)
    n_ch = sp.acc.shape[0]
    seen = [g for chans, _ in groups for g in chans]
    if sorted(int(g) for g in seen) != list(range(n_ch)):
        raise InputError(
            "groups", f"channel indices {seen}", f"every channel 0..{n_ch - 1} in exactly one group"
        )
    orders = np.arange(1, sp.mo + 1, dtype=np.float64)
    for v, variant in enumerate(frf_variants):
        if len(variant) != len(groups):
            raise InputError(
                "frf_variants",
                f"variant {v} with {len(variant)} FRFs",
                f"{len(groups)} (one per group)",
            )
    h_cache: dict[tuple[int, int], tuple[ComplexArray, ComplexArray | None]] = {}

    def values(
        frf: FrfFunction | npt.ArrayLike, k: int
    ) -> tuple[ComplexArray, ComplexArray | None]:
        key = (id(frf), k)
        cached = h_cache.get(key) if callable(frf) else None
        if cached is None:
            cached = _frf_values(frf, orders, sp.rev_speeds, frf_speed_points, k)
            if callable(frf):
                h_cache[key] = cached
        return cached

    def invert(
        idx: list[int], h: ComplexArray, h_rev: ComplexArray | None
    ) -> list[tuple[ComplexArray, FloatArray, FloatArray, FloatArray, npt.NDArray[np.bool_]]]:
        if len(idx) == 1:
            return [_invert_single(sp, idx[0], h, floor_ratio, floor_abs, h_rev)]
        return _invert_coupled(sp, idx, h, floor_ratio, floor_abs, h_rev)

    out: list[OorEstimate | None] = [None] * n_ch
    for g, (chans, frf) in enumerate(groups):
        idx = [int(c) for c in chans]
        h, h_rev = values(frf, len(idx))
        base = invert(idx, h, h_rev)
        ok = base[0][4]
        base_coef = np.stack([b[0] for b in base])  # (k, mo)
        per_variant = [
            _variant_coefficients(sp, idx, *values(variant[g], len(idx)), ok, base_coef)
            for variant in frf_variants
        ]
        for j, (ch, inv_j) in enumerate(zip(idx, base, strict=True)):
            variants = None
            if per_variant:
                variants = np.stack([pv[j] for pv in per_variant])
            if len(idx) == 1:
                out[ch] = _make_estimate(sp, ch, inv_j, h, None, min_snr_db, grid_size, variants)
                continue
            cross = h[:, j, :].sum(axis=-1) - h[:, j, j]
            out[ch] = _make_estimate(
                sp, ch, inv_j, h[:, j, j], cross, min_snr_db, grid_size, variants
            )
    return tuple(e for e in out if e is not None)


def estimate_oor_batch(  # noqa: PLR0917 - the documented scipy.signal-like signature
    time_s: npt.ArrayLike,
    acceleration_mps2: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    radius_m: float,
    frf_accel_per_oor: FrfFunction | npt.ArrayLike,
    max_order: int = 40,
    *,
    samples_per_revolution: int = DEFAULT_SAMPLES_PER_REVOLUTION,
    min_revolutions: int = 4,
    frf_floor_ratio: float = 1e-3,
    frf_floor_abs: float = 0.0,
    min_snr_db: float = DEFAULT_MIN_SNR_DB,
    speed_time_s: npt.ArrayLike | None = None,
    frf_speed_points: int = 5,
    grid_size: int = GRID_SIZE,
) -> tuple[OorEstimate, ...]:
    """:func:`estimate_oor` for several channels that share time, speed and radius.

    The rolling angle, the anti-alias filter, the resampling indices and the FRF are computed
    once; ``acceleration_mps2`` has shape ``(n_channels, n)``. Arguments as for
    :func:`estimate_oor`; one FRF (array or callable) serves all channels, each inverted alone
    (:func:`estimate_oor_groups` for coupled wheels).

    Returns:
        One :class:`OorEstimate` per channel, in channel order.

    Raises:
        InputError: As :func:`estimate_oor`; an acceleration that is not 2-D.
    """
    a = _finite_nd(acceleration_mps2, "acceleration_mps2")
    if a.ndim != 2:
        raise InputError(
            "acceleration_mps2", f"array of shape {a.shape}", "shape (n_channels, n_samples)"
        )
    return estimate_oor_groups(
        time_s,
        a,
        speed_mps,
        radius_m,
        [((ch,), frf_accel_per_oor) for ch in range(a.shape[0])],
        max_order,
        samples_per_revolution=samples_per_revolution,
        min_revolutions=min_revolutions,
        frf_floor_ratio=frf_floor_ratio,
        frf_floor_abs=frf_floor_abs,
        min_snr_db=min_snr_db,
        speed_time_s=speed_time_s,
        frf_speed_points=frf_speed_points,
        grid_size=grid_size,
    )


def estimate_oor(  # noqa: PLR0917 - the documented scipy.signal-like signature
    time_s: npt.ArrayLike,
    acceleration_mps2: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    radius_m: float,
    frf_accel_per_oor: FrfFunction | npt.ArrayLike,
    max_order: int = 40,
    *,
    samples_per_revolution: int = DEFAULT_SAMPLES_PER_REVOLUTION,
    min_revolutions: int = 4,
    frf_floor_ratio: float = 1e-3,
    frf_floor_abs: float = 0.0,
    min_snr_db: float = DEFAULT_MIN_SNR_DB,
    speed_time_s: npt.ArrayLike | None = None,
    frf_speed_points: int = 5,
    grid_size: int = GRID_SIZE,
) -> OorEstimate:
    """Estimate one wheel's OOR from its axle-box acceleration (module docstring, steps 1-5).

    Per order O = 1..max_order: ``dr_O = a_O / H(O, V)`` with a_O the order coefficient of the
    synchronous mean revolution of the acceleration and H the model's FRF of axle-box
    acceleration per radius deviation. The SNR of order O is
    ``(|a_O|^2 - s_O^2 / n) / (s_O^2 / n)`` with ``s_O^2`` the variance of the order-O
    coefficient of the per-revolution residuals (``sum |e_qO|^2 / (n - 1)``) and n the
    revolutions averaged (the noise power of the mean is s_O^2 / n; subtracting it from
    |a_O|^2 removes the bias of noise-only orders). The confidence is SNR / (1 + SNR)
    (:func:`confidence_from_snr`). Orders with |H| at or below
    ``max(frf_floor_ratio * max|H|, frf_floor_abs)`` (or a non-finite H) are not inverted:
    coefficient 0, level NaN, confidence 0, ``frf_ok`` False. The profile, run-out and dominant
    order use only the resolved orders (FRF above the floor and SNR >= ``min_snr_db``), so that
    noise amplified by a small |H| (the low orders: |H| ~ (2 pi f)^2) does not make a run-out.

    With a callable FRF and a speed that varies in the window (by more than 0.1 %), H is
    evaluated at ``frf_speed_points`` speeds spanning the revolution-mean speeds and
    interpolated to every revolution's speed; every revolution's order coefficients are
    divided by that revolution's H before the average (dr_O = mean_q a_qO / H(O, V_q)), and
    the noise is the scatter of the per-revolution dr_qO over the revolutions, so nothing
    assumes a constant speed. At one speed this is exactly a_O / H.

    Args:
        time_s: Sample times in s, shape ``(n,)``, strictly increasing, one sample rate.
        acceleration_mps2: Axle-box acceleration above the wheel in m/s^2, shape ``(n,)``.
        speed_mps: Running speed in m/s (> 0), see :func:`rolling_angle`.
        radius_m: Rolling radius in m (C = 2 pi r).
        frf_accel_per_oor: ``frf(order_array, speed_mps) -> complex array`` (m/s^2 per m), or
            an array of shape ``(max_order,)`` with H at orders 1..max_order for this window.
        max_order: Highest order estimated (<= samples_per_revolution / 4).
        samples_per_revolution: Angle-domain points per turn (even).
        min_revolutions: Fewest whole revolutions accepted (>= 2: the noise estimate needs
            two).
        frf_floor_ratio: Relative FRF floor (fraction of the largest |H| over the orders).
        frf_floor_abs: Absolute FRF floor in m/s^2 per m.
        min_snr_db: SNR an order needs to enter the profile (default 10 dB, confidence 0.91).
        speed_time_s: Times of the ``speed_mps`` values, see :func:`rolling_angle`.
        frf_speed_points: Speeds at which a callable FRF is evaluated when the speed varies.
        grid_size: Points of the reconstructed profile (4096, the theta grid).

    Returns:
        :class:`OorEstimate`.

    Raises:
        InputError: Naming the input: NaN/inf samples (``acceleration_mps2``), non-monotonic or
            duplicated times, a sample-rate change or gap (``time_s``), zero or negative speed
            (``speed_mps``), fewer than ``min_revolutions`` revolutions (``time_s``), a bad
            radius, FRF or option.
    """
    a = finite_vector("acceleration_mps2", acceleration_mps2, min_size=8)
    return estimate_oor_batch(
        time_s,
        a[None, :],
        speed_mps,
        radius_m,
        frf_accel_per_oor,
        max_order,
        samples_per_revolution=samples_per_revolution,
        min_revolutions=min_revolutions,
        frf_floor_ratio=frf_floor_ratio,
        frf_floor_abs=frf_floor_abs,
        min_snr_db=min_snr_db,
        speed_time_s=speed_time_s,
        frf_speed_points=frf_speed_points,
        grid_size=grid_size,
    )[0]
