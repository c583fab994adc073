"""Track irregularity power spectral densities (reference/track_spectra.md).

Two entry points, kept apart on purpose so that a unit slip is visible at the call site:

* :func:`psd` evaluates a spectrum exactly as published, in its **native** units (the units of
  track_spectra.md, listed by :func:`native_units`).
* :func:`psd_si` (over spatial frequency in cycles/m) and :func:`psd_si_radpm` (over angular
  wavenumber in rad/m) give the same spectrum as an **SI one-sided** PSD, in m^2/(cycle/m) and
  m^2/(rad/m). Everything else in the package (the sample generators) uses :func:`psd_si`.

Conventions of the sources (all one-sided, as track_spectra.md states):

===============  ==============  ======================  =====================================
spectrum         abscissa        native PSD unit          to m^2/(cycle/m) at f (cycles/m)
===============  ==============  ======================  =====================================
fra1 .. fra6     Omega, rad/m    cm^2/(rad/m)             S_si(f) = 2 pi * 1e-4 * S(2 pi f)
german_low/high  Omega, rad/m    m^2/(rad/m)              S_si(f) = 2 pi * S(2 pi f)
german cross     Omega, rad/m    rad^2/(rad/m) (angle)    S_si(f) = 2 pi * (2 b)^2 * S(2 pi f)
china_trunk      f, cycles/m     mm^2/(cycle/m)           S_si(f) = 1e-6 * S(f)
===============  ==============  ======================  =====================================

The factor 2 pi comes from S_f(f) df = S_Omega(Omega) dOmega with Omega = 2 pi f (the variance in a
band is the same in both descriptions). The SI rad/m form is S_si(f) / (2 pi) at f = Omega / (2 pi).

Channels and what they mean (signs of docs/conventions.md 3: z > 0 lifts a rail, y > 0 moves it
left):

* ``vertical``: the vertical profile, the mean of the two rails, z_v = (z_left + z_right) / 2.
* ``cross_level``: c = z_left - z_right, a height difference in m. The German (ORE B176) formula
  carries Av / b^2 and therefore describes the cross-level *angle* c / (2 b) in rad;
  track_spectra.md labels it m^2/(rad/m), which is dimensionally impossible for that formula.
  :func:`psd` returns the angle PSD (rad^2/(rad/m)) as the formula gives it; :func:`psd_si` converts
  to the height difference over the contact-point distance 2 b = 1.5 m, which multiplies by (2 b)^2.
  With this reading the German cross-level tends to 4 Sv at short wavelengths, exactly as FRA's Sc =
  4 Sv does (two uncorrelated rails), which confirms it.
* ``alignment``: the mean lateral position of the two rails, y_a = (y_left + y_right) / 2.
* ``gauge``: g = y_left - y_right (positive: the gauge is wider than nominal).
* ``vertical_left``, ``vertical_right``, ``alignment_left``, ``alignment_right`` (china_trunk only):
  the profile of one rail. The Chinese spectrum defines no mean-vertical, alignment-mean or gauge
  channel; asking for them is an error rather than a silent derivation (see
  :mod:`polywear_ros.physics.excitation.track` for how the per-rail spectra build a track).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_array

__all__ = [
    "CHANNELS",
    "EQUAL_ENERGY_LEVEL_SEED",
    "GERMAN_HALF_CONTACT_DISTANCE_M",
    "SPECTRA",
    "SpectrumUnits",
    "channels_of",
    "equal_energy_psd_si",
    "native_units",
    "psd",
    "psd_si",
    "psd_si_radpm",
]

FloatArray = npt.NDArray[np.float64]

# --- FRA (track_spectra.md): k = 0.25, A in cm^2 rad/m, Omega in rad/m -------------------------
_FRA_K: Final = 0.25
# class: (Av, Aa, Os, Oc)
_FRA: Final[dict[int, tuple[float, float, float, float]]] = {
    1: (1.2107, 3.3634, 0.6046, 0.8245),
    2: (1.0181, 1.2107, 0.9308, 0.8245),
    3: (0.6816, 0.4128, 0.8520, 0.8245),
    4: (0.5376, 0.3027, 1.1312, 0.8245),
    5: (0.2095, 0.0762, 0.8209, 0.8245),
    6: (0.0339, 0.0339, 0.4380, 0.8245),
}

# --- German ORE B176 (track_spectra.md): A in m^2 rad/m, Omega in rad/m ------------------------
_GER_OC: Final = 0.8246
_GER_OR: Final = 0.0206
_GER_OS: Final = 0.438
GERMAN_HALF_CONTACT_DISTANCE_M: Final = 0.75
"""b of the German cross-level formula: half the distance between the contact points, m."""
# level: (Aa, Av, Ag)
_GER: Final[dict[str, tuple[float, float, float]]] = {
    "low": (2.119e-7, 4.032e-7, 0.532e-7),
    "high": (6.125e-7, 10.80e-7, 1.032e-7),
}

# --- Chinese trunk line (track_spectra.md): f in 1/m, S in mm^2/(1/m) ---------------------------
# channel: (A, B, C, D, E, F, G) of S(f) = A (f^2 + B f + C) / (f^4 + D f^3 + E f^2 + F f + G)
_CHINA: Final[dict[str, tuple[float, float, float, float, float, float, float]]] = {
    "vertical_left": (1.1029, -1.4709, 0.5941, 0.8480, 3.8016, -0.2500, 0.0112),
    "vertical_right": (0.8581, -1.4607, 0.5848, 0.0407, 2.8428, -0.1989, 0.0094),
    "alignment_left": (0.2244, -1.5746, 0.6683, -2.1466, 1.7665, -0.1506, 0.0052),
    "alignment_right": (0.3743, -1.5894, 0.7265, 0.4353, 0.9101, -0.0270, 0.0031),
    "cross_level": (0.1214, -2.1603, 2.0214, 4.5089, 2.2227, -0.0396, 0.0073),
}

_GENERIC_CHANNELS: Final = ("vertical", "alignment", "cross_level", "gauge")

SPECTRA: Final[tuple[str, ...]] = (
    "fra1",
    "fra2",
    "fra3",
    "fra4",
    "fra5",
    "fra6",
    "german_low",
    "german_high",
    "china_trunk",
)
"""Names accepted by :func:`psd` and :func:`psd_si`."""

CHANNELS: Final[dict[str, tuple[str, ...]]] = {
    **{name: _GENERIC_CHANNELS for name in SPECTRA if name != "china_trunk"},
    "china_trunk": tuple(_CHINA),
}
"""Channels each spectrum defines."""

EQUAL_ENERGY_LEVEL_SEED: Final = 1e-12
"""The seed's scaling of Eq. 6-6 (section 6.5.2): P(f) = 1e-12 / f^2, read as m^2/(cycle/m)."""


