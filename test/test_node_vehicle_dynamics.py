"""Node vehicle_dynamics: blocks that join into the library's one long run, OOR updates, bad input.

Over a real ROS 2 graph the nodes run as separate processes (``polywear run <node> --ros-args
--params-file <file written by the test>``): track_excitation feeds vehicle_dynamics, and the
received ContactState blocks concatenated must equal :func:`polywear_ros.physics.dynamics.simulate`
over
the whole distance on the same seeded track (float32, as the track travels on the topic). The
block stitching (each block continues from the previous final state) is measured and asserted
at 1e-9 of the signal's largest value (about 1e-12 is measured). A latched OorProfile published
before the start must make the force fluctuate at f = V O / C. The block logic itself
(:class:`polywear_ros.physics.dynamics.streaming.BlockSimulator`, no ROS) is tested in
test_dynamics_streaming.py.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pytest
import yaml
from conftest import ROOT, polywear, start_polywear

from polywear_ros.io.config import load_parameter_file

VD_CONFIG = ROOT / "config" / "vehicle_dynamics.yaml"
TE_CONFIG = ROOT / "config" / "track_excitation.yaml"
MODEL_CONFIG = ROOT / "config" / "wheelset_table3_1.yaml"
SPEED = 19.44
RATE = 5000.0
DURATION_S = 0.3  # three blocks of 0.1 s
STITCH_TOL = 1e-9  # of the largest |value| of a signal; measured about 1e-12
CONTACT_FIELDS = (
    "rolling_angle_rad",
    "normal_force_n",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin_1pm",
    "semi_axis_a_m",
    "semi_axis_b_m",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
)
LIBRARY_FIELDS = {
    "rolling_angle_rad": "rolling_angle_rad",
    "normal_force_n": "normal_force_n",
    "creepage_longitudinal": "creepage_longitudinal",
    "creepage_lateral": "creepage_lateral",
    "spin_1pm": "spin_1pm",
    "semi_axis_a_m": "semi_axis_a_m",
    "semi_axis_b_m": "semi_axis_b_m",
    "kalker_c11": "c11",
    "kalker_c22": "c22",
    "kalker_c23": "c23",
}


def _params_file(path: Path, node: str, base: Path, **overrides: Any) -> Path:
    """Write a parameter file: the shipped one of the node with some values changed."""
    values = load_parameter_file(base, node)
    values.update(overrides)
    path.write_text(yaml.safe_dump({node: {"ros__parameters": values}}))
    return path


#: A profile published once before the node starts reaches a volatile subscription only through
#: a republication; a latching publisher like this test's needs the subscription made transient
#: local through the QoS override (docs/decisions.md D30).
LATCHED_OOR = {
    "qos_overrides": {"/polywear/oor": {"subscription": {"durability": "transient_local"}}}
}


def _vd_file(tmp_path: Path, **overrides: Any) -> Path:
    values: dict[str, Any] = {
        "model_config": str(MODEL_CONFIG),
        "speed_mps": SPEED,
        "length_m": SPEED * DURATION_S,
        "block_s": 0.1,
        "output_rate_hz": RATE,
        "stamp_origin": "zero",
        "wait_for_subscribers": 1,
        "exit_when_done": True,
    }
    values.update(overrides)
    return _params_file(tmp_path / "vehicle_dynamics.yaml", "vehicle_dynamics", VD_CONFIG, **values)


class Graph:
    """This test's side of the graph: contact, axle-box and /diagnostics taps, an OOR publisher."""

    def __init__(self, name: str) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import AxleBoxAcceleration, ContactState, OorProfile
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS, STATUS_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node(name, context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.contact: list[Any] = []
        self.axlebox: list[Any] = []
        self.statuses: list[Any] = []
        self.OorProfile = OorProfile
        self.node.create_subscription(
            ContactState, "/polywear/contact", self.contact.append, SAMPLE_QOS
        )
        self.node.create_subscription(
            AxleBoxAcceleration, "/polywear/axlebox/simulated", self.axlebox.append, SAMPLE_QOS
        )
        self.node.create_subscription(
            DiagnosticArray, "/diagnostics", lambda m: self.statuses.extend(m.status), STATUS_QOS
        )
        self.oor = self.node.create_publisher(OorProfile, "/polywear/oor", ALERT_QOS)

    def spin_until(self, condition: Callable[[], bool], timeout: float, log: Path) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, log.read_text() if log.exists() else "<no log>"
            self.executor.spin_once(timeout_sec=0.02)
        for _ in range(10):  # what is still queued
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _wheel_arrays(blocks: Sequence[Any], wheel: str) -> dict[str, np.ndarray]:
    mine = [b for b in blocks if b.wheel_id == wheel]
    return {
        f: np.concatenate([np.frombuffer(getattr(b, f), dtype=np.float64) for b in mine])
        for f in CONTACT_FIELDS
    }


def _relative_error(got: np.ndarray, expected: np.ndarray) -> float:
    assert got.shape == expected.shape, (got.shape, expected.shape)
    scale = float(np.max(np.abs(expected)))
    return (
        float(np.max(np.abs(got - expected))) / scale if scale > 0 else float(np.max(np.abs(got)))
    )


def _run(process: Any, graph: Graph, log: Path, timeout: float = 90.0) -> None:
    graph.spin_until(lambda: process.poll() is not None, timeout, log)
    assert process.wait(timeout=30) == 0, log.read_text()


def test_fed_by_track_excitation_equals_one_library_run(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    """(a) track_excitation -> vehicle_dynamics over topics = simulate() on the whole distance."""
    from polywear_ros.physics.dynamics import load_model, simulate
    from polywear_ros.physics.excitation.track import track_from_profiles, track_irregularity

    seed, track_length = 11, 12.0
    te_file = _params_file(
        tmp_path / "track_excitation.yaml",
        "track_excitation",
        TE_CONFIG,
        seed=seed,
        length_m=track_length,
        block_length_m=2.0,
        lookahead_m=1.0e6,
        speed_mps=SPEED,
        wait_for_subscribers=1,
    )
    vd_file = _vd_file(tmp_path, use_irregularity_topic=True, realtime_factor=0.0, oor_wait_s=0.0)
    graph = Graph("vehicle_dynamics_test_a")
    vd_log, te_log = tmp_path / "vd.log", tmp_path / "te.log"
    vd = start_polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(vd_file)], ros_env, vd_log
    )
    te = start_polywear(
        ["run", "track_excitation", "--ros-args", "--params-file", str(te_file)], ros_env, te_log
    )
    try:
        _run(vd, graph, vd_log)
        assert te.wait(timeout=60) == 0, te_log.read_text()
    finally:
        for process in (vd, te):
            if process.poll() is None:
                process.kill()
        graph.close()

    # The library on the same track (as it travels on the topic: float32 samples).
    p = load_parameter_file(te_file, "track_excitation")
    exact = track_irregularity(
        p["spectrum"],
        track_length,
        p["spacing_m"],
        seed,
        tuple(p["band_m"]),
        include=p["include"] or None,
    )
    rails = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
    track = track_from_profiles(
        exact.distance_m,
        **{n: np.asarray(getattr(exact, n), np.float32).astype(np.float64) for n in rails},
    )
    model = load_model(MODEL_CONFIG)
    expected = simulate(model, SPEED, SPEED * DURATION_S, irregularity=track, output_rate_hz=RATE)
    n = expected.time_s.shape[0]
    assert n == round(DURATION_S * RATE) + 1

    assert len(graph.contact) == 3 * len(model.wheel_ids)
    assert len(graph.axlebox) == 3
    errors: dict[str, float] = {}
    for wheel in model.wheel_ids:
        got = _wheel_arrays(graph.contact, wheel)
        ref = expected.contact[wheel]
        for field in CONTACT_FIELDS:
            errors[f"{wheel}.{field}"] = _relative_error(
                got[field], np.asarray(getattr(ref, LIBRARY_FIELDS[field]))
            )
        assert np.std(got["normal_force_n"]) > 100.0  # the track does excite the wheel
        assert np.all(np.diff(got["rolling_angle_rad"]) > 0)  # unwrapped, continuous
    worst = max(errors, key=lambda k: errors[k])
    print(
        f"stitching error (max |block run - one run| / max |one run|): worst {worst} "
        f"{errors[worst]:.3g}; " + ", ".join(f"{k} {v:.2g}" for k, v in errors.items())
    )
    assert errors[worst] <= STITCH_TOL, errors

    first = [b for b in graph.contact if b.wheel_id == "1L"]
    assert [len(b.normal_force_n) for b in first] == [500, 500, 501]
    stamps = [b.header.stamp.sec + 1e-9 * b.header.stamp.nanosec for b in first]
    np.testing.assert_allclose(stamps, [0.0, 0.1, 0.2], atol=1e-9)
    assert all(b.speed_mps == SPEED and b.nominal_radius_m == 0.625 for b in first)
    assert all(b.sample_rate_hz == RATE for b in first)

    box = graph.axlebox
    assert list(box[0].channels) == [
        "axle1_left_z",
        "axle1_left_y",
        "axle1_left_x",
        "axle1_right_z",
        "axle1_right_y",
        "axle1_right_x",
    ]
    np.testing.assert_allclose(
        [b.distance_m for b in box], [0.0, 0.1 * SPEED, 0.2 * SPEED], rtol=1e-12, atol=1e-12
    )
    data = [np.frombuffer(b.data, np.float32).reshape(6, b.samples_per_channel) for b in box]
    joined = np.concatenate(data, axis=1)
    ref_z = np.asarray(expected.axlebox["1L"].vertical_mps2, np.float32)
    np.testing.assert_allclose(joined[0], ref_z, rtol=1e-5, atol=1e-5 * np.max(np.abs(ref_z)))


