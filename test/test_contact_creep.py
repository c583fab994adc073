"""Tests of polywear_ros.physics.contact.creep (Shen-Hedrick-Elkins) against FASTSIM."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import creep, fastsim, kalker

G = 8.1e10
NU = 0.3
MU = 0.3
N = 1.0e5
SHAPES = [(0.0084, 0.0065), (0.004, 0.008), (0.012, 0.004)]


@pytest.mark.parametrize(("a", "b"), SHAPES)
def test_linear_limit_equals_fastsim(a: float, b: float) -> None:
    e = 1e-6
    for cx, cy, phi in ((e, 0, 0), (0, e, 0), (0, 0, 1e-4), (e, -e, 5e-5)):
        law = creep.creep_forces(a, b, N, cx, cy, phi, MU, G, NU)
        fs = fastsim.solve(a, b, N, cx, cy, phi, MU, G, NU)
        if cx:
            assert float(law.fx_n) == pytest.approx(fs.fx_n, rel=0.02)
        assert float(law.fy_n) == pytest.approx(fs.fy_n, rel=0.02, abs=1e-9 * abs(fs.fx_n))
    c11, c22, c23 = kalker.creepage_coefficients(a, b, NU)
    law = creep.creep_forces(a, b, N, 1e-9, 2e-9, 1e-7, MU, G, NU)
    assert float(law.fx_n) == pytest.approx(-G * a * b * c11 * 1e-9, rel=1e-6)
    lin_y = -G * a * b * (c22 * 2e-9 + math.sqrt(a * b) * c23 * 1e-7)
    assert float(law.fy_n) == pytest.approx(lin_y, rel=1e-6)


def test_saturation_at_large_creepage() -> None:
    for cx, cy in ((0.05, 0.0), (0.0, -0.05), (0.03, 0.04)):
        f = creep.creep_forces(0.0084, 0.0065, N, cx, cy, 0.0, MU, G, NU)
        assert math.hypot(float(f.fx_n), float(f.fy_n)) == pytest.approx(MU * N, rel=1e-12)
        # direction of the linear force is kept: opposite the creepage
        assert float(f.fx_n) * cx <= 0.0
        assert float(f.fy_n) * cy <= 0.0


@settings(max_examples=200, deadline=None)
@given(
    cx=st.floats(-0.1, 0.1),
    cy=st.floats(-0.1, 0.1),
    phi=st.floats(-5.0, 5.0),
    a=st.floats(1e-4, 0.05),
    b=st.floats(1e-4, 0.05),
    # Forces from -1e5 N to 3e5 N, but no magnitudes below 1e-6 N other than 0: near the
    # smallest normal double, mu * N is subnormal and loses the relative precision checked here.
    n_force=st.one_of(st.just(0.0), st.floats(-1e5, -1e-6), st.floats(1e-6, 3e5)),
    mu=st.one_of(st.just(0.0), st.floats(1e-6, 0.8)),  # no subnormal friction values
)
def test_never_exceeds_friction_limit(  # noqa: PLR0917
    cx: float, cy: float, phi: float, a: float, b: float, n_force: float, mu: float
) -> None:
    f = creep.creep_forces(a, b, n_force, cx, cy, phi, mu, G, NU)
    total = math.hypot(float(f.fx_n), float(f.fy_n))
    assert math.isfinite(total)
    assert total <= mu * max(n_force, 0.0) * (1 + 1e-12)
    c11, c22, c23 = (float(c) for c in kalker.creepage_coefficients(a, b, NU))
    k = creep.creep_force_kernel(a, b, n_force, cx, cy, phi, mu, G, c11, c22, c23)
    assert k[0] == pytest.approx(float(f.fx_n), rel=1e-12, abs=1e-12 * (1 + mu * abs(n_force)))
    assert k[1] == pytest.approx(float(f.fy_n), rel=1e-12, abs=1e-12 * (1 + mu * abs(n_force)))


def test_zero_load_and_vectorized() -> None:
    f = creep.creep_forces(np.array([0.0, 0.008]), np.array([0.0, 0.006]),
                           np.array([0.0, N]), 1e-3, 0.0, 0.0, MU, G, NU)  # fmt: skip
    fx = np.asarray(f.fx_n)
    assert fx.shape == (2,)
    assert fx[0] == 0.0
    assert fx[1] < 0.0
    assert creep.creep_force_kernel(0.008, 0.006, -1.0, 1e-3, 0, 0, MU, G, 3.0, 3.0, 1.0) == (
        0.0,
        0.0,
    )
    assert creep.she_saturation(3.0) == 1.0
    assert creep.she_saturation(1.0) == pytest.approx(1 - 1 / 3 + 1 / 27)


# (a, b, xi_x, xi_y, phi): intermediate creepage, tread-like spin (|phi| <= 0.1 1/m)
COMPARISON = [
    (a, b, cx, cy, phi)
    for a, b in SHAPES
    for cx, cy, phi in (
        (5e-4, 0.0, 0.0),
        (1e-3, 0.0, 0.0),
        (2e-3, 0.0, 0.0),
        (0.0, 1e-3, 0.0),
        (0.0, 2e-3, 0.0),
        (1e-3, 1e-3, 0.0),
        (1e-3, 5e-4, 0.08),
        (1.5e-3, 5e-4, 0.08),
        (-2e-3, 1e-3, -0.1),
    )
]
PURE_TOL = 0.02  # pure creepage: SHE vs FASTSIM (50 x 50), measured max 1.2 %
SPIN_TOL = 0.10  # with spin |phi| <= 0.1 1/m: measured max 8.2 % (|dF|/|F|, lateral)


def test_comparison_with_fastsim_at_intermediate_creepage() -> None:
    lines = [
        "   a_mm  b_mm     xi_x     xi_y   phi |  FASTSIM Fx, Fy (kN) |  SHE Fx, Fy (kN) | err"
    ]
    worst_pure = 0.0
    worst_spin = 0.0
    for a, b, cx, cy, phi in COMPARISON:
        fs = fastsim.solve(a, b, N, cx, cy, phi, MU, G, NU)
        law = creep.creep_forces(a, b, N, cx, cy, phi, MU, G, NU)
        f_fs = np.array([fs.fx_n, fs.fy_n])
        f_law = np.array([float(law.fx_n), float(law.fy_n)])
        err = float(np.linalg.norm(f_law - f_fs) / np.linalg.norm(f_fs))
        lines.append(
            f"{a * 1e3:7.1f}{b * 1e3:6.1f}{cx:9.1e}{cy:9.1e}{phi:6.2f} |"
            f"{f_fs[0] / 1e3:10.2f}{f_fs[1] / 1e3:10.2f} |{f_law[0] / 1e3:9.2f}"
            f"{f_law[1] / 1e3:9.2f} | {100 * err:4.1f}%"
        )
        if phi == 0.0:
            worst_pure = max(worst_pure, err)
        else:
            worst_spin = max(worst_spin, err)
    print("\n".join(lines))
    print(f"worst pure creepage {100 * worst_pure:.1f} %, with spin {100 * worst_spin:.1f} %")
    assert worst_pure <= PURE_TOL
    assert worst_spin <= SPIN_TOL


def test_large_spin_is_outside_the_law() -> None:
    """Documented limitation: SHE ignores the fall of the spin-induced force at large spin."""
    a, b = 0.0084, 0.0065
    fs = fastsim.solve(a, b, N, 0.0, 0.0, 2.0, MU, G, NU)
    law = creep.creep_forces(a, b, N, 0.0, 0.0, 2.0, MU, G, NU)
    assert abs(float(law.fy_n)) > 2.0 * abs(fs.fy_n)


@pytest.mark.parametrize(
    ("name", "value"),
    [("a_m", -1.0), ("friction", -0.2), ("shear_modulus_pa", 0.0), ("poisson_ratio", 0.55),
     ("creepage_x", math.nan)],
)  # fmt: skip
def test_bad_input(name: str, value: float) -> None:
    args: dict[str, float] = {
        "a_m": 0.008, "b_m": 0.006, "normal_force_n": N, "creepage_x": 1e-3,
        "creepage_y": 0.0, "spin_1pm": 0.0, "friction": MU, "shear_modulus_pa": G,
        "poisson_ratio": NU,
    }  # fmt: skip
    args[name] = value
    with pytest.raises(InputError) as err:
        creep.creep_forces(**args)
    assert err.value.input_name == name
