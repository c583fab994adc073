"""Tests of polywear_ros.physics.oor.profile.load_oor_csv: measured OOR import."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import load_oor_csv, runout, theta_grid
from polywear_ros.physics.oor.spectrum import order_amplitudes_m, order_phases_rad

TH = theta_grid()
C = 3.925
EXAMPLE = Path(__file__).resolve().parents[1] / "data" / "measured_oor_example.csv"


def profile(theta: np.ndarray) -> np.ndarray:
    """A smooth OOR in m: orders 1, 8 and 19."""
    return (
        15e-6 * np.sin(theta + 0.4)
        + 12e-6 * np.sin(8 * theta + 1.0)
        + 6e-6 * np.sin(19 * theta + 4.0)
    )


def write(path: Path, angle: np.ndarray, value: np.ndarray, header: str | None = None) -> Path:
    lines = [] if header is None else [header]
    lines += [f"{float(a)!r},{float(v)!r}" for a, v in zip(angle, value, strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


def circ_diff(a: np.ndarray | float, b: np.ndarray | float) -> np.ndarray:
    return np.abs((np.asarray(a) - np.asarray(b) + np.pi) % (2 * np.pi) - np.pi)


def test_degrees_um_with_header_resampled(tmp_path: Path) -> None:
    deg = np.arange(720) * 0.5
    f = write(tmp_path / "a.csv", deg, profile(np.deg2rad(deg)) * 1e6, "angle_deg,dr_um")
    out = load_oor_csv(f)
    assert out.shape == (4096,)
    np.testing.assert_allclose(out, profile(TH), atol=5e-10)  # cubic spline error, 720 points


def test_radians_metres_by_column_name(tmp_path: Path) -> None:
    a = np.linspace(0, 2 * np.pi, 1001)[:-1]
    f = tmp_path / "b.csv"
    lines = ["# a comment", "idx;dr_m;angle_rad"]
    lines += [
        f"{i};{float(v)!r};{float(x)!r}" for i, (x, v) in enumerate(zip(a, profile(a), strict=True))
    ]
    f.write_text("\n".join(lines) + "\n")
    out = load_oor_csv(
        f,
        angle_unit="rad",
        value_unit="m",
        angle_column="angle_rad",
        value_column="dr_m",
        delimiter=";",
        method="fourier",
    )
    np.testing.assert_allclose(out, profile(TH), atol=1e-15)


def test_arc_length_mm_values(tmp_path: Path) -> None:
    x = np.arange(2000) * C / 2000
    f = write(tmp_path / "c.csv", x, profile(2 * np.pi * x / C) * 1e3)
    out = load_oor_csv(f, angle_unit="m", value_unit="mm", circumference_m=C)
    np.testing.assert_allclose(out, profile(TH), atol=1e-10)
    with pytest.raises(InputError):
        load_oor_csv(f, angle_unit="m", value_unit="mm")  # circumference missing


def test_angle_direction_reversal(tmp_path: Path) -> None:
    # the record's angle a runs against rolling: theta = -a
    a = np.arange(900) * 0.4
    f = write(tmp_path / "d.csv", a, profile(-np.deg2rad(a)) * 1e6)
    out = load_oor_csv(f, angle_direction="against_rolling")
    np.testing.assert_allclose(out, profile(TH), atol=1e-9)
    # read with the wrong direction the orders keep their amplitude but the phases flip
    wrong = load_oor_csv(f)
    assert np.max(np.abs(wrong - profile(TH))) > 1e-5
    np.testing.assert_allclose(
        order_amplitudes_m(wrong, 40), order_amplitudes_m(out, 40), atol=1e-10
    )
    assert circ_diff(order_phases_rad(out, 8)[7], 1.0) < 1e-4
    assert circ_diff(order_phases_rad(wrong, 8)[7], np.pi - 1.0) < 1e-4


def test_angle_origin_and_decreasing_rows(tmp_path: Path) -> None:
    # the record's zero sits at theta = 1 rad, rows listed from 359.5 deg down to 0
    a = np.arange(720)[::-1] * 0.5
    f = write(tmp_path / "e.csv", a, profile(np.deg2rad(a) + 1.0) * 1e6)
    out = load_oor_csv(f, angle_origin_rad=1.0)
    np.testing.assert_allclose(out, profile(TH), atol=5e-10)


def test_closing_sample_and_endpoint_detrending(tmp_path: Path) -> None:
    deg = np.linspace(0, 360, 721)  # the last row closes the turn
    drift_um = 4.0 * deg / 360.0
    f = write(tmp_path / "f.csv", deg, profile(np.deg2rad(deg)) * 1e6 + drift_um)
    out = load_oor_csv(f)
    np.testing.assert_allclose(out, profile(TH), atol=5e-10)
    kept = load_oor_csv(f, detrend=False)
    assert np.max(np.abs(kept - profile(TH))) > 1e-6


def test_example_data_file() -> None:
    out = load_oor_csv(EXAMPLE, spikes="remove", circumference_m=C)
    amp = order_amplitudes_m(out, 40)
    # documented content: 15, 4, 12, 6, 3 um at orders 1, 2, 8, 19, 23 (+ drift residue, noise)
    for order, a in ((1, 15e-6), (2, 4e-6), (8, 12e-6), (19, 6e-6), (23, 3e-6)):
        assert amp[order - 1] == pytest.approx(a, abs=0.3e-6)
    raw = load_oor_csv(EXAMPLE)
    k = int(123.4 / 360 * 4096)  # the 25 um spike at 123.4 deg was taken out, nothing else
    diff = raw - out
    assert np.max(diff[k - 3 : k + 4]) > 15e-6
    far = np.abs(np.arange(4096) - k) > 20
    assert np.max(np.abs(diff[far])) < 0.05e-6
    assert runout(out) < 80e-6


@pytest.mark.parametrize(
    ("rows", "kwargs", "match"),
    [
        ("0,1\n1,nan\n", {}, "finite"),
        ("0,1\n1,x\n", {}, "numeric"),
        ("", {}, "data rows"),
    ],
)
def test_bad_cells(tmp_path: Path, rows: str, kwargs: dict, match: str) -> None:
    f = tmp_path / "bad.csv"
    f.write_text(rows)
    with pytest.raises(InputError, match=match):
        load_oor_csv(f, **kwargs)


def test_error_cases(tmp_path: Path) -> None:
    deg = np.arange(360.0)
    good_um = profile(np.deg2rad(deg)) * 1e6
    with pytest.raises(InputError, match="at least"):
        load_oor_csv(write(tmp_path / "few.csv", deg[:8] * 45, good_um[:8]))
    swapped = deg.copy()
    swapped[[100, 101]] = swapped[[101, 100]]
    with pytest.raises(InputError, match="strictly"):
        load_oor_csv(write(tmp_path / "nonmono.csv", swapped, good_um))
    with pytest.raises(InputError, match="full wheel turn"):
        load_oor_csv(write(tmp_path / "half.csv", deg[:180], good_um[:180]))
    with pytest.raises(InputError, match="full wheel turn"):
        load_oor_csv(write(tmp_path / "over.csv", np.arange(400.0), np.zeros(400)))
    with pytest.raises(InputError, match="looks like degrees"):
        load_oor_csv(write(tmp_path / "deg.csv", deg, good_um), angle_unit="rad")
    rad = np.deg2rad(deg)
    with pytest.raises(InputError, match="looks like rad"):
        load_oor_csv(write(tmp_path / "rad.csv", rad, good_um))
    with pytest.raises(InputError, match="value_unit"):
        load_oor_csv(write(tmp_path / "um_as_m.csv", deg, good_um), value_unit="m")
    with pytest.raises(InputError, match="value_unit"):
        load_oor_csv(write(tmp_path / "m_as_um.csv", deg, good_um * 1e-6), value_unit="um")
    with pytest.raises(InputError, match="angle_unit"):
        load_oor_csv(write(tmp_path / "ok.csv", deg, good_um), angle_unit="grad")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="path"):
        load_oor_csv(tmp_path / "missing.csv")
    with pytest.raises(InputError, match="value_column"):
        load_oor_csv(write(tmp_path / "h.csv", deg, good_um, "a,b"), value_column="dr")
