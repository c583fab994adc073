"""Every bag the project writes decodes with the independent MCAP readers (issue 14 item 8).

The bags are read with ``mcap`` + ``mcap-ros2-support`` (``mcap.reader.make_reader`` with
``mcap_ros2.decoder.DecoderFactory``): their own CDR decoder, driven by the message
definitions stored in the bag, not rosbags (the project's reader and writer). The decoded
fields are compared with what the writer was given:

- a bag of ``polywear bag convert``: the CSV's numbers times the configured scales (plain
  numpy on the CSV), its time column plus the start time, the channel names of the config;
- a bag recorded by the ``bag_record`` node, started by the shipped bag_roundtrip.launch.yaml
  (``polywear launch``) replaying the converted bag: every message as in the source bag;
- the demo bag (data/demo_bag, what ``polywear demo`` replays): counts and topics of its
  metadata.yaml, the block layout of its generator settings (truth.json), stamps on the block
  grid, and every field equal to the rosbags decoding; a short bag from the same generator
  (``write_demo_bag``, with an encoder) against the generator's own account (``DemoBagInfo``).
"""

from __future__ import annotations

import csv
import dataclasses
import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import ROOT, polywear
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

from polywear_ros.io.bags import iter_decoded

AXLEBOX = "/polywear/axlebox/measured"
SPEED = "/polywear/vehicle/speed"
ENCODER = "/polywear/vehicle/joint_states"
NS = 1_000_000_000


def mcap_messages(bag: Path) -> list[tuple[str, str, int, Any]]:
    """(topic, schema name, log time ns, decoded message) of every message, in log-time order."""
    (file,) = sorted(bag.glob("*.mcap"))
    with file.open("rb") as stream:
        reader = make_reader(stream, decoder_factories=[DecoderFactory()])
        assert reader.get_header().profile == "ros2"
        return [
            (channel.topic, schema.name, message.log_time, decoded)
            for schema, channel, message, decoded in reader.iter_decoded_messages(
                log_time_order=True
            )
        ]


def _stamp(msg: Any) -> int:
    return int(msg.header.stamp.sec) * NS + int(msg.header.stamp.nanosec)


def _blocks(messages: list[tuple[str, str, int, Any]]) -> list[Any]:
    return [m for topic, _, _, m in messages if topic == AXLEBOX]


# --------------------------------------------------------------------------------------------
# polywear bag convert
# --------------------------------------------------------------------------------------------