def _order_profile(order: int, amplitude_m: float, n: int = 4096) -> np.ndarray:
    from polywear_ros.physics.oor.profile import theta_grid

    return amplitude_m * np.sin(order * np.asarray(theta_grid(n)))


def test_latched_oor_profile_takes_effect(ros_env: dict[str, str], tmp_path: Path) -> None:
    """(b) An order-O profile published before the start: the force fluctuates at V O / C."""
    from polywear_ros.physics.dynamics import load_model, simulate

    order, amplitude = 20, 5e-6
    profile = _order_profile(order, amplitude)
    graph = Graph("vehicle_dynamics_test_b")
    msg = graph.OorProfile()
    msg.wheel_id, msg.source, msg.iteration = "1L", "simulated", 0
    msg.nominal_radius_m = 0.625
    msg.radius_deviation_m = profile.tolist()
    msg.runout_m = float(profile.max() - profile.min())
    msg.dominant_order = order
    graph.oor.publish(msg)  # latched: transient local (LATCHED_OOR)
    vd_file = _vd_file(
        tmp_path,
        use_irregularity_topic=False,
        realtime_factor=1.0,
        revolutions_per_iteration=1,
        oor_wait_s=10.0,
        **LATCHED_OOR,
    )
    log = tmp_path / "vd.log"
    vd = start_polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(vd_file)], ros_env, log
    )
    try:
        _run(vd, graph, log)
    finally:
        if vd.poll() is None:
            vd.kill()
        graph.close()
    assert "wheel 1L: new OOR profile in effect from 0 m" in log.read_text()

    force = _wheel_arrays(graph.contact, "1L")["normal_force_n"]
    n = force.shape[0]
    assert n == round(DURATION_S * RATE) + 1
    # Spectrum of the fluctuation: the peak at f = V O / C (Eq. 1-2), within one bin.
    f0 = SPEED * order / (2.0 * math.pi * 0.625)
    fluct = force - force.mean()
    spectrum = np.abs(np.fft.rfft(fluct * np.hanning(n)))
    freqs = np.fft.rfftfreq(n, 1.0 / RATE)
    peak = freqs[np.argmax(spectrum)]
    assert abs(peak - f0) <= RATE / n, (peak, f0)
    assert np.std(fluct) > 100.0
    # And it is the library's run with that OOR from the start.
    model = load_model(MODEL_CONFIG)
    expected = simulate(model, SPEED, SPEED * DURATION_S, oor={"1L": profile}, output_rate_hz=RATE)
    assert _relative_error(force, expected.contact["1L"].normal_force_n) <= STITCH_TOL

    # Paced at real time: the achieved real-time factor reported on /diagnostics is about 1.
    mine = [s for s in graph.statuses if s.name == "/vehicle_dynamics: simulation"]
    assert mine, "no health status"
    values = {kv.key: kv.value for kv in mine[-1].values}
    assert mine[-1].level[0] == 0
    assert float(values["simulated_distance_m"]) == pytest.approx(SPEED * DURATION_S, rel=1e-6)
    assert 0.5 < float(values["realtime_factor"]) <= 1.05, values
    assert float(values["compute_realtime_factor"]) > float(values["realtime_factor"])


