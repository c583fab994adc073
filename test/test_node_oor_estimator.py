"""Node oor_estimator (simulation mode) over a real ROS 2 graph: WearIncrement in, OorProfile out.

The node runs as a separate process (``polywear run oor_estimator --ros-args --params-file
...``) on the session's isolated domain; this process publishes wear blocks with a known pattern
over the configured revolutions and listens on /polywear/oor (transient local) and /diagnostics.
The published profile must equal the library's (WearAccumulator + update_profile, rtol 1e-9);
bad blocks give an ERROR naming the wheel and the sample and the node goes on; a restart with
the state file continues the iteration counter.
"""

from __future__ import annotations

import itertools
import math
import signal
import subprocess
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from conftest import ROOT, polywear, start_polywear, wait_for_text

from polywear_ros.physics.oor.profile import load_oor_csv, runout
from polywear_ros.physics.oor.spectrum import dominant_order, order_levels_db
from polywear_ros.programs.prediction.accumulate import WearAccumulator
from polywear_ros.programs.prediction.evolution import update_profile

CONFIG = ROOT / "config" / "oor_estimator.yaml"
CSV = ROOT / "data" / "measured_oor_example.csv"
ERROR = 2
K = 1.0e6
REVS = 2
MAX_ORDER = 40
R0 = 0.625


def _wear(phi: np.ndarray) -> np.ndarray:
    """A known per-passage wear: mean plus orders 3 and 11 (11 in the OOR's troughs)."""
    return 2e-9 + 0.3e-9 * np.sin(11 * phi + 1.0) + 0.1e-9 * np.sin(3 * phi + 4.0)


def _blocks(
    start_rev: float, revolutions: float, per_rev: int = 1500, n_blocks: int = 4
) -> list[tuple[np.ndarray, np.ndarray]]:
    m = round(revolutions * per_rev)
    phi = 2 * math.pi * (start_rev + np.arange(m + 1) * (revolutions / m))
    w = _wear(phi)
    cuts = np.linspace(0, m + 1, n_blocks + 1).astype(int)
    return [(phi[a:b], w[a:b]) for a, b in itertools.pairwise(cuts.tolist())]


def _expected(blocks: list[tuple[np.ndarray, np.ndarray]], start: np.ndarray) -> np.ndarray:
    acc = WearAccumulator(4096, REVS)
    done: list[np.ndarray] = []
    for phi, w in blocks:
        done += acc.add("x", phi, w)
    assert len(done) == 1
    return update_profile(start, done[0], K, MAX_ORDER)


def _params_file(tmp: Path, state: Path, **extra: str) -> Path:
    text = CONFIG.read_text()
    for key, value in {
        "revolutions_per_iteration": str(REVS),
        "state_file": f'"{state}"',
        **extra,
    }.items():
        lines = [
            f"    {key}: {value}" if line.strip().startswith(f"{key}:") else line
            for line in text.splitlines()
        ]
        text = "\n".join(lines) + "\n"
    path = tmp / "oor_estimator.yaml"
    path.write_text(text)
    return path


class Graph:
    """This test process's side: a WearIncrement publisher, OorProfile and /diagnostics taps."""

    def __init__(self, domain_id: int | None = None) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import OorProfile, WearIncrement
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS
        from polywear_ros.nodes.oor_estimator import OOR_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context, domain_id=domain_id)
        self.node = rclpy.create_node("oor_estimator_test", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.WearIncrement = WearIncrement
        self.profiles: list[Any] = []
        self.statuses: list[Any] = []
        self.publisher = self.node.create_publisher(WearIncrement, "/polywear/wear", SAMPLE_QOS)
        self.node.create_subscription(OorProfile, "/polywear/oor", self.profiles.append, OOR_QOS)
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
                and self.node.count_publishers("/polywear/oor") >= 1
            )
        )

    def send(self, wheel: str, phi: np.ndarray, w: np.ndarray) -> None:
        msg = self.WearIncrement()
        msg.wheel_id = wheel
        msg.wear_model = "kth/local"
        msg.rolling_angle_rad = [float(v) for v in phi]
        msg.wear_depth_m = [float(v) for v in w]
        self.publisher.publish(msg)

    def profile(self, wheel: str, iteration: int) -> Any:
        def match() -> Any:
            return next(
                (p for p in self.profiles if p.wheel_id == wheel and p.iteration == iteration), None
            )

        self.spin_until(lambda: match() is not None)
        return match()

    def wait_status(
        self,
        wheel: str,
        level: int,
        text: str = "",
        after: int = 0,
        values: dict[str, str] | None = None,
    ) -> Any:
        """The latest status of a wheel with this level (and these key values), from ``after``."""
        name = f"/oor_estimator: wheel {wheel}"
        want = values or {}

        def match() -> Any:
            return next(
                (
                    s
                    for s in reversed(self.statuses[after:])
                    if s.name == name
                    and s.level[0] == level
                    and text in s.message
                    and all(kv.value == want[kv.key] for kv in s.values if kv.key in want)
                ),
                None,
            )

        self.spin_until(lambda: match() is not None)
        return match()

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _start(ros_env: dict[str, str], params: Path, log: Path) -> subprocess.Popen[bytes]:
    process = start_polywear(
        ["run", "oor_estimator", "--ros-args", "--params-file", str(params)], ros_env, log
    )
    wait_for_text(log, "subscribed to /polywear/wear", timeout=60)
    return process


