"""Tests of monitoring.estimate: angle resampling, averaging, OOR through an analytic FRF.

Rolling angle, angle-domain resampling with anti-aliasing, synchronous averaging, the order
spectrum convention, and the OOR estimate from synthetic axle-box acceleration.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import runout, theta_grid
from polywear_ros.physics.oor.spectrum import order_coefficients, order_levels_db
from polywear_ros.programs.monitoring.estimate import (
    angle_domain_resample,
    confidence_from_snr,
    estimate_oor,
    estimate_oor_batch,
    estimate_oor_groups,
    order_spectrum,
    profile_from_coefficients,
    rolling_angle,
    synchronous_average,
)

R = 0.625
C = 2 * math.pi * R
FS = 5000.0
V70 = 70.0 / 3.6
MAX_ORDER = 40
SIGNIFICANT = np.arange(15, 23)
FN_HZ, ZETA = 80.0, 0.2


def sdof_frf(orders: np.ndarray, speed_mps: float) -> np.ndarray:
    """Axle-box acceleration per radius deviation of a base-excited damped mass-spring.

    The wheel's radius deviation moves the base; the mass (axle box) follows with the
    transmissibility H_disp = (k + i c w) / (k - m w^2 + i c w); acceleration = -w^2 H_disp dr
    (e^{+i w t} convention, the convention of the FRF of docs/conventions.md section 10).
    """
    w = 2 * math.pi * np.asarray(orders, dtype=float) * speed_mps / C
    wn = 2 * math.pi * FN_HZ
    h_disp = (wn**2 + 2j * ZETA * wn * w) / (wn**2 - w**2 + 2j * ZETA * wn * w)
    return -(w**2) * h_disp


def true_profile(runout_m: float = 0.25e-3, seed: int = 1) -> np.ndarray:
    """Orders 15-22, 19 dominant (3 dB per order lower away from it), random phases."""
    th = theta_grid()
    rng = np.random.default_rng(seed)
    phases = rng.uniform(0, 2 * np.pi, SIGNIFICANT.size)
    rel = 10 ** (-3.0 * np.abs(SIGNIFICANT - 19) / 20)
    prof = sum(a * np.sin(o * th + p) for a, o, p in zip(rel, SIGNIFICANT, phases, strict=True))
    return prof * (runout_m / runout(prof))


def measure(
    prof: np.ndarray,
    duration_s: float,
    noise_mps2: float,
    ramp: float = 0.0,
    seed: int = 2,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Synthetic axle-box acceleration: quasi-stationary FRF response to the OOR, plus noise.

    Speed V(t) = V70 (1 - ramp + 2 ramp t / T) (a ramp of +-ramp around 70 km/h); the rolling
    angle is integrated analytically.
    """
    n = int(duration_s * FS)
    t = np.arange(n) / FS
    v = V70 * (1 - ramp + 2 * ramp * t / duration_s)
    phi = V70 * ((1 - ramp) * t + ramp * t**2 / duration_s) / R
    orders = np.arange(1, MAX_ORDER + 1)
    c = order_coefficients(prof, MAX_ORDER)
    keep = np.abs(c) > 1e-12
    o, ck = orders[keep], c[keep]
    if ramp:
        h = np.stack([sdof_frf(o, vi) for vi in v[:: int(FS // 100)]])  # H every 10 ms
        idx = np.minimum(np.arange(n) // int(FS // 100), h.shape[0] - 1)
        h = h[idx]
    else:
        h = sdof_frf(o, V70)[None, :]
    a = np.imag(h * ck[None, :] * np.exp(1j * o[None, :] * phi[:, None])).sum(axis=1)
    rng = np.random.default_rng(seed)
    return t, a + rng.normal(0.0, noise_mps2, n), v


# ---- rolling angle --------------------------------------------------------------------------


def test_rolling_angle_constant_and_ramp_exact() -> None:
    t = np.arange(5000) / FS
    np.testing.assert_allclose(rolling_angle(t, V70, R), V70 * t / R, rtol=1e-12)
    v = 18.0 + 0.5 * t
    np.testing.assert_allclose(rolling_angle(t, v, R), (18.0 * t + 0.25 * t**2) / R, rtol=1e-10)


def test_rolling_angle_per_block_and_timed_speed() -> None:
    t = np.arange(10000) / FS
    v = 18.0 + 0.5 * t
    blocks = v.reshape(100, 100).mean(axis=1)  # block means sit at the block-centre times
    phi = rolling_angle(t, blocks, R)
    exact = (18.0 * t + 0.25 * t**2) / R
    # the speed is held over the first half block: a dv dt / 2 r = 0.5 * 0.01^2 / 2 / R rad
    assert np.max(np.abs(phi - exact)) < 1e-4
    phi2 = rolling_angle(t, [18.0, 19.0], R, speed_time_s=[0.0, 2.0])
    np.testing.assert_allclose(phi2, exact, rtol=0, atol=1e-6)


@pytest.mark.parametrize(
    ("kwargs", "name"),
    [
        ({"time_s": [0.0, 0.1, 0.1, 0.2], "speed_mps": 10.0}, "time_s"),
        ({"time_s": [0.0, 0.2, 0.1, 0.3], "speed_mps": 10.0}, "time_s"),
        ({"time_s": [0.0, np.nan, 0.2], "speed_mps": 10.0}, "time_s"),
        ({"time_s": [0.0, 0.1, 0.2, 0.3], "speed_mps": 0.0}, "speed_mps"),
        ({"time_s": [0.0, 0.1, 0.2, 0.3], "speed_mps": [10, -1, 10, 10]}, "speed_mps"),
        ({"time_s": [0.0, 0.1, 0.2], "speed_mps": [10.0, 11.0]}, "speed_mps"),
    ],
)
def test_rolling_angle_bad_input(kwargs: dict, name: str) -> None:
    with pytest.raises(InputError) as err:
        rolling_angle(radius_m=R, **kwargs)
    assert err.value.input_name == name


# ---- order spectrum, resampling, averaging ------------------------------------------------------


@given(
    st.integers(min_value=1, max_value=60),
    st.floats(min_value=1e-7, max_value=1e-3),
    st.floats(min_value=0.0, max_value=2 * math.pi),
    st.sampled_from([128, 256, 4096]),
)
def test_order_spectrum_matches_oor_convention(order: int, amp: float, ph: float, m: int) -> None:
    x = amp * np.sin(order * theta_grid(m) + ph)
    mo = min(60, m // 2)
    mine = order_spectrum(x, mo)
    np.testing.assert_allclose(mine, order_coefficients(x, mo), rtol=0, atol=1e-12 * amp * 10)
    np.testing.assert_allclose(mine[order - 1], amp * np.exp(1j * ph), rtol=1e-9)
    # inverse
    back = profile_from_coefficients(order_spectrum(x, mo), m) if mo < m // 2 else x
    np.testing.assert_allclose(back, x, rtol=0, atol=1e-9 * amp)


def test_order_spectrum_batched_axes() -> None:
    rng = np.random.default_rng(3)
    x = rng.normal(size=(3, 5, 64))
    out = order_spectrum(x, 20)
    assert out.shape == (3, 5, 20)
    np.testing.assert_allclose(out[2, 4], order_coefficients(x[2, 4], 20), atol=1e-12)


def test_resample_and_average_recover_a_revolution_under_varying_speed() -> None:
    t = np.arange(40000) / FS
    v = 15.0 + 3.0 * np.sin(2 * np.pi * 0.2 * t)  # +-20 % speed variation
    phi = rolling_angle(t, v, R)
    sig = 2.0 * np.sin(7 * phi + 0.3) + 0.5 * np.cos(19 * phi)
    ang = angle_domain_resample(sig, phi, 256)
    sa = synchronous_average(ang, 256)
    assert sa.revolutions == math.floor(phi[-1] / (2 * np.pi))
    c = order_spectrum(sa.mean_revolution, 40)
    assert abs(c[6] - 2.0 * np.exp(0.3j)) < 2e-3
    assert abs(c[18] - 0.5 * np.exp(0.5j * np.pi)) < 2e-3
    assert float(sa.residual_rms) < 5e-3
    assert sa.residual.shape == (sa.revolutions, 256)


def test_resample_anti_alias_removes_orders_above_the_grid_nyquist() -> None:
    t = np.arange(50000) / FS
    phi = rolling_angle(t, V70, R)  # about 1010 time samples per turn
    # order 200 would alias onto order 56 of a 256-point grid without the low-pass
    sig = np.sin(10 * phi) + np.sin(200 * phi)
    c = order_spectrum(
        synchronous_average(angle_domain_resample(sig, phi, 256), 256).mean_revolution, 64
    )
    assert abs(abs(c[9]) - 1.0) < 1e-3
    assert abs(c[55]) < 1e-4
    raw = order_spectrum(
        synchronous_average(
            angle_domain_resample(sig, phi, 256, antialias=False), 256
        ).mean_revolution,
        64,
    )
    assert abs(raw[55]) > 0.1  # the alias the filter prevents


def test_confidence_mapping() -> None:
    np.testing.assert_allclose(
        confidence_from_snr([0.0, 1.0, 10.0, np.inf]), [0.0, 0.5, 10 / 11, 1.0]
    )


# ---- OOR estimate -------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def prof() -> np.ndarray:
    return true_profile()


def test_estimate_recovers_levels_runout_and_dominant_order(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 20.0, noise_mps2=5.0)
    est = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    true_db = order_levels_db(prof, MAX_ORDER)
    err = est.order_level_db[SIGNIFICANT - 1] - true_db[SIGNIFICANT - 1]
    assert np.max(np.abs(err)) < 0.5, err
    assert abs(est.runout_m / runout(prof) - 1) < 0.05
    assert est.dominant_order == 19
    assert abs(est.dominant_order_level_db - true_db[18]) < 0.5
    assert est.resolved[SIGNIFICANT - 1].all()
    # orders without OOR are noise: not resolved, so they do not feed the profile
    assert not est.resolved[:14].any()
    assert est.revolutions == math.floor(20.0 * V70 / C)
    assert est.radius_deviation_m.shape == (4096,)
    assert est.speed_mps == pytest.approx(V70)
    # the profile's own order content is the resolved coefficients
    np.testing.assert_allclose(
        order_coefficients(est.radius_deviation_m, MAX_ORDER)[18],
        est.order_coefficients_m[18],
        rtol=1e-9,
    )


def test_estimate_noise_free_phase_and_amplitude_exact(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 5.0, noise_mps2=0.0)
    est = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    c = order_coefficients(prof, MAX_ORDER)
    np.testing.assert_allclose(
        est.order_coefficients_m[SIGNIFICANT - 1], c[SIGNIFICANT - 1], rtol=3e-3
    )
    # FRF given as an array at the window's speed gives the same
    est2 = estimate_oor(t, a, V70, R, sdof_frf(np.arange(1, 41), V70), MAX_ORDER)
    np.testing.assert_allclose(est2.order_coefficients_m, est.order_coefficients_m)


@pytest.mark.parametrize("per_block", [False, True])
def test_estimate_speed_ramp_still_finds_order_19(prof: np.ndarray, per_block: bool) -> None:
    t, a, v = measure(prof, 20.0, noise_mps2=5.0, ramp=0.05)
    speed = v.reshape(200, -1).mean(axis=1) if per_block else v
    est = estimate_oor(t, a, speed, R, sdof_frf, MAX_ORDER)
    assert est.dominant_order == 19
    assert est.speed_min_mps < 0.96 * V70
    assert est.speed_max_mps > 1.04 * V70
    true_db = order_levels_db(prof, MAX_ORDER)
    err = est.order_level_db[SIGNIFICANT - 1] - true_db[SIGNIFICANT - 1]
    assert np.max(np.abs(err)) < 0.5, err
    assert abs(est.runout_m / runout(prof) - 1) < 0.05
    # a constant-speed assumption smears the orders (what the angle resampling prevents)
    wrong = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    assert wrong.order_level_db[18] < true_db[18] - 3.0


def test_more_revolutions_more_confidence(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 20.0, noise_mps2=200.0)
    short = estimate_oor(t[: int(5 * FS)], a[: int(5 * FS)], V70, R, sdof_frf, MAX_ORDER)
    long = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    s = SIGNIFICANT - 1
    assert long.revolutions > 3.9 * short.revolutions
    assert np.all(long.confidence[s] > short.confidence[s])
    gain = np.mean(long.snr_db[s] - short.snr_db[s])
    assert 3.0 < gain < 9.0  # 10 log10(4) = 6 dB expected
    assert 0.0 < short.confidence[s].min() < 0.99


def test_tiny_frf_flagged_not_amplified(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 10.0, noise_mps2=5.0)

    def notched(orders: np.ndarray, v: float) -> np.ndarray:
        return sdof_frf(orders, v) * np.where(orders == 17, 1e-7, 1.0)

    est = estimate_oor(t, a, V70, R, notched, MAX_ORDER)
    assert not est.frf_ok[16]
    assert est.confidence[16] == 0.0
    assert not est.resolved[16]
    assert np.isnan(est.order_level_db[16])
    assert est.order_coefficients_m[16] == 0
    assert est.frf_ok[18]
    assert est.dominant_order == 19
    assert est.runout_m < 1e-3  # nothing blew up


def test_batch_matches_single(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 5.0, noise_mps2=5.0)
    b = np.stack([a, 0.5 * a])
    est = estimate_oor_batch(t, b, V70, R, sdof_frf, MAX_ORDER)
    one = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    np.testing.assert_allclose(est[0].order_coefficients_m, one.order_coefficients_m)
    np.testing.assert_allclose(est[1].runout_m, 0.5 * one.runout_m, rtol=1e-9)


def test_estimate_is_frozen(prof: np.ndarray) -> None:
    t, a, _ = measure(prof, 5.0, noise_mps2=5.0)
    est = estimate_oor(t, a, V70, R, sdof_frf, MAX_ORDER)
    with pytest.raises(AttributeError):
        est.runout_m = 0.0  # type: ignore[misc]
    with pytest.raises(ValueError, match="read-only"):
        est.order_level_db[0] = 0.0


def _bad_cases() -> list[tuple[str, dict, str]]:
    t = np.arange(int(3 * FS)) / FS
    a = np.sin(19 * V70 * t / R)
    a_nan = a.copy()
    a_nan[100] = np.nan
    t_back = t.copy()
    t_back[500] = t_back[498]
    t_rate = np.concatenate([t[:7500], t[7500] + 2 * (t[7500:] - t[7500])])
    v_zero = np.full(t.size, V70)
    v_zero[1000] = 0.0
    return [
        ("nan", {"acceleration_mps2": a_nan}, "acceleration_mps2"),
        ("non-monotonic time", {"time_s": t_back}, "time_s"),
        ("zero speed", {"speed_mps": v_zero}, "speed_mps"),
        ("negative speed", {"speed_mps": -V70}, "speed_mps"),
        ("too few revolutions", {"time_s": t[:2000], "acceleration_mps2": a[:2000]}, "time_s"),
        ("sample-rate change", {"time_s": t_rate}, "time_s"),
        ("bad radius", {"radius_m": 0.0}, "radius_m"),
        ("frf shape", {"frf_accel_per_oor": np.ones(3)}, "frf_accel_per_oor"),
        ("max order", {"max_order": 100}, "max_order"),
    ]


@pytest.mark.parametrize(("label", "override", "name"), _bad_cases(), ids=str)
def test_bad_input_names_the_input(label: str, override: dict, name: str) -> None:
    t = np.arange(int(3 * FS)) / FS
    kwargs: dict = {
        "time_s": t,
        "acceleration_mps2": np.sin(19 * V70 * t / R),
        "speed_mps": V70,
        "radius_m": R,
        "frf_accel_per_oor": sdof_frf,
    }
    kwargs.update(override)
    with pytest.raises(InputError) as err:
        estimate_oor(**kwargs)
    assert err.value.input_name == name, label


def test_coupled_axle_inversion_recovers_both_wheels_and_flags_singular_orders() -> None:
    """Two axle boxes each carrying both wheels' orders (cross term 0.6): the 2 x 2 inversion.

    Left wheel 40 um at order 10, right wheel 15 um at order 14 (and 5 um at order 10); H is
    singular at order 6 (both rows equal): not inverted, confidence 0.
    """
    rng = np.random.default_rng(7)
    t = np.arange(round(4.0 * FS)) / FS
    phi = V70 / R * t
    orders = np.arange(1, MAX_ORDER + 1, dtype=np.float64)
    direct = sdof_frf(orders, V70)
    h = np.empty((MAX_ORDER, 2, 2), dtype=np.complex128)
    h[:, 0, 0] = direct
    h[:, 1, 1] = direct * 0.9
    h[:, 0, 1] = 0.6 * direct * np.exp(0.3j)
    h[:, 1, 0] = 0.5 * direct * np.exp(-0.2j)
    h[5] = direct[5] * np.array([[1.0, 0.7], [1.0, 0.7]])
    dr = np.zeros((2, MAX_ORDER), dtype=np.complex128)
    dr[0, 9] = 40e-6 * np.exp(0.4j)
    dr[1, 13] = 15e-6 * np.exp(-1.1j)
    dr[1, 9] = 5e-6 * np.exp(2.0j)
    a_coef = np.einsum("oij,jo->io", h, dr)
    acc = np.imag(a_coef[:, :, None] * np.exp(1j * orders[None, :, None] * phi[None, None, :]))
    acc = acc.sum(axis=1) + rng.normal(0.0, 0.05, acc.shape[::2])
    coupled = estimate_oor_groups(t, acc, V70, R, [((0, 1), h)], MAX_ORDER)
    for j in range(2):
        est = coupled[j]
        for o in (10, 14):
            if abs(dr[j, o - 1]) > 0:
                got = est.order_coefficients_m[o - 1]
                assert abs(got) == pytest.approx(abs(dr[j, o - 1]), rel=0.02)
                assert est.resolved[o - 1]
        assert not est.frf_ok[5]
        assert est.confidence[5] == 0.0
        assert est.frf_cross is not None
        assert est.frf[9] == h[9, j, j]
    assert coupled[0].dominant_order == 10
    assert coupled[1].dominant_order == 14
    # the right wheel's order 10 is 5 um, not the 0.5 x 40 um the cross term carries
    single = estimate_oor_batch(t, acc, V70, R, direct)
    assert abs(single[1].order_coefficients_m[9]) > 3 * abs(dr[1, 9])
    # one-wheel groups are estimate_oor_batch exactly
    alone = estimate_oor_groups(t, acc, V70, R, [((1,), direct), ((0,), direct)])
    np.testing.assert_array_equal(alone[0].order_coefficients_m, single[0].order_coefficients_m)
    np.testing.assert_array_equal(alone[1].noise_level_db, single[1].noise_level_db)
    with pytest.raises(InputError, match="groups"):
        estimate_oor_groups(t, acc, V70, R, [((0,), direct)])
