"""Shared fixtures: an isolated ROS 2 graph per test session, and the ROS availability check.

Tests that need the built interfaces and rclpy use the ``ros`` fixture. Outside ``make test``
(e.g. a plain venv without the colcon build) they are skipped with the reason; under
``make test`` and in CI (POLYWEAR_REQUIRE_ROS=1) a missing ROS is a failure, never a skip.
"""

from __future__ import annotations

import os
import subprocess
import sys
import time
from collections.abc import Iterator, Sequence
from pathlib import Path

import pytest
from hypothesis import settings

ROOT = Path(__file__).resolve().parents[1]

# Property tests are derandomized so that CI and every developer see the same examples; set
# HYPOTHESIS_PROFILE=explore to search with fresh random examples.
settings.register_profile("polywear", derandomize=True, deadline=None, print_blob=True)
settings.register_profile("explore", deadline=None, print_blob=True)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "polywear"))


def _ros_available() -> str | None:
    try:
        import polywear_msgs.msg  # noqa: F401
        import rclpy  # noqa: F401
        from ament_index_python.packages import get_package_prefix

        get_package_prefix("polywear_ros")
    except Exception as exc:
        return f"{type(exc).__name__}: {exc}"
    return None


# first: xdist's worker hook copies the groups into the node ids when it runs (its own
# pytest_collection_modifyitems), so markers added after it are never seen
@pytest.hookimpl(tryfirst=True)
def pytest_collection_modifyitems(config: pytest.Config, items: list[pytest.Item]) -> None:
    """Skip the slow tests by default, and group the tests for parallel runs (pytest-xdist).

    Slow: the tests marked ``slow`` run only with POLYWEAR_SLOW=1 (the fast default of make
    test). They are the seed-scale studies and the full-length versions of tests whose short
    version runs by default; their results are also produced by a CLI run or a benchmark.

    Groups (``-n 2 --dist loadgroup`` in make test): every test that starts a ROS 2 graph (it
    uses the ``ros_env`` fixture) is in one group, so those run one after another on one
    worker, as without xdist: their node processes never share a domain or compete with a
    second graph, and their timing checks see the load they were written for. Every other
    test is grouped by module, so a module's fixtures are built once.
    """
    slow = os.environ.get("POLYWEAR_SLOW") != "1"
    skip = pytest.mark.skip(reason="slow (full-length) version: run with POLYWEAR_SLOW=1")
    for item in items:
        if slow and "slow" in item.keywords:
            item.add_marker(skip)
        group = (
            "ros-graph" if "ros_env" in getattr(item, "fixturenames", ()) else item.module.__name__
        )
        item.add_marker(pytest.mark.xdist_group(group))


@pytest.fixture(scope="session")
def ros_env() -> dict[str, str]:
    """Environment for node processes: an isolated domain on localhost only."""
    problem = _ros_available()
    if problem is not None:
        if os.environ.get("POLYWEAR_REQUIRE_ROS") == "1":
            pytest.fail(f"ROS 2 interfaces are required here but not usable: {problem}")
        pytest.skip(f"ROS 2 interfaces not built (run make test): {problem}")
    env = dict(os.environ)
    # A domain of its own per test session (pid-derived), localhost discovery only.
    env["ROS_DOMAIN_ID"] = str(100 + os.getpid() % 100)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PYTHONUNBUFFERED"] = "1"
    os.environ["ROS_DOMAIN_ID"] = env["ROS_DOMAIN_ID"]
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    return env


def polywear(
    args: Sequence[str], env: dict[str, str] | None = None, timeout: float = 120.0, **kwargs: object
) -> subprocess.CompletedProcess[str]:
    """Run the polywear CLI as a user would (a separate process)."""
    return subprocess.run(
        [sys.executable, "-m", "polywear_ros.cli.main", *args],
        capture_output=True,
        text=True,
        env=env,
        timeout=timeout,
        check=False,
        **kwargs,
    )  # type: ignore[call-overload]


def start_polywear(args: Sequence[str], env: dict[str, str], log: Path) -> subprocess.Popen[bytes]:
    """Start the polywear CLI in the background, output to a log file."""
    handle = log.open("wb")
    return subprocess.Popen(
        [sys.executable, "-m", "polywear_ros.cli.main", *args],
        env=env,
        stdout=handle,
        stderr=subprocess.STDOUT,
    )


def wait_for_text(path: Path, text: str, timeout: float = 30.0) -> None:
    """Wait until a log file contains a text (e.g. a node's subscription line)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if path.exists() and text in path.read_text(errors="replace"):
            return
        time.sleep(0.05)
    content = path.read_text(errors="replace") if path.exists() else "<no log>"
    raise AssertionError(f"{text!r} not in {path} after {timeout} s:\n{content}")


@pytest.fixture
def tmp_out(tmp_path: Path) -> Iterator[Path]:
    """A temporary folder (alias kept short for the integration tests)."""
    return tmp_path
