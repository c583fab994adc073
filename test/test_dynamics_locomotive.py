"""Dynamics: the locomotive model (seed 5.4.1) - statics, modes, OOR, sleeper passing, FRF."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.dynamics import (
    ContactLossWarning,
    Curve,
    frequency_response,
    linearize,
    load_model,
    model_names,
    simulate,
    static_equilibrium,
)
from polywear_ros.physics.excitation.track import TrackIrregularity
from polywear_ros.physics.oor.profile import theta_grid

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "config" / "locomotive.yaml"
MODEL = load_model(CONFIG)
SMOOTH = MODEL.with_parameters(track__sleeper_passing_eps=0.0)  # mean track, no sleeper passing
SPEED = 70 / 3.6
CIRCUMFERENCE = 2 * math.pi * 0.625
WHEELS = ("1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R")


def _weight_share_n(model) -> float:
    """M g / 8 from the configured masses (sleepers are below the contacts)."""
    q = model.parameters
    mass = (
        q["carbody.mass_kg"]
        + 2 * q["bogie.mass_kg"]
        + 4 * (q["wheelset.mass_kg"] + q["motor.mass_kg"])
    )
    return mass * q["gravity_mps2"] / 8


def _coefficient(t: npt.NDArray[np.float64], y: npt.NDArray[np.float64], f: float) -> complex:
    """Fourier coefficient Y of y = c + Re(Y e^{i 2 pi f t}) by least squares."""
    w = 2 * np.pi * f * t
    design = np.column_stack([np.ones_like(t), np.cos(w), np.sin(w)])
    c = np.linalg.lstsq(design, y, rcond=None)[0]
    return complex(c[1], -c[2])


def _spectrum(
    x: npt.NDArray[np.float64], rate: float
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]:
    amp = 2 * np.abs(np.fft.rfft((x - x.mean()) * np.hanning(x.size))) / (0.5 * x.size)
    freqs = np.asarray(np.fft.rfftfreq(x.size, 1 / rate), dtype=np.float64)
    return freqs, np.asarray(amp, dtype=np.float64)


def _modes(model) -> list[tuple[float, dict[str, float]]]:
    """(natural frequency in Hz, kinetic-energy fraction per state) of the linearized modes."""
    p = model.linearization_vector(model.parameter_vector(SPEED))
    system = linearize(model, p, static_equilibrium(model, p))
    ev, vec = np.linalg.eig(system.a)
    names = [model.state_names[i] for i in system.state_indices]
    npos = sum(not n.endswith("_rate") for n in names)
    inertia = model.position_inertias()[system.state_indices[:npos]]
    modes = []
    for k in np.flatnonzero(ev.imag > 0):
        energy = inertia * np.abs(vec[:npos, k]) ** 2
        energy /= energy.sum()
        modes.append(
            (float(abs(ev[k]) / (2 * np.pi)), dict(zip(names[:npos], energy, strict=True)))
        )
    return sorted(modes, key=lambda m: m[0])


def _share(energy: dict[str, float], suffixes: tuple[str, ...], prefix: str) -> float:
    return sum(v for n, v in energy.items() if n.startswith(prefix) and n.endswith(suffixes))


def test_registered_and_outputs() -> None:
    assert "locomotive" in model_names()
    assert MODEL.wheel_ids == WHEELS
    result = simulate(SMOOTH, SPEED, 2.0)
    assert set(result.contact) == set(WHEELS)
    assert set(result.axlebox) == set(WHEELS)
    assert set(result.bodies) == {
        "bogie_frame_1",
        "bogie_frame_2",
        "cab_front",
        "cab_rear",
        "motor_1",
        "motor_2",
        "motor_3",
        "motor_4",
    }
    n = result.time_s.size
    for body in result.bodies.values():
        assert body.vertical_mps2.shape == (n,)
        assert np.all(np.isfinite(body.lateral_mps2))
    # the rolling angle of both wheels of an axle is that axle's
    for wid in WHEELS:
        phi = result.contact[wid].rolling_angle_rad
        assert phi[0] == 0.0
        assert phi[-1] == pytest.approx(result.time_s[-1] * SPEED / 0.625, rel=1e-6)
    with pytest.raises(InputError, match="curve"):  # curves are modelled; a cant >= 2 b0 is not
        simulate(MODEL, SPEED, 2.0, curve=Curve(300.0, 1.6))
    with pytest.raises(ConfigError, match=r"track\.sleeper_passing_eps"):
        MODEL.with_parameters(track__sleeper_passing_eps=1.5)
    with pytest.raises(InputError, match="oor"):
        simulate(MODEL, SPEED, 1.0, oor={"5L": np.zeros(16)})


def test_static_equilibrium_every_wheel_carries_its_weight_share() -> None:
    """Seed 5.4.4: static wheel load 122 kN; each wheel M g / 8 within 0.1 %."""
    share = _weight_share_n(MODEL)
    print(f"weight share {share / 1e3:.3f} kN per wheel (seed 122 kN)")
    assert share == pytest.approx(122e3, rel=1e-3)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = simulate(SMOOTH, SPEED, SPEED * 1.0)
    for wid in WHEELS:
        assert result.static_normal_force_n[wid] == pytest.approx(share, rel=1e-3)
        assert np.allclose(result.contact[wid].normal_force_n, share, rtol=1e-3)
    # With sleeper passing the start equilibrium stands on the local support stiffness.
    eq = simulate(MODEL, SPEED, 0.01)
    for wid in WHEELS:
        assert eq.static_normal_force_n[wid] == pytest.approx(share, rel=1e-3)


def test_traction_torque_keeps_the_vertical_balance() -> None:
    """Traction: xi_x < 0, tractive force = T / r per axle, the wheel loads still sum to M g."""
    torque = 2.0e4
    result = simulate(SMOOTH, SPEED, 2.0, traction_torque_nm=torque)
    total = sum(result.static_normal_force_n.values())
    assert total == pytest.approx(8 * _weight_share_n(SMOOTH), rel=1e-6)
    for axle in range(1, 5):
        left, right = result.contact[f"{axle}L"], result.contact[f"{axle}R"]
        assert np.all(left.creepage_longitudinal < 0)
        traction = (
            left.force_longitudinal_n * left.rolling_radius_m
            + right.force_longitudinal_n * right.rolling_radius_m
        )
        assert np.allclose(traction, torque, rtol=1e-3)


def test_modes_p2_and_bogie_frame() -> None:
    """Eigen-analysis of the linearization: the P2 mode (seed ~40 Hz), the frame modes (116 Hz)."""
    modes = _modes(MODEL)
    p2 = [(f, e) for f, e in modes if _share(e, (".z",), "wheelset") > 0.4]
    assert p2, "no mode dominated by the vertical wheelset motion"
    f_p2 = [f for f, _ in p2]
    print(
        f"P2-like modes (wheelsets on the track): {', '.join(f'{f:.2f}' for f in f_p2)} Hz "
        "(seed 5.4.4: around 40 Hz)"
    )
    assert all(25.0 <= f <= 60.0 for f in f_p2)
    frame = [(f, _share(e, (".z", ".pitch"), "bogie_frame")) for f, e in modes]
    f_frame, share = max(frame, key=lambda m: m[1])
    bounce = [f for f, e in modes if _share(e, (".z",), "bogie_frame") > 0.5]
    print(
        f"bogie-frame vertical mode (largest frame bounce+pitch energy {share:.2f}): "
        f"{f_frame:.2f} Hz; frame bounce {', '.join(f'{f:.2f}' for f in bounce)} Hz "
        "(seed 5.4.4: 116 Hz)"
    )
    near = [(f, max(e.items(), key=lambda kv: kv[1])[0]) for f, e in modes if 100.0 <= f <= 130.0]
    print("modes in 100-130 Hz: " + ", ".join(f"{f:.1f} Hz ({n})" for f, n in near))
    # The rigid frame on the primary springs (4 x 2.9 MN/m under 6.8 t): a few Hz.
    q = MODEL.parameters
    rigid = math.sqrt(4 * q["primary.kz_npm"] / q["bogie.mass_kg"]) / (2 * math.pi)
    assert 0.5 * rigid <= f_frame <= 3.0 * rigid


@pytest.mark.parametrize("order", [3, 8, 23])
def test_oor_on_wheel_2l_forces_its_contact_at_v_o_over_c(order: int) -> None:
    """Eq. 5-4: an OOR of order O on wheel 2L makes N_2L fluctuate at V O / C (70 km/h)."""
    theta = theta_grid(4096)
    profile = 20e-6 * np.sin(order * theta)
    f = SPEED * order / CIRCUMFERENCE
    settle, window = 1.0, 2.0
    result = simulate(SMOOTH, SPEED, SPEED * (settle + window), oor={"2L": profile})
    sel = result.time_s >= settle
    freqs, amp = _spectrum(result.contact["2L"].normal_force_n[sel], result.output_rate_hz)
    peak = freqs[np.argmax(amp)]
    print(
        f"order {order}: V O / C = {f:.2f} Hz, N_2L spectrum peak {peak:.2f} Hz, "
        f"amplitude {amp.max() / 1e3:.2f} kN"
    )
    assert peak == pytest.approx(f, abs=1.0)  # 0.5 Hz bins
    # the round wheels see much less
    _, amp1 = _spectrum(result.contact["1L"].normal_force_n[sel], result.output_rate_hz)
    assert amp1.max() < 0.5 * amp.max()


def test_sleeper_passing_frequency_in_the_contact_force() -> None:
    """V / 0.6 m = 32.4 Hz at 70 km/h appears with eps > 0 and not with eps = 0."""
    f_sp = SPEED / 0.6
    assert f_sp == pytest.approx(32.4, abs=0.05)
    settle, window = 1.0, 2.0
    amplitudes = {}
    for eps in (MODEL.parameters["track.sleeper_passing_eps"], 0.0):
        model = MODEL.with_parameters(track__sleeper_passing_eps=eps)
        result = simulate(model, SPEED, SPEED * (settle + window))
        sel = result.time_s >= settle
        n = result.contact["2L"].normal_force_n[sel]
        freqs, amp = _spectrum(n, result.output_rate_hz)
        amplitudes[eps] = amp[np.argmin(abs(freqs - f_sp))]
        if eps > 0:
            assert freqs[np.argmax(amp)] == pytest.approx(f_sp, abs=0.6)
            # every wheelset sees it
            for wid in WHEELS:
                fw, aw = _spectrum(result.contact[wid].normal_force_n[sel], result.output_rate_hz)
                assert fw[np.argmax(aw)] == pytest.approx(f_sp, abs=0.6)
    eps = MODEL.parameters["track.sleeper_passing_eps"]
    print(
        f"N_2L at {f_sp:.2f} Hz: {amplitudes[eps] / 1e3:.3f} kN (eps = {eps}), "
        f"{amplitudes[0.0]:.2e} N (eps = 0)"
    )
    assert amplitudes[eps] > 1e3
    assert amplitudes[0.0] < 1e-6 * amplitudes[eps]


def _harmonic_track(wavelength: float, length: float, amplitude: float) -> TrackIrregularity:
    x = np.arange(0.0, length, wavelength / 400)
    z = amplitude * np.sin(2 * np.pi * x / wavelength)
    return TrackIrregularity(x, z, z, 0 * x, 0 * x, spacing_m=float(x[1] - x[0]))


@pytest.mark.parametrize("f", [12.0, 40.0, 114.0])
def test_frf_matches_time_response(f: float) -> None:
    """Linear FRF vs the non-linear time response: rail (delayed per axle) and OOR on 2L."""
    settle, window = 1.0, max(1.0, 10 / f)
    duration = settle + window
    start = 20.0  # all four wheelsets on the harmonic track from t = 0
    track = _harmonic_track(SPEED / f, start + SPEED * duration + 5.0, 1e-6)
    result = simulate(SMOOTH, SPEED, SPEED * duration, irregularity=track, start_distance_m=start)
    sel = result.time_s >= settle
    t = result.time_s[sel]
    u = _coefficient(t, track.at(result.distance_m[sel])[0], f)
    h = frequency_response(
        SMOOTH, SPEED, [f], "rail_vertical", ["normal_force", "axlebox_acceleration"]
    )
    for w, wid in enumerate(WHEELS):
        for key, series in (
            ("normal_force", result.contact[wid].normal_force_n),
            ("axlebox_acceleration", result.axlebox[wid].vertical_mps2),
        ):
            ratio = _coefficient(t, series[sel], f) / u / h[key][w, 0]
            if wid == "2L":
                print(
                    f"rail {f:6.1f} Hz {wid} {key}: |H| time/linear - 1 = "
                    f"{abs(ratio) - 1:+.2e}, phase {math.degrees(np.angle(ratio)):+.3f} deg"
                )
            assert abs(ratio) == pytest.approx(1.0, abs=0.05), (wid, key)
            assert abs(math.degrees(np.angle(ratio))) < 5.0, (wid, key)
    # OOR on wheel 2L only, at the integer order nearest to f (an OOR is periodic on the wheel)
    order = round(f * CIRCUMFERENCE / SPEED)
    f_o = SPEED * order / CIRCUMFERENCE
    theta = theta_grid(4096)
    profile = 1e-6 * np.sin(order * theta)
    result = simulate(SMOOTH, SPEED, SPEED * duration, oor={"2L": profile})
    sel = result.time_s >= settle
    t = result.time_s[sel]
    c = result.contact["2L"]
    dr = np.interp(np.mod(c.rolling_angle_rad[sel], 2 * np.pi), theta, profile, period=2 * np.pi)
    u = _coefficient(t, dr, f_o)
    h = frequency_response(SMOOTH, SPEED, [f_o], "oor_2L", ["normal_force"])
    assert h["normal_force"].shape == (8, 1)
    for w, wid in enumerate(WHEELS):
        if wid in {"2L", "2R", "1L"}:
            ratio = _coefficient(t, result.contact[wid].normal_force_n[sel], f_o) / u
            ratio /= h["normal_force"][w, 0]
            if wid == "2L":
                print(
                    f"oor_2L {f_o:6.1f} Hz: |H| time/linear - 1 = {abs(ratio) - 1:+.2e}, "
                    f"phase {math.degrees(np.angle(ratio)):+.3f} deg"
                )
            assert abs(ratio) == pytest.approx(1.0, abs=0.05), wid
            assert abs(math.degrees(np.angle(ratio))) < 5.0, wid


def test_lift_off_large_oor_no_nan() -> None:
    """1 mm amplitude (2 mm run-out) 8th order at 70 km/h (the P2 order, seed 5.4.4): N = 0."""
    profile = 1e-3 * np.sin(8 * theta_grid(4096))
    with pytest.warns(ContactLossWarning, match="contact lost"):
        result = simulate(MODEL, SPEED, SPEED * 1.0, oor=dict.fromkeys(WHEELS, profile))
    assert result.contact_lost
    assert result.time_s[-1] == pytest.approx(1.0)
    for wid in WHEELS:
        c = result.contact[wid]
        assert np.all(np.isfinite(c.normal_force_n))
        assert np.all(c.normal_force_n >= 0.0)
        assert c.contact_lost.any()
        assert np.all(c.semi_axis_a_m[c.contact_lost] == 0.0)
        assert np.all(np.isfinite(result.axlebox[wid].vertical_mps2))
    for body in result.bodies.values():
        assert np.all(np.isfinite(body.vertical_mps2))
