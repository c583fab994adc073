"""Dynamics: the RK4 loop conserves the energy of the undamped free vibration."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from polywear_ros.physics.dynamics import load_model, simulate, static_equilibrium
from polywear_ros.physics.dynamics.models import wheelset_cosleeper as wc

ROOT = Path(__file__).resolve().parents[1]


def test_energy_of_undamped_free_vibration_is_conserved() -> None:
    """Released from a static extra load of 20 kN: 1 s of free vibration, Hertz contact.

    All damping and the friction (creep forces) are zero; the energy counts the kinetic energy,
    the springs, the Hertz potential 0.4 C_H delta^2.5 and the constant forces' potential.
    """
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml").with_parameters(
        primary__cz_nspm=0.0,
        ballast__cz_nspm=0.0,
        ballast__cy_nspm=0.0,
        ballast__croll_nmsprad=0.0,
        contact__friction=0.0,
    )
    speed = 120 / 3.6
    p = model.parameter_vector(speed)
    y0 = static_equilibrium(model, p).copy()
    k_h = 1.5 * p[wc.P_CH] * np.sqrt(p[wc.P_DELTA0])
    stiffness = np.array([[2 * p[wc.P_KZ] + 2 * k_h, -2 * k_h], [-2 * k_h, 2 * k_h + p[wc.P_KBZ]]])
    y0[[wc.Z_W, wc.Z_S]] = np.linalg.solve(stiffness, [-20e3, 0.0])
    result = simulate(model, speed, speed * 1.0, initial_state=y0, dt_s=1e-4)
    energy = wc.mechanical_energy(model, result.state, p)
    drift = np.max(np.abs(energy - energy[0])) / energy[0]
    print(f"free vibration energy {energy[0]:.4f} J, largest relative change {drift:.2e}")
    assert energy[0] > 0.1
    assert drift < 1e-3
    # it did vibrate: the wheelset passes through the static position
    assert result.state[:, wc.Z_W].max() > 0.5 * abs(y0[wc.Z_W])


def test_energy_drift_converges_with_the_step() -> None:
    """Lateral and roll release (excites the 590-680 Hz roll modes): RK4 order convergence."""
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml").with_parameters(
        primary__cz_nspm=0.0,
        ballast__cz_nspm=0.0,
        ballast__cy_nspm=0.0,
        ballast__croll_nmsprad=0.0,
        contact__friction=0.0,
    )
    speed = 120 / 3.6
    p = model.parameter_vector(speed)
    drifts = []
    for dt in (1e-4, 5e-5, 2.5e-5):
        y0 = static_equilibrium(model, p).copy()
        y0[wc.Y_W] = 1e-4
        y0[wc.ROLL_W] = 1e-5
        result = simulate(model, speed, speed * 0.5, initial_state=y0, dt_s=dt)
        energy = wc.mechanical_energy(model, result.state, p)
        drifts.append(np.max(np.abs(energy - energy[0])) / energy[0])
    print("drift over 0.5 s at dt = 1e-4, 5e-5, 2.5e-5 s:", drifts)
    assert drifts[1] < drifts[0] / 10
    assert drifts[2] < drifts[1] / 10
    assert drifts[2] < 1e-3
