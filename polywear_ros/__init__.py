"""polywear_ros: railway wheel polygonization prediction and monitoring for ROS 2 Jazzy.

The version has one source, ``package.xml`` (the ROS 2 manifest): setup.py reads it at build
time and ``__version__`` is the installed distribution's version.
"""

from importlib import metadata as _metadata

try:
    __version__ = _metadata.version("polywear_ros")
except _metadata.PackageNotFoundError:  # a source tree on sys.path without a build
    __version__ = "0+unknown"

__all__ = ["__version__"]
