"""Operating profiles in the prediction loop (issue 16 item 1, docs/decisions.md D52).

A flat profile against the constant-speed loop (bit for bit); the radius reduction against a
plain trapezoid integral of the raw wear samples (conservation); the drive torque of a speed
profile against the hand calculation T = r (M a + F_res) + I a / r and the creepage sign of
MODELS.md; a curve section against the curving study; a hardness variation of order n on round
wheels grows order n with the sign of the hardness; the locomotive's eight wheels in the loop.
Short runs (a few revolutions, coarse FASTSIM grids where the wear's exact level does not matter).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.physics.dynamics import load_model
from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.programs.prediction.config import load_predict_config
from polywear_ros.programs.prediction.operating import (
    GRAVITY_MPS2,
    HardnessVariation,
    OperatingProfile,
    RouteSection,
    RunningResistance,
    operating_from_mapping,
    simulate_operating_wear,
)
from polywear_ros.programs.prediction.predict import run_prediction
from polywear_ros.programs.prediction.wear_run import WearSettings, iteration_distance_m

ROOT = Path(__file__).resolve().parents[1]
V70 = 70.0 / 3.6
THETA = 2.0 * np.pi * (np.arange(GRID_SIZE) + 0.5) / GRID_SIZE
# the resistance of config/operating_profile_example.yaml (N/kN, v in km/h)
DAVIS = RunningResistance(2.25, 0.019, 0.00032)
COARSE = WearSettings(nx=12, ny=12)


@pytest.fixture(scope="module")
def wheelset():
    return load_model(ROOT / "config" / "wheelset_table3_1.yaml")


@pytest.fixture(scope="module")
def oor8() -> np.ndarray:
    return 2e-6 * np.cos(8 * THETA) + 1e-6 * np.sin(13 * THETA)


def _short(**extra):
    return {
        "speed_mps": V70,
        "revolutions_per_iteration": 2,
        "settling_s": 0.05,
        "wear": COARSE,
        "progress": False,
        "chunk_s": 0.15,
        **extra,
    }


def test_flat_profile_gives_the_constant_speed_loop_bit_for_bit(wheelset, oor8) -> None:
    """Constant knots, a straight route, no torque, hardness or radius reduction: the same bits.

    The operating path runs its own pieces (cut at the chunks, the knots and the route), so this
    compares two implementations of one iteration; chunk_s = 0.15 s cuts each run in four.
    """
    flat = OperatingProfile(
        speed_profile=(((0.0, V70), (5.0, V70)),), route=(RouteSection(3.0), RouteSection(40.0))
    )
    assert flat.is_flat
    plain = run_prediction(wheelset, oor8, iterations=2, **_short())
    prof = run_prediction(wheelset, oor8, iterations=2, operating=flat, **_short())
    assert np.array_equal(plain.profiles_m, prof.profiles_m)
    assert np.array_equal(plain.wear_per_revolution_m, prof.wear_per_revolution_m)
    assert np.array_equal(plain.distance_m, prof.distance_m)
    assert np.all(prof.wheel_radius_m == 0.625)
    assert np.any(plain.wear_per_revolution_m > 0.0)


def _trapezoid_wear_per_revolution(angle: np.ndarray, depth: np.ndarray, revs: int) -> float:
    """Mean over the circumference of the wear per revolution, plain numpy (not the kernel).

    The accumulator reads the samples as a piecewise-linear w(phi) and averages exactly ``revs``
    revolutions from the first sample: the mean over theta of W is the integral of w dphi over
    those revolutions divided by 2 pi revs.
    """
    end = angle[0] + 2.0 * np.pi * revs
    inside = angle < end
    phi = np.append(angle[inside], end)
    w = np.append(depth[inside], np.interp(end, angle, depth))
    return float(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(phi)) / (2.0 * np.pi * revs))


def test_radius_reduction_equals_the_integrated_mean_wear(wheelset, oor8) -> None:
    """r_i = r0 - sum k mean(W); mean(W^1) = the trapezoid integral of the raw samples."""
    k = 1e6
    op = OperatingProfile(resistance=DAVIS, radius_reduction=True)
    res = run_prediction(wheelset, oor8, iterations=3, amplification=k, operating=op, **_short())
    mean_w = res.wear_per_revolution_m.mean(axis=2)  # (I, wheels)
    r = res.wheel_radius_m
    r0 = 0.625
    assert r[0] == r0
    integrated = np.cumsum(k * mean_w.mean(axis=1))
    # to rounding: r0 - r_i carries the round-off of the subtractions from r0 = 0.625 m
    np.testing.assert_allclose(r0 - r[1:], integrated, rtol=0.0, atol=8 * np.spacing(r0))
    assert np.all(np.diff(r) < 0.0)
    assert integrated[-1] > 1e-5  # a reduction the dynamics sees (tens of um at k = 1e6)
    np.testing.assert_allclose(res.mean_radial_wear_m, k * mean_w, rtol=1e-15)
    # the represented distance uses each iteration's radius
    np.testing.assert_allclose(np.diff(res.distance_m), k * 2 * np.pi * r[:-1], rtol=1e-12)
    # an independent integral of iteration 1's raw samples (same inputs as the loop's run)
    run = simulate_operating_wear(
        wheelset,
        V70,
        iteration_distance_m(2, 2 * np.pi * r0, V70, 5000.0),
        None,
        dict.fromkeys(wheelset.wheel_ids, oor8),
        COARSE,
        op,
        settling_s=0.05,
        chunk_s=0.15,
    )
    for j, w in enumerate(wheelset.wheel_ids):
        direct = _trapezoid_wear_per_revolution(run.rolling_angle_rad[w], run.wear_m[w], 2)
        np.testing.assert_allclose(mean_w[0, j], direct, rtol=1e-9)
    # iteration 2 ran with the reduced radius: its wear differs from a run at r0
    again = run_prediction(
        wheelset,
        oor8,
        iterations=3,
        amplification=k,
        operating=OperatingProfile(resistance=DAVIS),
        **_short(),
    )
    assert np.array_equal(again.wear_per_revolution_m[0], res.wear_per_revolution_m[0])
    assert not np.array_equal(again.wear_per_revolution_m[1], res.wear_per_revolution_m[1])
    assert np.all(again.wheel_radius_m == r0)


def test_operating_profile_example_file_and_bad_values(tmp_path) -> None:
    """config/operating_profile_example.yaml parses; a bad value names its key."""
    cfg = load_predict_config(ROOT / "config" / "operating_profile_example.yaml")
    op = cfg.operating
    assert op is not None
    assert op.resistance == DAVIS
    assert op.radius_reduction
    assert any(s.radius_m is not None for s in op.route)
    assert op.hardness is not None
    with pytest.raises(ConfigError, match=r"operating\.resistance\.b_npkn_kmh"):
        operating_from_mapping({"resistance": {"b_npkn_kmh": -1.0}})
    with pytest.raises(ConfigError, match=r"operating\.route\[1\]\.cant_m"):
        operating_from_mapping({"route": [{"length_m": 5}, {"length_m": 9, "cant_m": "x"}]})
    with pytest.raises(ConfigError, match=r"operating\.speed_profile\.speed_mps"):
        operating_from_mapping({"speed_profile": {"distance_m": [0, 5], "speed_mps": [20]}})
    with pytest.raises(ConfigError, match=r"operating\.wind"):
        operating_from_mapping({"wind": 3})
    with pytest.raises(InputError, match=r"distance_m"):
        operating_from_mapping({"speed_profile": {"distance_m": [5, 5], "speed_mps": [20, 21]}})
    with pytest.raises(InputError, match=r"amplitudes"):
        HardnessVariation(orders=(3, 4), amplitudes=(0.6, -0.5))
    with pytest.raises(InputError, match=r"transition_m"):
        RouteSection(10.0, -300.0, 0.1, 6.0)
    single = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    with pytest.raises(InputError, match=r"transition_m"):  # the single wheelset has none
        simulate_operating_wear(
            single,
            V70,
            5.0,
            None,
            None,
            COARSE,
            OperatingProfile(route=(RouteSection(50.0, 600.0, 0.05, 10.0),)),
            settling_s=0.01,
        )
    bad = tmp_path / "p.yaml"
    bad.write_text(
        "model_config: config/wheelset_table3_1.yaml\noperating:\n  hardness:\n"
        "    orders: [2.5]\n    amplitudes: [0.1]\n",
        encoding="utf-8",
    )
    with pytest.raises(ConfigError, match=r"operating\.hardness\.orders"):
        load_predict_config(bad, base_dir=ROOT)
    assert math.isclose(GRAVITY_MPS2, 9.80665)


def _hand_torque_nm(model, accel: float, speed: np.ndarray) -> np.ndarray:
    """T = r0 (M a + M g w0(v) / 1000) + I a / r0 from the parameter file's numbers."""
    q = model.parameters
    g = q["gravity_mps2"]
    m_axle = q["wheelset.mass_kg"] + 2.0 * q["primary.preload_n"] / g  # M = 2 N0 / g
    inertia = q["wheelset.iyy_kgm2"] + q["drive.motor_inertia_kgm2"]
    r0 = q["wheelset.radius_m"]
    v = 3.6 * speed
    w0 = DAVIS.a_npkn + DAVIS.b_npkn_kmh * v + DAVIS.c_npkn_kmh2 * v * v
    return r0 * (m_axle * accel + m_axle * GRAVITY_MPS2 * w0 / 1000.0) + inertia * accel / r0


