"""Dropped blocks are counted and reported as WARN on /diagnostics (issue 15 item 4, D48).

In-process graph (test/ros_graph.py): the monitor and the measured-mode oor_estimator, and a
tap that publishes AxleBoxAcceleration blocks of 10 ms (stamps on the block grid) and reads
/diagnostics.

- A publisher that skips blocks (a seeded random set, in runs of 1-4) while the executor spins
  after every block: ``lost_blocks`` equals the number skipped, ``gaps`` the number of runs,
  ``received_blocks`` the number sent, for both nodes.
- A burst of 5000 blocks published without spinning overflows the monitor's KEEP_LAST 1000
  subscription: conservation, ``received_blocks + lost_blocks`` equals every block sent
  between the first and the last received one (warm-up and trailing blocks are sent with the
  executor spinning, so both ends are received), and the loss is well over 3000 blocks.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import pytest
from ros_graph import Graph

WARN = 1
TOPIC = "/polywear/axlebox/measured"
RATE_HZ, SAMPLES = 5000.0, 50  # 10 ms blocks: the burst spans 50 s of block time (< HOLD_S)
BLOCK_S = SAMPLES / RATE_HZ
T0 = 1000.0


@pytest.fixture
def graph(ros_env: dict[str, str]) -> Any:
    g = Graph()
    yield g
    g.close()


class _Taps:
    def __init__(self, graph: Graph) -> None:
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import AxleBoxAcceleration

        from polywear_ros.nodes.base import SAMPLE_QOS, STATUS_QOS

        self.graph = graph
        self.statuses: dict[str, Any] = {}
        graph.tap.create_subscription(DiagnosticArray, "/diagnostics", self._on_diag, STATUS_QOS)
        self.pub = graph.tap.create_publisher(AxleBoxAcceleration, TOPIC, SAMPLE_QOS)
        self.msg = AxleBoxAcceleration()
        self.msg.channels = ["axle1_left_z"]
        self.msg.sample_rate_hz = RATE_HZ
        self.msg.samples_per_channel = SAMPLES
        self.msg.data = np.zeros(SAMPLES, np.float32).tolist()
        self.msg.speed_mps = 20.0
        self.msg.distance_m = float("nan")

    def _on_diag(self, msg: Any) -> None:
        for s in msg.status:
            self.statuses[s.name] = s

    def send(self, k: int) -> None:
        t = T0 + k * BLOCK_S
        self.msg.header.stamp.sec = int(t)
        self.msg.header.stamp.nanosec = round((t - int(t)) * 1e9)
        self.pub.publish(self.msg)

    def values(self, node: Any) -> dict[str, str]:
        status = self.statuses.get(f"{node.get_fully_qualified_name()}: blocks {TOPIC}")
        return {} if status is None else {kv.key: kv.value for kv in status.values}

    def level(self, node: Any) -> int | None:
        status = self.statuses.get(f"{node.get_fully_qualified_name()}: blocks {TOPIC}")
        return None if status is None else status.level[0]


def _skip_set(n: int, seed: int) -> tuple[set[int], int]:
    """Indices skipped in runs of 1-4 (never the first or last ten), and the number of runs."""
    rng = np.random.default_rng(seed)
    skipped: set[int] = set()
    runs = 0
    k = 10
    while True:
        k += int(rng.integers(3, 20))
        length = int(rng.integers(1, 5))
        if k + length >= n - 10:
            return skipped, runs
        skipped.update(range(k, k + length))
        runs += 1
        k += length


#: a monitor without its own estimate, and without the track-class reference, whose warm-up
#: simulations (background threads, several seconds each) are not under test here
_MONITOR = {
    "estimate_in_monitor": False,
    "frf_kind": "analytic_sdof",
    "comparison_reference": "simulated_topic",
}


def test_a_publisher_that_skips_blocks(graph: Graph) -> None:
    from polywear_ros.nodes.monitor import MonitorNode
    from polywear_ros.nodes.oor_estimator import MeasuredOorEstimatorNode

    monitor = graph.add(MonitorNode, **_MONITOR)
    estimator = graph.add(MeasuredOorEstimatorNode, mode="measured", frf_kind="analytic_sdof")
    taps = _Taps(graph)
    graph.spin_until(lambda: taps.pub.get_subscription_count() == 2, what="the matches")
    n = 300
    skipped, runs = _skip_set(n, 48)
    for k in range(n):
        if k not in skipped:
            taps.send(k)
            graph.spin_for(0.005)
    sent = n - len(skipped)
    for node in (monitor, estimator):
        graph.spin_until(
            lambda node=node: taps.values(node).get("received_blocks") == str(sent),
            what=f"{node.get_name()}: every block counted",
        )
        values = taps.values(node)
        assert taps.level(node) == WARN
        assert int(values["lost_blocks"]) == len(skipped)
        assert int(values["gaps"]) == runs
        assert float(values["last_block_stamp_s"]) == pytest.approx(T0 + (n - 1) * BLOCK_S)
        last = max(skipped)
        assert float(values["last_gap_at_s"]) == pytest.approx(T0 + (last + 1) * BLOCK_S)
        assert values["restarts"] == "0"


def test_a_burst_over_the_keep_last_depth(graph: Graph) -> None:
    from polywear_ros.nodes.monitor import MonitorNode

    monitor = graph.add(MonitorNode, **_MONITOR)
    taps = _Taps(graph)
    graph.spin_until(lambda: taps.pub.get_subscription_count() == 1, what="the match")
    k = 0
    for _ in range(10):  # warm-up, received
        taps.send(k)
        k += 1
        graph.spin_for(0.01)
    for _ in range(5000):  # the burst: nobody takes from the reader's KEEP_LAST 1000
        taps.send(k)
        k += 1
    graph.spin_for(0.5)
    for _ in range(10):  # trailing, received
        taps.send(k)
        k += 1
        graph.spin_for(0.01)
    last_stamp = T0 + (k - 1) * BLOCK_S
    graph.spin_until(
        lambda: abs(float(taps.values(monitor).get("last_block_stamp_s", 0.0)) - last_stamp) < 1e-3,
        timeout=120.0,
        what="the last block",
    )
    values = taps.values(monitor)
    received, lost = int(values["received_blocks"]), int(values["lost_blocks"])
    assert taps.level(monitor) == WARN
    assert received + lost == k  # conservation: every block sent is received or counted lost
    assert lost > 3000  # the reader keeps at most 1000 of the 5000
    assert received <= 10 + 1000 + 10


class _FakeHealth:
    def __init__(self) -> None:
        self.updates: list[tuple[str, int, str, dict[str, Any]]] = []

    def update(self, task: str, level: int, message: str, **values: Any) -> None:
        self.updates.append((task, level, message, values))


class _FakeNode:
    """What BlockLossReporter uses of a node: its logger and its health reporter."""

    def __init__(self) -> None:
        import logging

        self.health = _FakeHealth()
        self.warnings: list[str] = []
        self._logger = logging.getLogger("fake")

    def get_logger(self) -> Any:
        node = self

        class _Logger:
            def warning(self, text: str, **_: Any) -> None:
                node.warnings.append(text)

        return _Logger()


def _block(k: int, channels: list[str] | None = None) -> Any:
    from types import SimpleNamespace

    t = T0 + k * 0.1
    stamp = SimpleNamespace(sec=int(t), nanosec=round((t - int(t)) * 1e9))
    return SimpleNamespace(
        header=SimpleNamespace(stamp=stamp),
        channels=channels or ["axle1_left_z"],
        samples_per_channel=500,
        sample_rate_hz=5000.0,
    )


def test_reporter_warns_on_a_gap_then_ok_after_the_hold() -> None:
    from polywear_ros.nodes.block_loss import HOLD_S, BlockLossReporter

    node = _FakeNode()
    reporter = BlockLossReporter(node)  # type: ignore[arg-type]
    for k in range(20):
        reporter.observe(TOPIC, _block(k))
    assert node.health.updates == []  # no loss, no status
    reporter.observe(TOPIC, _block(23))  # blocks 20, 21, 22 lost
    task, level, text, values = node.health.updates[-1]
    assert (task, level) == (f"blocks {TOPIC}", WARN)
    assert values["lost_blocks"] == 3
    assert values["gaps"] == 1
    assert values["received_blocks"] == 21
    assert "3 block(s) lost in 1 gap(s) of 24" in text
    assert node.warnings == [
        f"3 block(s) lost on {TOPIC}: 0.300 s missing before the block at {T0 + 2.3:.3f} s"
    ]
    k = 24
    while round((k - 23) * 0.1, 6) <= HOLD_S:  # up to HOLD_S after the gap: WARN
        reporter.observe(TOPIC, _block(k))
        k += 1
    assert node.health.updates[-1][1] == WARN
    reporter.observe(TOPIC, _block(k))  # past it: OK, with the counts
    k += 1
    _, level, text, values = node.health.updates[-1]
    assert level == 0
    assert text.startswith(f"no block lost in the last {HOLD_S:g} s of blocks")
    assert values["received_blocks"] == k - 3
    huge = ["x" * 200]
    assert reporter.observe(TOPIC, _block(k, huge)) is None  # an over-long name: not a stream
    assert reporter.counter.ignored == 1
