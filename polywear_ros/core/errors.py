"""Exception classes of polywear_ros.

Every error a user can cause by bad input derives from :class:`PolywearError`, so the CLI can turn
it into a one-line message and exit code 2 instead of a traceback. Messages name the input, the
value that was given and what was expected.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

__all__ = [
    "BagError",
    "ConfigError",
    "InputError",
    "MessageTypeError",
    "ModelError",
    "PolywearError",
    "StoreError",
    "SweepError",
]


class PolywearError(Exception):
    """Base class of all errors raised on purpose by polywear_ros."""


class InputError(PolywearError, ValueError):
    """A value given to the library is outside what it accepts.

    Args:
        input_name: Name of the argument, field, column or parameter (e.g. ``"normal_force_n"``).
        value: The value that was given (shown with ``repr``, arrays summarised by the caller;
            at most :data:`~polywear_ros.core.bounds.MAX_VALUE_CHARS` characters of it are
            quoted, so a huge or self-referencing value cannot stall the message).
        expected: What was expected, in words (e.g. ``"a finite number >= 0"``).
    """

    def __init__(self, input_name: str, value: Any, expected: str) -> None:
        self.input_name = input_name
        self.value = value
        self.expected = expected
        # bounds imports this module: the quoting function is looked up when an error is made
        from polywear_ros.core.bounds import quote  # noqa: PLC0415 - bounds imports errors

        super().__init__(f"{input_name}: got {quote(value)}, expected {expected}")


class ConfigError(InputError):
    """A configuration file or ROS parameter is missing, malformed or out of range.

    Args:
        source: The file (or ``"<ros parameters>"``) the value came from.
        parameter: The parameter name (dotted for nested keys).
        value: The offending value.
        expected: The allowed range or type, in words.
    """

    def __init__(self, source: str, parameter: str, value: Any, expected: str) -> None:
        from polywear_ros.core.bounds import quote  # noqa: PLC0415 - bounds imports errors

        self.source = source
        self.parameter = parameter
        # a parameter name read from a file is as untrusted as its value: quoted with the bound
        super().__init__(f"{source}: parameter {quote(parameter)}", value, expected)


class BagError(PolywearError):
    """A rosbag2 bag cannot be opened, read or written (missing, truncated, not a bag)."""


class MessageTypeError(BagError):
    """A message type is unknown to the project's type store."""


class StoreError(PolywearError):
    """The condition store cannot be reached, opened, migrated or written (io/store)."""


class ModelError(PolywearError):
    """A physical model cannot produce a result (e.g. no static equilibrium)."""


class SweepError(PolywearError):
    """A parameter sweep could not finish: one of its tasks raised, or no cluster could be used.

    Args:
        message: What failed; for a task, its index, parameters, seed and the original error
            (which is also chained as ``__cause__``).
        index: Index of the task that raised (None when the cluster itself failed).
        parameters: Parameters of that task (None when the cluster itself failed).
    """

    def __init__(
        self, message: str, index: int | None = None, parameters: Mapping[str, Any] | None = None
    ) -> None:
        self.index = index
        self.parameters = dict(parameters) if parameters is not None else None
        super().__init__(message)