@pytest.mark.parametrize(("v1", "sign"), [(22.0, -1.0), (18.0, 1.0)], ids=["traction", "braking"])
def test_speed_profile_torque_is_the_hand_calculation_and_the_creepage_sign(
    wheelset, v1: float, sign: float
) -> None:
    """20 -> v1 m/s over x = 2..32 m with Davis resistance: T and the sign of xi_x (MODELS.md).

    a = (v1^2 - 20^2) / (2 x 30 m); in the ramp the torque is the hand value at each sample's
    speed within the knot rounding and the resistance's piecewise evaluation; after
    the ramp (constant v1) exactly r0 F_res(v1). Traction gives xi_x < 0, braking xi_x > 0.
    """
    op = OperatingProfile(speed_profile=(((2.0, 20.0), (32.0, v1)),), resistance=DAVIS)
    run = simulate_operating_wear(
        wheelset, 20.0, 45.0, None, None, COARSE, op, settling_s=0.05, output_rate_hz=2000.0
    )
    a = (v1**2 - 20.0**2) / 60.0
    x = run.distance_m
    ramp = (x > 2.5) & (x < 31.5)
    hold = x > 33.0
    assert run.speed_mps is not None
    assert run.drive_torque_nm is not None
    expected = _hand_torque_nm(wheelset, a, run.speed_mps[ramp])
    # knots on output samples (0.5 ms) change a by < 4e-4; the resistance pieces T by < 4e-4
    np.testing.assert_allclose(run.drive_torque_nm[ramp], expected, rtol=2e-3)
    np.testing.assert_allclose(
        run.drive_torque_nm[hold], _hand_torque_nm(wheelset, 0.0, run.speed_mps[hold]), rtol=1e-12
    )
    np.testing.assert_allclose(run.speed_mps[hold], v1, rtol=1e-12)
    extra = simulate_operating_wear(
        wheelset,
        20.0,
        3.0,
        None,
        None,
        COARSE,
        OperatingProfile(resistance=DAVIS, traction_torque_nm=822.0),
        settling_s=0.0,
        output_rate_hz=2000.0,
    )
    assert extra.drive_torque_nm is not None
    np.testing.assert_allclose(
        extra.drive_torque_nm,
        822.0 + float(_hand_torque_nm(wheelset, 0.0, np.array([20.0]))[0]),
        rtol=1e-12,
    )
    # the speed follows V^2 = V0^2 + 2 a (x - 2) in the ramp
    np.testing.assert_allclose(run.speed_mps[ramp] ** 2, 400.0 + 2 * a * (x[ramp] - 2.0), rtol=1e-3)
    settled = ramp & (x > 12.0)  # after the torque step's transient
    for w in wheelset.wheel_ids:
        xi = run.creepage_longitudinal[w][settled]
        assert np.all(np.sign(xi) == sign), (w, xi.min(), xi.max())


