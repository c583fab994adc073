"""Dynamics: the P2 mode of the wheelset-sleeper system in the normal-force FRF (seed Eq. 3-4)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.physics.contact.hertz import normal_stiffness
from polywear_ros.physics.dynamics import frequency_response, load_model

ROOT = Path(__file__).resolve().parents[1]


def _independent_p2_hz(model) -> float:
    """Lower eigenfrequency of the vertical 2-DOF wheelset/sleeper system (Hertz in series)."""
    q = model.parameters
    m_w, m_s = q["wheelset.mass_kg"], q["sleeper.mass_kg"]
    n0 = m_w * 9.81 / 2 + q["primary.preload_n"]
    r0 = q["wheelset.radius_m"]
    A = 1 / (2 * r0)
    B = 0.5 * (1 / q["contact.rail_crown_radius_m"] + 1 / q["contact.wheel_transverse_radius_m"])
    k_h = 2 * normal_stiffness(n0, A, B, 2.1e11, 0.3)  # two wheels
    k_p = 2 * q["primary.kz_npm"]
    k_b = q["ballast.kz_npm"]
    K = np.array([[k_p + k_h, -k_h], [-k_h, k_h + k_b]])
    M = np.diag([m_w, m_s])
    w2 = np.linalg.eigvals(np.linalg.solve(M, K)).real
    return float(np.sqrt(w2.min()) / (2 * np.pi))


def _peak_hz(model, speed_mps: float) -> float:
    f = np.arange(10.0, 120.0, 0.01)
    h = frequency_response(model, speed_mps, f, "rail_vertical", ["normal_force"])
    amp = np.abs(h["normal_force"])
    assert amp.shape == (2, f.size)
    assert np.allclose(amp[0], amp[1])  # symmetric input, symmetric wheelset
    return float(f[np.argmax(amp[0])])


def _rigid_contact_hz(model) -> float:
    """Seed Eq. 3-4: sqrt(k_ballast / (m_wheelset + m_sleeper)) / (2 pi), contact rigid."""
    q = model.parameters
    return math.sqrt(q["ballast.kz_npm"] / (q["wheelset.mass_kg"] + q["sleeper.mass_kg"])) / (
        2 * math.pi
    )


def test_p2_table_3_1() -> None:
    """Seed 3.3.3: 59 Hz by Eq. 3-4 (rigid contact); with the Hertz springs it is lower."""
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    peak = _peak_hz(model, 120 / 3.6)
    independent = _independent_p2_hz(model)
    print(
        f"Table 3-1: FRF peak {peak:.2f} Hz, independent 2-DOF {independent:.2f} Hz, "
        f"Eq. 3-4 (rigid contact) {_rigid_contact_hz(model):.2f} Hz"
    )
    assert peak == pytest.approx(independent, rel=0.02)
    assert 53.0 <= peak <= 62.0


def test_p2_table_6_1() -> None:
    """Seed 6.3.2: 27.8 Hz at 70 km/h.

    The ballast damping of Table 6-1 (1.9e5 N s/m on a 1.5e8 N/m track) gives the mode a
    damping ratio of about 0.15, which moves the peak of |N / z_irr| (N carries the ballast
    dashpot force, a numerator k + i c omega) about 2.4 % above the undamped eigenfrequency.
    With the damping scaled by 0.1 the peak lies on the eigenfrequency within 2 % (and 0.1 %).
    """
    model = load_model(ROOT / "config" / "wheelset_table6_1.yaml")
    peak = _peak_hz(model, 70 / 3.6)
    independent = _independent_p2_hz(model)
    light = model.with_parameters(ballast__cz_nspm=1.9e4, primary__cz_nspm=4.0e3)
    peak_light = _peak_hz(light, 70 / 3.6)
    print(
        f"Table 6-1: FRF peak {peak:.2f} Hz (damping x0.1: {peak_light:.2f} Hz), independent "
        f"2-DOF {independent:.2f} Hz, Eq. 3-4 (rigid contact) {_rigid_contact_hz(model):.2f} Hz"
    )
    assert 27.8 - 1.5 <= peak <= 27.8 + 1.5
    assert peak == pytest.approx(independent, rel=0.03)
    assert peak_light == pytest.approx(independent, rel=0.02)
    assert peak_light == pytest.approx(independent, rel=0.001)
