"""Spectra of reference/track_spectra.md: formulas, units, errors."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.integrate import quad

from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation import (
    SPECTRA,
    channels_of,
    equal_energy_psd_si,
    native_units,
    psd,
    psd_si,
    psd_si_radpm,
)

# Constants typed again from track_spectra.md (not imported from the module under test).
FRA = {  # class: Av, Aa, Os, Oc
    1: (1.2107, 3.3634, 0.6046, 0.8245),
    2: (1.0181, 1.2107, 0.9308, 0.8245),
    3: (0.6816, 0.4128, 0.8520, 0.8245),
    4: (0.5376, 0.3027, 1.1312, 0.8245),
    5: (0.2095, 0.0762, 0.8209, 0.8245),
    6: (0.0339, 0.0339, 0.4380, 0.8245),
}
GER = {"low": (2.119e-7, 4.032e-7, 0.532e-7), "high": (6.125e-7, 10.80e-7, 1.032e-7)}  # Aa Av Ag
CHINA = {
    "vertical_left": (1.1029, -1.4709, 0.5941, 0.8480, 3.8016, -0.2500, 0.0112),
    "vertical_right": (0.8581, -1.4607, 0.5848, 0.0407, 2.8428, -0.1989, 0.0094),
    "alignment_left": (0.2244, -1.5746, 0.6683, -2.1466, 1.7665, -0.1506, 0.0052),
    "alignment_right": (0.3743, -1.5894, 0.7265, 0.4353, 0.9101, -0.0270, 0.0031),
    "cross_level": (0.1214, -2.1603, 2.0214, 4.5089, 2.2227, -0.0396, 0.0073),
}
OMEGAS = (0.05, 0.9, 4.0)  # rad/m
FREQS = (0.03, 0.25, 0.9)  # cycles/m


def fra_formula(cls: int, channel: str, om: float) -> float:
    Av, Aa, Os, Oc = FRA[cls]
    k = 0.25
    if channel == "vertical":
        return k * Av * Oc**2 / (om**2 * (om**2 + Oc**2))
    if channel == "alignment":
        return k * Aa * Oc**2 / (om**2 * (om**2 + Oc**2))
    return 4 * k * Av * Oc**2 / ((om**2 + Oc**2) * (om**2 + Os**2))


def german_formula(level: str, channel: str, om: float) -> float:
    Aa, Av, Ag = GER[level]
    Oc, Or, Os, b = 0.8246, 0.0206, 0.438, 0.75
    d2 = (om**2 + Or**2) * (om**2 + Oc**2)
    if channel == "vertical":
        return Av * Oc**2 / d2
    if channel == "alignment":
        return Aa * Oc**2 / d2
    if channel == "cross_level":
        return (Av / b**2) * Oc**2 * om**2 / (d2 * (om**2 + Os**2))
    return Ag * Oc**2 * om**2 / (d2 * (om**2 + Os**2))


def china_formula(channel: str, f: float) -> float:
    A, B, C, D, E, F, G = CHINA[channel]
    return A * (f**2 + B * f + C) / (f**4 + D * f**3 + E * f**2 + F * f + G)


@pytest.mark.parametrize("cls", range(1, 7))
@pytest.mark.parametrize("channel", ["vertical", "alignment", "cross_level", "gauge"])
def test_fra_formula(cls: int, channel: str) -> None:
    got = psd(f"fra{cls}", channel, np.array(OMEGAS))
    want = [fra_formula(cls, channel, om) for om in OMEGAS]
    np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize("level", ["low", "high"])
@pytest.mark.parametrize("channel", ["vertical", "alignment", "cross_level", "gauge"])
def test_german_formula(level: str, channel: str) -> None:
    got = psd(f"german_{level}", channel, np.array(OMEGAS))
    want = [german_formula(level, channel, om) for om in OMEGAS]
    np.testing.assert_allclose(got, want, rtol=1e-12)


@pytest.mark.parametrize("channel", list(CHINA))
def test_china_formula(channel: str) -> None:
    got = psd("china_trunk", channel, np.array(FREQS))
    want = [china_formula(channel, f) for f in FREQS]
    np.testing.assert_allclose(got, want, rtol=1e-12)


def test_vectorized_shape() -> None:
    om = np.linspace(0.1, 3.0, 12).reshape(3, 4)
    out = psd("fra4", "vertical", om)
    assert out.shape == (3, 4)
    np.testing.assert_allclose(out[1, 2], fra_formula(4, "vertical", om[1, 2]))


@pytest.mark.parametrize("spectrum", SPECTRA)
def test_si_conversion_preserves_band_variance(spectrum: str) -> None:
    """Integral of the SI PSD over f equals the native integral converted by hand."""
    f1, f2 = 1 / 50, 1 / 1
    for channel in channels_of(spectrum):
        si = quad(lambda f, c=channel: float(psd_si(spectrum, c, f)), f1, f2, limit=200)[0]
        if spectrum == "china_trunk":
            native = quad(lambda f, c=channel: china_formula(c, f), f1, f2, limit=200)[0] * 1e-6
        elif spectrum.startswith("fra"):
            cls = int(spectrum[3:])
            native = (
                quad(
                    lambda o, c=channel, k=cls: fra_formula(k, c, o),
                    2 * math.pi * f1,
                    2 * math.pi * f2,
                    limit=200,
                )[0]
                * 1e-4
            )  # cm^2 -> m^2
        else:
            level = spectrum.removeprefix("german_")
            native = quad(
                lambda o, c=channel, lv=level: german_formula(lv, c, o),
                2 * math.pi * f1,
                2 * math.pi * f2,
                limit=200,
            )[0]
            if channel == "cross_level":
                native *= (2 * 0.75) ** 2  # angle rad -> height difference over 2 b = 1.5 m
        assert si == pytest.approx(native, rel=1e-5), channel
        # the rad/m SI form integrates to the same variance over Omega
        radpm = quad(
            lambda o, c=channel: float(psd_si_radpm(spectrum, c, o)),
            2 * math.pi * f1,
            2 * math.pi * f2,
            limit=200,
        )[0]
        assert radpm == pytest.approx(native, rel=1e-5), channel


def test_german_cross_level_height_tends_to_four_times_vertical() -> None:
    """The (2b)^2 reading of the angle PSD gives Sc -> 4 Sv at short wavelength, like FRA."""
    f = 5.0
    for spectrum in ("german_low", "german_high", "fra3"):
        ratio = psd_si(spectrum, "cross_level", f) / psd_si(spectrum, "vertical", f)
        assert ratio == pytest.approx(4.0, rel=0.02), spectrum


def test_native_units() -> None:
    assert native_units("fra5", "vertical").psd_unit == "cm^2/(rad/m)"
    assert native_units("german_low", "cross_level").psd_unit == "rad^2/(rad/m)"
    assert native_units("china_trunk", "cross_level").abscissa == "cycles/m"
    assert all(native_units(s, channels_of(s)[0]).one_sided for s in SPECTRA)


def test_unknown_spectrum_lists_names() -> None:
    with pytest.raises(InputError, match="fra1") as info:
        psd("fra7", "vertical", 1.0)
    assert "china_trunk" in str(info.value)
    assert info.value.input_name == "spectrum"


def test_unknown_channel_lists_names() -> None:
    with pytest.raises(InputError, match="vertical_left") as info:
        psd("china_trunk", "gauge", 1.0)
    assert info.value.input_name == "channel"
    with pytest.raises(InputError, match="cross_level"):
        psd_si("fra2", "vertical_left", 1.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf])
def test_bad_wavenumber(bad: float) -> None:
    with pytest.raises(InputError):
        psd("fra1", "vertical", [1.0, bad])
    with pytest.raises(InputError):
        psd_si("china_trunk", "cross_level", bad)


def test_equal_energy_psd_eq_6_5_6_6() -> None:
    f = np.array([0.1, 0.5, 1.0, 3.0, 10.0])
    p = equal_energy_psd_si(f)
    np.testing.assert_allclose(p * f**2, 1e-12, rtol=1e-14)  # Eq. 6-5, P(1) = 1e-12 (Eq. 6-6)
    np.testing.assert_allclose(equal_energy_psd_si(f, level=1.0), 1 / f**2)  # Eq. 6-6 unscaled
    with pytest.raises(InputError):
        equal_energy_psd_si(f, level=0.0)


@settings(max_examples=60, deadline=None)
@given(
    spectrum=st.sampled_from(SPECTRA),
    f=st.floats(min_value=1e-3, max_value=20.0),
)
def test_si_psd_positive_and_finite(spectrum: str, f: float) -> None:
    for channel in channels_of(spectrum):
        v = float(psd_si(spectrum, channel, f))
        assert math.isfinite(v)
        assert v > 0.0
