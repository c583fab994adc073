"""setuptools build of the polywear_ros ament_python package.

Console scripts install into lib/polywear_ros (setup.cfg), the layout `ros2 run` expects.
"""

import xml.etree.ElementTree as ET
from pathlib import Path

from setuptools import find_packages, setup

PACKAGE = "polywear_ros"
# The one version source is package.xml (what ROS 2 tools read); msg/package.xml must agree
# (test/test_version.py).
VERSION = ET.parse(Path(__file__).parent / "package.xml").getroot().findtext("version")

# One executable per node of docs/architecture.md 5.1 that exists, plus the `polywear` command.
NODES = {
    "bag_replay": "polywear_ros.nodes.bag_replay:main",
    "bag_record": "polywear_ros.nodes.bag_record:main",
    "contact_wear": "polywear_ros.nodes.contact_wear:main",
    "monitor": "polywear_ros.nodes.monitor:main",
    "oor_estimator": "polywear_ros.nodes.oor_estimator:main",
    "track_excitation": "polywear_ros.nodes.track_excitation:main",
    "vehicle_dynamics": "polywear_ros.nodes.vehicle_dynamics:main",
}


def _share_files(folder: str, pattern: str = "*.yaml") -> list[str]:
    return sorted(str(p) for p in Path(folder).glob(pattern) if p.is_file())


setup(
    name=PACKAGE,
    version=VERSION,
    packages=find_packages(include=[PACKAGE, f"{PACKAGE}.*"]),
    package_data={PACKAGE: ["py.typed", "**/data/*.csv", "**/data/*.yaml", "**/*.mako"]},
    include_package_data=True,
    data_files=[
        ("share/ament_index/resource_index/packages", [f"resource/{PACKAGE}"]),
        (f"share/{PACKAGE}", ["package.xml"]),
        (f"share/{PACKAGE}/config", _share_files("config")),
        # ros2 launch polywear_ros <name>.launch.yaml finds them here (docs/decisions.md D28).
        (f"share/{PACKAGE}/launch", _share_files("launch", "*.launch.yaml")),
        # The demo bag (9 MB), the default `bag` argument of the launch files.
        (f"share/{PACKAGE}/data/demo_bag", _share_files("data/demo_bag", "*")),
        # The worked examples: the Table 5-1 history (`polywear fleet example`), the CSVs.
        (f"share/{PACKAGE}/data", _share_files("data", "*.yaml") + _share_files("data", "*.csv")),
    ],
    install_requires=["setuptools"],
    zip_safe=False,
    maintainer="polywear_ros developers",
    maintainer_email="polywear@example.org",
    description="Railway wheel polygonization prediction and monitoring for ROS 2 Jazzy.",
    license="Apache-2.0",
    entry_points={
        "console_scripts": [
            "polywear = polywear_ros.cli.main:main",
            *(f"{name} = {target}" for name, target in NODES.items()),
        ],
    },
)
