"""Tests of physics.oor.spectrum: Eq. 5-3 order levels, Eq. 5-2 one-third octaves, ISO 3095."""

from __future__ import annotations

import csv
import math
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import GRID_SIZE, fourier_filter, theta_grid
from polywear_ros.physics.oor.spectrum import (
    dominant_order,
    iso3095_exceedance_db,
    iso3095_limit,
    order_amplitudes_m,
    order_coefficients,
    order_levels_db,
    order_phases_rad,
    relative_phase_rad,
    third_octave_band_edges_per_m,
    third_octave_levels,
)
from polywear_ros.programs.prediction.evolution import growth_ratio

C = 3.925
TH = theta_grid()
REFERENCE_CSV = Path("/work/shared/reference/iso3095_rail_roughness_limit.csv")


def circ_diff(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)


def test_order_19_sine_reads_20_db() -> None:
    r = 10e-6 * np.sin(19 * TH)
    levels = order_levels_db(r, 40)
    assert levels.shape == (40,)
    assert levels[18] == pytest.approx(20.0, abs=1e-10)
    assert np.all(levels[np.arange(40) != 18] < -150.0)
    assert order_amplitudes_m(r, 40)[18] == pytest.approx(10e-6, rel=1e-12)
    assert dominant_order(r, 40) == 19


def test_phase_convention() -> None:
    # A sin(O theta) has phase 0, A cos(O theta) pi/2, A sin(O theta + p) has p
    for order in (1, 8, 19, 40, 1000):
        assert circ_diff(order_phases_rad(np.sin(order * TH), order)[-1], 0.0) < 1e-10
        assert circ_diff(order_phases_rad(np.cos(order * TH), order)[-1], np.pi / 2) < 1e-10
        for p in (0.3, 2.0, 4.5):
            got = order_phases_rad(3e-6 * np.sin(order * TH + p), order)[-1]
            assert circ_diff(got, p) < 1e-10
    ph = order_phases_rad(np.sin(5 * TH) + 0 * TH, 10)
    assert np.all((ph >= 0) & (ph < 2 * np.pi))
    c = order_coefficients(2e-6 * np.sin(7 * TH + 1.1), 7)[-1]
    assert c == pytest.approx(2e-6 * np.exp(1.1j), rel=1e-10)


def test_relative_phase_and_growth() -> None:
    # OOR A sin(O theta); wear B sin(O theta + p). Removing the wear grows the order iff cos p < 0
    A, B, order = 20e-6, 1e-7, 12
    oor = A * np.sin(order * TH)
    for p_deg in (0.0, 45.0, 100.0, 180.0, 250.0, 300.0):
        p = math.radians(p_deg)
        wear = B * np.sin(order * TH + p)
        rel = relative_phase_rad(wear, oor, 20)[order - 1]
        assert circ_diff(rel, p) < 1e-9
        new = oor - wear
        ratio = order_amplitudes_m(new, 20)[order - 1] / A
        assert ratio == pytest.approx(float(growth_ratio(B / A, rel)), rel=1e-12)
        assert (ratio > 1.0) == (math.cos(p) < 0.0)
    # a rotated pair has the same relative phase
    wear = B * np.sin(order * TH + 2.0)
    rel = relative_phase_rad(np.roll(wear, 37), np.roll(oor, 37), 20)[order - 1]
    assert circ_diff(rel, 2.0) < 1e-9
    assert np.isnan(relative_phase_rad(wear, oor, 20)[0])  # no order 1 in the reference


