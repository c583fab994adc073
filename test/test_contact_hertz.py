"""Tests of physics.contact.hertz against reference/hertz_m_n.csv and analytic limits."""

from __future__ import annotations

import csv
from pathlib import Path

import numpy as np
import pytest
from scipy import optimize, special

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import hertz

E = 2.1e11
NU = 0.3
E_STAR = E / (2.0 * (1.0 - NU**2))

# The check table (a copy of reference/hertz_m_n.csv; the shared file is used when present).
_SHARED = Path("/work/shared/reference/hertz_m_n.csv")
_TABLE = """theta_deg,B_over_A,m,n,delta_factor,b_over_a
5,524.6,11.2381,0.2381,0.2969,0.0212
10,130.6,6.6115,0.3110,0.4280,0.0470
15,57.70,4.8077,0.3657,0.5253,0.0761
20,32.16,3.8160,0.4121,0.6038,0.1080
25,20.35,3.1788,0.4540,0.6698,0.1428
30,13.93,2.7306,0.4931,0.7263,0.1806
35,10.06,2.3961,0.5306,0.7752,0.2214
40,7.549,2.1357,0.5673,0.8177,0.2656
45,5.828,1.9265,0.6038,0.8547,0.3134
50,4.599,1.7541,0.6407,0.8867,0.3652
55,3.690,1.6094,0.6783,0.9143,0.4215
60,3.000,1.4858,0.7171,0.9376,0.4826
65,2.464,1.3788,0.7575,0.9570,0.5494
70,2.040,1.2851,0.7999,0.9726,0.6225
75,1.698,1.2020,0.8448,0.9847,0.7028
80,1.420,1.1278,0.8927,0.9932,0.7915
85,1.191,1.0609,0.9442,0.9983,0.8900
90,1,1,1,1,1
"""


def _rows() -> list[dict[str, str]]:
    text = _SHARED.read_text() if _SHARED.exists() else _TABLE
    lines = [ln for ln in text.splitlines() if ln.strip() and not ln.startswith("#")]
    return list(csv.DictReader(lines))


def _half_last_digit(s: str) -> float:
    decimals = len(s.split(".")[1]) if "." in s else 0
    return 0.5 * 10.0**-decimals + 1e-12


ROWS = [r for r in _rows() if 10.0 <= float(r["theta_deg"]) <= 90.0]


def test_table_rows_present() -> None:
    assert len(ROWS) == 17


@pytest.mark.parametrize("row", ROWS, ids=lambda r: f"theta{r['theta_deg']}")
def test_timoshenko_m_n_table(row: dict[str, str]) -> None:
    theta = np.radians(float(row["theta_deg"]))
    A = 0.7
    B = A * (1.0 + np.cos(theta)) / (1.0 - np.cos(theta))  # cos(theta) = (B - A)/(A + B)
    P = 1.2e5
    patch = hertz.contact_patch(P, A, B, E, NU)
    base = (3.0 * P / (4.0 * E_STAR * (A + B))) ** (1.0 / 3.0)
    delta_base = ((3.0 * P / (4.0 * E_STAR)) ** 2 * (A + B)) ** (1.0 / 3.0)
    got = {
        "m": patch.a_m / base,
        "n": patch.b_m / base,
        "delta_factor": patch.approach_m / delta_base,
        "b_over_a": patch.b_m / patch.a_m,
    }
    for key, value in got.items():
        assert abs(value - float(row[key])) <= _half_last_digit(row[key]), (key, value, row[key])
    assert patch.a_m >= patch.b_m  # A < B: the longer axis lies along x


def test_independent_ellipk_ellipe_solution() -> None:
    """Hertz solved with scipy ellipk/ellipe (m = k^2) and brentq agrees with the module."""
    A, B = 0.8, 4.0
    P = 9.0e4

    def ratio_residual(m: float) -> float:
        K, Ee = special.ellipk(m), special.ellipe(m)
        return (Ee / (1.0 - m) - K) / (K - Ee) - B / A

    m = optimize.brentq(ratio_residual, 1e-9, 1.0 - 1e-12, xtol=1e-15)
    K, Ee = special.ellipk(m), special.ellipe(m)
    major = (3.0 * P * (K - Ee) / m / (2.0 * np.pi * E_STAR * A)) ** (1.0 / 3.0)
    minor = major * np.sqrt(1.0 - m)
    delta = 3.0 * P * K / (2.0 * np.pi * E_STAR * major)
    patch = hertz.contact_patch(P, A, B, E, NU)
    assert patch.a_m == pytest.approx(major, rel=1e-9)
    assert patch.b_m == pytest.approx(minor, rel=1e-9)
    assert patch.approach_m == pytest.approx(delta, rel=1e-9)
    assert patch.p0_pa == pytest.approx(3.0 * P / (2.0 * np.pi * major * minor), rel=1e-9)


def test_swap_when_a_greater_than_b() -> None:
    P = 1.0e5
    p1 = hertz.contact_patch(P, 0.8, 3.0, E, NU)  # A < B: a > b
    p2 = hertz.contact_patch(P, 3.0, 0.8, E, NU)  # A > B: a < b
    assert p1.a_m > p1.b_m
    assert p2.a_m < p2.b_m
    assert p2.a_m == pytest.approx(p1.b_m, rel=1e-12)
    assert p2.b_m == pytest.approx(p1.a_m, rel=1e-12)
    assert p2.p0_pa == pytest.approx(p1.p0_pa, rel=1e-12)
    assert p2.approach_m == pytest.approx(p1.approach_m, rel=1e-12)


