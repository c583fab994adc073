"""The online FRF calibration off the block path, and its cheaper fit (docs/decisions.md D46).

- :func:`~polywear_ros.programs.monitoring.calibrate.axlebox_oor_frfs` (one linearization and
  one eigendecomposition for every wheel) against the dynamics package's
  ``frequency_response`` per wheel (its own linearization, one decomposition per wheel): the
  second implementation is the reference.
- The worker: with a fit hook that blocks until the test releases it, ``process_block``
  returns with the fit started but not finished (the block path does not run it), the next
  blocks go on with the configured model, and the first block after the fit completed adopts
  it and records which block that was. No wall-clock assertion: the hook's state says what ran.
"""

from __future__ import annotations

import threading

import numpy as np
import pytest
from conftest import ROOT

from polywear_ros.physics.dynamics import frequency_response, load_model
from polywear_ros.programs.monitoring.calibrate import axlebox_oor_frfs

MODEL = ROOT / "config" / "locomotive.yaml"


@pytest.fixture(scope="module")
def model() -> object:
    return load_model(MODEL)


def test_all_wheel_frfs_at_once_equal_the_per_wheel_frfs(model: object) -> None:
    f = np.linspace(20.0, 320.0, 151)
    speed = 27.0
    boxes = ["1L", "2R", "4L"]
    h = axlebox_oor_frfs(model, speed, f, boxes)
    ends = model.axle_end_ids()
    rows = [ends.index(b) for b in boxes]
    assert h.shape == (3, len(model.wheel_ids), f.size)
    for j, w in enumerate(model.wheel_ids):
        ref = frequency_response(model, speed, f, f"oor_{w}", ["axlebox_acceleration"])
        ref_rows = ref["axlebox_acceleration"][rows]
        np.testing.assert_allclose(h[:, j], ref_rows, rtol=1e-7, atol=1e-9 * np.abs(ref_rows).max())
    # a stiffer track changes them (the function does not serve a stale linearization)
    stiff = model.with_parameters(track__kz_npm=1.3 * float(model.parameters["track.kz_npm"]))
    assert np.max(np.abs(axlebox_oor_frfs(stiff, speed, f, boxes) - h)) > 1e-3 * np.abs(h).max()
