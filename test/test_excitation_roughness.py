"""Short-wave rail roughness (issue 12 item 1): spectra, synthesis, contact filter, CSV.

Independent numbers: the ISO 3095 table values as published in the project's reference, a
one-third octave analysis by a Butterworth band-pass filter bank (scipy.signal, a second
implementation that shares nothing with the synthesis' line powers), the Bessel closed form of
the contact filter against a direct quadrature of the pressure-weighted average, and the
analytic band level of a sine.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy import signal

from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation import roughness as rg
from polywear_ros.physics.excitation.samples import derive_seed
from polywear_ros.physics.excitation.track import track_irregularity

DX = 0.001


def filter_bank_levels(z: np.ndarray, dx: float, bands: tuple[int, ...]) -> np.ndarray:
    """One-third octave levels (dB re 1 um) by 6th-order Butterworth band-passes.

    The sample is periodic, so it is filtered three times over and the middle period kept
    (steady state, no start transient).
    """
    n = z.size
    tiled = np.concatenate([z, z, z])
    out = []
    for k in bands:
        lo, hi = 10.0 ** ((k - 0.5) / 10.0), 10.0 ** ((k + 0.5) / 10.0)
        sos = signal.butter(6, [lo, hi], btype="bandpass", fs=1.0 / dx, output="sos")
        y = signal.sosfilt(sos, tiled)[n : 2 * n]
        out.append(10.0 * math.log10(float(np.mean(y**2)) / 1e-12))
    return np.array(out)


def test_iso3095_spectrum_is_the_published_table_plus_offset() -> None:
    # reference table (ISO 3095:2013 limit, /work/shared/reference): 0.4 m 17.1 dB, 0.1 m 4.9 dB,
    # 0.05 m -1.1 dB, 0.01 m -8.0 dB
    spec = rg.iso3095_spectrum(4.0)
    by_wl = dict(zip(np.round(spec.centre_wavelength_m, 4), spec.level_db, strict=True))
    assert spec.band_index[0] == 4
    assert spec.band_index[-1] == 20
    assert by_wl[0.3981] == pytest.approx(17.1 + 4.0)
    assert by_wl[0.1] == pytest.approx(4.9 + 4.0)
    assert by_wl[0.0501] == pytest.approx(-1.1 + 4.0)
    assert by_wl[0.01] == pytest.approx(-8.0 + 4.0)
    with pytest.raises(InputError, match="wavelength_band_m"):
        rg.iso3095_spectrum(0.0, (0.01, 1.0))  # the table starts at 0.4 m


@pytest.mark.parametrize("offset_db", [0.0, 3.0, 6.5, 10.0])
@pytest.mark.parametrize("seed", [1, 22, 333])
def test_generated_rail_matches_requested_third_octave_levels(offset_db: float, seed: int) -> None:
    spec = rg.iso3095_spectrum(offset_db)
    rails = rg.rail_roughness(spec, 50.0, DX, seed)
    for z in (rails.left_m, rails.right_m):
        got = filter_bank_levels(np.asarray(z), DX, spec.band_index)
        err = got - np.asarray(spec.level_db)
        assert np.max(np.abs(err)) < 1.0, err  # issue 12: within 1 dB per band


def test_rails_are_independent_and_seeded() -> None:
    spec = rg.iso3095_spectrum(0.0)
    a = rg.rail_roughness(spec, 50.0, DX, 5)
    b = rg.rail_roughness(spec, 50.0, DX, 5)
    np.testing.assert_array_equal(a.left_m, b.left_m)
    # correlation of independent rails ~ 1 / sqrt(2 lines): on the 0.01-0.05 m bands (~3000
    # lines over 50 m) it is ~0.01, so 0.05 is 4 standard deviations
    short = spec.within((0.01, 0.05))
    a_s = rg.rail_roughness(short, 50.0, DX, 5)
    c_s = rg.rail_roughness(short, 50.0, DX, 6)
    assert abs(np.corrcoef(a_s.left_m, a_s.right_m)[0, 1]) < 0.05
    assert abs(np.corrcoef(a_s.left_m, c_s.left_m)[0, 1]) < 0.05
    # variance = sum of the band mean squares (Parseval; the sample holds every band)
    assert np.var(a.left_m) == pytest.approx(float(np.sum(spec.band_power_m2)), rel=1e-3)


def test_measured_band_levels_are_reproduced() -> None:
    # a measured-like spectrum, not ISO-shaped: falling 1.5 dB per band with a 4 dB
    # corrugation bump at 0.05 m (a sharper peak leaks into its neighbours through the filter
    # bank's skirts: about 6 % of the peak's power, 2 dB next to a 12 dB peak)
    bands = tuple(range(6, 19))
    levels = tuple(float(v) for v in 5.0 - 1.5 * np.arange(13) + 4.0 * (np.arange(13) == 7))
    spec = rg.RoughnessSpectrum(bands, levels, "test")
    rails = rg.rail_roughness(spec, 30.0, DX, 9)
    got = filter_bank_levels(np.asarray(rails.left_m), DX, bands)
    err = got - np.asarray(levels)
    assert np.max(np.abs(err)) < 1.0, err


def test_profile_band_levels_of_a_sine_is_analytic() -> None:
    amp = 10e-6
    x = np.arange(20000) * DX  # 20 m, 400 periods of 0.05 m
    z = amp * np.sin(2 * math.pi * x / 0.05)
    spec = rg.profile_band_levels(z, DX, window="none", band_range_m=(0.04, 0.063))
    expected = 20.0 * math.log10(amp / math.sqrt(2.0) / 1e-6)
    got = dict(zip(spec.band_index, spec.level_db, strict=True))
    assert got[13] == pytest.approx(expected, abs=1e-6)  # 0.05 m is band 13
    hann = rg.profile_band_levels(z, DX, band_range_m=(0.04, 0.063))
    assert dict(zip(hann.band_index, hann.level_db, strict=True))[13] == pytest.approx(
        expected, abs=0.05
    )


def _pressure_weighted_average(k: float, a: float) -> float:
    u = np.linspace(-1.0, 1.0, 200001)
    w = np.sqrt(1.0 - u * u)
    return float(np.trapezoid(w * np.cos(k * a * u), u) / np.trapezoid(w, u))


@pytest.mark.parametrize("wavelength_m", [0.2, 0.05, 0.02, 0.0141, 0.01])
def test_contact_filter_transfer_against_quadrature(wavelength_m: float) -> None:
    a = 0.0086
    expected = _pressure_weighted_average(2 * math.pi / wavelength_m, a)
    assert rg.contact_filter_transfer(wavelength_m, a) == pytest.approx(expected, abs=1e-6)


def test_contact_filter_zero_and_long_wave_limit() -> None:
    a = 0.0086
    first_zero = 2 * math.pi * a / 3.831705970207512  # J1's first zero
    assert abs(rg.contact_filter_transfer(first_zero, a)) < 1e-12
    assert rg.contact_filter_transfer(10.0, a) == pytest.approx(1.0, abs=1e-4)
    assert rg.contact_filter_transfer(0.01, 0.0) == 1.0


def test_contact_filter_on_a_profile_and_in_the_synthesis() -> None:
    a = 0.0086
    x = np.arange(10000) * DX
    for wl in (0.1, 0.02):
        z = np.sin(2 * math.pi * x / wl)
        y = rg.apply_contact_filter(z, DX, a, periodic=True)
        np.testing.assert_allclose(y, rg.contact_filter_transfer(wl, a) * z, atol=1e-9)
    spec = rg.iso3095_spectrum(0.0)
    raw = rg.rail_roughness(spec, 20.0, DX, 3)
    filt = rg.rail_roughness(spec, 20.0, DX, 3, contact_semi_length_m=a)
    np.testing.assert_allclose(
        filt.left_m, rg.apply_contact_filter(raw.left_m, DX, a, periodic=True), atol=1e-12
    )


def test_band_levels_csv_round_trip(tmp_path: Path) -> None:
    spec = rg.iso3095_spectrum(7.5)
    path = rg.write_band_levels_csv(tmp_path / "bands.csv", spec)
    back = rg.load_band_levels_csv(path)
    assert back.band_index == spec.band_index
    np.testing.assert_allclose(back.level_db, spec.level_db, atol=1e-12)
    # nominal wavelengths in cm, decreasing order: the same bands
    cm = tmp_path / "cm.csv"
    cm.write_text("wavelength_cm,level\n40,17.1\n31.5,15.0\n25,13.0\n", encoding="utf-8")
    got = rg.load_band_levels_csv(cm, wavelength_unit="cm")
    assert got.band_index == (4, 5, 6)
    assert got.level_db == (17.1, 15.0, 13.0)


def test_profile_csv_round_trip(tmp_path: Path) -> None:
    spec = rg.iso3095_spectrum(2.0, (0.02, 0.25))
    rails = rg.rail_roughness(spec, 10.0, DX, 4)
    path = rg.write_profile_csv(tmp_path / "profile.csv", rails.distance_m, rails.left_m)
    prof = rg.load_profile_csv(path)
    assert prof.spacing_m == pytest.approx(DX, rel=1e-9)
    np.testing.assert_allclose(prof.height_m, rails.left_m, atol=1e-15)
    back = rg.profile_band_levels(prof.height_m, prof.spacing_m, window="none")
    back = back.within((0.02, 0.25))
    assert back.band_index == spec.band_index
    np.testing.assert_allclose(back.level_db, spec.level_db, atol=0.05)
    # the source used by the nodes: csv_profile gives the same levels (+ offset)
    via = rg.roughness_spectrum(
        "csv_profile", csv_path=path, offset_db=1.0, wavelength_band_m=(0.02, 0.25)
    )
    assert via is not None
    hann = rg.profile_band_levels(prof.height_m, prof.spacing_m).within((0.02, 0.25))
    assert via.band_index == hann.band_index
    np.testing.assert_allclose(np.asarray(via.level_db) - 1.0, hann.level_db, atol=1e-12)


def test_profile_csv_direction_and_unit_checks(tmp_path: Path) -> None:
    x = np.arange(200) * DX
    z = 5e-6 * np.sin(2 * math.pi * x / 0.05) + 1e-6 * x
    path = rg.write_profile_csv(tmp_path / "p.csv", x, z)
    rev = rg.load_profile_csv(path, direction="against_travel")
    np.testing.assert_allclose(rev.height_m, z[::-1], atol=1e-15)
    with pytest.raises(InputError, match="value_unit"):
        rg.load_profile_csv(path, value_unit="m")  # um values read as m: RMS of metres
    bad = tmp_path / "bad.csv"
    rows = [f"{v!r},1.0" for v in x.tolist()]
    rows[50], rows[51] = rows[51], rows[50]
    bad.write_text("distance_m,height_um\n" + "\n".join(rows) + "\n", encoding="utf-8")
    with pytest.raises(InputError, match="monotonic"):
        rg.load_profile_csv(bad)
    nan = tmp_path / "nan.csv"
    nan.write_text("distance_m,height_um\n0,1\n0.001,nan\n", encoding="utf-8")
    with pytest.raises(InputError, match=r"nan\.csv:3"):
        rg.load_profile_csv(nan, min_points=2)


def test_band_csv_unit_checks(tmp_path: Path) -> None:
    cm = tmp_path / "cm.csv"
    cm.write_text("wavelength,level\n40,17.1\n31.5,15.0\n", encoding="utf-8")
    with pytest.raises(InputError, match="wavelength_unit"):
        rg.load_band_levels_csv(cm)  # cm read as m: 40 m
    odd = tmp_path / "odd.csv"
    odd.write_text("wavelength,level\n0.35,10\n", encoding="utf-8")
    with pytest.raises(InputError, match="band centre"):
        rg.load_band_levels_csv(odd)
    db_m = tmp_path / "dbm.csv"
    db_m.write_text("wavelength,level\n0.1,-115\n", encoding="utf-8")
    with pytest.raises(InputError, match="120 dB lower"):
        rg.load_band_levels_csv(db_m)
    rep = tmp_path / "rep.csv"
    rep.write_text("wavelength,level\n0.1,1\n0.1,2\n", encoding="utf-8")
    with pytest.raises(InputError, match="monotonic"):
        rg.load_band_levels_csv(rep)


def test_synthesis_needs_a_grid_that_holds_the_shortest_band() -> None:
    with pytest.raises(InputError, match="spacing_m"):
        rg.rail_roughness(rg.iso3095_spectrum(0.0), 10.0, 0.005, 1)


def test_resolved_wavelength_is_steps_times_speed_times_step() -> None:
    assert rg.resolved_shortest_wavelength_m(120 / 3.6, 1e-4) == pytest.approx(4 * 33.333e-4, 1e-4)
    assert rg.resolved_shortest_wavelength_m(20.0, 1e-4, steps_per_period=2.0) == pytest.approx(
        0.004
    )


@pytest.mark.parametrize("periodic", [False, True])
def test_add_rail_roughness_sums_on_the_fine_grid(periodic: bool) -> None:
    track = track_irregularity("fra5", 40.0, 0.05, seed=3)
    spec = rg.iso3095_spectrum(0.0)
    rough = rg.add_rail_roughness(
        track, spec, derive_seed(3, "rail_roughness"), spacing_m=DX, periodic=periodic
    )
    n = track.distance_m.size
    assert rough.distance_m.size == (n * 50 if periodic else (n - 1) * 50 + 1)
    np.testing.assert_allclose(rough.distance_m[::50][:n], track.distance_m, atol=1e-9)
    # at the coarse grid points the long-wave part is the track's, the rest is the roughness
    expected = rg.rail_roughness(
        spec,
        (rough.distance_m.size - 1) * DX + 1e-9 * DX,
        DX,
        derive_seed(3, "rail_roughness"),
        contact_semi_length_m=rg.DEFAULT_CONTACT_SEMI_LENGTH_M,
        periodic=periodic,
    )
    np.testing.assert_allclose(
        rough.vertical_left_m[::50][:n] - expected.left_m[::50][:n],
        track.vertical_left_m,
        atol=1e-12,
    )
    np.testing.assert_allclose(rough.lateral_right_m[::50][:n], track.lateral_right_m, atol=1e-12)
    with pytest.raises(InputError, match="divisor"):
        rg.add_rail_roughness(track, spec, 1, spacing_m=0.003)


def test_fast_length_synthesis_keeps_the_levels() -> None:
    spec = rg.iso3095_spectrum(5.0)
    rails = rg.rail_roughness(spec, 50.0, DX, 2, periodic=False)  # n = 50001 = 3 x 7 x 2381
    assert rails.left_m.size == 50001
    got = filter_bank_levels(np.asarray(rails.left_m), DX, spec.band_index)
    err = got - np.asarray(spec.level_db)
    assert np.max(np.abs(err)) < 1.0, err


def test_named_sources_and_csv_units(tmp_path: Path) -> None:
    assert rg.roughness_spectrum("none") is None
    iso = rg.roughness_spectrum("iso3095", offset_db=2.0)
    assert iso == rg.iso3095_spectrum(2.0)
    cm = tmp_path / "cm.csv"
    cm.write_text("wavelength_cm,level\n10,5.0\n5,1.0\n", encoding="utf-8")
    got = rg.roughness_spectrum("csv_bands", csv_path=cm, csv_units=("cm",), offset_db=1.0)
    assert got is not None
    assert got.band_index == (10, 13)
    assert got.level_db == (6.0, 2.0)
    with pytest.raises(InputError, match="rail_roughness_csv_units"):
        rg.roughness_spectrum("csv_bands", csv_path=cm, csv_units=("cm", "um"))
    with pytest.raises(InputError, match="rail_roughness_csv"):
        rg.roughness_spectrum("csv_profile")
    with pytest.raises(InputError, match="rail_roughness"):
        rg.roughness_spectrum("iso")


def test_band_range_keeps_the_centres_inside() -> None:
    # centres 10^(-k/10): 0.316 m (k = 5) is above 0.3 m, 0.0126 m (k = 19) below 0.013 m
    assert rg.iso3095_spectrum(0.0, (0.013, 0.3)).band_index == tuple(range(6, 19))
    assert rg.band_range((0.01, 0.4)) == (4, 20)  # nominal centres count as their band
    with pytest.raises(InputError, match="wavelength_band_m"):
        rg.band_range((0.4, 0.01))
