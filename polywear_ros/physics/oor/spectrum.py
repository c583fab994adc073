"""OOR spectra: order amplitudes, phases and levels, one-third octave bands, ISO 3095 limit.

Pure numpy, no ROS. A profile is a 1-D array of N radius deviations in m on the theta grid of
:func:`polywear_ros.physics.oor.profile.theta_grid` (cell centres ``theta_k = 2 pi (k + 1/2)/N``).

Order convention. The profile is written as

    dr(theta) = mean + sum_O r_O sin(O theta + p_O),     r_O >= 0, p_O in [0, 2 pi),

so ``A sin(O theta)`` has amplitude ``r_O = A`` and phase ``p_O = 0``, and ``A cos(O theta)`` has
phase pi/2. The complex order coefficient is ``c_O = r_O exp(i p_O)``
(:func:`order_coefficients`). With the discrete Fourier transform ``X_O = sum_k dr_k
exp(-2 pi i O k / N)`` this is ``c_O = (2 i / N) X_O exp(-i O theta_0)`` with theta_0 = pi/N
the first grid angle (one-sided scaling; on the Nyquist line, O = N/2, the factor is 1/N).

Phase between wear and OOR (docs/conventions.md 10, seed Eq. 3-2/3-3): for dr = A sin(O theta) and a
wear W = B sin(O theta + p) the phase is ``p = angle(c_O(W) / c_O(dr))`` taken into [0, 2 pi)
(:func:`relative_phase_rad`), i.e. ``p_O(W) - p_O(dr)``; the order grows (wear removes material
in the troughs) when cos p < 0, 90 < p < 270 degrees. Because both coefficients use the same
convention, the ratio is also the FRF of docs/conventions.md 10 (response coefficient over OOR
coefficient).
"""

from __future__ import annotations

import csv
import math
from functools import lru_cache
from importlib import resources

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector, positive_float
from polywear_ros.physics.oor.profile import order_limit

__all__ = [
    "ISO3095_CSV",
    "dominant_order",
    "iso3095_exceedance_db",
    "iso3095_limit",
    "order_amplitudes_m",
    "order_coefficients",
    "order_levels_db",
    "order_phases_rad",
    "relative_phase_rad",
    "third_octave_band_edges_per_m",
    "third_octave_levels",
]

ISO3095_CSV = "iso3095_rail_roughness_limit.csv"
"""Package data file (polywear_ros/physics/oor/data/) with the ISO 3095:2013 limit spectrum."""

_REF_M = 1e-6  # dB re 1 um

FloatArray = npt.NDArray[np.float64]


def _max_order(max_order: int, n: int) -> int:
    m = order_limit(max_order, n)
    if m < 1:
        raise InputError("max_order", max_order, f"an integer between 1 and N/2 = {n // 2}")
    if max_order > n // 2:
        raise InputError("max_order", max_order, f"at most N/2 = {n // 2} for {n} samples")
    return m


