"""Dynamics: static equilibrium (seed Table 3-1/6-1 wheel loads) and input validation."""

from __future__ import annotations

import math
import warnings
from pathlib import Path

import numpy as np
import pytest
import yaml

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.dynamics import load_model, model_names, simulate
from polywear_ros.physics.oor.profile import theta_grid

ROOT = Path(__file__).resolve().parents[1]
TABLE3 = ROOT / "config" / "wheelset_table3_1.yaml"
TABLE6 = ROOT / "config" / "wheelset_table6_1.yaml"


@pytest.mark.parametrize(
    ("path", "mass", "preload"),
    [
        (TABLE3, 3562.0, 105e3),  # seed Table 3-1
        (TABLE6, 4560.0, 89997.2),  # Table 6-1 wheelset, preload from Eq. 6-3 (112.364 kN)
    ],
)
def test_static_normal_force_is_weight_share_plus_preload(
    path: Path, mass: float, preload: float
) -> None:
    model = load_model(path)
    expected = mass * 9.81 / 2.0 + preload  # the sleeper is below the contact: not in N
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = simulate(model, 70 / 3.6, 2.0)
    for wid in ("1L", "1R"):
        assert result.static_normal_force_n[wid] == pytest.approx(expected, rel=1e-3)
        n = result.contact[wid].normal_force_n
        assert np.allclose(n, expected, rtol=1e-3)
        # rolling angle: pure rolling from 0
        phi = result.contact[wid].rolling_angle_rad
        assert phi[0] == 0.0
        assert phi[-1] == pytest.approx(result.time_s[-1] * (70 / 3.6) / 0.625, rel=1e-6)
    assert not result.contact_lost
    assert result.time_s.size == math.floor(2.0 / (70 / 3.6) * 5000 + 1e-9) + 1


def test_static_patch_near_seed_table_4_3() -> None:
    model = load_model(TABLE3)
    a, b = model.contact.patch(122e3)
    assert a == pytest.approx(8.6e-3, rel=0.05)
    assert b == pytest.approx(6.6e-3, rel=0.05)


def test_traction_equilibrium_gives_negative_creepage() -> None:
    model = load_model(TABLE3)
    result = simulate(model, 20.0, 2.0, traction_torque_nm=2.0e4)
    xi = result.contact["1L"].creepage_longitudinal
    fx = result.contact["1L"].force_longitudinal_n
    assert np.all(xi < 0)  # traction: xi_x < 0 (docs/conventions.md section 8)
    assert np.allclose(2 * fx * result.contact["1L"].rolling_radius_m, 2.0e4, rtol=1e-3)


def test_load_model_from_dict_and_errors(tmp_path: Path) -> None:
    document = yaml.safe_load(TABLE3.read_text())
    model = load_model(document)
    assert model.name == "wheelset_cosleeper"
    assert "wheelset_cosleeper" in model_names()
    section = document["/**"]["ros__parameters"]["dynamics"]
    with pytest.raises(InputError, match="model"):
        load_model({**section, "model": "no_such_model"})
    bad = {**section, "sleeper": {"mass_kg": -1.0, "ixx_kgm2": 128.0}}
    with pytest.raises(ConfigError, match=r"sleeper\.mass_kg"):
        load_model(bad)
    missing = {k: v for k, v in section.items() if k != "ballast"}
    with pytest.raises(ConfigError, match=r"ballast\."):
        load_model(missing)
    with pytest.raises(ConfigError, match="readable"):
        load_model(tmp_path / "none.yaml")


