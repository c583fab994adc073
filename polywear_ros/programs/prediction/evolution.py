"""OOR evolution: growth ratio, repeating wear, OOR update, tendency curve, linear predictor.

Pure numpy, no ROS. Contents:

- :func:`growth_ratio` (seed Eq. 3-2/3-3) and :func:`revolutions_for_repetition` (Eq. 3-6);
- :func:`update_profile`: step 4 of the prediction loop (seed 3.2.2, Figures 3-1 and 3-12):
  OOR_new = OOR - k W, mean removed, modified Fourier filter (docs/conventions.md section 10);
- :func:`tendency_curve` / :class:`TendencyCurve` / :func:`orders_at_speed`: the evolution
  tendency curve of Eq. (3-5) with boundary frequencies, growing, diminishing and boundary
  orders and the most dominant growing order at a speed (seed 3.3.3, Figure 3-7);
- :func:`linear_wear` and :func:`frequency_domain_predictor`: the fast predictor built on the
  linearity of seed 3.3.5 (each order evolves on its own through the instantaneous-wear FRF).

Phase convention (docs/conventions.md 6, :mod:`polywear_ros.physics.oor.spectrum`): a profile is
``sum_O Im(c_O exp(i O theta))`` with ``c_O = r_O exp(i p_O)``; an FRF H_O is the ratio of the
response's order coefficient to the OOR's, its phase p is the wear-against-OOR phase of
Eq. (3-2), and an order grows when cos p < 0.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass
from fractions import Fraction

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, integer, nonnegative_float, positive_float
from polywear_ros.physics.oor.profile import fourier_filter
from polywear_ros.physics.oor.spectrum import order_coefficients

__all__ = [
    "OrdersAtSpeed",
    "PredictionResult",
    "TendencyCurve",
    "frequency_domain_predictor",
    "growth_ratio",
    "linear_wear",
    "orders_at_speed",
    "revolutions_for_repetition",
    "synthesize_orders",
    "tendency_curve",
    "update_profile",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

_REF_M = 1e-6  # dB re 1 um (Eq. 5-3)


def growth_ratio(b_over_a: npt.ArrayLike, phase_rad: npt.ArrayLike) -> npt.NDArray[np.float64]:
    """Growth ratio of one OOR order after one revolution of wear, seed Eq. (3-3).

    With the OOR ``A sin(f x)`` and the instantaneous wear ``B sin(f x + phi)`` removed from it,
    Eq. (3-2) gives the new amplitude ``sqrt(A^2 - 2 A B cos(phi) + B^2)``, so

        ratio = sqrt((B/A)^2 - 2 (B/A) cos(phi) + 1).

    It is evaluated as ``hypot(B/A - cos(phi), sin(phi))`` (the same quantity without the
    cancellation of 1 - small). The order grows (ratio > 1) exactly when
    cos(phi) < (B/A)/2; for the small B/A of one revolution that is 90 < phi < 270 degrees
    (up to a margin of order B/A around 90 and 270), with the maximum 1 + B/A at 180 degrees.
    The phase convention is that of :func:`polywear_ros.physics.oor.spectrum.relative_phase_rad`.

    Args:
        b_over_a: Ratio B/A of the wear amplitude to the OOR amplitude, >= 0 (any shape).
        phase_rad: Phase phi of the wear against the OOR, in rad (broadcasts with b_over_a).

    Returns:
        The growth ratio (dimensionless), the broadcast shape of the arguments.

    Raises:
        InputError: If B/A is negative or not finite, or a phase is not finite.
    """
    ba = np.asarray(b_over_a, dtype=np.float64)
    ph = np.asarray(phase_rad, dtype=np.float64)
    if not np.all(np.isfinite(ba)) or np.any(ba < 0):
        raise InputError("b_over_a", b_over_a, "finite numbers >= 0")
    if not np.all(np.isfinite(ph)):
        raise InputError("phase_rad", phase_rad, "finite angles in rad")
    return np.hypot(ba - np.cos(ph), np.sin(ph))


def _simplest_fraction_between(lo: Fraction, hi: Fraction) -> Fraction:
    """The fraction with the smallest denominator (and numerator) in [lo, hi], 0 < lo <= hi."""
    fl = lo.numerator // lo.denominator
    if Fraction(fl) == lo:
        return Fraction(fl)
    if fl + 1 <= hi:
        return Fraction(fl + 1)
    # lo and hi share the integer part fl: recurse on the reciprocals of the fractional parts
    inner = _simplest_fraction_between(1 / (hi - fl), 1 / (lo - fl))
    return fl + 1 / inner


def revolutions_for_repetition(
    wavelength_m: float,
    circumference_m: float,
    rtol: float = 1e-9,
    max_revolutions: int | None = None,
) -> int:
    """Minimum number of wheel revolutions after which harmonic wear repeats, seed Eq. (3-6).

    The seed writes the wavelength as ``L = (n/m) C`` with natural numbers n, m that are
    relatively prime; n is then the minimum number of revolutions for the instantaneous wear
    to repeat (n revolutions roll n C = m L, a whole number of wavelengths). Its examples write
    a decimal ratio as a fraction first: C/5.3 = (10/53) C gives n = 10, C/5.74 = (50/287) C
    gives 50, 3.3 C = (33/10) C gives 33, C/5 gives 1 and 2 C gives 2.

    A float ratio L/C is not an exact decimal, so it is read as the **simplest** fraction n/m
    (smallest m, which is also the smallest n) within the relative tolerance ``rtol`` of L/C:
    ``|n/m - L/C| <= rtol * L/C``. With the default 1e-9 a ratio computed from decimals
    (3.925/5.3 over 3.925) gives the seed's answers; a larger rtol stands for a wavelength known
    less precisely and gives a smaller n (the shortest period within that precision).

    Args:
        wavelength_m: Wavelength L of the (rail irregularity) excitation in m, > 0.
        circumference_m: Wheel circumference C in m, > 0.
        rtol: Relative tolerance on L/C, 0 <= rtol < 1 (0 means the float taken as exact).
        max_revolutions: If given, raise when n exceeds it (the wear effectively never
            repeats within a practical iteration length).

    Returns:
        n, the minimum number of revolutions (int >= 1).

    Raises:
        InputError: On a non-positive or non-finite L or C, a bad rtol, or n > max_revolutions.
    """
    for name, val in (("wavelength_m", wavelength_m), ("circumference_m", circumference_m)):
        if not isinstance(val, int | float | np.floating | np.integer) or not (
            math.isfinite(float(val)) and float(val) > 0
        ):
            raise InputError(name, val, "a finite number > 0 (a scalar)")
    if not (math.isfinite(float(rtol)) and 0.0 <= float(rtol) < 1.0):
        raise InputError("rtol", rtol, "a number with 0 <= rtol < 1")
    ratio = Fraction(float(wavelength_m)) / Fraction(float(circumference_m))
    tol = ratio * Fraction(float(rtol))
    frac = _simplest_fraction_between(ratio - tol, ratio + tol)
    n = frac.numerator
    if max_revolutions is not None and n > max_revolutions:
        raise InputError(
            "wavelength_m",
            f"L/C = {float(ratio)!r} = {frac.numerator}/{frac.denominator}",
            f"a wavelength that repeats within max_revolutions={max_revolutions} revolutions",
        )
    return int(n)


# --------------------------------------------------------------------------------------------
# validation helpers
# --------------------------------------------------------------------------------------------


def _frf(values: npt.ArrayLike, name: str) -> ComplexArray:
    try:
        h = np.asarray(values, dtype=np.complex128)
    except (TypeError, ValueError) as exc:
        raise InputError(name, values, "a 1-D array of complex numbers") from exc
    if h.ndim != 1 or h.size < 1:
        raise InputError(name, f"array of shape {h.shape}", "a non-empty 1-D array")
    if not np.all(np.isfinite(h)):
        k = int(np.flatnonzero(~np.isfinite(h))[0])
        raise InputError(name, f"{h[k]!r} at index {k}", "finite complex numbers")
    return h


def _check_order_count(m: int, n: int, name: str) -> None:
    """Orders 1..m must lie below the Nyquist line of an n-point grid (2 m < n)."""
    if 2 * m >= n:
        raise InputError(name, f"{m} orders", f"fewer than N/2 = {n / 2:g} orders for N = {n}")


# --------------------------------------------------------------------------------------------
# the OOR update (seed 3.2.1, 3.2.2 step 4)
# --------------------------------------------------------------------------------------------


def update_profile(
    radius_deviation_m: npt.ArrayLike,
    wear_per_revolution_m: npt.ArrayLike,
    amplification: float,
    max_order: int,
) -> FloatArray:
    """One OOR update of the prediction loop (seed 3.2.2 step 4, Figure 3-12).

    See docs/conventions.md section 10.

        OOR^i = F[ OOR^(i-1) - k W^i - mean(OOR^(i-1) - k W^i) ]

    with W^i the average wear per revolution of the iteration (:mod:`.accumulate`), k the
    amplification coefficient (one iteration stands for k revolutions of that wear), the mean
    removed because the nominal radius is kept (seed 3.2.1) and F the modified Fourier filter
    (:func:`polywear_ros.physics.oor.profile.fourier_filter`, seed Figure 5-3), which smooths, cuts
    the
    orders above ``max_order`` and keeps the profile continuous around the wheel.

    Args:
        radius_deviation_m: Current OOR^(i-1), m, shape ``(N,)`` on the theta grid.
        wear_per_revolution_m: W^i, m per revolution, >= 0 in the mean (its mean is removed
            anyway), shape ``(N,)``.
        amplification: k >= 0 (the seed uses 1e6 with the initial OOR alone and 1e4 with
            random track excitation, 3.3.3 and 3.3.7).
        max_order: Highest order kept, 1 <= max_order <= N/2.

    Returns:
        OOR^i, m, shape ``(N,)``, zero mean, orders 1..max_order only.

    Raises:
        InputError: Non-finite or mismatched arrays, a negative or non-finite k, a bad
            max_order.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=4)
    w = finite_vector("wear_per_revolution_m", wear_per_revolution_m, min_size=4)
    if w.shape != r.shape:
        raise InputError(
            "wear_per_revolution_m",
            f"shape {w.shape}",
            f"the shape of radius_deviation_m {r.shape}",
        )
    k = nonnegative_float("amplification", amplification)
    m = integer("max_order", max_order, minimum=1, maximum=r.size // 2)
    new = r - k * w
    new -= new.mean()
    return fourier_filter(new, m)


# --------------------------------------------------------------------------------------------
# evolution tendency curve (seed 3.3.3, Eq. 3-5, Figure 3-7)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class OrdersAtSpeed:
    """Growing, diminishing and boundary orders of a tendency curve at one speed (Figure 3-7).

    Attributes:
        speed_mps: Running speed V, m/s.
        circumference_m: Wheel circumference C, m.
        orders: Orders 1..max_order, shape ``(max_order,)``.
        frequencies_hz: Their excitation frequencies f = V O / C (Eq. 3-1/5-4), Hz.
        tendency: The normalized tendency at those frequencies (linear interpolation of the
            curve); NaN for an order whose frequency is outside the curve's range.
        growing_orders: Orders with tendency > 0 (grow on their own).
        diminishing_orders: Orders with tendency < 0.
        boundary_orders: f_b C / V for every boundary frequency f_b of the curve (not rounded,
            not limited to max_order; the seed's 45th order at 70 km/h lies above its 40).
        dominant_growing_order: The growing order with the largest tendency (the seed's "order
            that would grow the most dominantly on its own"), None if no order grows.
    """

    speed_mps: float
    circumference_m: float
    orders: npt.NDArray[np.int64]
    frequencies_hz: FloatArray
    tendency: FloatArray
    growing_orders: npt.NDArray[np.int64]
    diminishing_orders: npt.NDArray[np.int64]
    boundary_orders: FloatArray
    dominant_growing_order: int | None


@dataclass(frozen=True, eq=False)
class TendencyCurve:
    """The evolution tendency curve of seed Eq. (3-5) (build it with :func:`tendency_curve`).

    Attributes:
        frequencies_hz: Frequencies of the curve, Hz, increasing.
        tendency: -cos(phase) |H| / scale, in [-1, 1]; > 0 where the OOR grows on its own.
        scale: max |cos(phase) |H||, in the unit of the FRF (the normalization).
        boundary_frequencies_hz: Frequencies where the tendency changes sign (linear
            interpolation between the two points that bracket the change), Hz, increasing.
        growth_above_boundary: For each boundary, True if the OOR grows just above it.
    """

    frequencies_hz: FloatArray
    tendency: FloatArray
    scale: float
    boundary_frequencies_hz: FloatArray
    growth_above_boundary: npt.NDArray[np.bool_]

    def at(self, frequency_hz: npt.ArrayLike) -> FloatArray:
        """The normalized tendency at frequencies (linear interpolation; NaN outside).

        Args:
            frequency_hz: Frequencies, Hz, any shape.

        Returns:
            Tendency, the shape of ``frequency_hz``.
        """
        f = np.asarray(frequency_hz, dtype=np.float64)
        return np.interp(f, self.frequencies_hz, self.tendency, left=np.nan, right=np.nan)

    def orders_at_speed(
        self, speed_mps: float, circumference_m: float, max_order: int
    ) -> OrdersAtSpeed:
        """Growing, diminishing, boundary and most dominant growing orders at a speed.

        See :func:`orders_at_speed`.
        """
        return orders_at_speed(self, speed_mps, circumference_m, max_order)


def tendency_curve(frequencies_hz: npt.ArrayLike, wear_frf: npt.ArrayLike) -> TendencyCurve:
    """Evolution tendency curve, seed Eq. (3-5), from an instantaneous-wear FRF.

        tendency(f) = -cos(phase H(f)) |H(f)| / max_f |cos(phase H) |H||  (= -Re H / max |Re H|)

    The growth ratio of Eq. (3-3) is sqrt((B/A)^2 - 2 (B/A) cos(phase) + 1), and B/A is tiny for
    one revolution, so the sign of -cos(phase) decides growth (phase 90..270 degrees) and
    |H| the speed of the evolution; the curve is normalized to [-1, 1] because only its
    comparison across frequencies matters (seed 3.3.3). Boundary frequencies are the sign
    changes of the curve: between two points of opposite sign the zero is interpolated
    linearly; a run of exact zeros between opposite signs gives the middle of the run.

    Args:
        frequencies_hz: Frequencies, Hz, strictly increasing, >= 0, at least 2, shape ``(m,)``.
        wear_frf: Complex FRF H(f) of the instantaneous wear to the OOR (docs/conventions.md 10:
            wear order coefficient over OOR order coefficient), shape ``(m,)``, any unit.

    Returns:
        The :class:`TendencyCurve`.

    Raises:
        InputError: Non-finite, mismatched or non-increasing input, or an FRF with zero real
            part everywhere (no tendency can be normalized).
    """
    f = finite_vector("frequencies_hz", frequencies_hz, min_size=2)
    h = _frf(wear_frf, "wear_frf")
    if h.shape != f.shape:
        raise InputError("wear_frf", f"shape {h.shape}", f"the shape of frequencies_hz {f.shape}")
    if np.any(f < 0.0):
        raise InputError("frequencies_hz", float(f.min()), "frequencies >= 0 Hz")
    steps = np.diff(f)
    if np.any(steps <= 0.0):
        k = int(np.flatnonzero(steps <= 0.0)[0])
        raise InputError(
            "frequencies_hz",
            f"{f[k + 1]!r} after {f[k]!r} at index {k + 1}",
            "strictly increasing frequencies",
        )
    raw = -h.real  # = -cos(phase) |H|, without the round-off of cos(angle) at 90/270 deg
    scale = float(np.max(np.abs(raw)))
    if not scale > 0.0:
        raise InputError(
            "wear_frf",
            "zero real part at every frequency",
            "an FRF whose phase is not 90/270 degrees everywhere",
        )
    t = raw / scale
    nonzero = np.flatnonzero(t != 0.0)
    bounds: list[float] = []
    above: list[bool] = []
    for i, j in itertools.pairwise(nonzero.tolist()):
        if np.sign(t[i]) == np.sign(t[j]):
            continue
        if j == i + 1:
            fb = f[i] + (f[j] - f[i]) * t[i] / (t[i] - t[j])
        else:
            fb = 0.5 * (f[i + 1] + f[j - 1])
        bounds.append(float(fb))
        above.append(bool(t[j] > 0.0))
    return TendencyCurve(
        frequencies_hz=readonly_array(f),
        tendency=readonly_array(t),
        scale=scale,
        boundary_frequencies_hz=readonly_array(bounds),
        growth_above_boundary=readonly_array(above, np.bool_),
    )


def orders_at_speed(
    curve: TendencyCurve, speed_mps: float, circumference_m: float, max_order: int
) -> OrdersAtSpeed:
    """Orders of a tendency curve at one speed (seed 3.3.3, upper part of Figure 3-7).

    Order O is excited at f = V O / C (Eq. 3-1/5-4); its tendency is the curve's at that
    frequency. Growing orders have tendency > 0, diminishing < 0 (an order exactly on a boundary
    is neither); boundary orders are f_b C / V; the most dominant growing order is the order
    among 1..max_order with the largest positive tendency (the lowest on a tie).

    Args:
        curve: The tendency curve.
        speed_mps: Running speed V, m/s, > 0.
        circumference_m: Wheel circumference C = 2 pi r0, m, > 0.
        max_order: Highest order considered, >= 1.

    Returns:
        The :class:`OrdersAtSpeed`. Orders whose frequency lies outside the curve's frequency
        range have a NaN tendency and are in neither list.

    Raises:
        InputError: If V or C is not a finite number > 0 or max_order < 1.
    """
    v = positive_float("speed_mps", speed_mps)
    c = positive_float("circumference_m", circumference_m)
    m = integer("max_order", max_order, minimum=1)
    orders = np.arange(1, m + 1, dtype=np.int64)
    freq = v * orders / c
    t = curve.at(freq)
    with np.errstate(invalid="ignore"):
        growing = orders[t > 0.0]
        diminishing = orders[t < 0.0]
    dominant: int | None = None
    if growing.size:
        dominant = int(growing[int(np.argmax(t[growing - 1]))])
    return OrdersAtSpeed(
        speed_mps=v,
        circumference_m=c,
        orders=readonly_array(orders, np.int64),
        frequencies_hz=readonly_array(freq),
        tendency=readonly_array(t),
        growing_orders=readonly_array(growing, np.int64),
        diminishing_orders=readonly_array(diminishing, np.int64),
        boundary_orders=readonly_array(curve.boundary_frequencies_hz * c / v),
        dominant_growing_order=dominant,
    )


# --------------------------------------------------------------------------------------------
# linear (frequency-domain) predictor, seed 3.3.5 / 3.3.6
# --------------------------------------------------------------------------------------------


def synthesize_orders(coefficients: npt.ArrayLike, n: int) -> FloatArray:
    """Profiles from order coefficients: ``sum_O Im(c_O exp(i O theta_k))`` on the theta grid.

    The inverse of :func:`polywear_ros.physics.oor.spectrum.order_coefficients` for orders below N/2
    (zero mean), through one inverse real FFT per row.

    Args:
        coefficients: Complex c_O for orders 1..M, m, shape ``(M,)`` or ``(rows, M)``,
            M < n/2.
        n: Number of grid points N.

    Returns:
        Profiles, m, shape ``(n,)`` or ``(rows, n)``.

    Raises:
        InputError: On non-finite coefficients or M >= n/2.
    """
    c = np.asarray(coefficients, dtype=np.complex128)
    if c.ndim not in (1, 2) or c.shape[-1] < 1 or not np.all(np.isfinite(c)):
        raise InputError(
            "coefficients",
            f"array of shape {c.shape}",
            "finite complex order coefficients, shape (M,) or (rows, M)",
        )
    n = integer("n", n, minimum=2)
    m = c.shape[-1]
    _check_order_count(m, n, "coefficients")
    orders = np.arange(1, m + 1)
    spec = np.zeros((*c.shape[:-1], n // 2 + 1), dtype=np.complex128)
    # c_O = (2 i / N) X_O exp(-i O theta_0), theta_0 = pi / N  (spectrum.py)
    spec[..., 1 : m + 1] = c * np.exp(1j * orders * (math.pi / n)) * (n / 2j)
    return np.fft.irfft(spec, n, axis=-1)


def linear_wear(
    radius_deviation_m: npt.ArrayLike,
    wear_frf_per_order: npt.ArrayLike,
    mean_wear_m: float = 0.0,
) -> FloatArray:
    """Instantaneous wear per passage of a periodic OOR through a linear FRF (seed 3.3.5).

        w(theta) = mean_wear + sum_O Im(H_O c_O exp(i O theta)),  O = 1..M

    With the wheel turning over a periodic OOR the wear of every revolution is the same, so
    w(theta) is also the per-revolution average W(theta) of docs/conventions.md section 10.

    Args:
        radius_deviation_m: OOR profile, m, shape ``(N,)`` on the theta grid.
        wear_frf_per_order: Complex H_O, orders 1..M (element O - 1), M < N/2: the FRF of the
            instantaneous wear depth per passage to the OOR at that order (dimensionless,
            m of wear per m of OOR amplitude, at the running speed).
        mean_wear_m: Mean depth per passage, m (does not change the OOR update).

    Returns:
        w(theta), m, shape ``(N,)``.

    Raises:
        InputError: On a bad profile or FRF.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=4)
    h = _frf(wear_frf_per_order, "wear_frf_per_order")
    _check_order_count(h.size, r.size, "wear_frf_per_order")
    c = order_coefficients(r, h.size)
    return float(mean_wear_m) + synthesize_orders(h * c, r.size)


@dataclass(frozen=True, eq=False)
class PredictionResult:
    """OOR evolution of the frequency-domain predictor (:func:`frequency_domain_predictor`).

    Attributes:
        iteration: 0..iterations, shape ``(I + 1,)``.
        profiles_m: OOR^i on the theta grid, m, shape ``(I + 1, N)``; row 0 is the initial
            profile as given, rows i >= 1 have zero mean and orders 1..M only.
        coefficients: Complex c_O^i of orders 1..M, m, shape ``(I + 1, M)``.
        order_level_db: 20 log10(|c_O^i| / 1 um) (Eq. 5-3), shape ``(I + 1, M)``.
        runout_m: max - min of each profile, m, shape ``(I + 1,)``.
        growth_per_iteration: |1 - k H_O| per order (Eq. 3-3 with B/A = k |H_O|), ``(M,)``.
        amplification: k.
        revolutions_per_iteration: n, the revolutions the full loop would simulate per
            iteration (the cost; it does not change the result, see the predictor).
        represented_revolutions: Revolutions of running that each row stands for, i k.
    """

    iteration: npt.NDArray[np.int64]
    profiles_m: FloatArray
    coefficients: ComplexArray
    order_level_db: FloatArray
    runout_m: FloatArray
    growth_per_iteration: FloatArray
    amplification: float
    revolutions_per_iteration: int
    represented_revolutions: FloatArray


def frequency_domain_predictor(
    initial_profile_m: npt.ArrayLike,
    wear_frf_per_order: npt.ArrayLike,
    amplification: float,
    iterations: int,
    revolutions_per_iteration: int = 1,
) -> PredictionResult:
    """Fast linear OOR predictor: each order evolves on its own (seed 3.3.5, Figure 3-12).

    Derivation from the definitions of docs/conventions.md 10. Write the OOR of iteration i as
    dr^i(theta) = sum_O Im(c_O^i exp(i O theta)) (the spectrum convention). H_O is the FRF of
    the instantaneous wear depth **per passage** to the OOR at order O: the ratio of the wear's
    order coefficient to the OOR's. By the linearity of seed 3.3.5 the wear of one passage at
    theta is w(theta) = w_mean + sum_O Im(H_O c_O^i exp(i O theta)) (OOR-induced part; the
    track's contribution W_EOT of Figure 3-12 is left out). During iteration i the profile does
    not change, so every one of the iteration's n revolutions adds the same w(theta) to every
    material point theta, and the per-revolution average is

        W^i(theta) = (1/n) sum_{revolutions} w(theta) = w(theta)       (n cancels).

    The update OOR^(i+1) = F[OOR^i - k W^i - mean] (:func:`update_profile`) removes the mean
    and keeps orders 1..M unchanged through the filter, so per order

        c_O^(i+1) = c_O^i - k H_O c_O^i = (1 - k H_O) c_O^i,
        c_O^i = (1 - k H_O)^i c_O^0,

    the closed form used here (vectorized over iterations and orders, then one inverse FFT per
    profile). |1 - k H_O| = sqrt((k|H|)^2 - 2 k|H| cos p + 1) is Eq. (3-3) with B/A = k |H_O|:
    the order grows per iteration when cos p < k|H|/2, i.e. for 90 < p < 270 degrees when
    k |H| is small. (If W were the *sum* over the n revolutions instead of the average, the
    factor would be 1 - n k H_O; docs/conventions.md 10 defines the average, so one iteration stands
    for k revolutions of running and ``revolutions_per_iteration`` only records the simulation
    cost.)

    Args:
        initial_profile_m: OOR^0, m, shape ``(N,)`` on the theta grid (N = 4096 usually).
        wear_frf_per_order: Complex H_O for orders 1..M (element O - 1), shape ``(M,)``,
            1 <= M < N/2 (orders above M are filtered out, like ``max_order``).
        amplification: k >= 0.
        iterations: Number of iterations I >= 0.
        revolutions_per_iteration: n >= 1 (recorded; see above).

    Returns:
        The :class:`PredictionResult` with the profiles of iterations 0..I.

    Raises:
        InputError: On a bad profile, FRF, k, I or n.
    """
    r = finite_vector("initial_profile_m", initial_profile_m, min_size=4)
    h = _frf(wear_frf_per_order, "wear_frf_per_order")
    _check_order_count(h.size, r.size, "wear_frf_per_order")
    k = nonnegative_float("amplification", amplification)
    n_iter = integer("iterations", iterations, minimum=0)
    n_rev = integer("revolutions_per_iteration", revolutions_per_iteration, minimum=1)
    c0 = order_coefficients(r, h.size)
    factor = 1.0 - k * h
    steps = np.arange(n_iter + 1)
    coeffs = c0[None, :] * factor[None, :] ** steps[:, None]
    profiles = np.empty((n_iter + 1, r.size))
    profiles[0] = r
    if n_iter:
        profiles[1:] = synthesize_orders(coeffs[1:], r.size)
    with np.errstate(divide="ignore"):
        levels = 20.0 * np.log10(np.abs(coeffs) / _REF_M)
    return PredictionResult(
        iteration=readonly_array(steps, np.int64),
        profiles_m=readonly_array(profiles),
        coefficients=readonly_array(coeffs, np.complex128),
        order_level_db=readonly_array(levels),
        runout_m=readonly_array(np.ptp(profiles, axis=1)),
        growth_per_iteration=readonly_array(np.abs(factor)),
        amplification=k,
        revolutions_per_iteration=n_rev,
        represented_revolutions=readonly_array(steps * k),
    )
