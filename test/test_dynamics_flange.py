"""Flange contact of the locomotive and the curve study with it (seed 5.4.3, Table 5-2).

Also the cant sign of ``wheelset_cosleeper`` (a left- and a right-hand curve mirror each other).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.physics.dynamics import Curve, load_model, simulate
from polywear_ros.physics.dynamics.wheel_rail import flange_contact
from polywear_ros.physics.excitation.track import TrackIrregularity, track_irregularity
from polywear_ros.programs.studies.curving import CurveCase, CurvingIndices, curve_negotiation
from polywear_ros.programs.studies.effects import harmonic_oor

ROOT = Path(__file__).resolve().parents[1]
MODEL = load_model(ROOT / "config" / "locomotive.yaml")
SMOOTH = MODEL.with_parameters(track__sleeper_passing_eps=0.0)
G = 9.81
B0 = 0.75
V = 70 / 3.6
CLEARANCE = MODEL.parameters["flange.clearance_m"]


def _nadal(beta_deg: float, mu: float) -> float:
    t = math.tan(math.radians(beta_deg))
    return (t - mu) / (1.0 + mu * t)


def test_flange_kernel_nadal_limit_and_no_contact_inside_the_clearance() -> None:
    """Pure lateral sliding of a climbing left flange: Y/Q = Nadal's (tan b - mu)/(1 + mu tan b)."""
    beta = math.radians(70.0)
    sb, cb = math.sin(beta), math.cos(beta)
    assert flange_contact(1.0, 0.0089, 0.0, 0.0, -1.0, 0.009, sb, cb, 5e7, 0.0, 0.3, 1e-6) == (
        0.0,
        0.0,
        0.0,
        0.0,
        pytest.approx(-1e-4),
    )
    assert flange_contact(-1.0, 0.0095, 0.0, 0.0, 0.0, 0.009, sb, cb, 5e7, 0.0, 0.3, 1e-6)[0] == 0
    # left wheel 1 mm into the rail, sliding towards -y (positive angle of attack)
    n, fx, fy, fz, pen = flange_contact(
        1.0, 0.010, 0.0, 0.0, -1.0, 0.009, sb, cb, 5e7, 0.0, 0.3, 1e-9
    )
    assert pen == pytest.approx(1e-3)
    assert n == pytest.approx(5e7 * 1e-3 / sb)
    assert fx == pytest.approx(0.0)
    assert -fy / fz == pytest.approx(_nadal(70.0, 0.3), rel=1e-6)  # about 1.34
    # right wheel mirrored; frictionless: Y/Q = tan(beta)
    n, _, fy, fz, _ = flange_contact(
        -1.0, -0.010, 0.0, 0.3, 1.0, 0.009, sb, cb, 5e7, 0.0, 0.0, 1e-9
    )
    assert fy / fz == pytest.approx(math.tan(beta))
    # longitudinal sliding only: the friction is longitudinal, mu N, opposing the slide
    n, fx, fy, fz, _ = flange_contact(
        1.0, 0.010, 0.0, -0.4, 0.0, 0.009, sb, cb, 5e7, 0.0, 0.3, 1e-9
    )
    assert fx == pytest.approx(0.3 * n)
    assert -fy / fz == pytest.approx(math.tan(beta))


def test_flange_inactive_on_straight_track() -> None:
    """Straight FRA 5 track (vertical) with OOR: every force as without the flange feature."""
    irr = track_irregularity("fra5", 60.0, 0.05, seed=3)
    x = irr.distance_m
    irr = TrackIrregularity(
        x, irr.vertical_left_m, irr.vertical_right_m, 0 * x, 0 * x, spacing_m=float(x[1] - x[0])
    )
    oor = dict.fromkeys(MODEL.wheel_ids, harmonic_oor(8, 0.2e-3))
    first = simulate(MODEL, V, 12.0, irregularity=irr, oor=oor, start_distance_m=16.0)
    # the same start state (the equilibrium's least squares may round differently, 1e-15)
    runs = [
        first,
        simulate(
            MODEL.with_parameters(flange__clearance_m=10.0),
            V,
            12.0,
            irregularity=irr,
            oor=oor,
            start_distance_m=16.0,
            initial_state=first.equilibrium,
        ),
    ]
    assert np.array_equal(runs[0].state, runs[1].state)
    for w in MODEL.wheel_ids:
        a, b = runs[0].contact[w], runs[1].contact[w]
        for name in (
            "normal_force_n",
            "force_lateral_n",
            "force_vertical_n",
            "force_longitudinal_n",
        ):
            assert np.array_equal(getattr(a, name), getattr(b, name)), (w, name)
        assert a.flange_normal_force_n is not None
        assert a.flange_penetration_m is not None
        assert np.all(a.flange_normal_force_n == 0.0)
        assert np.max(a.flange_penetration_m) < -2e-3  # at least 2 mm of the clearance left


