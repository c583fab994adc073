"""Seed Table 4-3 (equivalent coefficients and wear depths), Table 4-4 (ratios), Figure 4-3.

Table 4-3 gives N, the creepages, a, b and the material constants but not the elastic constants
of the FASTSIM run; G = 8.1e10 Pa and nu = 0.3 (seed Table 7-1, E = 2.1e11 Pa) are used. The
table's depths are the uniform expression of Table 4-2 (mild coefficients), so the depths here
are computed with ``regimes=False``; section 4.3 calls these coefficients "a mild wear regime".
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.contact import fastsim
from polywear_ros.physics.wear.coefficients import equivalent_coefficient
from polywear_ros.physics.wear.global_ import global_wear_depth, global_wear_index
from polywear_ros.physics.wear.local import local_wear_depth, local_wear_distribution

# Inputs of Table 4-3.
N = 122e3
GX, GY, PHI = 1.5e-3, 0.5e-3, 0.08
A, B = 0.0086, 0.0066
RHO, MU, HARD, M = 7850.0, 0.3, 2.94e9, 51
V = 50.0 / 3.6
G, NU = 8.1e10, 0.3  # not in Table 4-3: seed Table 7-1

SEED_K = {
    ("brr", "global"): 6.0e-11,
    ("usfd", "global"): 6.5e-11,
    ("zobory", "global"): 8.6e-12,
    ("kth", "local"): 1.9e-16,
    ("usfd", "local"): 2.3e-16,
    ("zobory", "local"): 3.0e-17,
}
SEED_DEPTH = {
    ("brr", "global"): 2.4e-9,
    ("usfd", "global"): 2.6e-9,
    ("zobory", "global"): 3.4e-10,
    ("kth", "local"): 1.6e-9,
    ("usfd", "local"): 1.9e-9,
    ("zobory", "local"): 2.5e-10,
}
SEED_RATIO = {"brr": 6.9, "usfd": 7.6, "kth": 6.4}  # Table 4-3, Zobory = 1 in each group


def same_to_2_significant(ours: float, seed: float) -> bool:
    """True if ``ours`` rounds to the seed's 2-significant-figure value (0.1% slack)."""
    unit = 10.0 ** (math.floor(math.log10(abs(seed))) - 1)
    return abs(ours - seed) <= 0.5 * unit * (1 + 1e-3)


@pytest.fixture(scope="module")
def patch() -> fastsim.FastsimResult:
    return fastsim.solve(A, B, N, GX, GY, PHI, MU, G, NU, nx=M, ny=M)


def coefficient(model: str, method: str) -> float:
    return equivalent_coefficient(model, method, A, B, M, MU, HARD, RHO)


def depth(model: str, method: str, patch: fastsim.FastsimResult) -> float:
    if method == "global":
        return global_wear_depth(
            model, patch.fx_n, patch.fy_n, patch.mz_nm, GX, GY, PHI, A, B, V, RHO, regimes=False
        )
    return local_wear_depth(patch, model, V, RHO, HARD, regimes=False)


@pytest.mark.parametrize(("model", "method"), list(SEED_K))
def test_equivalent_coefficients_table_4_3(model: str, method: str) -> None:
    ours = coefficient(model, method)
    print(f"K {model:6s} {method:6s} ours {ours:.4e}  seed {SEED_K[model, method]:.1e}")
    assert same_to_2_significant(ours, SEED_K[model, method])


def test_coefficient_ratios_table_4_3_and_4_4() -> None:
    for method, group in (("global", ("brr", "usfd")), ("local", ("kth", "usfd"))):
        ref = coefficient("zobory", method)
        for model in group:
            ratio = coefficient(model, method) / ref
            assert same_to_2_significant(ratio, SEED_RATIO[model]), (model, method, ratio)
    # Table 4-4 (mean values of a dynamic run, Zobory local = 1): ratios within each group.
    t44 = {"brr": 11.04, "usfd_g": 12.10, "zobory_g": 1.60, "kth": 6.36, "usfd_l": 7.58}
    assert coefficient("brr", "global") / coefficient("zobory", "global") == pytest.approx(
        t44["brr"] / t44["zobory_g"], rel=5e-3
    )
    assert coefficient("usfd", "global") / coefficient("zobory", "global") == pytest.approx(
        t44["usfd_g"] / t44["zobory_g"], rel=5e-3
    )
    assert coefficient("kth", "local") / coefficient("zobory", "local") == pytest.approx(
        t44["kth"], rel=5e-3
    )
    assert coefficient("usfd", "local") / coefficient("zobory", "local") == pytest.approx(
        t44["usfd_l"], rel=5e-3
    )


