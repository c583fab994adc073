"""Shared set-up of the fuzz targets (test/test_fuzz_*.py, docs/decisions.md D49).

A fuzz target is a hypothesis property over a library call that takes untrusted input: every
example must either succeed or raise one of the project's errors
(:class:`~polywear_ros.core.errors.PolywearError`); any other exception is a crash, and an
example that runs longer than :data:`HANG_S` is a hang (:class:`Hang`, raised by a timer
signal). ``make test`` runs each target with its small default number of examples
(derandomized, so every run sees the same cases); ``make fuzz`` sets POLYWEAR_FUZZ_EXAMPLES
(and fresh random examples with HYPOTHESIS_PROFILE=explore) to run them longer.
"""

from __future__ import annotations

import os
import signal
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TypeVar

import pytest
from hypothesis import HealthCheck, settings

from polywear_ros.core.errors import PolywearError

__all__ = [
    "HANG_S",
    "Hang",
    "fuzz_settings",
    "no_hang",
    "outcome",
    "private_domain",
    "require_ros",
]

T = TypeVar("T")

HANG_S = float(os.environ.get("POLYWEAR_FUZZ_HANG_S", "30"))
"""Longest run of one example before it counts as a hang, s (generous: the tests share 2 cores
with other jobs; a real hang, like the YAML bomb's 40+ s, is far beyond any honest example)."""


class Hang(Exception):  # noqa: N818 - what it reports
    """An example ran longer than :data:`HANG_S`."""


def fuzz_settings(default_examples: int) -> settings:
    """Hypothesis settings of a fuzz target: ``default_examples`` in ``make test``.

    Args:
        default_examples: Examples of the bounded run (make test).

    Returns:
        The settings (POLYWEAR_FUZZ_EXAMPLES overrides the number of examples).
    """
    examples = int(os.environ.get("POLYWEAR_FUZZ_EXAMPLES", "0")) or default_examples
    return settings(
        max_examples=examples,
        deadline=None,
        suppress_health_check=[
            HealthCheck.too_slow,
            HealthCheck.data_too_large,
            HealthCheck.function_scoped_fixture,
            HealthCheck.filter_too_much,
        ],
    )


@contextmanager
def no_hang(seconds: float = HANG_S) -> Iterator[None]:
    """Raise :class:`Hang` in the block after ``seconds`` (SIGALRM timer; main thread only)."""

    def _alarm(_signum: int, _frame: object) -> None:
        raise Hang(f"an example ran longer than {seconds:g} s")

    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, seconds)
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0.0)
        signal.signal(signal.SIGALRM, previous)


def outcome(call: Callable[[], T]) -> tuple[T | None, PolywearError | None]:
    """Run one example: ``(result, None)``, or ``(None, error)`` for a project error.

    Any other exception (a crash) and :class:`Hang` propagate and fail the example.
    """
    with no_hang():
        try:
            return call(), None
        except PolywearError as exc:
            error = exc
    if "\n" in str(error):  # the one-line promise
        raise AssertionError(f"a project error of more than one line: {error}")
    return None, error


def require_ros() -> None:
    """Skip (or, under ``make test``, fail) without the built interfaces and rclpy.

    What the ``ros_env`` fixture checks, without its name: a test using ``ros_env`` joins the
    serial group of the ROS-graph tests (conftest), and these tests start no graph (their
    in-process contexts use :func:`private_domain`).
    """
    from conftest import _ros_available

    problem = _ros_available()
    if problem is not None:
        if os.environ.get("POLYWEAR_REQUIRE_ROS") == "1":
            pytest.fail(f"ROS 2 interfaces are required here but not usable: {problem}")
        pytest.skip(f"ROS 2 interfaces not built (run make test): {problem}")


def private_domain() -> int:
    """A DDS domain of this process for in-process contexts (``rclpy.init(domain_id=...)``)."""
    return 150 + os.getpid() % 80
