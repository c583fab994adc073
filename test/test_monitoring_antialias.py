"""The anti-alias filter kernel of the angle resampling (estimate._sosfiltfilt_kernel, D27).

Independent reference: ``scipy.signal.sosfiltfilt`` (what the resampling called before), on
random signals of one and of many channels, leading axes, cut-offs from a low to a high order,
and a signal no longer than the filter's pad (which scipy itself handles).
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.signal as sps

from polywear_ros.programs.monitoring.estimate import (
    _antialias_filter,
    _antialias_sos,
    angle_domain_resample,
)


@pytest.mark.parametrize(
    ("shape", "wn"),
    [((1, 5000), 0.101), ((26, 16_500), 0.2026), ((3, 2, 3001), 0.05), ((4, 700), 0.9)],
)
def test_kernel_is_scipy_sosfiltfilt(shape: tuple[int, ...], wn: float) -> None:
    rng = np.random.default_rng(len(shape) * 7 + shape[-1])
    x = rng.standard_normal(shape) + np.linspace(-3.0, 5.0, shape[-1])  # a trend: the pad matters
    got = _antialias_filter(x, wn)
    ref = sps.sosfiltfilt(_antialias_sos(wn), x, axis=-1)
    assert got.shape == x.shape
    np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-12 * float(np.abs(ref).max()))


def test_short_signal_goes_to_scipy() -> None:
    x = np.random.default_rng(5).standard_normal((2, 54))  # 8th order: a pad of 27 samples
    with pytest.raises(ValueError, match="padlen"):
        _antialias_filter(x[:, :27], 0.3)
    np.testing.assert_allclose(
        _antialias_filter(x, 0.3), sps.sosfiltfilt(_antialias_sos(0.3), x, axis=-1), rtol=1e-12
    )


def test_resampling_still_removes_what_aliases() -> None:
    # order 7 kept, order 150 (above the grid's Nyquist order 64 of M = 128) removed
    phi = np.cumsum(np.full(20_000, 0.004))
    x = np.sin(7.0 * phi) + np.sin(150.0 * phi)
    ang = angle_domain_resample(x, phi, 128)
    grid = 2.0 * np.pi * (np.ceil(phi[0] / (2.0 * np.pi)) + (np.arange(ang.size) + 0.5) / 128)
    np.testing.assert_allclose(ang, np.sin(7.0 * grid), atol=2e-3)