def test_unknown_model_or_method_named() -> None:
    with pytest.raises(InputError, match=r"model.*'archard'.*'brr', 'kth', 'usfd', 'zobory'"):
        equivalent_coefficient("archard", "global", A, B, M, MU, HARD, RHO)
    with pytest.raises(InputError, match=r"method.*'mixed'.*'global', 'local'"):
        equivalent_coefficient("usfd", "mixed", A, B, M, MU, HARD, RHO)
    with pytest.raises(InputError, match="global only"):
        equivalent_coefficient("brr", "local", A, B, M, MU, HARD, RHO)
    with pytest.raises(InputError, match="KTH local only"):
        equivalent_coefficient("kth", "global", A, B, M, MU, HARD, RHO)
    with pytest.raises(InputError, match="b_m"):
        equivalent_coefficient("usfd", "global", A, 0.0, M, MU, HARD, RHO)


def test_wear_depths_table_4_3(patch: fastsim.FastsimResult) -> None:
    t_gamma = global_wear_index(patch.fx_n, patch.fy_n, patch.mz_nm, GX, GY, PHI)
    print(f"\nFASTSIM {M}x{M}: Fx {patch.fx_n:.0f} N, Fy {patch.fy_n:.0f} N, "
          f"Mz {patch.mz_nm:.3f} N m, T gamma {t_gamma:.2f} N")  # fmt: skip
    print("model   method  ours [m]    seed [m]   ours/seed")
    for (model, method), seed in SEED_DEPTH.items():
        ours = depth(model, method, patch)
        print(f"{model:7s} {method:7s} {ours:.3e}   {seed:.1e}    {ours / seed:.3f}")
    for model in ("brr", "usfd", "zobory"):
        assert same_to_2_significant(depth(model, "global", patch), SEED_DEPTH[model, "global"])


def test_depth_ratios_equal_coefficient_ratios(patch: fastsim.FastsimResult) -> None:
    # Table 4-3 (red and blue parts) and Table 4-4: the depth ratio is the coefficient ratio.
    for method, models in (("global", ("brr", "usfd")), ("local", ("kth", "usfd"))):
        ref_depth = depth("zobory", method, patch)
        ref_k = coefficient("zobory", method)
        for model in models:
            ratio = depth(model, method, patch) / ref_depth
            assert ratio == pytest.approx(coefficient(model, method) / ref_k, rel=1e-12)


def test_global_is_k_star_times_t_gamma(patch: fastsim.FastsimResult) -> None:
    t_gamma = global_wear_index(patch.fx_n, patch.fy_n, patch.mz_nm, GX, GY, PHI)
    for model in ("brr", "usfd", "zobory"):
        assert depth(model, "global", patch) == pytest.approx(
            coefficient(model, "global") * t_gamma, rel=1e-12
        )


def test_local_is_k_hash_times_tau_xi_on_nominal_grid(patch: fastsim.FastsimResult) -> None:
    # Eq. 4-20 literally: dx = 2a/m on every strip gives h(x, y) = K# tau xi.
    dist = local_wear_distribution(patch, "usfd", V, RHO, HARD, regimes=False)
    nominal = local_wear_depth(patch, "usfd", V, RHO, HARD, regimes=False, element_length="nominal")
    expected = coefficient("usfd", "local") * dist.wear_index_pa.sum(axis=1).mean()
    assert nominal == pytest.approx(expected, rel=1e-12)


