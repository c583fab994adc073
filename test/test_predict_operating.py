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
        {w: oor8 for w in wheelset.wheel_ids},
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
    with pytest.raises(InputError, match=r"transition_m"):  # the single wheelset has none
        load = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
        simulate_operating_wear(
            load,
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