@dataclass(frozen=True)
class SpectrumUnits:
    """Native units of one spectrum channel and the factor to SI.

    Attributes:
        abscissa: ``"rad/m"`` (angular wavenumber Omega) or ``"cycles/m"`` (spatial frequency f).
        psd_unit: The unit :func:`psd` returns, e.g. ``"cm^2/(rad/m)"``.
        one_sided: True for every source here (track_spectra.md).
        to_si_factor: Multiply the native value at the same abscissa point by this to get
            m^2/(cycle/m) (after evaluating at Omega = 2 pi f for rad/m sources).
    """

    abscissa: str
    psd_unit: str
    one_sided: bool
    to_si_factor: float


def _check_spectrum_channel(spectrum: str, channel: str) -> None:
    if spectrum not in CHANNELS:
        raise InputError("spectrum", spectrum, f"one of {', '.join(SPECTRA)}")
    allowed = CHANNELS[spectrum]
    if channel not in allowed:
        raise InputError("channel", channel, f"for {spectrum!r} one of {', '.join(allowed)}")


def channels_of(spectrum: str) -> tuple[str, ...]:
    """Channels a spectrum defines.

    Args:
        spectrum: A name of :data:`SPECTRA`.

    Returns:
        The channel names accepted by :func:`psd` for this spectrum.

    Raises:
        InputError: Unknown spectrum.
    """
    if spectrum not in CHANNELS:
        raise InputError("spectrum", spectrum, f"one of {', '.join(SPECTRA)}")
    return CHANNELS[spectrum]


