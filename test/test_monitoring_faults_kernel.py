"""The block statistics kernel of the fault detection (faults._block_statistics, D27).

Independent reference: the numpy statistics the detector computed before the kernel (row
maxima and minima, counts at the extremes, the longest run of identical samples from the runs
of ``np.diff(x) == 0``, samples at the range, the median and maximum of the second
difference's magnitude), on random rows with the features planted: flat tops, held values,
a constant row, exact zeros, spikes, and rows of 1 and 2 samples.
"""

from __future__ import annotations

import numpy as np
import pytest

from polywear_ros.programs.monitoring.faults import _block_statistics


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
