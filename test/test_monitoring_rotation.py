"""The rotation search and the encoder angle (programs/monitoring/rotation.py, encoder.py).

Independent references: the numba segment kernel against a plain numpy sum; the prior angle
against the analytic integral of a ramp; the search on synthetic signals built here (sinusoids
at known wheel orders of a known rate, a sleeper-like line with harmonics and sidebands, white
noise), not by the project's models; the encoder fit against the true angle of a quantised
encoder.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.encoder import EncoderBuffer, EncoderMap
from polywear_ros.programs.monitoring.rotation import (
    RotationSearch,
    _segments_of,
    prior_angle,
)

FS = 2000.0
R_NOM = 0.625


def _numpy_segments(signal, theta, orders, length):  # the kernel's plain reference
    rel = theta - theta[0]
    hop = 0.5 * length
    n_seg = math.floor((rel[-1] - length) / hop) + 1
    dth = np.gradient(rel)
    out = np.zeros((signal.shape[0], n_seg, orders.size), dtype=complex)
    for s in range(n_seg):
        sel = (rel >= s * hop) & (rel < s * hop + length)
        taper = np.sin(np.pi * (rel[sel] - s * hop) / length) ** 2 * dth[sel]
        e = np.exp(-1j * np.outer(rel[sel], orders))
        out[:, s, :] = (signal[:, sel] * taper) @ e / (0.5 * taper.sum())
    return out


def _kernel_segments(signal, theta, orders, segment_turns=2.0):
    """The tracking kernel's segment sums (:func:`_segments_of`), shape (n_ch, n_seg, n_o)."""
    rel = np.ascontiguousarray(theta - theta[0])
    length = 2.0 * math.pi * segment_turns
    hop = 0.5 * length
    n_seg = math.floor((rel[-1] - length) / hop) + 1
    starts = hop * np.arange(n_seg, dtype=np.float64)
    lo = np.searchsorted(rel, starts).astype(np.int64)
    hi = np.searchsorted(rel, starts + length).astype(np.int64)
    multiples = np.rint(orders).astype(np.int64)
    sig = np.ascontiguousarray(signal, dtype=np.float64)
    flat = _segments_of(sig, rel, np.gradient(rel), lo, hi, starts, multiples, length)
    return flat.reshape(n_seg, sig.shape[0], orders.size).transpose(1, 0, 2)


def test_segment_kernel_matches_numpy() -> None:
    rng = np.random.default_rng(3)
    theta = np.cumsum(rng.uniform(0.01, 0.03, 4000))
    signal = rng.standard_normal((2, theta.size))
    orders = np.array([3.0, 7.0, 19.0, 40.0])
    coef = _kernel_segments(signal, theta, orders)
    ref = _numpy_segments(signal, theta, orders, 4.0 * math.pi)
    np.testing.assert_allclose(coef, ref, rtol=1e-10, atol=1e-12)
    # unsorted orders come back in the caller's order
    coef2 = _kernel_segments(signal, theta, orders[::-1])
    np.testing.assert_allclose(coef2, coef[..., ::-1], rtol=1e-12)


def test_segment_coefficient_of_a_sinusoid() -> None:
    theta = 2 * np.pi * np.arange(16 * 256) / 256
    x = 0.7 * np.sin(19 * theta + 0.4)
    coef = _kernel_segments(x[None, :], theta, np.array([19.0]))
    np.testing.assert_allclose(np.abs(coef[0, :, 0]), 0.7, rtol=1e-3)
    np.testing.assert_allclose(np.angle(coef[0, :, 0]), 0.4 - np.pi / 2, atol=2e-3)


def test_prior_angle_is_the_integral_of_the_speed() -> None:
    t = np.arange(0, 6.0, 1 / FS)
    # a ramp from 10 to 14 m/s: phi = (10 t + t^2 / 3) / r
    tb = np.arange(0.05, 6.0, 0.1)
    phi, v = prior_angle(t, 10.0 + (4.0 / 6.0) * tb, tb, R_NOM)
    exact = (10.0 * t + (2.0 / 6.0) * t**2) / R_NOM
    np.testing.assert_allclose(phi, exact - exact[0], rtol=2e-4, atol=1e-3)
    np.testing.assert_allclose(v, 10.0 + (4.0 / 6.0) * t, rtol=1e-3)
    # scaled to a given distance
    phi2, _ = prior_angle(t, 10.0 + (4.0 / 6.0) * tb, tb, R_NOM, distance_m=73.0)
    assert phi2[-1] * R_NOM == pytest.approx(73.0, rel=1e-12)
    with pytest.raises(InputError, match="speed_time_s"):
        prior_angle(t, [10.0, 11.0], [0.0], R_NOM)


