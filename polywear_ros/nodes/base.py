"""The shared node base: parameters from a schema, QoS profiles, health on /diagnostics, shutdown.

Nodes stay thin: they subclass :class:`PolywearNode`, give a parameter schema (from
:mod:`polywear_ros.io.schemas`), and start through :func:`run_node`, which validates every
``--params-file`` with the same code the CLI uses
(:func:`polywear_ros.io.config.validate_parameters`) before ROS starts, so a bad file gives
one line naming the file, the parameter, the value and the allowed range, and exit code 2.
"""

from __future__ import annotations

import signal
import sys
import threading
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import FloatingPointRange, IntegerRange, ParameterDescriptor
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions

from polywear_ros.core.errors import PolywearError
from polywear_ros.io.config import (
    ParamSpec,
    load_parameter_file,
    params_files_from_argv,
    validate_parameters,
)

__all__ = [
    "ALERT_QOS",
    "OOR_QOS",
    "SAMPLE_QOS",
    "STATUS_QOS",
    "HealthReporter",
    "PolywearNode",
    "run_node",
    "spin_until_shutdown",
]

#: Sample and wear blocks (docs/architecture.md 5.4): reliable, deep history, no block dropped.
SAMPLE_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
#: Alerts: reliable and transient local, so a late subscriber gets every wheel's latest state.
ALERT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.TRANSIENT_LOCAL,
)
#: OorProfile, the alerts' profile: a vehicle_dynamics that starts (or restarts) later still
#: receives the latest profile of every wheel.
OOR_QOS = ALERT_QOS
#: /diagnostics as diagnostic_updater publishes it.
STATUS_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=10,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)

_ROS_TYPES = {
    "bool": Parameter.Type.BOOL,
    "int": Parameter.Type.INTEGER,
    "float": Parameter.Type.DOUBLE,
    "str": Parameter.Type.STRING,
    "str_list": Parameter.Type.STRING_ARRAY,
    "float_list": Parameter.Type.DOUBLE_ARRAY,
}

LEVEL_NAMES = {0: "OK", 1: "WARN", 2: "ERROR", 3: "STALE"}


def _descriptor(spec: ParamSpec) -> ParameterDescriptor:
    descriptor = ParameterDescriptor(
        name=spec.name,
        type=int(_ROS_TYPES[spec.kind].value),
        description=spec.description,
        additional_constraints=f"allowed: {spec.allowed()}",
    )
    if spec.kind == "float" and (spec.minimum is not None or spec.maximum is not None):
        descriptor.floating_point_range = [
            FloatingPointRange(
                from_value=float(spec.minimum) if spec.minimum is not None else -sys.float_info.max,
                to_value=float(spec.maximum) if spec.maximum is not None else sys.float_info.max,
                step=0.0,
            )
        ]
    if spec.kind == "int" and (spec.minimum is not None or spec.maximum is not None):
        descriptor.integer_range = [
            IntegerRange(
                from_value=int(spec.minimum) if spec.minimum is not None else -(2**63),
                to_value=int(spec.maximum) if spec.maximum is not None else 2**63 - 1,
                step=1,
            )
        ]
    return descriptor


class HealthReporter:
    """A small diagnostic_updater equivalent: named statuses published on /diagnostics.

    Statuses are kept by name and the whole set is published every ``period_s`` and at once on
    every change of level and every new ERROR message, so an ERROR is never delayed by the
    period.

    Args:
        node: The node that owns the publisher and the timer.
        hardware_id: The ``hardware_id`` field of every status (e.g. the vehicle or the node).
        period_s: Publication period, s.
    """

    def __init__(self, node: Node, hardware_id: str, period_s: float = 1.0) -> None:
        self._node = node
        self._hardware_id = hardware_id
        self._lock = threading.Lock()
        self._statuses: dict[str, DiagnosticStatus] = {}
        self._publisher = node.create_publisher(DiagnosticArray, "/diagnostics", STATUS_QOS)
        self._timer = node.create_timer(period_s, self.publish)

    def update(self, name: str, level: int, message: str, **values: Any) -> None:
        """Set the status ``name`` (level 0 OK, 1 WARN, 2 ERROR, 3 STALE) with key values."""
        status = DiagnosticStatus(
            level=bytes([level]),
            name=name,
            message=message,
            hardware_id=self._hardware_id,
            values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()],
        )
        with self._lock:
            previous = self._statuses.get(name)
            self._statuses[name] = status
        # A change of level, and every new ERROR message, is published at once; the rest waits
        # for the period.
        if (
            previous is None
            or previous.level != status.level
            or (level >= 2 and previous.message != status.message)
        ):
            self.publish()

    def level(self, name: str) -> int | None:
        """The current level of a status, or None if it was never set."""
        with self._lock:
            status = self._statuses.get(name)
        return None if status is None else status.level[0]

    def publish(self) -> None:
        """Publish every status now."""
        with self._lock:
            statuses = list(self._statuses.values())
        if not statuses:
            return
        array = DiagnosticArray()
        array.header.stamp = self._node.get_clock().now().to_msg()
        array.status = statuses
        self._publisher.publish(array)


