"""Executables and suites: what ``ros2 run`` and ``ros2 launch`` do, without ros2cli.

:func:`executable_path` resolves ``<prefix>/lib/<package>/<name>`` through the ament index (the
``ros2 run`` contract). :class:`Suite` starts a set of nodes as processes (from a launch file,
:func:`polywear_ros.cli.launch_file.load_launch_file`, or built in code), forwards SIGINT/SIGTERM
to them, stops all of them when one with ``on_exit: shutdown`` exits (SIGINT, then SIGTERM, then
SIGKILL, as ``launch`` does), and ends when every node has ended. Its exit code is the first
non-zero exit code of a node (0 when every node ended cleanly).

Only executables of this package run (docs/decisions.md D51): a plain name (letters, digits,
``_``) of a file directly in ``lib/polywear_ros``; a path, ``..``, another package or any other
program is refused with one line (exit 2) before any node starts. The nodes get
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` unless it is set (:func:`node_environment`, D50).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from polywear_ros.core.errors import InputError

__all__ = [
    "NodeSpec",
    "Suite",
    "executable_path",
    "list_executables",
    "node_command",
    "node_environment",
    "ros_value",
]

PACKAGE = "polywear_ros"
#: An executable's name: no path separator, no ``..`` (the console scripts of setup.py).
_EXECUTABLE_NAME = re.compile(r"[A-Za-z0-9_]+")
#: Discovery range of the suite's nodes when the user has not set one (D50).
DEFAULT_DISCOVERY_RANGE = "LOCALHOST"


def node_environment(environ: Mapping[str, str] | None = None) -> dict[str, str]:
    """The environment of a node process: localhost discovery unless configured (D50).

    ``ROS_AUTOMATIC_DISCOVERY_RANGE`` is ``LOCALHOST`` unless it is set and not empty
    (``SUBNET`` or ``SYSTEM_DEFAULT`` opens the suite to the network; ``ROS_STATIC_PEERS`` adds
    hosts to a ``LOCALHOST`` range).

    Args:
        environ: The environment to start from (default: this process's).

    Returns:
        A copy with the default discovery range.
    """
    env = dict(os.environ if environ is None else environ)
    if not env.get("ROS_AUTOMATIC_DISCOVERY_RANGE"):
        env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = DEFAULT_DISCOVERY_RANGE
    return env


def _package_prefix(package: str = PACKAGE) -> Path:
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        return Path(get_package_prefix(package))
    except PackageNotFoundError as exc:
        raise InputError(
            "package",
            package,
            "a package on AMENT_PREFIX_PATH (build with colcon and source install/setup.bash)",
        ) from exc


def list_executables(package: str = PACKAGE) -> list[str]:
    """Names of the executables installed under ``lib/<package>``."""
    folder = _package_prefix(package) / "lib" / package
    if not folder.is_dir():
        return []
    return sorted(p.name for p in folder.iterdir() if p.is_file() and os.access(p, os.X_OK))


def executable_path(name: str, *, package: str = PACKAGE) -> Path:
    """Resolve an executable of this package the way ``ros2 run`` does (D51).

    Args:
        name: Executable name (e.g. ``bag_replay``): letters, digits and ``_`` only.
        package: Its package: this package (anything else is refused).

    Returns:
        ``<prefix>/lib/<package>/<name>``.

    Raises:
        InputError: Another package, a name that is a path, or a name that is not one of the
            package's executables (a file directly in ``lib/<package>``).
    """
    if package != PACKAGE:
        raise InputError("package", package, f"{PACKAGE} (only its executables run, D51)")
    if not _EXECUTABLE_NAME.fullmatch(str(name)):
        raise InputError(
            f"executable of {package}",
            str(name)[:200],
            "a plain executable name (letters, digits, _; no path), one of "
            + ", ".join(list_executables(package)),
        )
    path = _package_prefix(package) / "lib" / package / name
    if name not in list_executables(package) or not (path.is_file() and os.access(path, os.X_OK)):
        raise InputError(
            f"executable of {package}", name, "one of " + ", ".join(list_executables(package))
        )
    return path


def ros_value(value: Any) -> str:
    """A parameter value as ``-p name:=<value>`` writes it (rcl reads it as YAML).

    Args:
        value: A bool, int, float, string or a list of one of them.

    Returns:
        Its YAML flow form (a string that reads as a number is quoted: ``'4.0'``).
    """
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("\n...").strip()


def node_command(
    executable: str,
    params_file: str | Path | None = None,
    parameters: Mapping[str, Any] | None = None,
    args: Sequence[str] = (),
    *,
    package: str = PACKAGE,
    ros_args: Sequence[str] = (),
) -> list[str]:
    """The command line that runs a node.

    Args:
        executable: The node executable.
        params_file: A ``--params-file``.
        parameters: ``-p name:=value`` overrides (after the file).
        args: Arguments before ``--ros-args``.
        package: The executable's package.
        ros_args: Further ROS arguments (a launch file's ``-r``, ``--params-file``, ``-p``),
            first after ``--ros-args``.

    Returns:
        ``[<prefix>/lib/<package>/<executable>, *args, --ros-args, ...]``.

    Raises:
        InputError: The package or the executable is not installed.
    """
    command = [str(executable_path(executable, package=package)), *args]
    extra: list[str] = list(ros_args)
    if params_file is not None:
        extra += ["--params-file", str(params_file)]
    for key, value in (parameters or {}).items():
        extra += ["-p", f"{key}:={ros_value(value)}"]
    if extra:
        command += ["--ros-args", *extra]
    return command


@dataclass(frozen=True)
class NodeSpec:
    """One node process of a suite.

    Attributes:
        executable: The executable (``exec``).
        name: Label of the process (log prefix, exit messages), unique in a suite.
        params_file: A ``--params-file`` (suites built in code).
        parameters: ``-p`` overrides (suites built in code).
        args: Arguments before ``--ros-args``.
        delay_s: Start time after the suite started, s (a launch file's timers).
        on_exit: ``shutdown``: the node's exit stops the suite; ``ignore``: nothing happens.
        package: The executable's package (``pkg``).
        ros_args: ROS arguments of a launch file (node name, namespace, parameters, remaps).
    """

    executable: str
    name: str
    params_file: Path | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    args: tuple[str, ...] = ()
    delay_s: float = 0.0
    on_exit: str = "shutdown"
    package: str = PACKAGE
    ros_args: tuple[str, ...] = ()

    def command(self) -> list[str]:
        """The process's command line (:func:`node_command`)."""
        return node_command(
            self.executable,
            self.params_file,
            self.parameters,
            self.args,
            package=self.package,
            ros_args=self.ros_args,
        )


class Suite:
    """A set of node processes started and stopped together.

    Args:
        nodes: The nodes in start order.
        stop_timeout_s: How long to wait after SIGINT before SIGTERM, and after SIGTERM before
            SIGKILL, s.
        output: A file the nodes' stdout and stderr (and the start lines) are appended to
            instead of this process's terminal (None: inherited).
    """

    def __init__(
        self,
        nodes: Sequence[NodeSpec],
        stop_timeout_s: float = 10.0,
        output: str | Path | None = None,
    ) -> None:
        self.nodes = list(nodes)
        self.stop_timeout_s = stop_timeout_s
        self.output = None if output is None else Path(output)
        self.processes: dict[str, subprocess.Popen[bytes]] = {}
        self.exit_codes: dict[str, int] = {}
        self._stopping = False

    def start(self) -> None:
        """Start every node at its ``delay_s`` after now (file order among equal delays).

        A node whose start time comes after a node with ``on_exit: shutdown`` has already
        ended, or after :meth:`stop` or a forwarded signal, is not started (a launch cancels
        its timers on shutdown).
        """
        # every command first: a refused executable starts nothing (D51)
        commands = {spec.name: spec.command() for spec in self.nodes}
        env = node_environment()
        began = time.monotonic()
        order = sorted(range(len(self.nodes)), key=lambda i: (self.nodes[i].delay_s, i))
        for spec in (self.nodes[i] for i in order):
            while not self._stopping and time.monotonic() - began < spec.delay_s:
                if self._shutdown_node_ended():
                    return
                time.sleep(min(0.05, max(0.0, spec.delay_s - (time.monotonic() - began))))
            if self._stopping or self._shutdown_node_ended():
                return
            command = commands[spec.name]
            line = f"[launch] starting {spec.name}: {' '.join(command)}"
            if self.output is None:
                print(line, file=sys.stderr)
                self.processes[spec.name] = subprocess.Popen(command, env=env)
                continue
            with self.output.open("ab") as log:
                log.write(line.encode() + b"\n")
                log.flush()
                self.processes[spec.name] = subprocess.Popen(
                    command, stdout=log, stderr=subprocess.STDOUT, env=env
                )

    def _shutdown_node_ended(self) -> bool:
        specs = {spec.name: spec for spec in self.nodes}
        return any(
            specs[name].on_exit == "shutdown" and process.poll() is not None
            for name, process in self.processes.items()
        )

    def stop(self) -> None:
        """Stop every running node: SIGINT, then SIGTERM, then SIGKILL after the timeouts."""
        self._stopping = True
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            running = [p for p in self.processes.values() if p.poll() is None]
            if not running:
                break
            for process in running:
                process.send_signal(sig)
            deadline = time.monotonic() + self.stop_timeout_s
            while time.monotonic() < deadline and any(p.poll() is None for p in running):
                time.sleep(0.05)
        for name, process in self.processes.items():
            self.exit_codes.setdefault(name, process.wait())

    def wait(self) -> int:
        """Wait until a node with ``on_exit: shutdown`` ends, then stop the rest.

        Returns:
            The first non-zero exit code among the nodes (in the order they ended), else 0.
        """
        specs = {spec.name: spec for spec in self.nodes}
        first_failure = 0
        while True:
            ended = [
                (n, p.returncode)
                for n, p in self.processes.items()
                if n not in self.exit_codes and p.poll() is not None
            ]
            for name, code in ended:
                self.exit_codes[name] = code
                print(f"[launch] {name} exited with code {code}", file=sys.stderr)
                if code and not first_failure:
                    first_failure = code
            if any(specs[n].on_exit == "shutdown" for n, _ in ended) or len(self.exit_codes) == len(
                self.processes
            ):
                break
            time.sleep(0.05)
        self.stop()
        for name in self.processes:
            code = self.exit_codes[name]
            if code and not first_failure and code not in (-signal.SIGINT,):
                first_failure = code
        return first_failure

    def run(self) -> int:
        """Start, forward SIGINT/SIGTERM to the nodes, wait, and return the exit code."""

        def forward(signum: int, _frame: object) -> None:
            self._stopping = True  # no further starts
            for process in self.processes.values():
                if process.poll() is None:
                    process.send_signal(signum)

        previous = {sig: signal.signal(sig, forward) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.start()
            return self.wait()
        finally:
            for sig, handler in previous.items():
                signal.signal(sig, handler)
            if any(p.poll() is None for p in self.processes.values()):
                self.stop()
