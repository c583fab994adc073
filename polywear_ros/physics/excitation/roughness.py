"""Short-wave rail roughness: one-third octave spectra, CSV import, synthesis, contact filter.

The track irregularity spectra (:mod:`~polywear_ros.physics.excitation.spectra`) stop at 1 m
wavelength. Below, a rail is described by its *roughness*: the one-third octave band spectrum
of the running-surface height, L_k = 10 log10(r_k^2 / r0^2) in dB re r0 = 1 um, with r_k^2 the
mean square height in band k (EN 15610). Bands are base-10: band k is centred on the wavenumber
10^(k/10) 1/m (wavelength 10^(-k/10) m: 0.4 m is k = 4, 0.01 m is k = 20) and spans
10^((k -+ 1/2)/10) 1/m, as in
:func:`polywear_ros.physics.oor.spectrum.third_octave_band_edges_per_m`.

Sources of a :class:`RoughnessSpectrum` (docs/decisions.md D37):

* :func:`iso3095_spectrum`: the ISO 3095:2013 rail roughness limit (the reference track of the
  TSI Noise) shifted by ``offset_db`` (0 dB: a rail at the limit, a well-kept line; +10 dB: a
  rough line). The band levels are the project's reference table
  (/work/shared/reference/iso3095_rail_roughness_limit.csv, shipped as
  polywear_ros/physics/oor/data/iso3095_rail_roughness_limit.csv and read by
  :func:`polywear_ros.physics.oor.spectrum.iso3095_limit`): 17.1 dB at 0.4 m down to -11.0 dB
  at 3.15 mm. The standard itself could not be read here; the values are those of the seed's
  reference (its Figures 5-4 and 5-10), not checked against the printed standard.
* :func:`load_band_levels_csv`: measured band levels (wavelength or band centre, level in
  dB re 1 um).
* :func:`load_profile_csv` and :func:`profile_band_levels`: a measured height profile
  (distance, height), analysed into band levels (FFT band integration, Hann window).

Synthesis (:func:`rail_roughness`): random phases, one inverse real FFT per rail, the two rails
independent (seeds ``derive_seed(seed, "roughness_left")`` and ``..._right``). Within band k
the one-sided PSD is flat in wavenumber, S_k = r0^2 10^(L_k / 10) / (f_hi,k - f_lo,k), so the
band's mean square is exactly r0^2 10^(L_k/10); line j of the n-point grid (f_j = j / (n dx))
gets the power P_j = the integral of that piecewise-constant PSD over its bin
[(j - 1/2) df, (j + 1/2) df] (exact, from the cumulative integral) and the amplitude
sqrt(2 P_j). As for the long-wave samples (:mod:`~polywear_ros.physics.excitation.samples`),
the amplitudes are deterministic and the sample is periodic over its n points.

Contact filter (:func:`contact_filter_transfer`, docs/decisions.md D37): the wheel does not
follow roughness shorter than its contact patch. The dynamics here has a point contact, so the
rail roughness is averaged over the patch before it enters: the one-dimensional average over
the patch length 2a weighted by the Hertzian pressure p(x) ~ sqrt(1 - x^2 / a^2) (a the
semi-axis in the rolling direction). Its transfer is the Fourier transform of the normalised
semi-ellipse,

    H(k a) = 2 J1(k a) / (k a),   k = 2 pi / lambda,

the "simple average" of Remington (J. Acoust. Soc. Am. 81 (1987) 1805-1823) as discussed by
Thompson (Railway Noise and Vibration, Elsevier 2009, ch. 5) and Ford and Thompson (J. Sound
Vib. 293 (2006) 807-818); only their abstracts could be read here, so the attribution is as
remembered, while the formula is checked against a quadrature of the weighted average in
test/test_excitation_roughness.py. It is real and changes sign beyond its first zero
(k a = 3.8317); the filtered profile is the convolution with the pressure weighting, so the
sign is applied, not only the magnitude.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Final, Literal

import numpy as np
import numpy.typing as npt
from scipy import fft as sp_fft
from scipy import special

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_float, positive_float
from polywear_ros.physics.excitation.samples import (
    Seed,
    check_seed,
    derive_seed,
    random_phases,
    sample_grid,
    synthesize,
)
from polywear_ros.physics.excitation.track import TrackIrregularity
from polywear_ros.physics.oor.profile import VALUE_UNIT_TO_M, read_two_columns
from polywear_ros.physics.oor.spectrum import iso3095_limit, third_octave_band_edges_per_m

__all__ = [
    "BAND_INDEX_RANGE",
    "DEFAULT_CONTACT_SEMI_LENGTH_M",
    "DEFAULT_ROUGHNESS_BAND_M",
    "DEFAULT_ROUGHNESS_SPACING_M",
    "ISO3095_BAND_RANGE_M",
    "ROUGHNESS_REFERENCE_M",
    "ROUGHNESS_SOURCES",
    "RailRoughness",
    "RoughnessProfile",
    "RoughnessSpectrum",
    "add_rail_roughness",
    "apply_contact_filter",
    "band_index",
    "band_range",
    "contact_filter_transfer",
    "iso3095_spectrum",
    "load_band_levels_csv",
    "load_profile_csv",
    "profile_band_levels",
    "rail_roughness",
    "resolved_shortest_wavelength_m",
    "roughness_spectrum",
    "track_with_roughness",
    "write_band_levels_csv",
    "write_profile_csv",
]

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]

ROUGHNESS_REFERENCE_M: Final = 1e-6
"""Reference r0 of the roughness levels, m (dB re 1 um)."""
BAND_INDEX_RANGE: Final = (0, 30)
"""Band indices accepted in a spectrum: k = 0 (1 m) .. 30 (1 mm)."""
ISO3095_BAND_RANGE_M: Final = (0.00315, 0.4)
"""Nominal band centres (shortest, longest) of the ISO 3095 limit table, m."""
DEFAULT_ROUGHNESS_BAND_M: Final = (0.01, 0.4)
"""Default synthesis band (shortest, longest nominal band centre), m: the ISO 3095 table from its
longest band (0.4 m, next to the 1 m lower end of the long-wave spectra and the P2 range) down
to 0.01 m, where the contact filter of the default patch is past its first zero (docs D37)."""
DEFAULT_ROUGHNESS_SPACING_M: Final = 0.001
"""Default grid of the rough track, m: 10 points per 0.01 m wavelength (the dynamics reads the
track by linear interpolation, whose transfer sinc^2(dx / lambda) is -0.3 dB at 0.01 m)."""
DEFAULT_CONTACT_SEMI_LENGTH_M: Final = 0.0086
"""Hertz semi-axis a in the rolling direction at the locomotive's 122 kN wheel load, m
(config/locomotive.yaml, MODELS.md: a = 8.6 mm, b = 6.6 mm)."""
ROUGHNESS_SOURCES: Final = ("none", "iso3095", "csv_bands", "csv_profile")
"""Names accepted by :func:`roughness_spectrum`."""

_NEAR_BAND: Final = 0.1  # a wavelength within 0.1 band of a centre is that band
_LEVEL_RANGE_DB: Final = (-60.0, 60.0)  # 1 nm .. 1 mm RMS per band
_PLAUSIBLE_RMS_M: Final = (1e-9, 2e-3)


@dataclass(frozen=True)
class RoughnessSpectrum:
    """A one-third octave band roughness spectrum (module docstring for the bands).

    Attributes:
        band_index: Band indices k (increasing, i.e. decreasing wavelength), centre 10^(-k/10) m.
        level_db: Band levels in dB re 1 um, one per band.
        source: Where it came from (e.g. ``"ISO 3095 + 3 dB"``, a file path).
    """

    band_index: tuple[int, ...]
    level_db: tuple[float, ...]
    source: str = ""

    def __post_init__(self) -> None:
        k = np.asarray(self.band_index)
        if k.ndim != 1 or k.size == 0 or len(self.level_db) != k.size:
            raise InputError("band_index", self.band_index, "one or more bands, one level per band")
        lo, hi = BAND_INDEX_RANGE
        if np.any(np.diff(k) <= 0) or k[0] < lo or k[-1] > hi:
            raise InputError(
                "band_index", self.band_index, f"strictly increasing band indices in {lo}..{hi}"
            )
        lv = np.asarray(self.level_db, dtype=np.float64)
        if not np.all(np.isfinite(lv)):
            raise InputError("level_db", self.level_db, "finite levels in dB re 1 um")

    @property
    def centre_wavelength_m(self) -> FloatArray:
        """Exact band centre wavelengths 10^(-k/10), m."""
        return 10.0 ** (-np.asarray(self.band_index, dtype=np.float64) / 10.0)

    @property
    def band_power_m2(self) -> FloatArray:
        """Mean square height per band, r0^2 10^(L/10), m^2."""
        return ROUGHNESS_REFERENCE_M**2 * 10.0 ** (np.asarray(self.level_db) / 10.0)

    def within(self, wavelength_band_m: tuple[float, float]) -> RoughnessSpectrum:
        """The bands whose centre lies in (shortest, longest) wavelength, m (within 0.1 band).

        Raises:
            InputError: No band of the spectrum in the range.
        """
        k_lo, k_hi = band_range(wavelength_band_m)
        keep = [i for i, k in enumerate(self.band_index) if k_lo <= k <= k_hi]
        if not keep:
            raise InputError(
                "wavelength_band_m",
                wavelength_band_m,
                f"a range that holds bands of {self.source or 'the spectrum'} "
                f"({self.centre_wavelength_m[-1]:.4g}..{self.centre_wavelength_m[0]:.4g} m)",
            )
        return RoughnessSpectrum(
            tuple(self.band_index[i] for i in keep),
            tuple(self.level_db[i] for i in keep),
            self.source,
        )


@dataclass(frozen=True, eq=False)
class RailRoughness:
    """Roughness of both rails on one uniform grid (see :func:`rail_roughness`).

    Attributes:
        distance_m: Grid x_m = m * spacing_m, read-only.
        left_m: Height of the left rail's roughness, m (> 0 lifts the wheel), read-only.
        right_m: The right rail, independent of the left, read-only.
        spacing_m: Grid spacing, m.
        spectrum: The requested spectrum (the bands synthesised).
        seed: Base seed.
        contact_semi_length_m: a of the contact filter applied, m (0: unfiltered).
    """

    distance_m: FloatArray
    left_m: FloatArray
    right_m: FloatArray
    spacing_m: float
    spectrum: RoughnessSpectrum
    seed: Seed
    contact_semi_length_m: float = 0.0


# --- bands ----------------------------------------------------------------------------------


def band_index(wavelength_m: float) -> int:
    """Index k of the one-third octave band whose centre is a wavelength (nominal or exact).

    Args:
        wavelength_m: Band centre wavelength, m, e.g. 0.4, 0.315 or 10^-0.5.

    Returns:
        k with 10^(-k/10) within 0.1 band of the wavelength.

    Raises:
        InputError: Not a finite wavelength > 0, or not within 0.1 band of a band centre.
    """
    wl = positive_float("wavelength_m", wavelength_m)
    x = -10.0 * math.log10(wl)
    k = round(x)
    if abs(x - k) > _NEAR_BAND:
        raise InputError(
            "wavelength_m",
            wavelength_m,
            "a one-third octave band centre (10^(-k/10) m or its nominal value, e.g. 0.4, "
            "0.315, 0.25 ... 0.01 m)",
        )
    return k


def band_range(
    wavelength_band_m: tuple[float, float], name: str = "wavelength_band_m"
) -> tuple[int, int]:
    """Band indices (first, last) whose centres lie in a (shortest, longest) wavelength range.

    A centre within 0.1 band outside the range still counts (so nominal values such as 0.4 or
    0.01 m give their own band).

    Args:
        wavelength_band_m: (shortest, longest) wavelength, m, 0 < shortest <= longest.
        name: Input name used in errors.

    Returns:
        (k_first, k_last), k_first = the longest band; empty (k_first > k_last) if no centre
        lies in the range.

    Raises:
        InputError: Not two finite wavelengths with 0 < shortest <= longest.
    """
    try:
        short, long_ = (float(v) for v in wavelength_band_m)
    except (TypeError, ValueError):
        raise InputError(name, wavelength_band_m, "(shortest, longest) wavelength in m") from None
    if not (math.isfinite(short) and math.isfinite(long_) and 0.0 < short <= long_):
        raise InputError(name, wavelength_band_m, "finite 0 < shortest <= longest, in m")
    k_first = math.ceil(-10.0 * math.log10(long_) - _NEAR_BAND)
    k_last = math.floor(-10.0 * math.log10(short) + _NEAR_BAND)
    return k_first, k_last


def iso3095_spectrum(
    offset_db: float = 0.0,
    wavelength_band_m: tuple[float, float] = DEFAULT_ROUGHNESS_BAND_M,
) -> RoughnessSpectrum:
    """The ISO 3095:2013 rail roughness limit shifted by ``offset_db`` (module docstring).

    Args:
        offset_db: Level over the limit, dB (0: at the limit; issue 12 asks for 0-10 dB).
        wavelength_band_m: (shortest, longest) band centre kept, m, within the table's
            0.00315-0.4 m (default 0.01-0.4 m).

    Returns:
        The bands of the table within the range, levels limit + offset in dB re 1 um.

    Raises:
        InputError: A non-finite offset (or outside -40..+60 dB), or a range outside the table.
    """
    off = finite_float("offset_db", offset_db, "an offset in dB", minimum=-40.0, maximum=60.0)
    k_lo, k_hi = band_range(wavelength_band_m)
    t_lo, t_hi = band_range(ISO3095_BAND_RANGE_M)
    if not (t_lo <= k_lo <= k_hi <= t_hi):
        raise InputError(
            "wavelength_band_m",
            wavelength_band_m,
            f"(shortest, longest) band centres within the ISO 3095 table "
            f"{ISO3095_BAND_RANGE_M[0]}..{ISO3095_BAND_RANGE_M[1]} m",
        )
    k = np.arange(k_lo, k_hi + 1)
    level = iso3095_limit(10.0 ** (-k / 10.0)) + off
    sign = "+" if off >= 0 else "-"
    return RoughnessSpectrum(
        tuple(int(v) for v in k),
        tuple(float(v) for v in level),
        f"ISO 3095 limit {sign} {abs(off):g} dB",
    )


# --- contact filter -------------------------------------------------------------------------


def contact_filter_transfer(wavelength_m: npt.ArrayLike, semi_length_m: float) -> FloatArray:
    """Transfer of the Hertzian-pressure-weighted patch average, H = 2 J1(k a) / (k a).

    Args:
        wavelength_m: Roughness wavelength(s) lambda, m, > 0 (k = 2 pi / lambda).
        semi_length_m: Contact semi-axis a in the rolling direction, m, >= 0 (0: H = 1).

    Returns:
        H, dimensionless, the shape of ``wavelength_m`` (1 at long wavelengths, first zero at
        k a = 3.8317, negative between the first and second zero).

    Raises:
        InputError: Wavelengths not finite and > 0, or a negative or non-finite a.
    """
    wl = np.asarray(wavelength_m, dtype=np.float64)
    if not np.all(np.isfinite(wl)) or np.any(wl <= 0):
        raise InputError("wavelength_m", wavelength_m, "finite wavelengths > 0 m")
    a = finite_float("semi_length_m", semi_length_m, "a semi-axis >= 0 in m", minimum=0.0)
    return _transfer_of_wavenumber(2.0 * math.pi / wl, a)


def _transfer_of_wavenumber(k_radpm: npt.ArrayLike, a: float) -> FloatArray:
    x = np.asarray(k_radpm, dtype=np.float64) * a
    small = np.abs(x) < 1e-6
    safe = np.where(small, 1.0, x)
    return np.where(small, 1.0 - x * x / 8.0, 2.0 * special.j1(safe) / safe)


def apply_contact_filter(
    height_m: npt.ArrayLike, spacing_m: float, semi_length_m: float, *, periodic: bool = False
) -> FloatArray:
    """A profile averaged over the contact patch (filter of :func:`contact_filter_transfer`).

    Applied in the wavenumber domain (one FFT): periodic, or, by default, on the profile
    zero-padded by more than the patch length so that the ends do not wrap (the first and last
    a of the result then see the zero padding, as a wheel rolling onto the profile would).

    Args:
        height_m: Profile on a uniform grid, m.
        spacing_m: Grid spacing, m.
        semi_length_m: a, m (0: the profile is returned unchanged).
        periodic: Treat the profile as one period (e.g. a random-phase sample).

    Returns:
        The filtered profile, m, the shape of ``height_m``.

    Raises:
        InputError: A profile that is not a finite 1-D array of >= 2 points, a bad spacing or a.
    """
    z = np.asarray(height_m, dtype=np.float64)
    if z.ndim != 1 or z.size < 2 or not np.all(np.isfinite(z)):
        raise InputError("height_m", f"array of shape {z.shape}", "a finite 1-D profile")
    dx = positive_float("spacing_m", spacing_m)
    a = finite_float("semi_length_m", semi_length_m, "a semi-axis >= 0 in m", minimum=0.0)
    if a == 0.0:
        return z.copy()
    n = z.size if periodic else z.size + 2 * math.ceil(a / dx) + 2
    spec = np.fft.rfft(z, n)
    k = 2.0 * math.pi * np.fft.rfftfreq(n, dx)
    return np.fft.irfft(spec * _transfer_of_wavenumber(k, a), n)[: z.size]


# --- synthesis ------------------------------------------------------------------------------


def _line_powers(spectrum: RoughnessSpectrum, n: int, dx: float) -> tuple[IntArray, FloatArray]:
    """Lines j and their powers P_j (m^2) of the piecewise-constant band PSD (exact)."""
    lo, hi = third_octave_band_edges_per_m(np.asarray(spectrum.band_index))
    power = spectrum.band_power_m2
    # cumulative integral of the piecewise-constant PSD at every band edge (contiguous or not)
    edges = np.concatenate([lo, hi])
    order = np.argsort(edges)
    edges = edges[order]
    cumulative = np.zeros(edges.size)
    # density between consecutive edges: the band's PSD where inside a band, else 0
    mids = 0.5 * (edges[:-1] + edges[1:])
    inside = (mids[:, None] >= lo[None, :]) & (mids[:, None] < hi[None, :])
    seg_psd = (inside * (power / (hi - lo))[None, :]).sum(axis=1)
    cumulative[1:] = np.cumsum(seg_psd * np.diff(edges))
    df = 1.0 / (n * dx)
    j_max = (n - 1) // 2
    j_first = max(1, math.floor(lo[0] / df + 0.5))
    j_last = min(j_max, math.ceil(hi[-1] / df - 0.5))
    if j_last < j_first:
        raise InputError(
            "length_m",
            n * dx,
            f"a sample longer than the longest band (> {1.0 / lo[0]:.4g} m) on a grid finer "
            f"than half the shortest ({0.5 / hi[-1]:.4g} m)",
        )
    j = np.arange(j_first, j_last + 1, dtype=np.int64)
    cum = np.interp(np.concatenate([(j - 0.5) * df, (j + 0.5) * df]), edges, cumulative)
    p = cum[j.size :] - cum[: j.size]
    keep = p > 0.0
    return j[keep], p[keep]


def rail_roughness(
    spectrum: RoughnessSpectrum,
    length_m: float,
    spacing_m: float = DEFAULT_ROUGHNESS_SPACING_M,
    seed: Seed = 0,
    *,
    contact_semi_length_m: float = 0.0,
    periodic: bool = True,
) -> RailRoughness:
    """Random roughness of both rails with a given band spectrum (module docstring).

    Args:
        spectrum: The band levels (e.g. :func:`iso3095_spectrum`); every band is synthesised.
        length_m: Length, m (longer than the longest band's wavelength; the sample is periodic
            over its n = floor(length / spacing) + 1 points).
        spacing_m: Grid spacing, m, at most half the shortest band's lower edge wavelength.
        seed: Base seed; the rails use ``derive_seed(seed, "roughness_left")`` and
            ``derive_seed(seed, "roughness_right")`` (independent rails).
        contact_semi_length_m: a of the contact filter, m; 0 (default) gives the rail's own
            roughness, a > 0 the roughness as the point contact of the dynamics should see it.
        periodic: True (default): the sample is periodic over its n points and its band mean
            squares are exactly the spectrum's. False: it is synthesised over the next
            FFT-friendly length N >= n (``scipy.fft.next_fast_len``) and cut to n points, which
            is up to 5x faster for an n with large prime factors (1 km at 1 mm: n = 1000001 =
            101 x 9901) at the price of band levels that hold only statistically (within
            ~0.1 dB for 1 km).

    Returns:
        Both rails' roughness.

    Raises:
        InputError: A bad spectrum, grid, seed or semi-axis, or a grid too coarse for the
            shortest band.
    """
    check_seed(seed)
    n, x = sample_grid(length_m, spacing_m)
    dx = float(spacing_m)
    a = finite_float("contact_semi_length_m", contact_semi_length_m, "a >= 0 in m", minimum=0.0)
    _, f_top = third_octave_band_edges_per_m(spectrum.band_index[-1])
    if float(f_top) * 2.0 * dx > 1.0 + 1e-12:
        raise InputError(
            "spacing_m",
            spacing_m,
            f"<= half the shortest band's edge wavelength, {0.5 / float(f_top):.4g} m "
            f"(band centre {spectrum.centre_wavelength_m[-1]:.4g} m)",
        )
    n_fft = n if periodic else int(sp_fft.next_fast_len(n, real=True))
    j, p = _line_powers(spectrum, n_fft, dx)
    amp = np.sqrt(2.0 * p)
    if a > 0.0:
        amp = amp * _transfer_of_wavenumber(2.0 * math.pi * j / (n_fft * dx), a)
    rails = []
    for name in ("roughness_left", "roughness_right"):
        phases = random_phases(np.random.default_rng(derive_seed(seed, name)), n_fft)
        rails.append(synthesize(n_fft, j, amp * np.exp(1j * phases[j - 1]))[:n])
    return RailRoughness(
        distance_m=readonly_array(x),
        left_m=readonly_array(rails[0]),
        right_m=readonly_array(rails[1]),
        spacing_m=dx,
        spectrum=spectrum,
        seed=seed,
        contact_semi_length_m=a,
    )


def resolved_shortest_wavelength_m(
    speed_mps: float, dt_s: float, *, steps_per_period: float = 4.0
) -> float:
    """Shortest wavelength the fixed-step integration resolves at a speed: steps x V x dt.

    The excitation frequency V / lambda must stay below the Nyquist frequency 1 / (2 dt) of the
    integration (``steps_per_period=2``); the default asks for 4 steps per period (half the
    Nyquist frequency), since RK4 at 2 steps per period and the linear interpolation of the
    track between grid points do not follow such a signal (docs/decisions.md D37).

    Args:
        speed_mps: Highest speed V of the run, m/s, > 0.
        dt_s: Integration step, s, > 0.
        steps_per_period: Integration steps per period of the shortest wavelength, >= 2.

    Returns:
        The shortest wavelength to synthesise, m.

    Raises:
        InputError: A non-positive speed or step, or fewer than 2 steps per period.
    """
    v = positive_float("speed_mps", speed_mps)
    dt = positive_float("dt_s", dt_s)
    steps = finite_float("steps_per_period", steps_per_period, ">= 2", minimum=2.0)
    return steps * v * dt


# --- combination with the long-wave track ---------------------------------------------------


def add_rail_roughness(
    track: TrackIrregularity,
    spectrum: RoughnessSpectrum,
    seed: Seed,
    *,
    spacing_m: float = DEFAULT_ROUGHNESS_SPACING_M,
    contact_semi_length_m: float = DEFAULT_CONTACT_SEMI_LENGTH_M,
    periodic: bool = False,
) -> TrackIrregularity:
    """The track with the contact-filtered roughness added to both vertical rails.

    The long-wave channels are interpolated linearly onto the fine grid (their wavelengths are
    >= 16 of their own spacings, so the interpolation changes them by < 1 %); the two rails get
    independent roughness (:func:`rail_roughness` with ``contact_semi_length_m``); the lateral
    channels get no roughness (the roughness is a vertical height). The sum goes in
    ``vertical_left_m`` and ``vertical_right_m``.

    Args:
        track: The long-wave track, starting at any distance, on a uniform grid whose spacing is
            an integer multiple of ``spacing_m``.
        spectrum: Band levels of the roughness.
        seed: Base seed of the roughness (e.g. ``derive_seed(track_seed, "rail_roughness")``).
        spacing_m: Grid of the result, m.
        contact_semi_length_m: a of the contact filter, m (0: none).
        periodic: The track is one period of a periodic sample (random-phase samples are): the
            result then covers that period (n x the track spacing) and is periodic too, for a
            track that is repeated without a seam. False (default): the roughness is drawn
            with ``rail_roughness(..., periodic=False)`` (a fast FFT length, cut).

    Returns:
        A new TrackIrregularity on the fine grid (the same start distance, spectrum name
        ``"<spectrum> + rail roughness (<source>)"``).

    Raises:
        InputError: A spacing that does not divide the track's, or a bad spectrum or seed.
    """
    dx = positive_float("spacing_m", spacing_m)
    ratio = track.spacing_m / dx
    r = round(ratio)
    if r < 1 or abs(ratio - r) > 1e-6 * max(1.0, ratio):
        raise InputError(
            "spacing_m",
            spacing_m,
            f"a divisor of the track spacing {track.spacing_m:g} m (an integer ratio)",
        )
    n = int(track.distance_m.shape[0])
    m = n * r if periodic else (n - 1) * r + 1
    x0 = float(track.distance_m[0])
    rel = np.arange(m, dtype=np.float64) * dx
    grid = x0 + rel
    rough = rail_roughness(
        spectrum,
        (m - 1) * dx + 1e-9 * dx,
        dx,
        seed,
        contact_semi_length_m=contact_semi_length_m,
        periodic=periodic,
    )
    xp = np.asarray(track.distance_m) - x0
    period = n * track.spacing_m if periodic else None

    def fine(values: FloatArray) -> FloatArray:
        return np.interp(rel, xp, np.asarray(values), period=period)

    return TrackIrregularity(
        distance_m=readonly_array(grid),
        vertical_left_m=readonly_array(fine(track.vertical_left_m) + rough.left_m),
        vertical_right_m=readonly_array(fine(track.vertical_right_m) + rough.right_m),
        lateral_left_m=readonly_array(fine(track.lateral_left_m)),
        lateral_right_m=readonly_array(fine(track.lateral_right_m)),
        spacing_m=dx,
        start_distance_m=x0,
        spectrum=f"{track.spectrum} + rail roughness ({spectrum.source})",
        seed=track.seed,
        wavelength_band_m=track.wavelength_band_m,
        include=track.include,
    )


# --- analysis -------------------------------------------------------------------------------


def profile_band_levels(
    height_m: npt.ArrayLike,
    spacing_m: float,
    *,
    window: Literal["hann", "none"] = "hann",
    band_range_m: tuple[float, float] | None = None,
) -> RoughnessSpectrum:
    """One-third octave band levels of a height profile by FFT band integration (EN 15610 way).

    The profile (mean and linear trend removed) is windowed (Hann, power-normalised, for a
    measured record; ``"none"`` for one period of a periodic sample), its one-sided periodogram
    P_j = 2 |Z_j|^2 / (n^2 mean(w^2)) is the mean square per line j / (n dx), and each band
    takes every line by the share of the line's bin [(j - 1/2), (j + 1/2)] / (n dx) inside it:
    L_k = 10 log10(sum_j share_kj P_j / r0^2).

    Args:
        height_m: Profile on a uniform grid, m (>= 16 points).
        spacing_m: Grid spacing, m.
        window: ``"hann"`` (default) or ``"none"``.
        band_range_m: (shortest, longest) band centre to return, m; default: the bands whose
            centre wavelength is within 4 grid spacings and a quarter of the record length.

    Returns:
        The band levels (``source="profile analysis"``); a band with no energy is left out.

    Raises:
        InputError: A bad profile, spacing, window or range (or none of its bands resolved).
    """
    z = np.asarray(height_m, dtype=np.float64)
    if z.ndim != 1 or z.size < 16 or not np.all(np.isfinite(z)):
        raise InputError("height_m", f"array of shape {z.shape}", "a finite 1-D profile, >= 16 pts")
    dx = positive_float("spacing_m", spacing_m)
    if window not in ("hann", "none"):
        raise InputError("window", window, "'hann' or 'none'")
    n = z.size
    t = np.arange(n, dtype=np.float64)
    if window == "hann":
        z = z - np.polyval(np.polyfit(t, z, 1), t)
        w = 0.5 - 0.5 * np.cos(2.0 * math.pi * (t + 0.5) / n)
    else:
        z = z - z.mean()
        w = np.ones(n)
    spec = np.fft.rfft(z * w)
    p = 2.0 * np.abs(spec) ** 2 / (n * n * float(np.mean(w * w)))
    p[0] = 0.0
    if n % 2 == 0:
        p[-1] *= 0.5
    length = n * dx
    if band_range_m is None:
        k_lo = math.ceil(-10.0 * math.log10(0.25 * length))
        k_hi = math.floor(-10.0 * math.log10(4.0 * dx))
    else:
        k_lo, k_hi = band_range(band_range_m, "band_range_m")
    k_lo = max(k_lo, BAND_INDEX_RANGE[0])
    k_hi = min(k_hi, BAND_INDEX_RANGE[1])
    if k_hi < k_lo:
        raise InputError(
            "band_range_m", band_range_m, "bands the record resolves (4 spacings .. length / 4)"
        )
    k = np.arange(k_lo, k_hi + 1)
    lo, hi = third_octave_band_edges_per_m(k)
    j = np.arange(p.size, dtype=np.float64)
    df = 1.0 / length
    overlap = np.minimum(hi[:, None], (j[None, :] + 0.5) * df) - np.maximum(
        lo[:, None], (j[None, :] - 0.5) * df
    )
    energy = (np.clip(overlap, 0.0, None) / df) @ p
    used = energy > 0.0
    level = 10.0 * np.log10(energy[used] / ROUGHNESS_REFERENCE_M**2)
    return RoughnessSpectrum(
        tuple(int(v) for v in k[used]), tuple(float(v) for v in level), "profile analysis"
    )


# --- CSV ------------------------------------------------------------------------------------

_WAVELENGTH_UNITS: Final = {"m": 1.0, "cm": 1e-2, "mm": 1e-3}


def load_band_levels_csv(
    path: str | Path,
    *,
    wavelength_unit: Literal["m", "cm", "mm"] = "m",
    wavelength_column: int | str = 0,
    level_column: int | str = 1,
    delimiter: str = ",",
) -> RoughnessSpectrum:
    """Measured roughness band levels from CSV: band centre wavelength, level in dB re 1 um.

    The file is read with the checks of the OOR import
    (:func:`polywear_ros.physics.oor.profile.read_two_columns`: comments ``#``, an optional
    header, columns by index or name, every cell a finite number, the line named on error).
    The rows may run in either direction (increasing or decreasing wavelength) but must be
    strictly monotonic; every wavelength must be a one-third octave band centre (nominal or
    exact, within 0.1 band) between 1 m and 1 mm; levels must lie in -60..+60 dB re 1 um
    (1 nm .. 1 mm RMS per band).

    Args:
        path: CSV file (e.g. written by :func:`write_band_levels_csv`).
        wavelength_unit: Unit of the wavelength column: ``"m"``, ``"cm"`` or ``"mm"``.
        wavelength_column: Index or header name of the wavelength column.
        level_column: Index or header name of the level column.
        delimiter: Field delimiter.

    Returns:
        The spectrum (``source`` = the path).

    Raises:
        InputError: Unreadable file or cells, a repeated or non-monotonic wavelength, a
            wavelength that is not a band centre or outside 1 mm .. 1 m (with a unit hint), or a
            level outside the plausible range (a unit hint: dB re 1 m is about -120 dB).
    """
    if wavelength_unit not in _WAVELENGTH_UNITS:
        raise InputError("wavelength_unit", wavelength_unit, "'m', 'cm' or 'mm'")
    p = Path(path)
    raw_wl, level = read_two_columns(p, wavelength_column, level_column, delimiter)
    wl = raw_wl * _WAVELENGTH_UNITS[wavelength_unit]
    where = str(p)
    if np.any(wl <= 0):
        raise InputError(f"{where}: wavelength", float(wl[wl <= 0][0]), "wavelengths > 0")
    steps = np.diff(wl)
    if wl.size > 1 and not (np.all(steps > 0) or np.all(steps < 0)):
        raise InputError(
            f"{where}: wavelength", "not strictly monotonic", "one row per band, in order"
        )
    top, bottom = 10.0 ** (-BAND_INDEX_RANGE[0] / 10.0), 10.0 ** (-BAND_INDEX_RANGE[1] / 10.0)
    bad = (wl > top * 1.03) | (wl < bottom / 1.03)
    if np.any(bad):
        v = float(raw_wl[bad][0])
        raise InputError(
            f"{where}: wavelength",
            v,
            f"band centres within {bottom:g}..{top:g} m after wavelength_unit="
            f"{wavelength_unit!r} (cm or mm read as m? pass wavelength_unit)",
        )
    try:
        k = np.array([band_index(float(v)) for v in wl])
    except InputError as exc:
        raise InputError(f"{where}: wavelength", exc.value, exc.expected) from None
    lo, hi = _LEVEL_RANGE_DB
    off = (level < lo) | (level > hi)
    if np.any(off):
        raise InputError(
            f"{where}: level",
            float(level[off][0]),
            f"a level in dB re 1 um within {lo:g}..{hi:g} (dB re 1 m would be 120 dB lower)",
        )
    order = np.argsort(k)
    return RoughnessSpectrum(
        tuple(int(v) for v in k[order]), tuple(float(v) for v in level[order]), where
    )


def write_band_levels_csv(path: str | Path, spectrum: RoughnessSpectrum) -> Path:
    """Write band levels as CSV (``wavelength_m,level_db``, exact centres, full precision).

    Args:
        path: Output file.
        spectrum: The spectrum.

    Returns:
        The path written.
    """
    p = Path(path)
    lines = [
        f"# rail roughness, one-third octave bands; level in dB re 1 um; {spectrum.source}",
        "wavelength_m,level_db",
    ]
    lines += [
        f"{wl!r},{lv!r}"
        for wl, lv in zip(spectrum.centre_wavelength_m.tolist(), spectrum.level_db, strict=True)
    ]
    p.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return p


@dataclass(frozen=True, eq=False)
class RoughnessProfile:
    """A measured roughness profile on a uniform grid (see :func:`load_profile_csv`).

    Attributes:
        distance_m: Track distance, increasing in the direction of travel, m, read-only.
        height_m: Height, m, read-only.
        spacing_m: Grid spacing, m.
        path: The file read.
    """

    distance_m: FloatArray
    height_m: FloatArray
    spacing_m: float
    path: str


def load_profile_csv(
    path: str | Path,
    *,
    distance_unit: Literal["m", "mm", "um"] = "m",
    value_unit: Literal["m", "mm", "um"] = "um",
    direction: Literal["with_travel", "against_travel"] = "with_travel",
    distance_column: int | str = 0,
    value_column: int | str = 1,
    delimiter: str = ",",
    spacing_m: float | None = None,
    min_points: int = 64,
) -> RoughnessProfile:
    """A measured rail roughness profile (distance, height) from CSV, on a uniform grid.

    The checks follow the OOR import (:func:`polywear_ros.physics.oor.profile.load_oor_csv`):
    cells by :func:`~polywear_ros.physics.oor.profile.read_two_columns`; units converted with the
    same unit table; the distance strictly monotonic (either way); ``direction`` says how the
    record's distance relates to the direction of travel (``"against_travel"``: a trolley run
    the other way; the profile is mirrored, x -> -x); the RMS height within 1 nm .. 2 mm (else
    the value unit looks wrong). The result is resampled linearly onto ``spacing_m`` (default
    the median step, which keeps an evenly sampled record as it is).

    Args:
        path: CSV file (e.g. written by :func:`write_profile_csv`).
        distance_unit: ``"m"``, ``"mm"`` or ``"um"``.
        value_unit: Unit of the height: ``"m"``, ``"mm"`` or ``"um"`` (default um).
        direction: ``"with_travel"`` or ``"against_travel"``.
        distance_column: Index or header name of the distance.
        value_column: Index or header name of the height.
        delimiter: Field delimiter.
        spacing_m: Output spacing, m (default: the median step).
        min_points: Fewest rows accepted.

    Returns:
        The profile, distance from 0 increasing with travel.

    Raises:
        InputError: Bad options, unreadable cells, too few rows, a repeated or non-monotonic
            distance, or an implausible RMS height (wrong unit).
    """
    for name, unit in (("distance_unit", distance_unit), ("value_unit", value_unit)):
        if unit not in VALUE_UNIT_TO_M:
            raise InputError(name, unit, "'m', 'mm' or 'um'")
    if direction not in ("with_travel", "against_travel"):
        raise InputError("direction", direction, "'with_travel' or 'against_travel'")
    p = Path(path)
    raw_x, raw_z = read_two_columns(p, distance_column, value_column, delimiter)
    where = str(p)
    if raw_x.size < min_points:
        raise InputError(where, f"{raw_x.size} data rows", f"at least {min_points} samples")
    x = raw_x * VALUE_UNIT_TO_M[distance_unit]
    z = raw_z * VALUE_UNIT_TO_M[value_unit]
    steps = np.diff(x)
    if not (np.all(steps > 0) or np.all(steps < 0)):
        i = int(np.flatnonzero(np.sign(steps) != np.sign(steps[0]))[0]) + 1
        raise InputError(
            f"{where}: distance", float(raw_x[i]), "strictly monotonic distances (no repeat)"
        )
    if direction == "against_travel":
        x = -x
    order = np.argsort(x)
    x, z = x[order] - x[order][0], z[order]
    rms = float(np.sqrt(np.mean((z - z.mean()) ** 2)))
    lo, hi = _PLAUSIBLE_RMS_M
    if rms > 0.0 and not (lo <= rms <= hi):
        raise InputError(
            f"{where}: height",
            f"RMS {rms:.3g} m with value_unit={value_unit!r}",
            f"an RMS roughness within {lo:g}..{hi:g} m (wrong value_unit?)",
        )
    dx = (
        float(np.median(np.diff(x)))
        if spacing_m is None
        else positive_float("spacing_m", spacing_m)
    )
    n = math.floor(x[-1] / dx + 1e-9) + 1
    grid = np.arange(n, dtype=np.float64) * dx
    return RoughnessProfile(
        distance_m=readonly_array(grid),
        height_m=readonly_array(np.interp(grid, x, z)),
        spacing_m=dx,
        path=where,
    )


def write_profile_csv(path: str | Path, distance_m: npt.ArrayLike, height_m: npt.ArrayLike) -> Path:
    """Write a profile as CSV: ``distance_m,height_um`` (height in um, full precision).

    Args:
        path: Output file.
        distance_m: Distances, m.
        height_m: Heights, m.

    Returns:
        The path written.
    """
    p = Path(path)
    x = np.asarray(distance_m, dtype=np.float64)
    z = np.asarray(height_m, dtype=np.float64) / ROUGHNESS_REFERENCE_M
    body = "\n".join(f"{a!r},{b!r}" for a, b in zip(x.tolist(), z.tolist(), strict=True))
    p.write_text(
        "# rail roughness profile; distance with travel in m, height in um\n"
        "distance_m,height_um\n" + body + "\n",
        encoding="utf-8",
    )
    return p


def roughness_spectrum(
    source: str,
    *,
    offset_db: float = 0.0,
    csv_path: str | Path = "",
    wavelength_band_m: tuple[float, float] = DEFAULT_ROUGHNESS_BAND_M,
    csv_units: Sequence[str] = (),
) -> RoughnessSpectrum | None:
    """The roughness spectrum of a named source (the nodes' and programs' parameters).

    Args:
        source: ``"none"`` (no roughness: returns None), ``"iso3095"`` (the limit + offset),
            ``"csv_bands"`` (:func:`load_band_levels_csv`, then + offset) or ``"csv_profile"``
            (:func:`load_profile_csv` analysed by :func:`profile_band_levels`, then + offset).
        offset_db: dB added to every band (the ISO offset, or a shift of a measured spectrum).
        csv_path: The CSV file for the csv sources.
        wavelength_band_m: (shortest, longest) band centre kept, m.
        csv_units: For ``csv_bands`` ``(wavelength_unit,)``, for ``csv_profile``
            ``(distance_unit, value_unit)``; empty: the defaults (m; m and um).

    Returns:
        The spectrum within the band, or None for ``"none"``.

    Raises:
        InputError: Unknown source, a missing path, a bad file or offset, or no band in range.
    """
    if source not in ROUGHNESS_SOURCES:
        raise InputError("rail_roughness", source, f"one of {', '.join(ROUGHNESS_SOURCES)}")
    if source == "none":
        return None
    if source == "iso3095":
        return iso3095_spectrum(offset_db, wavelength_band_m)
    if not str(csv_path):
        raise InputError("rail_roughness_csv", csv_path, f"a CSV file for source {source!r}")
    off = finite_float("offset_db", offset_db, "an offset in dB", minimum=-40.0, maximum=60.0)
    want = 1 if source == "csv_bands" else 2
    if csv_units and len(csv_units) != want:
        raise InputError(
            "rail_roughness_csv_units",
            list(csv_units),
            "[wavelength unit] for csv_bands"
            if want == 1
            else "[distance unit, height unit] for csv_profile",
        )
    if source == "csv_bands":
        unit = csv_units[0] if csv_units else "m"
        spec = load_band_levels_csv(csv_path, wavelength_unit=unit)  # type: ignore[arg-type]
    else:
        d_unit, v_unit = tuple(csv_units) if csv_units else ("m", "um")
        prof = load_profile_csv(
            csv_path,
            distance_unit=d_unit,  # type: ignore[arg-type]
            value_unit=v_unit,  # type: ignore[arg-type]
        )
        spec = profile_band_levels(prof.height_m, prof.spacing_m)
    spec = spec.within(wavelength_band_m)
    return RoughnessSpectrum(
        spec.band_index,
        tuple(v + off for v in spec.level_db),
        f"{csv_path}" + (f" {off:+g} dB" if off else ""),
    )


def track_with_roughness(
    track: TrackIrregularity,
    source: str,
    *,
    seed: Seed,
    offset_db: float = 0.0,
    csv_path: str | Path = "",
    csv_units: Sequence[str] = (),
    wavelength_band_m: tuple[float, float] = DEFAULT_ROUGHNESS_BAND_M,
    spacing_m: float = DEFAULT_ROUGHNESS_SPACING_M,
    contact_semi_length_m: float = DEFAULT_CONTACT_SEMI_LENGTH_M,
    periodic: bool = False,
    max_speed_mps: float | None = None,
    dt_s: float | None = None,
) -> tuple[TrackIrregularity, RoughnessSpectrum | None]:
    """A track with rail roughness from a named source (the nodes' and programs' entry point).

    With ``max_speed_mps`` and ``dt_s`` the band is limited to the wavelengths the integration
    resolves (:func:`resolved_shortest_wavelength_m`): bands whose centre is shorter are left
    out, and the returned spectrum says which bands remain.

    Args:
        track: The long-wave track.
        source: One of :data:`ROUGHNESS_SOURCES` (``"none"``: the track is returned as it is).
        seed: Base seed of the roughness; the rails draw ``derive_seed(seed, "rail_roughness")``.
        offset_db: dB over the ISO 3095 limit (or added to a measured spectrum).
        csv_path: File of the csv sources.
        csv_units: Units of the CSV columns (see :func:`roughness_spectrum`).
        wavelength_band_m: (shortest, longest) band centre, m.
        spacing_m: Grid of the result, m (a divisor of the track's spacing).
        contact_semi_length_m: a of the contact filter, m (0: none).
        periodic: See :func:`add_rail_roughness`.
        max_speed_mps: Highest speed of the run, m/s (None: no band limit).
        dt_s: Integration step of the dynamics, s (with ``max_speed_mps``).

    Returns:
        ``(track, spectrum)``: the track with roughness and the bands synthesised (None for
        ``"none"``).

    Raises:
        InputError: A bad source, file, offset, band, spacing or semi-axis, or a band limit
            that leaves no band.
    """
    spec = roughness_spectrum(
        source,
        offset_db=offset_db,
        csv_path=csv_path,
        wavelength_band_m=wavelength_band_m,
        csv_units=csv_units,
    )
    if spec is None:
        return track, None
    if max_speed_mps is not None and dt_s is not None:
        shortest = resolved_shortest_wavelength_m(max_speed_mps, dt_s)
        keep = [i for i, wl in enumerate(spec.centre_wavelength_m) if wl >= shortest * 0.99]
        if not keep:
            raise InputError(
                "rail_roughness_band_m",
                wavelength_band_m,
                f"bands at or above {shortest:.4g} m, the shortest wavelength the step "
                f"dt = {dt_s:g} s resolves at {max_speed_mps:g} m/s",
            )
        spec = RoughnessSpectrum(
            tuple(spec.band_index[i] for i in keep),
            tuple(spec.level_db[i] for i in keep),
            spec.source,
        )
    out = add_rail_roughness(
        track,
        spec,
        derive_seed(seed, "rail_roughness"),
        spacing_m=spacing_m,
        contact_semi_length_m=contact_semi_length_m,
        periodic=periodic,
    )
    return out, spec
