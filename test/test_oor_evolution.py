"""Tests of prediction.evolution: seed Eq. 3-3 (growth ratio) and Eq. 3-6 (revolutions)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.prediction.evolution import growth_ratio, revolutions_for_repetition

C = 3.925  # the seed's locomotive wheel circumference, m


@pytest.mark.parametrize(
    ("factor", "expected"),
    [(1 / 5, 1), (1 / 5.3, 10), (1 / 5.74, 50), (2.0, 2), (3.3, 33)],
)
def test_eq_3_6_seed_examples(factor: float, expected: int) -> None:
    # seed 3.3.4.1: C/5, C/5.3, C/5.74, 2C, 3.3C -> n = 1, 10, 50, 2, 33
    assert revolutions_for_repetition(C * factor, C) == expected
    assert revolutions_for_repetition(factor, 1.0) == expected


def test_eq_3_6_examples_written_as_divisions() -> None:
    assert revolutions_for_repetition(C / 5.3, C) == 10
    assert revolutions_for_repetition(C / 5.74, C) == 50


def test_eq_3_6_n_rolls_whole_wavelengths() -> None:
    for L in (0.6, 0.37, 1.234, 7.5):
        n = revolutions_for_repetition(L, C)
        m = n * C / L
        assert abs(m - round(m)) < 1e-6 * m
        # no smaller number of revolutions gives a whole number of wavelengths
        for k in range(1, min(n, 2000)):
            q = k * C / L
            assert abs(q - round(q)) > 1e-9 * q


def test_eq_3_6_tolerance_gives_shorter_period() -> None:
    L = C / 5.0003
    assert revolutions_for_repetition(L, C) == 10000
    assert revolutions_for_repetition(L, C, rtol=1e-3) == 1


def test_eq_3_6_errors() -> None:
    with pytest.raises(InputError):
        revolutions_for_repetition(0.0, C)
    with pytest.raises(InputError):
        revolutions_for_repetition(0.5, -1.0)
    with pytest.raises(InputError):
        revolutions_for_repetition(math.nan, C)
    with pytest.raises(InputError):
        revolutions_for_repetition(0.5, C, rtol=2.0)
    with pytest.raises(InputError):
        revolutions_for_repetition(C / 5.74, C, max_revolutions=20)


def test_eq_3_3_growth_region_at_small_b_over_a() -> None:
    # seed Figure 3-3 upper: B/A = 1e-5, growth exactly for 90 < phase < 270 deg, max at 180
    deg = np.arange(0.0, 360.0, 0.25)
    deg = deg[(deg != 90.0) & (deg != 270.0)]
    ratio = growth_ratio(1e-5, np.deg2rad(deg))
    grows = ratio > 1.0
    np.testing.assert_array_equal(grows, (deg > 90.0) & (deg < 270.0))
    assert deg[np.argmax(ratio)] == 180.0
    assert ratio.max() == pytest.approx(1.0 + 1e-5, rel=1e-12)
    assert ratio.min() == pytest.approx(1.0 - 1e-5, rel=1e-12)


def test_eq_3_3_closed_form_and_broadcast() -> None:
    ba = np.array([[0.0], [0.3], [1.0], [2.5]])
    ph = np.linspace(0.0, 2 * np.pi, 13)
    got = growth_ratio(ba, ph)
    assert got.shape == (4, 13)
    expected = np.sqrt(ba**2 - 2 * ba * np.cos(ph) + 1.0)
    np.testing.assert_allclose(got, expected, rtol=1e-13, atol=1e-15)
    # Eq. 3-2 directly: A sin(x) - B sin(x + phi) has amplitude A * ratio
    x = np.linspace(0.0, 2 * np.pi, 20001)
    A, B, phi = 2.0, 0.7, 2.2
    amp = np.max(np.abs(A * np.sin(x) - B * np.sin(x + phi)))
    assert amp / A == pytest.approx(float(growth_ratio(B / A, phi)), rel=1e-6)


def test_eq_3_3_errors() -> None:
    with pytest.raises(InputError):
        growth_ratio(-1e-5, 0.0)
    with pytest.raises(InputError):
        growth_ratio(1e-5, np.nan)
