"""The phase-tracking kernel (rotation._track_kernel, D27) against its plain numpy reference.

The reference is the numpy implementation of the tracking passes that the kernel replaced
(segments by an explicit numpy sum, ``np.unwrap``, ``np.linalg.lstsq``/``pinv``), run on
synthetic signals built here: wheel orders at a known rate with noise, a rate change over the
window, a sleeper-like line tracked with long segments, noise only, a window too short to fit.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.programs.monitoring.rotation import (
    _MIN_REVOLUTION_SNR,
    _PASSES,
    _PriorSpectrum,
    _track,
)

M = 128


def _numpy_segments(
    signal: np.ndarray, theta: np.ndarray, orders: np.ndarray, segment_turns: float
) -> tuple[np.ndarray, np.ndarray]:
    """Hann segments of ``segment_turns`` turns half a segment apart: coefficients and centres."""
    rel = theta - theta[0]
    length = 2.0 * math.pi * segment_turns
    hop = 0.5 * length
    n_seg = math.floor((rel[-1] - length) / hop) + 1
    if n_seg < 1:
        return np.zeros((signal.shape[0], 0, orders.size), dtype=complex), np.zeros(0)
    dth = np.gradient(rel)
    out = np.zeros((signal.shape[0], n_seg, orders.size), dtype=complex)
    for s in range(n_seg):
        sel = (rel >= s * hop) & (rel < s * hop + length)
        taper = np.sin(np.pi * (rel[sel] - s * hop) / length) ** 2 * dth[sel]
        e = np.exp(-1j * np.outer(rel[sel], orders))
        out[:, s, :] = (signal[:, sel] * taper) @ e / (0.5 * taper.sum())
    centres = (hop * np.arange(n_seg) + hop) / rel[-1] - 0.5
    return out, centres


def _reference_track(  # noqa: PLR0917 - the kernel's positional signature
    signal: np.ndarray,
    phi_grid: np.ndarray,
    k: float,
    orders: np.ndarray,
    first_weights: np.ndarray,
    segment_turns: float = 2.0,
) -> tuple[float, float, float, float, float, float, np.ndarray]:
    """The numpy phase tracking that _track_kernel replaced (rotation.py, D27), verbatim.

    The angle model is theta(u) = span (k (u + 1/2) + g u^2 + h u^3) with u = phi_p / span -
    1/2: the linear term is the rate, the quadratic one a rate change over the window, the
    cubic one what the prior's shape gets wrong (the speed signal's polynomial fits its
    noise: without the cubic term a braking window's mean rate was off by up to 1e-3). The
    reported mean rate is the total angle over the span, k + h / 4.

    The first pass weights the orders by ``first_weights`` (their whitened level at the comb's
    peak: k may still be off by a bin there, which drifts a high order's phase by a radian or
    two over the window and hides its coherence); later passes by each order's per-turn
    coherence.

    Returns:
        ``(k, g, h, mean_rate, mean_rate_std, lock_db, order_snr_db)``.
    """
    span = float(phi_grid[-1] - phi_grid[0])
    u_grid = (phi_grid - phi_grid[0]) / span - 0.5
    coef_shape = np.array([k, 0.0, 0.0])  # k, g, h
    cov = np.full((3, 3), np.inf)
    lock_db = -math.inf
    order_snr_db = np.full(orders.size, -np.inf)
    for n_pass in range(_PASSES):
        theta = span * (
            coef_shape[0] * (u_grid + 0.5) + coef_shape[1] * u_grid**2 + coef_shape[2] * u_grid**3
        )
        coef, u = _numpy_segments(signal, theta, orders, segment_turns)
        # every (channel, order) pair is its own phase series with its own intercept: the two
        # wheels of an axle need not be in phase (nor add)
        n_ch = coef.shape[0]
        c = np.moveaxis(coef, 0, 1).reshape(coef.shape[1], n_ch * orders.size)
        o_all = np.tile(orders, n_ch)
        q = c.shape[0]
        if q < 6:
            break
        # segments half a segment apart share half their samples: the variance of the mean is
        # about 1.5x that of independent segments (Hann, 50 % overlap)
        mean = c.mean(axis=0)
        var = np.sum(np.abs(c - mean) ** 2, axis=0) / (q - 1)
        snr = np.abs(mean) ** 2 / np.maximum(1.5 * var / q, 1e-300)
        lock_db = float(10.0 * np.log10(max(float(snr.max()), 1e-30)))
        order_snr_db = 10.0 * np.log10(np.maximum(snr, 1e-30)).reshape(n_ch, orders.size).max(0)
        # per-segment phase SNR of each order: |mean|^2 / var; phase variance ~ 1 / (2 SNR)
        rev_snr = np.abs(mean) ** 2 / np.maximum(var, 1e-300)
        if n_pass == 0:
            w_all = np.tile(np.asarray(first_weights, dtype=np.float64), n_ch)
            use = np.ones(w_all.size, dtype=np.bool_)
        else:
            w_all = 2.0 * rev_snr  # 1 / phase variance
            use = rev_snr >= _MIN_REVOLUTION_SNR
        if not use.any():
            break
        ph = np.unwrap(np.angle(c[:, use] * np.conj(mean[use])), axis=0)  # (q, n_use)
        o = o_all[use]
        w = w_all[use]
        # ph[q, j] = a_j + o_j (e1 u_q + e2 u_q^2 + e3 u_q^3): the per-order intercept removed
        cols = [o[None, :] * (u[:, None] ** p - np.mean(u**p)) for p in (1, 2, 3)]
        y = ph - ph.mean(axis=0)
        sw = np.sqrt(np.broadcast_to(w, y.shape)).ravel()
        design = np.stack([col.ravel() for col in cols], axis=1) * sw[:, None]
        rhs = y.ravel() * sw
        sol, *_ = np.linalg.lstsq(design, rhs, rcond=None)
        resid = rhs - design @ sol
        dof = max(1, rhs.size - 3 - o.size)
        chi2 = float(resid @ resid) / dof
        cov = np.linalg.pinv(design.T @ design) * max(chi2, 1.0) / span**2
        step = np.asarray(sol, dtype=np.float64) / span
        coef_shape = coef_shape + step
        std = np.sqrt(np.maximum(np.diag(cov), 0.0))
        # converged: the last step is well inside the uncertainty (a third of a sigma; the
        # next pass would only re-read the same phases)
        if n_pass > 0 and np.all(np.abs(step) < 0.3 * std):
            break
    k_, g_, h_ = (float(x) for x in coef_shape)
    # the mean rate k + h / 4 and its variance through the covariance
    j = np.array([1.0, 0.0, 0.25])
    var_mean = float(j @ cov @ j) if np.all(np.isfinite(cov)) else math.inf
    return k_, g_, h_, k_ + h_ / 4.0, math.sqrt(max(var_mean, 0.0)), lock_db, order_snr_db


def _grid(turns: int) -> np.ndarray:
    return 2.0 * np.pi * (np.arange(turns * M) + 0.5) / M


def _compare(signal, grid, k, orders, weights, *, segment_turns=2.0):
    orders = np.asarray(orders, dtype=float)
    weights = np.asarray(weights, dtype=float)
    spec = _PriorSpectrum(signal, grid, np.zeros((signal.shape[0], 1)), 1, 0)
    got = _track(spec, grid - grid[0], k, orders, weights, segment_turns=segment_turns)
    ref = _reference_track(signal, grid - grid[0], k, orders, weights, segment_turns)
    values = (got.k, got.g, got.h, got.mean_rate, got.mean_rate_std, got.lock_db)
    names = ("k", "g", "h", "mean_rate", "std", "lock_db")
    for name, a, b in zip(names, values, ref[:6], strict=True):
        if math.isfinite(b):
            assert a == pytest.approx(b, rel=1e-9, abs=1e-13), name
        else:
            assert a == b, name
    finite = np.isfinite(ref[6])
    np.testing.assert_array_equal(np.isfinite(got.order_snr_db), finite)
    np.testing.assert_allclose(got.order_snr_db[finite], ref[6][finite], rtol=1e-9, atol=1e-9)
    return got


def test_wheel_orders_with_noise() -> None:
    rng = np.random.default_rng(1)
    grid = _grid(17)
    k_true = 1.013
    orders = np.array([5.0, 8, 11, 14, 17, 19, 21, 25, 28, 33, 37, 40])
    x = 0.3 * rng.standard_normal((2, grid.size))
    for o in orders:
        x += 0.5 * np.sin(o * k_true * (grid - grid[0]) + o)
    got = _compare(x, grid, k_true * 1.0003, orders, np.ones(orders.size))
    # the tracking found the rate, within its own uncertainty
    assert abs(got.mean_rate - k_true) < 4.0 * got.mean_rate_std


def test_rate_change_and_unsorted_orders() -> None:
    rng = np.random.default_rng(2)
    grid = _grid(20)
    phi = grid - grid[0]
    u = phi / phi[-1] - 0.5
    theta = phi[-1] * (0.98 * (u + 0.5) + 0.004 * u**2)
    x = 0.5 * rng.standard_normal((2, grid.size))
    orders = np.array([19.0, 3.0, 12.0, 7.0])
    for o, amp in zip(orders, (1.0, 0.4, 0.8, 0.2), strict=True):
        x[0] += amp * np.sin(o * theta + 0.3)
        x[1] += 0.7 * amp * np.sin(o * theta - 1.1)
    got = _compare(x, grid, 0.98, orders, np.array([30.0, 5.0, 20.0, 2.0]))
    assert got.g == pytest.approx(0.004, rel=0.05)


def test_sleeper_line_with_long_segments() -> None:
    rng = np.random.default_rng(3)
    grid = _grid(16)
    phi = grid - grid[0]
    nu = 6.55
    x = 0.2 * np.sin(nu * 1.0004 * phi + 0.2) + rng.standard_normal((4, grid.size))
    _compare(x, grid, nu, [1.0], [1.0], segment_turns=2.0 * nu)


def test_noise_only_and_a_short_window() -> None:
    rng = np.random.default_rng(4)
    grid = _grid(16)
    x = rng.standard_normal((2, grid.size))
    got = _compare(x, grid, 1.0, [4.0, 9.0, 23.0], [12.0, 11.0, 10.0])
    assert got.lock_db < 15.0
    short = _grid(6)
    got = _compare(rng.standard_normal((2, short.size)), short, 1.0, [4.0], [10.0])
    assert got.mean_rate_std == math.inf  # fewer than 6 segments: no fit
