"""Random samples, equal-energy white noise, harmonic and sleeper-passing excitation."""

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
    derive_seed,
    equal_energy_white_noise,
    harmonic,
    irregularity,
    iteration_seed,
    psd,
    sample_psd,
    sleeper_passing,
    sleeper_passing_frequency_hz,
    sleeper_stiffness_factor,
)


def native_band_variance_m2(spectrum: str, channel: str, band: tuple[float, float]) -> float:
    """Integral of the native PSD over the band, converted to m^2 by hand (track_spectra.md)."""
    f1, f2 = 1 / band[1], 1 / band[0]
    if spectrum == "china_trunk":
        return quad(lambda f: float(psd(spectrum, channel, f)), f1, f2, limit=400)[0] * 1e-6
    val = quad(
        lambda o: float(psd(spectrum, channel, o)), 2 * math.pi * f1, 2 * math.pi * f2, limit=400
    )[0]
    if spectrum.startswith("fra"):
        return val * 1e-4
    if channel == "cross_level":
        return val * 1.5**2  # German cross-level angle -> height difference over 2 b
    return val


def periodogram(z: np.ndarray, dx: float) -> tuple[np.ndarray, np.ndarray]:
    """One-sided PSD estimate (m^2/(cycle/m)) of a periodic sample at its FFT lines."""
    n = z.size
    X = np.fft.rfft(z)
    f = np.arange(X.size) / (n * dx)
    return f, 2.0 * np.abs(X) ** 2 * dx / n


@pytest.mark.parametrize("spectrum", SPECTRA)
def test_variance_equals_band_integral(spectrum: str) -> None:
    band = (1.0, 50.0)
    for channel in channels_of(spectrum):
        s = irregularity(spectrum, channel, 20_000.0, 0.25, seed=11, wavelength_band_m=band)
        want = native_band_variance_m2(spectrum, channel, band)
        assert float(np.var(s.value_m)) == pytest.approx(want, rel=0.03), (spectrum, channel)
        assert abs(float(np.mean(s.value_m))) < 1e-12


def test_periodogram_matches_psd_in_band_and_zero_outside() -> None:
    s = irregularity("fra4", "alignment", 5000.0, 0.2, seed=3, wavelength_band_m=(2.0, 40.0))
    f, p = periodogram(np.asarray(s.value_m), 0.2)
    inside = (f > 1 / 40 * 1.05) & (f < 1 / 2 * 0.95)
    want = psd("fra4", "alignment", 2 * math.pi * f[inside]) * 2 * math.pi * 1e-4
    np.testing.assert_allclose(p[inside], want, rtol=0.01)
    outside = (f < 1 / 40 * 0.95) | (f > 1 / 2 * 1.05)
    assert np.max(p[outside]) < 1e-12 * np.max(p)


def test_same_seed_same_sample_other_seed_uncorrelated() -> None:
    a = irregularity("fra5", "vertical", 50_000.0, 0.25, seed=1)
    b = irregularity("fra5", "vertical", 50_000.0, 0.25, seed=1)
    c = irregularity("fra5", "vertical", 50_000.0, 0.25, seed=2)
    np.testing.assert_array_equal(a.value_m, b.value_m)
    r = np.corrcoef(a.value_m, c.value_m)[0, 1]
    assert abs(r) < 0.05
    assert a.seed == 1
    assert a.spectrum == "fra5"
    assert a.wavelength_band_m == (1.0, 50.0)
    with pytest.raises(ValueError, match="read-only"):
        a.value_m[0] = 1.0


def test_iteration_seeds_give_uncorrelated_samples() -> None:
    """Seed 3.3.7: a new, uncorrelated sample in every iteration."""
    seeds = [iteration_seed(42, i) for i in range(4)]
    assert len(set(seeds)) == 4
    assert seeds == [iteration_seed(42, i) for i in range(4)]
    samples = [irregularity("fra5", "vertical", 50_000.0, 0.25, s).value_m for s in seeds]
    r = np.corrcoef(np.vstack(samples))
    assert np.max(np.abs(r - np.eye(4))) < 0.06
    assert derive_seed(42, "vertical") != derive_seed(42, "gauge")
    with pytest.raises(InputError):
        iteration_seed(42, -1)
    with pytest.raises(InputError):
        irregularity("fra5", "vertical", 100.0, 0.25, seed=-3)


def test_band_keeps_phases() -> None:
    """The same seed with a narrower band is the band-passed wide-band sample."""
    wide = irregularity("fra3", "vertical", 2000.0, 0.25, seed=9, wavelength_band_m=(1.0, 50.0))
    narrow = irregularity("fra3", "vertical", 2000.0, 0.25, 9, wavelength_band_m=(5.0, 20.0))
    X = np.fft.rfft(wide.value_m)
    f = np.arange(X.size) / 2000.25
    X[(f < 1 / 20) | (f > 1 / 5)] = 0
    ref = np.fft.irfft(X, wide.value_m.size)
    corr = np.corrcoef(ref, narrow.value_m)[0, 1]
    assert corr > 0.99  # only the two bins cut by the band edges differ


def test_grid_and_errors() -> None:
    s = irregularity("german_low", "vertical", 100.0, 0.25, seed=0)
    assert s.distance_m[0] == 0.0
    assert s.distance_m[-1] == pytest.approx(100.0)
    assert s.spacing_m == 0.25
    with pytest.raises(InputError, match="Nyquist"):
        irregularity("fra5", "vertical", 100.0, 0.6, seed=0)
    with pytest.raises(InputError):
        irregularity("fra5", "vertical", -1.0, 0.25, seed=0)
    with pytest.raises(InputError):
        irregularity("fra5", "vertical", 100.0, 0.25, seed=0, wavelength_band_m=(5.0, 2.0))
    with pytest.raises(InputError, match="fra1"):
        irregularity("FRA5", "vertical", 100.0, 0.25, seed=0)


