"""Latched topics that keep every wheel's latest message for late joiners (D50).

A TRANSIENT_LOCAL publisher keeps its last ``depth`` messages, whatever their wheel: when one
wheel publishes ``depth`` times in a row (a burst, a rogue input, a wheel with a short hop), a
late subscriber gets ``depth`` messages of that wheel and none of the others.
:class:`LatchedPerKeyPublisher` keeps the latest message of every key (wheel) and, after each
publication, republishes the latest message of every key whose last publication is about to
leave the writer's history. So the last ``depth`` messages of the topic always hold the latest
of every key (up to ``depth - 1`` keys), on the same topic, with the same QoS and types as
before. In the usual round robin of the wheels no republication happens; under a burst of one
key, each other key is republished once per ``depth - keys`` messages.

The invariant: a key's last publication is at most ``depth - 1`` messages back. After a
publication the keys at ``depth - keys`` or more messages back are republished (at most
``keys - 1`` of them), so no key is pushed further than ``depth - 1`` back before the next check.
"""

from __future__ import annotations

from typing import Any

__all__ = ["LatchedPerKeyPublisher"]


class LatchedPerKeyPublisher:
    """An rclpy publisher whose history keeps the latest message of every key (module docstring).

    Other attributes (``topic_name``, ``get_subscription_count``, ...) are the publisher's.

    Args:
        publisher: The rclpy publisher (reliable, TRANSIENT_LOCAL, KEEP_LAST ``depth``).
        depth: Its history depth (``qos_profile.depth`` by default).
        max_keys: Most keys kept (at most ``depth - 1``; further keys are published, but not
            kept for late joiners: the caller bounds its keys, e.g. the configured wheels).

    Raises:
        ValueError: A depth below 2.
    """

    def __init__(self, publisher: Any, depth: int | None = None, max_keys: int | None = None):
        self._publisher = publisher
        self.depth = int(publisher.qos_profile.depth if depth is None else depth)
        if self.depth < 2:
            raise ValueError(f"LatchedPerKeyPublisher: depth {self.depth}, expected >= 2")
        self.max_keys = self.depth - 1 if max_keys is None else min(int(max_keys), self.depth - 1)
        self._latest: dict[str, Any] = {}
        self._last_seq: dict[str, int] = {}
        self._seq = 0
        #: messages republished to keep a key's latest in the history
        self.republished = 0

    def __getattr__(self, name: str) -> Any:
        return getattr(self._publisher, name)

    def _send(self, key: str | None, msg: Any) -> None:
        self._publisher.publish(msg)
        self._seq += 1
        if key is not None:
            self._last_seq[key] = self._seq

    def publish(self, key: str, msg: Any) -> int:
        """Publish a key's message, then keep every key's latest in the history.

        Args:
            key: The message's key (the wheel id).
            msg: The message.

        Returns:
            How many messages of other keys were republished.
        """
        key = str(key)
        if key in self._latest or len(self._latest) < self.max_keys:
            self._latest[key] = msg
            self._send(key, msg)
        else:
            self._send(None, msg)  # beyond max_keys: published, not kept
        threshold = self.depth - len(self._latest)
        old = [k for k, s in self._last_seq.items() if self._seq - s >= threshold]
        for k in sorted(old, key=self._last_seq.__getitem__):
            self._send(k, self._latest[k])
        self.republished += len(old)
        return len(old)