def test_regimes_do_not_change_the_global_table_case(patch: fastsim.FastsimResult) -> None:
    # T gamma = 39.5 N < 100 N (BRR), T gamma/A = 2.2e5 < 10.4e6 N/m^2 (USFD),
    # E_dot = V T gamma / A = 3.1e6 < 4e6 W/m^2 (Zobory): all mild.
    for model in ("brr", "usfd", "zobory"):
        with_regimes = global_wear_depth(
            model, patch.fx_n, patch.fy_n, patch.mz_nm, GX, GY, PHI, A, B, V, RHO
        )
        assert with_regimes == pytest.approx(depth(model, "global", patch), rel=1e-12)


def test_local_zobory_enters_its_severe_regime_in_the_table_case(
    patch: fastsim.FastsimResult,
) -> None:
    # Element-wise E_dot = V tau xi exceeds 4e6 W/m^2 where the slip is largest, while the
    # patch-average E_dot (global) is mild: with regimes the local Zobory depth is larger.
    dist = local_wear_distribution(patch, "zobory", V, RHO, HARD)
    e_dot_max = V * float(dist.wear_index_pa.max())
    mild = depth("zobory", "local", patch)
    print(f"\nlocal Zobory: max E_dot {e_dot_max:.3e} W/m^2, mild {mild:.3e} m, "
          f"with regimes {dist.average_m:.3e} m")  # fmt: skip
    assert e_dot_max > 4e6
    assert dist.average_m > mild


def test_energy_balance_single_creepage() -> None:
    # Sum of tau |xi| dA is the frictional power over V and equals T gamma in the limit.
    for gx, gy, phi in ((1.5e-3, 0.0, 0.0), (0.0, 0.5e-3, 0.0), (0.0, 0.0, 0.08)):
        r = fastsim.solve(A, B, N, gx, gy, phi, MU, G, NU, nx=200, ny=200)
        dist = local_wear_distribution(r, "usfd", V, RHO, HARD, regimes=False)
        work = float((dist.wear_index_pa * r.dx_m[:, None] * r.dy_m).sum())
        t_gamma = global_wear_index(r.fx_n, r.fy_n, r.mz_nm, gx, gy, phi)
        assert work == pytest.approx(t_gamma, rel=0.08)


def test_energy_balance_combined_creepage(patch: fastsim.FastsimResult) -> None:
    dist = local_wear_distribution(patch, "usfd", V, RHO, HARD, regimes=False)
    work = float((dist.wear_index_pa * patch.dx_m[:, None] * patch.dy_m).sum())
    t_gamma = global_wear_index(patch.fx_n, patch.fy_n, patch.mz_nm, GX, GY, PHI)
    assert work == pytest.approx(t_gamma, rel=0.1)


def test_local_wear_depths_table_4_3(patch: fastsim.FastsimResult) -> None:
    for model in ("kth", "usfd", "zobory"):
        assert same_to_2_significant(depth(model, "local", patch), SEED_DEPTH[model, "local"])


def test_figure_4_3_global_local_ratio_settles() -> None:
    # Same element count along x and y, USFD, inputs of Table 4-3.
    grids = (5, 10, 20, 30, 50, 75, 100, 150, 200, 300)
    ratios = []
    print("\nFigure 4-3 (USFD): elements  global/local")
    for n in grids:
        r = fastsim.solve(A, B, N, GX, GY, PHI, MU, G, NU, nx=n, ny=n)
        ratio = depth("usfd", "global", r) / depth("usfd", "local", r)
        ratios.append(ratio)
        print(f"  {n:4d}  {ratio:.4f}")
    rho = np.array(ratios)
    assert abs(rho[-1] - rho[-2]) / rho[-1] < 0.01
    assert abs(rho[-2] - rho[-3]) / rho[-2] < 0.01
    assert np.all(np.diff(rho[1:]) < 0)  # monotone approach from above beyond 10 elements
    # The change from 50 to the finest grid is small (seed: >= 50 elements suffices).
    assert abs(rho[grids.index(50)] - rho[-1]) / rho[-1] < 0.08