def test_simulate_rejects_bad_input() -> None:
    model = load_model(TABLE3)
    round_oor = np.zeros(64)
    with pytest.raises(InputError, match="speed_mps"):
        simulate(model, 0.0, 1.0)
    with pytest.raises(InputError, match="speed_mps"):
        simulate(model, -3.0, 1.0)
    with pytest.raises(InputError, match="dt_s"):
        simulate(model, 20.0, 1.0, dt_s=2e-4)
    with pytest.raises(InputError, match="distance_m"):
        simulate(model, 20.0, float("nan"))
    nan_oor = round_oor.copy()
    nan_oor[3] = np.nan
    with pytest.raises(InputError, match="oor"):
        simulate(model, 20.0, 1.0, oor={"1L": nan_oor})
    with pytest.raises(InputError, match="oor"):
        simulate(model, 20.0, 1.0, oor={"2L": round_oor})
    with pytest.raises(InputError, match="irregularity"):
        simulate(model, 20.0, 1.0, irregularity=object())
    with pytest.raises(InputError, match="output_rate_hz"):
        simulate(model, 20.0, 1.0, output_rate_hz=20000.0)
    with pytest.raises(InputError, match="model"):
        simulate("wheelset_cosleeper", 20.0, 1.0)


def test_large_step_allowed_explicitly_and_outputs_exact_rate() -> None:
    model = load_model(TABLE3)
    result = simulate(model, 20.0, 1.0, dt_s=2e-4, output_rate_hz=1000.0, allow_large_step=True)
    assert result.dt_s == pytest.approx(2e-4)
    result = simulate(
        model,
        20.0,
        1.0,
        dt_s=0.7e-4,
        output_rate_hz=5000.0,
        oor={"1R": 1e-6 * np.sin(3 * theta_grid(256))},
    )
    assert result.dt_s == pytest.approx(2e-4 / 3)  # 3 steps per 0.2 ms output period
    assert np.allclose(np.diff(result.time_s), 2e-4)


def test_equilibrium_at_the_start_of_a_raised_track() -> None:
    """A track starting 5 mm high: the start equilibrium stands on it (no jump, no lift-off)."""
    from polywear_ros.physics.excitation.track import TrackIrregularity

    model = load_model(TABLE3)
    x = np.arange(0.0, 30.0, 0.01)
    z = np.full_like(x, 5e-3)
    track = TrackIrregularity(x, z, z, 0 * x, 0 * x, spacing_m=0.01)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        result = simulate(model, 20.0, 20.0, irregularity=track)
    n = result.contact["1L"].normal_force_n
    assert np.ptp(n) < 1e-6 * n[0]  # at rest: no start transient
    # the frame is held in place: the primary springs take the 5 mm (less the small ballast and
    # Hertz compressions in series), kz * 5 mm more per wheel
    expected = model.static_normal_force_n + 2.9e6 * 5e-3
    assert n[0] == pytest.approx(expected, rel=3e-3)
    assert n[0] < expected


@pytest.mark.parametrize(
    "offsets", [(-0.031, -0.029, 0.006, 0.009), (-0.01,) * 4, (0.009, 0.009, 0.0, 0.005)]
)
def test_equilibrium_on_worn_axles_rolls_on_their_radius(offsets: tuple[float, ...]) -> None:
    """A constant OOR r0 offset_N per axle (worn wheels): axle N spins at V / (r0 (1 + offset_N)).

    Pure rolling (no torque: no longitudinal creep force) on the radius r0 + dr is the hand
    formula. In the first two cases the start guess V / r0 is a saturated creepage and no
    equilibrium was found before the rolling-radius restart of static_equilibrium.
    """
    from polywear_ros.physics.dynamics.linearize import static_equilibrium
    from polywear_ros.physics.dynamics.tables import oor_table

    model = load_model(ROOT / "config" / "locomotive.yaml")
    r0 = model.parameters["wheelset.radius_m"]
    v = 70 / 3.6
    oor = {w: np.full(64, r0 * offsets[int(w[0]) - 1]) for w in model.wheel_ids}
    p = model.parameter_vector(v, 0.0, None, 0.0, 1.0, 0.0)
    y = static_equilibrium(model, p, oor=oor_table(oor, model.wheel_ids))
    spins = y[np.array(model.spin_rate_indices)]
    np.testing.assert_allclose(spins, [v / (r0 * (1 + o)) for o in offsets], rtol=1e-6)
