"""Instantaneous-wear FRF by speed sweep (seed 3.3.3, Figures 3-6 and 3-7), local KTH wear."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import frequency_response, load_model
from polywear_ros.programs.prediction.evolution import tendency_curve
from polywear_ros.programs.prediction.studies import local_wear_frf, tendency, wear_frf_sweep

ROOT = Path(__file__).resolve().parents[1]
V70 = 70.0 / 3.6


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "wheelset_table3_1.yaml")


@pytest.fixture(scope="module")
def p2_hz(model) -> float:
    """The model's own P2 frequency: the peak of its normal-force FRF to the OOR (56.5 Hz)."""
    f = np.arange(40.0, 80.0, 0.01)
    h = frequency_response(model, V70, f, "oor", ["normal_force"])["normal_force"][0]
    return float(f[np.argmax(np.abs(h))])


@pytest.fixture(scope="module")
def sweep(model):
    """The seed's sweep (C/5, 10 um) from 30 to 90 Hz in 2 Hz steps."""
    return wear_frf_sweep(model, "oor", np.arange(30.0, 91.0, 2.0), progress=False)


def test_p2_of_the_model(p2_hz) -> None:
    assert p2_hz == pytest.approx(56.5, abs=0.5)


def test_wear_frf_peaks_at_p2_with_the_phase_turning_through_90(sweep, p2_hz) -> None:
    peak = sweep.peak_hz()
    print(f"wear FRF peak {peak:.2f} Hz (model P2 {p2_hz:.2f} Hz, seed 59 Hz)")
    assert 0.93 * p2_hz <= peak <= 1.10 * p2_hz
    crossings = sweep.phase_crossing_hz(90.0)
    assert crossings.size == 1
    assert crossings[0] == pytest.approx(p2_hz, abs=2.0)
    phase = dict(zip(sweep.frequencies_hz, sweep.phase_deg, strict=True))
    assert 135.0 < phase[40.0] < 225.0  # below P2: grows (seed: 6..59 Hz)
    assert phase[80.0] < 45.0 or phase[80.0] > 315.0  # above P2: diminishes
    # the turn of the phase around P2 is about 90 degrees each side within +-10 Hz
    assert phase[46.0] - phase[66.0] > 90.0


def test_boundary_order_at_70_kmh_is_f2_c_over_v(sweep, model) -> None:
    curve = tendency_curve(sweep.frequencies_hz, sweep.frf)
    assert curve.boundary_frequencies_hz.size == 1
    f2 = float(curve.boundary_frequencies_hz[0])
    circ = 2 * math.pi * model.parameters["wheelset.radius_m"]
    orders = curve.orders_at_speed(V70, circ, 40)
    # the linearized per-order FRF at the running speed (an independent route) switches from
    # growing to diminishing at the same order within 1
    o = np.arange(1, 41)
    h = local_wear_frf(model, V70, V70 * o / circ).frf
    grows = -h.real > 0
    last_growing = int(o[(o < 20) & grows].max())
    print(
        f"f2 = {f2:.2f} Hz, boundary order {orders.boundary_orders[0]:.2f} (seed 12), last "
        f"growing order of the linearized FRF {last_growing}"
    )
    assert abs(orders.boundary_orders[0] - f2 * circ / V70) < 1e-9
    assert abs(last_growing + 0.5 - f2 * circ / V70) <= 1.0
    assert orders.dominant_growing_order in (10, 11)  # seed: 11


def test_linearized_local_wear_frf_is_the_small_amplitude_sweep(model) -> None:
    f = np.arange(30.0, 51.0, 4.0)  # V = f C / 5 <= 39 m/s: every sliding element is mild
    small = wear_frf_sweep(model, "oor", f, amplitude_m=1e-6, progress=False)
    for fi, v, h in zip(f, small.speed_mps, small.frf, strict=True):
        lin = local_wear_frf(model, float(v), [fi]).frf[0]
        assert abs(lin - h) / abs(h) < 0.01, fi
    rail = wear_frf_sweep(model, "rail_vertical", f[:2], amplitude_m=1e-6, progress=False)
    for fi, v, h in zip(f[:2], rail.speed_mps, rail.frf, strict=True):
        lin = local_wear_frf(model, float(v), [fi], "rail_vertical").frf[0]
        assert abs(lin - h) / abs(h) < 0.02, fi


def test_sweep_rejects_a_wavelength_that_does_not_divide_the_circumference(model) -> None:
    with pytest.raises(InputError, match="wavelength_m"):
        wear_frf_sweep(model, "oor", [50.0], wavelength_m=0.7, progress=False)
    with pytest.raises(InputError, match="excitation"):
        wear_frf_sweep(model, "lateral", [50.0], progress=False)


@pytest.mark.slow
def test_full_tendency_to_500_hz(model) -> None:
    st = tendency(model, fmax_hz=500.0, progress=False)
    b = st.curve.boundary_frequencies_hz
    assert b[1] == pytest.approx(56.5, abs=3.0)  # seed 59 Hz
    assert 190.0 < b[2] < 240.0  # seed 223 Hz
    assert st.speeds[0].dominant_growing_order in (10, 11)