def test_short_sample_loses_long_waves() -> None:
    """A sample shorter than the longest wavelength holds less than the band integral."""
    band = (1.0, 50.0)
    s = irregularity("fra5", "vertical", 20.0, 0.25, seed=0, wavelength_band_m=band)
    assert np.var(s.value_m) < native_band_variance_m2("fra5", "vertical", band)


def test_equal_energy_white_noise_level() -> None:
    """Eq. 6-5/6-6: P(f) f^2 = 1e-12 m^2/(cycle/m) * (cycle/m)^2 over the band."""
    dx = 0.01
    w = equal_energy_white_noise(2000.0, dx, seed=4)
    assert w.level == 1e-12
    f, p = periodogram(np.asarray(w.value_m), dx)
    lo, hi = 1 / w.wavelength_band_m[1], 1 / w.wavelength_band_m[0]
    inside = (f > lo * 1.05) & (f < hi * 0.95)
    np.testing.assert_allclose(p[inside] * f[inside] ** 2, 1e-12, rtol=0.01)
    # variance = level * (lambda_max - lambda_min)
    want = 1e-12 * (w.wavelength_band_m[1] - w.wavelength_band_m[0])
    assert float(np.var(w.value_m)) == pytest.approx(want, rel=0.01)
    # equal energy: the slope spectrum (2 pi f)^2 P(f) is flat
    slope = p[inside] * (2 * math.pi * f[inside]) ** 2
    assert np.ptp(slope) / np.mean(slope) < 0.03
    with pytest.raises(InputError):
        equal_energy_white_noise(100.0, dx, seed=4, level=-1.0)


@settings(max_examples=25, deadline=None)
@given(
    scale=st.floats(min_value=1e-3, max_value=1e3),
    seed=st.integers(min_value=0, max_value=2**32 - 1),
)
def test_variance_scales_with_psd_level(scale: float, seed: int) -> None:
    base = equal_energy_white_noise(200.0, 0.02, seed=seed, level=1e-12)
    scaled = equal_energy_white_noise(200.0, 0.02, seed=seed, level=1e-12 * scale)
    assert np.var(scaled.value_m) == pytest.approx(scale * np.var(base.value_m), rel=1e-9)
    np.testing.assert_allclose(scaled.value_m, math.sqrt(scale) * base.value_m, atol=1e-18)


@settings(max_examples=20, deadline=None)
@given(
    lam_min=st.floats(min_value=0.5, max_value=5.0),
    ratio=st.floats(min_value=1.5, max_value=40.0),
    level=st.floats(min_value=1e-9, max_value=1e-3),
    seed=st.integers(min_value=0, max_value=10_000),
)
def test_generic_sample_variance_is_band_integral(
    lam_min: float, ratio: float, level: float, seed: int
) -> None:
    band = (lam_min, lam_min * ratio)
    length = 20 * band[1]
    _, z = sample_psd(lambda f: level / (1 + f**2), length, 0.2, seed, band)
    want = level * (math.atan(1 / band[0]) - math.atan(1 / band[1]))
    assert float(np.var(z)) == pytest.approx(want, rel=0.03)


def test_harmonic_exact() -> None:
    C = 3.925
    h = harmonic(100 * C, C / 400, wavelength_m=C / 10, amplitude_m=1e-4)
    z = np.asarray(h.value_m)
    x = np.asarray(h.distance_m)
    np.testing.assert_allclose(z, 1e-4 * np.sin(2 * math.pi * x / (C / 10)), atol=1e-18)
    assert np.max(z) == pytest.approx(1e-4, rel=1e-9)
    assert np.min(z) == pytest.approx(-1e-4, rel=1e-9)
    # exactly 10 periods per circumference: the FFT of one circumference has a single line 10
    X = np.fft.rfft(z[:400])
    assert int(np.argmax(np.abs(X))) == 10
    assert 2 * abs(X[10]) / 400 == pytest.approx(1e-4, rel=1e-9)
    h2 = harmonic(10.0, 0.01, 1.0, 2e-5, phase_rad=math.pi / 2)
    assert h2.value_m[0] == pytest.approx(2e-5)
    with pytest.raises(InputError):
        harmonic(10.0, 0.6, 1.0, 1e-5)
    with pytest.raises(InputError):
        harmonic(10.0, 0.01, 1.0, math.nan)


def test_sleeper_passing_factor() -> None:
    sp = sleeper_passing(6.0, 0.05, relative_amplitude=0.2)
    k = np.asarray(sp.stiffness_factor)
    assert sp.sleeper_spacing_m == 0.6
    assert k[0] == pytest.approx(1.2)  # a sleeper at x = 0
    assert k[6] == pytest.approx(0.8)  # mid-span x = 0.3 m
    assert np.mean(k[:-1]) == pytest.approx(1.0)
    x = np.array([0.0, 0.3, 0.6, 1.2, 0.15])
    np.testing.assert_allclose(
        sleeper_stiffness_factor(x, relative_amplitude=0.1), [1.1, 0.9, 1.1, 1.1, 1.0], atol=1e-12
    )
    assert sleeper_passing_frequency_hz(70 / 3.6) == pytest.approx(32.407, rel=1e-4)
    with pytest.raises(InputError):
        sleeper_stiffness_factor(x, relative_amplitude=1.0)
    with pytest.raises(InputError):
        sleeper_passing(6.0, 0.5, relative_amplitude=0.1)
