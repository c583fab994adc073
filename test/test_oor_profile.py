"""Tests of oor.profile: EN 15610 processing, modified Fourier filter, run-out, Eq. 5-4."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import (
    GRID_SIZE,
    curvature_processing,
    detrend_endpoints,
    find_spikes,
    fourier_filter,
    frequency_to_order,
    order_to_frequency_hz,
    order_to_wavelength_m,
    remove_spikes,
    resample_periodic,
    runout,
    theta_grid,
    wavelength_to_order,
)

C = 3.925
TH = theta_grid()


def multi_harmonic(orders: list[int], seed: int = 1) -> np.ndarray:
    rng = np.random.default_rng(seed)
    amps = rng.uniform(1e-6, 50e-6, len(orders))
    phases = rng.uniform(0, 2 * np.pi, len(orders))
    return sum(a * np.sin(o * TH + p) for a, o, p in zip(amps, orders, phases, strict=True))


def test_theta_grid_cells() -> None:
    th = theta_grid(8)
    np.testing.assert_allclose(th, 2 * np.pi * (np.arange(8) + 0.5) / 8)
    assert theta_grid().shape == (GRID_SIZE,)
    with pytest.raises(InputError):
        theta_grid(0)


# ---- modified Fourier filter --------------------------------------------------------------


def test_fourier_filter_keeps_low_orders_removes_high() -> None:
    low = 3e-5 + multi_harmonic([1, 2, 5, 8, 19, 23, 40])
    high = multi_harmonic([41, 55, 120, 800, 2047], seed=2)
    out = fourier_filter(low + high, 40)
    np.testing.assert_allclose(out, low, rtol=0, atol=1e-12)
    spec = np.fft.rfft(out)
    assert np.max(np.abs(spec[41:])) * 2 / GRID_SIZE < 1e-15


def test_fourier_filter_periodic_c1_across_ends() -> None:
    # a measured-like record whose ends do not meet: a ramp plus orders
    r = 40e-6 * TH / (2 * np.pi) + multi_harmonic([3, 7, 12])
    out = fourier_filter(r, 40)
    ext = np.concatenate([out, out[:3]])  # continue periodically across theta = 0
    d1 = np.diff(ext)
    d2 = np.diff(ext, 2)
    interior_d1 = np.max(np.abs(np.diff(out)))
    interior_d2 = np.max(np.abs(np.diff(out, 2)))
    # value jump across the wrap no bigger than one interior step, slope jump no bigger
    # than the interior second differences (C1 of the sampled trigonometric polynomial)
    assert abs(d1[GRID_SIZE - 1]) <= interior_d1 * (1 + 1e-9)
    assert np.max(np.abs(d2[GRID_SIZE - 2 : GRID_SIZE])) <= interior_d2 * (1 + 1e-9)
    # the raw record jumps by 40 um there
    assert abs(r[0] - r[-1]) > 30e-6


def test_fourier_filter_errors() -> None:
    with pytest.raises(InputError):
        fourier_filter(np.zeros(16), -1)
    with pytest.raises(InputError):
        fourier_filter(np.zeros(16), 2.5)  # type: ignore[arg-type]
    with pytest.raises(InputError):
        fourier_filter(np.array([0.0, np.nan, 1.0, 2.0]), 1)


@settings(max_examples=30, deadline=None)
@given(
    st.integers(min_value=1, max_value=60),
    st.integers(min_value=0, max_value=10_000),
    st.integers(min_value=4, max_value=200),
)
def test_fourier_filter_idempotent_and_linear(max_order: int, seed: int, n2: int) -> None:
    n = 2 * n2
    rng = np.random.default_rng(seed)
    a, b = rng.normal(size=(2, n)) * 1e-5
    fa = fourier_filter(a, max_order)
    np.testing.assert_allclose(fourier_filter(fa, max_order), fa, atol=1e-18)
    np.testing.assert_allclose(
        fourier_filter(a + 2 * b, max_order), fa + 2 * fourier_filter(b, max_order), atol=1e-18
    )
    assert fa.mean() == pytest.approx(a.mean(), abs=1e-19)


# ---- run-out --------------------------------------------------------------------------------


@pytest.mark.parametrize("order", [1, 8, 19, 40])
def test_runout_of_sine_is_twice_amplitude(order: int) -> None:
    A = 0.1e-3
    r = A * np.sin(order * TH)
    # sampled at cell centres the extreme of the sine may fall between samples
    assert runout(r) == pytest.approx(2 * A, rel=(order * np.pi / GRID_SIZE) ** 2)
    assert runout(A * np.sin(order * (np.arange(4096) * 2 * np.pi / 4096) + np.pi / 2)) == (
        pytest.approx(2 * A, rel=1e-12)
    )


# ---- EN 15610 spike removal ------------------------------------------------------------------


def test_spike_removed_pit_kept() -> None:
    base = 20e-6 * np.sin(8 * TH) + 5e-6 * np.sin(23 * TH)
    dx = C / GRID_SIZE
    r = base.copy()
    r[1000] += 15e-6  # spike: d2r/dx2 ~ -2*15e-6/dx^2 ~ -3e7 um/m^2 < -1e7, slope changes sign
    r[3000] -= 15e-6  # pit: the mirror image
    assert -2 * 15e-6 / dx**2 * 1e6 < -1e7
    mask = find_spikes(r, C)
    assert np.flatnonzero(mask).tolist() == [1000]
    out = remove_spikes(r, C)
    assert abs(out[1000] - base[1000]) < 1e-8
    assert out[3000] == r[3000]  # the pit is kept
    changed = np.flatnonzero(out != r)
    assert changed.tolist() == [1000]
    # the smooth profile itself has no spike anywhere
    assert not find_spikes(base, C, remove_pits=True).any()
    # pits only when asked
    both = remove_spikes(r, C, remove_pits=True)
    assert abs(both[3000] - base[3000]) < 1e-8
    assert abs(both[1000] - base[1000]) < 1e-8


def test_spike_below_threshold_is_kept() -> None:
    dx = C / GRID_SIZE
    r = np.zeros(GRID_SIZE)
    h = 0.4e-6  # d2r/dx2 = -2h/dx^2 ~ -0.87e6 um/m^2, above -1e7
    assert -2 * h / dx**2 * 1e6 > -1e7
    r[50] = h
    np.testing.assert_array_equal(remove_spikes(r, C), r)


def test_wide_spike_removed_to_its_feet() -> None:
    base = 30e-6 * np.sin(5 * TH)
    r = base.copy()
    r[2000:2003] += np.array([20e-6, 40e-6, 20e-6])  # three samples wide
    assert np.flatnonzero(find_spikes(r, C)).tolist() == [2001]  # only the tip is a spike
    tip_only = remove_spikes(r, C, max_half_width=0, max_passes=1)
    assert np.max(np.abs(tip_only - base)) > 1e-6  # the flanks remain without region growth
    out = remove_spikes(r, C)
    assert np.max(np.abs(out - base)) < 1e-8
    changed = np.flatnonzero(out != r)
    assert changed.tolist() == [2000, 2001, 2002]  # the feet and the base are untouched
    assert not find_spikes(out, C).any()


def test_spike_errors() -> None:
    with pytest.raises(InputError):
        remove_spikes(np.zeros(10), 0.0)
    with pytest.raises(InputError):
        remove_spikes(np.zeros(10), C, max_passes=0)


# ---- curvature processing (Eq. 5-1) and detrending ----------------------------------------


def test_curvature_processing_bridges_narrow_valley() -> None:
    R = C / (2 * np.pi)
    r = np.zeros(GRID_SIZE)
    r[100:103] = -20e-6  # a 3-sample (~3 mm) groove, much narrower than the R contact
    out = curvature_processing(r, C)
    # the flat neighbours (distance <= 2 dx) lift the groove to -(dx^2)/(2R) at most
    dx = C / GRID_SIZE
    assert np.all(out >= r)
    assert np.all(out[100:103] > -((2 * dx) ** 2) / (2 * R) - 1e-15)
    np.testing.assert_array_equal(out[:90], r[:90])


def test_curvature_processing_leaves_smooth_profile() -> None:
    r = 50e-6 * np.sin(8 * TH)
    out = curvature_processing(r, C)
    # the wheel's own curvature dominates: the profile is unchanged
    np.testing.assert_allclose(out, r, atol=1e-15)


def test_curvature_processing_explicit_formula() -> None:
    rng = np.random.default_rng(5)
    n, R = 256, 0.2
    circ = 2 * np.pi * R
    r = rng.normal(0, 1e-4, n)
    out = curvature_processing(r, circ)
    x = np.arange(n) * circ / n
    for i in (0, 17, 128, 255):
        d = (x - x[i] + circ / 2) % circ - circ / 2
        ref = np.max((R + r) * np.cos(d / R)) - R
        assert out[i] == pytest.approx(ref, abs=1e-15)


def test_detrend_endpoints() -> None:
    x = np.linspace(0, 2 * np.pi, 101)
    v = np.sin(3 * x) + 0.5 + 0.2 * x
    out = detrend_endpoints(v, x)
    assert out[0] == pytest.approx(0.0, abs=1e-15)
    assert out[-1] == pytest.approx(0.0, abs=1e-14)
    np.testing.assert_allclose(out, np.sin(3 * x), atol=1e-14)
    np.testing.assert_allclose(detrend_endpoints(v), out, atol=1e-14)


# ---- resampling -----------------------------------------------------------------------------


@pytest.mark.parametrize("method", ["cubic", "fourier"])
def test_resample_uniform_accuracy(method: str) -> None:
    m = 720
    a = np.arange(m) * 2 * np.pi / m + 0.123

    def f(t: np.ndarray) -> np.ndarray:
        return 20e-6 * np.sin(8 * t + 1.0) + 5e-6 * np.cos(23 * t)

    out = resample_periodic(a, f(a), 4096, method=method)  # type: ignore[arg-type]
    tol = 1e-16 if method == "fourier" else 2e-9
    np.testing.assert_allclose(out, f(TH), atol=tol * 1e3 if method == "fourier" else tol)


def test_resample_uneven_and_unsorted() -> None:
    rng = np.random.default_rng(3)
    a = np.sort(rng.uniform(0, 2 * np.pi, 2000))
    a = np.concatenate([a[1000:], a[:1000] + 2 * np.pi])  # origin elsewhere, wrapped angles

    def f(t: np.ndarray) -> np.ndarray:
        return 10e-6 * np.sin(4 * t) + 2e-6 * np.sin(11 * t + 2.0)

    perm = rng.permutation(a.size)
    out = resample_periodic(a[perm], f(a[perm]), 1024)
    np.testing.assert_allclose(out, f(theta_grid(1024)), atol=2e-9)
    lin = resample_periodic(a, f(a), 1024, method="linear")
    np.testing.assert_allclose(lin, f(theta_grid(1024)), atol=3e-8)


def test_resample_fourier_downsamples_without_alias() -> None:
    m = 8192
    a = (np.arange(m) + 0.25) * 2 * np.pi / m
    v = 1e-5 * np.sin(7 * a) + 1e-6 * np.sin(3000 * a)  # order 3000 is above 4096/2
    out = resample_periodic(a, v, 4096, method="fourier")
    np.testing.assert_allclose(out, 1e-5 * np.sin(7 * TH), atol=1e-18)


def test_resample_errors() -> None:
    a = np.linspace(0, 2 * np.pi, 10, endpoint=False)
    with pytest.raises(InputError):
        resample_periodic(a, np.ones(9))
    with pytest.raises(InputError):
        resample_periodic(np.append(a, 2 * np.pi), np.ones(11))  # 0 and 2 pi coincide
    with pytest.raises(InputError):
        resample_periodic(a, np.ones(10), method="quadratic")  # type: ignore[arg-type]
    with pytest.raises(InputError):
        resample_periodic(a**1.1, np.ones(10), method="fourier")


# ---- Eq. 5-4 --------------------------------------------------------------------------------


def test_eq_5_4_seed_numbers() -> None:
    v = 70 / 3.6
    # seed 5.4.4: order 8 at 70 km/h, C = 3.925 m -> 39.6 Hz; order 23 -> 114 Hz
    assert order_to_frequency_hz(8, v, C) == pytest.approx(39.6, abs=0.05)
    assert order_to_frequency_hz(23, v, C) == pytest.approx(114, abs=0.5)
    # seed 5.2: order 40 at 120 km/h ~ 300 Hz, wavelength ~ 100 mm
    assert order_to_frequency_hz(40, 120 / 3.6, C) == pytest.approx(340, rel=0.15)
    assert order_to_wavelength_m(40, C) == pytest.approx(0.098, abs=1e-3)
    orders = np.arange(1, 41)
    np.testing.assert_allclose(
        frequency_to_order(order_to_frequency_hz(orders, v, C), v, C), orders
    )
    np.testing.assert_allclose(wavelength_to_order(order_to_wavelength_m(orders, C), C), orders)


def test_eq_5_4_errors() -> None:
    with pytest.raises(InputError):
        order_to_frequency_hz(8, 0.0, C)
    with pytest.raises(InputError):
        order_to_wavelength_m(0, C)
    with pytest.raises(InputError):
        frequency_to_order(10.0, 10.0, -C)
