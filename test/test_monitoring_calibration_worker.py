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


# --- the worker -----------------------------------------------------------------------------

FS = 5000.0
SPEED = 20.0
BLOCK = 500  # 0.1 s
CHANNELS = [f"axle{a}_{side}_z" for a in (1, 2, 3, 4) for side in ("left", "right")]


class BlockingFit:
    """A fit hook that waits until released and returns a fixed stiffer track (counts calls)."""

    def __init__(self, model: object, *, blocking: bool) -> None:
        from polywear_ros.programs.monitoring.calibrate import (
            CalibrationResult,
            IdentifiedParameter,
        )

        kz0 = float(model.parameters["track.kz_npm"])
        cz0 = float(model.parameters["track.cz_nspm"])
        self.kz = 1.2 * kz0
        self.result = CalibrationResult(
            parameters=(
                IdentifiedParameter("track.kz_npm", self.kz, 0.01 * self.kz, kz0),
                IdentifiedParameter("track.cz_nspm", cz0, 0.01 * cz0, cz0),
            ),
            roughness_offset=IdentifiedParameter("roughness_offset_db", 3.0, 0.1, 0.0),
            covariance=np.eye(3),
            speed_mps=SPEED,
            band_hz=(30.0, 300.0),
            channels=tuple(model.axle_end_ids()),
            n_segments=3,
            rms_misfit_db=(2.0, 1.0),
            frequencies_hz=np.zeros(0),
            psd_measured=np.zeros((0, 0)),
            psd_before=np.zeros((0, 0)),
            psd_after=np.zeros((0, 0)),
            fitted=np.zeros((0, 0), dtype=bool),
        )
        self.started = threading.Event()
        self.release = threading.Event()
        self.finished = threading.Event()
        self.calls: list[tuple[int, int, tuple[int, int]]] = []
        self.blocked_out = False
        if not blocking:
            self.release.set()

    def __call__(self, request: object) -> tuple[object, str]:
        self.calls.append((request.number, request.block, request.data.shape))
        self.started.set()
        # a guard, not a timing assertion: in-line on the block path this would hold the
        # block call until the guard expires, and the test then fails on blocked_out
        self.blocked_out = not self.release.wait(timeout=60.0)
        self.finished.set()
        return self.result, ""


def _pipeline(model: object, *, background: bool):
    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

    cfg = MonitorConfig(model_config=str(MODEL), online_calibration_first_s=0.5)
    return MonitorPipeline(cfg, base_dir=ROOT, calibration_in_background=background)


def _feed(pipe: object, k: int) -> None:
    rng = np.random.default_rng(k)
    data = rng.normal(0.0, 1.0, (len(CHANNELS), BLOCK))
    pipe.process_block(CHANNELS, data, FS, k * BLOCK / FS, SPEED, SPEED * k * BLOCK / FS)


def test_block_path_does_not_run_the_fit_in_the_background(model: object) -> None:
    pipe = _pipeline(model, background=True)
    assert pipe.online is not None
    assert pipe.online.background
    hook = BlockingFit(model, blocking=True)
    pipe.online._fit = hook
    for k in range(4):
        _feed(pipe, k)
    assert hook.calls == []  # 0.4 s buffered: not due
    _feed(pipe, 4)  # the 5th block makes the 0.5 s fit due: snapshot and submit only
    assert hook.started.wait(timeout=60.0)
    assert not hook.finished.is_set()  # the block call returned while the fit is held
    assert hook.calls == [(1, 5, (8, 5 * BLOCK))]
    for k in range(5, 8):  # blocks go on with the configured model
        _feed(pipe, k)
        assert pipe.model_id == ""
    assert pipe.online.running
    assert len(hook.calls) == 1
    hook.release.set()
    assert pipe.online.wait(timeout_s=60.0)
    assert pipe.model_id == ""  # finished, adopted only by the next block
    _feed(pipe, 8)
    assert not hook.blocked_out
    assert pipe.model_id == hook.result.model_id
    assert pipe.online.adopted == [(1, 5, 9)]  # fit 1, requested in block 5, used from block 9
    assert not pipe.online.running
    kz = float(pipe._model_frf().model.parameters["track.kz_npm"])
    assert kz == pytest.approx(hook.kz)
    pipe.close()


def test_synchronous_mode_adopts_in_the_block_that_made_it_due(model: object) -> None:
    pipe = _pipeline(model, background=False)
    hook = BlockingFit(model, blocking=False)
    pipe.online._fit = hook
    for k in range(5):
        _feed(pipe, k)
    assert hook.calls == [(1, 5, (8, 5 * BLOCK))]
    assert pipe.online.adopted == [(1, 5, 5)]
    assert pipe.model_id == hook.result.model_id


def test_a_fit_due_while_one_runs_is_skipped_and_a_failing_fit_is_a_rejection(
    model: object,
) -> None:
    from polywear_ros.physics.excitation.roughness import iso3095_spectrum
    from polywear_ros.programs.monitoring.calibrate import OnlineCalibration

    hook = BlockingFit(model, blocking=True)
    online = OnlineCalibration(
        model, iso3095_spectrum(0.0), first_s=0.2, interval_s=0.2, background=True, fit=hook
    )
    wheels = list(model.axle_end_ids())
    block = np.random.default_rng(1).normal(0.0, 1.0, (8, BLOCK))
    assert online.add(wheels, block, FS, SPEED) is None  # 0.1 s
    assert online.add(wheels, block, FS, SPEED) is None  # 0.2 s: fit 1 submitted
    assert hook.started.wait(timeout=60.0)
    for _ in range(4):  # two more fits fall due meanwhile: skipped
        assert online.add(wheels, block, FS, SPEED) is None
    assert online.skipped == 2  # fits 2 and 3
    assert len(hook.calls) == 1
    hook.release.set()
    assert online.wait(timeout_s=60.0)
    assert online.collect() is not None
    assert online.adopted == [(1, 2, 6)]

    def broken(request: object) -> tuple[object, str]:
        raise FloatingPointError("diverged")

    online._fit = broken
    online.add(wheels, block, FS, SPEED)
    online.add(wheels, block, FS, SPEED)  # fit 4 due: submitted, raises in the worker
    assert online.wait(timeout_s=60.0)
    assert online.collect() is None
    assert online.rejected == ["fit 4 failed: FloatingPointError: diverged"]
    online.close()
