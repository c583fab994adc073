"""Node ``bag_replay``: publish a rosbag2 bag's messages like ``ros2 bag play``.

Scheduling follows the bag's receive timestamps: a message recorded at bag time t is published at
wall time ``wall_start + (t - bag_start) / rate``, on a monotonic clock. The serialized bytes are
published as they are (no deserialization). Before the first message the node waits until every
replayed topic has subscribers; at the end it waits for reliable subscribers to acknowledge
everything, then exits (0), or starts again with ``loop``. The bag's topic names are published
as recorded (absolute, like ``ros2 bag play``); ``remap`` places them elsewhere (e.g. under a
vehicle's namespace). bag_replay is the clock source with ``publish_clock`` and does not wait
for /clock itself.
"""

from __future__ import annotations

import csv
import threading
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.duration import Duration
from rosgraph_msgs.msg import Clock

from polywear_ros.core.errors import ConfigError, PolywearError
from polywear_ros.io.bags import check_types, iter_messages
from polywear_ros.io.schemas import BAG_REPLAY
from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.nodes.msgtypes import message_class

NODE_NAME = "bag_replay"


def parse_remaps(rules: list[str], source: str = "<ros parameters>") -> dict[str, str]:
    """Parse ``from:=to`` topic remapping rules.

    Args:
        rules: Rules such as ``/polywear/axlebox/measured:=/replayed``.
        source: Named in errors.

    Returns:
        Bag topic -> published topic.

    Raises:
        ConfigError: A rule without ``:=`` or with an empty side.
    """
    remaps = {}
    for rule in rules:
        old, sep, new = rule.partition(":=")
        if not sep or not old or not new:
            raise ConfigError(source, "remap", rule, "rules of the form 'from:=to'")
        remaps[old] = new
    return remaps