def native_units(spectrum: str, channel: str) -> SpectrumUnits:
    """Native units of :func:`psd` for a spectrum channel and the conversion to SI.

    Args:
        spectrum: A name of :data:`SPECTRA`.
        channel: A channel of :func:`channels_of` (spectrum).

    Returns:
        The units description; see the module docstring for the conversion formulas.

    Raises:
        InputError: Unknown spectrum or channel.
    """
    _check_spectrum_channel(spectrum, channel)
    two_pi = 2.0 * math.pi
    if spectrum.startswith("fra"):
        return SpectrumUnits("rad/m", "cm^2/(rad/m)", True, two_pi * 1e-4)
    if spectrum.startswith("german"):
        if channel == "cross_level":
            b2 = (2.0 * GERMAN_HALF_CONTACT_DISTANCE_M) ** 2
            return SpectrumUnits("rad/m", "rad^2/(rad/m)", True, two_pi * b2)
        return SpectrumUnits("rad/m", "m^2/(rad/m)", True, two_pi)
    return SpectrumUnits("cycles/m", "mm^2/(cycle/m)", True, 1e-6)


def _fra(cls: int, channel: str, om: FloatArray) -> FloatArray:
    Av, Aa, Os, Oc = _FRA[cls]
    o2 = om * om
    if channel == "vertical":
        return _FRA_K * Av * Oc**2 / (o2 * (o2 + Oc**2))
    if channel == "alignment":
        return _FRA_K * Aa * Oc**2 / (o2 * (o2 + Oc**2))
    # cross_level and gauge share one formula in track_spectra.md.
    return 4.0 * _FRA_K * Av * Oc**2 / ((o2 + Oc**2) * (o2 + Os**2))


def _german(level: str, channel: str, om: FloatArray) -> FloatArray:
    Aa, Av, Ag = _GER[level]
    o2 = om * om
    base = _GER_OC**2 / ((o2 + _GER_OR**2) * (o2 + _GER_OC**2))
    if channel == "vertical":
        return Av * base
    if channel == "alignment":
        return Aa * base
    high_pass = o2 / (o2 + _GER_OS**2)
    if channel == "cross_level":
        return (Av / GERMAN_HALF_CONTACT_DISTANCE_M**2) * base * high_pass
    return Ag * base * high_pass


def _china(channel: str, f: FloatArray) -> FloatArray:
    A, B, C, D, E, F, G = _CHINA[channel]
    num = f * f + B * f + C
    den = (((f + D) * f + E) * f + F) * f + G
    return A * num / den


def psd(spectrum: str, channel: str, wavenumber: npt.ArrayLike) -> FloatArray:
    """One-sided PSD of a track spectrum in its native units (track_spectra.md).

    FRA classes 1-6 (k = 0.25): Sv = k Av Oc^2 / (Omega^2 (Omega^2 + Oc^2)), Sa the same with Aa,
    Sc = Sg = 4 k Av Oc^2 / ((Omega^2 + Oc^2)(Omega^2 + Os^2)); cm^2/(rad/m).
    German ORE B176: Sv = Av Oc^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2)), Sa with Aa,
    Sc = (Av / b^2) Oc^2 Omega^2 / ((Omega^2 + Or^2)(Omega^2 + Oc^2)(Omega^2 + Os^2)) (an angle
    PSD, rad^2/(rad/m)), Sg the same with Ag instead of Av / b^2; m^2/(rad/m).
    Chinese trunk line: S(f) = A (f^2 + B f + C) / (f^4 + D f^3 + E f^2 + F f + G); mm^2/(1/m).

    Args:
        spectrum: One of :data:`SPECTRA` (``"fra1"``..``"fra6"``, ``"german_low"``,
            ``"german_high"``, ``"china_trunk"``).
        channel: For FRA and German ``"vertical"``, ``"alignment"``, ``"cross_level"``,
            ``"gauge"``; for ``"china_trunk"`` ``"vertical_left"``, ``"vertical_right"``,
            ``"alignment_left"``, ``"alignment_right"``, ``"cross_level"``.
        wavenumber: Native abscissa, any shape, > 0: angular wavenumber Omega in rad/m for FRA
            and German, spatial frequency f in cycles/m (1/m) for china_trunk.

    Returns:
        The PSD, same shape as ``wavenumber``, in the native unit of :func:`native_units`.

    Raises:
        InputError: Unknown spectrum or channel (the message lists the allowed names), or a
            wavenumber that is not finite and > 0.
    """
    _check_spectrum_channel(spectrum, channel)
    x = positive_array("wavenumber", wavenumber)
    if spectrum.startswith("fra"):
        return _fra(int(spectrum[3:]), channel, x)
    if spectrum.startswith("german"):
        return _german(spectrum.removeprefix("german_"), channel, x)
    return _china(channel, x)


