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
    block = ts.decode_axlebox(next(iter(bags.iter_messages(tmp_path / "bag"))).data)
    # speed_kmh = 70 + 2 t: the first block (t = 0 .. 0.0995 s) has mean 70.0995 km/h.
    assert block.speed_mps == pytest.approx(70.0995 / 3.6, rel=1e-6)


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
