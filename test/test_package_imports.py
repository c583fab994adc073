"""The package's import structure: lazy exports resolve, and light nodes stay light."""

import subprocess
import sys

import pytest

from polywear_ros.programs import monitoring


def test_every_monitoring_export_resolves_to_its_submodule():
    assert sorted(monitoring.__all__) == sorted(monitoring._SOURCES)
    for name in monitoring.__all__:
        value = getattr(monitoring, name)
        module = f"polywear_ros.programs.monitoring.{monitoring._SOURCES[name]}"
        assert getattr(sys.modules[module], name) is value, name


def test_unknown_monitoring_name_is_an_attribute_error():
    with pytest.raises(AttributeError, match="no_such_name"):
        _ = monitoring.no_such_name


@pytest.mark.parametrize(
    ("module", "absent"),
    [
        # the alert state machine alone: no scipy.signal (compare), no dynamics models
        ("polywear_ros.programs.monitoring.alerts", ("scipy.signal", "numba")),
        # the message helpers every node imports: no numba, no monitoring pipeline
        ("polywear_ros.nodes.messages", ("numba", "polywear_ros.programs.monitoring.compare")),
        ("polywear_ros.nodes.track_excitation", ("numba", "scipy.signal")),
    ],
)
def test_light_modules_do_not_import_heavy_ones(module, absent):
    code = f"import sys, {module}; print(sorted(m for m in {absent!r} if m in sys.modules))"
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, check=True, timeout=120
    )
    assert out.stdout.strip() == "[]", out.stdout