class BagReplayNode(PolywearNode):
    """Replays a bag onto ROS topics (see the module docstring)."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, BAG_REPLAY, **kwargs)
        params = self.params
        if not params["bag_path"]:
            raise ConfigError("<ros parameters>", "bag_path", "", "the path of a rosbag2 bag")
        self.bag_path = Path(params["bag_path"])
        self.rate: float = params["rate"]
        selected = params["topics"] or None
        # Opens the bag and checks every type: a bad bag, an unknown type or a filter that
        # matches nothing fails here, before anything is published.
        self.types = check_types(self.bag_path, selected)
        if selected is not None:
            missing = sorted(set(selected) - set(self.types))
            if len(missing) == len(selected):
                available = ", ".join(sorted(check_types(self.bag_path)))
                raise ConfigError(
                    "<ros parameters>", "topics", selected, f"topics of the bag ({available})"
                )
            for topic in missing:
                self.get_logger().warning(f"topic {topic} is not in {self.bag_path}")
        self.remaps = parse_remaps(params["remap"])
        self.publishers_by_topic: dict[str, Any] = {}
        for topic, msgtype in sorted(self.types.items()):
            qos = ALERT_QOS if msgtype.endswith("/ReprofilingAlert") else SAMPLE_QOS
            out_topic = self.remaps.get(topic, topic)
            self.publishers_by_topic[topic] = self.create_publisher(
                message_class(msgtype), out_topic, qos
            )
            self.get_logger().info(f"replaying {topic} ({msgtype}) on {out_topic}")
        self._clock_publisher = None
        if params["publish_clock"]:
            self._clock_publisher = self.create_publisher(Clock, "/clock", 10)
            self.create_timer(1.0 / params["clock_rate_hz"], self._publish_clock)
        self._time_lock = threading.Lock()
        self._bag_start_ns: int | None = None
        self._wall_start = 0.0
        self.finished = threading.Event()
        self.exit_code = 0
        self.published = 0
        self._thread = threading.Thread(target=self._run, name="bag_replay", daemon=True)
        self._thread.start()

    def _publish_clock(self) -> None:
        with self._time_lock:
            if self._bag_start_ns is None or self._clock_publisher is None:
                return
            now_ns = self._bag_start_ns + int(
                (time.monotonic() - self._wall_start) * self.rate * 1e9
            )
        msg = Clock()
        msg.clock.sec, msg.clock.nanosec = divmod(now_ns, 1_000_000_000)
        self._clock_publisher.publish(msg)

    def _wait_for_subscribers(self) -> bool:
        needed = self.params["wait_for_subscribers"]
        if needed == 0:
            return True
        deadline = time.monotonic() + self.params["wait_timeout_s"]
        while rclpy.ok():
            waiting = [
                self.remaps.get(t, t)
                for t, pub in self.publishers_by_topic.items()
                if pub.get_subscription_count() < needed
            ]
            if not waiting:
                # the subscriptions' side of discovery may still be behind (best effort loses
                # what it has not matched yet)
                time.sleep(self.params["subscriber_settle_s"])
                return rclpy.ok()
            if time.monotonic() > deadline:
                self.get_logger().error(
                    f"no subscriber on {', '.join(waiting)} after "
                    f"{self.params['wait_timeout_s']:g} s; nothing replayed"
                )
                return False
            time.sleep(0.02)
        return False

    def _replay_once(self, timing: list[tuple[int, float, float]] | None) -> None:
        first = True
        for message in iter_messages(
            self.bag_path, list(self.types), self.params["start_offset_s"]
        ):
            if not rclpy.ok():
                return
            if first:
                with self._time_lock:
                    self._bag_start_ns = message.log_time_ns
                    self._wall_start = time.monotonic()
                first = False
            assert self._bag_start_ns is not None
            scheduled = self._wall_start + (message.log_time_ns - self._bag_start_ns) / (
                1e9 * self.rate
            )
            delay = scheduled - time.monotonic()
            if delay > 0:
                time.sleep(delay)
            self.publishers_by_topic[message.topic].publish(message.data)
            self.published += 1
            if timing is not None:
                timing.append((message.log_time_ns, scheduled, time.monotonic()))

    def _run(self) -> None:
        timing: list[tuple[int, float, float]] | None = [] if self.params["timing_log"] else None
        try:
            if not self._wait_for_subscribers():
                self.exit_code = 2
                return
            while rclpy.ok():
                self._replay_once(timing)
                if not self.params["loop"]:
                    break
            ack = Duration(seconds=self.params["ack_timeout_s"])
            for topic, publisher in self.publishers_by_topic.items():
                if not publisher.wait_for_all_acked(ack):
                    self.get_logger().warning(f"not every message on {topic} was acknowledged")
            self.get_logger().info(f"replayed {self.published} messages from {self.bag_path}")
            self.health.update("node", 0, "finished", messages=self.published)
        except PolywearError as exc:
            self.get_logger().error(str(exc))
            self.health.update("node", 2, str(exc))
            self.exit_code = 2
        finally:
            if timing is not None:
                with Path(self.params["timing_log"]).open("w", newline="", encoding="utf-8") as f:
                    writer = csv.writer(f)
                    writer.writerow(["bag_time_ns", "scheduled_wall_s", "publish_wall_s"])
                    writer.writerows(timing)
            self.finished.set()


def _spin_until_finished(node: PolywearNode) -> None:
    assert isinstance(node, BagReplayNode)
    while rclpy.ok() and not node.finished.is_set():
        rclpy.spin_once(node, timeout_sec=0.05)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros bag_replay``."""
    holder: dict[str, BagReplayNode] = {}

    def factory() -> BagReplayNode:
        holder["node"] = BagReplayNode()
        return holder["node"]

    code = run_node(factory, NODE_NAME, BAG_REPLAY, argv, spin=_spin_until_finished)
    node = holder.get("node")
    return code if code or node is None else node.exit_code


if __name__ == "__main__":
    raise SystemExit(main())
