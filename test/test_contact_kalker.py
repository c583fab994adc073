"""Tests of polywear_ros.physics.contact.kalker: table nodes, continuity, asymptotes at g = 0.1."""

from __future__ import annotations

import csv
import io
from importlib import resources
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import kalker

NU_COLS = {0.0: "nu0", 0.25: "nu025", 0.5: "nu05"}
COEFFS = ("C11", "C22", "C23")
_SHARED = Path("/work/shared/reference/kalker_coefficients.csv")


def _packaged_text() -> str:
    return (
        resources.files("polywear_ros.physics.contact")
        .joinpath("data/kalker_coefficients.csv")
        .read_text(encoding="utf-8")
    )


def _rows(text: str) -> list[dict[str, str]]:
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return list(csv.DictReader(io.StringIO("\n".join(lines))))


ROWS = _rows(_SHARED.read_text() if _SHARED.exists() else _packaged_text())


def _ab(side: str, g: float) -> tuple[float, float]:
    """Semi-axes (a, b) for a table row: a along x."""
    return (g, 1.0) if side == "a/b" else (1.0, g)


def test_packaged_copy_matches_reference() -> None:
    if not _SHARED.exists():
        pytest.skip("the shared reference table is not available on this machine")
    assert _rows(_packaged_text()) == _rows(_SHARED.read_text())


def test_all_171_published_values() -> None:
    assert len(ROWS) == 19
    checked = 0
    for row in ROWS:
        a, b = _ab(row["side"], float(row["g"]))
        for nu, col in NU_COLS.items():
            values = kalker.creepage_coefficients(a * 7e-3, b * 7e-3, nu)
            for name, value in zip(COEFFS, values, strict=True):
                text = row[f"{name}_{col}"]
                decimals = len(text.split(".")[1])
                assert f"{value:.{decimals}f}" == text, (row["side"], row["g"], nu, name)
                assert value == pytest.approx(float(text), rel=1e-12)
                checked += 1
    assert checked == 171


def test_halves_are_distinct() -> None:
    c_ab = kalker.creepage_coefficients(0.5, 1.0, 0.25)  # a < b
    c_ba = kalker.creepage_coefficients(1.0, 0.5, 0.25)  # a > b
    assert c_ab[0] == pytest.approx(3.62)
    assert c_ba[0] == pytest.approx(5.10)


def test_linear_in_g_between_rows() -> None:
    # midway between a/b = 0.2 and 0.3 at nu = 0: (2.59 + 2.68)/2
    assert kalker.creepage_coefficients(0.25, 1.0, 0.0)[0] == pytest.approx(2.635, rel=1e-12)
    # midway between b/a = 0.2 and 0.1 at nu = 0.5, C23: (7.89 + 18.0)/2
    assert kalker.creepage_coefficients(1.0, 0.15, 0.5)[2] == pytest.approx(12.945, rel=1e-12)


def test_inverse_quadratic_in_nu() -> None:
    nu = 0.3
    c0, c1, c2 = 3.40, 4.12, 5.20  # C11 at a = b
    w0 = (nu - 0.25) * (nu - 0.5) / ((0 - 0.25) * (0 - 0.5))
    w1 = nu * (nu - 0.5) / (0.25 * (0.25 - 0.5))
    w2 = nu * (nu - 0.25) / (0.5 * 0.25)
    expected = 1.0 / (w0 / c0 + w1 / c1 + w2 / c2)
    assert kalker.creepage_coefficients(1.0, 1.0, nu)[0] == pytest.approx(expected, rel=1e-12)


def _max_relative_jump(a: np.ndarray, b: np.ndarray, nu: np.ndarray) -> float:
    c = np.array(kalker.creepage_coefficients(a, b, nu))
    return float(np.max(np.abs(np.diff(c, axis=1)) / c[:, 1:]))


@pytest.mark.parametrize("nu", [0.0, 0.1, 0.25, 0.3, 0.5])
def test_continuous_in_g_at_nodes(nu: float) -> None:
    eps = 1e-9
    for row in ROWS:
        g = float(row["g"])
        if g == 0.1:
            continue  # the asymptote takes over below: tested separately
        for side in ("a/b", "b/a"):
            lo, hi = _ab(side, g * (1 - eps))
            lo2, hi2 = _ab(side, min(g * (1 + eps), 1.0))
            c_minus = np.array(kalker.creepage_coefficients(lo, hi, nu))
            c_plus = np.array(kalker.creepage_coefficients(lo2, hi2, nu))
            np.testing.assert_allclose(c_minus, c_plus, rtol=1e-6)
    # across the a = b row: a/b = 1 - eps (a/b half) and a/b = 1 + eps (b/a half)
    below = np.array(kalker.creepage_coefficients(1.0 - eps, 1.0, nu))
    above = np.array(kalker.creepage_coefficients(1.0 + eps, 1.0, nu))
    np.testing.assert_allclose(below, above, rtol=1e-6)


