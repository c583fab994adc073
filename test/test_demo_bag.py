"""The shipped demo bag (data/demo_bag): its content, its generator, and what analyze finds in it.

``polywear analyze data/demo_bag --json --config config/demo_monitor.yaml`` (the locomotive's
model FRF, as the demo's nodes use it) must give 2L and 2R at ERROR (run-out above the 0.2 mm
depot limit, within 5 % of the true 0.25 mm) with dominant order 19, every other wheel OK.
The bag must be what :mod:`polywear_ros.programs.studies.demo_data` makes of config/demo.yaml: a
short run of
the generator reproduces the shipped bag's first second up to the sensor noise.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, polywear

from polywear_ros.io.bags import bag_info, iter_messages
from polywear_ros.io.typestore import decode_axlebox
from polywear_ros.programs.studies.demo_data import (
    DemoBagInfo,
    load_demo_bag_config,
    write_demo_bag,
)

BAG = ROOT / "data" / "demo_bag"
CONFIG = ROOT / "config" / "demo.yaml"
MONITOR = ROOT / "config" / "demo_monitor.yaml"
POLYGON = ("2L", "2R")
WHEELS = tuple(f"{a}{s}" for a in range(1, 5) for s in "LR")
CHANNELS = (
    *(f"axle{w[0]}_{'left' if w[1] == 'L' else 'right'}_z" for w in WHEELS),
    "bogie_frame_1_z",
    "bogie_frame_2_z",
    "cab_front_z",
    "cab_rear_z",
)


def _env() -> dict[str, str]:
    return {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1"}


def _blocks(path: Path, n: int | None = None) -> list:  # type: ignore[type-arg]
    out = []
    for m in iter_messages(path, ["/polywear/axlebox/measured"]):
        out.append(decode_axlebox(m.data))
        if n is not None and len(out) >= n:
            break
    return out


def test_shipped_bag_content() -> None:
    cfg = load_demo_bag_config(CONFIG)
    info = bag_info(BAG)
    size = sum(f.stat().st_size for f in BAG.iterdir() if f.is_file())
    assert size <= 20e6
    assert info.storage == "mcap"
    topics = {t.name: t for t in info.topics}
    assert set(topics) == {"/polywear/axlebox/measured", "/polywear/vehicle/speed"}
    assert topics["/polywear/axlebox/measured"].message_count == 400
    assert topics["/polywear/vehicle/speed"].message_count == 400
    first = _blocks(BAG, 1)[0]
    assert first.channels == CHANNELS
    assert first.data.dtype == np.float32
    assert first.sample_rate_hz == cfg.sample_rate_hz == 5000.0
    assert first.data.shape == (12, 500)
    assert first.speed_mps == pytest.approx(70 / 3.6)
    truth = json.loads((BAG / "truth.json").read_text())
    assert truth["contact_lost"] is False
    for w in WHEELS:
        expected = 2.5e-4 if w in POLYGON else 2.0e-5
        assert truth["wheels"][w]["runout_m"] == pytest.approx(expected, rel=1e-9)


def test_analyze_finds_the_polygon_on_2l_2r() -> None:
    result = polywear(
        ["analyze", str(BAG), "--json", "--config", str(MONITOR)], env=_env(), timeout=120, cwd=ROOT
    )
    assert result.returncode == 0, result.stderr
    wheels = {w["wheel_id"]: w for w in json.loads(result.stdout)["wheels"]}
    assert set(wheels) == set(WHEELS)
    for w, got in wheels.items():
        if w in POLYGON:
            assert got["level"] == "ERROR", got
            assert got["dominant_order"] == 19, got
            assert got["runout_m"] > 2.0e-4
            assert got["runout_m"] == pytest.approx(2.5e-4, rel=0.05), got
        else:
            assert got["level"] == "OK", got
            assert got["runout_m"] < 0.1e-3, got


def test_generator_reproduces_the_shipped_bag(tmp_path: Path) -> None:
    cfg = load_demo_bag_config(CONFIG)
    short = cfg.__class__(**{**cfg.__dict__, "duration_s": 1.0})
    info = write_demo_bag(tmp_path / "bag", short, base_dir=ROOT, progress=False)
    assert info.n_blocks == 10
    new = np.concatenate([b.data for b in _blocks(tmp_path / "bag")], axis=1)
    old = np.concatenate([b.data for b in _blocks(BAG, 10)], axis=1)
    assert new.shape == old.shape == (12, 5000)
    # the same simulation and filter; only the noise draws differ (2 x 0.05^2 in variance)
    diff_rms = np.sqrt(np.mean((new.astype(np.float64) - old) ** 2, axis=1))
    assert np.all(diff_rms < 2.0 * np.sqrt(2.0) * cfg.noise_rms_mps2), diff_rms
    signal_rms = np.sqrt(np.mean(old.astype(np.float64) ** 2, axis=1))
    assert np.all(signal_rms[:8] > 20 * cfg.noise_rms_mps2), signal_rms


def test_generator_on_a_speed_profile_writes_the_true_speed(tmp_path: Path) -> None:
    """speed_profile_kmh: the blocks carry their mean V(t), the speed topic V at its stamp."""
    from polywear_ros.io.typestore import TWIST_STAMPED_TYPE, deserialize
    from polywear_ros.physics.dynamics import SpeedProfile

    cfg = load_demo_bag_config(CONFIG)
    short = cfg.__class__(
        **{**cfg.__dict__, "duration_s": 0.3, "speed_profile_kmh": ("0:60", "0.2:72")}
    )
    info = write_demo_bag(tmp_path / "bag", short, base_dir=ROOT, progress=False)
    assert info.n_blocks == 3
    profile = SpeedProfile.samples([0.0, 0.2], [60.0 / 3.6, 72.0 / 3.6])
    fs = cfg.sample_rate_hz
    for k, block in enumerate(_blocks(tmp_path / "bag")):
        t = (k * 500 + np.arange(500)) / fs
        # the block's mean speed over its time span (distance / time)
        mean_v = (profile.distance_at(t[-1] + 1 / fs) - profile.distance_at(t[0])) / (500 / fs)
        assert block.speed_mps == pytest.approx(mean_v, rel=1e-9)
        assert block.distance_m == pytest.approx(profile.distance_at(k * 0.1), rel=1e-9, abs=1e-12)
    speeds = [
        (m.log_time_ns, deserialize(m.data, TWIST_STAMPED_TYPE).twist.linear.x)
        for m in iter_messages(tmp_path / "bag", ["/polywear/vehicle/speed"])
    ]
    assert len(speeds) == 3
    for stamp, v in speeds:
        t = (stamp - cfg.start_ns) / 1e9
        assert v == pytest.approx(profile.speed_at(t), rel=1e-9)
    assert speeds[-1][1] == pytest.approx(72.0 / 3.6)


@pytest.mark.parametrize("points", [("0:60", "oops"), ("0:60", "0:70"), ("1:60",), ("0:-5",)])
def test_bad_speed_profile_points_name_the_parameter(points: tuple[str, ...]) -> None:
    from polywear_ros.core.errors import ConfigError
    from polywear_ros.programs.studies.demo_data import DemoBagConfig

    with pytest.raises(ConfigError) as info:
        DemoBagConfig.from_params({"speed_profile_kmh": list(points)}, "demo.yaml")
    assert info.value.parameter == "speed_profile_kmh"


# --- what a real vehicle adds: worn axles, a speed sensor, axle encoders (issue 11) --------

OFFSETS = (-0.031, -0.029, 0.006, 0.009)
PULSES = 90


@pytest.fixture(scope="module")
def real_vehicle(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, DemoBagInfo]:
    from dataclasses import replace

    cfg = replace(
        load_demo_bag_config(CONFIG),
        duration_s=3.0,
        axle_radius_offsets=OFFSETS,
        speed_signal_bias=0.02,
        speed_signal_noise=0.002,
        encoder_pulses_per_revolution=PULSES,
        encoder_rate_hz=100.0,
    )
    path = tmp_path_factory.mktemp("real_vehicle") / "bag"
    return path, write_demo_bag(path, cfg, base_dir=ROOT, progress=False)


def _encoder(path: Path) -> tuple[np.ndarray, tuple[str, ...], np.ndarray, np.ndarray]:
    from polywear_ros.io.typestore import ENCODER_TOPIC, decode_joint_state

    rows = [decode_joint_state(m.data) for m in iter_messages(path, [ENCODER_TOPIC])]
    names = rows[0][1]
    assert all(r[1] == names for r in rows)
    stamps = np.array([r[0] for r in rows], dtype=np.int64)
    return stamps, names, np.stack([r[2] for r in rows]), np.stack([r[3] for r in rows])


def test_worn_axles_roll_on_their_own_radius(real_vehicle: tuple[Path, DemoBagInfo]) -> None:
    path, info = real_vehicle
    r0, v = 0.625, 70 / 3.6  # config/locomotive.yaml wheelset.radius_m; the true speed
    assert not info.contact_lost
    assert info.radius_offsets == dict(zip((1, 2, 3, 4), OFFSETS, strict=True))
    # the hand formula: pure rolling on r0 (1 + offset) turns the axle at V / (r0 (1 + offset))
    stamps, names, pos, _ = _encoder(path)
    assert names == ("axle1", "axle2", "axle3", "axle4")
    t = (stamps - stamps[0]) / 1e9
    for k, off in enumerate(OFFSETS):
        rate = np.polyfit(t, pos[:, k], 1)[0]
        assert rate == pytest.approx(v / (r0 * (1 + off)), rel=2e-4), (k + 1, rate)
        eff = info.effective_radius_m[k + 1]
        assert eff == pytest.approx(r0 * (1 + off), rel=1e-4)
    # the offset is not OOR: the true profiles stay mean-free with the configured run-out
    truth = json.loads((path / "truth.json").read_text())
    for w, prof in info.profiles_m.items():
        assert abs(float(np.mean(prof))) < 1e-12
        expected = 2.5e-4 if w in POLYGON else 2.0e-5
        assert truth["wheels"][w]["runout_m"] == pytest.approx(expected, rel=1e-9)
    assert truth["axles"]["1"]["radius_offset"] == OFFSETS[0]
    assert truth["axles"]["4"]["effective_radius_m"] == pytest.approx(
        r0 * (1 + OFFSETS[3]), rel=1e-4
    )


def test_encoder_is_quantised_to_whole_pulses(real_vehicle: tuple[Path, DemoBagInfo]) -> None:
    path, info = real_vehicle
    stamps, _, pos, vel = _encoder(path)
    step = 2 * np.pi / PULSES
    blocks = _blocks(path)
    # stamps on the blocks' clock, 100 Hz, covering the last block to its end
    assert stamps[0] == blocks[0].stamp_ns
    np.testing.assert_array_equal(np.diff(stamps), 10_000_000)
    assert stamps[-1] >= blocks[-1].stamp_ns + 0.1e9
    assert stamps.size == info.n_encoder == 301
    counts = pos / step
    np.testing.assert_allclose(counts, np.round(counts), atol=1e-9)
    assert np.all(pos[0] == 0.0)
    # floor: the true angle (V t / the true effective radius) lies 0..1 step above the reads
    t = (stamps - stamps[0]) / 1e9
    for k in range(pos.shape[1]):
        true = 70 / 3.6 * t / info.effective_radius_m[k + 1]
        above = true - pos[:, k]
        assert np.min(above) > -0.01 * step  # the true angle is not quite linear: 2e-4 rad
        assert np.max(above) < 1.01 * step
        assert np.mean(above) == pytest.approx(0.5 * step, abs=0.1 * step)
    # velocity: the pulse count difference over the last interval, times step / interval
    np.testing.assert_allclose(vel[1:], np.diff(pos, axis=0) / 0.01, rtol=1e-12)
    np.testing.assert_allclose(vel[0], vel[1])
    # receive order: the encoder reads interleave with the blocks
    topics = [m.topic for m in iter_messages(path)]
    first_block = topics.index("/polywear/axlebox/measured")
    second_block = topics.index("/polywear/axlebox/measured", first_block + 1)
    assert "/polywear/vehicle/joint_states" in topics[first_block:second_block]
    logs = [m.log_time_ns for m in iter_messages(path)]
    assert logs == sorted(logs)


def test_speed_sensor_bias_and_noise(real_vehicle: tuple[Path, DemoBagInfo]) -> None:
    from polywear_ros.io.typestore import TWIST_STAMPED_TYPE, deserialize

    path, info = real_vehicle
    v = 70 / 3.6
    np.testing.assert_allclose(info.true_block_speed_mps, v, rtol=1e-9)
    blocks = _blocks(path)
    written = np.array([b.speed_mps for b in blocks])
    np.testing.assert_array_equal(written, info.block_speed_mps)
    topic = np.array(
        [
            deserialize(m.data, TWIST_STAMPED_TYPE).twist.linear.x
            for m in iter_messages(path, ["/polywear/vehicle/speed"])
        ]
    )
    rel = np.concatenate((written, topic)) / v - 1.0  # 60 values
    assert np.mean(rel) == pytest.approx(0.02, abs=3 * 0.002 / np.sqrt(rel.size))
    assert np.std(rel, ddof=1) == pytest.approx(0.002, rel=0.35)
    # the odometer integrates the written speed
    dist = np.array([b.distance_m for b in blocks])
    np.testing.assert_allclose(np.diff(dist), written[:-1] * 0.1, rtol=1e-12)


def test_radius_offsets_and_encoder_settings_are_checked() -> None:
    from dataclasses import replace

    from polywear_ros.core.errors import ConfigError, InputError
    from polywear_ros.programs.studies.demo_data import DemoBagConfig, axle_radius_offsets

    wheels = tuple(f"{a}{s}" for a in range(1, 5) for s in "LR")
    assert axle_radius_offsets(DemoBagConfig(), wheels) == {1: 0.0, 2: 0.0, 3: 0.0, 4: 0.0}
    with pytest.raises(InputError, match=r"axle_radius_offsets.*one offset per axle"):
        axle_radius_offsets(replace(DemoBagConfig(), axle_radius_offsets=(0.01,)), wheels)
    with pytest.raises(ConfigError, match="axle_radius_offsets"):
        DemoBagConfig.from_params({"axle_radius_offsets": [0.5, 0.0, 0.0, 0.0]})
    with pytest.raises(ConfigError, match=r"encoder_rate_hz.*at most simulation_rate_hz"):
        DemoBagConfig.from_params({"encoder_rate_hz": 9000.0, "simulation_rate_hz": 5000.0})
    with pytest.raises(ConfigError, match="speed_signal_noise"):
        DemoBagConfig.from_params({"speed_signal_noise": -0.1})