def test_hardness_variation_of_order_n_grows_order_n_on_round_wheels(wheelset) -> None:
    """Round wheels, H = H0 (1 + 0.05 cos 7 theta): OOR of order 7, proud where hard.

    The wear scales with H0 / H = 1 - 0.05 cos 7 theta + O(0.05^2), so after one iteration the
    OOR is k mean(W) 0.05 (1 + 3/4 0.05^2 + ...) cos 7 theta (the first Fourier coefficient of
    1 / (1 + e cos)), positive at theta = 0 where the wheel is hardest; order 7 dominates and
    grows in the second iteration.
    """
    eps, n, k = 0.05, 7, 1e6
    op = OperatingProfile(
        resistance=DAVIS, hardness=HardnessVariation(orders=(n,), amplitudes=(eps,))
    )
    res = run_prediction(
        wheelset, np.zeros(GRID_SIZE), iterations=2, amplification=k, operating=op, **_short()
    )
    first = res.profiles_m[1]
    coef = 2.0 / GRID_SIZE * np.fft.rfft(first, axis=1)  # a_n - i b_n of cos/sin at theta_k
    shift = np.exp(-1j * n * np.pi / GRID_SIZE)  # theta_k = 2 pi (k + 0.5) / N
    c7 = coef[:, n] * shift
    first_coefficient = 2.0 / eps * (1.0 / math.sqrt(1.0 - eps**2) - 1.0)  # |cos| coefficient
    expected = k * res.wear_per_revolution_m[0].mean(axis=1) * first_coefficient
    np.testing.assert_allclose(c7.real, expected, rtol=0.02)
    assert np.all(np.abs(c7.imag) < 0.05 * np.abs(c7.real))
    levels = res.order_level_db
    assert np.all(np.argmax(levels[1], axis=1) == n - 1)
    assert np.all(levels[2][:, n - 1] > levels[1][:, n - 1])


