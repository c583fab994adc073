"""A window that restarts after a sensor fault is realigned to the vehicle's hop (D27).

Independent count: the rotation searches the pipeline starts (``RotationSearch`` counted per
block) against the blocks in which the windows that never restarted are due. Data: the
synthetic 8-channel record of test/monitor_synth.py (analytic FRF), one channel frozen for one
block (a fault that leaves the block out and restarts that channel's window).
"""

from __future__ import annotations

from collections import Counter

import numpy as np
import pytest
from fault_inject import freeze
from monitor_synth import CHANNELS, F0_HZ, RATE_HZ, SPEED_MPS, WHEELS, ZETA, acceleration

from polywear_ros.programs.monitoring import pipeline as pipeline_module
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

PER = round(0.1 * RATE_HZ)
FAULT_BLOCK = 40
FAULT_ROW = 2


def test_one_search_per_hop_after_a_fault_restart(monkeypatch: pytest.MonkeyPatch) -> None:
    data = freeze(acceleration(14.0, seed=3), FAULT_ROW, FAULT_BLOCK * PER, (FAULT_BLOCK + 1) * PER)
    block = [0]
    searches: Counter[int] = Counter()
    real = pipeline_module.RotationSearch

    class Counted(real):  # type: ignore[misc, valid-type]
        def __init__(self, *args: object, **kwargs: object) -> None:
            searches[block[0]] += 1
            super().__init__(*args, **kwargs)

    monkeypatch.setattr(pipeline_module, "RotationSearch", Counted)
    cfg = MonitorConfig(
        channel_map=tuple(f"{c}={w}" for c, w in zip(CHANNELS, WHEELS, strict=True)),
        frf_kind="analytic_sdof",
        frf_f0_hz=F0_HZ,
        frf_zeta=ZETA,
    )
    pipe = MonitorPipeline(cfg)
    updates: dict[str, list[int]] = {w: [] for w in WHEELS}
    frozen_seen = False
    faults: set[str] = set()
    for k in range(data.shape[1] // PER):
        block[0] = k
        t = k * 0.1
        res = pipe.process_block(CHANNELS, data[:, k * PER : (k + 1) * PER], RATE_HZ, t, SPEED_MPS)
        frozen_seen |= any(
            f.kind == "frozen" and f.channel == CHANNELS[FAULT_ROW] for f in res.faults
        )
        faults.update(f.channel for f in res.faults)
        for u in res.updates:
            updates[u.wheel_id].append(k)
    assert frozen_seen  # the fault did restart the channel's window
    faulted = WHEELS[FAULT_ROW]
    # the wheels whose windows never restarted (no fault of any kind on their channel)
    clean = [w for c, w in zip(CHANNELS, WHEELS, strict=True) if c not in faults]
    assert len(clean) >= 4
    vehicle = set(updates[clean[0]])
    assert all(set(updates[w]) == vehicle for w in clean)
    after = [k for k in updates[faulted] if k > FAULT_BLOCK]
    assert len(after) >= 2  # the restarted window is estimated again, twice in the record
    # its estimates come in the vehicle's blocks, and no block searches twice or on its own
    assert set(after) <= vehicle
    assert set(searches) == vehicle
    assert all(n == 1 for n in searches.values())
    # before the realignment its first full window (a window's length after the restart) was
    # due on its own: that block is not one of the vehicle's
    refill = FAULT_BLOCK + 1 + int(np.ceil(16 * 2 * np.pi * 0.625 / (SPEED_MPS * 0.1)))
    assert refill - 1 not in vehicle
    assert refill not in vehicle
