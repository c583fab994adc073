"""Irregularity samples over distance: random (from a PSD), equal-energy white noise, harmonic.

Random samples use the spectral-representation method with random phases, synthesised with one
inverse real FFT (no loop per sample or per line)::

    z(x_m) = sum_k A_k cos(2 pi f_k x_m + phi_k),   f_k = k / (n dx),   m = 0 .. n-1

on ``n`` points of spacing ``dx``; the sample is periodic with period n dx. A_k = sqrt(2 P_k) with
P_k the integral of the one-sided SI PSD (m^2/(cycle/m)) over the frequency bin
[(k - 1/2) df, (k + 1/2) df] intersected with the band [1 / lambda_max, 1 / lambda_min]
(df = 1 / (n dx), 8-point Gauss-Legendre per bin), and phi_k uniform on [0, 2 pi) from
``numpy.random.default_rng(seed)``. Phases are drawn for every line k = 1 .. (n - 1) // 2 and then
masked, so a given seed keeps the phase of a line whatever the band. Consequences:

* the mean of the sample is exactly 0 and its variance (over the n points) is exactly the band
  integral of the PSD, sum_k P_k; its periodogram equals the PSD averaged over each bin;
* lines below df / 2 are lost: a sample shorter than the longest wavelength of the band carries
  less variance than the band integral (the sample cannot hold that wavelength);
* the same seed reproduces the sample bit for bit; another seed gives independent phases, so two
  samples are uncorrelated (correlation ~ 1 / sqrt(number of energetic lines)).

Seed 3.3.7 asks for an uncorrelated sample in every iteration: :func:`iteration_seed` derives one
from a base seed and the iteration number, :func:`derive_seed` one per named channel.
"""

from __future__ import annotations

import math
import zlib
from collections.abc import Callable
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_float
from polywear_ros.physics.excitation.spectra import (
    EQUAL_ENERGY_LEVEL_SEED,
    equal_energy_psd_si,
    psd_si,
)

__all__ = [
    "DEFAULT_SLEEPER_SPACING_M",
    "DEFAULT_WAVELENGTH_BAND_M",
    "DEFAULT_WHITE_NOISE_BAND_M",
    "HarmonicProfile",
    "IrregularitySample",
    "Profile",
    "SleeperPassing",
    "WhiteNoiseSample",
    "check_band",
    "check_seed",
    "derive_seed",
    "equal_energy_white_noise",
    "harmonic",
    "irregularity",
    "iteration_seed",
    "line_powers",
    "random_phases",
    "sample_grid",
    "sample_psd",
    "sleeper_passing",
    "sleeper_passing_frequency_hz",
    "sleeper_stiffness_factor",
    "synthesize",
]

FloatArray = npt.NDArray[np.float64]
Seed = int | np.random.SeedSequence
PsdFunction = Callable[[FloatArray], FloatArray]

DEFAULT_WAVELENGTH_BAND_M: Final = (1.0, 50.0)
"""Default band of random irregularity samples, (shortest, longest) wavelength in m."""
DEFAULT_WHITE_NOISE_BAND_M: Final = (0.08, 5.0)
"""Default band of the equal-energy white noise: covers the OOR orders 1-40 of the seed's wheel
(C = 3.925 m, wavelengths C / O from 3.925 m down to 0.098 m)."""
DEFAULT_SLEEPER_SPACING_M: Final = 0.6
"""Sleeper spacing of the seed (3.3.7, Table 7-1), m."""

_GAUSS_X, _GAUSS_W = np.polynomial.legendre.leggauss(8)


@dataclass(frozen=True, eq=False)
class Profile:
    """A quantity over track distance on a uniform grid.

    Attributes:
        distance_m: Grid positions x_m = m * spacing, m = 0 .. n-1, read-only.
        value_m: The profile at ``distance_m`` in m, read-only.
        spacing_m: Grid spacing in m.
    """

    distance_m: FloatArray
    value_m: FloatArray
    spacing_m: float


@dataclass(frozen=True, eq=False)
class IrregularitySample(Profile):
    """A random irregularity sample of one spectrum channel (see :func:`irregularity`).

    Attributes:
        spectrum: Spectrum name (``"fra5"``, ``"german_low"``, ...).
        channel: Channel name (``"vertical"``, ``"cross_level"``, ...).
        length_m: Requested length in m (the grid ends at floor(length / spacing) * spacing).
        seed: The seed given to ``numpy.random.default_rng``.
        wavelength_band_m: (shortest, longest) wavelength in m.
    """

    spectrum: str
    channel: str
    length_m: float
    seed: Seed
    wavelength_band_m: tuple[float, float]


