"""The package's import structure: light modules do not load the heavy ones."""

import subprocess
import sys

import pytest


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