def test_circular_contact_analytic() -> None:
    R = 0.45
    A = B = 1.0 / (2.0 * R)
    N = np.array([1.0e3, 5.0e4, 1.2e5])
    patch = hertz.contact_patch(N, A, B, E, NU)
    a_ref = (3.0 * N * R / (4.0 * E_STAR)) ** (1.0 / 3.0)
    np.testing.assert_allclose(patch.a_m, a_ref, rtol=1e-12)
    np.testing.assert_allclose(patch.b_m, a_ref, rtol=1e-12)
    np.testing.assert_allclose(patch.approach_m, a_ref**2 / R, rtol=1e-12)
    np.testing.assert_allclose(patch.p0_pa, 3.0 * N / (2.0 * np.pi * a_ref**2), rtol=1e-12)


def test_near_circular_is_continuous() -> None:
    A = 0.9
    exact = hertz.contact_patch(1e5, A, A, E, NU)
    near = hertz.contact_patch(1e5, A, A * (1.0 + 1e-9), E, NU)
    assert near.a_m == pytest.approx(exact.a_m, rel=1e-6)
    assert near.b_m == pytest.approx(exact.b_m, rel=1e-6)
    assert near.approach_m == pytest.approx(exact.approach_m, rel=1e-6)


def test_hertz_constant_consistency() -> None:
    A, B = 0.8, (1.0 / 0.3 - 1.0) / 2.0
    N = np.linspace(1.0e3, 2.5e5, 7)
    patch = hertz.contact_patch(N, A, B, E, NU)
    c_h = hertz.hertz_constant(A, B, E, NU)
    np.testing.assert_allclose(c_h * patch.approach_m**1.5, N, rtol=1e-12)
    k = hertz.normal_stiffness(N, A, B, E, NU)
    np.testing.assert_allclose(k, 1.5 * c_h ** (2.0 / 3.0) * N ** (1.0 / 3.0), rtol=1e-12)
    # dN/d(delta) by central differences of N(delta) = C_H delta^1.5
    d = patch.approach_m
    h = 1e-6 * d
    fd = c_h * ((d + h) ** 1.5 - (d - h) ** 1.5) / (2.0 * h)
    np.testing.assert_allclose(k, fd, rtol=1e-8)


def test_seed_patch_size() -> None:
    """r0 = 0.625 m, R_rail = 0.3 m, R_wheel = -1.0 m gives about seed a, b.

    See docs/conventions.md section 7.
    """
    patch = hertz.contact_patch(122e3, 1.0 / (2 * 0.625), (1 / 0.3 - 1 / 1.0) / 2, E, NU)
    assert patch.a_m == pytest.approx(8.6e-3, rel=0.05)
    assert patch.b_m == pytest.approx(6.6e-3, rel=0.05)


def test_vectorized_and_zero_load() -> None:
    N = np.array([[0.0, 1.0e4], [5.0e4, 1.0e5]])
    patch = hertz.contact_patch(N, 0.8, 2.0, E, NU)
    a, p0, approach = (np.asarray(v) for v in (patch.a_m, patch.p0_pa, patch.approach_m))
    assert a.shape == (2, 2)
    for idx in np.ndindex(2, 2):
        single = hertz.contact_patch(float(N[idx]), 0.8, 2.0, E, NU)
        assert a[idx] == pytest.approx(single.a_m, rel=1e-14)
        assert p0[idx] == pytest.approx(single.p0_pa, rel=1e-14)
    assert a[0, 0] == 0.0
    assert p0[0, 0] == 0.0
    assert approach[0, 0] == 0.0
    assert np.all(np.isfinite(p0))
    assert hertz.normal_stiffness(0.0, 0.8, 2.0, E, NU) == 0.0
    curv = hertz.contact_patch(1e5, np.array([0.5, 1.0, 2.0]), 1.0, E, NU)
    ca, cb = np.asarray(curv.a_m), np.asarray(curv.b_m)
    assert ca[0] > cb[0]
    assert ca[2] < cb[2]
    assert isinstance(hertz.contact_patch(1e5, 0.8, 2.0, E, NU).a_m, float)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"normal_force_n": -1.0}, "normal_force_n"),
        ({"normal_force_n": np.nan}, "normal_force_n"),
        ({"curvature_a_1pm": 0.0}, "curvature_a_1pm"),
        ({"curvature_b_1pm": -1.0}, "curvature_b_1pm"),
        ({"youngs_modulus_pa": 0.0}, "youngs_modulus_pa"),
        ({"poisson_ratio": 0.6}, "poisson_ratio"),
        ({"poisson_ratio": -0.1}, "poisson_ratio"),
    ],
)
def test_bad_input(kwargs: dict[str, float], name: str) -> None:
    args = {
        "normal_force_n": 1e5,
        "curvature_a_1pm": 0.8,
        "curvature_b_1pm": 2.0,
        "youngs_modulus_pa": E,
        "poisson_ratio": NU,
    }
    args.update(kwargs)
    with pytest.raises(InputError) as err:
        hertz.contact_patch(**args)
    assert err.value.input_name == name