def test_curve_section_reproduces_the_curving_study(tmp_path) -> None:
    """The locomotive on a route with a curve: the curving study's steady values (second path).

    R = -1200 m, 80 mm cant, 20 m transitions and 60 m circular part after 20 m of straight, at
    70 km/h, perfect track, round wheels: the mean vertical and lateral wheel-rail forces of
    every wheel (flange contact included: the leading outer wheels touch the flange here) while
    all four wheelsets are on the circular part against :func:`curve_negotiation` of the same
    curve, and the wear of the outer leading wheel in the curve above its straight-track wear.
    """
    from polywear_ros.programs.studies.curving import CurveCase, curve_negotiation

    loco = load_model(ROOT / "config" / "locomotive.yaml")
    case = CurveCase(
        radius_m=-1200.0,
        transition_m=20.0,
        circular_m=60.0,
        cant_m=0.08,
        lead_m=20.0,
        tail_m=5.0,
        spectrum="none",
    )
    study = curve_negotiation(case, with_oor=False, model=loco, output_rate_hz=2000.0)
    op = OperatingProfile(route=(RouteSection(20.0), RouteSection(100.0, -1200.0, 0.08, 20.0)))
    run = simulate_operating_wear(
        loco,
        V70,
        120.0,
        None,
        None,
        WearSettings(nx=6, ny=6),
        op,
        settling_s=0.02,
        output_rate_hz=2000.0,
    )
    last = max(o for _, _, o in loco.rail_inputs())
    x = run.distance_m
    in_curve = (x - last >= 40.0) & (x <= 100.0)
    straight = x < 19.0
    assert in_curve.sum() > 2000
    for j, w in enumerate(study.wheel_ids):
        ours = float(np.mean(run.force_vertical_n[w][in_curve]))
        theirs = float(np.mean(study.vertical_force_n[j][study.in_curve]))
        np.testing.assert_allclose(ours, theirs, rtol=2e-3, err_msg=w)
    y_ours = [np.mean(run.force_lateral_n[w][in_curve]) for w in study.wheel_ids]
    y_sum = np.array(y_ours).reshape(4, 2).sum(axis=1)
    y_study = study.y_sum_n[:, study.in_curve].mean(axis=1)
    np.testing.assert_allclose(y_sum, y_study, rtol=1e-2, atol=0.01 * np.max(np.abs(y_study)))
    # right-hand curve, left wheels outer; 70 km/h is below the balance speed sqrt(g R h / s)
    # = 90 km/h (s = 1.5 m): the cant excess loads the inner (right) wheels
    assert np.mean(run.normal_force_n["1R"][in_curve]) > np.mean(run.normal_force_n["1L"][in_curve])
    assert np.mean(run.wear_m["1L"][in_curve]) > np.mean(run.wear_m["1L"][straight])