@pytest.mark.parametrize("radius_m", [-300.0, 300.0])
def test_steady_curve_leading_outer_wheel_in_flange_contact(radius_m: float) -> None:
    """R 300 m, 125 mm cant, 70 km/h: sum Y = M (V^2/R cos - g sin); flange on 1-outer."""
    cant = 0.125
    r = simulate(SMOOTH, V, V * 0.05, curve=Curve(radius_m, cant))
    wheels = SMOOTH.wheel_ids
    y_sum = sum(r.contact[w].force_lateral_n for w in wheels)
    kappa = 1 / radius_m
    s = math.copysign(cant / (2 * B0), kappa)
    hand = SMOOTH.layout.total_mass_kg * (V * V * kappa * math.sqrt(1 - s * s) - G * s)
    assert np.allclose(y_sum, hand, rtol=1e-4)
    outer, inner = ("1L", "1R") if radius_m < 0 else ("1R", "1L")
    c_out, c_in = r.contact[outer], r.contact[inner]
    assert c_out.flange_normal_force_n is not None
    assert c_in.flange_normal_force_n is not None
    assert c_out.flange_penetration_m is not None
    nf = c_out.flange_normal_force_n[-1]
    print(
        f"R {radius_m:g} m: flange N {nf / 1e3:.1f} kN, penetration "
        f"{c_out.flange_penetration_m[-1] * 1e3:.2f} mm"
    )
    assert nf > 20e3
    assert c_in.flange_normal_force_n[-1] == 0.0
    assert 0.0 < c_out.flange_penetration_m[-1] < 4e-3  # within the flangeway (rail flexibility)
    sign = -1.0 if outer.endswith("L") else 1.0  # towards the track centre line
    yq = sign * c_out.force_lateral_n[-1] / c_out.force_vertical_n[-1]
    assert 0.2 < yq < 0.8 < _nadal(70.0, 0.3)
    # the flange's vertical component is in Q (the tread carries less)
    assert c_out.force_vertical_n[-1] > c_out.normal_force_n[-1] + 0.3 * nf * math.cos(
        math.radians(70.0)
    )


def _curve_runs(case: CurveCase) -> dict[bool, CurvingIndices]:
    return {oor: curve_negotiation(case, with_oor=oor) for oor in (False, True)}


def test_table_5_2_curve_negotiation_with_and_without_oor() -> None:
    """Seed Table 5-2 (R 300 m, 80 m transitions, 200 m circular, 125 mm, 70 km/h, FRA 5)."""
    runs = _curve_runs(CurveCase())
    idx0, idx1 = runs[False], runs[True]
    s0, s1 = idx0.summary(), idx1.summary()
    print({k: (round(s0[k], 3), round(s1[k], 3)) for k in s0})
    assert not idx0.contact_lost
    for idx in (idx0, idx1):
        m = idx.in_curve
        assert m.sum() > 1000
        assert np.all(np.isfinite(idx.y_sum_n))
        assert np.all(np.isfinite(idx.vertical_force_n))
        pen = idx.flange_penetration_m
        assert pen is not None
        assert np.max(pen) < 5e-3  # the wheelsets stay in the flangeway (rail flexibility)
        # the leading outer wheel runs in flange contact on the circular part
        assert idx.flange_normal_force_n is not None
        assert np.mean(idx.flange_normal_force_n[0, m] > 0.0) > 0.9
    for s in (s0, s1):
        assert s["y_over_q_outer_max_2m"] < 0.8
        assert s["load_reduction_inner_max_2m"] < 0.6
    assert np.all(np.isfinite(idx0.y_over_q[:, idx0.in_curve]))
    assert s0["y_over_q_outer_max"] < 0.8
    assert s0["load_reduction_inner_max"] < 0.6
    # OOR (order 8, 0.2 mm): the raw vertical force range grows, the 2 m mean removes it
    q0 = idx0.vertical_force_n[:, idx0.in_curve]
    q1 = idx1.vertical_force_n[:, idx1.in_curve]
    assert np.ptp(q1) > np.ptp(q0) + 40e3
    assert s1["vertical_force_outer_max_n"] > s0["vertical_force_outer_max_n"] + 20e3
    assert abs(s1["vertical_force_outer_max_n_2m"] - s0["vertical_force_outer_max_n_2m"]) < 5e3
    assert abs(s1["load_reduction_inner_max_2m"] - s0["load_reduction_inner_max_2m"]) < 0.05
    assert abs(s1["y_over_q_outer_max_2m"] - s0["y_over_q_outer_max_2m"]) < 0.1
    assert abs(s1["y_sum_max_n_2m"] - s0["y_sum_max_n_2m"]) < 10e3


def _wheelset_curve(radius_m: float, cant_m: float, speed_mps: float) -> dict[str, np.ndarray]:
    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    r = simulate(model, speed_mps, speed_mps * 0.02, curve=Curve(radius_m, cant_m))
    return {
        w: np.array([r.contact[w].force_lateral_n[-1], r.contact[w].force_vertical_n[-1]])
        for w in model.wheel_ids
    }


@pytest.mark.parametrize("speed_kmh", [30.0, 70.0])
def test_wheelset_cosleeper_left_and_right_curves_mirror(speed_kmh: float) -> None:
    """Same radius and cant, both directions: Y and Q mirror (L <-> R, Y -> -Y)."""
    v = speed_kmh / 3.6
    left = _wheelset_curve(1500.0, 0.06, v)
    right = _wheelset_curve(-1500.0, 0.06, v)
    assert right["1R"][0] == pytest.approx(-left["1L"][0], rel=1e-6, abs=1.0)
    assert right["1L"][0] == pytest.approx(-left["1R"][0], rel=1e-6, abs=1.0)
    assert right["1R"][1] == pytest.approx(left["1L"][1], rel=1e-9)
    assert right["1L"][1] == pytest.approx(left["1R"][1], rel=1e-9)
    # cant excess at 30 km/h (v^2/R < g h / 2 b0): the curve's net force on the wheelset points
    # to the curve centre (-y in a right-hand curve), the rails push outwards (sum Y > 0) and
    # the inner (right) wheel carries more; cant deficiency at 70 km/h: the opposite
    excess = v * v / 1500.0 < G * 0.06 / (2 * B0)
    y_sum_right = right["1L"][0] + right["1R"][0]
    assert (y_sum_right > 0.0) == excess
    assert (right["1R"][1] > right["1L"][1]) == excess
