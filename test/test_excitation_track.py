"""Four-rail track irregularity and measured CSV import."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
from scipy.integrate import quad

from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation import (
    derive_seed,
    irregularity,
    load_irregularity_csv,
    psd_si,
    track_from_profiles,
    track_irregularity,
)


def band_var(spectrum: str, channel: str, band: tuple[float, float] = (1.0, 50.0)) -> float:
    f1, f2 = 1 / band[1], 1 / band[0]
    return quad(lambda f: float(psd_si(spectrum, channel, f)), f1, f2, limit=400)[0]


def test_fra_track_combines_channels_with_derived_seeds() -> None:
    tr = track_irregularity("fra5", 2000.0, 0.25, seed=7)
    parts = {
        c: np.asarray(irregularity("fra5", c, 2000.0, 0.25, derive_seed(7, c)).value_m)
        for c in ("vertical", "cross_level", "alignment", "gauge")
    }
    np.testing.assert_allclose(tr.vertical_left_m, parts["vertical"] + parts["cross_level"] / 2)
    np.testing.assert_allclose(tr.vertical_right_m, parts["vertical"] - parts["cross_level"] / 2)
    np.testing.assert_allclose(tr.lateral_left_m, parts["alignment"] + parts["gauge"] / 2)
    np.testing.assert_allclose(tr.lateral_right_m, parts["alignment"] - parts["gauge"] / 2)
    np.testing.assert_allclose(tr.vertical_m, parts["vertical"], atol=1e-15)
    np.testing.assert_allclose(tr.cross_level_m, parts["cross_level"], atol=1e-15)
    np.testing.assert_allclose(tr.alignment_m, parts["alignment"], atol=1e-15)
    np.testing.assert_allclose(tr.gauge_m, parts["gauge"], atol=1e-15)
    # channels are uncorrelated with each other
    r = np.corrcoef(np.vstack(list(parts.values())))
    assert np.max(np.abs(r - np.eye(4))) < 0.2
    assert tr.spacing_m == 0.25
    assert tr.distance_m.size == tr.vertical_left_m.size == 8001


def test_only_vertical_case_of_seed_3_3_7() -> None:
    tr = track_irregularity("fra5", 500.0, 0.25, seed=1, include=("vertical",))
    np.testing.assert_array_equal(tr.vertical_left_m, tr.vertical_right_m)
    assert not np.any(tr.lateral_left_m)
    assert not np.any(tr.lateral_right_m)
    assert tr.include == ("vertical",)


def test_track_reproducible_and_new_seed_uncorrelated() -> None:
    a = track_irregularity("german_high", 20_000.0, 0.25, seed=3)
    b = track_irregularity("german_high", 20_000.0, 0.25, seed=3)
    c = track_irregularity("german_high", 20_000.0, 0.25, seed=4)
    np.testing.assert_array_equal(a.lateral_right_m, b.lateral_right_m)
    assert abs(np.corrcoef(a.vertical_left_m, c.vertical_left_m)[0, 1]) < 0.05


def test_china_track_honours_rail_and_cross_level_spectra() -> None:
    """Left rail exact; right rail and cross-level in expectation (average over seeds)."""
    var_l, var_r, var_c = [], [], []
    for seed in range(6):
        tr = track_irregularity("china_trunk", 10_000.0, 0.25, seed=seed)
        var_l.append(np.var(tr.vertical_left_m))
        var_r.append(np.var(tr.vertical_right_m))
        var_c.append(np.var(tr.cross_level_m))
        assert np.var(tr.lateral_left_m) == pytest.approx(
            band_var("china_trunk", "alignment_left"), rel=0.03
        )
    assert np.mean(var_l) == pytest.approx(band_var("china_trunk", "vertical_left"), rel=0.03)
    assert np.mean(var_r) == pytest.approx(band_var("china_trunk", "vertical_right"), rel=0.03)
    assert np.mean(var_c) == pytest.approx(band_var("china_trunk", "cross_level"), rel=0.03)
    # without the cross-level the rails are independent: cross-level = sum of the rails
    tr = track_irregularity("china_trunk", 10_000.0, 0.25, seed=0, include=("vertical",))
    indep = band_var("china_trunk", "vertical_left") + band_var("china_trunk", "vertical_right")
    assert np.var(tr.cross_level_m) == pytest.approx(indep, rel=0.15)


def test_track_errors() -> None:
    with pytest.raises(InputError, match="no gauge"):
        track_irregularity("china_trunk", 100.0, 0.25, seed=0, include=("gauge",))
    with pytest.raises(InputError, match="vertical"):
        track_irregularity("fra5", 100.0, 0.25, seed=0, include=("rolling",))
    with pytest.raises(InputError, match="german_low"):
        track_irregularity("fra9", 100.0, 0.25, seed=0)


def test_track_interpolation_and_from_profiles() -> None:
    x = np.arange(5) * 0.5
    tr = track_from_profiles(x, vertical_left_m=x * 1e-3, lateral_right_m=-x * 1e-3)
    zl, zr, yl, yr = tr.at([0.25, 1.75])
    np.testing.assert_allclose(zl, [0.25e-3, 1.75e-3])
    np.testing.assert_allclose(yr, [-0.25e-3, -1.75e-3])
    assert not np.any(zr)
    assert not np.any(yl)
    with pytest.raises(InputError):
        track_from_profiles(np.array([0.0, 0.5, 0.7]))
    with pytest.raises(InputError):
        track_from_profiles(x, vertical_left_m=np.ones(3))


# --- CSV ------------------------------------------------------------------------------------------


def write(tmp_path: Path, text: str) -> Path:
    p = tmp_path / "irr.csv"
    p.write_text(text, encoding="utf-8")
    return p


def test_csv_resampled_uniform(tmp_path: Path) -> None:
    p = write(
        tmp_path,
        "# measured\ndistance_m,vertical_left_m,vertical_right_m\n"
        "0.0,0.0,0.001\n0.3,0.003,0.001\n1.0,0.010,0.001\n",
    )
    m = load_irregularity_csv(p, spacing_m=0.1)
    np.testing.assert_allclose(m.distance_m, np.arange(11) * 0.1, atol=1e-12)
    np.testing.assert_allclose(m.values_m["vertical_left_m"], np.arange(11) * 1e-3, atol=1e-12)
    np.testing.assert_allclose(m.values_m["vertical_right_m"], 1e-3)
    assert m.spacing_m == 0.1
    mm = load_irregularity_csv(
        write(tmp_path, "x,z\n0,1.5\n1,2.5\n2,3.5\n"), "x", ["z"], value_scale=1e-3
    )
    assert mm.spacing_m == 1.0
    np.testing.assert_allclose(mm.values_m["z"], [1.5e-3, 2.5e-3, 3.5e-3])


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("distance_m,z\n0,0.001\n1,nan\n2,0.0\n", "line 3"),
        ("distance_m,z\n0,0.001\n1,\n2,0.0\n", "empty"),
        ("distance_m,z\n0,0.001\n1,abc\n2,0.0\n", "a number"),
        ("distance_m,z\n0,0.001\n2,0.0\n1,0.0\n", "strictly increasing"),
        ("distance_m,z\n0,0.001\n0,0.0\n1,0.0\n", "strictly increasing"),
        ("dist,z\n0,0.001\n1,0.0\n", "columns present"),
        ("distance_m,z\n0,1.2\n1,3.0\n", "wrong unit"),
        ("distance_m,z\n0,0.001\n", "at least 2"),
        ("# only a comment\n", "header"),
    ],
)
def test_csv_errors(tmp_path: Path, text: str, match: str) -> None:
    with pytest.raises(InputError, match=match):
        load_irregularity_csv(write(tmp_path, text))


def test_csv_missing_value_column_and_file(tmp_path: Path) -> None:
    p = write(tmp_path, "distance_m,z\n0,0.001\n1,0.0\n")
    with pytest.raises(InputError, match="vertical_left_m"):
        load_irregularity_csv(p, value_columns=["vertical_left_m"])
    with pytest.raises(InputError, match="readable"):
        load_irregularity_csv(tmp_path / "missing.csv")