def test_contact_loss_is_a_warning_naming_the_wheel(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    """A 1 mm order-20 bump train on 1L lifts the wheel: N = 0 there, /diagnostics WARN on 1L."""
    graph = Graph("vehicle_dynamics_test_loss")
    msg = graph.OorProfile()
    msg.wheel_id, msg.source = "1L", "measured"
    msg.radius_deviation_m = _order_profile(20, 1e-3).tolist()
    graph.oor.publish(msg)
    vd_file = _vd_file(
        tmp_path,
        use_irregularity_topic=False,
        length_m=0.1 * SPEED,
        oor_wait_s=10.0,
        **LATCHED_OOR,
    )
    log = tmp_path / "vd.log"
    vd = start_polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(vd_file)], ros_env, log
    )
    try:
        _run(vd, graph, log)
    finally:
        if vd.poll() is None:
            vd.kill()
        graph.close()
    force = _wheel_arrays(graph.contact, "1L")["normal_force_n"]
    assert np.all(np.isfinite(force))
    assert force.min() == 0.0
    assert np.count_nonzero(force == 0.0) > 10
    warn = [
        s for s in graph.statuses if s.name == "/vehicle_dynamics: simulation" and s.level[0] == 1
    ]
    assert warn, [(s.name, s.level[0], s.message) for s in graph.statuses]
    assert "contact lost" in warn[-1].message
    assert "wheel 1L" in warn[-1].message
    assert "1R" not in warn[-1].message
    wheel = [s for s in graph.statuses if s.name == "/vehicle_dynamics: wheel 1L"]
    assert wheel[-1].level[0] == 1


