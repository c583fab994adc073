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
from polywear_ros.programs.studies.demo_data import load_demo_bag_config, write_demo_bag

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
        assert block.speed_mps == pytest.approx(float(np.mean(profile.speed_at(t))), rel=1e-9)
        assert block.distance_m == pytest.approx(profile.distance_at(k * 0.1), rel=1e-9, abs=1e-12)
    speeds = [
        (m.log_time_ns, deserialize(m.data, TWIST_STAMPED_TYPE).twist.linear.x)
        for m in iter_messages(tmp_path / "bag", ["/polywear/vehicle/speed"])
    ]
    assert len(speeds) == 3
    for stamp, v in speeds:
        t = (stamp - cfg.start_ns) / 1e9
        assert v == pytest.approx(profile.speed_at(t), rel=1e-12)
    assert speeds[-1][1] == pytest.approx(72.0 / 3.6)


@pytest.mark.parametrize("points", [("0:60", "oops"), ("0:60", "0:70"), ("1:60",), ("0:-5",)])
def test_bad_speed_profile_points_name_the_parameter(points: tuple[str, ...]) -> None:
    from polywear_ros.core.errors import ConfigError
    from polywear_ros.programs.studies.demo_data import DemoBagConfig

    with pytest.raises(ConfigError) as info:
        DemoBagConfig.from_params({"speed_profile_kmh": list(points)}, "demo.yaml")
    assert info.value.parameter == "speed_profile_kmh"
