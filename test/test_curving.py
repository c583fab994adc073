"""Curve terms of the locomotive and the curving indices (seed 5.4.3): quasi-static checks."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import Curve, load_model, simulate
from polywear_ros.physics.dynamics.models.locomotive import CurveTrack
from polywear_ros.programs.studies.curving import CurveCase, curve_negotiation, sliding_mean

ROOT = Path(__file__).resolve().parents[1]
MODEL = load_model(ROOT / "config" / "locomotive.yaml").with_parameters(
    track__sleeper_passing_eps=0.0
)
G = 9.81
B0 = 0.75


def _mass_and_moment() -> tuple[float, float]:
    """Vehicle mass and sum of m h over the vehicle bodies (heights above the rail)."""
    q = MODEL.parameters
    r0 = q["wheelset.radius_m"]
    parts = [
        (q["carbody.mass_kg"], q["carbody.cg_height_m"]),
        (2 * q["bogie.mass_kg"], q["bogie.cg_height_m"]),
        (4 * q["wheelset.mass_kg"], r0),
        (4 * q["motor.mass_kg"], r0),
    ]
    return sum(m for m, _ in parts), sum(m * h for m, h in parts)


@pytest.mark.parametrize(
    ("speed_kmh", "radius_m", "cant_m"),
    [(70.0, -300.0, 0.125), (30.0, -300.0, 0.125), (70.0, 1500.0, 0.03)],
)
def test_steady_curve_guiding_force_and_load_transfer_match_hand_formulas(
    speed_kmh: float,
    radius_m: float,
    cant_m: float,
) -> None:
    """Steady curve: sum Y = M (V^2/R cos - g sin), dQ = sum(m h) a_unb / (8 b0) (moments)."""
    v = speed_kmh / 3.6
    r = simulate(MODEL, v, v * 0.01, curve=Curve(radius_m, cant_m))
    wheels = MODEL.wheel_ids
    y_sum = sum(r.contact[w].force_lateral_n[0] for w in wheels)
    q = {w: r.contact[w].force_vertical_n[0] for w in wheels}
    mass, moment = _mass_and_moment()
    kappa = 1 / radius_m
    s = math.copysign(cant_m / (2 * B0), kappa)
    a_unb = v * v * kappa * math.sqrt(1 - s * s) - G * s  # towards +y (left)
    assert y_sum == pytest.approx(mass * a_unb, rel=1e-4)
    # load transfer: left minus right, per wheel; a_unb > 0 (towards the left) loads the right
    dq = (
        sum(q[w] for w in wheels if w.endswith("R")) - sum(q[w] for w in wheels if w.endswith("L"))
    ) / 8
    hand = moment * a_unb / (8 * B0)
    # flange contact: its lateral force acts radius_increase_m below the rail top (gauge face)
    e = MODEL.parameters["flange.radius_increase_m"]
    y_flange = sum(r.contact[w].flange_force_lateral_n[0] for w in wheels)  # type: ignore[index]
    hand += e * y_flange / (8 * B0)
    print(f"{speed_kmh:.0f} km/h R {radius_m:g} m: dQ {dq / 1e3:.2f} kN, hand {hand / 1e3:.2f} kN")
    assert dq == pytest.approx(hand, rel=0.03)
    outer = "L" if radius_m < 0 else "R"
    deficiency = v * v / abs(radius_m) > G * cant_m / (2 * B0)
    more = sum(q[w] for w in wheels if w.endswith(outer)) > sum(
        q[w] for w in wheels if not w.endswith(outer)
    )
    assert more == deficiency  # cant deficiency loads the outer wheels, cant excess the inner
    # total vertical force: weight and centrifugal force in the canted frame
    total = sum(q.values())
    assert total == pytest.approx(
        mass * (v * v * abs(kappa) * abs(s) + G * math.sqrt(1 - s * s)), rel=1e-3
    )


def test_curve_track_before_its_start_equals_the_straight_track_exactly() -> None:
    v = 70 / 3.6
    straight = simulate(MODEL, v, 3.0)
    later = simulate(
        MODEL,
        v,
        3.0,
        curve=CurveTrack(-300.0, 0.125, transition_m=80.0, circular_m=200.0, start_m=50.0),
    )
    assert np.array_equal(straight.state, later.state)
    with pytest.raises(InputError, match="transition_m"):
        CurveTrack(-300.0, 0.125, transition_m=-1.0)
    with pytest.raises(InputError, match="cant"):
        simulate(MODEL, v, 1.0, curve=Curve(-300.0, 1.5))


def test_sliding_mean() -> None:
    x = np.linspace(0.0, 20.0, 2001)
    assert np.array_equal(sliding_mean(np.full(x.size, 3.5), x), np.full(x.size, 3.5))
    ramp = 2.0 * x + 1.0
    inner = (x > 1.0) & (x < 19.0)
    assert np.allclose(sliding_mean(ramp, x)[inner], ramp[inner], atol=1e-9)
    wave = np.sin(2 * np.pi * x / 0.5)  # 0.5 m wavelength: averaged out over 2 m
    assert np.max(np.abs(sliding_mean(wave, x)[inner])) < 0.01
    with pytest.raises(InputError, match="distance_m"):
        sliding_mean(ramp, x[::-1])
    with pytest.raises(InputError, match="values"):
        sliding_mean(ramp[:-1], x)


def test_gentle_curve_with_and_without_oor() -> None:
    """A 1500 m curve (tread guidance suffices): finite Y/Q, OOR raises the raw force only."""
    case = CurveCase(
        radius_m=-1500.0,
        transition_m=20.0,
        circular_m=40.0,
        cant_m=0.03,
        tail_m=2.0,
        spectrum="none",
    )
    runs = {oor: curve_negotiation(case, with_oor=oor) for oor in (False, True)}
    for idx in runs.values():
        m = idx.in_curve
        assert m.sum() > 100
        assert np.all(np.isfinite(idx.y_over_q[:, m]))
        assert np.all(np.isfinite(idx.y_sum_n))
    s0, s1 = (runs[k].summary() for k in (False, True))
    print({k: (round(s0[k], 4), round(s1[k], 4)) for k in s0})
    assert s1["vertical_force_outer_max_n"] > s0["vertical_force_outer_max_n"] + 20e3
    assert s1["load_reduction_inner_max"] > s0["load_reduction_inner_max"] + 0.2
    # after the 2 m sliding mean the order-8 OOR (0.49 m wavelength) is largely averaged out
    assert abs(s1["load_reduction_inner_max_2m"] - s0["load_reduction_inner_max_2m"]) < 0.1
    assert s0["y_over_q_outer_max"] < 0.8
