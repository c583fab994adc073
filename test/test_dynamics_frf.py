"""Dynamics: linear FRF against the non-linear time response; OOR frequency and creepage."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from polywear_ros.physics.dynamics import frequency_response, load_model, simulate
from polywear_ros.physics.excitation.track import TrackIrregularity
from polywear_ros.physics.oor.profile import theta_grid

ROOT = Path(__file__).resolve().parents[1]
MODEL = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
SPEED = 120 / 3.6
R0 = 0.625
CIRCUMFERENCE = 2 * math.pi * R0


def _coefficient(t: npt.NDArray[np.float64], y: npt.NDArray[np.float64], f: float) -> complex:
    """Fourier coefficient Y of y = c + Re(Y e^{i 2 pi f t}) by least squares."""
    w = 2 * np.pi * f * t
    design = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    c = np.linalg.lstsq(design, y, rcond=None)[0]
    return complex(c[1], -c[2])


def _harmonic_track(wavelength: float, length: float, amplitude: float) -> TrackIrregularity:
    x = np.arange(0.0, length + 1.0, wavelength / 400)
    z = amplitude * np.sin(2 * np.pi * x / wavelength)
    return TrackIrregularity(x, z, z, 0 * x, 0 * x, spacing_m=float(x[1] - x[0]))


FREQUENCIES = [5.0, 10.0, 20.0, 40.0, 56.0, 80.0, 120.0, 170.0, 230.0, 300.0]


@pytest.mark.parametrize("f", FREQUENCIES)
def test_frf_matches_time_response_rail_vertical(f: float) -> None:
    settle, window = 0.5, max(1.0, 5 / f)
    duration = settle + window
    track = _harmonic_track(SPEED / f, SPEED * duration, 1e-6)
    result = simulate(MODEL, SPEED, SPEED * duration, irregularity=track)
    sel = result.time_s >= settle
    t = result.time_s[sel]
    u = _coefficient(t, track.at(result.distance_m[sel])[0], f)
    h_lin = frequency_response(
        MODEL, SPEED, [f], "rail_vertical", ["normal_force", "axlebox_acceleration"]
    )
    for w, wid in enumerate(("1L", "1R")):
        h_time = _coefficient(t, result.contact[wid].normal_force_n[sel], f) / u
        ratio = h_time / h_lin["normal_force"][w, 0]
        print(
            f"{f:6.1f} Hz {wid}: |H| time/linear - 1 = {abs(ratio) - 1:+.2e}, "
            f"phase diff {math.degrees(np.angle(ratio)):+.3f} deg"
        )
        assert abs(ratio) == pytest.approx(1.0, abs=0.05)
        assert abs(math.degrees(np.angle(ratio))) < 5.0
        h_box = _coefficient(t, result.axlebox[wid].vertical_mps2[sel], f) / u
        assert abs(h_box / h_lin["axlebox_acceleration"][w, 0]) == pytest.approx(1.0, abs=0.05)


@pytest.mark.parametrize("order", [3, 8, 18])
def test_oor_force_frequency_and_frf(order: int) -> None:
    """Eq. 1-2: the force fluctuates at V O / C; the FRF matches the time response."""
    theta = theta_grid(4096)
    amplitude = 1e-6
    oor = {"1L": amplitude * np.sin(order * theta), "1R": amplitude * np.sin(order * theta)}
    f = SPEED * order / CIRCUMFERENCE
    settle, window = 1.5, 1.0
    result = simulate(MODEL, SPEED, SPEED * (settle + window), oor=oor)
    sel = result.time_s >= settle
    t = result.time_s[sel]
    c = result.contact["1L"]
    n = c.normal_force_n[sel]
    spectrum = np.abs(np.fft.rfft((n - n.mean()) * np.hanning(n.size)))
    freqs = np.fft.rfftfreq(n.size, 1 / result.output_rate_hz)
    assert freqs[np.argmax(spectrum)] == pytest.approx(f, abs=2.0)  # 1 Hz bins
    # The input as the wheel sees it: dr at theta = phi mod 2 pi (docs/conventions.md section 5).
    dr = np.interp(np.mod(c.rolling_angle_rad[sel], 2 * np.pi), theta, oor["1L"], period=2 * np.pi)
    u = _coefficient(t, dr, f)
    assert abs(u) == pytest.approx(amplitude, rel=1e-3)
    h_lin = frequency_response(MODEL, SPEED, [f], "oor", ["normal_force", "creepage_longitudinal"])
    for key, series in (
        ("normal_force", n),
        ("creepage_longitudinal", c.creepage_longitudinal[sel]),
    ):
        ratio = _coefficient(t, series, f) / u / h_lin[key][0, 0]
        assert abs(ratio) == pytest.approx(1.0, abs=0.05), key
        assert abs(math.degrees(np.angle(ratio))) < 5.0, key
    # The rolling radius change is the one under the contact and enters xi_x.
    assert np.allclose(c.rolling_radius_m[sel] - R0, dr, atol=1e-9)


def test_rolling_radius_change_in_longitudinal_creepage() -> None:
    """xi_x = (V - omega r_c)/V: at high order the axle cannot follow, xi_x -> -dr / r0."""
    f = np.array([5.0, 50.0, 300.0, 2000.0])
    h = frequency_response(MODEL, SPEED, f, "oor", ["creepage_longitudinal"])
    xi = h["creepage_longitudinal"][0]
    assert abs(xi[-1]) == pytest.approx(1 / R0, rel=0.05)
    assert abs(abs(math.degrees(np.angle(xi[-1]))) - 180.0) < 10.0
    # The vertical rail input does not change the rolling radius: no xi_x response.
    h_rail = frequency_response(MODEL, SPEED, f, "rail_vertical", ["creepage_longitudinal"])
    assert np.all(np.abs(h_rail["creepage_longitudinal"]) < 1e-3 * np.abs(xi))


def test_frf_outputs_shapes_and_wear() -> None:
    f = np.linspace(5, 300, 7)
    h = frequency_response(MODEL, SPEED, f, "oor")
    assert set(h) == {
        "normal_force",
        "creepage_longitudinal",
        "creepage_lateral",
        "spin",
        "axlebox_acceleration",
        "wear_depth",
    }
    for value in h.values():
        assert value.shape == (2, f.size)
        assert value.dtype == np.complex128
        assert np.all(np.isfinite(value))
    # Zero equilibrium creepage: T gamma is quadratic, the linear wear response is zero.
    assert np.all(h["wear_depth"] == 0)
    traction = frequency_response(MODEL, SPEED, f, "oor", ["wear_depth"], traction_torque_nm=2.0e4)
    assert np.all(np.abs(traction["wear_depth"]) > 0)
    with pytest.raises(ValueError, match="excitation"):
        frequency_response(MODEL, SPEED, f, "lateral")
    with pytest.raises(ValueError, match="outputs"):
        frequency_response(MODEL, SPEED, f, "oor", ["power"])
