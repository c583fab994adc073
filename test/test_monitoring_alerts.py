"""Tests of monitoring.alerts: hysteresis without flapping, STALE, persisted JSONL log."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.alerts import (
    Alert,
    AlertLevel,
    AlertLog,
    AlertLogWarning,
    AlertStateMachine,
    AlertTracker,
)
from polywear_ros.programs.monitoring.limits import RunoutLimits, evaluate


class Oor:
    def __init__(self, runout_m: float) -> None:
        self.runout_m = runout_m
        self.order_level_db = np.full(40, np.nan)


LIM = RunoutLimits()
V = 70 / 3.6


def check(runout_m: float):
    return evaluate(Oor(runout_m), LIM, V)


def test_levels_rise_at_limit_and_clear_below_band() -> None:
    m = AlertStateMachine("1L")
    seq = [0.10, 0.16, 0.19, 0.20, 0.195, 0.191, 0.189, 0.16, 0.153, 0.151, 0.10]
    levels = [m.update(check(r * 1e-3), float(i)).level for i, r in enumerate(seq)]
    assert levels == [0, 1, 1, 2, 2, 2, 1, 1, 1, 0, 0]
    a = m.update(check(0.195e-3), 20.0)
    assert a.level == 1  # back at 0.195 from WARN: below the ERROR limit, stays WARN
    m.update(check(0.2e-3), 21.0)
    held = m.update(check(0.195e-3), 22.0)
    assert held.level == 2
    assert "held" in held.reason
    assert "0.190 mm" in held.reason


def test_noisy_sequence_around_threshold_never_flaps() -> None:
    rng = np.random.default_rng(0)
    # an estimate that scatters +-2 % (3 sigma) around the 0.2 mm limit, slowly growing
    runout = 0.2e-3 * (1 + np.linspace(-0.01, 0.01, 500) + rng.normal(0, 0.0067, 500))
    assert (runout >= 0.2e-3).any()
    assert (runout < 0.2e-3).any()
    raw = [check(r).level for r in runout]
    raw_changes = int(np.sum(np.diff(raw) != 0))
    m = AlertStateMachine("2R", hysteresis=0.05)
    levels = [m.update(check(r), float(i)).level for i, r in enumerate(runout)]
    changes = int(np.sum(np.diff(levels) != 0))
    assert raw_changes > 20
    assert changes == 1  # WARN -> ERROR once, never back
    assert levels[-1] == 2
    changed_flags = [m.update(check(r), 1000.0 + i).changed for i, r in enumerate(runout)]
    assert not any(changed_flags)


def test_stale_after_timeout_and_recovery() -> None:
    m = AlertStateMachine("1R", stale_timeout_s=10.0)
    assert m.check_stale(100.0) is None  # no data yet, no start time: nothing to be stale
    m.update(check(0.21e-3), 0.0)
    assert m.check_stale(9.9) is None
    stale = m.check_stale(10.0)
    assert stale is not None
    assert stale.level == AlertLevel.STALE
    assert stale.changed
    assert "no data for 10.0 s" in stale.reason
    assert "ERROR" in stale.reason
    assert stale.data_level == 2
    assert stale.runout_m == pytest.approx(0.21e-3)
    assert m.check_stale(20.0) is None  # reported once
    back = m.update(check(0.195e-3), 30.0)
    assert back.level == 2
    assert back.changed
    never = AlertStateMachine("4L", stale_timeout_s=5.0, start_time_s=0.0)
    assert never.check_stale(6.0) is not None


def test_log_persists_and_restores(tmp_path: Path) -> None:
    path = tmp_path / "alerts" / "alerts.jsonl"
    with AlertLog(path) as log:
        tr = AlertTracker(stale_timeout_s=10.0, log=log)
        tr.update(
            "1L",
            check(0.21e-3),
            0.0,
            runout_m=0.21e-3,
            dominant_order=19,
            dominant_order_level_db=21.5,
            speed_mps=V,
            source="estimated",
        )
        tr.update("1R", check(0.17e-3), 0.0)
        tr.update("1L", check(0.195e-3), 5.0)  # held ERROR
        assert [a.wheel_id for a in tr.check_stale(12.0)] == ["1R"]  # 1L reported at 5 s
    lines = path.read_text().splitlines()
    assert len(lines) >= 4
    assert all(json.loads(x)["wheel_id"] in ("1L", "1R") for x in lines)
    # a restart: the state comes back, hysteresis included
    with AlertLog(path) as log2:
        states = log2.last_states()
        assert states["1L"].level == 2
        assert states["1L"].data_level == 2
        tr2 = AlertTracker(stale_timeout_s=10.0, log=log2)
        assert tr2.machine("1L").level == 2
        assert tr2.machine("1R").level == 3  # STALE was the last alert of 1R
        again = tr2.update("1L", check(0.192e-3), 13.0)
        assert again.level == 2
        assert not again.changed
        assert tr2.update("1R", check(0.155e-3), 13.0).level == 1  # WARN held (> 0.152)
    assert math.isnan(Alert.from_json(lines[1]).distance_to_limit_m)  # NaN -> null -> NaN


def test_truncated_last_line_tolerated_and_repaired(tmp_path: Path) -> None:
    path = tmp_path / "alerts.jsonl"
    with AlertLog(path) as log:
        m = AlertStateMachine("3L")
        log.append(m.update(check(0.21e-3), 0.0))
        log.append(m.update(check(0.22e-3), 1.0))
    text = path.read_text()
    path.write_text(text + text.splitlines()[0][:25])  # a crash mid-write
    with pytest.warns(AlertLogWarning, match="truncated last line"):
        log2 = AlertLog(path)
    assert log2.last_states()["3L"].time_s == 1.0
    log2.append(AlertStateMachine("3R").update(check(0.1e-3), 2.0))
    log2.close()
    alerts = AlertLog.read(path)  # clean now: no warning, 3 alerts
    assert [a.wheel_id for a in alerts] == ["3L", "3L", "3R"]


def test_corrupt_middle_line_skipped_with_warning(tmp_path: Path) -> None:
    path = tmp_path / "alerts.jsonl"
    good = AlertStateMachine("1L").update(check(0.1e-3), 0.0).to_json()
    path.write_text(good + "\n{not json\n" + good + "\n")
    with pytest.warns(AlertLogWarning, match="corrupt line"):
        assert len(AlertLog.read(path)) == 2


def test_bad_arguments() -> None:
    with pytest.raises(InputError):
        AlertStateMachine("1L", hysteresis=1.5)
    with pytest.raises(InputError):
        AlertStateMachine("1L", stale_timeout_s=0)
    with pytest.raises(InputError):
        AlertStateMachine("1L").update(check(1e-4), math.nan)
    m = AlertStateMachine("1L")
    with pytest.raises(InputError):
        m.restore(AlertStateMachine("2L").update(check(1e-4), 0.0))
