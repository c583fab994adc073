"""Tests of monitoring.compare: RMS, base-10 one-third octave band levels, correlation."""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.compare import (
    band_levels_db,
    compare_acceleration,
    third_octave_bands_hz,
)

FS = 5000.0


def test_band_edges_base10() -> None:
    k, c, lo, hi = third_octave_bands_hz(5.0, 2500.0)
    assert k[0] == 8
    assert k[-1] == 33
    np.testing.assert_allclose(c, 10 ** (k / 10))
    np.testing.assert_allclose(hi[:-1], lo[1:])
    np.testing.assert_allclose(hi / lo, 10**0.1)
    assert lo[0] >= 5.0
    assert hi[-1] <= 2500.0
    # nominal 63, 80, 100 Hz bands are k = 18, 19, 20
    assert np.allclose(c[np.isin(k, [18, 19, 20])], [63.0957, 79.4328, 100.0], rtol=1e-5)


def test_identical_signals_correlate_one() -> None:
    rng = np.random.default_rng(0)
    x = rng.normal(0, 3.0, int(10 * FS)) + 5 * np.sin(2 * np.pi * 90 * np.arange(int(10 * FS)) / FS)
    res = compare_acceleration(x, x.copy(), FS, speed_mps=19.4, channel="axle1_left_z")
    assert res.correlation == pytest.approx(1.0, abs=1e-12)
    np.testing.assert_array_equal(res.measured_band_db, res.simulated_band_db)
    assert res.measured_rms_mps2 == res.simulated_rms_mps2
    assert res.level_difference_db == 0.0
    assert res.channel == "axle1_left_z"
    assert res.speed_mps == 19.4
    assert res.band_center_hz.shape == res.measured_band_db.shape


@pytest.mark.parametrize("freq", [95.0, 10**1.9, 400.0])  # clear of band edges (Hann leakage)
def test_sinusoid_in_the_right_band_with_the_right_level(freq: float) -> None:
    amp = 4.0
    t = np.arange(int(20 * FS)) / FS
    x = amp * np.sin(2 * np.pi * freq * t)
    res = compare_acceleration(x, 0.5 * x, FS)
    k_expected = round(10 * math.log10(freq))
    i = int(np.argmax(res.measured_band_db))
    assert res.band_index[i] == k_expected
    # mean square amp^2 / 2: 10 log10(8) = 9.03 dB re 1 m/s^2
    assert res.measured_band_db[i] == pytest.approx(10 * math.log10(amp**2 / 2), abs=0.05)
    assert res.simulated_band_db[i] == pytest.approx(res.measured_band_db[i] - 6.02, abs=0.01)
    assert res.measured_rms_mps2 == pytest.approx(amp / math.sqrt(2), rel=1e-4)
    assert res.simulated_rms_mps2 == pytest.approx(amp / math.sqrt(2) / 2, rel=1e-4)
    assert res.correlation == pytest.approx(1.0, abs=1e-9)
    assert res.level_difference_db == pytest.approx(-6.02, abs=0.01)


def test_band_energy_adds_up_to_mean_square() -> None:
    rng = np.random.default_rng(1)
    x = rng.normal(0, 2.0, int(20 * FS))  # white: 4 (m/s^2)^2 over 0..2500 Hz
    res = compare_acceleration(x, x, FS, f_min_hz=1.0)
    total = np.sum(10 ** (res.measured_band_db / 10))
    _, _, lo, hi = third_octave_bands_hz(1.0, 2500.0)
    assert total == pytest.approx(4.0 * (hi[-1] - lo[0]) / 2500.0, rel=0.03)


def test_band_levels_share_rule() -> None:
    f = np.arange(0, 11, dtype=float)
    p = np.ones_like(f)
    np.testing.assert_allclose(band_levels_db(f, p, [2.25], [4.75]), 10 * np.log10(2.5))


def test_different_rates_and_shape_mismatch() -> None:
    t1 = np.arange(int(10 * FS)) / FS
    t2 = np.arange(10 * 2000) / 2000
    a = np.sin(2 * np.pi * 80 * t1) + 0.3 * np.sin(2 * np.pi * 31.5 * t1)
    b = np.sin(2 * np.pi * 80 * t2) + 0.3 * np.sin(2 * np.pi * 31.5 * t2)
    res = compare_acceleration(a, b, FS, 2000.0)
    assert res.band_center_hz[-1] <= 1000.0
    assert res.correlation > 0.99


@pytest.mark.parametrize(
    ("args", "kwargs", "name"),
    [
        ((np.full(100, np.nan), np.zeros(100), FS), {}, "measured_mps2"),
        ((np.zeros(100), np.zeros(5), FS), {}, "simulated_mps2"),
        ((np.zeros(100), np.zeros(100), 0.0), {}, "measured_sample_rate_hz"),
        ((np.zeros(100), np.zeros(100), FS), {"f_max_hz": 4000.0}, "f_max_hz"),
    ],
)
def test_bad_input(args: tuple, kwargs: dict, name: str) -> None:
    with pytest.raises(InputError) as err:
        compare_acceleration(*args, **kwargs)
    assert err.value.input_name == name
