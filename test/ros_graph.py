"""An in-process ROS 2 graph for node tests: one context, one executor, the nodes and a tap node.

The nodes under test are built in this process (their classes take ``context``,
``cli_args`` and ``parameter_overrides``), so a test needs no process start and no log
parsing; the tap node publishes inputs and collects outputs. Everything runs in one
single-threaded executor, spun by :meth:`Graph.spin_until`.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any


class Graph:
    """A context, an executor, a tap node and the nodes added with :meth:`add`."""

    def __init__(self) -> None:
        import rclpy
        from rclpy.executors import SingleThreadedExecutor

        self.context = rclpy.Context()
        rclpy.init(context=self.context, args=[])
        self.executor = SingleThreadedExecutor(context=self.context)
        self.tap = rclpy.create_node("graph_tap", context=self.context)
        self.executor.add_node(self.tap)
        self.nodes: list[Any] = []

    def add(self, factory: Callable[..., Any], *ros_args: str, **overrides: Any) -> Any:
        """Build a node with ``--ros-args`` arguments and parameter overrides, and spin it."""
        from rclpy.parameter import Parameter

        node = factory(
            context=self.context,
            cli_args=["--ros-args", *ros_args] if ros_args else None,
            parameter_overrides=[Parameter(k, value=v) for k, v in overrides.items()],
        )
        self.nodes.append(node)
        self.executor.add_node(node)
        return node

    def spin_until(
        self, condition: Callable[[], bool], timeout: float = 30.0, what: str = ""
    ) -> None:
        """Spin until ``condition()`` holds (AssertionError after ``timeout`` s)."""
        deadline = time.monotonic() + timeout
        while not condition():
            assert time.monotonic() < deadline, f"timed out waiting for {what or condition}"
            self.executor.spin_once(timeout_sec=0.02)

    def spin_for(self, seconds: float) -> None:
        """Spin for a while (to show that something does NOT happen)."""
        deadline = time.monotonic() + seconds
        while time.monotonic() < deadline:
            self.executor.spin_once(timeout_sec=0.02)

    def close(self) -> None:
        """Shut the nodes down (their on_shutdown) and the context."""
        for node in self.nodes:
            node.on_shutdown()
            self.executor.remove_node(node)
            node.destroy_node()
        self.executor.shutdown()
        self.tap.destroy_node()
        self.context.try_shutdown()


def axlebox_blocks(
    data: Any,
    *,
    rate_hz: float,
    block_s: float,
    start_s: float,
    speed_mps: float,
    channels: tuple[str, ...],
) -> list[Any]:
    """AxleBoxAcceleration messages of ``data`` (channels x samples) cut into blocks."""
    import numpy as np
    from polywear_msgs.msg import AxleBoxAcceleration

    per = round(block_s * rate_hz)
    out = []
    for k in range(data.shape[1] // per):
        t = start_s + k * block_s
        msg = AxleBoxAcceleration()
        msg.header.stamp.sec = int(t)
        msg.header.stamp.nanosec = round((t - int(t)) * 1e9)
        msg.header.frame_id = "axlebox"
        msg.channels = list(channels)
        msg.sample_rate_hz = rate_hz
        msg.samples_per_channel = per
        msg.data = data[:, k * per : (k + 1) * per].astype(np.float32).ravel().tolist()
        msg.speed_mps = speed_mps
        msg.distance_m = float("nan")
        out.append(msg)
    return out
