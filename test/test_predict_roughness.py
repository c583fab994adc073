"""Rail roughness in the prediction program's track (issue 12 item 1; docs/decisions.md D38)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT

from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation import roughness as rg
from polywear_ros.physics.excitation.samples import iteration_seed
from polywear_ros.programs.prediction.config import load_predict_config
from polywear_ros.programs.prediction.plans import (
    TrackSpec,
    build_track,
    iteration_plans,
    track_from_mapping,
)


def test_perfect_track_stays_none_without_roughness() -> None:
    assert build_track(TrackSpec(), 50.0, 0) is None


def test_roughness_on_a_perfect_track_is_the_library_roughness() -> None:
    spec = TrackSpec(rail_roughness="iso3095", rail_roughness_offset_db=4.0)
    track = build_track(spec, 30.0, 2)
    rails = rg.rail_roughness(
        rg.iso3095_spectrum(4.0),
        (track.distance_m.size - 1) * 0.001 + 1e-12,
        0.001,
        rg.derive_seed(iteration_seed(0, 2), "rail_roughness"),
        contact_semi_length_m=0.0086,
        periodic=False,
    )
    np.testing.assert_allclose(track.vertical_left_m, rails.left_m, atol=1e-15)
    np.testing.assert_allclose(track.vertical_right_m, rails.right_m, atol=1e-15)
    other = build_track(spec, 30.0, 3)
    assert abs(np.corrcoef(track.vertical_left_m, other.vertical_left_m)[0, 1]) < 0.2


def test_random_track_keeps_its_long_wave_part() -> None:
    smooth = build_track(TrackSpec(kind="random"), 60.0, 0)
    rough = build_track(TrackSpec(kind="random", rail_roughness="iso3095"), 60.0, 0)
    # the long-wave grid (1 m / 8 = 0.125 m) is a multiple of 1 mm: the same sample
    assert smooth.spacing_m == pytest.approx(0.125)
    step = 125
    n = smooth.distance_m.size
    diff = rough.vertical_left_m[::step][:n] - smooth.vertical_left_m
    # what is left is the roughness: ~17 um RMS at the ISO limit (sum of the bands), filtered
    assert 5e-6 < np.std(diff) < 30e-6


def test_band_limit_follows_speed_and_step() -> None:
    spec = TrackSpec(rail_roughness="iso3095")
    fast = build_track(spec, 30.0, 0, speed_mps=200 / 3.6, dt_s=1e-4)  # 22 mm: bands to 0.025
    slow = build_track(spec, 30.0, 0, speed_mps=70 / 3.6, dt_s=1e-4)
    lv_fast = rg.profile_band_levels(fast.vertical_left_m, 0.001, window="none")
    lv_slow = rg.profile_band_levels(slow.vertical_left_m, 0.001, window="none")
    f = dict(zip(lv_fast.band_index, lv_fast.level_db, strict=True))
    s = dict(zip(lv_slow.band_index, lv_slow.level_db, strict=True))
    assert s[17] > -30.0  # the 0.02 m band is there at 70 km/h
    assert 17 not in f or f[17] < s[17] - 20.0  # and left out at 200 km/h


def test_plan_key_without_roughness_is_the_old_key() -> None:
    plan = iteration_plans(19.44, 1.0, TrackSpec(kind="random"), 1)[0]
    assert "rail_roughness" not in plan.key()
    assert "contact_semi_length_m" not in plan.key()
    rough = iteration_plans(19.44, 1.0, TrackSpec(rail_roughness="iso3095"), 1)[0]
    assert '"rail_roughness": "iso3095"' in rough.key()


def test_track_mapping_and_config_file() -> None:
    spec = track_from_mapping(
        {"kind": "none", "rail_roughness": "iso3095", "rail_roughness_band_m": [0.02, 0.25]},
        "track",
    )
    assert spec.rail_roughness_band_m == (0.02, 0.25)
    with pytest.raises(InputError, match="rail_roughness"):
        TrackSpec(rail_roughness="iso")
    cfg = load_predict_config(ROOT / "config" / "predict_table3_1.yaml")
    track = cfg.track
    assert isinstance(track, TrackSpec)
    assert track.rail_roughness == "none"


def test_csv_bands_source(tmp_path: Path) -> None:
    path = rg.write_band_levels_csv(tmp_path / "b.csv", rg.iso3095_spectrum(0.0, (0.02, 0.2)))
    spec = TrackSpec(rail_roughness="csv_bands", rail_roughness_csv=str(path))
    track = build_track(spec, 20.0, 0)
    lv = rg.profile_band_levels(
        track.vertical_left_m, 0.001, window="none", band_range_m=(0.05, 0.2)
    )
    filt = rg.contact_filter_transfer(lv.centre_wavelength_m, 0.0086)
    expected = np.asarray(rg.iso3095_spectrum(0.0, (0.05, 0.2)).level_db) + 20 * np.log10(filt)
    np.testing.assert_allclose(lv.level_db, expected, atol=0.5)
