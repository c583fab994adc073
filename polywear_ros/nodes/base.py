"""The shared node base: parameters from a schema, QoS profiles, health on /diagnostics, shutdown.

Nodes stay thin: they subclass :class:`PolywearNode`, give a parameter schema (from
:mod:`polywear_ros.io.schemas`), and start through :func:`run_node`, which validates every
``--params-file`` with the same code the CLI uses
(:func:`polywear_ros.io.config.validate_parameters`) before ROS starts, so a bad file gives
one line naming the file, the parameter, the value and the allowed range, and exit code 2.

What every node gets here (docs/decisions.md D30-D32):

- **QoS.** Every publisher and subscription offers rclpy's QoS overriding parameters
  (``qos_overrides.<topic>.<publisher|subscription>.<policy>``, read-only, given at start);
  sensor inputs are best effort (:data:`SENSOR_QOS`), latched inputs volatile
  (:data:`LATCHED_INPUT_QOS`).
- **Parameters.** Descriptors carry the schema's ranges (``floating_point_range``,
  ``integer_range``); the parameters a node can apply live (``LIVE_PARAMETERS``) go through an
  on-set callback that runs the schema check and the node's :meth:`PolywearNode.apply_live`;
  every other parameter is ``read_only``.
- **Names.** Topic names are relative (the node's namespace places them); /diagnostics status
  names are ``<fully qualified node name>: <task>``, hardware_id ``<vehicle_id>[/<wheel or
  channel>]``.
- **Time.** Under ``use_sim_time`` nothing is stamped from the clock nor published before the
  first /clock (:meth:`PolywearNode.clock_ready`, :meth:`PolywearNode.after_clock`).
"""

from __future__ import annotations

import copy
import signal
import sys
import threading
import time
from collections.abc import Callable, Sequence
from typing import Any

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (
    FloatingPointRange,
    IntegerRange,
    ParameterDescriptor,
    SetParametersResult,
)
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import InvalidParameterTypeException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import (
    DurabilityPolicy,
    HistoryPolicy,
    QoSPolicyKind,
    QoSProfile,
    ReliabilityPolicy,
)
from rclpy.qos_overriding_options import QoSOverridingOptions
from rclpy.signals import SignalHandlerOptions
from rclpy.timer import Timer

from polywear_ros.core.errors import ConfigError, PolywearError
from polywear_ros.io.config import (
    ParamSpec,
    load_parameter_file,
    node_identity_from_argv,
    params_files_from_argv,
    validate_parameters,
)

__all__ = [
    "ALERT_QOS",
    "LATCHED_INPUT_QOS",
    "OOR_QOS",
    "SAMPLE_QOS",
    "SENSOR_QOS",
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
#: Measured sensor inputs (axle-box samples, speed, axle encoders): BEST_EFFORT matches both
#: best-effort publishers (SensorDataQoS, REP 2003's convention for drivers) and reliable ones
#: (replayed bags, the simulation); the deep history of SAMPLE_QOS keeps a burst or a slow
#: estimate from dropping blocks in the reader (docs/decisions.md D30). Where every publisher is
#: reliable and no block may be lost, ``qos_overrides.<topic>.subscription.reliability:
#: reliable`` restores the old contract.
SENSOR_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=1000,
    reliability=ReliabilityPolicy.BEST_EFFORT,
    durability=DurabilityPolicy.VOLATILE,
)
#: Latched inputs (OorProfile): VOLATILE matches volatile and transient-local publishers. A
#: volatile reader gets no history, so the latched publishers also republish their latest state
#: periodically (the oor_estimator's ``profile_period_s``, the monitor's ``alert_period_s``);
#: ``qos_overrides.<topic>.subscription.durability: transient_local`` takes the history at once
#: where every publisher latches.
LATCHED_INPUT_QOS = QoSProfile(
    history=HistoryPolicy.KEEP_LAST,
    depth=100,
    reliability=ReliabilityPolicy.RELIABLE,
    durability=DurabilityPolicy.VOLATILE,
)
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


#: The QoS policies every endpoint lets ``qos_overrides.<topic>.<kind>.<policy>`` set at start:
#: rclpy's default set (history, depth, reliability) and the durability, so that a latched input
#: can be made transient local where every publisher latches (D30).
_OVERRIDABLE = (
    QoSPolicyKind.HISTORY,
    QoSPolicyKind.DEPTH,
    QoSPolicyKind.RELIABILITY,
    QoSPolicyKind.DURABILITY,
)
#: Topics of rclpy's own endpoints, which get no QoS overriding parameters.
_INTERNAL_TOPICS = ("/clock", "/parameter_events", "/rosout")


