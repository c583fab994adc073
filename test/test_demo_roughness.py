"""Rail roughness in the demo-bag generator (issue 12 item 1; docs/decisions.md D38).

Independent numbers: the band limit is 4 integration steps per period at the top speed,
computed here by hand; the contact-filtered roughness must raise the axle-box response in the
P2 range and above, where the smooth track (1-50 m, at most 19.4 Hz at 70 km/h) excites nothing
but the wheels' OOR.
"""

from __future__ import annotations

import math
from dataclasses import replace
from typing import Any

import numpy as np
import pytest
from conftest import ROOT

from polywear_ros.core.errors import ConfigError
from polywear_ros.physics.excitation.track import track_irregularity
from polywear_ros.programs.studies.demo_data import (
    DemoBagConfig,
    load_demo_bag_config,
    rough_track,
    simulate_channels,
    wheel_profiles,
)

CONFIG = ROOT / "config" / "demo.yaml"


def _smooth(cfg: DemoBagConfig) -> Any:
    return track_irregularity(cfg.track_spectrum, 60.0, 0.01, seed=cfg.track_seed)


@pytest.mark.parametrize(("speed_kmh", "last_band"), [(70.0, 20), (120.0, 18)])
def test_bands_are_limited_to_what_the_step_resolves(speed_kmh: float, last_band: int) -> None:
    cfg = replace(load_demo_bag_config(CONFIG), rail_roughness="iso3095", speed_kmh=speed_kmh)
    shortest = 4 * speed_kmh / 3.6 * 1e-4  # 4 steps of 1e-4 s per period
    _, spec = rough_track(cfg, _smooth(cfg))
    assert spec is not None
    assert spec.band_index[0] == 4
    assert spec.band_index[-1] == last_band
    # 70 km/h: 7.8 mm, below the configured 0.01 m (band 20); 120 km/h: 13.3 mm, band 18
    # (15.8 mm) is the last centre above it
    assert 10 ** (-last_band / 10) >= shortest * 0.99
    if last_band < 20:
        assert shortest * 0.99 > 10 ** (-(last_band + 1) / 10)


def test_default_config_has_no_roughness() -> None:
    cfg = load_demo_bag_config(CONFIG)
    smooth = _smooth(cfg)
    track, spec = rough_track(cfg, smooth)
    assert spec is None
    assert track is smooth


def test_bad_roughness_file_is_a_config_error(tmp_path: Any) -> None:
    cfg = replace(
        load_demo_bag_config(CONFIG),
        rail_roughness="csv_bands",
        rail_roughness_csv=str(tmp_path / "missing.csv"),
    )
    with pytest.raises(ConfigError, match=r"missing\.csv"):
        rough_track(cfg, _smooth(cfg))


def _band_rms(x: np.ndarray, fs: float, lo: float, hi: float) -> float:
    spec = np.fft.rfft(x - x.mean())
    f = np.fft.rfftfreq(x.size, 1.0 / fs)
    keep = (f >= lo) & (f < hi)
    return math.sqrt(2.0 * float(np.sum(np.abs(spec[keep]) ** 2)) / x.size**2)


def test_roughness_excites_the_axle_boxes_above_20_hz() -> None:
    from polywear_ros.physics.dynamics import load_model

    base = replace(
        load_demo_bag_config(CONFIG),
        duration_s=1.0,
        polygon_runout_m=0.0,
        track_length_m=60.0,
        start_distance_m=20.0,
    )
    model = load_model(ROOT / base.model_config)
    profiles = wheel_profiles(base, tuple(model.wheel_ids))
    smooth = simulate_channels(base, model, profiles, progress=False)
    rough = simulate_channels(
        replace(base, rail_roughness="iso3095", rail_roughness_offset_db=5.0),
        model,
        profiles,
        progress=False,
    )
    assert not rough.contact_lost
    fs = base.simulation_rate_hz
    # skip the first 0.2 s (start transient); the first axle box's left channel. Below 100 Hz
    # the smooth run already carries the sleeper passing (32 Hz and its harmonics) and the
    # healthy wheels' OOR; 100-2000 Hz it has almost nothing (0.05 m/s^2 RMS against 3-5 m/s^2
    # with roughness at 0-5 dB over the limit)
    cut = int(0.2 * fs)
    for lo, hi in ((100.0, 1000.0), (1000.0, 2000.0)):
        a = _band_rms(smooth.data[0, cut:], fs, lo, hi)
        b = _band_rms(rough.data[0, cut:], fs, lo, hi)
        assert b > 5.0 * a, (lo, hi, a, b)
    # left and right rails are independent: the two axle boxes of axle 1 differ above 100 Hz
    left, right = rough.data[0, cut:], rough.data[1, cut:]
    assert abs(np.corrcoef(left, right)[0, 1]) < 0.8