@pytest.fixture(scope="module")
def converted(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("converted") / "bag"
    result = polywear(
        [
            "bag",
            "convert",
            str(ROOT / "data" / "axlebox_measured_example.csv"),
            "--config",
            str(ROOT / "config" / "convert_example.yaml"),
            "-o",
            str(out),
        ]
    )
    assert result.returncode == 0, result.stderr
    return out


def _csv_columns() -> dict[str, np.ndarray]:
    with (ROOT / "data" / "axlebox_measured_example.csv").open(encoding="utf-8") as handle:
        rows = list(csv.reader(handle))
    header, values = rows[0], np.array(rows[1:], dtype=np.float64)
    return {name: values[:, i] for i, name in enumerate(header)}


def test_converted_bag_holds_the_csv_samples(converted: Path) -> None:
    config = yaml.safe_load((ROOT / "config" / "convert_example.yaml").read_text())
    columns = _csv_columns()
    messages = mcap_messages(converted)
    blocks = _blocks(messages)
    n_rows = columns["time_s"].size
    fs = float(config["sample_rate_hz"])
    per = round(config["block_s"] * fs)
    assert len(blocks) == math.ceil(n_rows / per)  # keep_partial_block: true
    names = [spec["name"] for spec in config["channels"].values()]
    expected = np.stack(
        [columns[col] * spec["scale"] for col, spec in config["channels"].items()]
    ).astype(np.float32)
    start_ns = round(config["start_time_s"] * NS)
    for k, block in enumerate(blocks):
        lo, hi = k * per, min((k + 1) * per, n_rows)
        assert list(block.channels) == names
        assert block.sample_rate_hz == fs
        assert block.samples_per_channel == hi - lo
        data = np.asarray(block.data, dtype=np.float32).reshape(len(names), hi - lo)
        np.testing.assert_array_equal(data, expected[:, lo:hi])
        assert _stamp(block) == start_ns + round(columns["time_s"][lo] * NS)
        assert block.header.frame_id == config["frame_id"]
        speed = columns[config["speed_column"]][lo:hi] * config["speed_scale"]
        assert block.speed_mps == pytest.approx(speed.mean(), rel=1e-12)
    speeds = [m for topic, _, _, m in messages if topic == SPEED]
    assert [_stamp(m) for m in speeds] == [_stamp(b) for b in blocks]
    assert [m.twist.linear.x for m in speeds] == [b.speed_mps for b in blocks]
    # The encoders: one JointState every round(fs / encoder_rate_hz) rows, the pulse counter's
    # angle 2 pi / 90 per pulse.
    joints = [(m, t) for topic, _, t, m in messages if topic == ENCODER]
    step = round(fs / config["encoder_rate_hz"])
    assert len(joints) == math.ceil(n_rows / step)
    for j, (msg, log_ns) in enumerate(joints):
        assert list(msg.name) == list(config["encoders"])
        assert msg.position[0] == pytest.approx(
            columns["enc1_pulses"][j * step] * 2 * math.pi / 90, abs=1e-12
        )
        assert log_ns == _stamp(msg) == start_ns + round(columns["time_s"][j * step] * NS)
    schemas = {topic: schema for topic, schema, _, _ in messages}
    assert schemas == {
        AXLEBOX: "polywear_msgs/msg/AxleBoxAcceleration",
        SPEED: "geometry_msgs/msg/TwistStamped",
        ENCODER: "sensor_msgs/msg/JointState",
    }


# --------------------------------------------------------------------------------------------
# bag_record, through the shipped launch file
# --------------------------------------------------------------------------------------------


def test_recorded_bag_holds_every_replayed_message(
    ros_env: dict[str, str], converted: Path, tmp_path: Path
) -> None:
    recorded = tmp_path / "recorded"
    result = polywear(
        [
            "launch",
            "polywear_ros",
            "bag_roundtrip.launch.yaml",
            f"bag:={converted}",
            f"output:={recorded}",
            "rate:=5.0",
        ],
        env=ros_env,
        timeout=180,
    )
    assert result.returncode == 0, result.stderr
    source = mcap_messages(converted)
    got = mcap_messages(recorded)
    # bag_record.yaml records the block and speed topics (not the encoder topic).
    wanted = [m for m in source if m[0] in (AXLEBOX, SPEED)]
    assert Counter(t for t, *_ in got) == Counter(t for t, *_ in wanted)
    assert {(t, s) for t, s, _, _ in got} == {(t, s) for t, s, _, _ in wanted}
    by_key = {(t, _stamp(m)): m for t, _, _, m in got}
    for topic, _, _, msg in wanted:
        copy = by_key[(topic, _stamp(msg))]
        if topic == AXLEBOX:
            assert list(copy.channels) == list(msg.channels)
            assert copy.samples_per_channel == msg.samples_per_channel
            np.testing.assert_array_equal(np.asarray(copy.data), np.asarray(msg.data))
            assert (copy.speed_mps, copy.distance_m) == (msg.speed_mps, msg.distance_m)
        else:
            assert copy.twist.linear.x == msg.twist.linear.x
    # Log times are the receive times: increasing per topic, after the messages' own stamps
    # (the source was written at 2023 stamps, the replay runs now).
    for topic in (AXLEBOX, SPEED):
        times = [t for name, _, t, _ in got if name == topic]
        assert times == sorted(times)
        assert times[0] > max(_stamp(m) for name, _, _, m in got if name == topic)
    metadata = yaml.safe_load((recorded / "metadata.yaml").read_text())
    info = metadata["rosbag2_bagfile_information"]
    assert info["message_count"] == len(got)


# --------------------------------------------------------------------------------------------
# the demo bag
# --------------------------------------------------------------------------------------------


def test_demo_bag_decodes_as_its_metadata_and_generator_settings_say() -> None:
    bag = ROOT / "data" / "demo_bag"
    messages = mcap_messages(bag)
    info = yaml.safe_load((bag / "metadata.yaml").read_text())["rosbag2_bagfile_information"]
    counts = {
        t["topic_metadata"]["name"]: t["message_count"] for t in info["topics_with_message_count"]
    }
    assert Counter(t for t, *_ in messages) == counts
    assert info["message_count"] == len(messages)
    cfg = json.loads((bag / "truth.json").read_text())["config"]
    fs = cfg["sample_rate_hz"]
    per = round(cfg["block_s"] * fs)
    blocks = _blocks(messages)
    for k, block in enumerate(blocks):
        assert block.sample_rate_hz == fs
        assert block.samples_per_channel == per
        assert len(block.data) == per * len(block.channels)
        assert _stamp(block) == cfg["start_ns"] + round(k * per * NS / fs)
    speeds = [m for t, _, _, m in messages if t == SPEED]
    step = NS / cfg["speed_topic_rate_hz"]
    grid = [cfg["start_ns"] + round(j * step) for j in range(len(speeds))]
    assert [_stamp(m) for m in speeds] == grid
    # Every field as the project's reader (rosbags) decodes it.
    ours = [msg for _, _, msg in iter_decoded(bag, [AXLEBOX])]
    assert len(ours) == len(blocks)
    for msg, theirs in zip(ours, blocks, strict=True):
        assert list(msg.channels) == list(theirs.channels)
        np.testing.assert_array_equal(np.asarray(msg.data), np.asarray(theirs.data))
        assert (msg.speed_mps, msg.distance_m) == (theirs.speed_mps, theirs.distance_m)


def test_demo_generator_bag_holds_what_the_generator_reports(tmp_path: Path) -> None:
    from polywear_ros.programs.studies.demo_data import load_demo_bag_config, write_demo_bag

    cfg = load_demo_bag_config(ROOT / "config" / "demo.yaml")
    cfg = dataclasses.replace(
        cfg, duration_s=1.0, encoder_pulses_per_revolution=100, encoder_rate_hz=100.0
    )
    written = write_demo_bag(tmp_path / "demo", cfg, base_dir=ROOT, progress=False)
    messages = mcap_messages(written.path)
    blocks = _blocks(messages)
    assert len(blocks) == written.n_blocks
    assert [list(b.channels) for b in blocks] == [list(written.channels)] * written.n_blocks
    assert [b.speed_mps for b in blocks] == written.block_speed_mps.tolist()
    assert sum(t == SPEED for t, *_ in messages) == written.n_speed
    joints = [m for t, _, _, m in messages if t == ENCODER]
    assert len(joints) == written.n_encoder > 0
    # The pulse-wheel angle is quantised to 2 pi / 100.
    positions = np.array([list(m.position) for m in joints])
    np.testing.assert_allclose(
        positions / (2 * math.pi / 100), np.round(positions / (2 * math.pi / 100)), atol=1e-6
    )