def test_until_stopped_exits_0_on_sigint(ros_env: dict[str, str], tmp_path: Path) -> None:
    """length_m = 0 runs until SIGINT, then stops cleanly (exit 0, a closing log line)."""
    import signal

    graph = Graph("vehicle_dynamics_test_sigint")
    vd_file = _vd_file(tmp_path, use_irregularity_topic=False, length_m=0.0, oor_wait_s=0.0)
    log = tmp_path / "vd.log"
    vd = start_polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(vd_file)], ros_env, log
    )
    try:
        graph.spin_until(lambda: len(graph.contact) >= 6, 90.0, log)
        vd.send_signal(signal.SIGINT)
        assert vd.wait(timeout=30) == 0, log.read_text()
    finally:
        if vd.poll() is None:
            vd.kill()
        graph.close()
    assert "stopped after" in log.read_text()
    angle = _wheel_arrays(graph.contact, "1L")["rolling_angle_rad"]
    assert np.all(np.diff(angle) > 0)


def test_speed_profile_blocks_equal_one_library_run(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    """A speed profile: the blocks equal one simulate() with it, stamped with their mean speed."""
    from polywear_ros.physics.dynamics import SpeedProfile, load_model, simulate

    times, speeds = [0.0, 0.08, 0.22], [SPEED, SPEED, SPEED + 1.5]
    profile = SpeedProfile.samples(times, speeds)
    length = profile.distance_at(DURATION_S)
    graph = Graph("vehicle_dynamics_test_profile")
    vd_file = _vd_file(
        tmp_path,
        use_irregularity_topic=False,
        length_m=length,
        oor_wait_s=0.0,
        speed_mps=50.0,  # not used with a profile
        speed_profile_time_s=times,
        speed_profile_mps=speeds,
    )
    log = tmp_path / "vd.log"
    vd = start_polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(vd_file)], ros_env, log
    )
    try:
        _run(vd, graph, log)
    finally:
        if vd.poll() is None:
            vd.kill()
        graph.close()
    got = _wheel_arrays(graph.contact, "1L")
    n = got["normal_force_n"].shape[0]
    assert n == round(DURATION_S * RATE) + 1
    expected = simulate(
        load_model(MODEL_CONFIG), SPEED, length, output_rate_hz=RATE, speed_profile=profile
    )
    for field in ("rolling_angle_rad", "normal_force_n", "creepage_longitudinal"):
        library = getattr(expected.contact["1L"], LIBRARY_FIELDS[field])
        assert _relative_error(got[field], library) <= STITCH_TOL, field
    # every message: the mean of V(t) over its samples
    first = 0
    for msg in [m for m in graph.contact if m.wheel_id == "1L"]:
        count = len(np.frombuffer(msg.normal_force_n, dtype=np.float64))
        t = np.arange(first, first + count) / RATE
        assert msg.speed_mps == pytest.approx(float(np.mean(profile.speed_at(t))), rel=1e-9)
        first += count
    assert graph.axlebox[-1].speed_mps > SPEED + 1.0
    assert graph.axlebox[-1].distance_m == pytest.approx(profile.distance_at(0.2), rel=1e-9)