def _descriptor(spec: ParamSpec, *, read_only: bool = False) -> ParameterDescriptor:
    """The ROS descriptor of a schema entry: type, description, the schema's range."""
    descriptor = ParameterDescriptor(
        name=spec.name,
        type=int(_ROS_TYPES[spec.kind].value),
        description=spec.description,
        additional_constraints=f"allowed: {spec.allowed()}"
        + ("" if read_only else "; can be set while the node runs"),
        read_only=read_only,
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

    Status names are diagnostic_updater's ``<node>: <task>`` with the node's fully qualified
    name (``/train1/monitor_front: wheel 2L``), so two suites on one graph stay apart; the
    hardware_id is the vehicle, or ``<vehicle>/<wheel or channel>`` for a part of it.
    Statuses are kept by task and the whole set is published every ``period_s`` and at once on
    every change of level and every new ERROR message, so an ERROR is never delayed by the
    period. Under sim time nothing is published before the first /clock (the statuses wait).

    Args:
        node: The node that owns the publisher and the timer.
        vehicle_id: The vehicle, the hardware_id of the node's own statuses.
        period_s: Publication period, s.
    """

    def __init__(self, node: PolywearNode, vehicle_id: str, period_s: float = 1.0) -> None:
        self._node = node
        self._vehicle_id = vehicle_id
        self._lock = threading.Lock()
        self._statuses: dict[str, DiagnosticStatus] = {}
        self._publisher = node.create_publisher(DiagnosticArray, "/diagnostics", STATUS_QOS)
        self._timer = node.create_timer(period_s, self.publish)

    def name(self, task: str) -> str:
        """The status name of a task: ``<fully qualified node name>: <task>``."""
        return f"{self._node.get_fully_qualified_name()}: {task}"

    def update(self, task: str, level: int, message: str, *, part: str = "", **values: Any) -> None:
        """Set the status of ``task`` (level 0 OK, 1 WARN, 2 ERROR, 3 STALE) with key values.

        Args:
            task: What the status is about (``node``, ``input``, ``wheel 2L``, ...).
            level: 0 OK, 1 WARN, 2 ERROR, 3 STALE.
            message: The status text.
            part: The wheel or channel it concerns ("": the vehicle), in the hardware_id.
            **values: Key values of the status.
        """
        status = DiagnosticStatus(
            level=bytes([level]),
            name=self.name(task),
            message=message,
            hardware_id=f"{self._vehicle_id}/{part}" if part else self._vehicle_id,
            values=[KeyValue(key=str(k), value=str(v)) for k, v in values.items()],
        )
        with self._lock:
            previous = self._statuses.get(task)
            self._statuses[task] = status
        # A change of level, and every new ERROR message, is published at once; the rest waits
        # for the period.
        if (
            previous is None
            or previous.level != status.level
            or (level >= 2 and previous.message != status.message)
        ):
            self.publish()

    def level(self, task: str) -> int | None:
        """The current level of a task's status, or None if it was never set."""
        with self._lock:
            status = self._statuses.get(task)
        return None if status is None else status.level[0]

    def publish(self) -> None:
        """Publish every status now (nothing before the first /clock under sim time)."""
        if not self._node.clock_ready():
            return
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

    Subclasses set ``LIVE_PARAMETERS`` (the parameters they apply while running, in
    :meth:`apply_live`) and read ``self.params`` (validated values by name). Every other
    parameter of the schema is declared ``read_only``: ``ros2 param set`` refuses it with
    rclpy's reason, and its value is the one given at start (``-p``, ``--params-file``).

    Args:
        node_name: The ROS node name (``__node:=`` remaps it).
        schema: The node's parameters.
        **kwargs: Passed to :class:`rclpy.node.Node` (``context``, ``cli_args``,
            ``parameter_overrides``, ``namespace`` in tests).

    Raises:
        ConfigError: A parameter given on the command line (``-p``) is out of range.
    """

    #: Parameters that may be set while the node runs (applied by :meth:`apply_live`).
    LIVE_PARAMETERS: frozenset[str] = frozenset()

    def __init__(self, node_name: str, schema: Sequence[ParamSpec], **kwargs: Any) -> None:
        self._qos_overridable = False
        super().__init__(node_name, **kwargs)
        self._qos_overridable = True
        self._schema = tuple(schema)
        self._schema_names = frozenset(spec.name for spec in self._schema)
        raw: dict[str, Any] = {}
        initialized: list[ParamSpec] = []
        self._coerce_overrides()
        for spec in self._schema:
            # Declared first without ranges, so that the schema check below gives our one-line
            # message for an out-of-range start value; the ranges and read_only are set once
            # the values are checked. An empty-list default is declared by type (ROS cannot
            # infer the type of []); without a value its descriptor cannot be replaced, so it
            # is declared read-only at once (lists have no ranges).
            read_only = spec.name not in self.LIVE_PARAMETERS
            default = spec.default
            descriptor = _descriptor(spec)
            descriptor.floating_point_range = []
            descriptor.integer_range = []
            try:
                if isinstance(default, list) and not default:
                    descriptor = _descriptor(spec, read_only=read_only)
                    parameter = self.declare_parameter(spec.name, _ROS_TYPES[spec.kind], descriptor)
                else:
                    parameter = self.declare_parameter(spec.name, default, descriptor)
                    initialized.append(spec)
            except InvalidParameterTypeException as exc:  # -p rate:=abc, a string for a float
                given = self._parameter_overrides.get(spec.name)
                value = given.value if given is not None else "?"
                raise ConfigError("<ros parameters>", spec.name, value, spec.allowed()) from exc
            raw[spec.name] = _plain(parameter.value, spec)
        self.params: dict[str, Any] = validate_parameters(self._schema, raw, "<ros parameters>")
        for spec in initialized:
            self.set_descriptor(
                spec.name, _descriptor(spec, read_only=spec.name not in self.LIVE_PARAMETERS)
            )
        self.add_on_set_parameters_callback(self._on_set_parameters)
        self._clock_actions: list[Callable[[], None]] = []
        self._clock_poll: Timer | None = None
        #: exceptions raised by a message handler and caught by the guard (D43)
        self.unexpected_errors = 0
        self.health = HealthReporter(self, vehicle_id=str(self.params.get("vehicle_id", "")))
        self.health.update("node", 0, "running")

    def _coerce_overrides(self) -> None:
        """An integer given for a float parameter becomes a double (D49).

        rcl types ``rate:=5`` (a launch argument, ``-p``, a parameter file) as an integer, and
        rclpy refuses an integer for a parameter declared with a float default. The schema
        says the parameter is a float, so the value is converted before it is declared;
        likewise an integer array for a float array.
        """
        for spec in self._schema:
            given = self._parameter_overrides.get(spec.name)
            if given is None:
                continue
            if spec.kind == "float" and given.type_ == Parameter.Type.INTEGER:
                double = Parameter(spec.name, Parameter.Type.DOUBLE, float(given.value))
            elif spec.kind == "float_list" and given.type_ == Parameter.Type.INTEGER_ARRAY:
                values = [float(v) for v in given.value]
                double = Parameter(spec.name, Parameter.Type.DOUBLE_ARRAY, values)
            else:
                continue
            self._parameter_overrides[spec.name] = double

    # -- QoS overrides ------------------------------------------------------------------------

    def create_publisher(self, *args: Any, **kwargs: Any) -> Any:
        """The ``create_publisher`` of rclpy, with the QoS overriding parameters by default."""
        args, kwargs = self._overridable(args, kwargs, qos_index=2)
        return super().create_publisher(*args, **kwargs)

    def create_subscription(self, *args: Any, **kwargs: Any) -> Any:
        """The ``create_subscription`` of rclpy, with the QoS overriding parameters by default.

        The callback is guarded (:meth:`_guarded`): no message can stop the node (D43).
        """
        args, kwargs = self._overridable(args, kwargs, qos_index=3)
        if "callback" in kwargs:
            kwargs["callback"] = self._guarded(kwargs["callback"], _topic_arg(args, kwargs, 1))
        elif len(args) > 2:
            args = (*args[:2], self._guarded(args[2], _topic_arg(args, kwargs, 1)), *args[3:])
        return super().create_subscription(*args, **kwargs)

    def _guarded(self, callback: Callable[[Any], None], topic: Any) -> Callable[[Any], None]:
        """The callback, with any exception it raises turned into an ERROR on ``input`` (D43).

        The handlers reject bad messages themselves (a one-line reason on ``input``); this is
        the net under them: an exception they did not foresee is logged with its type and
        counted, the message is dropped, and the node goes on with the next one.
        """

        def guarded(msg: Any) -> None:
            try:
                callback(msg)
            except Exception as exc:
                self.unexpected_errors += 1
                text = f"{type(exc).__name__}: {exc}"
                if len(text) > 400:
                    text = f"{text[:400]}... ({len(text)} characters)"
                text = f"message on {topic} dropped: {text}"
                self.get_logger().error(text)
                self.health.update("input", 2, text, unexpected_errors=self.unexpected_errors)

        return guarded

    def _overridable(
        self, args: tuple[Any, ...], kwargs: dict[str, Any], *, qos_index: int
    ) -> tuple[tuple[Any, ...], dict[str, Any]]:
        """Add the overriding options, and give rclpy a copy of the profile.

        rclpy writes the overrides into the profile it is given, which would change the shared
        module profiles (SENSOR_QOS, ...) for every later endpoint of the process.
        """
        if not self._qos_overridable or _topic_arg(args, kwargs, 1) in _INTERNAL_TOPICS:
            return args, kwargs
        kwargs = dict(kwargs)
        kwargs.setdefault("qos_overriding_options", QoSOverridingOptions(_OVERRIDABLE))
        if "qos_profile" in kwargs and isinstance(kwargs["qos_profile"], QoSProfile):
            kwargs["qos_profile"] = copy.copy(kwargs["qos_profile"])
        elif len(args) > qos_index and isinstance(args[qos_index], QoSProfile):
            args = (*args[:qos_index], copy.copy(args[qos_index]), *args[qos_index + 1 :])
        return args, kwargs

    # -- parameters set while running ---------------------------------------------------------

    def _on_set_parameters(self, parameters: list[Parameter]) -> SetParametersResult:
        changes = {p.name: p for p in parameters if p.name in self._schema_names}
        if not changes:
            return SetParametersResult(successful=True)  # use_sim_time, qos_overrides, ...
        fixed = sorted(set(changes) - self.LIVE_PARAMETERS)
        if fixed:
            return SetParametersResult(
                successful=False,
                reason=f"{', '.join(fixed)}: read-only (given at start; restart the node)",
            )
        specs = {spec.name: spec for spec in self._schema}
        raw = {**self.params, **{n: _plain(p.value, specs[n]) for n, p in changes.items()}}
        try:
            new = validate_parameters(self._schema, raw, "<ros parameters>")
            self.apply_live(new, frozenset(changes))
        except PolywearError as exc:
            return SetParametersResult(successful=False, reason=str(exc))
        self.params = new
        self.get_logger().info(
            "parameters set: " + ", ".join(f"{n} = {new[n]!r}" for n in sorted(changes))
        )
        return SetParametersResult(successful=True)

    def apply_live(self, params: dict[str, Any], changed: frozenset[str]) -> None:
        """Apply a live change of ``LIVE_PARAMETERS`` (called before ``self.params`` changes).

        Args:
            params: All parameters with the new values, checked against the schema.
            changed: The names that change.

        Raises:
            PolywearError: The combination is refused (the reason goes back to the caller,
                nothing is changed).
        """

    # -- time ---------------------------------------------------------------------------------

    def clock_ready(self) -> bool:
        """False under ``use_sim_time`` until the first /clock arrived (the clock reads 0)."""
        clock = self.get_clock()
        if not clock.ros_time_is_active:  # type: ignore[attr-defined]
            return True
        return clock.now().nanoseconds > 0

    def after_clock(self, action: Callable[[], None]) -> None:
        """Run ``action`` now, or once the first /clock arrived under sim time."""
        if self.clock_ready():
            action()
            return
        self._clock_actions.append(action)
        if self._clock_poll is None:
            # a steady timer: a timer on the ROS clock does not run while sim time stands at 0
            self._clock_poll = self.create_timer(
                0.02, self._flush_clock_actions, clock=Clock(clock_type=ClockType.STEADY_TIME)
            )

    def _flush_clock_actions(self) -> None:
        if not self.clock_ready():
            return
        if self._clock_poll is not None:
            self._clock_poll.cancel()
            self.destroy_timer(self._clock_poll)
            self._clock_poll = None
        actions, self._clock_actions = self._clock_actions, []
        for action in actions:
            action()
        self.health.publish()

    def wait_for_clock(self, running: Callable[[], bool]) -> bool:
        """Block a worker thread until the clock is ready (True) or ``running()`` turns False."""
        logged = False
        while running():
            if self.clock_ready():
                return True
            if not logged:
                self.get_logger().info("use_sim_time: waiting for the first /clock")
                logged = True
            time.sleep(0.01)
        return False

    def on_shutdown(self) -> None:
        """Release resources (close files) before the node is destroyed; default does nothing."""


def _plain(value: Any, spec: ParamSpec) -> Any:
    """A ROS parameter value as the schema's Python value (arrays as lists)."""
    if spec.kind in ("str_list", "float_list"):
        return [] if value is None else list(value)
    return value


def _topic_arg(args: tuple[Any, ...], kwargs: dict[str, Any], index: int) -> str:
    topic = kwargs.get("topic", args[index] if len(args) > index else "")
    return str(topic)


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
        name, namespace = node_identity_from_argv(argv, node_name)
        for path in params_files_from_argv(argv):
            values = load_parameter_file(path, name, namespace)
            validate_parameters(schema, values, path, rcl_types=True)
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
