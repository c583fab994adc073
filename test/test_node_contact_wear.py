"""Node contact_wear over a real ROS 2 graph: ContactState in, WearIncrement and /diagnostics out.

The node runs as a separate process (``polywear run contact_wear --ros-args --params-file
config/contact_wear.yaml``) on the session's isolated domain; this process publishes the blocks
and listens. The depths must equal the library's for the same parameters (rtol 1e-12), bad blocks
must give an ERROR status naming the wheel and a log line naming the field and the sample, and the
node must go on with the next good block.
"""

from __future__ import annotations

import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, polywear, start_polywear, wait_for_text

from polywear_ros.io.config import load_parameter_file, validate_parameters
from polywear_ros.io.schemas import CONTACT_WEAR

CONFIG = ROOT / "config" / "contact_wear.yaml"
ERROR = 2


def _params(**overrides: Any) -> dict[str, Any]:
    values = load_parameter_file(CONFIG, "contact_wear")
    values.update(overrides)
    return validate_parameters(CONTACT_WEAR, values, str(CONFIG))


def _contact(n: int, rng: np.random.Generator, *, kalker: bool = True) -> dict[str, np.ndarray]:
    """A block like seed Table 4-3's contact with fluctuations, a few samples lifted (N = 0)."""
    from polywear_ros.physics.contact.kalker import creepage_coefficients

    a = 0.0086 * (1 + 0.1 * rng.standard_normal(n))
    b = 0.0066 * (1 + 0.1 * rng.standard_normal(n))
    force = 122e3 * (1 + 0.3 * rng.standard_normal(n))
    force[::17] = 0.0
    c11, c22, c23 = (np.asarray(c) for c in creepage_coefficients(a, b, 0.3))
    block: dict[str, np.ndarray] = {
        "rolling_angle_rad": np.linspace(0.0, 2.0, n),
        "normal_force_n": force,
        "creepage_longitudinal": 1.5e-3 * (1 + rng.standard_normal(n)),
        "creepage_lateral": 0.5e-3 * (1 + rng.standard_normal(n)),
        "spin_1pm": 0.08 * (1 + 0.5 * rng.standard_normal(n)),
        "semi_axis_a_m": a,
        "semi_axis_b_m": b,
    }
    if kalker:
        block |= {"kalker_c11": c11, "kalker_c22": c22, "kalker_c23": c23}
    return block


