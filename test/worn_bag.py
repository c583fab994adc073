"""Generated bags of a vehicle with worn axles and a biased speed signal (issue 11 data).

The locomotive model through the demo generator (:func:`polywear_ros.programs.studies.demo_data.
write_demo_bag`, config/demo.yaml otherwise): 8 s at 70 km/h (about 40 revolutions, so
``window_revolutions`` 16 with hop 8 gives three estimates), axles 1-4 rolling on r0 (1 +
offset) with the offsets below (one bogie worn by about 3 %, the other nearly new), the speed
signal 2 % high with 0.2 % RMS noise, the demo's 0.25 mm order-19 polygon on 2L and 2R; with
``encoder_pulses`` > 0, pulse-wheel axle encoders on /polywear/vehicle/joint_states at 100 Hz.
The truth (the simulated distance over each axle's simulated rolling angle) is in the returned
:class:`~polywear_ros.programs.studies.demo_data.DemoBagInfo` and the bag's truth.json.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from conftest import ROOT

from polywear_ros.programs.studies.demo_data import (
    DemoBagInfo,
    load_demo_bag_config,
    write_demo_bag,
)

DURATION_S = 8.0
RADIUS_OFFSETS = (-0.03, -0.028, 0.006, 0.009)
SPEED_BIAS = 0.02
SPEED_NOISE = 0.002
POLYGON_WHEELS = ("2L", "2R")


def write_worn_bag(path: Path, encoder_pulses: int = 0) -> DemoBagInfo:
    """Write the bag (module docstring) to ``path``; ``encoder_pulses`` 0: no encoder topic."""
    cfg = replace(
        load_demo_bag_config(ROOT / "config" / "demo.yaml"),
        duration_s=DURATION_S,
        axle_radius_offsets=RADIUS_OFFSETS,
        speed_signal_bias=SPEED_BIAS,
        speed_signal_noise=SPEED_NOISE,
        polygon_wheels=POLYGON_WHEELS,
        encoder_pulses_per_revolution=encoder_pulses,
        encoder_rate_hz=100.0,
    )
    return write_demo_bag(path, cfg, base_dir=ROOT, progress=False)