def test_locomotive_eight_wheels_in_the_loop_mirror_left_and_right() -> None:
    """config/locomotive.yaml in the loop: 8 wheels, finite, wear on every wheel, L = R mirror.

    Straight perfect track, the same OOR on every wheel and the resistance torque (so that every
    wheel wears): the left and right wheel of each wheelset see mirrored contacts, so their wear
    and profiles agree to round-off; the wheelsets differ (pitch load transfer under traction).
    """
    loco = load_model(ROOT / "config" / "locomotive.yaml")
    oor = 3e-6 * np.cos(8 * THETA)
    res = run_prediction(
        loco,
        oor,
        iterations=2,
        operating=OperatingProfile(resistance=DAVIS),
        **{**_short(), "revolutions_per_iteration": 1, "wear": WearSettings(nx=8, ny=8)},
    )
    assert res.wheel_ids == ("1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R")
    assert res.profiles_m.shape == (3, 8, GRID_SIZE)
    assert res.wear_per_revolution_m.shape == (2, 8, GRID_SIZE)
    assert np.all(np.isfinite(res.profiles_m))
    assert np.all(np.isfinite(res.order_level_db))
    mean_w = res.wear_per_revolution_m.mean(axis=2)
    assert np.all(mean_w > 0.0)
    for axle in range(4):
        left, right = 2 * axle, 2 * axle + 1
        np.testing.assert_allclose(mean_w[:, left], mean_w[:, right], rtol=1e-6)
        np.testing.assert_allclose(
            res.profiles_m[:, left], res.profiles_m[:, right], rtol=0, atol=1e-6 * np.ptp(oor)
        )
    assert not res.contact_lost.any()


def test_predict_command_runs_the_operating_example(tmp_path) -> None:
    """`polywear predict --config config/operating_profile_example.yaml` (shortened): its files."""
    import json

    from polywear_ros.cli.predict import predict_command

    out = tmp_path / "op"
    cfg = ROOT / "config" / "operating_profile_example.yaml"
    assert predict_command(cfg, out, iterations=2, revolutions=1, progress=False) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["operating"]["radius_reduction"] is True
    radius = summary["wheel_radius_m"]
    assert len(radius) == 3
    assert radius[0] == 0.625
    assert radius[2] < radius[1] < radius[0]
    with np.load(out / "prediction.npz") as data:
        np.testing.assert_allclose(
            0.625 - data["wheel_radius_m"][-1],
            data["mean_radial_wear_m"].mean(axis=1).sum(),
            rtol=0.0,
            atol=8 * np.spacing(0.625),
        )