def _stop(process: subprocess.Popen[bytes], log: Path) -> None:
    process.send_signal(signal.SIGINT)
    assert process.wait(timeout=30) == 0, log.read_text()


@pytest.fixture(scope="module")
def node(
    ros_env: dict[str, str], tmp_path_factory: pytest.TempPathFactory
) -> Iterator[tuple[Graph, Path, Path]]:
    tmp = tmp_path_factory.mktemp("oor_estimator")
    state = tmp / "state.npz"
    params = _params_file(tmp, state, initial_profiles=f'["3L={CSV}"]', wheels='["1L"]')
    log = tmp / "oor_estimator.log"
    process = _start(ros_env, params, log)
    graph = Graph()
    try:
        graph.connect()
        yield graph, log, state
    finally:
        graph.close()
        _stop(process, log)


def _check(msg: Any, expected: np.ndarray, iteration: int) -> None:
    got = np.frombuffer(msg.radius_deviation_m)
    assert got.shape == (4096,)
    np.testing.assert_allclose(got, expected, rtol=1e-9, atol=1e-9 * np.max(np.abs(expected)))
    assert msg.source == "simulated"
    assert msg.iteration == iteration
    assert msg.nominal_radius_m == R0
    assert msg.distance_m == pytest.approx(iteration * K * 2 * math.pi * R0, rel=1e-12)
    levels = np.frombuffer(msg.order_level_db)
    assert levels.shape == (MAX_ORDER,)
    want = order_levels_db(expected, MAX_ORDER)
    strong = want > want.max() - 60.0
    np.testing.assert_allclose(levels[strong], want[strong], atol=1e-6)
    assert msg.runout_m == pytest.approx(runout(expected), rel=1e-9)
    assert msg.dominant_order == dominant_order(expected, MAX_ORDER)


def test_initial_profiles_are_published_at_start(node: tuple[Graph, Path, Path]) -> None:
    graph, _, _ = node
    first = graph.profile("1L", 0)  # listed in `wheels`: zeros
    assert not np.frombuffer(first.radius_deviation_m).any()
    csv = graph.profile("3L", 0)  # from initial_profiles
    expected = load_oor_csv(CSV, circumference_m=2 * math.pi * R0)
    np.testing.assert_allclose(
        np.frombuffer(csv.radius_deviation_m), expected, rtol=1e-12, atol=1e-18
    )


def test_one_iteration_equals_the_library_update(node: tuple[Graph, Path, Path]) -> None:
    graph, log, state = node
    blocks = _blocks(0.0, REVS)
    for phi, w in blocks[:-1]:
        graph.send("1L", phi, w)
    graph.wait_status("1L", 0)
    assert not any(p.wheel_id == "1L" and p.iteration == 1 for p in graph.profiles)
    graph.send("1L", *blocks[-1])
    msg = graph.profile("1L", 1)
    expected = _expected(blocks, np.zeros(4096))
    _check(msg, expected, 1)
    # order 11 of the OOR is -k times the wear's order 11 (phase 1 rad + pi)
    assert msg.dominant_order == 11
    wait_for_text(log, "wheel 1L: iteration 1")
    assert state.exists()
    # the CSV wheel iterates from its measured profile
    blocks_3l = _blocks(0.0, REVS, n_blocks=2)
    for phi, w in blocks_3l:
        graph.send("3L", phi, w)
    _check(
        graph.profile("3L", 1),
        _expected(blocks_3l, load_oor_csv(CSV, circumference_m=2 * math.pi * R0)),
        1,
    )