def psd_si(spectrum: str, channel: str, spatial_frequency_cpm: npt.ArrayLike) -> FloatArray:
    """One-sided SI PSD in m^2/(cycle/m) over spatial frequency f in cycles/m.

    Conversion (module docstring): for the rad/m sources S_si(f) = 2 pi * u * S(2 pi f) with
    u = 1e-4 m^2/cm^2 (FRA), 1 (German), (2 b)^2 m^2/rad^2 (German cross-level angle to the
    height difference over the contact-point distance 2 b = 1.5 m); for china_trunk
    S_si(f) = 1e-6 * S(f) (mm^2 to m^2, already over cycles/m). All sources are one-sided, so no
    factor 2 enters: the variance in [f1, f2] is the integral of S_si over [f1, f2].

    Args:
        spectrum: One of :data:`SPECTRA`.
        channel: A channel of :func:`channels_of` (spectrum).
        spatial_frequency_cpm: f = 1 / wavelength in cycles/m, any shape, > 0.

    Returns:
        The PSD in m^2/(cycle/m), same shape as the input. The cross-level channel is the height
        difference z_left - z_right in m, the gauge y_left - y_right in m.

    Raises:
        InputError: Unknown spectrum or channel, or frequencies not finite and > 0.
    """
    units = native_units(spectrum, channel)
    f = positive_array("spatial_frequency_cpm", spatial_frequency_cpm)
    x = 2.0 * math.pi * f if units.abscissa == "rad/m" else f
    return units.to_si_factor * psd(spectrum, channel, x)


def psd_si_radpm(spectrum: str, channel: str, wavenumber_radpm: npt.ArrayLike) -> FloatArray:
    """One-sided SI PSD in m^2/(rad/m) over angular wavenumber Omega in rad/m.

    S(Omega) = S_si(Omega / (2 pi)) / (2 pi), with S_si of :func:`psd_si`.

    Args:
        spectrum: One of :data:`SPECTRA`.
        channel: A channel of :func:`channels_of` (spectrum).
        wavenumber_radpm: Omega = 2 pi / wavelength in rad/m, any shape, > 0.

    Returns:
        The PSD in m^2/(rad/m), same shape as the input.

    Raises:
        InputError: Unknown spectrum or channel, or wavenumbers not finite and > 0.
    """
    om = positive_array("wavenumber_radpm", wavenumber_radpm)
    return psd_si(spectrum, channel, om / (2.0 * math.pi)) / (2.0 * math.pi)


def equal_energy_psd_si(
    spatial_frequency_cpm: npt.ArrayLike, level: float = EQUAL_ENERGY_LEVEL_SEED
) -> FloatArray:
    """Equal-energy white noise PSD, seed Eq. 6-5/6-6: P(f) f^2 = constant.

    Eq. 6-5 asks P(f) * f^2 = constant so that every order receives the same excitation energy
    (the slope dz/dx, hence the wheel's vertical velocity V dz/dx, has a flat spectrum). Eq. 6-6
    normalises P(1) * 1^2 = 1 and the seed then scales by 1e-12. Here P(f) = level / f^2 is read
    as a one-sided PSD in m^2/(cycle/m) over the distance frequency f in cycles/m, so ``level`` is
    the PSD at f = 1 cycle/m (a wavelength of 1 m). The seed does not state the unit of the 1e-12;
    m^2/(cycle/m) gives a vertical irregularity of a few micrometres RMS over the wheel's orders
    1-40, a plausible roughness level.

    Args:
        spatial_frequency_cpm: f in cycles/m, any shape, > 0.
        level: P(1 cycle/m) in m^2/(cycle/m), > 0 (seed: 1e-12).

    Returns:
        P(f) in m^2/(cycle/m), same shape as the input.

    Raises:
        InputError: Frequencies not finite and > 0, or level not finite and > 0.
    """
    f = positive_array("spatial_frequency_cpm", spatial_frequency_cpm)
    if not (math.isfinite(level) and level > 0.0):
        raise InputError("level", level, "a finite PSD level > 0 in m^2/(cycle/m)")
    return level / (f * f)