def test_nyquist_amplitude() -> None:
    n = 64
    x = 3e-6 * np.cos(np.pi * np.arange(n))
    assert order_amplitudes_m(x, n // 2)[-1] == pytest.approx(3e-6)


def test_order_errors() -> None:
    with pytest.raises(InputError):
        order_levels_db(np.zeros(64), 0)
    with pytest.raises(InputError):
        order_levels_db(np.zeros(64), 33)
    with pytest.raises(InputError):
        order_amplitudes_m(np.array([1.0, np.inf, 0.0, 1.0]), 1)
    with pytest.raises(InputError):
        relative_phase_rad(np.zeros(64), np.zeros(32), 4)


# ---- one-third octave bands ------------------------------------------------------------------


def test_third_octave_preserves_energy_of_order_19() -> None:
    r = 10e-6 * np.sin(19 * TH)
    wl, lv = third_octave_levels(r, C)
    energy = np.sum(10 ** (lv / 10))  # um^2
    assert energy == pytest.approx(50.0, rel=0.01)  # mean square of 10 um sine = 50 um^2
    # order 19 (wavelength C/19 = 0.2066 m, 4.84 1/m) lies inside the 0.2 m band: 17.0 dB
    band = int(np.argmax(lv))
    assert wl[band] == pytest.approx(10**-0.7)
    assert lv[band] == pytest.approx(10 * math.log10(50.0), abs=1e-9)
    assert np.all(np.diff(wl) < 0)


def test_third_octave_line_on_band_edge_is_split() -> None:
    # choose C so that order 10 sits exactly on the 1.0 .. 1.259 1/m band edge 10^0.05
    edge = 10**0.05
    circ = 10 / edge
    r = 1e-5 * np.sin(10 * theta_grid(512))
    _, lv = third_octave_levels(r, circ)
    e = 10 ** (lv / 10)
    top2 = np.sort(e)[-2:]
    np.testing.assert_allclose(top2, [25.0, 25.0], rtol=1e-9)  # half each side of the edge
    assert np.sum(e) == pytest.approx(50.0, rel=1e-9)


def test_band_edges() -> None:
    lo, hi = third_octave_band_edges_per_m([0, 10])
    np.testing.assert_allclose(lo * hi, [1.0, 100.0])  # geometric centres 1 and 10 1/m
    np.testing.assert_allclose(hi / lo, 10**0.1)


@settings(max_examples=25, deadline=None)
@given(st.integers(min_value=0, max_value=2**31), st.integers(min_value=2, max_value=200))
def test_third_octave_energy_equals_variance(seed: int, max_order: int) -> None:
    rng = np.random.default_rng(seed)
    r = fourier_filter(rng.normal(0, 1e-5, GRID_SIZE), max_order)
    wl, lv = third_octave_levels(r, C, max_order=max_order)
    finite = np.isfinite(lv)
    assert np.sum(10 ** (lv[finite] / 10)) * 1e-12 == pytest.approx(np.var(r), rel=1e-9)
    assert wl.shape == lv.shape


# ---- ISO 3095 ----------------------------------------------------------------------------------


def test_iso3095_limit_matches_reference_table() -> None:
    with REFERENCE_CSV.open() as f:
        rows = [row for row in csv.reader(f) if row and not row[0].startswith("#")][1:]
    wl = np.array([float(a) for a, _ in rows])
    lv = np.array([float(b) for _, b in rows])
    np.testing.assert_allclose(iso3095_limit(wl), lv, atol=1e-12)
    # exact band centres give the same levels as the nominal labels
    k = np.round(-10 * np.log10(wl))
    np.testing.assert_allclose(iso3095_limit(10 ** (-k / 10)), lv, atol=1e-12)
    assert math.isnan(float(iso3095_limit(1.0)))
    assert math.isnan(float(iso3095_limit(0.001)))
    mid = float(iso3095_limit(10**-0.45))  # half-way between 0.4 m (17.1) and 0.315 m (15.0)
    assert mid == pytest.approx(16.05)
    with pytest.raises(InputError):
        iso3095_limit(-0.1)


def test_iso3095_exceedance() -> None:
    r = 10e-6 * np.sin(19 * TH)  # 17 dB in the 0.2 m band, limit there 11 dB
    wl, lv = third_octave_levels(r, C)
    ex = iso3095_exceedance_db(wl, lv)
    band = int(np.argmax(lv))
    assert ex[band] == pytest.approx(10 * math.log10(50) - 11.0, abs=1e-9)
    assert np.all(np.isnan(ex[wl > 0.45]))
    assert np.nanmax(ex) == ex[band]
    with pytest.raises(InputError):
        iso3095_exceedance_db(wl, lv[:-1])


# ---- property tests -------------------------------------------------------------------------


profiles = st.lists(
    st.tuples(
        st.integers(min_value=1, max_value=200),
        st.floats(min_value=1e-7, max_value=1e-4),
        st.floats(min_value=0.0, max_value=2 * math.pi),
    ),
    min_size=1,
    max_size=8,
)


def build(components: list[tuple[int, float, float]]) -> np.ndarray:
    return sum((a * np.sin(o * TH + p) for o, a, p in components), np.zeros(GRID_SIZE))


@settings(max_examples=40, deadline=None)
@given(profiles, st.integers(min_value=0, max_value=GRID_SIZE - 1))
def test_order_levels_invariant_to_rotation(components: list, shift: int) -> None:
    r = build(components)
    a = order_amplitudes_m(r, 200)
    b = order_amplitudes_m(np.roll(r, shift), 200)
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-15 + 1e-9 * a.max())
    # the phase of each order moves by O * shift * 2 pi / N
    order = components[0][0]
    ph_a = order_phases_rad(r, 200)[order - 1]
    ph_b = order_phases_rad(np.roll(r, shift), 200)[order - 1]
    assert circ_diff(ph_b - ph_a, -order * shift * 2 * np.pi / GRID_SIZE) < 1e-6


@settings(max_examples=40, deadline=None)
@given(st.integers(min_value=0, max_value=2**31), st.sampled_from([16, 64, 255, 1000, 4096]))
def test_parseval(seed: int, n: int) -> None:
    rng = np.random.default_rng(seed)
    r = rng.normal(0.0, 1e-5, n) + 3e-5
    amp = order_amplitudes_m(r, n // 2)
    power = amp**2 / 2
    if n % 2 == 0:
        power[-1] = amp[-1] ** 2
    assert np.sum(power) == pytest.approx(np.var(r), rel=1e-10)


@settings(max_examples=30, deadline=None)
@given(profiles)
def test_amplitudes_recover_components(components: list) -> None:
    merged: dict[int, complex] = {}
    for o, a, p in components:
        merged[o] = merged.get(o, 0) + a * np.exp(1j * p)
    r = build(components)
    c = order_coefficients(r, 200)
    for o, coef in merged.items():
        assert abs(c[o - 1] - coef) < 1e-15 + 1e-10 * abs(coef)
