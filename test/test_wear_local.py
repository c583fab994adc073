"""Local wear (Eq. 4-2): numba kernels, batch kernel, contact loss, non-negativity, options.

The numba kernels are checked against the plain-numpy distribution, the batch against the
per-sample path; Method 1/2, average/maximum and bad input are covered too.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import fastsim, kalker
from polywear_ros.physics.wear.global_ import global_wear_depth
from polywear_ros.physics.wear.local import (
    local_wear_depth,
    local_wear_depth_batch,
    local_wear_distribution,
)

G, NU, MU = 8.1e10, 0.3, 0.3
V = 70.0 / 3.6
LOCAL = ("kth", "usfd", "zobory")


def samples(n: int, seed: int = 1) -> dict[str, Any]:
    rng = np.random.default_rng(seed)
    force = rng.uniform(40e3, 200e3, n)
    force[::7] = 0.0  # contact lost
    return {
        "a_m": rng.uniform(0.005, 0.01, n),
        "b_m": rng.uniform(0.004, 0.009, n),
        "normal_force_n": force,
        "creepage_x": rng.uniform(-4e-3, 4e-3, n),
        "creepage_y": rng.uniform(-2e-3, 2e-3, n),
        "spin_1pm": rng.uniform(-0.3, 0.3, n),
    }


def solve(s: dict[str, np.ndarray], k: int, n: int = 50, bound: str = "parabolic"):
    return fastsim.solve(
        s["a_m"][k], s["b_m"][k], s["normal_force_n"][k], s["creepage_x"][k],
        s["creepage_y"][k], s["spin_1pm"][k], MU, G, NU, nx=n, ny=n, bound=bound,
    )  # fmt: skip


@pytest.mark.parametrize("model", LOCAL)
@pytest.mark.parametrize(
    "options",
    [
        {},
        {"method": 2},
        {"handling": "maximum"},
        {"element_length": "nominal"},
        {"regimes": False},
        {"bound": "elliptic", "method": 2, "handling": "maximum"},
    ],
)
def test_batch_equals_per_sample(model: str, options: dict) -> None:
    s = samples(40)
    opts = dict(options)
    bound = opts.pop("bound", "parabolic")
    batch = local_wear_depth_batch(
        **s, model=model, speed_mps=V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU,
        bound=bound, **opts,
    )  # fmt: skip
    single = np.array(
        [local_wear_depth(solve(s, k, bound=bound), model, V, **opts) for k in range(40)]
    )
    np.testing.assert_allclose(batch, single, rtol=1e-12, atol=0.0)
    assert np.all(batch[s["normal_force_n"] == 0] == 0.0)
    assert np.all(batch[s["normal_force_n"] > 0] > 0.0)


def test_batch_with_given_kalker_coefficients() -> None:
    s = samples(30, seed=4)
    c = kalker.creepage_coefficients(s["a_m"], s["b_m"], NU)
    with_c = local_wear_depth_batch(
        **s, model="usfd", speed_mps=V, friction=MU, shear_modulus_pa=G,
        c11=c[0], c22=c[1], c23=c[2],
    )  # fmt: skip
    with_nu = local_wear_depth_batch(
        **s, model="usfd", speed_mps=V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU
    )
    np.testing.assert_array_equal(with_c, with_nu)


@pytest.mark.parametrize("model", LOCAL)
@pytest.mark.parametrize("method", [1, 2])
@pytest.mark.parametrize("regimes", [True, False])
def test_numba_matches_numpy_reference(model: str, method: int, regimes: bool) -> None:
    s = samples(12, seed=2)
    s["creepage_x"][3] = 0.05  # far into sliding: severe/catastrophic regimes
    s["spin_1pm"][5] = 2.0
    for k in range(12):
        r = solve(s, k, n=30)
        dist = local_wear_distribution(r, model, V, method=method, regimes=regimes)
        avg = local_wear_depth(r, model, V, method=method, regimes=regimes)
        top = local_wear_depth(r, model, V, method=method, regimes=regimes, handling="maximum")
        assert avg == pytest.approx(dist.average_m, rel=1e-12, abs=0.0)
        assert top == pytest.approx(dist.maximum_m, rel=1e-12, abs=0.0)


def test_contact_lost_gives_zero() -> None:
    r = fastsim.solve(0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, MU, G, NU)
    for model in LOCAL:
        assert local_wear_depth(r, model, V) == 0.0
    out = local_wear_depth_batch(
        np.zeros(3), np.zeros(3), np.zeros(3), np.full(3, 1e-3), np.zeros(3), np.zeros(3),
        "usfd", V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU,
    )  # fmt: skip
    np.testing.assert_array_equal(out, 0.0)
    assert global_wear_depth("usfd", 0.0, 0.0, 0.0, 1e-3, 0.0, 0.0, 0.0, 0.0, V) == 0.0
    empty = local_wear_depth_batch(
        [], [], [], [], [], [], "kth", V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU
    )
    assert empty.shape == (0,)


def test_pure_rolling_gives_zero() -> None:
    r = fastsim.solve(0.008, 0.006, 1e5, 0.0, 0.0, 0.0, MU, G, NU)
    assert local_wear_depth(r, "usfd", V) == 0.0


def test_method_2_not_above_method_1() -> None:
    # FASTSIM's slip is collinear with the traction in every sliding element, so the two
    # methods coincide here; the seed (4.4.3) expects Method 2 "slightly smaller".
    s = samples(20, seed=3)
    for model in LOCAL:
        m1 = local_wear_depth_batch(
            **s, model=model, speed_mps=V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU
        )
        m2 = local_wear_depth_batch(
            **s, model=model, speed_mps=V, friction=MU, shear_modulus_pa=G, poisson_ratio=NU,
            method=2,
        )  # fmt: skip
        assert np.all(m2 <= m1 * (1 + 1e-12))
        np.testing.assert_allclose(m2, m1, rtol=1e-9)


def test_maximum_not_below_average_and_nominal_not_below_strip() -> None:
    s = samples(20, seed=5)
    kw: dict[str, Any] = {"model": "usfd", "speed_mps": V, "friction": MU, "shear_modulus_pa": G,
          "poisson_ratio": NU}  # fmt: skip
    avg = local_wear_depth_batch(**s, **kw)
    top = local_wear_depth_batch(**s, **kw, handling="maximum")
    nominal = local_wear_depth_batch(**s, **kw, element_length="nominal")
    assert np.all(top >= avg)
    assert np.all(nominal >= avg)


def test_kth_catastrophic_regime_reached_at_high_pressure() -> None:
    # p_max = 2N/(pi a b) > 0.8 H = 2.35 GPa for a small patch: catastrophic coefficient there.
    r = fastsim.solve(0.004, 0.003, 1e5, 0.02, 0.0, 0.0, MU, G, NU, nx=30, ny=30)
    assert float(r.pressure_pa.max()) > 0.8 * 2.94e9
    with_map = local_wear_depth(r, "kth", V)
    mild = local_wear_depth(r, "kth", V, regimes=False)
    assert with_map > 10 * mild


@settings(max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.floats(1e-3, 2e-2), st.floats(1e-3, 2e-2), st.floats(0.0, 4e5),
            st.floats(-0.1, 0.1), st.floats(-0.1, 0.1), st.floats(-5.0, 5.0),
        ),
        min_size=1, max_size=8,
    ),
    st.sampled_from(LOCAL),
    st.sampled_from([1, 2]),
    st.floats(0.1, 100.0),
)  # fmt: skip
def test_wear_never_negative(rows: list, model: str, method: int, speed: float) -> None:
    a, b, n, cx, cy, phi = (np.array(col) for col in zip(*rows, strict=True))
    out = local_wear_depth_batch(
        a, b, n, cx, cy, phi, model, speed, friction=MU, shear_modulus_pa=G,
        poisson_ratio=NU, nx=12, ny=12, method=method,
    )  # fmt: skip
    assert np.all(np.isfinite(out))
    assert np.all(out >= 0.0)
    assert np.all(out[n == 0] == 0.0)
    for k in range(len(rows)):
        r = fastsim.solve(a[k], b[k], n[k], cx[k], cy[k], phi[k], MU, G, NU, nx=12, ny=12)
        for gm in ("brr", "usfd", "zobory"):
            h = global_wear_depth(gm, r.fx_n, r.fy_n, r.mz_nm, cx[k], cy[k], phi[k], a[k], b[k],
                                  speed)  # fmt: skip
            assert h >= 0.0


def test_bad_input_is_named() -> None:
    r = fastsim.solve(0.008, 0.006, 1e5, 1e-3, 0.0, 0.0, MU, G, NU, nx=10, ny=10)
    with pytest.raises(InputError, match=r"model.*'brr'.*global only"):
        local_wear_depth(r, "brr", V)
    with pytest.raises(InputError, match=r"model.*'kth', 'usfd', 'zobory'"):
        local_wear_depth(r, "archard", V)
    with pytest.raises(InputError, match="method"):
        local_wear_depth(r, "usfd", V, method=3)
    with pytest.raises(InputError, match="handling"):
        local_wear_depth(r, "usfd", V, handling="median")
    with pytest.raises(InputError, match="speed_mps"):
        local_wear_depth(r, "usfd", 0.0)
    with pytest.raises(InputError, match="kth"):
        global_wear_depth("kth", 1.0, 1.0, 1.0, 1e-3, 1e-3, 0.1, 0.008, 0.006, V)
    s = samples(5)
    kw: dict[str, Any] = {"model": "usfd", "speed_mps": V, "friction": MU, "shear_modulus_pa": G,
          "poisson_ratio": NU}  # fmt: skip
    bad = dict(s, normal_force_n=-s["normal_force_n"] - 1.0)
    with pytest.raises(InputError, match="normal_force_n"):
        local_wear_depth_batch(**bad, **kw)
    bad = dict(s, creepage_x=np.full(5, np.nan))
    with pytest.raises(InputError, match="creepage_x"):
        local_wear_depth_batch(**bad, **kw)
    bad = dict(s, b_m=np.ones(4))
    with pytest.raises(InputError, match="length 5"):
        local_wear_depth_batch(**bad, **kw)
    bad = dict(s, a_m=np.zeros(5))
    with pytest.raises(InputError, match="a_m"):
        local_wear_depth_batch(**bad, **kw)
    with pytest.raises(InputError, match="c11/c22/c23"):
        local_wear_depth_batch(**s, **kw, c11=1.0)
    with pytest.raises(InputError, match="bound"):
        local_wear_depth_batch(**s, **kw, bound="square")
