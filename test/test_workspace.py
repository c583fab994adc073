"""The two packages build from a standard ``ws/src`` clone with exactly the README's commands.

The README's "same workspace here" block (between its ``workspace-here`` markers) runs in a
fresh bash, in a temporary folder, with ``<repository>`` replaced by this repository (its
committed HEAD: a clone) and without this checkout's own build on any path. The clone's
``.venv`` is linked to this one first (the set-up ``make venv`` then only checks). Afterwards
the workspace's install must be the one Python, the ament index and the executables come from.
rosdep cannot run here (no rosdistro index to fetch); the keys it would install are checked
against the imports by test/test_package_xml.py (docs/decisions.md D29).
"""

from __future__ import annotations

import os
import re
import signal
import subprocess
from pathlib import Path

import pytest
from conftest import ROOT

README = ROOT / "README.md"
# Variables that point into this checkout's install or venv; the block sets them up itself.
_ENVIRONMENT = (
    "AMENT_PREFIX_PATH",
    "CMAKE_PREFIX_PATH",
    "COLCON_PREFIX_PATH",
    "PYTHONPATH",
    "LD_LIBRARY_PATH",
    "VIRTUAL_ENV",
    "NUMBA_CACHE_DIR",
    # ros_wheels_bootstrapper re-executes Python with LD_LIBRARY_PATH set unless this is set.
    "_ROS_WHEELS_BOOTSTRAP_COMPLETE",
)


def readme_workspace_block() -> list[str]:
    """The command lines of the README's workspace-here block (comments stripped)."""
    text = README.read_text(encoding="utf-8")
    match = re.search(
        r"<!-- workspace-here -->\s*```bash\n(.*?)```\s*<!-- /workspace-here -->", text, re.S
    )
    assert match, "README: no workspace-here block"
    return [line.split("  #")[0].rstrip() for line in match.group(1).splitlines() if line.strip()]


# 92-122 s here (the interface package's rosidl build dominates; 2 cores, load 5-6): over the
# ~90 s a test of the default run may take, and a colcon build on both cores would load the
# ROS-graph tests' timing. Run it with POLYWEAR_SLOW=1.
@pytest.mark.slow
def test_the_readme_block_builds_a_workspace_of_both_packages(tmp_path: Path) -> None:
    lines = readme_workspace_block()
    assert any(line.startswith("colcon build") for line in lines)
    assert lines[1] == "git clone <repository> src/polywear_ros"
    env = {k: v for k, v in os.environ.items() if k not in _ENVIRONMENT}
    # The one node started (bag_replay, which exits on the missing bag) stays off every graph
    # of the other tests: a domain of its own, localhost only. No ros_env fixture: the build
    # is this test's own, so the test need not wait in the ROS-graph group.
    env["ROS_DOMAIN_ID"] = str(200 + os.getpid() % 30)
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["PATH"] = os.pathsep.join(
        p for p in env["PATH"].split(os.pathsep) if not p.startswith(str(ROOT))
    )
    venv = (ROOT / ".venv").resolve()
    script = []
    for line in lines:
        script.append(line.replace("<repository>", str(ROOT)))
        if line.startswith("git clone"):
            script.append(f"ln -s {venv} src/polywear_ros/.venv")
    checks = [
        (
            "python -c 'import polywear_ros, polywear_msgs.msg; "
            "print(polywear_ros.__file__); print(polywear_msgs.msg.__file__)'"
        ),
        (
            "python -c 'from ament_index_python.packages import get_package_share_directory"
            ' as g; print(g("polywear_ros"))\''
        ),
        "python -m polywear_ros.cli.main launch --show-args polywear_ros demo.launch.yaml",
        (
            "python -m polywear_ros.cli.main run bag_replay --ros-args -p bag_path:=missing_bag"
            " || echo exit=$?"
        ),
    ]
    # A session of its own, so that a hung line is stopped with everything it started.
    process = subprocess.Popen(
        ["bash", "-eo", "pipefail", "-c", "\n".join([*script, *checks])],
        cwd=tmp_path,
        env=env,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    try:
        stdout, stderr = process.communicate(timeout=480)
    except subprocess.TimeoutExpired:
        os.killpg(process.pid, signal.SIGKILL)
        stdout, stderr = process.communicate()
    done = subprocess.CompletedProcess(process.args, process.returncode, stdout, stderr)
    assert done.returncode == 0, done.stdout[-3000:] + done.stderr[-3000:]
    ws = (tmp_path / "ws").resolve()
    out = done.stdout.splitlines()
    install = ws / "install"
    python_file, msg_file, share = (Path(x).resolve() for x in _after_build(out)[:3])
    assert python_file.is_relative_to(install / "polywear_ros"), python_file
    assert msg_file.is_relative_to(install / "polywear_msgs"), msg_file
    assert share == install / "polywear_ros" / "share" / "polywear_ros"
    assert (share / "launch" / "demo.launch.yaml").is_file()
    assert "bag (default" in done.stdout
    # The executable loads (rosbags, numba, ...) and fails on the missing bag with exit 2.
    assert "exit=2" in done.stdout
    assert "missing_bag" in done.stderr


def _after_build(lines: list[str]) -> list[str]:
    paths = [line for line in lines if line.startswith("/")]
    return paths[-3:]


@pytest.mark.parametrize("word", ["colcon build", "source install/setup.bash", "git clone"])
def test_the_full_install_block_uses_the_same_build_and_rosdep(word: str) -> None:
    text = README.read_text(encoding="utf-8")
    assert (
        "rosdep install --from-paths src/polywear_ros src/polywear_ros/msg --ignore-src -y" in text
    )
    assert "ros2 launch polywear_ros demo.launch.yaml" in text
    full, here = text.split("<!-- workspace-here -->")[0], readme_workspace_block()
    build = next(line for line in here if line.startswith(word))
    assert build in full
