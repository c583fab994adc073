"""Tests of the OOR update, the evolution tendency curve and the linear predictor (seed 3.2-3.3).

- update_profile (seed 3.2.2 step 4): k W in phase with an order shrinks it by exactly k B / A;
  the mean and the orders above max_order are removed.
- tendency_curve (Eq. 3-5): a synthetic FRF with known phase crossings gives the boundaries at
  the right frequencies, the right growing/diminishing orders (growth exactly where cos p < 0,
  as growth_ratio of Eq. 3-3 says) and the most dominant growing order.
- frequency_domain_predictor (3.3.5): equal to repeated update_profile with W from the FRF.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import theta_grid
from polywear_ros.physics.oor.spectrum import order_coefficients, relative_phase_rad
from polywear_ros.programs.prediction.evolution import (
    frequency_domain_predictor,
    growth_ratio,
    linear_wear,
    synthesize_orders,
    tendency_curve,
    update_profile,
)

N = 4096
THETA = theta_grid(N)
C = 3.925  # seed locomotive wheel circumference, m
V70 = 70.0 / 3.6


# --------------------------------------------------------------------------------------------
# update_profile
# --------------------------------------------------------------------------------------------


@pytest.mark.parametrize("fraction", [0.0, 0.2, 1.0, 1.5])
def test_update_shrinks_an_in_phase_order_by_exactly_k_b_over_a(fraction: float) -> None:
    a = 10e-6
    profile = 3e-6 + a * np.sin(5 * THETA + 0.7) + 2e-6 * np.sin(50 * THETA)
    k = 1e6
    b = fraction * a / k
    wear = 2e-9 + b * np.sin(5 * THETA + 0.7)  # phase 0: the bump wears (diminishing)
    new = update_profile(profile, wear, k, 40)
    expected = (1.0 - fraction) * a * np.sin(5 * THETA + 0.7)
    np.testing.assert_allclose(new, expected, atol=1e-12 * a)
    assert abs(new.mean()) < 1e-15
    c = order_coefficients(new, 60)
    assert np.all(np.abs(c[40:]) < 1e-15)  # order 50 filtered out


def test_update_grows_an_order_in_antiphase() -> None:
    a, k = 10e-6, 1e6
    profile = a * np.sin(11 * THETA)
    wear = 1e-12 * np.sin(11 * THETA + math.pi)  # wear in the troughs: growing (p = 180 deg)
    new = update_profile(profile, wear, k, 40)
    ratio = abs(order_coefficients(new, 11)[10]) / a
    assert ratio == pytest.approx(1.0 + k * 1e-12 / a, rel=1e-12)
    assert ratio == pytest.approx(float(growth_ratio(k * 1e-12 / a, math.pi)), rel=1e-12)


def test_update_matches_eq_3_2_for_any_phase() -> None:
    a, k = 8e-6, 1e6
    for p in np.linspace(0.0, 2 * math.pi, 13):
        b = 2e-12
        profile = a * np.sin(7 * THETA)
        new = update_profile(profile, b * np.sin(7 * THETA + p), k, 40)
        c = order_coefficients(new, 7)[6]
        bk = k * b
        # Eq. 3-2: amplitude sqrt(A^2 - 2 A B cos p + B^2), phase atan(-B sin p / (A - B cos p))
        assert abs(c) == pytest.approx(
            math.sqrt(a * a - 2 * a * bk * math.cos(p) + bk * bk), rel=1e-12
        )
        assert np.angle(c) == pytest.approx(
            math.atan2(-bk * math.sin(p), a - bk * math.cos(p)), abs=1e-10
        )


def test_update_errors() -> None:
    ok = np.zeros(N)
    with pytest.raises(InputError, match="wear_per_revolution_m"):
        update_profile(ok, np.zeros(N - 1), 1.0, 40)
    with pytest.raises(InputError, match="amplification"):
        update_profile(ok, ok, -1.0, 40)
    with pytest.raises(InputError, match="max_order"):
        update_profile(ok, ok, 1.0, 0)
    bad = ok.copy()
    bad[3] = np.nan
    with pytest.raises(InputError, match="radius_deviation_m"):
        update_profile(bad, ok, 1.0, 40)


# --------------------------------------------------------------------------------------------
# tendency curve
# --------------------------------------------------------------------------------------------


def _phase(f: np.ndarray) -> np.ndarray:
    """Wear phase falling linearly: 180 deg at 0 Hz, 90 deg at 59 Hz, -90 deg at 177 Hz."""
    return math.pi * (1.0 - f / 118.0)


def _magnitude(f: np.ndarray) -> np.ndarray:
    return 1e-4 / (1.0 + ((f - 50.0) / 15.0) ** 2) + 2e-5


def _synthetic_frf(f: np.ndarray) -> np.ndarray:
    return _magnitude(f) * np.exp(1j * _phase(f))


def test_boundaries_at_the_phase_crossings() -> None:
    f = np.linspace(1.0, 250.0, 2491)
    curve = tendency_curve(f, _synthetic_frf(f))
    np.testing.assert_allclose(curve.boundary_frequencies_hz, [59.0, 177.0], atol=1e-3)
    assert curve.growth_above_boundary.tolist() == [False, True]
    assert np.max(np.abs(curve.tendency)) == pytest.approx(1.0)
    expected = -np.cos(_phase(f)) * _magnitude(f)
    np.testing.assert_allclose(curve.tendency, expected / np.max(np.abs(expected)), rtol=1e-12)
    # growth exactly where cos p < 0, consistent with Eq. 3-3 at the tiny B/A of one revolution
    grows = growth_ratio(1e-9, _phase(f)) > 1.0
    np.testing.assert_array_equal(curve.tendency > 0.0, grows)


def test_growing_diminishing_and_dominant_orders_at_70_kmh() -> None:
    f = np.linspace(0.5, 250.0, 4991)
    curve = tendency_curve(f, _synthetic_frf(f))
    at = curve.orders_at_speed(V70, C, 40)
    orders = np.arange(1, 41)
    f_orders = V70 * orders / C
    exact = -np.cos(_phase(f_orders)) * _magnitude(f_orders)
    assert at.growing_orders.tolist() == orders[exact > 0].tolist()
    assert at.diminishing_orders.tolist() == orders[exact < 0].tolist()
    # 59 Hz is order 11.9 at 70 km/h: orders up to 11 grow (seed Figure 3-7's shape), 12..35
    # diminish (177 Hz = order 35.7), 36..40 grow again
    assert at.growing_orders.tolist() == [*range(1, 12), *range(36, 41)]
    np.testing.assert_allclose(at.boundary_orders, np.array([59.0, 177.0]) * C / V70, rtol=1e-4)
    assert at.dominant_growing_order == int(orders[np.argmax(exact)])
    np.testing.assert_allclose(at.frequencies_hz, f_orders, rtol=1e-15)
    for o in at.growing_orders:  # each growing order grows under Eq. 3-3
        assert growth_ratio(1e-9, _phase(np.array([f_orders[o - 1]])))[0] > 1.0


def test_higher_speed_moves_the_boundary_order_down() -> None:
    f = np.linspace(0.5, 250.0, 4991)
    curve = tendency_curve(f, _synthetic_frf(f))
    low, high = curve.orders_at_speed(V70, C, 40), curve.orders_at_speed(120 / 3.6, C, 40)
    assert high.boundary_orders[0] < low.boundary_orders[0]
    assert high.boundary_orders[0] == pytest.approx(59.0 * C / (120 / 3.6), rel=1e-4)


def test_exact_zeros_and_out_of_range_orders() -> None:
    f = np.array([10.0, 20.0, 30.0, 40.0, 50.0])
    h = np.array([-1.0, 0.0, 0.0, 2.0, 1.0]) + 0j  # tendency = -Re H: +1, 0, 0, -2, -1
    curve = tendency_curve(f, h)
    assert curve.boundary_frequencies_hz.tolist() == [25.0]
    assert curve.growth_above_boundary.tolist() == [False]
    at = curve.orders_at_speed(10.0, 1.0, 6)  # orders at 10..60 Hz; 60 Hz is outside
    assert np.isnan(at.tendency[5])
    assert at.growing_orders.tolist() == [1]
    assert at.diminishing_orders.tolist() == [4, 5]
    assert at.dominant_growing_order == 1
    none_grow = tendency_curve(f, np.ones(5) + 0j).orders_at_speed(10.0, 1.0, 5)
    assert none_grow.dominant_growing_order is None


def test_tendency_errors() -> None:
    f = np.linspace(1.0, 10.0, 10)
    with pytest.raises(InputError, match="wear_frf"):
        tendency_curve(f, np.ones(9))
    with pytest.raises(InputError, match="frequencies_hz"):
        tendency_curve(f[::-1], np.ones(10))
    with pytest.raises(InputError, match="wear_frf"):
        tendency_curve(f, 1j * np.ones(10))  # phase 90 deg everywhere: no tendency
    curve = tendency_curve(f, -np.ones(10))
    with pytest.raises(InputError, match="speed_mps"):
        curve.orders_at_speed(0.0, C, 40)


# --------------------------------------------------------------------------------------------
# linear predictor
# --------------------------------------------------------------------------------------------


def _measured_like(rng: np.random.Generator) -> np.ndarray:
    orders = np.arange(1, 61)
    amp = 5e-6 / orders * rng.uniform(0.5, 1.5, orders.size)
    c = amp * np.exp(1j * rng.uniform(0, 2 * math.pi, orders.size))
    return 4e-6 + synthesize_orders(c, N)  # with a mean and orders above 40


def test_synthesize_inverts_order_coefficients() -> None:
    rng = np.random.default_rng(1)
    c = rng.normal(size=40) + 1j * rng.normal(size=40)
    np.testing.assert_allclose(order_coefficients(synthesize_orders(c, N), 40), c, rtol=1e-12)
    np.testing.assert_allclose(
        synthesize_orders(np.array([1.0 + 0j]), N), np.sin(THETA), atol=1e-15
    )


def test_linear_wear_of_a_sine_has_the_frf_phase() -> None:
    h = np.zeros(40, dtype=complex)
    h[10] = 3e-7 * np.exp(2.5j)
    w = linear_wear(10e-6 * np.sin(11 * THETA), h, mean_wear_m=2e-9)
    np.testing.assert_allclose(w, 2e-9 + 3e-12 * np.sin(11 * THETA + 2.5), atol=1e-24)
    assert relative_phase_rad(w, np.sin(11 * THETA), 11)[10] == pytest.approx(2.5)


def test_predictor_equals_repeated_update_profile() -> None:
    rng = np.random.default_rng(7)
    profile = _measured_like(rng)
    m, k, iterations = 40, 1e6, 10
    f = V70 * np.arange(1, m + 1) / C
    h = 5e-8 * _synthetic_frf(f) / 1e-4  # |H| k up to 0.05 per iteration
    result = frequency_domain_predictor(profile, h, k, iterations, revolutions_per_iteration=5)
    assert result.profiles_m.shape == (iterations + 1, N)
    np.testing.assert_array_equal(result.profiles_m[0], profile)
    current = profile
    for i in range(1, iterations + 1):
        wear = linear_wear(current, h, mean_wear_m=1.6e-9)
        current = update_profile(current, wear, k, m)
        scale = np.max(np.abs(current))
        assert np.max(np.abs(result.profiles_m[i] - current)) <= 1e-10 * scale, i
    c_first = order_coefficients(result.profiles_m[1], m)
    np.testing.assert_allclose(
        np.abs(c_first) / np.abs(order_coefficients(profile, m)),
        result.growth_per_iteration,
        rtol=1e-10,
    )
    np.testing.assert_allclose(
        result.growth_per_iteration,
        growth_ratio(k * np.abs(h), np.mod(np.angle(h), 2 * math.pi)),
        rtol=1e-12,
    )
    assert result.represented_revolutions[-1] == pytest.approx(iterations * k)
    assert result.revolutions_per_iteration == 5


def test_predictor_growing_orders_follow_the_tendency_curve() -> None:
    m, k = 40, 1e6
    f = V70 * np.arange(1, m + 1) / C
    # k |H| <= 5e-3: the growth margin k |H| / 2 of Eq. 3-3 around 90 and 270 deg is smaller
    # than the distance of every order's phase from them
    h = 5e-9 * _synthetic_frf(f) / 1e-4
    profile = synthesize_orders(np.full(m, 1e-6 + 0j), N)  # 0 dB in every order
    result = frequency_domain_predictor(profile, h, k, 10)
    grew = result.order_level_db[-1] > result.order_level_db[0]
    ff = np.linspace(0.5, 250.0, 4991)
    at = tendency_curve(ff, _synthetic_frf(ff)).orders_at_speed(V70, C, m)
    assert (np.flatnonzero(grew) + 1).tolist() == at.growing_orders.tolist()
    assert int(np.argmax(result.order_level_db[-1])) + 1 == at.dominant_growing_order


def test_predictor_errors() -> None:
    ok = np.zeros(N)
    with pytest.raises(InputError, match="wear_frf_per_order"):
        frequency_domain_predictor(ok, np.ones(N // 2), 1.0, 3)
    with pytest.raises(InputError, match="iterations"):
        frequency_domain_predictor(ok, np.ones(40), 1.0, -1)
    with pytest.raises(InputError, match="revolutions_per_iteration"):
        frequency_domain_predictor(ok, np.ones(40), 1.0, 3, revolutions_per_iteration=0)
    with pytest.raises(InputError, match="wear_frf_per_order"):
        frequency_domain_predictor(ok, [np.nan], 1.0, 3)
