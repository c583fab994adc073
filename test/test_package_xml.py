"""package.xml declares the rosdep key of every package the code imports, and nothing else.

Each top-level module imported by polywear_ros/ (exec_depend) and by test/ (test_depend) is
mapped to its rosdep key through ROSDEP_KEYS; a module missing from the table, an import whose
key is not declared, and a declared key that nothing imports all fail. A module without a
rosdep key must be imported only inside the functions that use it (so that no node executable
fails to load without it). Standard-library modules (sys.stdlib_module_names) and the project's
own modules are left out. The keys were read in rosdistro's rosdep/python.yaml (python3-*) and
are the package names for ROS 2 packages (docs/decisions.md D29).
"""

from __future__ import annotations

import ast
import re
import sys
import xml.etree.ElementTree as ET
from collections.abc import Iterable, Mapping
from pathlib import Path

import pytest
from conftest import ROOT

#: Top-level module -> rosdep key; None where no key exists (the module must be imported lazily).
ROSDEP_KEYS: dict[str, str | None] = {
    # ROS 2 packages: the rosdep key is the package name.
    "ament_index_python": "ament_index_python",
    "builtin_interfaces": "builtin_interfaces",
    "diagnostic_msgs": "diagnostic_msgs",
    "geometry_msgs": "geometry_msgs",
    "polywear_msgs": "polywear_msgs",  # msg/, the other package of this repository
    "rcl_interfaces": "rcl_interfaces",
    "rclpy": "rclpy",
    "rosgraph_msgs": "rosgraph_msgs",
    "sensor_msgs": "sensor_msgs",  # JointState of the axle encoders (monitor, oor_estimator)
    "std_msgs": "std_msgs",
    # Python packages: the keys of rosdistro rosdep/python.yaml.
    "matplotlib": "python3-matplotlib",
    "numba": "python3-numba",
    "numpy": "python3-numpy",
    "rosbags": "python3-rosbags-pip",  # no Debian package: rosdep installs it with pip
    "scipy": "python3-scipy",
    "tqdm": "python3-tqdm",
    "yaml": "python3-yaml",  # PyYAML
    # the condition store (io/store, D33): Debian's python3-sqlalchemy / python3-alembic; the
    # PostgreSQL driver psycopg is loaded by SQLAlchemy for a postgresql:// URL, not imported
    # here (Debian python3-psycopg; install it for a fleet store)
    "sqlalchemy": "python3-sqlalchemy",
    "alembic": "python3-alembic",
    "hypothesis": "python3-hypothesis",
    "psutil": "python3-psutil",
    "pytest": "python3-pytest",
    # No rosdep key in rosdep/python.yaml: the Dask path of polywear effects (pip install
    # dask distributed; --serial runs without) and the independent bag readers of the tests.
    "dask": None,
    "distributed": None,
    "mcap": None,
    "mcap_ros2": None,
    # the fleet report's browser test drives Debian's chromium through Playwright (pip)
    "playwright": None,
}
#: The project's own top-level modules (the package, and the helper modules of test/).
OWN_MODULES = {"polywear_ros", *(p.stem for p in (ROOT / "test").glob("*.py"))}


def imported_modules(files: Iterable[Path]) -> dict[str, bool]:
    """Top-level modules imported by the files -> whether any import runs at module load.

    An import inside a function body or under ``if TYPE_CHECKING:`` does not run at load.
    Relative imports, the standard library and :data:`OWN_MODULES` are left out.
    """
    found: dict[str, bool] = {}

    def visit(nodes: list[ast.stmt], at_load: bool) -> None:
        for node in nodes:
            names: list[str] = []
            if isinstance(node, ast.Import):
                names = [alias.name for alias in node.names]
            elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
                names = [node.module]
            for name in names:
                top = name.split(".")[0]
                if top not in sys.stdlib_module_names and top not in OWN_MODULES:
                    found[top] = found.get(top, False) or at_load
            if isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef):
                visit(node.body, False)
            elif isinstance(node, ast.If) and "TYPE_CHECKING" in ast.unparse(node.test):
                visit(node.body, False)
                visit(node.orelse, at_load)
            else:
                for field in ("body", "orelse", "finalbody", "handlers"):
                    children = getattr(node, field, None)
                    if isinstance(children, list):
                        visit([c for c in children if isinstance(c, ast.stmt)], at_load)
                for handler in getattr(node, "handlers", []):
                    visit(handler.body, at_load)

    for path in files:
        visit(ast.parse(path.read_text(encoding="utf-8"), str(path)).body, True)
    return found


