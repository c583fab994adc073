"""The generated interfaces: import, and CDR compatibility between rclpy and rosbags."""

from __future__ import annotations

import array
import importlib
from typing import Any

import numpy as np
import pytest

POLYWEAR_TYPES = (
    "AxleBoxAcceleration",
    "TrackIrregularity",
    "ContactState",
    "WearIncrement",
    "OorProfile",
    "ReprofilingAlert",
    "AccelerationComparison",
)
STANDARD_TYPES = (
    "sensor_msgs/msg/Imu",
    "geometry_msgs/msg/TwistStamped",
    "std_msgs/msg/Float64MultiArray",
    "diagnostic_msgs/msg/DiagnosticArray",
)


def _fill(msg: Any, seed: int) -> Any:
    """Give every field of a generated message a distinct non-default value."""
    rng = np.random.default_rng(seed)
    for name, kind in msg.get_fields_and_field_types().items():
        current = getattr(msg, name)
        if kind in ("double", "float"):
            setattr(msg, name, float(np.float32(rng.normal())))
        elif kind.startswith(("uint", "int")) and "[" not in kind and "<" not in kind:
            setattr(msg, name, int(rng.integers(0, 200)))
        elif kind == "octet":
            setattr(msg, name, bytes([int(rng.integers(0, 3))]))
        elif kind == "string":
            setattr(msg, name, f"{name}-{seed}")
        elif kind.startswith("sequence<string"):
            setattr(msg, name, [f"{name}{i}" for i in range(3)])
        elif kind == "sequence<boolean>":
            setattr(msg, name, [True, False, True])
        elif kind.startswith(("sequence<double", "sequence<float")):
            setattr(msg, name, rng.normal(size=7).astype(np.float32).tolist())
        elif kind.startswith(("double[", "float[")):
            setattr(msg, name, rng.normal(size=len(current)).astype(np.float32).tolist())
        elif kind.startswith("sequence<"):
            inner = kind[len("sequence<") : -1]
            package, _, type_name = inner.partition("/")
            cls = getattr(importlib.import_module(f"{package}.msg"), type_name)
            setattr(msg, name, [_fill(cls(), seed + i + 1) for i in range(2)])
        elif kind == "boolean":
            setattr(msg, name, True)
        elif "/" in kind:
            _fill(current, seed + 1)
    return msg


def _as_data(msg: Any) -> Any:
    """A message as nested plain Python data, for equality checks."""
    if hasattr(msg, "get_fields_and_field_types"):
        return {name: _as_data(getattr(msg, name)) for name in msg.get_fields_and_field_types()}
    if isinstance(msg, array.array | np.ndarray):
        return [float(v) for v in msg]
    if isinstance(msg, list | tuple):
        return [_as_data(v) for v in msg]
    return msg


def test_generated_interfaces_import(ros_env: dict[str, str]) -> None:
    msgs = importlib.import_module("polywear_msgs.msg")
    for name in POLYWEAR_TYPES:
        assert hasattr(msgs, name), name
    alert = msgs.ReprofilingAlert
    assert (alert.OK, alert.WARN, alert.ERROR, alert.STALE) == (0, 1, 2, 3)


@pytest.mark.parametrize(
    "typename", [f"polywear_msgs/msg/{n}" for n in POLYWEAR_TYPES] + list(STANDARD_TYPES)
)
def test_cdr_round_trip_rclpy_rosbags(ros_env: dict[str, str], typename: str) -> None:
    from rclpy.serialization import deserialize_message, serialize_message

    from polywear_ros.io.typestore import deserialize, get_typestore
    from polywear_ros.nodes.msgtypes import message_class

    cls = message_class(typename)
    original = _fill(cls(), seed=3)
    raw = serialize_message(original)
    store = get_typestore()
    in_rosbags = deserialize(raw, typename)
    raw_again = bytes(store.serialize_cdr(in_rosbags, typename))
    # Same layout; padding bytes may differ (Fast CDR leaves them uninitialized), fields not.
    assert len(raw_again) == len(raw)
    back = deserialize_message(raw_again, cls)
    assert _as_data(back) == _as_data(original)
