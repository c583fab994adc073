"""One version source: package.xml; setup.py, the interface package and __version__ follow it."""

import xml.etree.ElementTree as ET
from pathlib import Path

import polywear_ros

ROOT = Path(__file__).resolve().parents[1]


def _manifest_version(path: Path) -> str:
    version = ET.parse(path).getroot().findtext("version")
    assert version, f"{path} has no <version>"
    return version


def test_installed_version_is_the_manifest_version():
    assert polywear_ros.__version__ == _manifest_version(ROOT / "package.xml")


def test_interface_package_has_the_same_version():
    assert _manifest_version(ROOT / "msg" / "package.xml") == _manifest_version(
        ROOT / "package.xml"
    )


def test_setup_py_has_no_version_literal():
    # The version must come from package.xml, not be written again in setup.py.
    setup_text = (ROOT / "setup.py").read_text("utf-8")
    assert "version=VERSION" in setup_text
    assert _manifest_version(ROOT / "package.xml") not in setup_text


def test_changelog_has_the_released_version():
    changelog = (ROOT / "CHANGELOG.md").read_text("utf-8")
    assert f"## [{_manifest_version(ROOT / 'package.xml')}]" in changelog