@dataclass(frozen=True, eq=False)
class WhiteNoiseSample(Profile):
    """An equal-energy white noise sample (see :func:`equal_energy_white_noise`).

    Attributes:
        length_m: Requested length in m.
        seed: The seed given to ``numpy.random.default_rng``.
        level: P(1 cycle/m) in m^2/(cycle/m) of P(f) = level / f^2.
        wavelength_band_m: (shortest, longest) wavelength in m.
    """

    length_m: float
    seed: Seed
    level: float
    wavelength_band_m: tuple[float, float]


@dataclass(frozen=True, eq=False)
class HarmonicProfile(Profile):
    """A harmonic irregularity (see :func:`harmonic`).

    Attributes:
        length_m: Requested length in m.
        wavelength_m: Wavelength in m.
        amplitude_m: Amplitude in m.
        phase_rad: Phase at x = 0 in rad.
    """

    length_m: float
    wavelength_m: float
    amplitude_m: float
    phase_rad: float


@dataclass(frozen=True, eq=False)
class SleeperPassing:
    """Sleeper-passing support stiffness variation over distance (see :func:`sleeper_passing`).

    Attributes:
        distance_m: Grid positions in m, read-only.
        stiffness_factor: k(x) / k0 = 1 + eps cos(2 pi x / a + phase), dimensionless, read-only.
        sleeper_spacing_m: a, m.
        relative_amplitude: eps, dimensionless, 0 <= eps < 1.
        phase_rad: Phase in rad (0: a sleeper, the stiffest point, at x = 0).
    """

    distance_m: FloatArray
    stiffness_factor: FloatArray
    sleeper_spacing_m: float
    relative_amplitude: float
    phase_rad: float


# --- seeds ----------------------------------------------------------------------------------------


def check_seed(seed: Seed) -> None:
    """Check a base seed: an integer >= 0 or a ``numpy.random.SeedSequence``.

    Args:
        seed: The seed.

    Raises:
        InputError: A negative, non-integer or boolean seed.
    """
    if isinstance(seed, np.random.SeedSequence):
        return
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError("seed", seed, "an integer >= 0 or a numpy.random.SeedSequence")


def _seed_entropy(seed: Seed) -> int | list[int]:
    if isinstance(seed, np.random.SeedSequence):
        return [int(w) for w in seed.generate_state(4)]
    return int(seed)


def derive_seed(seed: Seed, name: str) -> int:
    """A seed for a named sub-stream (a channel), independent of the other names.

    Implemented as ``SeedSequence(seed, spawn_key=(1, crc32(name)))``: deterministic across runs
    and platforms, statistically independent streams for different names.

    Args:
        seed: Base seed, int >= 0 or a SeedSequence.
        name: Sub-stream name, e.g. ``"vertical"``.

    Returns:
        A 64-bit integer seed for ``numpy.random.default_rng``.

    Raises:
        InputError: A negative or non-integer seed.
    """
    check_seed(seed)
    ss = np.random.SeedSequence(_seed_entropy(seed), spawn_key=(1, zlib.crc32(name.encode())))
    return int(ss.generate_state(1, dtype=np.uint64)[0])


def iteration_seed(seed: Seed, iteration: int) -> int:
    """A seed for one iteration of the prediction loop (seed 3.3.7: uncorrelated per iteration).

    Implemented as ``SeedSequence(seed, spawn_key=(0, iteration))``.

    Args:
        seed: Base seed of the run, int >= 0 or a SeedSequence.
        iteration: Iteration number, int >= 0.

    Returns:
        A 64-bit integer seed for ``numpy.random.default_rng``.

    Raises:
        InputError: A negative or non-integer seed or iteration.
    """
    check_seed(seed)
    if isinstance(iteration, bool) or not isinstance(iteration, int | np.integer) or iteration < 0:
        raise InputError("iteration", iteration, "an integer >= 0")
    ss = np.random.SeedSequence(_seed_entropy(seed), spawn_key=(0, int(iteration)))
    return int(ss.generate_state(1, dtype=np.uint64)[0])


# --- grid and band checks -------------------------------------------------------------------------


