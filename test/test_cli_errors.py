"""Bad input at the command line: one line naming the input, exit code 2, no traceback."""

from __future__ import annotations

from pathlib import Path

import pytest
from conftest import polywear

from polywear_ros.io.samplebag import write_sample_bag


def _assert_one_line_error(result: object, *needles: str) -> None:
    stderr = result.stderr  # type: ignore[attr-defined]
    assert result.returncode == 2, stderr  # type: ignore[attr-defined]
    assert "Traceback" not in stderr, stderr
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1, stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])


@pytest.fixture
def short_bag(tmp_path: Path) -> Path:
    path = tmp_path / "short"
    write_sample_bag(path, duration_s=2.0, channels=4)
    return path


def test_truncated_mcap(tmp_path: Path, short_bag: Path) -> None:
    mcap = next(short_bag.glob("*.mcap"))
    data = mcap.read_bytes()
    broken = tmp_path / "broken"
    broken.mkdir()
    (broken / mcap.name).write_bytes(data[: len(data) // 2])
    (broken / "metadata.yaml").write_text((short_bag / "metadata.yaml").read_text())
    for command in (["bag", "info", str(broken)], ["bag", "play", str(broken)]):
        _assert_one_line_error(polywear(command), str(broken))


def test_directory_that_is_not_a_bag(tmp_path: Path) -> None:
    _assert_one_line_error(
        polywear(["bag", "info", str(tmp_path)]), str(tmp_path), "not a rosbag2 bag"
    )


def test_topic_filter_matching_nothing(short_bag: Path) -> None:
    result = polywear(["bag", "play", str(short_bag), "--topics", "/nothing/here"])
    _assert_one_line_error(result, "/nothing/here", "/polywear/axlebox/measured")


def test_unknown_message_type(tmp_path: Path) -> None:
    from rosbags.rosbag2 import Writer
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    store = get_typestore(Stores.ROS2_JAZZY)
    store.register(get_types_from_msg("float64 value", "mystery_msgs/msg/Thing"))
    path = tmp_path / "unknown"
    with Writer(path, version=9) as writer:
        conn = writer.add_connection("/thing", "mystery_msgs/msg/Thing", typestore=store)
        msg = store.types["mystery_msgs/msg/Thing"](value=1.0)
        writer.write(conn, 1, store.serialize_cdr(msg, "mystery_msgs/msg/Thing"))
    _assert_one_line_error(polywear(["bag", "play", str(path)]), "mystery_msgs/msg/Thing")


def _write_csv(path: Path, rows: list[str]) -> Path:
    path.write_text("time_s,axle1_left_z,speed_mps\n" + "\n".join(rows) + "\n")
    return path


@pytest.fixture
def convert_config(tmp_path: Path) -> Path:
    config = tmp_path / "convert.yaml"
    config.write_text(
        "time_column: time_s\nspeed_column: speed_mps\nblock_samples: 2\n"
        "channels:\n  axle1_left_z: {name: axle1_left_z}\n"
    )
    return config


@pytest.mark.parametrize(
    ("rows", "needle"),
    [
        (["0.0,1.0,10.0", "0.001,nan,10.0", "0.002,1.0,10.0", "0.003,1.0,10.0"], "NaN"),
        (["0.0,1.0,10.0", "0.002,1.0,10.0", "0.001,1.0,10.0", "0.003,1.0,10.0"], "time"),
    ],
    ids=["nan-row", "non-monotonic-time"],
)
def test_bad_csv(tmp_path: Path, convert_config: Path, rows: list[str], needle: str) -> None:
    csv = _write_csv(tmp_path / "in.csv", rows)
    result = polywear(
        ["bag", "convert", str(csv), "--config", str(convert_config), "-o", str(tmp_path / "out")]
    )
    _assert_one_line_error(result, str(csv), needle)


def test_csv_without_speed_column(tmp_path: Path, convert_config: Path) -> None:
    csv = tmp_path / "nospeed.csv"
    csv.write_text("time_s,axle1_left_z\n0.0,1.0\n0.001,1.0\n0.002,1.0\n")
    result = polywear(
        ["bag", "convert", str(csv), "--config", str(convert_config), "-o", str(tmp_path / "out")]
    )
    _assert_one_line_error(result, "speed_mps")


def test_parameter_file_out_of_range(
    ros_env: dict[str, str], tmp_path: Path, short_bag: Path
) -> None:
    params = tmp_path / "replay.yaml"
    params.write_text(
        f"bag_replay:\n  ros__parameters:\n    bag_path: {short_bag}\n    rate: -3.0\n"
    )
    result = polywear(
        ["run", "bag_replay", "--ros-args", "--params-file", str(params)], env=ros_env
    )
    _assert_one_line_error(result, str(params), "rate", "-3.0", "[0.01, 1000]")
