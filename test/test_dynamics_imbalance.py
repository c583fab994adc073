"""Wheelset imbalance (docs/decisions.md D60): an order-1 rotating force U omega^2.

Independent numbers: the steady-state contact force at the rotation frequency against a
plain-numpy two-mass (wheelset on the linearised Hertz spring, sleeper on the ballast, the
primary suspension to the fixed frame) transmissibility of the Table 3-1 parameters; the v^2
scaling; the order spectrum over the rolling angle; and bit-for-bit identity with the balanced
wheelset.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.dynamics import frequency_response, load_model, simulate
from polywear_ros.physics.dynamics.linearize import static_equilibrium
from polywear_ros.physics.dynamics.parameters import P_CH, P_DELTA0

CONFIG = "config/wheelset_table3_1.yaml"
SPEED = 70.0 / 3.6  # m/s
SETTLE_S = 1.0  # the transient of the start decays well within 1 s (ballast damping)


@pytest.fixture(scope="module")
def model():
    return load_model(CONFIG)


def _run(model, speed: float, seconds: float = 2.5):
    return simulate(model, speed, speed * seconds, dt_s=1e-4, output_rate_hz=2000.0)


def _order1(result, phase: float) -> tuple[float, float, float]:
    """Least-squares (mean, sin, cos) of N_L + N_R on sin/cos(phi + phase) after settling."""
    n = result.contact["1L"].normal_force_n + result.contact["1R"].normal_force_n
    phi = result.contact["1L"].rolling_angle_rad
    sel = result.time_s > SETTLE_S
    a = np.stack([np.ones(sel.sum()), np.sin(phi[sel] + phase), np.cos(phi[sel] + phase)], 1)
    coef, *_ = np.linalg.lstsq(a, n[sel], rcond=None)
    return float(coef[0]), float(coef[1]), float(coef[2])


def _two_mass_transmissibility(model, omega: float) -> complex:
    """Contact force (sum of both wheels, compression +) per unit upward force on the axle.

    Plain numpy: wheelset mass m_w on 2 primary springs/dampers to a fixed frame and on the
    two Hertz contacts (linearised, k_H = 2 * 1.5 C_H delta_0^0.5) to the sleeper m_s on the
    ballast k_b, c_b; harmonic response at omega.
    """
    q = model.parameters
    p = model.parameter_vector(SPEED)
    k_h = 2.0 * 1.5 * p[P_CH] * math.sqrt(p[P_DELTA0])
    k_p = 2.0 * q["primary.kz_npm"]
    c_p = 2.0 * q["primary.cz_nspm"]
    k_b = q["ballast.kz_npm"]
    c_b = q["ballast.cz_nspm"]
    m_w = q["wheelset.mass_kg"]
    m_s = q["sleeper.mass_kg"]
    w = omega
    k = np.array(
        [
            [k_p + 1j * w * c_p + k_h - m_w * w * w, -k_h],
            [-k_h, k_h + k_b + 1j * w * c_b - m_s * w * w],
        ]
    )
    z_w, z_s = np.linalg.solve(k, np.array([1.0, 0.0], dtype=complex))
    return complex(k_h * (z_s - z_w))


def test_zero_imbalance_is_bit_for_bit(model) -> None:
    # the default (keys absent) against an explicit 0 with a non-zero phase: the phase must not
    # matter and the term must be skipped, not added as 0 * sin(...)
    assert model.parameters["wheelset.imbalance_kg_m"] == 0.0
    explicit = model.with_parameters(
        wheelset__imbalance_kg_m=0.0, wheelset__imbalance_phase_rad=1.3
    )
    rng = np.random.default_rng(3)
    oor = {w: 2e-5 * rng.standard_normal(64) for w in model.wheel_ids}
    a = simulate(model, SPEED, 5.0, oor=oor, dt_s=1e-4, output_rate_hz=5000.0)
    b = simulate(explicit, SPEED, 5.0, oor=oor, dt_s=1e-4, output_rate_hz=5000.0)
    assert np.array_equal(a.state, b.state)
    for w in model.wheel_ids:
        assert np.array_equal(a.contact[w].normal_force_n, b.contact[w].normal_force_n)


def test_contact_force_equals_u_omega2_times_the_two_mass_transmissibility(model) -> None:
    u, phase = 2.0, 0.7  # kg m, rad (a large imbalance, still linear: 2 kN against 245 kN)
    result = _run(
        model.with_parameters(wheelset__imbalance_kg_m=u, wheelset__imbalance_phase_rad=phase),
        SPEED,
    )
    _, c_sin, c_cos = _order1(result, phase)
    omega = SPEED / model.parameters["wheelset.radius_m"]
    force = u * omega**2  # the hand number: 1.94 kN at 70 km/h on r0 = 0.625 m
    t = _two_mass_transmissibility(model, omega)
    # the force on the axle is +F sin(phi + phase) (up); the contact force is T times it
    assert math.hypot(c_sin, c_cos) == pytest.approx(force * abs(t), rel=0.01)
    assert math.atan2(c_cos, c_sin) == pytest.approx(np.angle(t), abs=0.01)
    # an upward pull unloads the rails: the contact force is least with the mass on top
    assert c_sin < 0.0
    assert 0.9 < abs(t) < 1.0  # most of the force goes through the stiff contact and track


def test_force_scales_with_speed_squared(model) -> None:
    u = 2.0
    imb = model.with_parameters(wheelset__imbalance_kg_m=u)
    amplitudes = []
    for kmh in (50.0, 100.0):
        v = kmh / 3.6
        _, c_sin, c_cos = _order1(_run(imb, v), 0.0)
        omega = v / model.parameters["wheelset.radius_m"]
        amplitudes.append((math.hypot(c_sin, c_cos), abs(_two_mass_transmissibility(imb, omega))))
    (a1, t1), (a2, t2) = amplitudes
    assert a2 / a1 == pytest.approx(4.0 * t2 / t1, rel=0.005)
    assert a2 / a1 == pytest.approx(4.0, rel=0.03)  # quasi-static: T barely changes below 15 Hz


def test_dominant_order_of_the_contact_force_is_one(model) -> None:
    result = _run(model.with_parameters(wheelset__imbalance_kg_m=0.5), SPEED, seconds=3.0)
    phi = result.contact["1L"].rolling_angle_rad
    n = result.contact["1L"].normal_force_n
    sel = result.time_s > SETTLE_S
    revs = int((phi[sel][-1] - phi[sel][0]) // (2.0 * math.pi))
    grid = phi[sel][0] + np.arange(revs * 64) * (2.0 * math.pi / 64)
    spectrum = np.abs(np.fft.rfft(np.interp(grid, phi[sel], n[sel] - n[sel].mean())))
    orders = np.arange(spectrum.size) / revs
    dominant = orders[np.argmax(spectrum)]
    assert dominant == 1.0
    others = spectrum[(orders != 1.0) & (orders > 0.0)]
    assert others.max() < 0.02 * spectrum.max()


@pytest.mark.parametrize(
    ("key", "value"),
    [("imbalance_kg_m", -0.1), ("imbalance_kg_m", math.inf), ("imbalance_phase_rad", math.nan)],
)
def test_bad_imbalance_is_rejected_with_its_name(model, key: str, value: float) -> None:
    with pytest.raises(ConfigError, match=rf"dynamics\.wheelset\.{key}"):
        model.with_parameters(**{f"wheelset__{key}": value})


def test_flexible_wheelset_takes_the_same_imbalance() -> None:
    # wheelset_flexible shares the rigid wheelset's force balance: with U = 0 it is unchanged
    # bit for bit, and with U the contact force at order 1 is U omega^2 times the static split
    # between the primary springs (2 kz = 5.8 MN/m) and the contact and track in series (above
    # 300 MN/m): between 0.95 and 1 of U omega^2 (hand bound, quasi-static at 6.9 Hz)
    base = load_model("config/wheelset_flexible.yaml")
    zero = base.with_parameters(wheelset__imbalance_kg_m=0.0, wheelset__imbalance_phase_rad=2.0)
    a = simulate(base, SPEED, 2.0, dt_s=1e-4, output_rate_hz=5000.0)
    b = simulate(zero, SPEED, 2.0, dt_s=1e-4, output_rate_hz=5000.0)
    assert np.array_equal(a.state, b.state)
    u = 2.0
    _, c_sin, c_cos = _order1(_run(base.with_parameters(wheelset__imbalance_kg_m=u), SPEED), 0.0)
    force = u * (SPEED / base.parameters["wheelset.radius_m"]) ** 2
    assert 0.95 * force < math.hypot(c_sin, c_cos) < force
    assert c_sin < 0.0


def test_linearised_imbalance_forcing_matches_the_two_mass_and_the_time_domain(model) -> None:
    # the FRF's "imbalance" input (unit U omega^2 on the axle, about the balanced wheelset)
    # at f = omega / 2 pi against the plain-numpy two-mass model and the simulated order 1
    u, phase = 2.0, -0.4
    imb = model.with_parameters(wheelset__imbalance_kg_m=u, wheelset__imbalance_phase_rad=phase)
    omega = SPEED / model.parameters["wheelset.radius_m"]
    h = frequency_response(imb, SPEED, [omega / (2.0 * math.pi)], "imbalance", ("normal_force",))
    h_sum = complex(h["normal_force"].sum(axis=0)[0])
    t = _two_mass_transmissibility(model, omega)
    assert abs(h_sum - t) < 0.01 * abs(t)
    _, c_sin, c_cos = _order1(_run(imb, SPEED), phase)
    # |H| U omega^2 sin(phi + phase + arg H) = U omega^2 (Re H sin + Im H cos)(phi + phase)
    assert c_sin == pytest.approx(u * omega**2 * h_sum.real, rel=0.01)
    assert c_cos == pytest.approx(u * omega**2 * h_sum.imag, abs=0.01 * u * omega**2)
    # the imbalance is a forcing: the balanced model's FRF to it is the same
    h0 = frequency_response(model, SPEED, [omega / (2.0 * math.pi)], "imbalance", ("normal_force",))
    assert np.array_equal(h0["normal_force"], h["normal_force"])


def test_imbalance_excitation_needs_a_model_with_the_imbalance() -> None:
    loco = load_model("config/locomotive.yaml")
    with pytest.raises(InputError, match="excitation"):
        frequency_response(loco, SPEED, [5.0], "imbalance", ("normal_force",))


def test_static_equilibrium_is_the_balanced_ones_unless_the_start_holds_the_force(model) -> None:
    # default: the imbalance is a forcing, not a static load; a run's start holds the force at
    # phi = 0 like a static load: z_w = F / (k_p + k_H k_b / (k_H + k_b)) by hand (F up)
    u = 2.0
    imb = model.with_parameters(
        wheelset__imbalance_kg_m=u, wheelset__imbalance_phase_rad=math.pi / 2
    )
    p = imb.parameter_vector(SPEED)
    balanced = static_equilibrium(model, model.parameter_vector(SPEED))
    assert np.array_equal(static_equilibrium(imb, p), balanced)
    held = static_equilibrium(imb, p, include_imbalance=True)
    q = model.parameters
    k_h = 2.0 * 1.5 * p[P_CH] * math.sqrt(p[P_DELTA0])
    k_series = k_h * q["ballast.kz_npm"] / (k_h + q["ballast.kz_npm"])
    omega = held[model.spin_rate_index]
    force = u * omega**2
    z_w = force / (2.0 * q["primary.kz_npm"] + k_series)
    assert held[2] - balanced[2] == pytest.approx(z_w, rel=0.01)  # state index 2: z of the wheelset