class PolywearNode(Node):
    """A node whose parameters come from a schema, with a health reporter.

    Subclasses set ``SCHEMA`` and read ``self.params`` (validated values by name).

    Args:
        node_name: The ROS node name.
        schema: The node's parameters.
        **kwargs: Passed to :class:`rclpy.node.Node`.

    Raises:
        ConfigError: A parameter given on the command line (``-p``) is out of range.
    """

    def __init__(self, node_name: str, schema: Sequence[ParamSpec], **kwargs: Any) -> None:
        super().__init__(node_name, **kwargs)
        raw: dict[str, Any] = {}
        for spec in schema:
            # Declared with the type only where the default is an empty list (ROS cannot infer
            # the type of []); the schema check below enforces the ranges with our messages.
            default = spec.default
            if isinstance(default, list) and not default:
                parameter = self.declare_parameter(
                    spec.name, _ROS_TYPES[spec.kind], _descriptor(spec)
                )
                value = parameter.value
                raw[spec.name] = [] if value is None else list(value)
            else:
                descriptor = _descriptor(spec)
                descriptor.floating_point_range = []
                descriptor.integer_range = []
                parameter = self.declare_parameter(spec.name, default, descriptor)
                value = parameter.value
                raw[spec.name] = list(value) if isinstance(value, list | tuple) else value
        self.params: dict[str, Any] = validate_parameters(schema, raw, "<ros parameters>")
        self.health = HealthReporter(self, hardware_id=node_name)
        self.health.update(f"polywear/{node_name}/node", 0, "running")

    def on_shutdown(self) -> None:
        """Release resources (close files) before the node is destroyed; default does nothing."""


def run_node(
    factory: Callable[[], PolywearNode],
    node_name: str,
    schema: Sequence[ParamSpec],
    argv: Sequence[str] | None = None,
    *,
    spin: Callable[[PolywearNode], None] | None = None,
) -> int:
    """Validate the parameter files, start ROS, spin the node, and shut down cleanly.

    Args:
        factory: Builds the node (called after ``rclpy.init``).
        node_name: The node's name (the section read from parameter files).
        schema: The node's parameters.
        argv: The command line; ``sys.argv`` if None.
        spin: How to run the node; :func:`spin_until_shutdown` if None.

    Returns:
        The process exit code: 0 on a clean stop (also after SIGINT), 2 for bad input, 1 for
        an unexpected error.
    """
    argv = list(sys.argv if argv is None else argv)
    try:
        for path in params_files_from_argv(argv):
            validate_parameters(schema, load_parameter_file(path, node_name), path)
    except PolywearError as exc:
        print(f"{node_name}: error: {exc}", file=sys.stderr)
        return 2
    # rclpy's own SIGINT handler shuts the context down before we could close files and log;
    # instead SIGINT and SIGTERM raise KeyboardInterrupt in the spinning main thread, and the
    # node's on_shutdown runs while the context is still valid.
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    _STOP.clear()
    previous = {sig: signal.signal(sig, _request_stop) for sig in (signal.SIGINT, signal.SIGTERM)}
    node: PolywearNode | None = None
    code = 0
    try:
        node = factory()
        (spin or spin_until_shutdown)(node)
    except (KeyboardInterrupt, ExternalShutdownException):
        code = 0
    except PolywearError as exc:
        print(f"{node_name}: error: {exc}", file=sys.stderr)
        code = 2
    except Exception:
        # The interrupt can land inside rclpy's executor (e.g. while it takes a message from a
        # publisher that is going away) and surface as another exception: after a stop request
        # that is still a clean stop; without one it is a bug and keeps its traceback.
        if not _STOP.is_set():
            raise
        code = 0
    finally:
        if node is not None:
            node.on_shutdown()
            node.destroy_node()
        rclpy.try_shutdown()
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    return code


def spin_until_shutdown(node: Node) -> None:
    """Spin in short slices so that SIGINT/SIGTERM (KeyboardInterrupt) is handled promptly."""
    while rclpy.ok():
        rclpy.spin_once(node, timeout_sec=0.1)


#: Set by SIGINT/SIGTERM in a node process (see :func:`run_node`).
_STOP = threading.Event()


def _request_stop(_signum: int, _frame: object) -> None:
    _STOP.set()
    raise KeyboardInterrupt
