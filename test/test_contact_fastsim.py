"""Tests of physics.contact.fastsim: linear limit, saturation, symmetry, numpy reference."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import fastsim, kalker

G = 8.1e10
NU = 0.3
MU = 0.3
N = 1.0e5
B_M = 6.0e-3


def reference_fastsim(  # noqa: PLR0917
    a: float,
    b: float,
    n_force: float,
    cx: float,
    cy: float,
    phi: float,
    mu: float,
    g_mod: float,
    c11: float,
    c22: float,
    c23: float,
    nx: int,
    ny: int,
    elliptic: bool,
) -> dict[str, Any]:
    """Plain-numpy FASTSIM, written column by column over all strips at once.

    Same discretisation as the module docstring: strip centres, element centres from the
    leading edge, a half step to the first centre, midpoint spin term, pressure scaled to sum
    to N, per-element effective flexibility |rigid slip| / |traction gradient| for the slip.
    """
    dy = 2.0 * b / ny
    y = -b + (np.arange(ny) + 0.5) * dy
    half = a * np.sqrt(1.0 - (y / b) ** 2)
    dx = 2.0 * half / nx
    X = half[:, None] - (np.arange(nx)[None, :] + 0.5) * dx[:, None]
    Y = np.repeat(y[:, None], nx, axis=1)
    q = np.clip(1.0 - (X / a) ** 2 - (Y / b) ** 2, 0.0, None)
    if elliptic:
        q = np.sqrt(q)
    pressure = q * n_force / (np.sum(q * dx[:, None]) * dy)
    L1 = 8.0 * a / (3.0 * c11 * g_mod)
    L2 = 8.0 * a / (3.0 * c22 * g_mod)
    L3 = math.pi * a * math.sqrt(a / b) / (4.0 * c23 * g_mod)
    tau_x = np.zeros((ny, nx))
    tau_y = np.zeros((ny, nx))
    slip_x = np.zeros((ny, nx))
    slip_y = np.zeros((ny, nx))
    sliding = np.zeros((ny, nx), dtype=bool)
    px = np.zeros(ny)
    py = np.zeros(ny)
    x_before = half.copy()
    for i in range(nx):
        xc = X[:, i]
        step = x_before - xc
        trial_x = px - step * (cx / L1 - phi * y / L3)
        trial_y = py - step * (cy / L2 + phi * 0.5 * (x_before + xc) / L3)
        limit = mu * pressure[:, i]
        size = np.hypot(trial_x, trial_y)
        slides = size > limit
        scale = np.where(slides, limit / np.where(size > 0, size, 1.0), 1.0)
        px = trial_x * scale
        py = trial_y * scale
        tau_x[:, i] = px
        tau_y[:, i] = py
        x_mid = 0.5 * (x_before + xc)
        rigid = np.hypot(cx - phi * y, cy + phi * x_mid)
        gradient = np.hypot(cx / L1 - phi * y / L3, cy / L2 + phi * x_mid / L3)
        flex = np.where(gradient > 0, rigid / np.where(gradient > 0, gradient, 1.0), L1)
        slip_x[:, i] = np.where(slides, flex * (px - trial_x) / step, 0.0)
        slip_y[:, i] = np.where(slides, flex * (py - trial_y) / step, 0.0)
        sliding[:, i] = slides
        x_before = xc
    area = dx[:, None] * dy
    return {
        "fx": float(np.sum(tau_x * area)),
        "fy": float(np.sum(tau_y * area)),
        "mz": float(np.sum((X * tau_y - Y * tau_x) * area)),
        "x": X,
        "y": Y,
        "dx": dx,
        "pressure": pressure,
        "tau_x": tau_x,
        "tau_y": tau_y,
        "slip_x": slip_x,
        "slip_y": slip_y,
        "sliding": sliding,
    }


ASPECTS = [0.2, 1.0, 5.0]


@pytest.mark.parametrize("aspect", ASPECTS)
def test_linear_limit(aspect: float) -> None:
    a = B_M * aspect
    b = B_M
    c11, c22, c23 = kalker.creepage_coefficients(a, b, NU)
    e = 1e-6
    r = fastsim.solve(a, b, N, e, 0.0, 0.0, MU, G, NU)
    assert r.fx_n / (-G * a * b * c11 * e) == pytest.approx(1.0, abs=0.02)
    assert abs(r.fy_n) < 1e-9 * abs(r.fx_n)
    r = fastsim.solve(a, b, N, 0.0, e, 0.0, MU, G, NU)
    assert r.fy_n / (-G * a * b * c22 * e) == pytest.approx(1.0, abs=0.02)
    r = fastsim.solve(a, b, N, 0.0, 0.0, e, MU, G, NU)
    assert r.fy_n / (-G * a * b * math.sqrt(a * b) * c23 * e) == pytest.approx(1.0, abs=0.02)
    assert not r.sliding.any()


@pytest.mark.parametrize("bound", ["parabolic", "elliptic"])
def test_saturation_at_large_creepage(bound: str) -> None:
    for cx, cy in ((0.05, 0.0), (-0.05, 0.0), (0.0, 0.05)):
        r = fastsim.solve(0.008, B_M, N, cx, cy, 0.0, MU, G, NU, bound=bound)
        total = math.hypot(r.fx_n, r.fy_n)
        assert total == pytest.approx(MU * N, rel=1e-3)
        if cx:
            assert r.fx_n == pytest.approx(-math.copysign(MU * N, cx), rel=1e-3)
        assert r.sliding.mean() > 0.95
    # in full sliding the local slip tends to the rigid creepage
    r = fastsim.solve(0.008, B_M, N, 0.5, 0.0, 0.0, MU, G, NU)
    assert np.median(r.slip_x) == pytest.approx(0.5, rel=1e-3)


def test_force_never_exceeds_friction_limit() -> None:
    rng = np.random.default_rng(1)
    for _ in range(30):
        cx, cy = rng.normal(0.0, 3e-3, 2)
        phi = rng.normal(0.0, 1.0)
        a = rng.uniform(2e-3, 2e-2)
        r = fastsim.solve(a, B_M, N, cx, cy, phi, MU, G, NU, nx=20, ny=20)
        assert math.hypot(r.fx_n, r.fy_n) <= MU * N * (1 + 1e-12)
        tmag = np.hypot(r.tau_x_pa, r.tau_y_pa)
        assert np.all(tmag <= MU * r.pressure_pa * (1 + 1e-12))


def test_odd_symmetry() -> None:
    args = (0.008, B_M, N)
    for cx, cy, phi in ((1e-3, 5e-4, 0.08), (3e-3, -1e-3, -0.4), (0.0, 0.0, 1.5)):
        p = fastsim.solve(*args, cx, cy, phi, MU, G, NU)
        m = fastsim.solve(*args, -cx, -cy, -phi, MU, G, NU)
        for f1, f2 in ((p.fx_n, m.fx_n), (p.fy_n, m.fy_n), (p.mz_nm, m.mz_nm)):
            assert f2 == pytest.approx(-f1, rel=1e-12, abs=1e-9)
        np.testing.assert_allclose(m.tau_x_pa, -p.tau_x_pa, rtol=1e-12, atol=1e-6)
        np.testing.assert_array_equal(m.sliding, p.sliding)
    # longitudinal creepage alone: Fx odd in xi_x, no Fy
    p = fastsim.solve(*args, 2e-3, 0.0, 0.0, MU, G, NU)
    assert abs(p.fy_n) < 1e-9 * abs(p.fx_n)


def test_traction_opposes_slip() -> None:
    r = fastsim.solve(0.008, B_M, N, 1.5e-3, 5e-4, 0.3, MU, G, NU)
    s = r.sliding
    assert s.any()
    assert not s.all()
    dot = r.tau_x_pa[s] * r.slip_x[s] + r.tau_y_pa[s] * r.slip_y[s]
    mags = np.hypot(r.tau_x_pa[s], r.tau_y_pa[s]) * np.hypot(r.slip_x[s], r.slip_y[s])
    np.testing.assert_allclose(dot / mags, -1.0, atol=1e-9)
    assert np.all(r.slip_x[~s] == 0.0)
    # adhesion starts at the leading edge (largest x, column 0) away from the strip ends
    ny = r.sliding.shape[0]
    assert not r.sliding[ny // 4 : 3 * ny // 4, 0].any()


CASES = [
    (0.008, 0.006, N, 1e-3, 5e-4, 0.08, "parabolic"),
    (0.003, 0.012, 8e4, -2e-3, 1e-3, -0.6, "parabolic"),
    (0.015, 0.004, 1.2e5, 4e-4, -3e-3, 1.2, "elliptic"),
    (0.008, 0.006, N, 1e-2, 0.0, 0.0, "elliptic"),
]


@pytest.mark.parametrize("case", CASES)
def test_kernel_matches_numpy_reference(case: tuple[Any, ...]) -> None:
    a, b, n_force, cx, cy, phi, bound = case
    nx, ny = 50, 40
    res = fastsim.solve(a, b, n_force, cx, cy, phi, MU, G, NU, nx=nx, ny=ny, bound=bound)
    c11, c22, c23 = kalker.creepage_coefficients(a, b, NU)
    ref = reference_fastsim(
        a, b, n_force, cx, cy, phi, MU, G, float(c11), float(c22), float(c23), nx, ny,
        bound == "elliptic",
    )  # fmt: skip
    for key, got in (("fx", res.fx_n), ("fy", res.fy_n), ("mz", res.mz_nm)):
        assert got == pytest.approx(ref[key], rel=1e-10, abs=1e-10 * MU * n_force * a), key
    scale_tau = MU * np.max(ref["pressure"])
    for key, got_arr in (
        ("x", res.x_m),
        ("y", res.y_m),
        ("dx", res.dx_m),
        ("pressure", res.pressure_pa),
        ("tau_x", res.tau_x_pa),
        ("tau_y", res.tau_y_pa),
    ):
        atol = 1e-10 * (scale_tau if key.startswith("tau") else np.max(np.abs(ref[key])))
        np.testing.assert_allclose(got_arr, ref[key], rtol=1e-10, atol=atol, err_msg=key)
    np.testing.assert_array_equal(res.sliding, ref["sliding"])
    slip_scale = max(abs(cx), abs(cy), abs(phi) * max(a, b))
    np.testing.assert_allclose(res.slip_x, ref["slip_x"], rtol=1e-8, atol=1e-10 * slip_scale)
    np.testing.assert_allclose(res.slip_y, ref["slip_y"], rtol=1e-8, atol=1e-10 * slip_scale)
    assert res.x_m.shape == (ny, nx)
    assert res.dx_m.shape == (ny,)
    assert res.dy_m == pytest.approx(2 * b / ny)
    assert res.sliding.dtype == np.bool_


def test_pressure_sums_to_load() -> None:
    for bound in fastsim.BOUNDS:
        r = fastsim.solve(0.008, B_M, N, 1e-3, 0.0, 0.0, MU, G, NU, bound=bound)
        total = float(np.sum(r.pressure_pa * r.dx_m[:, None]) * r.dy_m)
        assert total == pytest.approx(N, rel=1e-12)
    r = fastsim.solve(0.008, B_M, N, 1e-3, 0.0, 0.0, MU, G, NU)
    peak = 2 * N / (math.pi * 0.008 * B_M)
    assert np.max(r.pressure_pa) == pytest.approx(peak, rel=0.01)


@pytest.mark.parametrize("n_force", [0.0, -5.0e3])
def test_lifted_wheel_gives_zero(n_force: float) -> None:
    for a, b in ((0.008, B_M), (0.0, 0.0)):
        r = fastsim.solve(a, b, n_force, 1e-3, 1e-3, 0.1, MU, G, NU)
        assert (r.fx_n, r.fy_n, r.mz_nm) == (0.0, 0.0, 0.0)
        for arr in (r.pressure_pa, r.tau_x_pa, r.tau_y_pa, r.slip_x, r.slip_y, r.x_m, r.dx_m):
            assert np.all(np.isfinite(arr))
        assert not r.sliding.any()
        assert np.all(r.tau_x_pa == 0.0)


def test_zero_creepage_and_zero_friction() -> None:
    r = fastsim.solve(0.008, B_M, N, 0.0, 0.0, 0.0, MU, G, NU)
    assert (r.fx_n, r.fy_n, r.mz_nm) == (0.0, 0.0, 0.0)
    assert not r.sliding.any()
    r = fastsim.solve(0.008, B_M, N, 1e-3, 0.0, 0.0, 0.0, G, NU)
    assert r.fx_n == 0.0
    assert r.sliding.all()
    np.testing.assert_allclose(r.slip_x, 1e-3, rtol=1e-9)


def test_batch_equals_loop() -> None:
    rng = np.random.default_rng(7)
    n = 23
    a = rng.uniform(3e-3, 1.5e-2, n)
    b = rng.uniform(3e-3, 1.5e-2, n)
    nf = rng.uniform(2e4, 1.5e5, n)
    nf[3] = 0.0
    nf[5] = -100.0
    a[5] = b[5] = 0.0
    cx = rng.normal(0, 2e-3, n)
    cy = rng.normal(0, 2e-3, n)
    phi = rng.normal(0, 0.5, n)
    for bound in fastsim.BOUNDS:
        batch = fastsim.solve_batch(a, b, nf, cx, cy, phi, MU, G, NU, nx=30, ny=25, bound=bound)
        for k in range(n):
            one = fastsim.solve(
                a[k], b[k], nf[k], cx[k], cy[k], phi[k], MU, G, NU, nx=30, ny=25, bound=bound
            )
            assert batch.fx_n[k] == one.fx_n
            assert batch.fy_n[k] == one.fy_n
            assert batch.mz_nm[k] == one.mz_nm
    empty = fastsim.solve_batch([], [], [], [], [], [], MU, G, NU)
    assert empty.fx_n.shape == (0,)


def _good_args() -> dict[str, Any]:
    return {
        "a_m": 0.008,
        "b_m": B_M,
        "normal_force_n": N,
        "creepage_x": 1e-3,
        "creepage_y": 0.0,
        "spin_1pm": 0.0,
        "friction": MU,
        "shear_modulus_pa": G,
        "poisson_ratio": NU,
    }


@pytest.mark.parametrize(
    ("change", "name"),
    [
        ({"a_m": -1e-3}, "a_m"),
        ({"b_m": 0.0}, "b_m"),
        ({"normal_force_n": math.nan}, "normal_force_n"),
        ({"creepage_x": math.inf}, "creepage_x"),
        ({"friction": -0.1}, "friction"),
        ({"shear_modulus_pa": 0.0}, "shear_modulus_pa"),
        ({"poisson_ratio": 0.7}, "poisson_ratio"),
        ({"bound": "circular"}, "bound"),
        ({"nx": 0}, "nx"),
        ({"ny": 2.5}, "ny"),
    ],
)
def test_bad_input(change: dict[str, Any], name: str) -> None:
    args = _good_args()
    args.update(change)
    with pytest.raises(InputError) as err:
        fastsim.solve(**args)
    assert err.value.input_name == name


def test_batch_bad_input() -> None:
    with pytest.raises(InputError) as err:
        fastsim.solve_batch([0.008, 0.008], [B_M], [N, N], [0, 0], [0, 0], [0, 0], MU, G, NU)
    assert err.value.input_name == "b_m"
    with pytest.raises(InputError) as err:
        fastsim.solve_batch([0.008, -1.0], [B_M, B_M], [N, N], [0, 0], [0, 0], [0, 0], MU, G, NU)
    assert err.value.input_name == "a_m[1]"


def test_batch_with_given_kalker_coefficients() -> None:
    """Given C11, C22, C23 replace those of the Poisson ratio; Kalker's own give the same."""
    rng = np.random.default_rng(11)
    n = 9
    a = rng.uniform(4e-3, 1.2e-2, n)
    b = rng.uniform(4e-3, 1.2e-2, n)
    nf = rng.uniform(3e4, 1.2e5, n)
    nf[2] = 0.0
    cx = rng.normal(0, 1e-3, n)
    cy = rng.normal(0, 1e-3, n)
    phi = rng.normal(0, 0.3, n)
    own = fastsim.solve_batch(a, b, nf, cx, cy, phi, MU, G, NU, nx=20, ny=20)
    c11, c22, c23 = (np.asarray(c) for c in kalker.creepage_coefficients(a, b, NU))
    given = fastsim.solve_batch(
        a, b, nf, cx, cy, phi, MU, G, NU, nx=20, ny=20, c11=c11, c22=c22, c23=c23
    )
    np.testing.assert_array_equal(given.fx_n, own.fx_n)
    np.testing.assert_array_equal(given.mz_nm, own.mz_nm)
    stiffer = fastsim.solve_batch(
        a, b, nf, cx, cy, phi, MU, G, NU, nx=20, ny=20, c11=2 * c11, c22=c22, c23=c23
    )
    loaded = nf > 0
    assert np.all(np.abs(stiffer.fx_n[loaded]) > np.abs(own.fx_n[loaded]))
    assert stiffer.fx_n[2] == 0.0
    with pytest.raises(InputError) as err:
        fastsim.solve_batch(a, b, nf, cx, cy, phi, MU, G, NU, c11=c11, c22=c22)
    assert err.value.input_name == "c11/c22/c23"
    bad = c23.copy()
    bad[4] = 0.0
    with pytest.raises(InputError) as err:
        fastsim.solve_batch(a, b, nf, cx, cy, phi, MU, G, NU, c11=c11, c22=c22, c23=bad)
    assert err.value.input_name == "c23[4]"
    with pytest.raises(InputError) as err:
        fastsim.solve_batch(a, b, nf, cx, cy, phi, MU, G, NU, c11=c11[:-1], c22=c22, c23=c23)
    assert err.value.input_name == "c11"