def _wheel_signal(  # noqa: PLR0917 - a test generator's knobs
    k: float,
    orders: dict[int, float],
    duration_s: float = 4.0,
    speed: float = 20.0,
    noise: float = 0.05,
    sleeper: float = 0.0,
    seed: int = 0,
) -> tuple[np.ndarray, np.ndarray]:
    """Axle-box-like samples: wheel orders at the rate k V / r_nom, a sleeper line, noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(0, duration_s, 1 / FS)
    prior = speed * t / R_NOM
    theta = k * prior
    x = noise * rng.standard_normal(t.size)
    for o, a in orders.items():
        x += a * np.sin(o * theta + rng.uniform(0, 2 * np.pi))
    if sleeper:
        # V / 0.6 m and two harmonics, each with sidebands of the strongest wheel order
        phase = 2 * np.pi * speed * t / 0.6
        for h, a in ((1, sleeper), (2, 0.5 * sleeper), (3, 0.2 * sleeper)):
            x += a * np.sin(h * phase + rng.uniform(0, 2 * np.pi))
        o_top = max(orders, key=lambda o: orders[o]) if orders else None
        if o_top is not None:
            for sign in (-1, 1):
                x += 0.2 * orders[o_top] * np.sin(o_top * theta + sign * phase)
    return np.vstack([x, 0.8 * x + noise * rng.standard_normal(t.size)]), prior


@pytest.mark.parametrize("k", [0.962, 1.0, 1.031, 1.064])
def test_search_finds_the_rate_of_a_known_comb(k: float) -> None:
    healthy = {o: 0.05 / o for o in range(3, 36)}
    acc, prior = _wheel_signal(k, healthy | {19: 0.8, 18: 0.3, 20: 0.35}, sleeper=1.5, seed=5)
    search = RotationSearch(acc, prior)
    track = search.track_speed(R_NOM, 0.6)
    assert track.found
    assert track.scale == pytest.approx(1.0, abs=1e-5)  # the line is at V / 0.6 exactly
    fit = search.axle([0, 1], track_lines=(track.line_order,))
    assert fit.locked, fit.reason
    assert fit.rate_scale == pytest.approx(k, abs=2e-5)
    assert abs(fit.rate_scale - k) < 5 * fit.rate_scale_std + 2e-6
    assert len(fit.orders_used) >= 3


def test_a_single_polygon_with_sleeper_sidebands_is_not_read_as_the_next_order() -> None:
    # only orders 17-25 (no healthy-wheel comb), modulated by the sleeper line: the comb
    # k' = 21/22 k would pick the sidebands
    poly = {o: math.exp(-abs(o - 21) / 1.5) for o in range(17, 26)}
    acc, prior = _wheel_signal(1.0, poly, sleeper=2.0, seed=9)
    search = RotationSearch(acc, prior)
    track = search.track_speed(R_NOM, 0.6)
    fit = search.axle([0, 1], track_lines=(track.line_order,) if track.found else ())
    assert fit.locked
    assert fit.rate_scale == pytest.approx(1.0, abs=1e-4)


@pytest.mark.parametrize("seed", range(6))
def test_noise_and_a_track_line_give_no_rotation(seed: int) -> None:
    """Nothing wheel-locked: the rotation is unknown, never the sleeper line or a noise peak."""
    acc, prior = _wheel_signal(1.0, {}, sleeper=2.0, seed=seed)
    search = RotationSearch(acc, prior)
    track = search.track_speed(R_NOM, 0.6)
    fit = search.axle([0, 1], track_lines=(track.line_order,) if track.found else ())
    assert not fit.locked
    assert fit.reason
    assert math.isnan(fit.rate_scale)
    np.testing.assert_array_equal(fit.angle_rad, prior - prior[0])  # the prior, flagged


def test_another_axles_stronger_lines_are_not_this_axles() -> None:
    """Axle A healthy (weak comb at k_a); axle B's strong polygon leaks into A's boxes."""
    k_a, k_b = 1.021, 1.019
    healthy, _ = _wheel_signal(k_a, dict.fromkeys(range(8, 30), 0.01), seed=1, noise=0.02)
    poly, prior = _wheel_signal(k_b, {o: 0.5 * math.exp(-abs(o - 18)) for o in range(14, 23)},
                                seed=2, noise=0.02)  # fmt: skip
    box_a = healthy + 0.2 * poly  # the bogie frame carries B's polygon into A's boxes
    box_b = poly + 0.05 * healthy
    search = RotationSearch(np.vstack([box_a, box_b]), prior)
    fit_a = search.axle([0, 1], other_axles=([2, 3],))
    fit_b = search.axle([2, 3], other_axles=([0, 1],))
    assert fit_b.rate_scale == pytest.approx(k_b, abs=2e-5)
    assert fit_a.locked
    # the weak comb, with B's lines next to it: within 1e-4 (the 0.05 % of the radius) and
    # within 5 of its own sigma
    assert fit_a.rate_scale == pytest.approx(k_a, abs=1e-4)
    assert abs(fit_a.rate_scale - k_a) < 5 * fit_a.rate_scale_std


def test_bad_inputs_name_themselves() -> None:
    acc, prior = _wheel_signal(1.0, {19: 1.0}, duration_s=4.0)
    with pytest.raises(InputError, match="acceleration_mps2"):
        RotationSearch(acc[:, :-3], prior)
    with pytest.raises(InputError, match="prior_angle_rad"):
        RotationSearch(acc[:, :500], prior[:500])  # under 6 revolutions
    with pytest.raises(InputError, match="tolerance"):
        RotationSearch(acc, prior, tolerance=0.6)


# --- encoders ---------------------------------------------------------------------------------


def test_encoder_map_and_quantised_angle() -> None:
    assert EncoderMap.parse([]).axle("axle3") == 3
    assert EncoderMap.parse([]).axle("axle2_joint") == 2
    assert EncoderMap.parse([]).axle("wheel_fl") is None
    assert EncoderMap.parse(["wheel_fl=1"]).axle("wheel_fl") == 1
    with pytest.raises(Exception, match="encoder_joint_map"):
        EncoderMap.parse(["wheel_fl=zero"])
    # a 100-pulse encoder read at 100 Hz on an axle accelerating from 30 to 33 rad/s
    buf = EncoderBuffer(max_gap_s=0.5)
    step = 2 * np.pi / 100
    ts = np.arange(0, 5.0, 0.01)
    true = 30.0 * ts + 0.3 * ts**2
    for t, phi in zip(ts, np.floor(true / step) * step, strict=True):
        buf.add(1, 100.0 + t, phi)
    window = 100.0 + np.arange(0.5, 4.5, 1 / FS)
    angle, std, why = buf.angle_at(1, window)
    assert why == ""
    truth = np.interp(window - 100.0, ts, true)
    err = angle - (truth - truth[0])
    assert np.max(np.abs(err)) < 0.01 * step * 10  # far below one pulse
    assert abs(err[-1]) < 4 * std
    # a gap, and a window the samples do not cover
    gap = EncoderBuffer(max_gap_s=0.2)
    for t in [*ts[:100], *ts[200:]]:
        gap.add(1, t, 30.0 * t)
    none, _, reason = gap.angle_at(1, np.arange(0.5, 3.0, 1 / FS))
    assert none is None
    assert "gap" in reason
    none, _, reason = buf.angle_at(2, window)
    assert none is None
    assert "axle 2" in reason


def test_window_signal_distance_is_speed_times_time() -> None:
    from polywear_ros.programs.monitoring.channels import ChannelSpec
    from polywear_ros.programs.monitoring.window import WheelWindow

    w = WheelWindow(ChannelSpec("axle1_left_z", "1L", R_NOM), 16, 8)
    w.add(0.0, 5000.0, np.zeros(500), 10.0, math.nan)
    w.add(0.1, 5000.0, np.zeros(500), 12.0, math.nan)
    # 0.1 s at 10 m/s and 0.1 s at 12 m/s, less the last of the 1000 sample periods
    assert w.signal_distance() == pytest.approx(2.2 * 999 / 1000, rel=1e-12)
