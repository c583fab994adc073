"""Speed profiles in the dynamics: SpeedProfile, simulate(speed_profile=...), the drive torque.

References: closed forms of uniformly accelerated motion (distance v0 t + a t^2 / 2), pure rolling
omega = V / r0, Newton's second law for the vehicle mass per axle (sum Fx = M a, M = 2 N0 / g from
the parameters), and the energy balance of the drive (work of T omega = change of kinetic
energy + creep losses), integrated here in plain numpy (docs/decisions.md D23).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import SpeedProfile, load_model, simulate

CONFIG = Path(__file__).resolve().parents[1] / "config"
KMH = 1.0 / 3.6
RATE = 2000.0  # Hz, output rate of the runs (the step stays 1e-4 s)


@pytest.fixture(scope="module")
def model():
    return load_model(CONFIG / "wheelset_table3_1.yaml")


def _vehicle_mass(model) -> float:
    """M = 2 N0 / g with N0 = m g / 2 + P, from the parameter file (independent of the model)."""
    q = model.parameters
    return q["wheelset.mass_kg"] + 2.0 * q["primary.preload_n"] / q["gravity_mps2"]


def _spin_inertia(model) -> float:
    q = model.parameters
    return q["wheelset.iyy_kgm2"] + q["drive.motor_inertia_kgm2"]


@pytest.fixture(scope="module")
def ramp_run(model):
    """40 -> 100 km/h in 10 s (a = 1.667 m/s^2), the run as long as the ramp."""
    v0, v1, duration = 40.0 * KMH, 100.0 * KMH, 10.0
    profile = SpeedProfile.ramp(v0, v1, duration)
    distance = 0.5 * (v0 + v1) * duration
    result = simulate(model, v0, distance, output_rate_hz=RATE, speed_profile=profile)
    return result, v0, (v1 - v0) / duration


@pytest.fixture(scope="module")
def braking_run(model):
    """100 -> 30 km/h in 10 s (a = -1.944 m/s^2)."""
    v0, v1, duration = 100.0 * KMH, 30.0 * KMH, 10.0
    profile = SpeedProfile.ramp(v0, v1, duration)
    distance = 0.5 * (v0 + v1) * duration
    result = simulate(model, v0, distance, output_rate_hz=RATE, speed_profile=profile)
    return result, v0, (v1 - v0) / duration


# --- SpeedProfile ---------------------------------------------------------------------------


def test_ramp_distance_and_speed_are_the_closed_forms():
    v0, v1, hold0, ramp, hold1 = 10.0, 25.0, 2.0, 5.0, 3.0
    profile = SpeedProfile.ramp(v0, v1, ramp, hold_before_s=hold0, hold_after_s=hold1)
    a = (v1 - v0) / ramp
    t = np.array([0.0, 1.0, 2.0, 4.5, 7.0, 9.0, 12.0])
    tau = np.clip(t - hold0, 0.0, ramp)
    expected_v = v0 + a * tau
    expected_s = (
        v0 * np.minimum(t, hold0)
        + v0 * tau
        + 0.5 * a * tau**2
        + v1 * np.maximum(t - hold0 - ramp, 0.0)
    )
    np.testing.assert_allclose(profile.speed_at(t), expected_v, rtol=1e-14)
    np.testing.assert_allclose(profile.distance_at(t), expected_s, rtol=1e-14)
    assert profile.distance_at(4.5) == pytest.approx(20.0 + 10.0 * 2.5 + 0.5 * 3.0 * 2.5**2)
    for d in (0.0, 5.0, 20.0, 60.0, 150.0):
        t_d = profile.time_at_distance(d)
        assert profile.distance_at(t_d) == pytest.approx(d, abs=1e-9)


def test_samples_window_keeps_the_piece():
    profile = SpeedProfile.samples([0.0, 1.0, 3.0], [10.0, 12.0, 8.0])
    piece = profile.window(0.5, 2.0)
    np.testing.assert_allclose(piece.time_s, [0.0, 0.5, 1.5])
    np.testing.assert_allclose(piece.speed_mps, [11.0, 12.0, 10.0])
    assert piece.distance_at(1.5) == pytest.approx(
        profile.distance_at(2.0) - profile.distance_at(0.5)
    )


@pytest.mark.parametrize(
    ("times", "speeds", "name"),
    [
        ([0.0, 1.0, 1.0], [10.0, 11.0, 12.0], "speed_profile.time_s"),
        ([0.0, 2.0, 1.0], [10.0, 11.0, 12.0], "speed_profile.time_s"),
        ([0.5, 1.0], [10.0, 11.0], "speed_profile.time_s"),
        ([0.0, 1.0], [10.0, 0.0], "speed_profile.speed_mps"),
        ([0.0, 1.0], [10.0, -3.0], "speed_profile.speed_mps"),
        ([0.0, 1.0], [10.0, math.nan], "speed_profile.speed_mps"),
        ([0.0, math.nan], [10.0, 11.0], "speed_profile.time_s"),
        ([0.0, 1.0], [10.0], "speed_profile.speed_mps"),
    ],
)
def test_bad_profiles_are_refused_naming_the_input(times, speeds, name):
    with pytest.raises(InputError) as info:
        SpeedProfile.samples(times, speeds)
    assert info.value.input_name == name


@pytest.mark.parametrize(
    ("args", "name"),
    [
        ((0.0, 10.0, 1.0), "speed_profile.v0_mps"),
        ((10.0, math.nan, 1.0), "speed_profile.v1_mps"),
        ((10.0, 20.0, 0.0), "speed_profile.duration_s"),
        ((10.0, 20.0, 1.0, -1.0), "speed_profile.hold_before_s"),
    ],
)
def test_bad_ramps_are_refused_naming_the_input(args, name):
    with pytest.raises(InputError) as info:
        SpeedProfile.ramp(*args)
    assert info.value.input_name == name


def test_simulate_refuses_a_profile_that_does_not_start_at_the_speed(model):
    profile = SpeedProfile.ramp(10.0, 12.0, 1.0)
    with pytest.raises(InputError) as info:
        simulate(model, 11.0, 5.0, speed_profile=profile)
    assert info.value.input_name == "speed_mps"
    with pytest.raises(InputError) as info:
        simulate(model, 10.0, 5.0, speed_profile=[(0.0, 10.0)])
    assert info.value.input_name == "speed_profile"


# --- simulate with a profile ----------------------------------------------------------------


def test_zero_acceleration_is_the_constant_speed_run_bit_for_bit(model):
    oor = {"1L": 1e-4 * np.sin(3.0 * np.linspace(0.0, 2.0 * np.pi, 64, endpoint=False))}
    plain = simulate(model, 20.0, 8.0, oor=oor, traction_torque_nm=300.0)
    profile = SpeedProfile.samples([0.0, 0.1, 0.25, 5.0], [20.0, 20.0, 20.0, 20.0])
    run = simulate(model, 20.0, 8.0, oor=oor, traction_torque_nm=300.0, speed_profile=profile)
    assert np.array_equal(run.time_s, plain.time_s)
    assert np.array_equal(run.state, plain.state)
    assert np.array_equal(run.distance_m, plain.distance_m)
    for wid in model.wheel_ids:
        assert np.array_equal(run.contact[wid].normal_force_n, plain.contact[wid].normal_force_n)
        assert np.array_equal(
            run.contact[wid].creepage_longitudinal, plain.contact[wid].creepage_longitudinal
        )
    assert np.array_equal(run.speed_mps, np.full(plain.time_s.size, 20.0))
    assert plain.speed_mps == 20.0
    assert np.array_equal(run.drive_torque_nm, np.full(plain.time_s.size, 300.0))


def test_ramp_distance_is_the_analytic_integral(ramp_run):
    result, v0, a = ramp_run
    t = result.time_s
    assert t[-1] == pytest.approx(10.0)
    np.testing.assert_allclose(result.distance_m, v0 * t + 0.5 * a * t**2, rtol=1e-12, atol=1e-9)
    np.testing.assert_allclose(result.speed_mps, v0 + a * t, rtol=1e-12)
    assert result.distance_m[-1] == pytest.approx(0.5 * (40.0 + 100.0) * KMH * 10.0, rel=1e-12)


def test_ramp_drive_torque_is_newtons_law(model, ramp_run):
    result, _, a = ramp_run
    r0 = model.parameters["wheelset.radius_m"]
    expected = r0 * _vehicle_mass(model) * a + _spin_inertia(model) * a / r0
    np.testing.assert_allclose(result.drive_torque_nm, expected, rtol=1e-12)
    assert expected > 0.0


def test_ramp_rolls_with_the_speed_and_the_creep_force_is_m_a(model, ramp_run):
    result, _, a = ramp_run
    r0 = model.parameters["wheelset.radius_m"]
    late = result.time_s > 3.0  # after the start transient of the torque step
    omega = result.state[:, model.spin_rate_index]
    slip = omega[late] * r0 / result.speed_mps[late] - 1.0
    assert np.max(np.abs(slip)) < 5e-3
    assert np.all(slip > 0.0)  # traction: the wheel turns faster than it rolls
    fx = sum(result.contact[w].force_longitudinal_n for w in model.wheel_ids)
    np.testing.assert_allclose(fx[late], _vehicle_mass(model) * a, rtol=0.02)
    for w in model.wheel_ids:
        assert np.all(result.contact[w].creepage_longitudinal[late] < 0.0)  # traction < 0


def test_ramp_energy_balance(model, ramp_run):
    """Work of the drive torque = kinetic energy change (translation + spin) + creep losses."""
    result, _, _ = ramp_run
    t = result.time_s
    v = result.speed_mps
    omega = result.state[:, model.spin_rate_index]
    work = np.trapezoid(result.drive_torque_nm * omega, t)
    mass, inertia = _vehicle_mass(model), _spin_inertia(model)
    kinetic = 0.5 * mass * (v[-1] ** 2 - v[0] ** 2) + 0.5 * inertia * (
        omega[-1] ** 2 - omega[0] ** 2
    )
    loss_power = np.zeros_like(t)
    for w in model.wheel_ids:
        c = result.contact[w]
        # slip velocity of the wheel on the rail V xi against the creep force on the wheel
        loss_power -= v * (c.force_longitudinal_n * c.creepage_longitudinal)
    losses = np.trapezoid(loss_power, t)
    assert losses > 0.0
    assert work == pytest.approx(kinetic + losses, rel=0.02)


def test_braking_torque_is_negative_and_the_creepage_flips(model, ramp_run, braking_run):
    brake, _, a = braking_run
    assert a < 0.0
    assert np.all(brake.drive_torque_nm < 0.0)
    late = brake.time_s > 3.0
    fx = sum(brake.contact[w].force_longitudinal_n for w in model.wheel_ids)
    np.testing.assert_allclose(fx[late], _vehicle_mass(model) * a, rtol=0.02)
    traction, _, _ = ramp_run
    for w in model.wheel_ids:
        assert np.all(brake.contact[w].creepage_longitudinal[late] > 0.0)  # braking > 0
        assert np.all(traction.contact[w].creepage_longitudinal[traction.time_s > 3.0] < 0.0)
    assert brake.distance_m[-1] == pytest.approx(0.5 * (100.0 + 30.0) * KMH * 10.0, rel=1e-12)


def test_knots_off_the_output_grid_move_to_the_nearest_sample(model):
    profile = SpeedProfile.samples([0.0, 0.10031, 0.3], [15.0, 16.0, 16.0])
    result = simulate(model, 15.0, 6.0, output_rate_hz=1000.0, speed_profile=profile)
    # the knot at 0.10031 s moves to the sample 0.100 s, with the profile's speed there
    v_knot = 15.0 + 0.1 / 0.10031
    t = result.time_s
    expected = np.interp(t, [0.0, 0.1, 0.3], [15.0, v_knot, 16.0])
    np.testing.assert_allclose(result.speed_mps, expected, rtol=1e-12)
    a1, a2 = (v_knot - 15.0) / 0.1, (16.0 - v_knot) / 0.2
    t1 = np.minimum(t, 0.1)
    t2 = np.clip(t - 0.1, 0.0, 0.2)
    s = 15.0 * t1 + 0.5 * a1 * t1**2 + v_knot * t2 + 0.5 * a2 * t2**2
    s += 16.0 * np.maximum(t - 0.3, 0.0)
    np.testing.assert_allclose(result.distance_m, s, rtol=1e-12, atol=1e-12)
    assert abs(result.speed_mps[-1] - 16.0) < 1e-12


def _parameter_mass_per_axle(model) -> float:
    """The vehicle mass per axle from the parameter file, written out per model."""
    q = model.parameters
    if model.name == "locomotive":
        total = q["carbody.mass_kg"] + 2.0 * q["bogie.mass_kg"]
        total += 4.0 * (q["wheelset.mass_kg"] + q["motor.mass_kg"])
        return total / 4.0
    return _vehicle_mass(model)


@pytest.mark.parametrize(
    ("config", "duration_s", "settled_s"),
    [("locomotive.yaml", 4.0, 2.0), ("wheelset_flexible.yaml", 3.0, 2.0)],
)
def test_other_models_accelerate_by_newtons_law(config, duration_s, settled_s):
    """15 m/s + 1 m/s^2: sum of the creep forces of every wheel = M a, omega = V / r0."""
    model = load_model(CONFIG / config)
    v0, a = 15.0, 1.0
    profile = SpeedProfile.ramp(v0, v0 + a * duration_s, duration_s)
    result = simulate(
        model, v0, profile.distance_at(duration_s), output_rate_hz=1000.0, speed_profile=profile
    )
    mass = _parameter_mass_per_axle(model)
    assert model.vehicle_mass_per_axle_kg == pytest.approx(mass, rel=1e-12)
    late = result.time_s >= settled_s
    fx = sum(c.force_longitudinal_n for c in result.contact.values())
    np.testing.assert_allclose(fx[late], len(model.spin_rate_indices) * mass * a, rtol=0.01)
    r0 = model.parameters["wheelset.radius_m"]
    for i in model.spin_rate_indices:
        slip = result.state[late, i] * r0 / result.speed_mps[late] - 1.0
        assert np.max(np.abs(slip)) < 5e-3


@pytest.mark.parametrize(
    "config",
    [
        "wheelset_table3_1.yaml",
        "wheelset_flexible.yaml",
        "wheelset_flexible_track.yaml",
        "locomotive.yaml",
    ],
)
def test_every_model_runs_a_constant_profile_bit_for_bit(config):
    """Every model: the drive properties from its parameters, and a = 0 is the plain run."""
    model = load_model(CONFIG / config)
    q = model.parameters
    rotor = "motor.rotor_inertia_on_axle_kgm2" if model.name == "locomotive" else None
    inertia = q["wheelset.iyy_kgm2"] + q[rotor or "drive.motor_inertia_kgm2"]
    assert model.spin_inertia_kgm2 == pytest.approx(inertia, rel=1e-12)
    assert model.vehicle_mass_per_axle_kg == pytest.approx(_parameter_mass_per_axle(model))
    speed, distance = 20.0, 1.0
    plain = simulate(model, speed, distance, traction_torque_nm=150.0, output_rate_hz=1000.0)
    profile = SpeedProfile.ramp(speed, speed, 0.02, hold_after_s=0.01)
    run = simulate(
        model,
        speed,
        distance,
        traction_torque_nm=150.0,
        output_rate_hz=1000.0,
        speed_profile=profile,
    )
    assert np.array_equal(run.state, plain.state)
    for w in model.wheel_ids:
        assert np.array_equal(
            run.contact[w].force_longitudinal_n, plain.contact[w].force_longitudinal_n
        )
