"""Message classes of the generated Python interfaces, looked up by type name."""

from __future__ import annotations

import importlib
from typing import Any

from polywear_ros.core.errors import MessageTypeError

__all__ = ["message_class"]


def message_class(msgtype: str) -> Any:
    """Return the rclpy message class of a type name.

    Args:
        msgtype: ``pkg/msg/Name`` (``pkg/Name`` is accepted too).

    Returns:
        The generated message class (e.g. ``polywear_msgs.msg.AxleBoxAcceleration``).

    Raises:
        MessageTypeError: The name is malformed or no generated interface of that name is
            installed (build the interfaces with colcon, and source install/setup.bash).
    """
    parts = msgtype.split("/")
    if len(parts) == 2:
        parts = [parts[0], "msg", parts[1]]
    if len(parts) != 3 or parts[1] != "msg" or not all(parts):
        raise MessageTypeError(f"message type {msgtype!r}: expected 'pkg/msg/Name'")
    package, _, name = parts
    try:
        module = importlib.import_module(f"{package}.msg")
        return getattr(module, name)
    except (ImportError, AttributeError) as exc:
        raise MessageTypeError(
            f"message type {msgtype!r}: no generated Python interface is installed for it"
        ) from exc
