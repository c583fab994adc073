"""Dynamics: the modal flexible wheelset (seed 6.2-6.5, Table 6-2) and its stick-slip case.

The stick-slip case of seed Figure 6-13: the R = 100 m curve at 50 km/h with vertical
equal-energy white noise. The curve saturates the adhesion (the longitudinal creep forces of the
two wheels are opposite, near mu N); the small traction torque r0 mu (N_L - N_R) that balances
the curve's load transfer lets both contacts saturate together, so the creep forces no longer
damp the torsional mode and it appears at its own frequency in the creepages and the wear.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
from scipy.signal import welch

from polywear_ros.core.errors import ConfigError
from polywear_ros.physics.dynamics import Curve, frequency_response, load_model, simulate
from polywear_ros.physics.dynamics.linearize import evaluate, linearize, static_equilibrium
from polywear_ros.physics.dynamics.models.flexible_wheelset import (
    FlexibleWheelset,
    free_modal_frf,
    free_modal_system,
)
from polywear_ros.physics.excitation.samples import equal_energy_white_noise
from polywear_ros.physics.excitation.track import track_from_profiles
from polywear_ros.physics.oor.spectrum import order_amplitudes_m
from polywear_ros.physics.wear.local import local_wear_depth_batch
from polywear_ros.programs.prediction.accumulate import accumulate_wear
from polywear_ros.programs.prediction.evolution import update_profile

ROOT = Path(__file__).resolve().parents[1]
MODEL: FlexibleWheelset = load_model(ROOT / "config" / "wheelset_flexible.yaml")
TABLE_6_2_HZ = {
    "torsional": 50.05,
    "bending_1_vertical": 71.30,
    "bending_1_horizontal": 71.30,
    "bending_2_vertical": 136.00,
    "bending_2_horizontal": 136.00,
    "umbrella": 288.07,
}
SPEED = 50 / 3.6
CURVE = Curve(100.0)
R0 = 0.625
CIRCUMFERENCE = 2 * math.pi * R0
F_TORSION = 50.05


def _balancing_torque(model) -> float:
    """r0 mu (N_L - N_R) at the curve equilibrium without torque (N m)."""
    p = model.parameter_vector(SPEED, 0.0, CURVE)
    _, diag = evaluate(model, p, static_equilibrium(model, p))
    return R0 * model.parameters["contact.friction"] * float(diag[0] - diag[10])


TORQUE = _balancing_torque(MODEL)


def test_free_modal_subsystem_frequencies_equal_table_6_2() -> None:
    ev = np.linalg.eigvals(free_modal_system(MODEL))
    natural = np.sort(np.abs(ev[ev.imag > 0])) / (2 * np.pi)
    expected = np.sort(list(TABLE_6_2_HZ.values()))
    print("free modal eigenfrequencies (Hz):", np.round(natural, 3))
    np.testing.assert_allclose(natural, expected, rtol=1e-9)
    torsion = np.linalg.eigvals(free_modal_system(MODEL))
    assert np.min(np.abs(np.abs(torsion) / (2 * np.pi) - 50.05)) < 1e-9


def test_free_modal_frf_peaks_at_each_mode() -> None:
    f = np.arange(20.0, 320.0, 0.01)
    h = free_modal_frf(MODEL, f)
    for name, f0 in TABLE_6_2_HZ.items():
        peak = f[np.argmax(np.abs(h[name]))]
        assert peak == pytest.approx(f0 * math.sqrt(1 - 2 * 0.01**2), abs=0.02), name


def test_torsional_mode_on_track_saturated_vs_rolling() -> None:
    """On track the creep forces damp the torsion heavily; saturated in the curve it is free."""

    def torsion_modes(torque: float, curve: Curve | None) -> list[complex]:
        p = MODEL.parameter_vector(SPEED, torque, curve)
        ev = linearize(MODEL, p, static_equilibrium(MODEL, p)).eigenfrequencies_hz()
        return [e for e in ev if 40 < e.imag < 60 and -e.real / abs(e) < 0.05]

    saturated = torsion_modes(TORQUE, CURVE)
    print(
        f"balancing torque {TORQUE:.0f} N m; saturated torsion:",
        [f"{abs(e):.3f} Hz zeta {-e.real / abs(e):.4f}" for e in saturated],
    )
    assert len(saturated) == 1
    assert abs(saturated[0]) == pytest.approx(F_TORSION, abs=0.1)
    assert torsion_modes(0.0, None) == []  # rolling: the torsion is over-damped by the creep


def test_on_track_frf_flexible_gives_lateral_creepage() -> None:
    """Seed 6.3/6.6 (2): a vertical input hardly moves a rigid wheelset's contact laterally.

    The same vertical irregularity under both rails: the rigid wheelset's lateral creepage FRF
    is zero by symmetry (seed Figure 6-4 (b): "at a very low level"); the bending and umbrella
    shapes move the contact points laterally, so the flexible wheelset's is finite.
    """
    f = np.array([60.0, 71.3, 100.0, 136.0, 200.0, 288.0])
    h_f = np.abs(
        frequency_response(MODEL, 70 / 3.6, f, "rail_vertical", ["creepage_lateral"])[
            "creepage_lateral"
        ][0]
    )
    h_r = np.abs(
        frequency_response(MODEL.rigid, 70 / 3.6, f, "rail_vertical", ["creepage_lateral"])[
            "creepage_lateral"
        ][0]
    )
    print("lateral creepage FRF (1/m) flexible:", h_f, "rigid:", h_r)
    assert np.all(h_f > 1e6 * np.maximum(h_r, 1e-300))
    assert np.all(h_f > 1e-3)


def _track(length_m: float, seed: int):
    wn = equal_energy_white_noise(length_m, 0.01, seed)
    return track_from_profiles(
        wn.distance_m, vertical_left_m=wn.value_m, vertical_right_m=wn.value_m
    )


def _kth(model, c) -> np.ndarray:
    return local_wear_depth_batch(
        c.semi_axis_a_m,
        c.semi_axis_b_m,
        c.normal_force_n,
        c.creepage_longitudinal,
        c.creepage_lateral,
        c.spin_1pm,
        "kth",
        SPEED,
        friction=0.3,
        shear_modulus_pa=model.contact.shear_modulus_pa,
        c11=c.c11,
        c22=c.c22,
        c23=c.c23,
        nx=20,
        ny=20,
    )


def test_stick_slip_wear_spectrum_peaks_at_torsional_frequency() -> None:
    duration, settle, rate = 6.0, 0.5, 2000.0
    track = _track(SPEED * duration + 2.0, 7)
    peaks = {}
    level = {}
    for model in (MODEL, MODEL.rigid):
        r = simulate(
            model,
            SPEED,
            SPEED * duration,
            irregularity=track,
            curve=CURVE,
            traction_torque_nm=TORQUE,
            output_rate_hz=rate,
        )
        assert not r.contact_lost
        sel = r.time_s >= settle
        c = r.contact["1L"]
        w = _kth(model, c)[sel]
        f, spec = welch(w - w.mean(), fs=rate, nperseg=int(rate))  # 1 Hz bins, ~10 averages
        band = (f > 35.0) & (f < 300.0)  # above the wheelset-sleeper bounce (P2, ~25-28 Hz)
        peaks[model.name] = float(f[band][np.argmax(spec[band])])
        level[model.name] = float(spec[np.argmin(np.abs(f - F_TORSION))])
        df = f[1]
    print(
        f"wear spectrum peak above 35 Hz: flexible {peaks['wheelset_flexible']:.2f} Hz, "
        f"rigid {peaks['wheelset_cosleeper']:.2f} Hz (bin {df:.3f} Hz); level at 50 Hz "
        f"flexible/rigid {level['wheelset_flexible'] / level['wheelset_cosleeper']:.1f}"
    )
    assert abs(peaks["wheelset_flexible"] - F_TORSION) <= df
    assert level["wheelset_flexible"] > 5 * level["wheelset_cosleeper"]


def _grow(model, iterations: int = 5, revolutions: int = 20) -> np.ndarray:
    """The prediction loop (seed 3.2): run, KTH wear, accumulate, update the OOR."""
    oor = np.zeros(4096)
    k = None
    for it in range(iterations):
        r = simulate(
            model,
            SPEED,
            revolutions * CIRCUMFERENCE,
            irregularity=_track(revolutions * CIRCUMFERENCE + 2.0, 100 + it),
            oor={"1L": oor, "1R": oor},
            traction_torque_nm=TORQUE,
            curve=CURVE,
            output_rate_hz=2000.0,
        )
        c = r.contact["1L"]
        total, revs = accumulate_wear(c.rolling_angle_rad, _kth(model, c))
        wear = total / revs
        if k is None:  # 0.1 um of the largest order from the first (random) iteration
            k = 1e-7 / float(order_amplitudes_m(wear - wear.mean(), 40).max())
        oor = update_profile(oor, wear, k, 40)
    return order_amplitudes_m(oor, 40)


def test_stick_slip_grows_the_torsional_order() -> None:
    expected = round(F_TORSION * CIRCUMFERENCE / SPEED)
    assert expected == 14
    flexible = _grow(MODEL)
    rigid = _grow(MODEL.rigid)
    top_f = int(np.argmax(flexible)) + 1
    top_r = int(np.argmax(rigid)) + 1
    print(
        f"dominant order: flexible {top_f} ({flexible.max() * 1e6:.2f} um), rigid {top_r} "
        f"({rigid.max() * 1e6:.2f} um); round(f C / V) = {expected}"
    )
    assert top_f == expected
    assert top_r != expected
    assert flexible[expected - 1] > 3 * rigid[expected - 1]


def test_bad_mode_config_is_named() -> None:
    import yaml

    doc = yaml.safe_load((ROOT / "config" / "wheelset_flexible.yaml").read_text())
    section = doc["/**"]["ros__parameters"]["dynamics"]
    section["flexible"]["modes"]["torsional"]["frequency_hz"] = -1.0
    with pytest.raises(ConfigError, match=r"torsional\.frequency_hz"):
        load_model(section)
    section["flexible"]["modes"]["torsional"]["frequency_hz"] = 50.05
    section["flexible"]["modes"]["torsional"]["shape_left"] = [0.0, 1.0]
    with pytest.raises(ConfigError, match="shape_left"):
        load_model(section)
