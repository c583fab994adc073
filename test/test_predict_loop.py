"""The prediction loop (seed Figures 3-1, 3-8, 3-12), resume, linearity, track contribution.

The time-domain loop against the frequency-domain predictor, resume after a stop, linearity
(3.3.5) and the harmonic track's contribution (Figure 3-13).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import load_model
from polywear_ros.physics.excitation.samples import equal_energy_white_noise
from polywear_ros.physics.excitation.track import track_from_profiles
from polywear_ros.physics.oor.profile import load_oor_csv
from polywear_ros.physics.oor.spectrum import order_levels_db
from polywear_ros.programs.prediction.config import load_predict_config
from polywear_ros.programs.prediction.evolution import frequency_domain_predictor
from polywear_ros.programs.prediction.history import history_path
from polywear_ros.programs.prediction.plans import TrackSpec
from polywear_ros.programs.prediction.predict import predict, run_prediction
from polywear_ros.programs.prediction.studies import (
    linearity_check,
    order_frf,
    predictor_with_track,
)

ROOT = Path(__file__).resolve().parents[1]
V70 = 70.0 / 3.6
K = 1e6


@pytest.fixture(scope="module")
def model():
    return load_model(ROOT / "config" / "wheelset_table3_1.yaml")


@pytest.fixture(scope="module")
def measured() -> np.ndarray:
    return load_oor_csv(
        ROOT / "data" / "measured_oor_example.csv", spikes="remove", circumference_m=3.927
    )


@pytest.fixture(scope="module")
def h70(model) -> np.ndarray:
    return order_frf(model, V70, 40)


def test_predictor_many_iterations_grow_below_and_diminish_above_the_boundary(
    measured, h70
) -> None:
    """From the measured-like OOR at 70 km/h, no track: 10 iterations, k = 1e6 (Figure 3-8)."""
    pred = frequency_domain_predictor(measured, h70, K, 10, 5)
    change = pred.order_level_db[-1] - pred.order_level_db[0]
    orders = np.arange(1, 41)
    # boundary orders at 70 km/h: about 1.2, 11.4 and 43 (seed: 12 and 45)
    assert np.all(change[(orders >= 3) & (orders <= 9)] > 0)
    assert np.all(change[(orders >= 14) & (orders <= 34)] < 0)
    assert int(orders[np.argmax(change)]) == 11  # seed: the 11th grows the most dominantly
    print("predictor level change (dB) per order:", np.round(change, 1))


def test_time_domain_loop_agrees_with_the_predictor(model, measured, h70) -> None:
    """Two real iterations (5 revolutions each after the lead-in) against the predictor."""
    loop = run_prediction(
        model,
        measured,
        iterations=2,
        speed_mps=V70,
        amplification=K,
        revolutions_per_iteration=5,
        max_order=40,
        progress=False,
    )
    pred = frequency_domain_predictor(measured, h70, K, 2, 5)
    assert loop.profiles_m.shape == (3, 2, 4096)
    assert np.allclose(loop.profiles_m[:, 0], loop.profiles_m[:, 1], atol=1e-12)  # symmetric
    got = loop.order_level_db[:, 0] - loop.order_level_db[0, 0]
    want = pred.order_level_db - pred.order_level_db[0]
    big = [1, 2, 8, 19, 23]  # the measured-like profile's orders (>= 9 dB re 1 um)
    for o in big:
        assert got[-1, o - 1] == pytest.approx(want[-1, o - 1], abs=0.3), o
    # order 11 starts in the noise (-41 dB) and grows in both; the loop adds the wear's
    # difference tone of orders 19 and 8 (non-linear in N), which the predictor leaves out
    print(
        f"order 11 after 2 iterations: loop {got[-1, 10]:+.2f} dB, predictor {want[-1, 10]:+.2f} dB"
    )
    assert got[-1, 10] > 2.0
    assert want[-1, 10] > 2.0
    assert got[-1, 7] > 0 > got[-1, 18]  # order 8 grows, 19 diminishes
    assert np.all(loop.runout_m > 0)
    assert loop.distance_m[-1] == pytest.approx(2 * K * loop.circumference_m)
    assert not loop.contact_lost.any()


def _short(model, measured, **kw):
    """Three short iterations with speed and k changing per iteration."""
    return run_prediction(
        model,
        measured,
        iterations=3,
        speed_mps=[V70, 25.0, V70],
        amplification=[1e6, 5e5, 1e6],
        revolutions_per_iteration=1,
        settling_s=0.1,
        output_rate_hz=2000.0,
        progress=False,
        **kw,
    )


class _StopError(Exception):
    pass


def test_stopped_run_resumes_and_ends_with_the_uninterrupted_result(
    model, measured, tmp_path
) -> None:
    full = _short(model, measured, state_file=tmp_path / "a" / "state.npz")

    def stop_after_two(i: int, _loop) -> None:
        if i == 2:
            raise _StopError

    state = tmp_path / "b" / "state.npz"
    with pytest.raises(_StopError):
        _short(model, measured, state_file=state, callback=stop_after_two)
    assert state.exists()
    assert history_path(state).exists()
    resumed = _short(model, measured, state_file=state, resume=True)
    assert resumed.resumed_from == 2
    assert np.array_equal(resumed.profiles_m, full.profiles_m)
    assert np.array_equal(resumed.wear_per_revolution_m, full.wear_per_revolution_m)
    assert np.array_equal(resumed.speed_mps, [V70, 25.0, V70])
    # resuming a finished run does nothing more; another scenario is refused
    again = _short(model, measured, state_file=state, resume=True)
    assert again.resumed_from == 3
    assert np.array_equal(again.profiles_m, full.profiles_m)
    with pytest.raises(InputError, match="state_file"):
        run_prediction(
            model,
            measured,
            iterations=3,
            speed_mps=30.0,
            revolutions_per_iteration=1,
            settling_s=0.1,
            output_rate_hz=2000.0,
            state_file=state,
            resume=True,
            progress=False,
        )


def test_bad_inputs(model, measured) -> None:
    with pytest.raises(InputError, match="iterations"):
        run_prediction(model, measured, iterations=0, speed_mps=V70)
    with pytest.raises(InputError, match="speed_mps"):
        run_prediction(model, measured, iterations=2, speed_mps=[V70, -1.0])
    with pytest.raises(InputError, match="amplification"):
        run_prediction(model, measured, iterations=2, speed_mps=V70, amplification=[1e6, -1.0])
    with pytest.raises(InputError, match="track"):
        TrackSpec(kind="harmonic")
    with pytest.raises(InputError, match="initial_profiles"):
        run_prediction(model, {"9X": measured}, iterations=1, speed_mps=V70)


def test_linearity_of_oor_and_irregularity(model, measured) -> None:
    """Seed 3.3.5 / Figure 3-11: measured OOR + vertical white noise vs the sum of each."""
    noise = equal_energy_white_noise(30.0, 0.01, seed=3)
    z = np.asarray(noise.value_m)
    track = track_from_profiles(noise.distance_m, vertical_left_m=z, vertical_right_m=z)
    res = linearity_check(model, measured, track, V70, revolutions=2)
    print(f"linearity: RMS relative difference {100 * res.rms_relative_difference:.2f} %")
    assert res.rms_relative_difference < 0.02
    assert np.std(res.oor_only_m) > 0
    assert np.std(res.track_only_m) > 0


def test_harmonic_irregularity_at_a_diminishing_order_grows_oor_only_to_its_level(model) -> None:
    """Seed Figure 3-13: rail C/13, 10 um, k = 1e6, 10 iterations at 70 km/h (predictor)."""
    h_oor = order_frf(model, V70, 40, "oor")
    h_rail = order_frf(model, V70, 40, "rail_vertical")
    amp = 10e-6
    for order, expect_stop in ((13, True), (11, False)):
        e = np.zeros(40, dtype=complex)
        e[order - 1] = h_rail[order - 1] * amp  # z = A sin(O x / r0) = A sin(O theta)
        res = predictor_with_track(np.zeros(4096), h_oor, e, K, 10)
        lv = res.order_level_db[:, order - 1]
        track_alone = res.track_only_level_db[-1, order - 1]
        print(
            f"order {order}: level per iteration {np.round(lv[1:], 2)} dB, "
            f"track alone {track_alone:.2f} dB"
        )
        if expect_stop:  # diminishing order: stops near the irregularity's 20 dB
            assert lv[-1] == pytest.approx(20.0, abs=3.0)
            assert 0 <= lv[-1] - lv[-2] < 0.25  # the growth stops (seed: after about 5)
            assert track_alone > lv[-1] + 5.0
        else:  # growing order: the new OOR accelerates it beyond the track alone (Fig. 3-14)
            assert lv[-1] > track_alone + 3.0 > 23.0


def test_harmonic_track_in_the_time_domain_loop(model) -> None:
    """One real iteration with the C/13 irregularity: W at order 13 is k H_rail A (linearity)."""
    circ = 2 * math.pi * model.parameters["wheelset.radius_m"]
    track = TrackSpec(kind="harmonic", wavelength_m=circ / 13, amplitude_m=10e-6)
    res = run_prediction(
        model,
        np.zeros(4096),
        iterations=1,
        speed_mps=V70,
        amplification=K,
        track=track,
        revolutions_per_iteration=1,
        progress=False,
    )
    level = order_levels_db(res.profiles_m[1, 0], 40)[12]
    h_rail = order_frf(model, V70, 40, "rail_vertical")
    want = 20 * math.log10(K * abs(h_rail[12]) * 10e-6 / 1e-6)
    assert level == pytest.approx(want, abs=1.0)


def test_config_file_is_the_seed_figure_3_8_scenario() -> None:
    cfg = load_predict_config(ROOT / "config" / "predict_table3_1.yaml")
    assert cfg.iterations == 10
    assert cfg.revolutions_per_iteration == 5
    assert cfg.speed_mps == pytest.approx(70 / 3.6)
    assert cfg.amplification == 1e6
    assert cfg.max_order == 40
    assert cfg.track.kind == "none"
    assert cfg.wear.model == "kth"
    assert cfg.initial_profile().shape == (4096,)


@pytest.mark.slow
def test_seed_figure_3_8_scenario(tmp_path) -> None:
    res = predict(
        ROOT / "config" / "predict_table3_1.yaml", state_file=tmp_path / "s.npz", progress=False
    )
    change = res.order_level_db[-1, 0] - res.order_level_db[0, 0]
    assert int(np.argmax(change)) + 1 == 11
    assert np.all(change[11:14] < 0)  # 12, 13, 14 diminish (seed: 13 and above)
