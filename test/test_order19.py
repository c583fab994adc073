"""polywear study order19 (issue 16 item 5, docs/decisions.md D59)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError


@pytest.fixture(scope="module")
def loco():
    from polywear_ros.programs.studies.effects import locomotive_model

    return locomotive_model()


def test_nominal_rate_is_the_reproduce_rows(loco) -> None:
    """The study's rate at the nominal is the reproduce page's Table 5-1 row (same computation)."""
    from polywear_ros.programs.reproduce.entries import TABLE51
    from polywear_ros.programs.studies.order19 import order19_growth_db_per_1000km

    row = TABLE51.compute(False).values["rate1"]
    ours = order19_growth_db_per_1000km(loco, 70.0 / 3.6)
    assert ours == pytest.approx(row, rel=1e-9, abs=1e-12)
    assert ours < 0.0  # the disagreement the study is about


def _hand_p2_hz(model) -> float:
    """Lower eigenfrequency of unsprung mass / 2 Hertz springs / sleeper on the track (numpy).

    Unsprung mass: the wheelset plus the axle's share of the nose-suspended motor (its centre
    of gravity cg_offset from the axle, the nose at nose_offset: share 1 - cg/nose). The Hertz
    springs are linearized at the static wheel load; the primary and nose springs (MN/m) are
    left out against the Hertz (GN/m) and track (0.3 GN/m) springs.
    """
    from polywear_ros.physics.contact.hertz import normal_stiffness

    q = model.parameters
    share = 1.0 - q["motor.cg_offset_m"] / q["motor.nose_offset_m"]
    m_u = q["wheelset.mass_kg"] + share * q["motor.mass_kg"]
    m_s = q["sleeper.mass_kg"]
    curv_a = 1 / (2 * q["wheelset.radius_m"])
    curv_b = 0.5 * (
        1 / q["contact.rail_crown_radius_m"] + 1 / q["contact.wheel_transverse_radius_m"]
    )
    k_h = 2 * normal_stiffness(
        float(model.static_normal_force_n),
        curv_a,
        curv_b,
        q["contact.youngs_modulus_pa"],
        q["contact.poisson_ratio"],
    )
    k = np.array([[k_h, -k_h], [-k_h, k_h + q["track.kz_npm"]]])
    w2 = np.linalg.eigvals(np.linalg.solve(np.diag([m_u, m_s]), k)).real
    return float(math.sqrt(w2.min()) / (2 * math.pi))


def test_order19_grows_below_p2_and_diminishes_above(loco) -> None:
    """Physical check: the rate of order 19 changes sign where its frequency passes P2.

    The wear rises with N, and N's response to the OOR turns its phase by 180 degrees through
    the P2 resonance (wheel mass on the Hertz springs and the track), so -Re H, and the rate,
    change sign there (seed 3.3.3: the orders below P2 grow). Independent number: P2 of a
    plain-numpy 2-DOF model (38.4 Hz; the crossing is at 39.6 Hz, 29.5 km/h); 15 % allows for
    the springs and the motor coupling the hand model leaves out.
    """
    from polywear_ros.programs.studies.order19 import order19_growth_db_per_1000km, zero_crossings

    circ = 2 * math.pi * loco.parameters["wheelset.radius_m"]
    speeds = np.linspace(15.0, 55.0, 9) / 3.6
    rates = np.array([order19_growth_db_per_1000km(loco, float(v)) for v in speeds])
    cross = zero_crossings(speeds, rates)
    assert cross.size == 1
    p2 = _hand_p2_hz(loco)
    assert cross[0] * 19 / circ == pytest.approx(p2, rel=0.15)
    assert rates[0] > 0.0
    assert rates[-1] < 0.0


def test_zero_crossings_interpolates() -> None:
    from polywear_ros.programs.studies.order19 import zero_crossings

    assert zero_crossings([0.0, 1.0, 2.0], [-1.0, 1.0, 3.0]) == pytest.approx([0.5])
    assert zero_crossings([0.0, 1.0], [-1.0, -2.0]).size == 0


def test_bad_speed_is_refused(loco) -> None:
    from polywear_ros.programs.studies.order19 import order19_wear_frf

    with pytest.raises(InputError, match="speed_mps"):
        order19_wear_frf(loco, -1.0)


def test_cli_writes_the_files(tmp_path, capsys) -> None:
    from polywear_ros.cli.main import main

    assert main(["study", "order19", "--out", str(tmp_path)]) == 0
    for name in ("index.html", "order19.png", "order19_sweep.csv", "order19.json"):
        assert (tmp_path / name).stat().st_size > 0
    doc = json.loads((tmp_path / "order19.json").read_text())
    keys = {r["sweep"] for r in doc["sweep"]}
    assert {"track.kz_npm", "track.cz_nspm", "speed", "torque", "wear_model"} <= keys
    assert "track vertical damping" in capsys.readouterr().out
    assert "116 Hz" in (tmp_path / "index.html").read_text()


def test_torque_rate_is_mirror_symmetric_and_zero_torque_is_free_rolling(loco) -> None:
    """Left and right wheels of an axle: the same rate under a torque (mirror symmetry).

    The vehicle is symmetric about the track centre line; a zero torque is free rolling.
    """
    from polywear_ros.programs.studies.order19 import order19_growth_db_per_1000km

    v = 70.0 / 3.6
    left = order19_growth_db_per_1000km(loco, v, traction_torque_nm=19.3e3, wheel="1L")
    right = order19_growth_db_per_1000km(loco, v, traction_torque_nm=19.3e3, wheel="1R")
    assert right == pytest.approx(left, rel=1e-6)
    assert order19_growth_db_per_1000km(loco, v, traction_torque_nm=0.0) == (
        order19_growth_db_per_1000km(loco, v)
    )
    with pytest.raises(InputError, match="wheel"):
        order19_growth_db_per_1000km(loco, v, wheel="9X")


@pytest.mark.slow
def test_flexible_track_sweeps_meet_at_the_nominal() -> None:
    """Pad x1 and spacing 0.6 m are both config/wheelset_flexible_track.yaml: one rate, 3 routes."""
    from polywear_ros.programs.reproduce.compute import config_model
    from polywear_ros.programs.studies.order19 import (
        FLEXIBLE_TRACK_CONFIG,
        flexible_track_sweeps,
        order19_growth_db_per_1000km,
    )

    pad, spacing = flexible_track_sweeps(points=3)
    assert pad.values == pytest.approx([0.5, 1.0, 2.0])
    assert spacing.values == pytest.approx([0.5, 0.6, 0.75])
    nominal = order19_growth_db_per_1000km(config_model(FLEXIBLE_TRACK_CONFIG))
    assert pad.rates_db_per_1000km[1] == pytest.approx(nominal, rel=1e-9)
    assert spacing.rates_db_per_1000km[1] == pytest.approx(nominal, rel=1e-9)
    with pytest.raises(InputError, match="points"):
        flexible_track_sweeps(points=1)
