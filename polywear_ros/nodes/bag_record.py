"""Node ``bag_record``: record topics into a rosbag2 bag like ``ros2 bag record``.

Subscriptions take the serialized bytes (``raw=True``) and write them unchanged with the receive
time on the node's clock as log time (sim time under ``use_sim_time``: a message received
before the first /clock is not recorded, and counted in the log); every connection stores its
message definition, so the bag reads back with rosbags and with ROS 2's own tools. Topics are
discovered periodically, so a publisher that appears late is recorded from its first message
after discovery. The subscription QoS adapts to the publishers' (reliable when all offer
reliable, transient local when all offer it), and the metadata stores every publisher's offered
QoS as ``get_publishers_info_by_topic`` reports it, as rosbag2 does; ``ros_distro`` is
``$ROS_DISTRO`` (else "jazzy"). The bag is closed (metadata written) on SIGINT, after
``max_duration_s`` or ``max_messages`` (D32). Every ``flush_period_s`` the open MCAP chunk is
written (with its CRC) and fsynced, or the sqlite3 transaction committed, so a recorder killed
with SIGKILL loses at most that period; ``polywear bag reindex`` makes its bag readable (D48).
"""

from __future__ import annotations

import functools
import os
import time
from pathlib import Path
from typing import Any

import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy

from polywear_ros.core.errors import BagError, ConfigError, MessageTypeError
from polywear_ros.io.bags import BagWriter, offered_qos, open_writer, qos_profile
from polywear_ros.io.schemas import BAG_RECORD
from polywear_ros.io.typestore import msgdef
from polywear_ros.nodes.base import SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.nodes.msgtypes import message_class

NODE_NAME = "bag_record"
#: ROS' own bookkeeping topics, not recorded by default (like ros2 bag record --all).
_SKIPPED = ("/rosout", "/parameter_events")


def ros_distro() -> str:
    """The distribution written into the metadata: ``$ROS_DISTRO``, else "jazzy" (the target)."""
    return os.environ.get("ROS_DISTRO") or "jazzy"


def offered_profiles(infos: list[Any], fallback: QoSProfile) -> list[Any]:
    """The publishers' offered QoS (rclpy endpoint infos) as rosbag2 stores them.

    Args:
        infos: ``get_publishers_info_by_topic`` of the topic.
        fallback: The subscription's QoS, stored when no publisher is known (a topic seen
            without its endpoint info).

    Returns:
        One rosbags ``Qos`` per publisher.
    """
    if not infos:
        return [
            qos_profile(
                fallback.depth,
                reliable=fallback.reliability == ReliabilityPolicy.RELIABLE,
                transient_local=fallback.durability == DurabilityPolicy.TRANSIENT_LOCAL,
            )
        ]
    return [
        offered_qos(
            q.history.value,
            q.depth,
            q.reliability.value,
            q.durability.value,
            q.deadline.nanoseconds,
            q.lifespan.nanoseconds,
            q.liveliness.value,
            q.liveliness_lease_duration.nanoseconds,
            q.avoid_ros_namespace_conventions,
        )
        for q in (i.qos_profile for i in infos)
    ]


class BagRecordNode(PolywearNode):
    """Records topics into a bag (see the module docstring)."""

    #: Read where used: the stop conditions (D31).
    LIVE_PARAMETERS = frozenset({"max_duration_s", "max_messages"})

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, BAG_RECORD, **kwargs)
        params = self.params
        if not params["output"]:
            raise ConfigError("<ros parameters>", "output", "", "the folder of the bag to write")
        self.output = Path(params["output"])
        self.writer: BagWriter | None = open_writer(
            self.output, params["storage"], ros_distro=ros_distro()
        )
        self.before_clock = 0  # messages received before the first /clock (sim time)
        self.wanted = set(params["topics"])
        self.recorded = 0
        self.stop_requested = False
        self._recorded_subscriptions: dict[str, object] = {}
        self._warned: set[str] = set()
        self._started = time.monotonic()
        # discovery on the steady clock: under sim time a ROS-clock timer stands still with /clock
        self.create_timer(
            params["discovery_period_s"],
            self._discover,
            clock=Clock(clock_type=ClockType.STEADY_TIME),
        )
        self._discover()
        if params["flush_period_s"] > 0:
            self.create_timer(
                params["flush_period_s"],
                self._flush,
                clock=Clock(clock_type=ClockType.STEADY_TIME),
            )
        self.get_logger().info(
            f"recording {'all topics' if not self.wanted else ', '.join(sorted(self.wanted))} "
            f"into {self.output} ({params['storage']})"
        )

    def _qos_for(self, infos: list[Any]) -> QoSProfile:
        qos = QoSProfile(depth=SAMPLE_QOS.depth, history=SAMPLE_QOS.history)
        reliable = all(i.qos_profile.reliability == ReliabilityPolicy.RELIABLE for i in infos)
        latched = bool(infos) and all(
            i.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for i in infos
        )
        qos.reliability = ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT
        qos.durability = DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE
        return qos

    def _discover(self) -> None:
        if self.writer is None:
            return
        if self.params["max_duration_s"] and (
            time.monotonic() - self._started >= self.params["max_duration_s"]
        ):
            self.stop_requested = True
        for topic, types in self.get_topic_names_and_types():
            if topic in self._recorded_subscriptions or not types:
                continue
            if self.wanted and topic not in self.wanted:
                continue
            if not self.wanted and topic in _SKIPPED:
                continue
            msgtype = types[0]
            try:
                msgdef(msgtype)
                cls = message_class(msgtype)
            except MessageTypeError as exc:
                if topic not in self._warned:
                    self._warned.add(topic)
                    self.get_logger().warning(f"not recording {topic}: {exc}")
                continue
            infos = self.get_publishers_info_by_topic(topic)
            qos = self._qos_for(infos)
            self.writer.add_topic(topic, msgtype, offered_profiles(infos, qos))
            self._recorded_subscriptions[topic] = self.create_subscription(
                cls, topic, functools.partial(self._on_message, topic), qos, raw=True
            )
            self.get_logger().info(f"subscribed to {topic} ({msgtype})")

    def _flush(self) -> None:
        """Put the recorded messages on disk (D48: a kill loses at most one period)."""
        if self.writer is None:
            return
        try:
            self.writer.flush()
        except BagError as exc:
            self.get_logger().error(str(exc))

    def _on_message(self, topic: str, data: bytes) -> None:
        if self.writer is None:
            return
        if not self.clock_ready():
            self.before_clock += 1
            return
        self.writer.write(topic, self.get_clock().now().nanoseconds, data)
        self.recorded += 1
        if self.params["max_messages"] and self.recorded >= self.params["max_messages"]:
            self.stop_requested = True

    def on_shutdown(self) -> None:
        """Close the bag so that its metadata is written."""
        if self.writer is not None:
            self.writer.close()
            self.writer = None
            self.get_logger().info(
                f"wrote {self.recorded} messages to {self.output}"
                + (
                    f" ({self.before_clock} received before the first /clock not recorded)"
                    if self.before_clock
                    else ""
                )
            )


def _spin_until_stopped(node: PolywearNode) -> None:
    assert isinstance(node, BagRecordNode)
    while rclpy.ok() and not node.stop_requested:
        rclpy.spin_once(node, timeout_sec=0.05)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros bag_record``."""
    return run_node(BagRecordNode, NODE_NAME, BAG_RECORD, argv, spin=_spin_until_stopped)


if __name__ == "__main__":
    raise SystemExit(main())