class Graph:
    """This test process's side: a ContactState publisher, WearIncrement and /diagnostics taps."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import ContactState, WearIncrement
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("contact_wear_test", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.ContactState = ContactState
        self.wear: list[Any] = []
        self.statuses: list[Any] = []
        self.publisher = self.node.create_publisher(ContactState, "/polywear/contact", SAMPLE_QOS)
        self.node.create_subscription(WearIncrement, "/polywear/wear", self.wear.append, SAMPLE_QOS)
        self.node.create_subscription(
            DiagnosticArray, "/diagnostics", self._on_diagnostics, STATUS_QOS
        )

    def _on_diagnostics(self, msg: Any) -> None:
        self.statuses.extend(msg.status)

    def spin_until(self, condition: Callable[[], bool], timeout: float = 30.0) -> None:
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, "timed out"
            self.executor.spin_once(timeout_sec=0.05)

    def connect(self) -> None:
        self.spin_until(
            lambda: (
                self.publisher.get_subscription_count() >= 1
                and self.node.count_publishers("/polywear/wear") >= 1
            )
        )

    def send(self, wheel: str, arrays: dict[str, np.ndarray], speed_mps: float = 50 / 3.6) -> None:
        msg = self.ContactState()
        msg.wheel_id = wheel
        msg.sample_rate_hz = 4000.0
        msg.speed_mps = speed_mps
        msg.nominal_radius_m = 0.625
        for name, values in arrays.items():
            setattr(msg, name, [float(v) for v in values])
        self.publisher.publish(msg)

    def wait_status(self, wheel: str, level: int, text: str = "", after: int = 0) -> Any:
        """The latest status of a wheel with this level, among those from index ``after`` on."""
        name = f"/contact_wear: wheel {wheel}"

        def match() -> Any:
            return next(
                (
                    s
                    for s in reversed(self.statuses[after:])
                    if s.name == name and s.level[0] == level and text in s.message
                ),
                None,
            )

        self.spin_until(lambda: match() is not None)
        return match()

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _start(ros_env: dict[str, str], log: Path, *extra: str) -> subprocess.Popen[bytes]:
    process = start_polywear(
        ["run", "contact_wear", "--ros-args", "--params-file", str(CONFIG), *extra], ros_env, log
    )
    wait_for_text(log, "subscribed to /polywear/contact", timeout=60)
    return process


def _stop(process: subprocess.Popen[bytes], log: Path) -> None:
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 0, log.read_text()


@pytest.fixture(scope="module")
def local_node(
    ros_env: dict[str, str], tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[Graph, Path]]:
    log = tmp_path_factory.mktemp("contact_wear") / "contact_wear.log"
    process = _start(ros_env, log)
    graph = Graph()
    try:
        graph.connect()
        yield graph, log
    finally:
        graph.close()
        _stop(process, log)


def test_block_comes_back_with_the_library_depths(local_node: tuple[Graph, Path]) -> None:
    from polywear_ros.physics.wear.local import local_wear_depth_batch

    graph, _ = local_node
    p = _params()
    block = _contact(300, np.random.default_rng(1))
    graph.send("1L", block)
    graph.spin_until(lambda: any(w.wheel_id == "1L" for w in graph.wear))
    out = next(w for w in graph.wear if w.wheel_id == "1L")
    expected = local_wear_depth_batch(
        block["semi_axis_a_m"],
        block["semi_axis_b_m"],
        block["normal_force_n"],
        block["creepage_longitudinal"],
        block["creepage_lateral"],
        block["spin_1pm"],
        p["model"],
        50 / 3.6,
        friction=p["friction"],
        shear_modulus_pa=p["shear_modulus_pa"],
        c11=block["kalker_c11"],
        c22=block["kalker_c22"],
        c23=block["kalker_c23"],
        density_kgpm3=p["density_kgpm3"],
        hardness_pa=p["hardness_pa"],
        nx=p["nx"],
        ny=p["ny"],
        bound=p["bound"],
        method=p["local_method"],
        handling=p["handling"],
        element_length=p["element_length"],
        regimes=p["regimes"],
    )
    assert out.wear_model == "kth/local"
    np.testing.assert_array_equal(np.frombuffer(out.rolling_angle_rad), block["rolling_angle_rad"])
    depth = np.frombuffer(out.wear_depth_m)
    np.testing.assert_allclose(depth, expected, rtol=1e-12, atol=0.0)
    assert np.all(depth[::17] == 0.0)  # lifted samples
    assert np.all(depth[block["normal_force_n"] > 0] > 0.0)
    status = graph.wait_status("1L", 0)
    assert {kv.key: kv.value for kv in status.values}["blocks_processed"] == "1"


def test_lifted_wheel_gives_zero_wear(local_node: tuple[Graph, Path]) -> None:
    graph, _ = local_node
    n = 50
    zeros = np.zeros(n)
    fields = (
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
    block: dict[str, np.ndarray] = dict.fromkeys(fields, zeros)
    block["rolling_angle_rad"] = np.arange(n) * 0.01
    graph.send("2R", block)
    graph.spin_until(lambda: any(w.wheel_id == "2R" for w in graph.wear))
    out = next(w for w in graph.wear if w.wheel_id == "2R")
    np.testing.assert_array_equal(np.frombuffer(out.wear_depth_m), np.zeros(n))
    graph.wait_status("2R", 0)


@pytest.mark.parametrize(
    ("field", "index", "change"),
    [
        ("creepage_lateral", 299, lambda b: b.update(creepage_lateral=b["creepage_lateral"][:-1])),
        ("spin_1pm", 17, lambda b: b["spin_1pm"].__setitem__(17, np.nan)),
        ("semi_axis_a_m", 40, lambda b: b["semi_axis_a_m"].__setitem__(40, np.inf)),
        ("normal_force_n", 5, lambda b: b["normal_force_n"].__setitem__(5, -10.0)),
    ],
)
def test_bad_block_is_an_error_and_the_node_goes_on(
    local_node: tuple[Graph, Path],
    field: str,
    index: int,
    change: Callable[[dict[str, np.ndarray]], None],
) -> None:
    graph, log = local_node
    wheel = f"3L-{field}"
    block = _contact(300, np.random.default_rng(2))
    graph.send(wheel, block)
    graph.spin_until(lambda: sum(w.wheel_id == wheel for w in graph.wear) == 1)
    graph.wait_status(wheel, 0)
    bad = {k: v.copy() for k, v in block.items()}
    change(bad)
    mark = len(graph.statuses)
    graph.send(wheel, bad)
    status = graph.wait_status(wheel, ERROR, field, after=mark)
    assert f"sample {index}" in status.message
    wait_for_text(log, f"wheel {wheel}: block rejected: field {field}, first bad sample {index}")
    mark = len(graph.statuses)
    graph.send(wheel, block)  # a good block after the bad one is processed again
    graph.spin_until(lambda: sum(w.wheel_id == wheel for w in graph.wear) == 2)
    status = graph.wait_status(wheel, 0, after=mark)
    values = {kv.key: kv.value for kv in status.values}
    assert values["blocks_processed"] == "2"
    assert values["blocks_rejected"] == "1"
    outs = [w for w in graph.wear if w.wheel_id == wheel]
    np.testing.assert_array_equal(
        np.frombuffer(outs[0].wear_depth_m), np.frombuffer(outs[1].wear_depth_m)
    )


def test_global_method_without_kalker_arrays(ros_env: dict[str, str], tmp_path: Path) -> None:
    """usfd/global: batched FASTSIM forces, then global_wear_depth; C from the Poisson ratio."""
    from polywear_ros.physics.contact.fastsim import solve_batch
    from polywear_ros.physics.wear.global_ import global_wear_depth

    log = tmp_path / "global.log"
    process = _start(ros_env, log, "-p", "model:=usfd", "-p", "method:=global")
    graph = Graph()
    try:
        graph.connect()
        block = _contact(120, np.random.default_rng(3), kalker=False)
        speed = 70 / 3.6
        # The module's kth/local node (fixture) may still be running: it answers too, and its
        # subscription satisfies connect() before this node's is discovered, so the block is
        # sent again until the usfd/global node has answered (every answer is the same).
        for _ in range(40):
            graph.send("4L", block, speed_mps=speed)
            try:
                graph.spin_until(
                    lambda: any(w.wear_model == "usfd/global" for w in graph.wear), 1.5
                )
                break
            except AssertionError:
                continue
        assert any(w.wear_model == "usfd/global" for w in graph.wear), "no usfd/global answer"
    finally:
        graph.close()
        _stop(process, log)
    p = _params()
    forces = solve_batch(
        block["semi_axis_a_m"],
        block["semi_axis_b_m"],
        block["normal_force_n"],
        block["creepage_longitudinal"],
        block["creepage_lateral"],
        block["spin_1pm"],
        p["friction"],
        p["shear_modulus_pa"],
        p["poisson_ratio"],
        p["nx"],
        p["ny"],
        p["bound"],
    )
    expected = [
        global_wear_depth(
            "usfd",
            forces.fx_n[k],
            forces.fy_n[k],
            forces.mz_nm[k],
            block["creepage_longitudinal"][k],
            block["creepage_lateral"][k],
            block["spin_1pm"][k],
            block["semi_axis_a_m"][k],
            block["semi_axis_b_m"][k],
            speed,
            p["density_kgpm3"],
        )
        if block["normal_force_n"][k] > 0
        else 0.0
        for k in range(120)
    ]
    out = next(w for w in graph.wear if w.wear_model == "usfd/global")
    np.testing.assert_allclose(np.frombuffer(out.wear_depth_m), expected, rtol=1e-12, atol=0.0)


def test_out_of_range_parameter_is_one_line_exit_2(ros_env: dict[str, str], tmp_path: Path) -> None:
    bad = tmp_path / "contact_wear.yaml"
    bad.write_text(CONFIG.read_text().replace("friction: 0.3", "friction: 5.0"))
    result = polywear(
        ["run", "contact_wear", "--ros-args", "--params-file", str(bad)], env=ros_env, timeout=60
    )
    assert result.returncode == 2, result.stderr
    lines = [line for line in result.stderr.splitlines() if line.strip()]
    assert len(lines) == 1, result.stderr
    for needle in (str(bad), "friction", "5.0", "[0.01, 1]"):
        assert needle in lines[0], (needle, lines[0])
