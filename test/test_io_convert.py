"""CSV -> bag conversion: content of the blocks, and one-line errors for each bad input."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import yaml

from polywear_ros.core.errors import BagError, ConfigError, InputError
from polywear_ros.io import bags
from polywear_ros.io import typestore as ts
from polywear_ros.io.convert import convert_csv, load_convert_config

REPO = Path(__file__).resolve().parents[1]
FS = 1000.0
G = 9.80665


def _one_line(exc: BaseException) -> str:
    text = str(exc)
    assert "\n" not in text
    return text


def _config(tmp_path: Path, **extra: object) -> Path:
    cfg: dict[str, object] = {
        "channels": {"acc_a_g": {"name": "axle1_left_z", "scale": G}, "acc_b": {"name": "x2"}},
        "time_column": "t",
        "speed_column": "v",
        "block_samples": 100,
    }
    cfg.update(extra)
    path = tmp_path / "cfg.yaml"
    path.write_text(yaml.safe_dump(cfg))
    return path


def _csv(tmp_path: Path, n: int = 450, edit: dict[tuple[int, str], str] | None = None) -> Path:
    """t, acc_a_g, acc_b, v with n rows; ``edit`` replaces cells (row, column) by text."""
    t = np.arange(n) / FS
    cols = {
        "t": [f"{x:.6f}" for x in t],
        "acc_a_g": [f"{x:.6f}" for x in np.sin(2 * np.pi * 50 * t)],
        "acc_b": [f"{x:.6f}" for x in np.cos(2 * np.pi * 20 * t)],
        "v": [f"{x:.6f}" for x in 10.0 + 5.0 * t],
    }
    for (row, col), text in (edit or {}).items():
        cols[col][row] = text
    path = tmp_path / "acc.csv"
    lines = [",".join(cols)] + [",".join(v) for v in zip(*cols.values(), strict=True)]
    path.write_text("\n".join(lines) + "\n")
    return path


@pytest.mark.parametrize("storage", ["mcap", "sqlite3"])
def test_convert_content(tmp_path: Path, storage: str) -> None:
    cfg = _config(tmp_path, start_time_s=1000.0)
    res = convert_csv(_csv(tmp_path), cfg, tmp_path / "bag", storage)  # type: ignore[arg-type]
    assert (res.n_blocks, res.n_samples, res.samples_per_block) == (5, 450, 100)
    assert res.sample_rate_hz == pytest.approx(FS)
    assert res.channels == ("axle1_left_z", "x2")
    msgs = list(bags.iter_messages(tmp_path / "bag"))
    blocks = [ts.decode_axlebox(m.data) for m in msgs if m.msgtype == ts.AXLEBOX_TYPE]
    speeds = [ts.deserialize(m.data, m.msgtype) for m in msgs if m.msgtype == ts.TWIST_STAMPED_TYPE]
    assert len(blocks) == len(speeds) == 5
    t = np.arange(450) / FS
    v = 10.0 + 5.0 * t
    for b, block in enumerate(blocks):
        i0, i1 = 100 * b, min(100 * b + 100, 450)
        assert block.stamp_ns == 1000 * 10**9 + round(t[i0] * 1e9)
        assert block.data.shape == (2, i1 - i0)
        np.testing.assert_allclose(block.data[0], G * np.sin(2 * np.pi * 50 * t[i0:i1]), atol=1e-5)
        np.testing.assert_allclose(block.data[1], np.cos(2 * np.pi * 20 * t[i0:i1]), atol=1e-5)
        assert block.speed_mps == pytest.approx(v[i0:i1].mean(), rel=1e-9)
        # Exact integral of the linear speed from the first sample.
        assert block.distance_m == pytest.approx(10.0 * t[i0] + 2.5 * t[i0] ** 2, rel=1e-6)
        assert block.sample_rate_hz == pytest.approx(FS)
        assert speeds[b].twist.linear.x == block.speed_mps
        assert ts.stamp_to_ns(speeds[b].header) == block.stamp_ns
    assert [m.log_time_ns for m in msgs if m.msgtype == ts.AXLEBOX_TYPE] == [
        b.stamp_ns for b in blocks
    ]


def test_convert_block_seconds_and_drop_partial(tmp_path: Path) -> None:
    cfg = _config(tmp_path, block_samples=None, block_s=0.2, keep_partial_block=False)
    text = yaml.safe_load(cfg.read_text())
    del text["block_samples"]
    cfg.write_text(yaml.safe_dump(text))
    res = convert_csv(_csv(tmp_path), cfg, tmp_path / "bag")
    assert (res.n_blocks, res.samples_per_block, res.n_samples) == (2, 200, 400)


def test_example_config_and_shipped_csv(tmp_path: Path) -> None:
    res = convert_csv(
        REPO / "data" / "axlebox_measured_example.csv",
        REPO / "config" / "convert_example.yaml",
        tmp_path / "bag",
    )
    assert res.n_blocks == 5
    assert res.sample_rate_hz == 2000.0
    info = bags.bag_info(tmp_path / "bag")
    assert info.start_ns == 1_700_000_000 * 10**9
    measured = bags.iter_messages(tmp_path / "bag", ["/polywear/axlebox/measured"])
    block = ts.decode_axlebox(next(iter(measured)).data)
    # speed_kmh = 70 + 2 t: the first block (t = 0 .. 0.0995 s) has mean 70.0995 km/h.
    assert block.speed_mps == pytest.approx(70.0995 / 3.6, rel=1e-6)
    # the pulse counter (axle 1) and the tacho (axle 2) of 90 pulses on r = 0.625 m at that speed
    assert (res.n_encoder, res.encoder_rate_hz) == (50, 100.0)
    last = ts.decode_joint_state(
        list(bags.iter_messages(tmp_path / "bag", [ts.ENCODER_TOPIC]))[-1].data
    )
    assert last[1] == ("axle1", "axle2")
    t = 0.49  # the 50th read
    phi = (70.0 * t + t**2) / 3.6 / 0.625
    step = 2 * np.pi / 90
    assert last[2][0] == pytest.approx(np.floor(phi / step) * step, abs=1e-9)
    assert last[2][1] == pytest.approx(phi, rel=1e-5)
    assert last[3][1] == pytest.approx((70.0 + 2 * t) / 3.6 / 0.625, rel=1e-5)


def test_ros_parameter_file_form(tmp_path: Path) -> None:
    cfg = tmp_path / "p.yaml"
    cfg.write_text(
        yaml.safe_dump({"polywear_convert": {"ros__parameters": {"channels": {"acc_b": None}}}})
    )
    loaded = load_convert_config(cfg)
    assert loaded.channels[0].name == "acc_b"
    assert loaded.channels[0].scale == 1.0


def _convert_error(tmp_path: Path, csv: Path, cfg: Path | None = None) -> str:
    with pytest.raises(InputError) as info:
        convert_csv(csv, cfg or _config(tmp_path), tmp_path / "bag")
    assert not (tmp_path / "bag").exists()  # nothing half-written
    text = _one_line(info.value)
    assert str(csv) in text
    return text


def test_nan_row(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(7, "acc_b"): "nan"}))
    assert "line 9, column 'acc_b'" in text
    assert "nan" in text


def test_non_numeric_and_ragged(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(3, "v"): "fast"}))
    assert "line 5, column 'v'" in text
    assert "'fast'" in text
    ragged = tmp_path / "r.csv"
    ragged.write_text("t,acc_a_g,acc_b,v\n0,1,2,3\n0.001,1,2\n")
    assert "line 3" in _convert_error(tmp_path, ragged)


def test_non_monotonic_time(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(10, "t"): "0.005"}))
    assert "line 12, column 't'" in text
    assert "time must increase" in text


def test_duplicated_time(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(10, "t"): "0.009"}))
    assert "line 12, column 't'" in text
    assert "duplicated time" in text


def test_non_uniform_rate(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(20, "t"): "0.0205"}))
    assert "line 22, column 't'" in text
    assert "uniform sample rate" in text


def test_declared_rate_mismatch(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path), _config(tmp_path, sample_rate_hz=5000.0))
    assert "5000 Hz" in text


def test_missing_speed_column(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path), _config(tmp_path, speed_column="speed"))
    assert "speed column" in text
    assert "'speed'" in text
    assert "acc_a_g" in text  # lists the columns there are


def test_missing_channel_column(tmp_path: Path) -> None:
    cfg = _config(tmp_path, channels={"acc_c": {"name": "axle2_left_z"}})
    text = _convert_error(tmp_path, _csv(tmp_path), cfg)
    assert "channel column" in text
    assert "'acc_c'" in text


def test_negative_speed(tmp_path: Path) -> None:
    text = _convert_error(tmp_path, _csv(tmp_path, edit={(30, "v"): "-1.5"}))
    assert "line 32, column 'v'" in text
    assert "-1.5" in text


def test_too_few_rows_and_missing_file(tmp_path: Path) -> None:
    short = tmp_path / "s.csv"
    short.write_text("t,acc_a_g,acc_b,v\n0,1,2,3\n")
    assert "at least 2 sample rows" in _convert_error(tmp_path, short)
    assert "readable CSV" in _convert_error(tmp_path, tmp_path / "none.csv")


@pytest.mark.parametrize(
    ("extra", "parameter"),
    [
        ({"blok_s": 0.1}, "blok_s"),
        ({"block_s": 0.1}, "block_samples"),
        ({"block_samples": 0}, "block_samples"),
        ({"speed_scale": -1.0}, "speed_scale"),
        ({"rate_tolerance": "big"}, "rate_tolerance"),
        ({"channels": {}}, "channels"),
        ({"channels": {"acc_b": {"scale": 0}}}, "channels.acc_b.scale"),
        ({"channels": {"acc_b": {"nme": "x"}}}, "channels.acc_b"),
        ({"channels": {"acc_a_g": {"name": "x"}, "acc_b": {"name": "x"}}}, "channels"),
        ({"encoders": {}}, "encoders"),
        ({"encoders": {"axle1": {"angle_column": "t", "unit": "deg"}}}, "encoders.axle1.unit"),
        ({"encoders": {"axle1": {"rate_column": "t", "unit": "rad"}}}, "encoders.axle1.unit"),
        (
            {"encoders": {"axle1": {"angle_column": "t", "rate_column": "v", "unit": "rad"}}},
            "encoders.axle1",
        ),
        ({"encoders": {"axle1": {"unit": "rad"}}}, "encoders.axle1"),
        ({"encoders": {"axle1": {"column": "t", "unit": "rad"}}}, "encoders.axle1"),
        (
            {"encoders": {"axle1": {"angle_column": "t", "unit": "pulses"}}},
            "encoders.axle1.pulses_per_revolution",
        ),
        (
            {"encoders": {"axle1": {"rate_column": "t", "unit": "hz", "pulses_per_revolution": 0}}},
            "encoders.axle1.pulses_per_revolution",
        ),
        (
            {
                "encoders": {
                    "axle1": {"angle_column": "t", "unit": "rad", "pulses_per_revolution": 9}
                }
            },
            "encoders.axle1.pulses_per_revolution",
        ),
        ({"encoder_rate_hz": 0.0}, "encoder_rate_hz"),
        ({"encoder_topic": 5}, "encoder_topic"),
    ],
)
def test_config_errors(tmp_path: Path, extra: dict[str, object], parameter: str) -> None:
    cfg = _config(tmp_path, **extra)
    with pytest.raises(ConfigError) as info:
        convert_csv(_csv(tmp_path), cfg, tmp_path / "bag")
    text = _one_line(info.value)
    assert str(cfg) in text
    assert f"parameter {parameter!r}" in text


def test_config_file_problems(tmp_path: Path) -> None:
    with pytest.raises(ConfigError, match="readable YAML"):
        load_convert_config(tmp_path / "missing.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("channels: [1, 2\n")
    with pytest.raises(ConfigError, match="valid YAML") as info:
        load_convert_config(bad)
    assert str(bad) in _one_line(info.value)


def test_output_exists(tmp_path: Path) -> None:
    (tmp_path / "bag").mkdir()
    with pytest.raises(BagError, match="exists already"):
        convert_csv(_csv(tmp_path), _config(tmp_path), tmp_path / "bag")


# --- axle encoders and tachos -> sensor_msgs/JointState --------------------------------------

RADIUS = 0.5
PULSES = 60


def _encoder_csv(tmp_path: Path, n: int = 450) -> Path:
    """The CSV of _csv plus encoder and tacho columns of one axle rolling on RADIUS at v."""
    t = np.arange(n) / FS
    v = 10.0 + 5.0 * t
    omega = v / RADIUS  # rad/s
    phi = (10.0 * t + 2.5 * t**2) / RADIUS  # its exact integral
    cols = {
        "t": t,
        "acc_a_g": np.sin(2 * np.pi * 50 * t),
        "acc_b": np.cos(2 * np.pi * 20 * t),
        "v": v,
        "enc_pulses": np.floor(phi / (2 * np.pi / PULSES)),
        "tacho_hz": omega * PULSES / (2 * np.pi),
        "phi_rad": phi,
        "tacho_rps": omega / (2 * np.pi),
    }
    path = tmp_path / "acc_enc.csv"
    lines = [",".join(cols)] + [
        ",".join(f"{x:.9f}" for x in row) for row in zip(*cols.values(), strict=True)
    ]
    path.write_text("\n".join(lines) + "\n")
    return path


ENCODERS = {
    "axle1": {"angle_column": "enc_pulses", "unit": "pulses", "pulses_per_revolution": PULSES},
    "axle2": {"rate_column": "tacho_hz", "unit": "hz", "pulses_per_revolution": PULSES},
    "axle3": {"angle_column": "phi_rad", "unit": "rad"},
    "axle4": {"rate_column": "tacho_rps", "unit": "rev/s"},
}


def test_encoders_become_joint_states(tmp_path: Path) -> None:
    cfg = _config(tmp_path, encoders=ENCODERS, encoder_rate_hz=100.0, start_time_s=1000.0)
    res = convert_csv(_encoder_csv(tmp_path), cfg, tmp_path / "bag")
    assert (res.n_blocks, res.n_encoder, res.encoder_rate_hz) == (5, 45, 100.0)
    msgs = list(bags.iter_messages(tmp_path / "bag"))
    assert {m.topic for m in msgs} == {
        "/polywear/axlebox/measured",
        "/polywear/vehicle/speed",
        ts.ENCODER_TOPIC,
    }
    joint = [ts.decode_joint_state(m.data) for m in msgs if m.topic == ts.ENCODER_TOPIC]
    stamps = np.array([j[0] for j in joint])
    rows = np.arange(0, 450, 10)
    t = rows / FS
    np.testing.assert_array_equal(stamps, 1000 * 10**9 + np.round(t * 1e9).astype(np.int64))
    assert all(j[1] == ("axle1", "axle2", "axle3", "axle4") for j in joint)
    pos = np.stack([j[2] for j in joint])
    vel = np.stack([j[3] for j in joint])
    phi = (10.0 * t + 2.5 * t**2) / RADIUS
    omega = (10.0 + 5.0 * t) / RADIUS
    step = 2 * np.pi / PULSES
    # pulse count: whole pulses below the angle; rad: the angle
    np.testing.assert_allclose(pos[:, 0], np.floor(phi / step) * step, atol=1e-9)
    np.testing.assert_allclose(pos[:, 2], phi, atol=1e-8)
    # tachos: the cumulative trapezoid of a linear rate is its exact integral
    np.testing.assert_allclose(pos[:, 1], phi, atol=1e-6)
    np.testing.assert_allclose(pos[:, 3], phi, atol=1e-6)
    np.testing.assert_allclose(vel[:, 1], omega, rtol=1e-8)
    np.testing.assert_allclose(vel[:, 3], omega, rtol=1e-8)
    # angle columns: the difference over the last interval (the first: over the next one)
    np.testing.assert_allclose(vel[1:, 2], np.diff(phi) / 0.01, rtol=1e-6)
    assert vel[0, 2] == pytest.approx(vel[1, 2])
    np.testing.assert_allclose(vel[1:, 0], np.diff(pos[:, 0]) / 0.01, rtol=1e-9)
    # receive order: each block after the encoder read at its first sample
    logs = [m.log_time_ns for m in msgs]
    assert logs == sorted(logs)
    first_block = next(i for i, m in enumerate(msgs) if m.topic == "/polywear/axlebox/measured")
    assert msgs[first_block - 1].topic == ts.ENCODER_TOPIC


def test_encoder_rate_and_columns_are_checked(tmp_path: Path) -> None:
    csv = _encoder_csv(tmp_path)
    cfg = _config(tmp_path, encoders=ENCODERS, encoder_rate_hz=5000.0)
    with pytest.raises(ConfigError) as info:
        convert_csv(csv, cfg, tmp_path / "bag")
    text = _one_line(info.value)
    assert "parameter 'encoder_rate_hz'" in text
    assert "at most the sample rate of the CSV, 1000 Hz" in text
    assert not (tmp_path / "bag").exists()
    cfg = _config(tmp_path, encoders={"axle1": {"angle_column": "enc9", "unit": "rad"}})
    text = _convert_error(tmp_path, csv, cfg)
    assert "encoder 'axle1' column" in text
    assert "enc9" in text
    bad = tmp_path / "nan.csv"
    lines = csv.read_text().splitlines()
    cells = lines[3].split(",")
    cells[4] = "nan"
    lines[3] = ",".join(cells)
    bad.write_text("\n".join(lines) + "\n")
    text = _convert_error(tmp_path, bad, _config(tmp_path, encoders=ENCODERS))
    assert "line 4, column 'enc_pulses'" in text
    assert load_convert_config(_config(tmp_path)).encoders == ()