def sample_grid(length_m: float, spacing_m: float) -> tuple[int, FloatArray]:
    """The distance grid of a sample: ``n`` points from 0 at ``spacing_m``, covering ``length_m``.

    Args:
        length_m: Section length, m (> 0, at least 3 spacings).
        spacing_m: Grid spacing, m (> 0).

    Returns:
        ``(n, x)``: the point count and the distances ``x_m = m dx``, m.

    Raises:
        InputError: A non-positive or too short length, or a non-positive spacing.
    """
    length = positive_float("length_m", length_m)
    dx = positive_float("spacing_m", spacing_m)
    n = math.floor(length / dx + 1e-9) + 1
    if n < 4:
        raise InputError("length_m", length_m, f"at least 3 grid spacings ({3 * dx} m)")
    return n, np.arange(n, dtype=np.float64) * dx


def check_band(band: tuple[float, float], dx: float) -> tuple[float, float]:
    """A wavelength band checked against the grid (Nyquist: shortest >= 2 spacings).

    Args:
        band: ``(shortest, longest)`` wavelength, m.
        dx: Grid spacing, m.

    Returns:
        ``(shortest, longest)`` as floats, m.

    Raises:
        InputError: Not two finite numbers with 0 < shortest < longest, or shortest below
            the grid's Nyquist wavelength.
    """
    try:
        lam_min, lam_max = (float(v) for v in band)
    except (TypeError, ValueError):
        raise InputError("wavelength_band_m", band, "(shortest, longest) wavelength in m") from None
    if not (math.isfinite(lam_min) and math.isfinite(lam_max) and 0.0 < lam_min < lam_max):
        raise InputError("wavelength_band_m", band, "finite 0 < shortest < longest, in m")
    if lam_min < 2.0 * dx * (1.0 - 1e-12):
        raise InputError(
            "wavelength_band_m",
            band,
            f"shortest wavelength >= 2 * spacing_m = {2.0 * dx} m (Nyquist); reduce spacing_m",
        )
    return lam_min, lam_max


# --- generic spectral synthesis -------------------------------------------------------------------


def line_powers(
    psd_func: PsdFunction, n: int, dx: float, band: tuple[float, float]
) -> tuple[npt.NDArray[np.intp], FloatArray]:
    """Lines k and their power P_k (m^2): the PSD integrated over each bin within the band.

    Args:
        psd_func: One-sided PSD in m^2/(cycle/m) of the spatial frequency in cycle/m.
        n: Grid points (line k is at k / (n dx) cycle/m).
        dx: Grid spacing, m.
        band: ``(shortest, longest)`` wavelength, m, as :func:`check_band` returns it.

    Returns:
        ``(ks, power)``: the lines inside the band and their powers P_k (m^2), the PSD
        integrated over each line's bin clipped to the band (8-point Gauss-Legendre).
    """
    lam_min, lam_max = band
    f_lo, f_hi = 1.0 / lam_max, 1.0 / lam_min
    df = 1.0 / (n * dx)
    k_max = (n - 1) // 2  # the Nyquist line of an even n is left out (it carries no phase)
    k_first = max(1, math.ceil(f_lo / df - 0.5))
    k_last = min(k_max, math.floor(f_hi / df + 0.5))
    if k_last < k_first:
        return np.zeros(0, dtype=np.intp), np.zeros(0)
    ks = np.arange(k_first, k_last + 1, dtype=np.intp)
    a = np.maximum((ks - 0.5) * df, f_lo)
    b = np.minimum((ks + 0.5) * df, f_hi)
    keep = b > a
    ks, a, b = ks[keep], a[keep], b[keep]
    half = 0.5 * (b - a)
    nodes = (0.5 * (a + b))[:, None] + half[:, None] * _GAUSS_X[None, :]
    values = np.asarray(psd_func(nodes), dtype=np.float64)
    power = half * (values @ _GAUSS_W)
    return ks, power