def order_coefficients(
    radius_deviation_m: npt.ArrayLike, max_order: int
) -> npt.NDArray[np.complex128]:
    """Complex order coefficients c_O = r_O exp(i p_O), O = 1..max_order (module docstring).

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, on the theta grid.
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        Complex array of shape ``(max_order,)``, element ``O - 1`` for order O, in m.

    Raises:
        InputError: On a non-finite profile or a max_order outside 1..N/2.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=2)
    n = r.size
    m = _max_order(max_order, n)
    spec = np.fft.rfft(r)[1 : m + 1]
    orders = np.arange(1, m + 1)
    scale = np.full(m, 2.0 / n)
    if n % 2 == 0 and m == n // 2:
        scale[-1] = 1.0 / n
    return 1j * scale * spec * np.exp(-1j * orders * (math.pi / n))


def order_amplitudes_m(radius_deviation_m: npt.ArrayLike, max_order: int) -> FloatArray:
    """Amplitudes r_O of orders 1..max_order: ``A sin(O theta + p)`` gives r_O = A.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m.
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        Array of shape ``(max_order,)`` in m, element ``O - 1`` for order O.

    Raises:
        InputError: On a non-finite profile or a max_order outside 1..N/2.
    """
    return np.abs(order_coefficients(radius_deviation_m, max_order))


def order_levels_db(radius_deviation_m: npt.ArrayLike, max_order: int) -> FloatArray:
    """Order spectrum, seed Eq. (5-3): L_i = 20 log10(r_i / 1 um), orders 1..max_order.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m.
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        Levels in dB re 1 um, shape ``(max_order,)``; -inf for an order of zero amplitude.

    Raises:
        InputError: On a non-finite profile or a max_order outside 1..N/2.
    """
    amp = order_amplitudes_m(radius_deviation_m, max_order)
    with np.errstate(divide="ignore"):
        return 20.0 * np.log10(amp / _REF_M)


def order_phases_rad(radius_deviation_m: npt.ArrayLike, max_order: int) -> FloatArray:
    """Phases p_O in [0, 2 pi) of orders 1..max_order: ``A sin(O theta)`` has phase 0.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, on the theta grid.
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        Array of shape ``(max_order,)`` in rad (0 for an order of zero amplitude; meaningless
        on the Nyquist line).

    Raises:
        InputError: On a non-finite profile or a max_order outside 1..N/2.
    """
    return np.mod(np.angle(order_coefficients(radius_deviation_m, max_order)), 2.0 * math.pi)


def relative_phase_rad(
    response: npt.ArrayLike, reference: npt.ArrayLike, max_order: int
) -> FloatArray:
    """Phase of a response (e.g. wear W) against a reference (the OOR dr), per order.

    ``p_O = angle(c_O(response) / c_O(reference))`` in [0, 2 pi). For dr = A sin(O theta) and
    W = B sin(O theta + p) it returns p; the order grows under wear when cos p < 0
    (seed 3.3.1, docs/conventions.md section 10).

    Args:
        response: Profile of the response, shape ``(N,)``.
        reference: Profile of the reference, shape ``(N,)`` (same N).
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        Array of shape ``(max_order,)`` in rad; NaN where the reference order is zero (at
        most 1e-12 of the reference's largest order amplitude: no phase can be defined).

    Raises:
        InputError: On non-finite or mismatched profiles or a bad max_order.
    """
    a = finite_vector("response", response, min_size=2)
    b = finite_vector("reference", reference, min_size=2)
    if a.shape != b.shape:
        raise InputError("response", f"shape {a.shape}", f"the shape of reference {b.shape}")
    ca = order_coefficients(a, max_order)
    cb = order_coefficients(b, max_order)
    with np.errstate(divide="ignore", invalid="ignore"):
        ratio = ca / cb
    out = np.mod(np.angle(ratio), 2.0 * math.pi)
    scale = float(np.max(np.abs(cb))) if cb.size else 0.0
    out[np.abs(cb) <= 1e-12 * scale] = np.nan
    return out


def dominant_order(radius_deviation_m: npt.ArrayLike, max_order: int) -> int:
    """Order with the largest amplitude among 1..max_order (the lowest one on a tie).

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m.
        max_order: Highest order, 1 <= max_order <= N/2.

    Returns:
        The dominant order (int).

    Raises:
        InputError: On a non-finite profile or a max_order outside 1..N/2.
    """
    return int(np.argmax(order_amplitudes_m(radius_deviation_m, max_order))) + 1


# --------------------------------------------------------------------------------------------
# one-third octave bands, Eq. 5-2
# --------------------------------------------------------------------------------------------


def third_octave_band_edges_per_m(band_index: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    """Edges of base-10 one-third octave bands in wavenumber (1/m).

    Band k is centred on the wavenumber 10^(k/10) 1/m (wavelength 10^(-k/10) m; nominal
    0.4 m is k = 4, 0.1 m is k = 10) and spans 10^((k - 1/2)/10) .. 10^((k + 1/2)/10).

    Args:
        band_index: Band index k (integers, any shape).

    Returns:
        (lower, upper) edges in 1/m, each the shape of ``band_index``.
    """
    k = np.asarray(band_index, dtype=np.float64)
    return 10.0 ** ((k - 0.5) / 10.0), 10.0 ** ((k + 0.5) / 10.0)


def third_octave_levels(
    radius_deviation_m: npt.ArrayLike,
    circumference_m: float,
    max_order: int | None = None,
) -> tuple[FloatArray, FloatArray]:
    """One-third octave band spectrum of an OOR profile, seed Eq. (5-2) (EN 15610).

    The narrowband spectrum is the DFT of one turn: line j (order j) at wavenumber j/C with the
    narrow bandwidth gamma = 1/C; its auto spectrum S_j is the line's mean square,
    ``r_j**2 / 2`` (``r_j**2`` on the Nyquist line), so that sum_j S_j is the variance of the
    profile. Line j occupies the wavenumber interval [(j - 1/2)/C, (j + 1/2)/C]; a band of
    :func:`third_octave_band_edges_per_m` takes each line by the share of that interval inside
    it (gamma_1/gamma and gamma_nk/gamma at the band edges, 1 in between), and

        L_k = 10 log10( sum_j share_kj S_j / (1 um)^2 ).

    Every band that receives a share of a line is returned, so the band energies add up to the
    profile's variance over orders 1..max_order. Note that order 1 (and low orders in general)
    spread over several long-wavelength bands, some with centre wavelengths above C; this is
    what the share rule gives for a one-turn record.

    Args:
        radius_deviation_m: Profile, shape ``(N,)``, in m, one full turn.
        circumference_m: Wheel circumference C in m.
        max_order: Highest order (line) used, 1..N/2; all lines up to N/2 by default.

    Returns:
        ``(centre_wavelength_m, level_db)``: exact band centre wavelengths 10^(-k/10) in m,
        decreasing (increasing band index k), and band levels in dB re 1 um (-inf for a band
        that gets no energy), both of shape ``(n_bands,)``.

    Raises:
        InputError: On a non-finite profile, C <= 0 or a max_order outside 1..N/2.
    """
    r = finite_vector("radius_deviation_m", radius_deviation_m, min_size=2)
    circ = positive_float("circumference_m", circumference_m)
    n = r.size
    m = n // 2 if max_order is None else _max_order(max_order, n)
    if m < 1:
        raise InputError("radius_deviation_m", f"{n} samples", "at least 2 samples")
    amp = np.abs(order_coefficients(r, m))
    power = 0.5 * amp**2
    if n % 2 == 0 and m == n // 2:
        power[-1] = amp[-1] ** 2
    j = np.arange(1, m + 1, dtype=np.float64)
    lo_line, hi_line = (j - 0.5) / circ, (j + 0.5) / circ
    k_lo = math.floor(10.0 * math.log10(lo_line[0]) - 0.5)
    k_hi = math.ceil(10.0 * math.log10(hi_line[-1]) + 0.5)
    k = np.arange(k_lo, k_hi + 1)
    lo_band, hi_band = third_octave_band_edges_per_m(k)
    overlap = np.minimum(hi_band[:, None], hi_line[None, :]) - np.maximum(
        lo_band[:, None], lo_line[None, :]
    )
    share = np.clip(overlap, 0.0, None) * circ  # overlap / gamma
    energy = share @ power
    used = share.sum(axis=1) > 0.0
    with np.errstate(divide="ignore"):
        level = 10.0 * np.log10(energy[used] / _REF_M**2)
    return 10.0 ** (-k[used] / 10.0), level


# --------------------------------------------------------------------------------------------
# ISO 3095 limit
# --------------------------------------------------------------------------------------------


@lru_cache(maxsize=1)
def _iso3095_table() -> tuple[FloatArray, FloatArray]:
    """(band index k, level dB) of the packaged ISO 3095 limit, sorted by k."""
    text = (resources.files("polywear_ros.physics.oor") / "data" / ISO3095_CSV).read_text("utf-8")
    rows = [
        row
        for row in csv.reader(text.splitlines())
        if row and not row[0].startswith("#") and row[0] != "wavelength_m"
    ]
    wl = np.array([float(row[0]) for row in rows])
    lv = np.array([float(row[1]) for row in rows])
    k = np.round(-10.0 * np.log10(wl))
    order = np.argsort(k)
    return k[order], lv[order]


def iso3095_limit(wavelength_m: npt.ArrayLike) -> FloatArray:
    """ISO 3095:2013 rail roughness limit (dB re 1 um) at one-third octave wavelengths.

    The table (package data, copied from the project's reference; seed Figures 5-4, 5-10 use it
    as the wheel reference) gives one level per base-10 band, labelled with the nominal centre
    wavelength (0.4 m .. 3.15 mm, band indices k = 4..25). A wavelength within 0.1 band of a
    band centre (nominal or exact, e.g. 0.4 or 10^-0.4 m) gets that band's level; between
    centres the level is interpolated linearly in band index (log wavelength); outside the
    table's bands the result is NaN.

    Args:
        wavelength_m: Wavelength(s) in m, > 0, any shape.

    Returns:
        Limit level(s) in dB re 1 um, the shape of ``wavelength_m``.

    Raises:
        InputError: If a wavelength is not a finite number > 0.
    """
    wl = np.asarray(wavelength_m, dtype=np.float64)
    if not np.all(np.isfinite(wl)) or np.any(wl <= 0):
        raise InputError("wavelength_m", wavelength_m, "finite wavelengths > 0 m")
    k_tab, lv_tab = _iso3095_table()
    x = -10.0 * np.log10(wl)
    near = np.round(x)
    x = np.where(np.abs(x - near) <= 0.1, near, x)
    out = np.interp(x, k_tab, lv_tab, left=np.nan, right=np.nan)
    return out if out.ndim else out[()]


def iso3095_exceedance_db(band_wavelength_m: npt.ArrayLike, level_db: npt.ArrayLike) -> FloatArray:
    """Exceedance of band levels over the ISO 3095 limit: level - limit, per band.

    Args:
        band_wavelength_m: Band centre wavelengths in m (e.g. from :func:`third_octave_levels`).
        level_db: Band levels in dB re 1 um, the same shape.

    Returns:
        level - limit in dB (> 0 where the limit is exceeded); NaN for bands outside the
        limit table.

    Raises:
        InputError: On mismatched shapes or bad wavelengths.
    """
    lv = np.asarray(level_db, dtype=np.float64)
    lim = iso3095_limit(band_wavelength_m)
    if np.shape(lim) != lv.shape:
        raise InputError(
            "level_db", f"shape {lv.shape}", f"the shape {np.shape(lim)} of the wavelengths"
        )
    return lv - lim
