"""The warm-started rotation search and its guard (programs/monitoring/rotation.py, D27 round 2).

Independent references: synthetic axle-box-like signals built here (sinusoids at known wheel
orders of a known rate scale, a sleeper-like line, white noise), not by the project's models:
the warm path must find the known rate (and agree with the full search within its 1-sigma),
a deliberately wrong start must end in the full search's result, and the schedule of full
searches is counted against its definition (every N-th window, a speed change, a gap).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.rotation import (
    RotationMemory,
    RotationSearch,
    _comb_peak,
    warm_start,
)

FS = 2000.0
R_NOM = 0.625
SPEED = 20.0


def _signal(k: float, orders: dict[int, float], seed: int, duration_s: float = 6.0):
    """Two channels of wheel orders at the rate k V / r_nom, a sleeper line and noise."""
    rng = np.random.default_rng(seed)
    t = np.arange(0.0, duration_s, 1.0 / FS)
    prior = SPEED * t / R_NOM  # a speed signal off by 1/k of the wheel's rate
    theta = k * prior
    x = 0.05 * rng.standard_normal(t.size)
    for o, a in orders.items():
        x += a * np.sin(o * theta + rng.uniform(0.0, 2.0 * np.pi))
    x += 1.5 * np.sin(2.0 * np.pi * SPEED * t / 0.6 + rng.uniform(0.0, 2.0 * np.pi))
    return np.vstack([x, 0.8 * x + 0.05 * rng.standard_normal(t.size)]), prior


def _window(acc: np.ndarray, prior: np.ndarray, first_s: float, length_s: float = 4.0):
    sl = slice(round(first_s * FS), round((first_s + length_s) * FS))
    search = RotationSearch(acc[:, sl], prior[sl])
    track = search.track_speed(R_NOM, 0.6)
    return search, (track.line_order,) if track.found else ()


HEALTHY = {o: 0.05 / o for o in range(3, 36)}


def _numpy_comb_peak(whitened, ks, max_order, per, lines):  # the comb as it was, plain numpy
    orders = np.arange(1, max_order + 1, dtype=np.float64)
    nu = ks[:, None] * orders[None, :]
    notched = np.zeros(nu.shape, dtype=bool)
    for line in lines:
        h = np.maximum(np.rint(nu / line), 1.0)
        notched |= np.abs(nu - h * line) <= 0.15
    j = nu * per
    lo = np.clip(np.floor(j).astype(np.int64), 0, whitened.size - 1)
    hi = np.clip(lo + 1, 0, whitened.size - 1)
    vals = np.where(notched, 1.0, np.maximum(whitened[lo], whitened[hi]))
    return int(np.argmax(np.log1p(vals).sum(axis=1)))


@pytest.mark.parametrize("seed", range(4))
def test_comb_kernel_matches_numpy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    per, max_order = 64, int(rng.integers(5, 46))
    whitened = rng.exponential(1.0, per * (max_order + 4)) ** 3
    whitened[rng.integers(0, whitened.size, 40)] = 1.0  # ties with the notched value
    step = 0.5 / (per * max_order)
    for lines in ((), (6.55,), (6.55, 13.1)):
        for ks in (np.arange(0.93, 1.07 + step / 2, step), np.ones(5)):  # np.ones: all tied
            got = _comb_peak(
                np.log1p(whitened), ks, max_order, per, np.array(lines), math.log1p(1.0)
            )
            assert got == _numpy_comb_peak(whitened, ks, max_order, per, lines)


@pytest.mark.parametrize("k", [0.958, 1.0, 1.027])  # radius -4 %..+1 %, speed bias
def test_the_warm_path_finds_the_full_searchs_rate(k: float) -> None:
    acc, prior = _signal(k, HEALTHY | {19: 0.8, 18: 0.3, 20: 0.35}, seed=3)
    first, lines = _window(acc, prior, 0.0)
    lock = first.axle([0, 1], track_lines=lines)
    assert lock.locked
    assert not lock.warm_started
    # the next window, half a window on (as the monitor's hop)
    search, lines = _window(acc, prior, 2.0)
    full = search.axle([0, 1], track_lines=lines)
    warm = search.axle([0, 1], track_lines=lines, start=(lock.rate_scale, lock.orders_used))
    assert full.locked
    assert warm.locked
    assert warm.warm_started
    assert not full.warm_started
    assert abs(warm.rate_scale - k) < 5.0 * warm.rate_scale_std + 2e-6  # the known rate
    assert abs(warm.rate_scale - full.rate_scale) < full.rate_scale_std
    # the radius r_nom / k (what the monitor reports) within its 1-sigma of the full search's
    r_warm, r_full = R_NOM / warm.rate_scale, R_NOM / full.rate_scale
    assert abs(r_warm - r_full) < r_full * full.rate_scale_std / full.rate_scale


def test_a_start_on_absent_orders_falls_back_to_the_full_search() -> None:
    acc, prior = _signal(1.012, {o: math.exp(-abs(o - 21) / 1.5) for o in range(17, 26)}, seed=5)
    search, lines = _window(acc, prior, 0.0)
    full = search.axle([0, 1], track_lines=lines)
    assert full.locked
    assert min(full.orders_used) >= 15
    wrong = search.axle([0, 1], track_lines=lines, start=(1.012, (4, 6, 9)))  # not in the signal
    assert wrong.locked
    assert not wrong.warm_started
    assert wrong.rate_scale == full.rate_scale
    assert wrong.orders_used == full.orders_used


def test_a_start_on_the_neighbouring_comb_falls_back_to_the_full_search() -> None:
    # the classic wrong comb: k O / (O + 1) with every order read one higher
    k = 1.0
    acc, prior = _signal(k, HEALTHY | {19: 0.8, 18: 0.3, 20: 0.35}, seed=7)
    search, lines = _window(acc, prior, 0.0)
    full = search.axle([0, 1], track_lines=lines)
    assert full.locked
    shifted = tuple(o + 1 for o in full.orders_used)
    wrong = search.axle([0, 1], track_lines=lines, start=(k * 19.0 / 20.0, shifted))
    assert wrong.locked
    assert not wrong.warm_started
    assert wrong.rate_scale == full.rate_scale
    assert abs(wrong.rate_scale - k) < 5.0 * wrong.rate_scale_std + 2e-6


def test_a_start_off_the_main_lobe_falls_back() -> None:
    # the right orders, the rate 1 % off: outside the highest order's main lobe of the start
    acc, prior = _signal(1.0, HEALTHY | {19: 0.8, 18: 0.3, 20: 0.35}, seed=11)
    search, lines = _window(acc, prior, 0.0)
    full = search.axle([0, 1], track_lines=lines)
    wrong = search.axle([0, 1], track_lines=lines, start=(1.01, full.orders_used))
    assert not wrong.warm_started
    assert wrong.rate_scale == full.rate_scale


def _memory(warm: int, t0: float = 10.0, speed: float = SPEED) -> RotationMemory:
    return RotationMemory(1.003, (18, 19, 20), t0, warm, speed)


def test_every_nth_window_is_searched_in_full() -> None:
    # a run of windows 1.6 s apart, 3.2 s long: count the full searches the schedule asks for
    every = 4
    last: RotationMemory | None = None
    full = []
    for n in range(12):
        t0 = 1.6 * n
        start = warm_start(last, t0, 3.2, SPEED, full_search_every=every, speed_change=0.005)
        full.append(start is None)
        last = RotationMemory(1.003, (18, 19), t0, 0 if start is None else last.warm_windows + 1,
                              SPEED)  # fmt: skip
    assert full == [n % every == 0 for n in range(12)]
    for n in range(5):
        assert (
            warm_start(_memory(n), 11.0, 3.2, SPEED, full_search_every=1, speed_change=0.005)
            is None
        )


def test_a_speed_change_or_a_gap_asks_for_the_full_search() -> None:
    kw = {"full_search_every": 4, "speed_change": 0.005}
    assert warm_start(_memory(0), 11.6, 3.2, SPEED, **kw) == (1.003, (18, 19, 20))
    assert warm_start(_memory(0), 11.6, 3.2, SPEED * 1.004, **kw) is not None
    assert warm_start(_memory(0), 11.6, 3.2, SPEED * 1.006, **kw) is None
    assert warm_start(_memory(0), 11.6, 3.2, SPEED * 0.994, **kw) is None
    assert warm_start(_memory(0), 13.3, 3.2, SPEED, **kw) is None  # no overlap
    assert warm_start(_memory(0), 9.0, 3.2, SPEED, **kw) is None  # an older window
    assert warm_start(None, 11.6, 3.2, SPEED, **kw) is None
    assert warm_start(RotationMemory(1.0, (), 10.0, 0, SPEED), 11.6, 3.2, SPEED, **kw) is None


def test_bad_schedule_settings_name_themselves() -> None:
    with pytest.raises(InputError, match="full_search_every"):
        warm_start(_memory(0), 11.0, 3.2, SPEED, full_search_every=0, speed_change=0.005)
    with pytest.raises(InputError, match="speed_change"):
        warm_start(_memory(0), 11.0, 3.2, SPEED, full_search_every=4, speed_change=0.0)