def random_phases(rng: np.random.Generator, n: int) -> FloatArray:
    """Uniform phases in [0, 2 pi) for every line 1 .. (n - 1) // 2 (index k - 1), rad.

    Args:
        rng: The seeded generator (one draw per line, in line order).
        n: Grid points.

    Returns:
        The phases, rad.
    """
    return rng.uniform(0.0, 2.0 * math.pi, size=(n - 1) // 2)


def synthesize(n: int, ks: npt.NDArray[np.intp], coeff: npt.NDArray[np.complex128]) -> FloatArray:
    """x_m = sum_k Re(coeff_k exp(2 pi i k m / n)) by one inverse real FFT.

    Args:
        n: Grid points.
        ks: Line indices (1 .. n // 2).
        coeff: Complex amplitude of each line (amplitude times exp(i phase)).

    Returns:
        The ``n`` samples.
    """
    spectrum = np.zeros(n // 2 + 1, dtype=np.complex128)
    spectrum[ks] = 0.5 * n * coeff
    return np.fft.irfft(spectrum, n)


def sample_psd(
    psd_function: PsdFunction,
    length_m: float,
    spacing_m: float,
    seed: Seed,
    wavelength_band_m: tuple[float, float] = DEFAULT_WAVELENGTH_BAND_M,
) -> tuple[FloatArray, FloatArray]:
    """A random sample of any one-sided SI PSD by the random-phase method (module docstring).

    Args:
        psd_function: f (cycles/m, array of any shape) -> one-sided PSD in m^2/(cycle/m), same
            shape; it is called once, vectorized.
        length_m: Length of the sample in m, > 0.
        spacing_m: Grid spacing in m, > 0, at most half the shortest wavelength of the band.
        seed: Seed for ``numpy.random.default_rng`` (int >= 0 or SeedSequence).
        wavelength_band_m: (shortest, longest) wavelength of the band in m.

    Returns:
        (distance_m, value_m), two arrays of n = floor(length / spacing) + 1 points.

    Raises:
        InputError: Non-positive length or spacing, fewer than 4 points, a bad band or a band
            above the Nyquist frequency, or a bad seed.
    """
    check_seed(seed)
    n, x = sample_grid(length_m, spacing_m)
    dx = float(spacing_m)
    band = check_band(wavelength_band_m, dx)
    rng = np.random.default_rng(seed)
    phases = random_phases(rng, n)
    ks, power = line_powers(psd_function, n, dx, band)
    coeff = np.sqrt(2.0 * power) * np.exp(1j * phases[ks - 1])
    return x, synthesize(n, ks, coeff)


def irregularity(  # noqa: PLR0917 (the signature of the design brief)
    spectrum: str,
    channel: str,
    length_m: float,
    spacing_m: float,
    seed: Seed,
    wavelength_band_m: tuple[float, float] = DEFAULT_WAVELENGTH_BAND_M,
) -> IrregularitySample:
    """A random irregularity sample of one spectrum channel (track_spectra.md, seed 3.3.7).

    The sample's one-sided PSD is :func:`~polywear_ros.physics.excitation.spectra.psd_si` over the
    band
    (random phases, inverse FFT; see the module docstring); its variance equals the integral of
    that PSD over [1 / lambda_max, 1 / lambda_min] when the sample is longer than lambda_max.

    Args:
        spectrum: A spectrum name, e.g. ``"fra5"``, ``"german_high"``, ``"china_trunk"``.
        channel: A channel of the spectrum (``"vertical"``, ``"alignment"``, ``"cross_level"``,
            ``"gauge"``, or the per-rail channels of ``"china_trunk"``). Cross-level is the height
            difference z_left - z_right in m, gauge y_left - y_right in m.
        length_m: Length in m, > 0.
        spacing_m: Grid spacing in m, <= half the shortest wavelength.
        seed: Seed for ``numpy.random.default_rng``; a new seed gives an uncorrelated sample.
        wavelength_band_m: (shortest, longest) wavelength in m (default 1-50 m).

    Returns:
        The sample with its inputs.

    Raises:
        InputError: Unknown spectrum or channel, or a bad grid, band or seed.
    """
    psd_si(spectrum, channel, 1.0)  # validates the names before any work

    def func(f: FloatArray) -> FloatArray:
        return psd_si(spectrum, channel, f)

    x, z = sample_psd(func, length_m, spacing_m, seed, wavelength_band_m)
    return IrregularitySample(
        distance_m=readonly_array(x),
        value_m=readonly_array(z),
        spectrum=spectrum,
        channel=channel,
        length_m=float(length_m),
        spacing_m=float(spacing_m),
        seed=seed,
        wavelength_band_m=(float(wavelength_band_m[0]), float(wavelength_band_m[1])),
    )


def equal_energy_white_noise(
    length_m: float,
    spacing_m: float,
    seed: Seed,
    level: float = EQUAL_ENERGY_LEVEL_SEED,
    wavelength_band_m: tuple[float, float] = DEFAULT_WHITE_NOISE_BAND_M,
) -> WhiteNoiseSample:
    """Equal-energy white noise irregularity, seed Eq. 6-5/6-6 (section 6.5.2).

    A random-phase sample of P(f) = level / f^2 (one-sided, m^2/(cycle/m), f in cycles/m), i.e.
    P(f) f^2 = level for every f in the band (Eq. 6-5), P(1) = level (Eq. 6-6 times the seed's
    scaling 1e-12). Its variance is level * (1 / f_lo - 1 / f_hi) = level * (lambda_max -
    lambda_min) for a sample longer than lambda_max.

    Args:
        length_m: Length in m, > 0.
        spacing_m: Grid spacing in m, <= half the shortest wavelength.
        seed: Seed for ``numpy.random.default_rng``.
        level: P(1 cycle/m) in m^2/(cycle/m), > 0 (default 1e-12, the seed's value).
        wavelength_band_m: (shortest, longest) wavelength in m (default 0.08-5 m, the wheel's
            orders 1-40).

    Returns:
        The sample with its inputs.

    Raises:
        InputError: A bad level, grid, band or seed.
    """
    equal_energy_psd_si(1.0, level)  # validates the level

    def func(f: FloatArray) -> FloatArray:
        return equal_energy_psd_si(f, level)

    x, z = sample_psd(func, length_m, spacing_m, seed, wavelength_band_m)
    return WhiteNoiseSample(
        distance_m=readonly_array(x),
        value_m=readonly_array(z),
        length_m=float(length_m),
        spacing_m=float(spacing_m),
        seed=seed,
        level=float(level),
        wavelength_band_m=(float(wavelength_band_m[0]), float(wavelength_band_m[1])),
    )


def harmonic(
    length_m: float,
    spacing_m: float,
    wavelength_m: float,
    amplitude_m: float,
    phase_rad: float = 0.0,
) -> HarmonicProfile:
    """Harmonic irregularity z(x) = amplitude sin(2 pi x / wavelength + phase).

    The sine matches the OOR convention dr = A sin(O theta) of docs/conventions.md 6. For an exact
    order n of a wheel of circumference C use wavelength_m = C / n (seed 3.3.4.1, Eq. 3-6).

    Args:
        length_m: Length in m, > 0.
        spacing_m: Grid spacing in m, <= wavelength / 2.
        wavelength_m: Wavelength in m, > 0.
        amplitude_m: Amplitude (half the peak-to-peak) in m, finite, >= 0.
        phase_rad: Phase at x = 0 in rad.

    Returns:
        The profile with its inputs.

    Raises:
        InputError: Bad length, spacing, wavelength (or below 2 * spacing), amplitude or phase.
    """
    _, x = sample_grid(length_m, spacing_m)
    lam = positive_float("wavelength_m", wavelength_m)
    if lam < 2.0 * float(spacing_m) * (1.0 - 1e-12):
        raise InputError("wavelength_m", wavelength_m, f">= 2 * spacing_m = {2 * spacing_m} m")
    amp = float(amplitude_m)
    if not (math.isfinite(amp) and amp >= 0.0):
        raise InputError("amplitude_m", amplitude_m, "a finite amplitude >= 0 in m")
    phase = float(phase_rad)
    if not math.isfinite(phase):
        raise InputError("phase_rad", phase_rad, "a finite phase in rad")
    z = amp * np.sin(2.0 * math.pi * x / lam + phase)
    return HarmonicProfile(
        distance_m=readonly_array(x),
        value_m=readonly_array(z),
        spacing_m=float(spacing_m),
        length_m=float(length_m),
        wavelength_m=lam,
        amplitude_m=amp,
        phase_rad=phase,
    )


# --- sleeper passing ------------------------------------------------------------------------------


def _check_sleeper(sleeper_spacing_m: float, relative_amplitude: float, phase_rad: float) -> None:
    positive_float("sleeper_spacing_m", sleeper_spacing_m)
    eps = float(relative_amplitude)
    if not (math.isfinite(eps) and 0.0 <= eps < 1.0):
        raise InputError(
            "relative_amplitude", relative_amplitude, "0 <= eps < 1 (the stiffness stays > 0)"
        )
    if not math.isfinite(float(phase_rad)):
        raise InputError("phase_rad", phase_rad, "a finite phase in rad")


def sleeper_stiffness_factor(
    distance_m: npt.ArrayLike,
    *,
    relative_amplitude: float,
    sleeper_spacing_m: float = DEFAULT_SLEEPER_SPACING_M,
    phase_rad: float = 0.0,
) -> FloatArray:
    """Sleeper-passing multiplier of the support stiffness at any positions (seed 3.3.4.1, 3.3.7).

    k(x) = k0 * (1 + eps cos(2 pi x / a + phase)); this returns (1 + eps cos(...)). With phase 0
    the sleepers (stiffest points) are at x = 0, a, 2a, ... and mid-span (softest) at a/2 + j a.
    A wheel at speed V sees it at the sleeper passing frequency V / a. The wavelength a is fixed
    by the track and in general does not divide the wheel circumference (seed 3.3.4.1). The seed
    gives a = 0.6 m but no value of eps (its Simpack model puts the variation in the ballast force
    element); eps must be chosen (config) and stated.

    Args:
        distance_m: Contact positions x in m, any shape (e.g. the contact point over time).
        relative_amplitude: eps, the relative stiffness variation, 0 <= eps < 1.
        sleeper_spacing_m: a in m, > 0 (default 0.6 m, seed Table 7-1).
        phase_rad: Phase in rad.

    Returns:
        k(x) / k0, same shape as ``distance_m``, dimensionless, in [1 - eps, 1 + eps].

    Raises:
        InputError: Bad spacing, eps, phase or non-finite positions.
    """
    _check_sleeper(sleeper_spacing_m, relative_amplitude, phase_rad)
    x = np.asarray(distance_m, dtype=np.float64)
    if not np.all(np.isfinite(x)):
        raise InputError("distance_m", "non-finite values", "finite positions in m")
    a = float(sleeper_spacing_m)
    return 1.0 + float(relative_amplitude) * np.cos(2.0 * math.pi * x / a + float(phase_rad))


def sleeper_passing(
    length_m: float,
    spacing_m: float,
    *,
    relative_amplitude: float,
    sleeper_spacing_m: float = DEFAULT_SLEEPER_SPACING_M,
    phase_rad: float = 0.0,
) -> SleeperPassing:
    """Sleeper-passing stiffness factor on a uniform grid (see :func:`sleeper_stiffness_factor`).

    Args:
        length_m: Length in m, > 0.
        spacing_m: Grid spacing in m, <= sleeper_spacing_m / 2.
        relative_amplitude: eps, 0 <= eps < 1.
        sleeper_spacing_m: a in m (default 0.6 m).
        phase_rad: Phase in rad.

    Returns:
        The factor k(x) / k0 over distance with its parameters.

    Raises:
        InputError: Bad grid (or spacing above a / 2), eps or phase.
    """
    _check_sleeper(sleeper_spacing_m, relative_amplitude, phase_rad)
    _, x = sample_grid(length_m, spacing_m)
    if float(spacing_m) > 0.5 * float(sleeper_spacing_m) * (1.0 + 1e-12):
        raise InputError(
            "spacing_m", spacing_m, f"<= sleeper_spacing_m / 2 = {sleeper_spacing_m / 2}"
        )
    factor = sleeper_stiffness_factor(
        x,
        relative_amplitude=relative_amplitude,
        sleeper_spacing_m=sleeper_spacing_m,
        phase_rad=phase_rad,
    )
    return SleeperPassing(
        distance_m=readonly_array(x),
        stiffness_factor=readonly_array(factor),
        sleeper_spacing_m=float(sleeper_spacing_m),
        relative_amplitude=float(relative_amplitude),
        phase_rad=float(phase_rad),
    )


def sleeper_passing_frequency_hz(
    speed_mps: float, sleeper_spacing_m: float = DEFAULT_SLEEPER_SPACING_M
) -> float:
    """Sleeper passing frequency f = V / a in Hz.

    Args:
        speed_mps: Speed V in m/s, > 0.
        sleeper_spacing_m: a in m, > 0.

    Returns:
        V / a in Hz.

    Raises:
        InputError: Non-positive speed or spacing.
    """
    return positive_float("speed_mps", speed_mps) / positive_float(
        "sleeper_spacing_m", sleeper_spacing_m
    )