def dependency_problems(
    imports: Mapping[str, bool], declared: set[str], table: Mapping[str, str | None]
) -> list[str]:
    """What is wrong between the imports and the declared keys (empty: nothing)."""
    problems = []
    needed: set[str] = set()
    for module, at_load in sorted(imports.items()):
        if module not in table:
            problems.append(f"{module}: imported, not in the module -> rosdep key table")
            continue
        key = table[module]
        if key is None:
            if at_load:
                problems.append(f"{module}: has no rosdep key but is imported at module load")
            continue
        needed.add(key)
        if key not in declared:
            problems.append(f"{module}: imported, its key {key} is not declared")
    problems += [f"{key}: declared, imported by nothing" for key in sorted(declared - needed)]
    return problems


def _declared(path: Path, *tags: str) -> set[str]:
    root = ET.parse(path).getroot()
    return {e.text.strip() for tag in tags for e in root.iter(tag) if e.text}


def _python_files(folder: str) -> list[Path]:
    return sorted((ROOT / folder).rglob("*.py"))


def test_exec_depends_are_the_keys_of_the_package_imports() -> None:
    imports = imported_modules(_python_files("polywear_ros"))
    declared = _declared(ROOT / "package.xml", "exec_depend", "depend")
    assert dependency_problems(imports, declared, ROSDEP_KEYS) == []
    # The node executables load rosbags and numba (issue 14: they failed without them).
    assert {"rosbags", "numba", "rcl_interfaces", "ament_index_python"} <= set(imports)


def test_test_depends_are_the_keys_of_the_test_only_imports() -> None:
    package = imported_modules(_python_files("polywear_ros"))
    tests = imported_modules(_python_files("test"))
    test_only = {m: False for m in tests if m not in package}  # tests may load them eagerly
    declared = _declared(ROOT / "package.xml", "test_depend")
    assert dependency_problems(test_only, declared, ROSDEP_KEYS) == []


def test_the_check_fails_on_an_undeclared_import_and_an_unused_key() -> None:
    imports = {"numpy": True, "numba": True, "dask": True, "mystery": False}
    problems = dependency_problems(imports, {"python3-numpy", "python3-scipy"}, ROSDEP_KEYS)
    assert problems == [
        "dask: has no rosdep key but is imported at module load",
        "mystery: imported, not in the module -> rosdep key table",
        "numba: imported, its key python3-numba is not declared",
        "python3-scipy: declared, imported by nothing",
    ]


def test_lazy_and_type_checking_imports_do_not_run_at_load(tmp_path: Path) -> None:
    source = tmp_path / "m.py"
    source.write_text(
        "from typing import TYPE_CHECKING\nimport numpy\nif TYPE_CHECKING:\n    import dask\n"
        "def f():\n    import distributed\ntry:\n    import scipy\nexcept ImportError:\n"
        "    import yaml\nfrom . import sibling\n"
    )
    assert imported_modules([source]) == {
        "numpy": True,
        "dask": False,
        "distributed": False,
        "scipy": True,
        "yaml": True,
    }


def test_the_interfaces_package_depends_on_the_packages_its_messages_use() -> None:
    used = {
        m.group(1)
        for path in (ROOT / "msg").glob("*.msg")
        for m in re.finditer(r"^([a-z_]+)/[A-Z]\w*", path.read_text(), flags=re.MULTILINE)
    }
    declared = _declared(ROOT / "msg" / "package.xml", "depend", "build_depend")
    assert used <= declared, used - declared
    assert "rosidl_default_generators" in _declared(
        ROOT / "msg" / "package.xml", "buildtool_depend"
    )


@pytest.mark.parametrize("package_xml", ["package.xml", "msg/package.xml"])
def test_the_license_file_is_the_license_package_xml_names(package_xml: str) -> None:
    license_tag = ET.parse(ROOT / package_xml).getroot().findtext("license")
    text = (ROOT / "LICENSE").read_text(encoding="utf-8")
    assert license_tag == "Apache-2.0"
    assert "Apache License" in text.splitlines()[0] + text.splitlines()[1]
    assert "Version 2.0, January 2004" in text
    assert "END OF TERMS AND CONDITIONS" in text  # the whole text, not a stub
