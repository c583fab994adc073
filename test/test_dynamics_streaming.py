"""Streaming dynamics (no ROS): blocks of ``simulate`` calls equal one call, and the track buffer.

The reference of every block run is one :func:`polywear_ros.physics.dynamics.simulate` call over
the same distance (the same track, the same profiles): the blocks, each started from the
previous block's final state, must join into it to 1e-9 of a signal's largest value (about
1e-12 is measured; a restart from the static equilibrium at a block start, the failure this
guards against, differs by percents).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import SpeedProfile, load_model, simulate
from polywear_ros.physics.dynamics.streaming import (
    BlockSimulator,
    RevolutionWindow,
    SimulatedBlock,
    TrackBuffer,
)
from polywear_ros.physics.excitation.track import track_irregularity
from polywear_ros.physics.oor.profile import theta_grid

ROOT = Path(__file__).resolve().parents[1]
MODEL_CONFIG = ROOT / "config" / "wheelset_table3_1.yaml"
SPEED = 19.44  # m/s
RATE = 5000.0  # Hz
STITCH_TOL = 1e-9  # of the largest |value| of a signal
FIELDS = ("normal_force_n", "creepage_longitudinal", "creepage_lateral", "rolling_angle_rad")


@pytest.fixture(scope="module")
def model() -> object:
    return load_model(MODEL_CONFIG)


def _relative_error(got: np.ndarray, expected: np.ndarray) -> float:
    assert got.shape == expected.shape, (got.shape, expected.shape)
    scale = float(np.max(np.abs(expected)))
    return float(np.max(np.abs(got - expected))) / scale


def _order_profile(order: int, amplitude_m: float, n: int = 4096) -> np.ndarray:
    return amplitude_m * np.sin(order * np.asarray(theta_grid(n)))


def _joined(blocks: list[SimulatedBlock], wheel: str, field: str) -> np.ndarray:
    return np.concatenate([getattr(b.result.contact[wheel], field)[: b.count] for b in blocks])


def _rails(track: object) -> list[np.ndarray]:
    return [
        np.asarray(getattr(track, name))
        for name in ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
    ]


def test_blocks_on_a_buffered_track_equal_one_simulate_call(model: object) -> None:
    """Three blocks on a track fed in pieces equal one run over the whole track."""
    samples, block = 1500, 500  # 0.3 s in blocks of 0.1 s
    length = SPEED * samples / RATE
    spacing, margin = 0.05, 0.5
    track = track_irregularity("fra5", length + 2.0, spacing, 7, (1.0, 50.0))
    rails = _rails(track)
    buffer = TrackBuffer(source="test")
    for first in range(0, track.distance_m.size, 37):  # pieces unrelated to the blocks
        buffer.add(first * spacing, spacing, [r[first : first + 37] for r in rails])
    sim = BlockSimulator(model, SPEED, RATE, 1e-4)
    blocks = []
    while sim.sample < samples:
        x_start = sim.distance_m()
        x_end = sim.distance_m(sim.sample + block) + margin
        assert buffer.covers(x_start, x_end)
        window = buffer.window(x_start - margin, x_end)
        assert window.spectrum == "test"
        blocks.append(sim.run_block(block, window, final=sim.sample + block == samples))
        buffer.trim(sim.distance_m() - margin)
    assert [b.first_sample for b in blocks] == [0, 500, 1000]
    assert [b.count for b in blocks] == [500, 500, 501]
    assert sim.time_s() == pytest.approx(samples / RATE)
    reference = simulate(model, SPEED, length, irregularity=track, output_rate_hz=RATE)
    for wheel in model.wheel_ids:
        for field in FIELDS:
            got = _joined(blocks, wheel, field)
            expected = getattr(reference.contact[wheel], field)
            assert _relative_error(got, expected) <= STITCH_TOL, (wheel, field)
    # the track matters: a perfect track gives another force
    round_run = simulate(model, SPEED, length, output_rate_hz=RATE)
    wheel = model.wheel_ids[0]
    assert (
        _relative_error(
            round_run.contact[wheel].normal_force_n, reference.contact[wheel].normal_force_n
        )
        > 1e3 * STITCH_TOL
    )


def test_blocks_following_a_speed_profile_equal_one_simulate_call(model: object) -> None:
    """Blocks of a run on a speed profile (knots inside and on block edges) equal one call."""
    samples, block = 2000, 300  # 0.4 s in blocks of 0.06 s (the last one shorter)
    profile = SpeedProfile.samples([0.0, 0.05, 0.17, 0.3], [SPEED, SPEED, SPEED + 0.6, SPEED - 0.3])
    sim = BlockSimulator(model, SPEED, RATE, 1e-4, speed_profile=profile, traction_torque_nm=200.0)
    oor = _order_profile(5, 2e-5)
    sim.restart({"1L": oor})
    blocks = []
    while sim.sample < samples:
        n = min(block, samples - sim.sample)
        blocks.append(sim.run_block(n, final=sim.sample + n == samples))
    t_end = samples / RATE
    whole = simulate(
        model,
        SPEED,
        profile.distance_at(t_end),
        oor={"1L": oor},
        traction_torque_nm=200.0,
        output_rate_hz=RATE,
        speed_profile=profile,
    )
    assert whole.time_s.size == samples + 1
    assert sum(b.count for b in blocks) == samples + 1
    for field in ("normal_force_n", "creepage_longitudinal", "rolling_angle_rad"):
        for wheel in model.wheel_ids:
            got = _joined(blocks, wheel, field)
            assert _relative_error(got, getattr(whole.contact[wheel], field)) < STITCH_TOL
    speeds = np.concatenate([b.result.speed_mps[: b.count] for b in blocks])
    np.testing.assert_allclose(speeds, profile.speed_at(whole.time_s), rtol=1e-12)
    torque = np.concatenate([b.result.drive_torque_nm[: b.count] for b in blocks])
    np.testing.assert_allclose(torque, whole.drive_torque_nm, rtol=1e-9)
    assert sim.distance_m() == pytest.approx(profile.distance_at(t_end), rel=1e-14)
    # each block's mean speed: the mean of V(t) over its samples
    first = blocks[1]
    t = first.result.time_s[: first.count] + first.first_sample / RATE
    assert first.result.mean_speed_mps(0, first.count) == pytest.approx(
        float(np.mean(profile.speed_at(t))), rel=1e-12
    )


def test_a_profile_must_start_at_the_speed(model: object) -> None:
    with pytest.raises(InputError) as info:
        BlockSimulator(
            model, SPEED + 1.0, RATE, 1e-4, speed_profile=SpeedProfile.ramp(SPEED, 20.0, 1.0)
        )
    assert info.value.input_name == "speed_mps"


def test_profile_offered_before_the_first_block_applies_from_the_start(model: object) -> None:
    profile = _order_profile(10, 5e-6)
    sim = BlockSimulator(model, SPEED, RATE, 1e-4, revolutions_per_iteration=1)
    sim.offer("1L", profile)
    blocks = [sim.run_block(400), sim.run_block(400, final=True)]
    assert blocks[0].applied == ("1L",)
    assert blocks[1].applied == ()
    assert sim.active.keys() == {"1L"}
    reference = simulate(model, SPEED, SPEED * 800 / RATE, oor={"1L": profile}, output_rate_hz=RATE)
    got = _joined(blocks, "1L", "normal_force_n")
    assert _relative_error(got, reference.contact["1L"].normal_force_n) <= STITCH_TOL


def test_profile_arriving_mid_run_waits_for_the_iteration_boundary(model: object) -> None:
    """A profile offered mid-run applies at the next iteration boundary, the block cut there.

    With one revolution per iteration, a profile offered after the first block takes effect at
    the first sample with phi >= 2 pi; the cut run equals the library's two runs.
    """
    profile = _order_profile(10, 5e-6)
    sim = BlockSimulator(model, SPEED, RATE, 1e-4, revolutions_per_iteration=1)
    first = sim.run_block(500)  # 0.1 s: about half a revolution
    assert first.count == 500
    assert first.applied == ()
    sim.offer("1L", profile)
    assert sim.due_angle("1L") == pytest.approx(2 * math.pi)
    blocks = [first]
    while sim.sample < 1500:
        blocks.append(sim.run_block(min(500, 1500 - sim.sample), final=sim.sample + 500 >= 1500))
    starts = [b.first_sample for b in blocks]
    applied = [b for b in blocks if b.applied]
    assert len(applied) == 1
    assert applied[0].applied == ("1L",)
    k = applied[0].first_sample
    phi = _joined(blocks, "1L", "rolling_angle_rad")
    assert phi[k] >= 2 * math.pi > phi[k - 1]
    assert starts == sorted(starts)
    assert k in starts
    got = _joined(blocks, "1L", "normal_force_n")
    assert got.shape == (1501,)
    # The library: round wheels up to sample k, then the profile from the state there.
    before = simulate(model, SPEED, SPEED * k / RATE, output_rate_hz=RATE)
    after = simulate(
        model,
        SPEED,
        SPEED * (1500 - k) / RATE,
        oor={"1L": profile},
        output_rate_hz=RATE,
        start_distance_m=SPEED * k / RATE,
        initial_state=before.state[-1],
    )
    ref = np.concatenate(
        [before.contact["1L"].normal_force_n[:-1], after.contact["1L"].normal_force_n]
    )
    assert _relative_error(got, ref) <= STITCH_TOL
    assert np.std(got[k:]) > 10 * np.std(got[:k])


def test_restart_goes_back_to_the_equilibrium_with_the_given_profiles(model: object) -> None:
    profile = _order_profile(7, 3e-6)
    sim = BlockSimulator(model, SPEED, RATE, 1e-4, revolutions_per_iteration=1)
    sim.run_block(300)
    sim.offer("1R", _order_profile(3, 1e-5))  # dropped by the restart
    sim.restart({"1L": profile})
    assert sim.sample == 0
    assert sim.state is None
    block = sim.run_block(300, final=True)
    assert block.applied == ()
    assert sim.active.keys() == {"1L"}
    reference = simulate(model, SPEED, SPEED * 300 / RATE, oor={"1L": profile}, output_rate_hz=RATE)
    for wheel in ("1L", "1R"):
        got = block.result.contact[wheel].normal_force_n[: block.count]
        assert _relative_error(got, reference.contact[wheel].normal_force_n) <= STITCH_TOL


@pytest.mark.parametrize("revolutions", [1, 2])
def test_revolution_window_picks_whole_revolutions_after_the_lead_in(
    model: object, revolutions: int
) -> None:
    """A wheel's rows over the blocks are one run's samples of whole revolutions.

    From the first sample after the lead-in through the first that reaches 2 pi revolutions
    more, of the reference: one simulate call over the same distance.
    """
    lead, block, periods = 350, 400, 4000
    profile = _order_profile(12, 4e-6)
    sim = BlockSimulator(model, SPEED, RATE, 1e-4, revolutions_per_iteration=revolutions)
    sim.restart({"1L": profile})
    window = RevolutionWindow(model.wheel_ids, lead, revolutions)
    picked: dict[str, list[np.ndarray]] = {w: [] for w in model.wheel_ids}
    first_rows = None
    while not window.complete:
        assert sim.sample < periods
        got = sim.run_block(block)
        rows = window.rows(got)
        if first_rows is None:
            first_rows = rows
        for wheel, (lo, hi) in rows.items():
            picked[wheel].append(got.result.contact[wheel].normal_force_n[lo:hi])
    assert first_rows == dict.fromkeys(model.wheel_ids, (lead, block))
    assert window.missing() == []
    assert window.rows(sim.run_block(block)) == {}  # nothing after the windows ended
    reference = simulate(
        model, SPEED, SPEED * sim.sample / RATE, oor={"1L": profile}, output_rate_hz=RATE
    )
    for wheel in model.wheel_ids:
        phi = reference.contact[wheel].rolling_angle_rad
        end = lead + int(np.argmax(phi[lead:] >= phi[lead] + 2 * math.pi * revolutions))
        assert phi[end] >= phi[lead] + 2 * math.pi * revolutions > phi[end - 1]
        expected = reference.contact[wheel].normal_force_n[lead : end + 1]
        assert _relative_error(np.concatenate(picked[wheel]), expected) <= STITCH_TOL, wheel


def test_revolution_window_refuses_bad_arguments() -> None:
    with pytest.raises(InputError, match="lead_samples"):
        RevolutionWindow(["1L"], -1, 1)
    with pytest.raises(InputError, match="revolutions_per_iteration"):
        RevolutionWindow(["1L"], 0, 0)
    assert RevolutionWindow(["1L", "1R"], 0, 1).missing() == ["1L", "1R"]


def test_bad_profiles_are_refused(model: object) -> None:
    sim = BlockSimulator(model, SPEED, RATE, 1e-4)
    with pytest.raises(InputError, match="wheel_id"):
        sim.offer("9X", np.zeros(16))
    with pytest.raises(InputError, match="radius_deviation_m"):
        sim.offer("1L", [0.0])
    with pytest.raises(InputError, match="radius_deviation_m"):
        sim.restart({"1L": np.full(16, np.nan)})
    assert sim.pending == {}
    assert sim.active == {}


def test_track_buffer_stitches_and_rejects_gaps() -> None:
    buf = TrackBuffer()
    assert buf.extent() is None
    assert not buf.covers(0.0, 0.0)
    x = np.arange(40) * 0.05
    rails = [np.sin(x + k) for k in range(4)]
    buf.add(0.0, 0.05, [r[:20] for r in rails])
    buf.add(1.0, 0.05, [r[20:] for r in rails])
    assert buf.spacing_m == 0.05
    assert buf.covers(0.0, 1.95)
    assert not buf.covers(0.0, 2.0)
    window = buf.window(0.42, 1.13)
    assert window.distance_m[0] <= 0.42
    assert window.distance_m[-1] >= 1.13
    i0 = round(window.distance_m[0] / 0.05)
    for got, rail in zip(_rails(window), rails, strict=True):
        np.testing.assert_array_equal(got, rail[i0 : i0 + window.distance_m.size])
    with pytest.raises(InputError, match="gap"):
        buf.add(2.5, 0.05, [r[:5] for r in rails])
    with pytest.raises(InputError, match="overlap"):
        buf.add(1.5, 0.05, [r[:5] for r in rails])
    with pytest.raises(InputError, match="spacing"):
        buf.add(2.0, 0.1, [r[:5] for r in rails])
    assert buf.extent() == pytest.approx((0.0, 1.95))  # nothing of the refused blocks is kept
    buf.trim(1.2)
    assert buf.extent() == pytest.approx((1.15, 1.95))  # one point before 1.2 is kept
    buf.trim(10.0)
    assert buf.extent() == pytest.approx((1.9, 1.95))  # two points stay for the interpolation
    window = buf.window(0.0, 10.0)
    np.testing.assert_allclose(window.distance_m, [1.9, 1.95])


@pytest.mark.parametrize(
    ("start", "spacing", "change", "needle"),
    [
        (0.01, 0.05, None, "multiple of spacing_m"),
        (0.0, 0.0, None, "spacing_m"),
        (math.nan, 0.05, None, "start_distance_m"),
        (0.0, 0.05, lambda rails: rails[2].__setitem__(3, np.nan), "lateral_left_m"),
        (0.0, 0.05, lambda rails: rails.__setitem__(1, rails[1][:-1]), "vertical_right_m"),
        (0.0, 0.05, lambda rails: rails.__setitem__(slice(None), [r[:0] for r in rails]), "0 "),
    ],
)
def test_track_buffer_refuses_a_bad_first_block(
    start: float, spacing: float, change: object, needle: str
) -> None:
    rails = [np.linspace(0.0, 1e-3, 10) * (k + 1) for k in range(4)]
    if change is not None:
        change(rails)  # type: ignore[operator]
    buf = TrackBuffer()
    with pytest.raises(InputError, match=needle):
        buf.add(start, spacing, rails)
    assert buf.extent() is None
    assert buf.spacing_m is None
    with pytest.raises(InputError, match="two buffered points"):
        buf.window(0.0, 1.0)
    # a refused first block fixes nothing: the next block sets the grid
    buf.add(0.2, 0.1, [np.zeros(3) for _ in range(4)])
    assert buf.extent() == pytest.approx((0.2, 0.4))