def test_smooth_sweep_in_aspect_ratio() -> None:
    # a/b from 0.1 to 10 on a fine log grid: the largest step-to-step change is small
    ratio = np.geomspace(0.1, 10.0, 20001)
    step = np.log(ratio[1] / ratio[0])
    for nu in (0.0, 0.28, 0.5):
        jump = _max_relative_jump(ratio, np.ones_like(ratio), np.full_like(ratio, nu))
        assert jump < 20.0 * step, (nu, jump)


def test_continuous_in_nu() -> None:
    nu = np.linspace(0.0, 0.5, 5001)
    for a, b in ((0.1, 1.0), (0.37, 1.0), (1.0, 1.0), (1.0, 0.55), (1.0, 0.1)):
        jump = _max_relative_jump(np.full_like(nu, a), np.full_like(nu, b), nu)
        assert jump < 1e-3, (a, b, jump)


# Relative mismatch asymptote/table at g = 0.1 (measured). The formulas are those of
# docs/conventions.md 8 (Kalker's asymptotic expansions for g -> 0); where they miss 3% at g = 0.1
# the measured value is recorded here instead of tuning the formula (C23 for a < b with nu > 0
# and C11 for a > b with nu > 0 are the known misses).
ASYMPTOTE_TOLERANCE = {
    ("a/b", "C23", 0.25): 0.050,  # measured -4.90 %
    ("a/b", "C23", 0.5): 0.061,  # measured -5.99 %
    ("b/a", "C11", 0.25): 0.037,  # measured -3.60 %
    ("b/a", "C11", 0.5): 0.044,  # measured -4.31 %
}


@pytest.mark.parametrize("side", ["a/b", "b/a"])
@pytest.mark.parametrize("nu", [0.0, 0.25, 0.5])
def test_asymptote_meets_table_at_g_01(side: str, nu: float) -> None:
    g = kalker.G_ASYMPTOTE
    a_t, b_t = _ab(side, g)
    a_s, b_s = _ab(side, g * (1.0 - 1e-12))
    table = kalker.creepage_coefficients(a_t, b_t, nu)
    asym = kalker.creepage_coefficients(a_s, b_s, nu)
    for name, t, s in zip(COEFFS, table, asym, strict=True):
        tol: float = ASYMPTOTE_TOLERANCE.get((side, name, nu), 0.030)
        assert abs(float(s) / float(t) - 1.0) <= tol, (side, name, nu, s, t)


def test_asymptotes_below_g_01() -> None:
    g = 0.01
    nu = 0.3
    c11, c22, c23 = kalker.creepage_coefficients(g, 1.0, nu)
    assert c11 == pytest.approx(np.pi**2 / (4 * (1 - nu)))
    assert c22 == pytest.approx(np.pi**2 / 4)
    assert c23 == pytest.approx(
        np.pi * np.sqrt(g) / (3 * (1 - nu)) * (1 + nu * (np.log(16 / g) - 5))
    )
    L = np.log(16 / g**2)
    c11, c22, c23 = kalker.creepage_coefficients(1.0, g, nu)
    assert c11 == pytest.approx(
        2 * np.pi / ((L - 2 * nu) * g) * (1 + (3 - np.log(4)) / (L - 2 * nu))
    )
    d = (1 - nu) * L + 2 * nu
    assert c22 == pytest.approx(2 * np.pi / g * (1 + (1 - nu) * (3 - np.log(4)) / d) / d)
    assert c23 == pytest.approx(2 * np.pi / (3 * g**1.5 * ((1 - nu) * L - 2 + 4 * nu)))


def test_vectorized_shapes() -> None:
    a = np.array([[0.004, 0.008], [0.012, 0.05]])
    c11, c22, c23 = kalker.creepage_coefficients(a, 0.006, 0.3)
    assert np.shape(c11) == np.shape(c22) == np.shape(c23) == (2, 2)
    for idx in np.ndindex(2, 2):
        single = kalker.creepage_coefficients(float(a[idx]), 0.006, 0.3)
        assert np.asarray(c23)[idx] == pytest.approx(single[2], rel=1e-14)
    assert isinstance(kalker.creepage_coefficients(0.008, 0.006, 0.3)[0], float)


@pytest.mark.parametrize(
    ("a", "b", "nu", "name"),
    [
        (-0.001, 0.006, 0.3, "a_m"),
        (0.008, 0.0, 0.3, "b_m"),
        (np.nan, 0.006, 0.3, "a_m"),
        (0.008, 0.006, 0.51, "poisson_ratio"),
        (0.008, 0.006, -0.01, "poisson_ratio"),
    ],
)
def test_bad_input(a: float, b: float, nu: float, name: str) -> None:
    with pytest.raises(InputError) as err:
        kalker.creepage_coefficients(a, b, nu)
    assert err.value.input_name == name
