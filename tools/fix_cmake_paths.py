#!/usr/bin/env python3
"""Rewrite the ROS 2 wheels' CMake export files to this venv's Python and numpy include dirs.

The ros-jazzy-* wheels on PyPI are built in a manylinux container whose Python lives under
/opt/python/cpXY-cpXY; their rosidl_generator_py CMake exports name those include directories,
which do not exist here, and CMake then refuses to configure an interface package. This script
replaces them, inside <venv>/share/*/cmake only, by the venv's own include directories. It is
idempotent and writes nothing outside the venv.

Usage: python tools/fix_cmake_paths.py <venv>
"""

from __future__ import annotations

import re
import sys
import sysconfig
from pathlib import Path

import numpy as np

NUMPY_INCLUDE = re.compile(
    r"/opt/python/cp\d+-cp\d+t?/lib/python3\.\d+t?/site-packages/numpy/_core/include"
)
PYTHON_INCLUDE = re.compile(r"/opt/python/cp\d+-cp\d+t?/include/python3\.\d+t?")


def main(argv: list[str]) -> int:
    """Rewrite the paths and print how many files changed."""
    if len(argv) != 2:
        print("usage: fix_cmake_paths.py <venv>", file=sys.stderr)
        return 2
    share = Path(argv[1]) / "share"
    python_include = sysconfig.get_paths()["include"]
    numpy_include = np.get_include()
    changed = 0
    for path in sorted(share.glob("*/cmake/*.cmake")):
        text = path.read_text(encoding="utf-8")
        new = NUMPY_INCLUDE.sub(numpy_include, text)
        new = PYTHON_INCLUDE.sub(python_include, new)
        if new != text:
            path.write_text(new, encoding="utf-8")
            changed += 1
    print(f"fix_cmake_paths: rewrote {changed} CMake file(s) under {share}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
