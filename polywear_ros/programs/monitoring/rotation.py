"""Each axle's rotation from the vibration itself: order search, phase tracking, track speed.

Pure numpy, no ROS. SI units; angles in rad; "orders" are cycles per wheel revolution.

Why: the synchronous average of :mod:`~polywear_ros.programs.monitoring.estimate` needs the
wheel angle to about 1e-4 relative over a window (16 revolutions of order 20 are 2000 rad of
order phase), but on a real vehicle the rolling radius is known to a few millimetres (0.575-0.625
m over a wheel's life) and the speed signal (GNSS, radar, a tacho with a configured diameter) to
0.5-2 %. The angle integrated from speed / nominal radius is therefore off by up to a few per
cent, and the average cancels the OOR it should find (docs/decisions.md D22).

Method (a harmonic-comb search followed by phase tracking, the order-tracking idea of
computed-order tracking without a tacho: Fyfe and Munck 1997, Bonnardot et al. 2005 "Use of
the acceleration signal of a gearbox in order to perform angular resampling"):

1. **Prior angle.** The speed signal of the window is smoothed by a least-squares polynomial
   in time (degree <= 2: a train's speed changes smoothly over a few seconds; the signal's
   noise would otherwise enter the angle) and integrated: phi_p(t) = int V_s(t) / r_nom dt.
   Every wheel-locked component is then a line at a constant "prior order" nu = O k in the
   phi_p domain, with k = omega_true / omega_p the unknown rate scale (1 +- a few per cent);
   the sleeper-passing line is at nu_sl = 2 pi r_nom c_v / a (a the sleeper spacing,
   c_v = V_true / V_s the speed signal's error), the same for every axle.
2. **Prior-order spectrum.** Every channel is resampled uniformly in phi_p (the estimator's
   :func:`~.estimate.angle_domain_resample`), Hann-windowed and zero-padded 4x, and its power is
   whitened by its running median (one-order blocks), so that each line counts by how far it
   stands above the local background (the broad P2 and bogie resonances are background, not
   lines).
3. **Track speed.** The strongest line within ``nu_sl (1 +- speed_tolerance)`` of the
   whitened power summed over all channels is the sleeper-passing line when it stands at least
   ``min_lock_db`` above the background on most channels (a wheel-locked line is on one
   axle's channels only). Its refined position gives c_v, i.e. the true speed V = c_v V_s and
   distance, to the precision of the line (1e-5 in a few seconds); it and its harmonics are
   kept out of step 4.
4. **Comb search per axle.** For every candidate k in ``1 +- tolerance`` (steps of a fraction
   of the comb's resolution), S(k) = sum over O = 1..max_order of log(1 + W(O k)), W the
   whitened power averaged over the axle's channels. The logarithm lets many orders outvote a
   single strong line (a single line at nu is matched by k = nu / O for many O; only the true k
   lines up the whole comb), which is also what keeps a polygon's order from being read as the
   neighbouring order at a k off by 1/O.
5. **Phase tracking.** From the best k, the window is cut into revolutions of the current
   angle theta = k phi_p + Phi g u^2 (u = phi_p / Phi - 1/2, Phi the window's phi_p span; g the
   rate's change over the window beyond the speed signal's), the complex coefficient of each
   strong order in each revolution is taken, and the unwrapped phase is fitted (weighted least
   squares, one intercept per order) by O (e1 u + e2 u^2): k += e1 / Phi, g += e2 / Phi. Two or
   three passes converge; the fit's covariance gives the uncertainty of k.
6. **Lock.** The rotation counts as found when the synchronous means of two tracked orders at
   the final angle stand ``min_lock_db`` above their noise (the per-segment scatter divided by
   the segments), or one stands 10 dB more (the comb's peak is the best of a thousand
   candidate rates: one order just over the threshold is what noise gives now and then);
   otherwise it is unknown (``locked`` False): no effective radius is reported, and the caller
   decides what to do with the window.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt
from scipy.interpolate import make_smoothing_spline

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, integer, positive_float
from polywear_ros.programs.monitoring.estimate import angle_domain_resample

__all__ = [
    "MIN_SEARCH_TURNS",
    "RotationFit",
    "RotationMemory",
    "RotationSearch",
    "TrackSpeed",
    "prior_angle",
    "warm_start",
]

MIN_SEARCH_TURNS = 12
"""Fewest prior revolutions the search accepts. Why: the lines of a wrong comb k O / (O + 1)
lie within 0.05 orders of a 20th-order polygon's neighbours, which a window of n turns resolves
only for n well above 1 / 0.05 / 2; with 8 turns the search locked wrong orders and read radii
up to 6 % off (bench/bench_rotation.py), with 16 within 0.02 %."""

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

_TWO_PI = 2.0 * math.pi
_SPLINE_MIN_POINTS = 8  # speed values for the smoothing spline (else a polynomial)
_SPEED_SMOOTHING_HZ = 0.5  # the speed signal's smoothing bandwidth (a train's speed changes slower)
_PAD = 4  # zero padding of the prior-order spectrum
_SEARCH_M = 128  # angle-domain points per prior revolution for the search (orders <= 45)
_STEP_FRACTION = 0.5  # candidate step: half a padded bin at the highest order
_STRONG_DB = 10.0  # whitened level of an order used for phase tracking
_MAX_TRACKED = 12  # strongest orders tracked
_PASSES = 4  # phase-tracking passes (converges in 2-3)
_NOTCH_ORDERS = 0.15  # half width of a kept-out track line, prior orders
_FOREIGN_MARGIN = 10.0  # a line 10 dB stronger on another axle's channels is that axle's
_LOOK_ELSEWHERE_DB = 10.0  # extra SNR a rotation resting on a single order needs
_MIN_REVOLUTION_SNR = 4.0  # per-segment SNR of a tracked order: phase noise 0.35 rad
_SIDEBAND_PARENT = 100.0  # whitened power (20 dB) of a line whose sidebands are masked


@dataclass(frozen=True)
class TrackSpeed:
    """The vehicle speed read from the sleeper-passing line (module docstring, step 3).

    Attributes:
        found: The line stands out on most channels.
        scale: c_v = V_true / V_signal (1.0 when not found).
        scale_std: 1-sigma of ``scale`` (from the line's phase fit); NaN when not found.
        line_order: The line's prior order nu_sl (NaN when not found).
        level_db: The line's whitened level on the summed power, dB.
        reason: Why not found ("" when found).
    """

    found: bool
    scale: float
    scale_std: float
    line_order: float
    level_db: float
    reason: str = ""


@dataclass(frozen=True)
class RotationFit:
    """One axle's rotation over one window.

    Attributes:
        locked: A wheel-locked rotation was found (else every other field but ``reason`` and
            ``angle_rad`` is NaN and ``angle_rad`` is the prior angle).
        angle_rad: Rolling angle at the window's samples, rad, 0 at the first, shape ``(n,)``.
        rate_scale: k, the mean angle rate over the prior's (speed signal / nominal radius).
        rate_scale_std: 1-sigma of k.
        rate_change: Relative change of the rotation rate over the window that the speed
            signal does not show (2 g / k).
        lock_db: SNR of the strongest order's synchronous mean at the found angle, dB.
        orders_used: Orders the phase tracking used.
        reason: Why not locked ("" when locked).
        warm_started: The lock came from the phase tracking started at the previous lock
            (:meth:`RotationSearch.axle`'s ``start``), not from the comb search.
    """

    locked: bool
    angle_rad: FloatArray
    rate_scale: float
    rate_scale_std: float
    rate_change: float
    lock_db: float
    orders_used: tuple[int, ...]
    reason: str = ""
    warm_started: bool = False


@dataclass(frozen=True)
class RotationMemory:
    """An axle's last lock, from which the next window's phase tracking may start.

    Attributes:
        rate_scale: Its k.
        orders: Its tracked orders.
        start_time_s: Its window's first sample time, s.
        warm_windows: Windows locked from a previous lock since the last full search.
        speed_mps: Its window's mean speed signal, m/s.
    """

    rate_scale: float
    orders: tuple[int, ...]
    start_time_s: float
    warm_windows: int
    speed_mps: float


def warm_start(
    last: RotationMemory | None,
    start_time_s: float,
    duration_s: float,
    speed_mps: float,
    *,
    full_search_every: int,
    speed_change: float,
) -> tuple[float, tuple[int, ...]] | None:
    """The ``start`` of :meth:`RotationSearch.axle` for a window, or None for a full search.

    The phase tracking starts from the last lock when its window overlaps this one (it began
    at most ``duration_s`` before), fewer than ``full_search_every - 1`` windows were locked
    that way since the last full search (so every ``full_search_every``-th window is searched
    in full: a wrong lock that passes the lock tests lasts at most that many windows), and
    the mean speed moved by at most ``speed_change`` (relative) since.

    Args:
        last: The axle's last lock, or None.
        start_time_s: This window's first sample time, s.
        duration_s: This window's duration, s.
        speed_mps: This window's mean speed signal, m/s.
        full_search_every: Windows per full search (>= 1; 1: always in full).
        speed_change: Relative speed change that asks for a full search (> 0).

    Returns:
        ``(rate scale, orders)`` or None.

    Raises:
        InputError: ``full_search_every`` < 1 or ``speed_change`` <= 0.
    """
    every = integer("full_search_every", full_search_every, minimum=1)
    change = positive_float("speed_change", speed_change)
    if last is None or not last.orders:
        return None
    if not 0.0 <= start_time_s - last.start_time_s <= duration_s:
        return None  # the windows do not overlap
    if last.warm_windows + 1 >= every:
        return None  # the full search's turn
    if not (last.speed_mps > 0.0 and abs(speed_mps / last.speed_mps - 1.0) <= change):
        return None
    return last.rate_scale, last.orders


def prior_angle(
    time_s: npt.ArrayLike,
    speed_mps: npt.ArrayLike,
    speed_time_s: npt.ArrayLike,
    radius_m: float,
    *,
    distance_m: float | None = None,
) -> tuple[FloatArray, FloatArray]:
    """Prior rolling angle from a smoothed speed signal (module docstring, step 1).

    The speed values are fitted by a least-squares polynomial in time of degree
    ``min(2, n_values - 1)`` (numpy ``Polynomial.fit``, centred and scaled) and integrated
    exactly: phi_p(t) = int_{t_0}^{t} V_s / r dt.

    Args:
        time_s: Sample times, s, shape ``(n,)``, increasing.
        speed_mps: Speed values, m/s (> 0), shape ``(m,)``.
        speed_time_s: Their times, s, shape ``(m,)``.
        radius_m: Nominal rolling radius, m.
        distance_m: The speed signal's own distance over ``time_s`` (the block speeds times
            the block durations), m: the prior angle is scaled to it, so that its total is the
            signal's distance exactly (a smoothing curve's integral differs from the mean of
            the values, most at the window's ends); None: the smoothed curve's integral.

    Returns:
        ``(phi_p, speed_smooth)``: the prior angle at ``time_s`` (rad, 0 at the first sample)
        and the smoothed speed at ``time_s`` (m/s).

    Raises:
        InputError: Mismatched shapes, non-finite values, a speed <= 0 after smoothing.
    """
    t = finite_vector("time_s", time_s, min_size=2)
    v = finite_vector("speed_mps", speed_mps, min_size=1)
    ts = finite_vector("speed_time_s", speed_time_s, min_size=1)
    if ts.shape != v.shape:
        raise InputError("speed_time_s", f"shape {ts.shape}", f"the shape of speed_mps {v.shape}")
    r = positive_float("radius_m", radius_m)
    if v.size >= _SPLINE_MIN_POINTS and np.all(np.diff(ts) > 0.0):
        # a cubic smoothing spline (scipy make_smoothing_spline): it follows the kink where a
        # brake or a ramp starts, which a polynomial over the window rounds off. Its penalty
        # lam = dt / (2 pi f_c)^4 puts the -6 dB point of the smoothing at f_c (the spline's
        # equivalent low-pass for values dt apart): a train's speed does not change faster,
        # and a fixed lam costs one banded solve where a cross-validated one cost twenty.
        dt = float(np.mean(np.diff(ts)))
        spline = make_smoothing_spline(ts, v, lam=dt / (2.0 * math.pi * _SPEED_SMOOTHING_HZ) ** 4)
        integral = spline.antiderivative()
        smooth = spline(t)
        phi = (integral(t) - integral(t[0])) / r
    else:
        degree = min(2, v.size - 1)
        if degree == 0 or np.ptp(ts) <= 0.0:
            poly = np.polynomial.Polynomial([float(v.mean())])
        else:
            poly = np.polynomial.Polynomial.fit(ts, v, degree).convert()
        smooth = poly(t)
        integral_p = poly.integ()
        phi = (integral_p(t) - integral_p(t[0])) / r
    if np.any(smooth <= 0.0):
        raise InputError("speed_mps", "a smoothed speed <= 0 in the window", "speeds > 0 m/s")
    if distance_m is not None:
        d = positive_float("distance_m", distance_m)
        if phi[-1] > 0.0:
            phi = phi * (d / radius_m / float(phi[-1]))
    return np.asarray(phi, dtype=np.float64), np.asarray(smooth, dtype=np.float64)


# --------------------------------------------------------------------------------------------
# prior-order spectrum
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _PriorSpectrum:
    angle_signal: FloatArray  # (n_ch, n_rev * M) on the phi_p grid
    grid_rad: FloatArray  # phi_p of the grid points (from the window's start)
    whitened: FloatArray  # (n_ch, n_bins) power over its running median
    bins_per_order: int  # padded bins per prior order
    n_rev: int
    power: FloatArray | None = None  # (n_ch, n_bins) the power itself, (m/s^2)^2


def _prior_spectrum(acc: FloatArray, phi_p: FloatArray, max_nu: float) -> _PriorSpectrum:
    m = _SEARCH_M
    ang = angle_domain_resample(acc, phi_p, m)
    n = ang.shape[-1]
    n_rev = n // m
    q0 = math.ceil(phi_p[0] / _TWO_PI)
    grid = _TWO_PI * (q0 + (np.arange(n, dtype=np.float64) + 0.5) / m)
    win = np.hanning(n)
    spec = np.fft.rfft(ang * win, n=_PAD * n, axis=-1)
    per_order = _PAD * n_rev
    n_bins = min(spec.shape[-1], math.ceil(max_nu + 2) * per_order)
    power = np.abs(spec[..., :n_bins]) ** 2
    # running median in one-order blocks, interpolated in log between block centres
    nb = n_bins // per_order
    blocks = np.median(power[..., : nb * per_order].reshape(*power.shape[:-1], nb, per_order), -1)
    centres = (np.arange(nb, dtype=np.float64) + 0.5) * per_order
    where = np.arange(n_bins, dtype=np.float64)
    logs = np.log(np.maximum(blocks, 1e-300))
    background = np.exp(np.stack([np.interp(where, centres, row) for row in logs]))
    whitened = power / np.maximum(background, 1e-300)
    return _PriorSpectrum(ang, grid, whitened, per_order, n_rev, power)


def _at(whitened: FloatArray, nu: FloatArray, per_order: int) -> FloatArray:
    """Whitened power at prior orders ``nu`` (max of the two nearest bins), last axis of nu."""
    j = nu * per_order
    lo = np.clip(np.floor(j).astype(np.int64), 0, whitened.shape[-1] - 1)
    hi = np.clip(lo + 1, 0, whitened.shape[-1] - 1)
    return np.maximum(whitened[..., lo], whitened[..., hi])


# --------------------------------------------------------------------------------------------
# phase tracking
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class _Tracked:
    """Result of :func:`_track`: theta(u) = span (k (u + 1/2) + g u^2 + h u^3)."""

    k: float
    g: float
    h: float
    mean_rate: float  # total angle / span = k + h / 4 (u from -1/2 to 1/2)
    mean_rate_std: float
    lock_db: float
    order_snr_db: FloatArray  # per order (the best channel), at the last pass

    def theta(self, span: float, u: FloatArray) -> FloatArray:
        """The angle at ``u``, rad (:func:`_cubic_angle`)."""
        return _cubic_angle(np.ascontiguousarray(u, dtype=np.float64), span, self.k, self.g, self.h)


@numba.njit(cache=True)
def _cubic_angle(u: FloatArray, span: float, k: float, g: float, h: float) -> FloatArray:
    """The angle theta = span (k (u + 1/2) + g u^2 + h u^3) at every u, rad (numba).

    u^3 as u u u (numpy's power calls ``pow``, which was a third of the phase tracking's time
    at the window's samples): the same angle to the last bit or two.
    """
    out = np.empty(u.size)
    for j in range(u.size):
        x = u[j]
        x2 = x * x
        out[j] = span * (k * (x + 0.5) + g * x2 + h * (x2 * x))
    return out


@numba.njit(cache=True)
def _segments_of(  # noqa: PLR0917 - a numba kernel's flat signature
    signal: FloatArray,
    rel: FloatArray,
    weight: FloatArray,
    lo: npt.NDArray[np.int64],
    hi: npt.NDArray[np.int64],
    starts: FloatArray,
    orders: npt.NDArray[np.int64],
    length: float,
) -> ComplexArray:
    """Hann-segment coefficients of every channel and order, shape ``(n_seg, n_ch * n_o)`` (numba).

    For each segment s, the sum over its samples of x w taper exp(-i O theta) divided by half
    the taper's weighted sum, where ``weight`` is dtheta per sample and the taper is
    sin^2(pi (theta - start) / length): a sinusoid A sin(O theta + p) gives A exp(i (p - pi/2)).
    Column ``c * n_o + i`` is channel c, order ``orders[i]`` (integer orders, in any order).
    exp(-i O theta) is advanced for all samples at once, one order after the other (repeated
    products, one sin/cos pair per sample), in loops that vectorize. The plain numpy reference
    is in test/test_monitoring_rotation.py.
    """
    n_ch = signal.shape[0]
    n_seg = lo.size
    n_o = orders.size
    first = lo[0]
    last = hi[n_seg - 1]
    n = last - first
    max_o = 0
    for o in orders:
        max_o = max(max_o, o)
    base_re = np.empty(n)
    base_im = np.empty(n)
    for j in range(n):
        base_re[j] = math.cos(rel[first + j])
        base_im[j] = -math.sin(rel[first + j])
    xw = np.empty((n_ch, n))
    for c in range(n_ch):
        for j in range(n):
            xw[c, j] = signal[c, first + j] * weight[first + j]
    # Hann taper of each segment over its samples, and the segments' norms
    taper = np.zeros((n_seg, n))
    norm = np.zeros(n_seg)
    for s in range(n_seg):
        acc = 0.0
        for j in range(lo[s], hi[s]):
            t = math.sin(math.pi * ((rel[j] - starts[s]) / length)) ** 2
            taper[s, j - first] = t
            acc += t * weight[j]
        norm[s] = acc
    cur_re = np.ones(n)
    cur_im = np.zeros(n)
    out = np.zeros((n_seg, n_ch * n_o), dtype=np.complex128)
    for o in range(1, max_o + 1):
        for j in range(n):
            re = cur_re[j] * base_re[j] - cur_im[j] * base_im[j]
            cur_im[j] = cur_re[j] * base_im[j] + cur_im[j] * base_re[j]
            cur_re[j] = re
        for i in range(n_o):
            if orders[i] != o:
                continue
            for s in range(n_seg):
                scale = 0.5 * norm[s] if norm[s] > 0.0 else 1.0
                for c in range(n_ch):
                    sr = 0.0
                    si = 0.0
                    for j in range(lo[s] - first, hi[s] - first):
                        tx = taper[s, j] * xw[c, j]
                        sr += tx * cur_re[j]
                        si += tx * cur_im[j]
                    out[s, c * n_o + i] = complex(sr / scale, si / scale)
    return out


@numba.njit(cache=True)
def _track_kernel(  # noqa: PLR0917 - one numba kernel, flat
    signal: FloatArray,
    u_grid: FloatArray,
    span: float,
    k: float,
    orders: npt.NDArray[np.int64],
    first_weights: FloatArray,
    segment_turns: float,
) -> tuple[FloatArray, FloatArray, float, FloatArray]:
    """All passes of the phase tracking of :func:`_track` in one kernel (numba).

    Per pass: the angle theta(u) on the grid, the Hann segments of ``segment_turns`` turns
    half a segment apart (:func:`_segments_of`), the
    coherence of every (channel, order) series, the unwrapped phases (``numpy.unwrap``'s
    rule) and the weighted least-squares fit of O (e1 u + e2 u^2 + e3 u^3) with one intercept
    per series (LAPACK ``lstsq`` and ``pinv``, as the numpy version). The plain numpy version is
    the reference of test/test_monitoring_track_kernel.py.

    Returns:
        ``(k g h, covariance (3, 3) of their steps, lock_db, order_snr_db)``.
    """
    n_ch, n = signal.shape
    n_o = orders.size
    n_col = n_ch * n_o
    coef_shape = np.array([k, 0.0, 0.0])
    cov = np.full((3, 3), np.inf)
    lock_db = -np.inf
    order_snr_db = np.full(n_o, -np.inf)
    length = _TWO_PI * segment_turns
    hop = 0.5 * length
    max_o = 0
    for o in orders:
        max_o = max(max_o, o)
    rel = np.empty(n)
    weight = np.empty(n)
    for n_pass in range(_PASSES):
        for j in range(n):
            uu = u_grid[j]
            rel[j] = span * (
                coef_shape[0] * (uu + 0.5) + coef_shape[1] * uu**2 + coef_shape[2] * uu**3
            )
        first_theta = rel[0]
        for j in range(n):
            rel[j] -= first_theta
        span_theta = rel[n - 1]
        n_seg = math.floor((span_theta - length) / hop) + 1
        if n_seg < 6:
            break
        # np.gradient
        weight[0] = rel[1] - rel[0]
        weight[n - 1] = rel[n - 1] - rel[n - 2]
        for j in range(1, n - 1):
            weight[j] = (rel[j + 1] - rel[j - 1]) / 2.0
        starts = hop * np.arange(n_seg).astype(np.float64)
        lo = np.searchsorted(rel, starts)
        hi = np.searchsorted(rel, starts + length)
        coef = _segments_of(signal, rel, weight, lo, hi, starts, orders, length)
        u = (starts + hop) / span_theta - 0.5
        # coherence of every (channel, order) series
        mean = np.zeros(n_col, dtype=np.complex128)
        for s in range(n_seg):
            for col in range(n_col):
                mean[col] += coef[s, col]
        mean /= n_seg
        var = np.zeros(n_col)
        for s in range(n_seg):
            for col in range(n_col):
                var[col] += abs(coef[s, col] - mean[col]) ** 2
        var /= n_seg - 1
        snr = np.empty(n_col)
        rev_snr = np.empty(n_col)
        for col in range(n_col):
            m2 = abs(mean[col]) ** 2
            snr[col] = m2 / max(1.5 * var[col] / n_seg, 1e-300)
            rev_snr[col] = m2 / max(var[col], 1e-300)
        lock_db = 10.0 * math.log10(max(snr.max(), 1e-30))
        for i in range(n_o):
            best = -np.inf
            for c in range(n_ch):
                best = max(best, 10.0 * math.log10(max(snr[c * n_o + i], 1e-30)))
            order_snr_db[i] = best
        use = np.empty(n_col, dtype=np.bool_)
        w_all = np.empty(n_col)
        for col in range(n_col):
            if n_pass == 0:
                w_all[col] = first_weights[col % n_o]
                use[col] = True
            else:
                w_all[col] = 2.0 * rev_snr[col]
                use[col] = rev_snr[col] >= _MIN_REVOLUTION_SNR
        cols = np.nonzero(use)[0]
        n_use = cols.size
        if n_use == 0:
            break
        # unwrapped phases against the mean, each series less its own mean (the intercept)
        ph = np.empty((n_seg, n_use))
        for jj in range(n_use):
            col = cols[jj]
            z = mean[col].conjugate()
            prev = 0.0
            correction = 0.0
            for s in range(n_seg):
                zc = coef[s, col] * z
                value = math.atan2(zc.imag, zc.real)
                if s > 0:
                    dd = value - prev
                    ddmod = (dd + math.pi) % _TWO_PI - math.pi
                    if ddmod == -math.pi and dd > 0.0:
                        ddmod = math.pi
                    if abs(dd) >= math.pi:
                        correction += ddmod - dd
                prev = value
                ph[s, jj] = value + correction
            ph[:, jj] -= np.mean(ph[:, jj])
        n_rows = n_seg * n_use
        design = np.empty((n_rows, 3))
        rhs = np.empty(n_rows)
        u_mean = np.array([np.mean(u), np.mean(u**2), np.mean(u**3)])
        for s in range(n_seg):
            for jj in range(n_use):
                col = cols[jj]
                o = float(orders[col % n_o])
                sw = math.sqrt(w_all[col])
                row = s * n_use + jj
                design[row, 0] = o * (u[s] - u_mean[0]) * sw
                design[row, 1] = o * (u[s] ** 2 - u_mean[1]) * sw
                design[row, 2] = o * (u[s] ** 3 - u_mean[2]) * sw
                rhs[row] = ph[s, jj] * sw
        sol = np.linalg.lstsq(design, rhs, rcond=np.finfo(np.float64).eps * max(n_rows, 3))[0]
        resid = rhs - design @ sol
        dof = max(1, n_rows - 3 - n_use)
        chi2 = (resid @ resid) / dof
        cov = np.linalg.pinv(design.T @ design) * max(chi2, 1.0) / span**2
        step = sol / span
        coef_shape = coef_shape + step
        converged = n_pass > 0
        for p in range(3):
            if not abs(step[p]) < 0.3 * math.sqrt(max(cov[p, p], 0.0)):
                converged = False
        if converged:
            break
    return coef_shape, cov, lock_db, order_snr_db


def _track(  # noqa: PLR0917 - private, positional like the kernels
    spec: _PriorSpectrum,
    phi_grid: FloatArray,
    k: float,
    orders: FloatArray,
    first_weights: FloatArray,
    segment_turns: float = 2.0,
) -> _Tracked:
    """Phase tracking passes (module docstring, step 5; kernel :func:`_track_kernel`).

    The angle model is theta(u) = span (k (u + 1/2) + g u^2 + h u^3) with u = phi_p / span -
    1/2: the linear term is the rate, the quadratic one a rate change over the window, the
    cubic one what the prior's shape gets wrong (the speed signal's polynomial fits its
    noise: without the cubic term a braking window's mean rate was off by up to 1e-3). The
    reported mean rate is the total angle over the span, k + h / 4.

    Each pass cuts the window into Hann segments of ``segment_turns`` turns of the current
    theta (:func:`_segments_of`), takes every (channel, order) series'
    coefficients, unwraps their phases and fits them (weighted least squares, one intercept
    per series: the two wheels of an axle need not be in phase) by O (e1 u + e2 u^2 + e3 u^3).
    Segments half a segment apart share half their samples: the variance of the mean is about
    1.5x that of independent segments (Hann, 50 % overlap). The first pass weights the orders
    by ``first_weights`` (their whitened level at the comb's peak: k may still be off by a bin
    there, which drifts a high order's phase by a radian or two over the window and hides its
    coherence); later passes by each series' per-segment phase SNR (|mean|^2 / var; phase
    variance ~ 1 / (2 SNR)), leaving out those under _MIN_REVOLUTION_SNR. Converged: the last
    step is within a third of a sigma (the next pass would only re-read the same phases).

    Returns:
        :class:`_Tracked` (``mean_rate_std`` inf when no pass could fit).
    """
    span = float(phi_grid[-1] - phi_grid[0])
    u_grid = (phi_grid - phi_grid[0]) / span - 0.5
    coef_shape, cov, lock_db, order_snr_db = _track_kernel(
        np.ascontiguousarray(spec.angle_signal, dtype=np.float64),
        np.ascontiguousarray(u_grid, dtype=np.float64),
        span,
        float(k),
        np.ascontiguousarray(np.rint(np.asarray(orders, dtype=np.float64)).astype(np.int64)),
        np.ascontiguousarray(first_weights, dtype=np.float64),
        float(segment_turns),
    )
    k_, g_, h_ = (float(x) for x in coef_shape)
    # the mean rate k + h / 4 and its variance through the covariance
    j = np.array([1.0, 0.0, 0.25])
    var_mean = float(j @ cov @ j) if np.all(np.isfinite(cov)) else math.inf
    return _Tracked(
        k_, g_, h_, k_ + h_ / 4.0, math.sqrt(max(var_mean, 0.0)), float(lock_db), order_snr_db
    )


@numba.njit(cache=True)
def _comb_peak(  # noqa: PLR0917 - a numba kernel's flat signature
    log_whitened: FloatArray,
    ks: FloatArray,
    max_order: int,
    per_order: int,
    lines: FloatArray,
    log_notched: float,
) -> int:
    """Index of the best k of the comb score S(k) = sum_O log(1 + W(O k)) (numba).

    The numpy form (test/test_monitoring_warm_start.py's reference): ``nu = ks[:, None] *
    orders``, ``vals = where(_notch(nu, lines), 1, _at(W, nu, per))``, ``argmax(log1p(vals)
    .sum(axis=1))``. Here ``log_whitened`` is log1p(W) per bin (log1p is increasing, so the
    larger of two bins' logs is the log of the larger: 3 000 logarithms instead of 28 000),
    ``log_notched`` log1p(1) for a notched order, and the row sum is in numpy's pairwise
    order (eight partial sums for 8-128 terms), so that the scores are numpy's and the first
    maximum is the same. One pass over (k, O) instead of six arrays of 700 x 40.
    """
    n_bins = log_whitened.size
    n_k = ks.size
    terms = np.empty(max_order)
    best = 0
    best_score = -np.inf
    for i in range(n_k):
        for o in range(max_order):
            nu = ks[i] * float(o + 1)
            notched = False
            for line in lines:
                h = max(np.rint(nu / line), 1.0)
                if abs(nu - h * line) <= _NOTCH_ORDERS:
                    notched = True
            if notched:
                terms[o] = log_notched
            else:
                lo = min(max(math.floor(nu * per_order), 0), n_bins - 1)
                hi = min(max(lo + 1, 0), n_bins - 1)
                terms[o] = max(log_whitened[lo], log_whitened[hi])
        score = _pairwise_sum(terms)
        if score > best_score:
            best_score = score
            best = i
    return best


@numba.njit(cache=True)
def _pairwise_sum(x: FloatArray) -> float:
    """Sum of ``x`` in numpy's order for up to 128 terms (``pairwise_sum`` of umath)."""
    n = x.size
    if n < 8:
        res = 0.0
        for i in range(n):
            res += x[i]
        return res
    r = np.empty(8)
    for j in range(8):
        r[j] = x[j]
    i = 8
    while i < n - (n % 8):
        for j in range(8):
            r[j] += x[i + j]
        i += 8
    res = (r[0] + r[1]) + (r[2] + r[3]) + ((r[4] + r[5]) + (r[6] + r[7]))
    while i < n:
        res += x[i]
        i += 1
    return res


def _notch(nu: FloatArray, lines: tuple[float, ...]) -> npt.NDArray[np.bool_]:
    """True where a prior order lies within _NOTCH_ORDERS of a kept-out line's harmonic."""
    out = np.zeros(nu.shape, dtype=np.bool_)
    for line in lines:
        if not (math.isfinite(line) and line > 0):
            continue
        h = np.maximum(np.rint(nu / line), 1.0)
        out |= np.abs(nu - h * line) <= _NOTCH_ORDERS
    return out


def _mask_sidebands(
    whitened: FloatArray, per_order: int, track_lines: tuple[float, ...]
) -> FloatArray:
    """Set the sidebands of strong lines at +-1, +-2 track-line orders to the background.

    Why: the sleeper-passing stiffness modulates the wheel-rail force, so every strong wheel
    order O also shows at O +- h nu_sl (measured on the locomotive model: a 0.22 mm polygon's
    orders 18 and 19 had sidebands 12-17 dB under them at 18 - 6.55 and 19 - 6.55). Such lines
    are not on the wheel's comb, but a wrong comb k' = k O / (O + 1) can pick enough of them
    to outscore the true one. A bin near a strong line's sideband position that is at least
    6 dB under that line is treated as background.
    """
    lines = [x for x in track_lines if math.isfinite(x) and x > 0.0]
    if not lines:
        return whitened
    w = whitened
    inner = w[1:-1]
    peaks = np.flatnonzero((inner > _SIDEBAND_PARENT) & (inner >= w[:-2]) & (inner >= w[2:])) + 1
    if peaks.size == 0:
        return w
    out = w.copy()
    half = max(1, round(_NOTCH_ORDERS * per_order))
    offsets = np.arange(-half, half + 1)
    # every (line, harmonic, side) at once: each sets bins to the background, in any order
    shifts = np.array(
        [sign * h * line * per_order for line in lines for h in (1, 2) for sign in (-1.0, 1.0)]
    )
    centre = np.rint(peaks[None, :] + shifts[:, None]).astype(np.int64)  # (shift, peak)
    idx = centre[:, :, None] + offsets[None, None, :]
    ok = (idx >= 0) & (idx < w.size)
    parent = w[peaks][None, :, None]
    idx_c = np.clip(idx, 0, w.size - 1)
    weaker = ok & (w[idx_c] * 4.0 < parent)
    out[idx_c[weaker]] = 1.0
    return out


class RotationSearch:
    """The rotation search of one window: one prior-order spectrum for all its channels.

    Build it once per window (the resampling and the spectrum are the costly part), then ask
    for the track speed (:meth:`track_speed`) and each axle's rotation (:meth:`axle`).

    Args:
        acceleration_mps2: Every axle-box channel of the window, shape ``(n_ch, n)``, m/s^2,
            uniformly sampled, finite.
        prior_angle_rad: phi_p at the samples, rad (:func:`prior_angle`), increasing.
        max_order: Highest wheel order of the comb (>= 1).
        tolerance: Relative search band of k around 1 (> 0, < 0.5).

    Raises:
        InputError: Bad shapes or values, or a window under :data:`MIN_SEARCH_TURNS` prior
            revolutions.
    """

    def __init__(
        self,
        acceleration_mps2: npt.ArrayLike,
        prior_angle_rad: npt.ArrayLike,
        *,
        max_order: int = 40,
        tolerance: float = 0.07,
    ) -> None:
        acc = np.atleast_2d(np.asarray(acceleration_mps2, dtype=np.float64))
        phi = finite_vector("prior_angle_rad", prior_angle_rad, min_size=8)
        if acc.ndim != 2 or acc.shape[-1] != phi.size:
            raise InputError("acceleration_mps2", f"shape {acc.shape}", f"(n_channels, {phi.size})")
        self.tolerance = positive_float("tolerance", tolerance)
        if self.tolerance >= 0.5:
            raise InputError("tolerance", tolerance, "a relative band < 0.5")
        self.max_order = integer("max_order", max_order, minimum=1)
        self.prior = phi - phi[0]
        if self.prior[-1] < MIN_SEARCH_TURNS * _TWO_PI:
            raise InputError(
                "prior_angle_rad",
                f"a window of {self.prior[-1] / _TWO_PI:.1f} prior revolutions",
                f"at least {MIN_SEARCH_TURNS} revolutions (the comb cannot tell an order from "
                "its neighbour in fewer)",
            )
        self._phi0 = float(phi[0])
        self._nu_max = self.max_order * (1.0 + self.tolerance)
        self.spectrum = _prior_spectrum(acc, phi, self._nu_max)
        self._grid = self.spectrum.grid_rad - self.spectrum.grid_rad[0]
        self._mean_powers: dict[tuple[int, ...], FloatArray] = {}

    def _mean_power(self, power: FloatArray, channels: npt.NDArray[np.int64]) -> FloatArray:
        """The power averaged over ``channels``, (m/s^2)^2, once per channel set.

        Every axle's search needs every other axle's (a vehicle of 13 axles: 13, not 169).
        """
        key = tuple(int(c) for c in channels)
        found = self._mean_powers.get(key)
        if found is None:
            found = power[channels].mean(axis=0)
            self._mean_powers[key] = found
        return found

    def track_speed(
        self,
        radius_m: float,
        sleeper_spacing_m: float,
        *,
        channels: npt.ArrayLike | None = None,
        speed_tolerance: float = 0.03,
        min_lock_db: float = 10.0,
    ) -> TrackSpeed:
        """The speed signal's error from the sleeper-passing line (module docstring, step 3).

        Args:
            radius_m: The nominal radius the prior angle was built with, m.
            sleeper_spacing_m: Sleeper spacing a, m (> 0).
            channels: Channel indices to look on (default all).
            speed_tolerance: Relative band searched around the speed signal's line (> 0).
            min_lock_db: Level the line needs over the background on a channel, dB.

        Returns:
            :class:`TrackSpeed`.

        Raises:
            InputError: A bad radius, spacing or tolerance.
        """
        a = positive_float("sleeper_spacing_m", sleeper_spacing_m)
        r = positive_float("radius_m", radius_m)
        tol = positive_float("speed_tolerance", speed_tolerance)
        spec = self.spectrum
        idx = (
            np.arange(spec.whitened.shape[0])
            if channels is None
            else np.asarray(channels, dtype=np.int64)
        )
        nu0 = _TWO_PI * r / a
        lo, hi = nu0 * (1.0 - tol), nu0 * (1.0 + tol)
        per = spec.bins_per_order
        j_lo, j_hi = math.floor(lo * per), math.ceil(hi * per)
        if j_hi >= spec.whitened.shape[-1]:
            return TrackSpeed(
                False, 1.0, math.nan, math.nan, -math.inf, "sleeper line above the searched orders"
            )
        band = spec.whitened[idx, j_lo : j_hi + 1]
        total = band.mean(axis=0)
        j = int(np.argmax(total)) + j_lo
        level_db = 10.0 * math.log10(max(float(total[j - j_lo]), 1e-30))
        per_channel_db = 10.0 * np.log10(np.maximum(spec.whitened[idx, j], 1e-30))
        share = float(np.mean(per_channel_db >= min_lock_db))
        if share < 0.5:
            return TrackSpeed(
                False,
                1.0,
                math.nan,
                math.nan,
                level_db,
                f"no sleeper-passing line: the strongest line near {nu0:.3f} prior orders "
                f"stands {min_lock_db:g} dB out on {share * 100:.0f} % of the channels",
            )
        nu = j / per
        # the line as order 1 of a "rotation" at the rate nu
        sub = _PriorSpectrum(
            spec.angle_signal[idx], spec.grid_rad, spec.whitened[idx], per, spec.n_rev
        )
        # segments of two wheel revolutions (2 nu sleeper periods), as for the wheel orders
        tracked = _track(sub, self._grid, nu, np.ones(1), np.ones(1), segment_turns=2.0 * nu)
        k, k_std, lock_db = tracked.mean_rate, tracked.mean_rate_std, tracked.lock_db
        if not (math.isfinite(k) and math.isfinite(k_std) and lock_db >= min_lock_db):
            return TrackSpeed(
                False, 1.0, math.nan, math.nan, level_db, "sleeper line not trackable"
            )
        if abs(k / nu - 1.0) > 2.0 / (per * nu):
            return TrackSpeed(
                False, 1.0, math.nan, math.nan, level_db, "sleeper line tracking diverged"
            )
        return TrackSpeed(True, k / nu0, k_std / nu0, k, level_db)

    def axle(
        self,
        channels: npt.ArrayLike,
        *,
        track_lines: tuple[float, ...] = (),
        min_lock_db: float = 10.0,
        other_axles: tuple[npt.ArrayLike, ...] = (),
        start: tuple[float, tuple[int, ...]] | None = None,
    ) -> RotationFit:
        """One axle's rotation from its channels (module docstring, steps 4-6).

        With ``start`` (the rate scale and the orders of this axle's previous lock) the comb
        phase tracking starts there (the start's orders, fewer passes than from the comb's
        grid); when that fails any lock test (the full search's: phase-coherent, two orders
        over ``min_lock_db`` or one 10 dB more, the angle increasing; and the tracked rate
        within the main lobe of the start's highest order of both the start and the comb's
        peak in this window), the full search runs and decides. Why: from one window to the
        next the rate scale moves only by the speed signal's noise (a few 1e-4), and the
        tracking from the comb's grid takes more passes; the comb itself (0.7 ms) is still
        evaluated, because a start on the wrong comb k O / (O + 1) with every order read one
        higher tracks a strong line coherently and passes every other test (measured:
        test/test_monitoring_warm_start.py). The start's orders are kept, so a new strong
        order is tracked only after a full search: the caller searches in full every few
        windows (the monitor's ``rotation_full_search_every``).

        Lines that stand 10 dB higher on another axle's channels than on this axle's are that
        axle's wheels seen through the bogie frame, not this axle's: they are set to the
        background before the comb search. Why: a polygonal axle's orders reach the other axle
        of its bogie well above a healthy wheel's own orders (measured on the locomotive model:
        a healthy axle locked onto its bogie neighbour's 0.24 mm polygon, 0.2 % away in rate,
        without this); a wheel's own orders are strongest in its own axle box. The margin keeps
        a line that two axles of one wheel size both have (the same order, amplitudes a few dB
        apart) on both.

        Args:
            channels: Indices of the axle's channels (both wheels' axle boxes).
            track_lines: Prior orders of lines that are not the wheel's (the sleeper-passing
                line of :meth:`track_speed`); they and their harmonics are left out.
            min_lock_db: SNR the strongest order's synchronous mean needs, dB.
            other_axles: The channel indices of each other axle of the vehicle.
            start: ``(rate scale, orders)`` of this axle's previous lock, or None.

        Returns:
            :class:`RotationFit`.
        """
        spec = self.spectrum
        idx = np.atleast_1d(np.asarray(channels, dtype=np.int64))
        prior = self.prior

        def unknown(reason: str) -> RotationFit:
            return RotationFit(
                False,
                readonly_array(prior, None),
                math.nan,
                math.nan,
                math.nan,
                math.nan,
                (),
                reason,
            )

        per = spec.bins_per_order
        tol = self.tolerance
        w = spec.whitened[idx].mean(axis=0)  # the axle's channels count alike
        if other_axles and spec.power is not None:
            # the power itself (m/s^2)^2, not the whitened level: each channel is whitened
            # by its own background, which a polygon raises
            own = self._mean_power(spec.power, idx)
            elsewhere = np.max(
                [self._mean_power(spec.power, np.atleast_1d(np.asarray(o, dtype=np.int64)))
                 for o in other_axles],
                axis=0,
            )  # fmt: skip
            w = np.where(own * _FOREIGN_MARGIN < elsewhere, 1.0, w)
        orders = np.arange(1, self.max_order + 1, dtype=np.float64)
        w = _mask_sidebands(w, per, track_lines)
        # the comb (step 4): the full search's start, and the warm path's check
        step = _STEP_FRACTION / (per * self.max_order)
        ks = np.arange(1.0 - tol, 1.0 + tol + step / 2, step)
        lines = np.array([x for x in track_lines if math.isfinite(x) and x > 0], dtype=np.float64)
        best = _comb_peak(np.log1p(w), ks, self.max_order, per, lines, math.log1p(1.0))
        k_comb = float(ks[best])
        if start is not None and start[1] and abs(start[0] - 1.0) < tol:
            k0 = float(start[0])
            used = np.asarray(sorted(start[1]), dtype=np.float64)
            weights = _at(w, k0 * used, per)
        else:
            start = None
            k0 = k_comb
            nu_best = ks[best] * orders  # the comb's row at its peak, as in _comb_peak
            notched = _notch(nu_best, track_lines)
            vals_best = np.where(notched, 1.0, _at(w, nu_best, per))
            level = 10.0 * np.log10(np.maximum(vals_best, 1e-30))
            strong = np.flatnonzero((level >= _STRONG_DB) & ~notched)
            if strong.size == 0:
                return unknown(
                    f"no wheel-locked order stands {_STRONG_DB:g} dB out in the band "
                    f"k = 1 +- {tol:g}"
                )
            strong = np.sort(strong[np.argsort(level[strong])[::-1][:_MAX_TRACKED]])
            used = orders[strong]
            weights = vals_best[strong]
        sub = _PriorSpectrum(spec.angle_signal[idx], spec.grid_rad, spec.whitened[idx], per, 0)
        tracked = _track(sub, self._grid, k0, used, weights)
        k, k_std, lock_db = tracked.mean_rate, tracked.mean_rate_std, tracked.lock_db
        n_over = int(np.sum(tracked.order_snr_db >= min_lock_db))

        def full_search() -> RotationFit:
            # the previous lock does not hold here: search the whole band
            return self.axle(
                idx, track_lines=track_lines, min_lock_db=min_lock_db, other_axles=other_axles
            )

        if start is not None and not (
            math.isfinite(k)
            and math.isfinite(k_std)
            and (n_over >= 2 or lock_db >= min_lock_db + _LOOK_ELSEWHERE_DB)
            and abs(k / k0 - 1.0) * used.max() <= 2.0 * _PAD / per
            and abs(k / k_comb - 1.0) * used.max() <= 2.0 * _PAD / per
        ):
            # any lock test failed from the previous lock (not coherent, too weak, the rate
            # left the previous lock's main lobe or is not the comb's peak here: a start on a
            # wrong comb k O / (O + 1) tracks a strong line as order O + 1 coherently): the
            # full search decides, as without start
            return full_search()
        if not (math.isfinite(k) and math.isfinite(k_std)):
            return unknown(f"the orders found at k = {k0:.5f} are not phase-coherent")
        # the highest tracked order must stay inside its Hann main lobe (+- 2 / n_rev orders)
        if abs(k / k0 - 1.0) * used.max() > 2.0 * _PAD / per:
            return unknown(f"the phase tracking left the comb's peak (k {k0:.5f} -> {k:.5f})")
        # The comb's peak is the best of some thousand candidate rates, so one order a little
        # over the threshold is what noise gives now and then (measured: 10.7 dB on pure
        # noise); a rotation needs two orders over it, or one _LOOK_ELSEWHERE_DB higher.
        if not (n_over >= 2 or lock_db >= min_lock_db + _LOOK_ELSEWHERE_DB):
            return unknown(
                f"the strongest order's synchronous mean stands {lock_db:.1f} dB over its "
                f"noise and {n_over} order(s) {min_lock_db:g} dB (two orders over "
                f"{min_lock_db:g} dB, or one over {min_lock_db + _LOOK_ELSEWHERE_DB:g} dB "
                "needed)"
            )
        # the found angle at the samples (the model over the grid's span, extended to the
        # few samples before the first and after the last grid point)
        span = float(self._grid[-1])
        u = (prior - (spec.grid_rad[0] - self._phi0)) / span - 0.5
        theta = tracked.theta(span, u)
        theta -= theta[0]
        if not np.all(np.diff(theta) > 0.0):
            if start is not None:
                return full_search()
            return unknown("the tracked angle does not increase")
        # rate change over the window: d theta / du at u = +-1/2, relative to the mean
        rate = lambda x: tracked.k + 2.0 * tracked.g * x + 3.0 * tracked.h * x**2  # noqa: E731
        return RotationFit(
            True,
            readonly_array(theta, None),
            k,
            k_std,
            (rate(0.5) - rate(-0.5)) / k,
            lock_db,
            tuple(int(o) for o in used),
            warm_started=start is not None,
        )
