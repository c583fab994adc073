"""Tests of prediction.accumulate: wear accumulation on the 4096-point grid (seed 3.2.2).

The numba kernel is checked against a plain-numpy reference (np.bincount over the pieces of the
piecewise-linear wear between samples and cell edges), and the weighting against analytic cases:
a uniform depth w per passage gives W = w per revolution, a sin(O theta + p) wear comes back
with its amplitude and phase.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import theta_grid
from polywear_ros.physics.oor.spectrum import order_coefficients
from polywear_ros.programs.prediction.accumulate import (
    WearAccumulator,
    accumulate_kernel,
    accumulate_wear,
    check_wear_block,
    feed_in_blocks,
)

TWO_PI = 2.0 * math.pi
N = 4096


def reference_sums(phi: np.ndarray, w: np.ndarray, n: int) -> np.ndarray:
    """Plain-numpy reference of the accumulation kernel.

    Split [phi_0, phi_last] at the samples and the cell edges, integrate the linear interpolant
    on each piece (trapezoid, exact), fold into cells with np.bincount.
    """
    d = TWO_PI / n
    edges = np.arange(math.ceil(phi[0] / d), math.floor(phi[-1] / d) + 1) * d
    x = np.union1d(phi, edges)
    x = x[(x >= phi[0]) & (x <= phi[-1])]
    lo, hi = x[:-1], x[1:]
    keep = hi > lo
    lo, hi = lo[keep], hi[keep]
    mid = 0.5 * (lo + hi)
    j = np.searchsorted(phi, mid, side="right") - 1  # the positive-length segment holding mid
    slope = (w[j + 1] - w[j]) / (phi[j + 1] - phi[j])
    w_lo = w[j] + slope * (lo - phi[j])
    w_hi = w[j] + slope * (hi - phi[j])
    cell = np.floor(mid / d).astype(np.int64) % n
    return np.bincount(cell, weights=0.5 * (hi - lo) * (w_lo + w_hi) / d, minlength=n)


@pytest.mark.parametrize(
    ("samples_per_rev", "revolutions", "start"),
    [
        (800, 3.0, 0.0),  # sparser than the grid (4 kHz at 70 km/h)
        (20000, 1.3, 2.1),  # denser than the grid, non-integer span, arbitrary start
        (97, 7.25, 100.0),  # very sparse, far from phi = 0
    ],
)
def test_kernel_equals_numpy_reference(
    samples_per_rev: int, revolutions: float, start: float
) -> None:
    rng = np.random.default_rng(samples_per_rev)
    m = int(samples_per_rev * revolutions)
    steps = rng.uniform(0.2, 1.8, m) * (TWO_PI / samples_per_rev)
    steps[rng.integers(0, m, 5)] = 0.0  # repeated angles (zero-length segments)
    phi = start + np.concatenate(([0.0], np.cumsum(steps)))
    w = rng.uniform(0.0, 3e-9, phi.size)
    got, revs = accumulate_wear(phi, w, N)
    expected = reference_sums(phi, w, N)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-12 * expected.max())
    assert revs == pytest.approx((phi[-1] - phi[0]) / TWO_PI, rel=1e-15)
    # the total is the integral of w over the span / cell width
    total = np.sum(0.5 * np.diff(phi) * (w[:-1] + w[1:])) / (TWO_PI / N)
    assert got.sum() == pytest.approx(total, rel=1e-12)


@pytest.mark.parametrize("samples_per_rev", [800, 4096, 20000, 100])
def test_uniform_wear_gives_the_per_passage_depth(samples_per_rev: int) -> None:
    depth = 1.6e-9  # seed Table 4-3, KTH local
    revolutions = 5
    phi = np.linspace(0.0, revolutions * TWO_PI, revolutions * samples_per_rev + 1)
    sums, revs = accumulate_wear(phi, np.full(phi.size, depth))
    assert revs == pytest.approx(revolutions, rel=1e-15)
    np.testing.assert_allclose(sums / revs, depth, rtol=1e-10)


@pytest.mark.parametrize(("order", "phase"), [(1, 0.0), (11, 2.0), (40, 4.5)])
def test_harmonic_wear_comes_back_with_its_phase(order: int, phase: float) -> None:
    mean, amplitude = 2e-9, 0.5e-9
    revolutions, per_rev = 3, 2000
    phi = np.linspace(0.0, revolutions * TWO_PI, revolutions * per_rev + 1)
    wear = mean + amplitude * np.sin(order * phi + phase)
    sums, revs = accumulate_wear(phi, wear)
    big_w = sums / revs
    c = order_coefficients(big_w, 50)
    # phase exact (the weighting is symmetric about every sample); amplitude attenuated exactly
    # as the linear interpolation (sinc^2 of half a sample step) and the cell average (sinc of
    # half a cell) attenuate a sine
    h = TWO_PI / per_rev
    factor = np.sinc(order * h / 2 / math.pi) ** 2 * np.sinc(order / N)
    assert np.angle(c[order - 1] / np.exp(1j * phase)) == pytest.approx(0.0, abs=1e-9)
    assert abs(c[order - 1]) == pytest.approx(amplitude * factor, rel=1e-6)
    others = np.delete(np.abs(c), order - 1)
    assert others.max() < 1e-9 * amplitude
    assert big_w.mean() == pytest.approx(mean, rel=1e-12)
    # pointwise on the grid positions (the interpolation leaves small components near order
    # per_rev - O)
    theta = theta_grid(N)
    np.testing.assert_allclose(
        big_w,
        mean + amplitude * np.sin(order * theta + phase),
        atol=((order * h) ** 2 / 2 + 1e-9) * amplitude,
    )


def test_single_sample_and_empty_blocks_add_nothing() -> None:
    sums, revs = accumulate_wear([1.0], [1e-9])
    assert revs == 0.0
    assert not sums.any()
    sums, revs = accumulate_wear([], [])
    assert revs == 0.0
    assert not sums.any()


def test_kernel_direct_call_adds_in_place() -> None:
    out = np.ones(16)
    accumulate_kernel(np.array([0.0, TWO_PI]), np.array([1.0, 1.0]), 16, out)
    np.testing.assert_allclose(out, 2.0, rtol=1e-12)


# --------------------------------------------------------------------------------------------
# WearAccumulator
# --------------------------------------------------------------------------------------------


def _stream(
    revolutions: float, per_rev: int = 1000, order: int = 7, phase: float = 1.0
) -> tuple[np.ndarray, np.ndarray]:
    phi = np.linspace(0.0, revolutions * TWO_PI, round(revolutions * per_rev) + 1)
    return phi, 1e-9 * (2.0 + 0.4 * np.sin(order * phi + phase))


def test_blocks_split_anywhere_give_the_one_block_result() -> None:
    phi, w = _stream(4.0)
    one, revs = accumulate_wear(phi, w)
    acc = WearAccumulator()
    rng = np.random.default_rng(5)
    cuts = np.sort(rng.choice(np.arange(1, phi.size - 1), 9, replace=False))
    for part_phi, part_w in zip(np.split(phi, cuts), np.split(w, cuts), strict=True):
        assert acc.add("1L", part_phi, part_w) == []
    assert acc.revolutions("1L") == pytest.approx(revs, rel=1e-13)
    np.testing.assert_allclose(acc.sum_m("1L"), one, rtol=1e-11, atol=1e-20)
    np.testing.assert_allclose(acc.average("1L"), one / revs, rtol=1e-11, atol=1e-20)
    assert acc.blocks("1L") == 10
    assert acc.wheels == ["1L"]


def test_a_run_over_the_block_bound_is_fed_in_bridged_blocks(monkeypatch) -> None:
    """D43's bound per block lowered to 1000 samples: a 5.5-revolution run of 5485 samples.

    One block is refused (the bound), :func:`feed_in_blocks` feeds six blocks of at most 1000
    samples whose iterations (cut at exactly 2 revolutions) equal the same run fed in one block
    under the normal bound, to round-off.
    """
    import polywear_ros.programs.prediction.accumulate as accumulate_module

    phi, w = _stream(5.5, per_rev=997)
    whole = WearAccumulator(N, 2).add("1L", phi, w)
    monkeypatch.setattr(accumulate_module, "MAX_SAMPLES_PER_BLOCK", 1000)
    with pytest.raises(InputError, match="at most 1000"):
        WearAccumulator(N, 2).add("1L", phi, w)
    acc = WearAccumulator(N, 2)
    fed = feed_in_blocks(acc.add, "1L", phi, w)
    assert acc.blocks("1L") == math.ceil(phi.size / 1000) == 6
    assert len(fed) == len(whole) == 2
    for a, b in zip(fed, whole, strict=True):
        np.testing.assert_allclose(a, b, rtol=1e-11, atol=1e-22)
    with pytest.raises(InputError, match="wear_depth_m"):
        feed_in_blocks(acc.add, "1L", phi, w[:-1])


def test_iterations_are_cut_at_exactly_n_revolutions() -> None:
    phi, w = _stream(5.5, per_rev=997)  # the cut falls between samples
    acc = WearAccumulator(revolutions_per_iteration=2)
    done: list[np.ndarray] = []
    for part_phi, part_w in zip(np.array_split(phi, 13), np.array_split(w, 13), strict=True):
        done += acc.add("2R", part_phi, part_w)
    assert len(done) == 2
    assert acc.revolutions("2R") == pytest.approx(1.5, rel=1e-9)
    # iteration 1 is the wear over [0, 4 pi] with the depth at the cut interpolated linearly
    cut = 4.0 * math.pi
    j = np.searchsorted(phi, cut) - 1
    w_cut = w[j] + (cut - phi[j]) / (phi[j + 1] - phi[j]) * (w[j + 1] - w[j])
    first, revs = accumulate_wear(np.append(phi[: j + 1], cut), np.append(w[: j + 1], w_cut))
    assert revs == pytest.approx(2.0, rel=1e-15)
    np.testing.assert_allclose(done[0], first / 2.0, rtol=1e-11)
    # the wear is periodic, so both iterations average to the same W (up to the linear
    # interpolation of the sampled sine, which lands on other positions in iteration 2)
    np.testing.assert_allclose(done[1], done[0], rtol=1e-4)


def test_uniform_stream_gives_w_in_every_iteration() -> None:
    phi = np.linspace(0.0, 6 * TWO_PI, 6 * 811 + 1)
    acc = WearAccumulator(revolutions_per_iteration=3)
    done = acc.add("1L", phi, np.full(phi.size, 3e-9))
    assert len(done) == 2
    for big_w in done:
        np.testing.assert_allclose(big_w, 3e-9, rtol=1e-10)
    assert acc.revolutions("1L") == pytest.approx(0.0, abs=1e-12)


def test_wheels_are_independent() -> None:
    acc = WearAccumulator()
    acc.add("1L", [0.0, TWO_PI], [1e-9, 1e-9])
    acc.add("1R", [0.0, math.pi], [2e-9, 2e-9])
    assert acc.revolutions("1L") == pytest.approx(1.0)
    assert acc.revolutions("1R") == pytest.approx(0.5)
    np.testing.assert_allclose(acc.average("1L"), 1e-9, rtol=1e-12)
    acc.reset("1L")
    assert acc.revolutions("1L") == 0.0
    assert acc.wheels == ["1R"]


def test_angle_going_back_starts_a_new_chain() -> None:
    acc = WearAccumulator()
    acc.add("1L", np.linspace(0.0, TWO_PI, 500), np.full(500, 1e-9))
    acc.add("1L", np.linspace(0.0, TWO_PI, 500), np.full(500, 1e-9))  # a new run from phi = 0
    assert acc.restarts("1L") == 1
    assert acc.revolutions("1L") == pytest.approx(2.0)
    np.testing.assert_allclose(acc.average("1L"), 1e-9, rtol=1e-10)


@pytest.mark.parametrize(
    ("phi", "w", "name", "sample"),
    [
        ([0.0, 0.1, 0.2], [1e-9, np.nan, 1e-9], "wear_depth_m", 1),
        ([0.0, 0.1, 0.2], [1e-9, 1e-9, -1e-12], "wear_depth_m", 2),
        ([0.0, np.inf, 0.2], [1e-9, 1e-9, 1e-9], "rolling_angle_rad", 1),
        ([0.0, 0.2, 0.1, 0.3], [1e-9] * 4, "rolling_angle_rad", 2),
        ([0.0, 0.1, 0.2], [1e-9, 1e-9], "wear_depth_m", 2),
        ([0.0, 0.1, 0.2], [1e-9, 1e-3, 1e-9], "wear_depth_m", 1),
    ],
)
def test_bad_blocks_name_the_array_and_sample(
    phi: list[float], w: list[float], name: str, sample: int
) -> None:
    with pytest.raises(InputError) as info:
        check_wear_block(phi, w)
    assert info.value.input_name == name
    assert f"sample {sample}" in str(info.value)
    acc = WearAccumulator()
    acc.add("1L", [0.0, 0.05], [1e-9, 1e-9])
    before = acc.sum_m("1L")
    with pytest.raises(InputError):
        acc.add("1L", np.asarray(phi) + 1.0, w)
    np.testing.assert_array_equal(acc.sum_m("1L"), before)  # a rejected block changes nothing
    assert acc.blocks("1L") == 1


def test_bad_arguments() -> None:
    with pytest.raises(InputError):
        accumulate_wear([0.0, 1.0], [1e-9, 1e-9], n_grid=0)
    with pytest.raises(InputError):
        WearAccumulator(revolutions_per_iteration=0)
    with pytest.raises(InputError):
        WearAccumulator().average("nobody")