def test_over_ros_takes_the_resistance_torque_and_rejects_the_rest(tmp_path) -> None:
    """node_parameters: the constant-speed resistance becomes traction_torque_nm; others fail."""
    from dataclasses import replace

    from polywear_ros.cli.predict_ros import node_parameters

    cfg = load_predict_config(ROOT / "config" / "operating_profile_example.yaml")
    model = load_model(cfg.model_config)
    with pytest.raises(InputError, match=r"speed_profile.*route.*hardness.*radius_reduction"):
        node_parameters(cfg, model, tmp_path / "state.npz")
    only = replace(cfg, operating=OperatingProfile(resistance=DAVIS))
    params = node_parameters(only, model, tmp_path / "state.npz")
    torque = params["vehicle_dynamics"]["traction_torque_nm"]
    expected = _hand_torque_nm(model, 0.0, np.array([cfg.speed_mps]))[0]
    np.testing.assert_allclose(torque, expected, rtol=1e-12)
    extra = replace(cfg, operating=OperatingProfile(resistance=DAVIS, traction_torque_nm=822.0))
    both = node_parameters(extra, model, tmp_path / "state.npz")
    np.testing.assert_allclose(
        both["vehicle_dynamics"]["traction_torque_nm"], expected + 822.0, rtol=1e-12
    )
    plain = node_parameters(replace(cfg, operating=None), model, tmp_path / "state.npz")
    assert plain["vehicle_dynamics"]["traction_torque_nm"] == 0.0


def test_readme_operating_example_loads(tmp_path) -> None:
    """The README's `operating` example is a valid scenario (the README stays true)."""
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    section = text[text.index("### Operating profiles in the prediction") :]
    block = section[section.index("```yaml\n") + 8 : section.index("```\n", 10)]
    path = tmp_path / "readme.yaml"
    path.write_text(block, encoding="utf-8")
    cfg = load_predict_config(path, base_dir=ROOT)
    assert cfg.operating is not None
    assert cfg.operating.route[1].transition_m == 20.0
    assert cfg.operating.hardness is not None
    assert cfg.operating.hardness.orders == (19,)


def test_an_iteration_longer_than_one_block_is_accumulated_in_blocks(wheelset, oor8) -> None:
    """More samples than D43's block bound: the loop feeds them in bridged blocks, same W.

    A 1000-revolution iteration at 5 kHz has 1.01e6 samples per wheel, over the bound of
    1e6 per block (the loop raised on it). Here the bound is lowered to 997 samples for a
    two-revolution run (about 2300 samples): the W of three bridged blocks equals the one-block
    W to round-off.
    """
    import polywear_ros.programs.prediction.accumulate as accumulate_module

    one = run_prediction(wheelset, oor8, iterations=1, **_short())
    saved = accumulate_module.MAX_SAMPLES_PER_BLOCK
    accumulate_module.MAX_SAMPLES_PER_BLOCK = 997  # the bound itself and the blocks' size
    try:
        split = run_prediction(wheelset, oor8, iterations=1, **_short())
    finally:
        accumulate_module.MAX_SAMPLES_PER_BLOCK = saved
    np.testing.assert_allclose(
        split.wear_per_revolution_m, one.wear_per_revolution_m, rtol=1e-9, atol=1e-24
    )


def test_per_iteration_speed_profiles_and_resume_with_a_profile(wheelset, oor8, tmp_path) -> None:
    """One speed profile per iteration sets each iteration's speed; resume with a profile.

    A resumed run with the same profile ends with the uninterrupted result (the radius
    reduction rebuilt from the history), with another profile it is refused.
    """
    op = OperatingProfile(
        speed_profile=(((0.0, 19.0),), ((0.0, 21.0), (9.0, 22.0))),
        resistance=DAVIS,
        radius_reduction=True,
    )
    options = _short(revolutions_per_iteration=1, amplification=1e4)
    whole = run_prediction(wheelset, oor8, iterations=3, operating=op, **options)
    np.testing.assert_array_equal(whole.speed_mps, [19.0, 21.0, 21.0])
    state = tmp_path / "state.npz"
    run_prediction(wheelset, oor8, iterations=1, operating=op, state_file=state, **options)
    resumed = run_prediction(
        wheelset, oor8, iterations=3, operating=op, state_file=state, resume=True, **options
    )
    assert resumed.resumed_from == 1
    assert np.array_equal(resumed.profiles_m, whole.profiles_m)
    assert np.array_equal(resumed.wheel_radius_m, whole.wheel_radius_m)
    other = OperatingProfile(speed_profile=op.speed_profile, radius_reduction=True)
    with pytest.raises(InputError):
        run_prediction(
            wheelset, oor8, iterations=3, operating=other, state_file=state, resume=True, **options
        )
