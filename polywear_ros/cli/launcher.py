"""Executables and suites: what ``ros2 run`` and a minimal ``ros2 launch`` do, without ros2cli.

:func:`executable_path` resolves ``<prefix>/lib/polywear_ros/<name>`` through the ament index
(the ``ros2 run`` contract). :class:`Suite` starts a set of nodes as processes from a suite file
(YAML), forwards SIGINT/SIGTERM to them, and stops all of them when one exits; its exit code is
the first non-zero exit code of a node (0 when every node ended cleanly).

Suite file (paths relative to the suite file)::

    nodes:
      - executable: bag_record          # required: an executable of polywear_ros
        name: recorder                  # optional, for the log prefix
        params_file: ../config/bag_record.yaml   # optional
        parameters: {output: out/bag}   # optional -p overrides
        args: []                        # optional extra arguments
        delay_s: 0.0                    # optional start delay after the previous node
        on_exit: shutdown               # shutdown (default): stop the suite; ignore: keep going
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

from polywear_ros.core.errors import ConfigError, InputError

__all__ = ["NodeSpec", "Suite", "executable_path", "list_executables", "load_suite"]

PACKAGE = "polywear_ros"


def _package_prefix() -> Path:
    from ament_index_python.packages import PackageNotFoundError, get_package_prefix

    try:
        return Path(get_package_prefix(PACKAGE))
    except PackageNotFoundError as exc:
        raise InputError(
            "package",
            PACKAGE,
            "a package on AMENT_PREFIX_PATH (build with colcon and source install/setup.bash)",
        ) from exc


def list_executables() -> list[str]:
    """Names of the executables installed under ``lib/polywear_ros``."""
    folder = _package_prefix() / "lib" / PACKAGE
    return sorted(p.name for p in folder.iterdir() if p.is_file() and os.access(p, os.X_OK))


def executable_path(name: str) -> Path:
    """Resolve an executable of the package the way ``ros2 run`` does.

    Args:
        name: Executable name (e.g. ``bag_replay``).

    Returns:
        ``<prefix>/lib/polywear_ros/<name>``.

    Raises:
        InputError: The package is not on the ament index or has no such executable.
    """
    path = _package_prefix() / "lib" / PACKAGE / name
    if not (path.is_file() and os.access(path, os.X_OK)):
        raise InputError("executable", name, "one of " + ", ".join(list_executables()))
    return path


def _ros_value(value: Any) -> str:
    # -p values are parsed as YAML by rcl; yaml.safe_dump of a scalar or list gives that form.
    return yaml.safe_dump(value, default_flow_style=True).strip().removesuffix("\n...").strip()


def node_command(
    executable: str,
    params_file: str | Path | None = None,
    parameters: Mapping[str, Any] | None = None,
    args: Sequence[str] = (),
) -> list[str]:
    """The command line that runs a node with its parameter file and ``-p`` overrides."""
    command = [str(executable_path(executable)), *args]
    ros_args: list[str] = []
    if params_file is not None:
        ros_args += ["--params-file", str(params_file)]
    for key, value in (parameters or {}).items():
        ros_args += ["-p", f"{key}:={_ros_value(value)}"]
    if ros_args:
        command += ["--ros-args", *ros_args]
    return command


@dataclass(frozen=True)
class NodeSpec:
    """One node of a suite (see the module docstring for the fields)."""

    executable: str
    name: str
    params_file: Path | None = None
    parameters: dict[str, Any] = field(default_factory=dict)
    args: tuple[str, ...] = ()
    delay_s: float = 0.0
    on_exit: str = "shutdown"


def load_suite(path: str | Path) -> list[NodeSpec]:
    """Read a suite file.

    Args:
        path: The suite YAML.

    Returns:
        The nodes in start order.

    Raises:
        ConfigError: A missing file, bad YAML, or a node entry with a wrong field.
    """
    path = Path(path)
    source = str(path)
    try:
        document = yaml.safe_load(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ConfigError(source, "<file>", str(path), f"a readable file ({exc.strerror})") from exc
    except yaml.YAMLError as exc:
        raise ConfigError(source, "<file>", "unparsable YAML", f"valid YAML ({exc})") from exc
    if (
        not isinstance(document, dict)
        or not isinstance(document.get("nodes"), list)
        or not (document["nodes"])
    ):
        raise ConfigError(
            source,
            "nodes",
            None if not isinstance(document, dict) else document.get("nodes"),
            "a non-empty list of node entries",
        )
    specs = []
    for index, entry in enumerate(document["nodes"]):
        where = f"nodes[{index}]"
        if not isinstance(entry, dict) or not isinstance(entry.get("executable"), str):
            raise ConfigError(source, f"{where}.executable", entry, "an executable name")
        unknown = set(entry) - {
            "executable",
            "name",
            "params_file",
            "parameters",
            "args",
            "delay_s",
            "on_exit",
        }
        if unknown:
            raise ConfigError(
                source,
                f"{where}.{sorted(unknown)[0]}",
                entry[sorted(unknown)[0]],
                "one of executable, name, params_file, parameters, args, delay_s, on_exit",
            )
        params_file = entry.get("params_file")
        if params_file is not None:
            params_file = (path.parent / params_file).resolve()
            if not params_file.is_file():
                raise ConfigError(
                    source, f"{where}.params_file", str(params_file), "an existing parameter file"
                )
        on_exit = entry.get("on_exit", "shutdown")
        if on_exit not in ("shutdown", "ignore"):
            raise ConfigError(source, f"{where}.on_exit", on_exit, "'shutdown' or 'ignore'")
        parameters = entry.get("parameters") or {}
        if not isinstance(parameters, dict):
            raise ConfigError(source, f"{where}.parameters", parameters, "a mapping")
        delay = entry.get("delay_s", 0.0)
        if isinstance(delay, bool) or not isinstance(delay, int | float) or delay < 0:
            raise ConfigError(source, f"{where}.delay_s", delay, "a number >= 0")
        specs.append(
            NodeSpec(
                executable=entry["executable"],
                name=str(entry.get("name", entry["executable"])),
                params_file=params_file,
                parameters=dict(parameters),
                args=tuple(str(a) for a in entry.get("args") or ()),
                delay_s=float(delay),
                on_exit=on_exit,
            )
        )
    return specs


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
        """Start every node (in order, with its delay)."""
        for spec in self.nodes:
            if spec.delay_s:
                time.sleep(spec.delay_s)
            command = node_command(spec.executable, spec.params_file, spec.parameters, spec.args)
            line = f"[launch] starting {spec.name}: {' '.join(command)}"
            if self.output is None:
                print(line, file=sys.stderr)
                self.processes[spec.name] = subprocess.Popen(command)
                continue
            with self.output.open("ab") as log:
                log.write(line.encode() + b"\n")
                log.flush()
                self.processes[spec.name] = subprocess.Popen(
                    command, stdout=log, stderr=subprocess.STDOUT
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