@pytest.mark.parametrize(
    ("change", "field", "sample", "wheel"),
    [
        (
            lambda phi, w: (phi, np.where(np.arange(w.size) == 17, np.nan, w)),
            "wear_depth_m",
            17,
            "5R",
        ),
        (
            lambda phi, w: (phi, np.where(np.arange(w.size) == 40, -1e-12, w)),
            "wear_depth_m",
            40,
            "6R",
        ),
        (lambda phi, w: (phi, w[:-1]), "wear_depth_m", None, "7R"),
        (
            lambda phi, w: (np.where(np.arange(phi.size) == 99, phi[98] - 0.01, phi), w),
            "rolling_angle_rad",
            99,
            "8R",
        ),
    ],
)
def test_bad_block_is_an_error_and_the_node_goes_on(
    node: tuple[Graph, Path, Path],
    change: Callable[[np.ndarray, np.ndarray], tuple[np.ndarray, np.ndarray]],
    field: str,
    sample: int | None,
    wheel: str,
) -> None:
    graph, log, _ = node
    # one wheel per case (a valid id, D43: any other is rejected before it reaches a wheel)
    blocks = _blocks(0.0, REVS)
    graph.send(wheel, *blocks[0])
    graph.wait_status(wheel, 0)
    mark = len(graph.statuses)
    graph.send(wheel, *change(*blocks[1]))
    status = graph.wait_status(wheel, ERROR, field, after=mark)
    if sample is not None:
        assert f"sample {sample}" in status.message
        wait_for_text(log, f"wheel {wheel}: block rejected: {field}: ")
    else:
        assert "samples" in status.message
    for phi, w in blocks[1:]:  # the good blocks complete the iteration as if nothing happened
        graph.send(wheel, phi, w)
    _check(graph.profile(wheel, 1), _expected(blocks, np.zeros(4096)), 1)
    status = graph.wait_status(
        wheel, 0, "accumulating", after=len(graph.statuses), values={"blocks_processed": "4"}
    )  # the 1 s periodic status
    values = {kv.key: kv.value for kv in status.values}
    assert values["blocks_rejected"] == "1"
    assert values["iteration"] == "1"


def test_restart_resumes_from_the_state_file(ros_env: dict[str, str], tmp_path: Path) -> None:
    # a domain of its own (1..99, outside conftest's 100..199): the module's node, still
    # running, must not see these blocks
    domain = 1 + (int(ros_env["ROS_DOMAIN_ID"]) - 100 + 37) % 99
    ros_env = {**ros_env, "ROS_DOMAIN_ID": str(domain)}
    state = tmp_path / "state.npz"
    params = _params_file(tmp_path, state)
    first_blocks = _blocks(0.0, REVS)
    profile_1 = _expected(first_blocks, np.zeros(4096))
    log = tmp_path / "first.log"
    process = _start(ros_env, params, log)
    graph = Graph(domain)
    try:
        graph.connect()
        for phi, w in first_blocks:
            graph.send("4L", phi, w)
        _check(graph.profile("4L", 1), profile_1, 1)
    finally:
        graph.close()
        _stop(process, log)
    assert state.exists()

    log = tmp_path / "second.log"
    process = _start(ros_env, params, log)
    graph = Graph(domain)
    try:
        wait_for_text(log, "resumed 1 wheel(s)")
        graph.connect()
        resumed = graph.profile("4L", 1)  # transient local: the resumed profile at start
        np.testing.assert_array_equal(np.frombuffer(resumed.radius_deviation_m), profile_1)
        second_blocks = _blocks(0.0, REVS)  # a new dynamics run starts again at phi = 0
        for phi, w in second_blocks:
            graph.send("4L", phi, w)
        msg = graph.profile("4L", 2)
    finally:
        graph.close()
        _stop(process, log)
    _check(msg, _expected(second_blocks, profile_1), 2)


def test_unknown_mode_and_bad_values_are_one_line_exit_2(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    for key, value, needle in (
        ("mode", "estimated", "'measured'"),
        ("amplification", "-1.0", "[0, 1e+12]"),
    ):
        params = _params_file(tmp_path, tmp_path / "s.npz", **{key: value})
        result = polywear(
            ["run", "oor_estimator", "--ros-args", "--params-file", str(params)],
            env=ros_env,
            timeout=60,
        )
        assert result.returncode == 2, result.stderr
        lines = [line for line in result.stderr.splitlines() if line.strip()]
        assert len(lines) == 1, result.stderr
        for text in (str(params), key, value, needle):
            assert text in lines[0], (text, lines[0])