def test_axlebox_channel_names() -> None:
    from polywear_ros.nodes.messages import axlebox_channels

    assert axlebox_channels(["1L", "2R", "front"]) == [
        "axle1_left_z",
        "axle1_left_y",
        "axle1_left_x",
        "axle2_right_z",
        "axle2_right_y",
        "axle2_right_x",
        "front_z",
        "front_y",
        "front_x",
    ]


@pytest.mark.parametrize(
    ("name", "value", "needles"),
    [
        ("block_s", -0.1, ("block_s", "-0.1", "[0.001, 60]")),
        ("model_config", "no/such/model.yaml", ("model_config", "no/such/model.yaml")),
        ("speed_profile_mps", [10.0, -1.0], ("speed_profile_mps", "-1", "[0.01, 200]")),
        ("speed_profile_time_s", [0.0, 0.2, 0.1], ("speed_profile_time_s", "increasing")),
    ],
)
def test_bad_parameter_is_one_line_exit_2(
    ros_env: dict[str, str], tmp_path: Path, name: str, value: Any, needles: tuple[str, ...]
) -> None:
    """(c) An out-of-range value (checked before ROS starts) or a missing model file."""
    extra = {"speed_profile_mps": [10.0, 11.0, 12.0]} if name == "speed_profile_time_s" else {}
    if name == "speed_profile_mps":
        extra = {"speed_profile_time_s": [0.0, 1.0]}
    bad = _vd_file(tmp_path, **{name: value, **extra})
    result = polywear(
        ["run", "vehicle_dynamics", "--ros-args", "--params-file", str(bad)],
        env=ros_env,
        timeout=90,
    )
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for needle in needles:
        assert needle in lines[0], (needle, lines[0])
    if name == "block_s":
        assert str(bad) in lines[0]
