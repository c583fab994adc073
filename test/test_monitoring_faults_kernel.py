"""The kernels of the fault detection (faults._block_statistics, _peer_ratio, D27).

Independent references: the numpy statistics the detector computed before the kernels (row
maxima and minima, counts at the extremes, the longest run of identical samples from the runs
of ``np.diff(x) == 0``, samples at the range, the median and maximum of the second
difference's magnitude), on random rows with the features planted: flat tops, held values,
a constant row, exact zeros, spikes, and rows of 1 and 2 samples; and the numpy
leave-one-out peer median (``argsort``/``take_along_axis``, ``np.median``) on random spectra
with ties, zero bins (0 / 0) and a dead row, odd and even row and bin counts.
"""

from __future__ import annotations

import numpy as np
import pytest

from polywear_ros.programs.monitoring.faults import _block_statistics, _peer_ratio


def _reference(x: np.ndarray, tol_rel: float, min_run: int, level: float) -> tuple:
    n_rows, n = x.shape
    hi, lo = x.max(axis=1), x.min(axis=1)
    tol = tol_rel * np.maximum(np.abs(hi), np.abs(lo))
    n_hi = np.sum(x >= (hi - tol)[:, None], axis=1)
    n_lo = np.sum(x <= (lo + tol)[:, None], axis=1)
    run_len = np.ones(n_rows, dtype=np.int64)
    run_val = x[:, 0].copy()
    if n >= 2:
        same = np.diff(x, axis=1) == 0.0
        for i in np.flatnonzero(same.sum(axis=1) >= min_run - 1):
            edges = np.flatnonzero(np.diff(np.concatenate(([0], same[i].astype(np.int8), [0]))))
            starts, stops = edges[::2], edges[1::2]
            k = int(np.argmax(stops - starts))
            run_len[i] = int(stops[k] - starts[k]) + 1
            run_val[i] = x[i, starts[k]]
    in_range = np.sum(np.abs(x) >= level, axis=1) if level > 0.0 else np.zeros(n_rows, int)
    mad = np.full(n_rows, np.nan)
    dev_max = np.full(n_rows, np.nan)
    if n >= 3:
        dev = np.abs(x[:, :-2] - 2.0 * x[:, 1:-1] + x[:, 2:])
        mad, dev_max = np.median(dev, axis=1), dev.max(axis=1)
    return hi, lo, n_hi, n_lo, run_len, run_val, in_range, mad, dev_max


def _rows(n: int) -> np.ndarray:
    rng = np.random.default_rng(n)
    x = rng.standard_normal((7, n)).astype(np.float32).astype(np.float64)  # float32 data
    if n >= 40:
        x[1, 10:16] = x[1].max() + 1.0  # a flat top
        x[2, 5:20] = x[2, 4]  # a held value, and a shorter run later
        x[2, 30:34] = x[2, 29]
        x[3] = 0.37  # frozen
        x[4] = 0.0  # dropout
        x[5, [7, 21]] += 40.0  # spikes
        x[6, 3:9] = -3.5  # a run at the minimum, the same length as another
        x[6, 20:26] = 1.25
    return x


@pytest.mark.parametrize("n", [1, 2, 3, 40, 500])
@pytest.mark.parametrize("level", [0.0, 2.0])
def test_kernel_matches_numpy(n: int, level: float) -> None:
    x = _rows(n)
    got = _block_statistics(x, 1e-6, 10, level)
    ref = _reference(x, 1e-6, 10, level)
    for name, a, b in zip(
        ("hi", "lo", "n_hi", "n_lo", "run_len", "run_val", "in_range", "mad", "dev_max"),
        got,
        ref,
        strict=True,
    ):
        np.testing.assert_array_equal(a, b, err_msg=name)


def _reference_peer_ratio(power: np.ndarray, rows: np.ndarray, min_peers: int) -> np.ndarray:
    out = np.full(power.shape[0], np.nan)
    m = rows.size
    if power.shape[1] < 3 or m < min_peers + 1:
        return out
    own = power[rows]
    order = np.argsort(own, axis=0)
    ranked = np.take_along_axis(own, order, axis=0)
    rank = np.empty_like(order)
    np.put_along_axis(rank, order, np.arange(m)[:, None], axis=0)
    lo_j, hi_j = (m - 2) // 2, (m - 1) // 2
    lo = np.where(lo_j < rank, lo_j, lo_j + 1)
    hi = np.where(hi_j < rank, hi_j, hi_j + 1)
    peers = 0.5 * (np.take_along_axis(ranked, lo, axis=0) + np.take_along_axis(ranked, hi, axis=0))
    with np.errstate(divide="ignore", invalid="ignore"):
        r = np.median(own / peers, axis=1)
    out[rows] = np.where(np.isfinite(r), np.sqrt(np.abs(r)), np.nan)
    return out


@pytest.mark.parametrize(("n_rows", "n_bins"), [(26, 40), (25, 6), (8, 7), (4, 3), (3, 40)])
def test_peer_ratio_matches_numpy(n_rows: int, n_bins: int) -> None:
    rng = np.random.default_rng(n_rows * 100 + n_bins)
    power = rng.lognormal(0.0, 1.0, (n_rows, n_bins))
    power[1] = power[0]  # ties
    if n_rows > 4:
        power[:, 1] = 0.0  # 0 / 0 in one bin: NaN medians
        power[2] *= 1e-4  # a dead row
    rows = np.arange(n_rows) if n_rows < 8 else np.delete(np.arange(n_rows), [3, 5])
    got = _peer_ratio(power, rows, 3)
    ref = _reference_peer_ratio(power, rows, 3)
    np.testing.assert_array_equal(got, ref)
    if n_rows > 4:
        assert np.isnan(got[rows]).all()  # every row has the 0 / 0 bin
        power[:, 1] = 1.0
        np.testing.assert_array_equal(
            _peer_ratio(power, rows, 3), _reference_peer_ratio(power, rows, 3)
        )
        assert _peer_ratio(power, rows, 3)[2] < 0.05  # the dead row reads dead
