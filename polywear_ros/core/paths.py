"""Where the package's own files are: the source tree and the installed share folder.

Config, launch and data files live in the repository (``config/``, ``launch/``, ``data/``) and
are installed to ``share/polywear_ros`` by colcon. Code that needs them asks here, so that no
module counts ``Path(__file__).parents`` itself (a moved module would point elsewhere).
"""

from __future__ import annotations

from pathlib import Path

from polywear_ros.core.errors import ConfigError

__all__ = ["REPO_ROOT", "resolve_share_file", "share_dir"]

PACKAGE = "polywear_ros"

REPO_ROOT = Path(__file__).resolve().parents[2]
"""The source tree's root (the folder holding ``config/``, ``launch/``, ``msg/``)."""


def share_dir() -> Path:
    """The installed package share folder, else the source tree.

    Returns:
        ``share/polywear_ros`` of the ament index when the package is installed (ROS 2 on the
        path), otherwise :data:`REPO_ROOT`.
    """
    try:
        from ament_index_python.packages import get_package_share_directory  # noqa: PLC0415

        return Path(get_package_share_directory(PACKAGE))
    except (ImportError, LookupError, ValueError):
        return REPO_ROOT


def resolve_share_file(value: str | Path, *, section: str, key: str, expected: str) -> Path:
    """An existing file given absolute, relative to the working directory or to the share folder.

    Args:
        value: The path as configured.
        section: Configuration section named in the error (e.g. a node's name).
        key: Parameter named in the error.
        expected: What the parameter should be, for the error message.

    Returns:
        The resolved existing file.

    Raises:
        ConfigError: No candidate exists.
    """
    path = Path(value).expanduser()
    candidates = [path]
    if not path.is_absolute():
        candidates += [share_dir() / path, REPO_ROOT / path]
    for candidate in candidates:
        if candidate.is_file():
            return candidate.resolve()
    raise ConfigError(section, key, value, expected)
