"""Alert log and state files: poison lines, non-log paths, rotation, modes, full disk (D42)."""

from __future__ import annotations

import dataclasses
import errno
import json
import math
import os
import stat
import subprocess
import sys
import textwrap
import warnings
from pathlib import Path

import numpy as np
import pytest
from conftest import polywear
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from polywear_ros.core.errors import InputError
from polywear_ros.io import files
from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.programs.monitoring.alerts import (
    Alert,
    AlertLog,
    AlertLogWarning,
    AlertStateMachine,
    AlertTracker,
)
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.limits import RunoutLimits, evaluate
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline
from polywear_ros.programs.prediction.loop import PredictionLoop

V = 70 / 3.6


class _Oor:
    def __init__(self, runout_m: float) -> None:
        self.runout_m = runout_m
        self.order_level_db = np.full(40, np.nan)


def _check(runout_m: float):
    return evaluate(_Oor(runout_m), RunoutLimits(), V)


def _good_lines() -> list[str]:
    """Three wheels' alerts: 1L ends ERROR at 2 s, 1R WARN at 1 s, 2L OK at 3 s."""
    out = []
    for wheel, seq in (("1L", (0.1e-3, 0.21e-3)), ("1R", (0.17e-3,)), ("2L", (0.05e-3,))):
        m = AlertStateMachine(wheel)
        t0 = {"1L": 1.0, "1R": 1.0, "2L": 3.0}[wheel]
        for i, r in enumerate(seq):
            out.append(m.update(_check(r), t0 + i).to_json())
    return out


def _poison(kind: str) -> str:
    rec = json.loads(_good_lines()[0])
    if kind.startswith("level"):
        rec["level"] = int(kind.split()[1])
        return json.dumps(rec)
    if kind == "int 1e309":
        return json.dumps(rec, separators=(",", ":")).replace(
            '"dominant_order":0', '"dominant_order":1e309'
        )
    if kind == "int 2**70":
        rec["dominant_order"] = 2**70
        return json.dumps(rec)
    if kind == "wrong type":
        rec["level"] = "2"
        return json.dumps(rec)
    if kind == "float string":
        rec["runout_m"] = "0.2 mm"
        return json.dumps(rec)
    if kind == "data_level 7":
        rec["data_level"] = 7
        return json.dumps(rec)
    if kind == "unknown wheel":
        rec["wheel_id"] = "0R; DROP"
        return json.dumps(rec)
    if kind == "inf float":
        return json.dumps(rec, separators=(",", ":")).replace('"time_s":1.0', '"time_s":1e999')
    raise AssertionError(kind)


POISONS = [
    "level 99",
    "level -1",
    "level 300",
    "int 1e309",
    "int 2**70",
    "wrong type",
    "float string",
    "data_level 7",
    "unknown wheel",
    "inf float",
]


def _wheel_ok(w: str) -> bool:
    return w in {"1L", "1R", "2L"}


@pytest.mark.parametrize("kind", POISONS)
def test_poison_line_quarantined_start_succeeds(tmp_path: Path, kind: str) -> None:
    good = _good_lines()
    bad = _poison(kind)
    path = tmp_path / "alerts.jsonl"
    path.write_text("\n".join([good[0], bad, *good[1:]]) + "\n")
    with pytest.warns(AlertLogWarning, match="quarantined"):
        log = AlertLog(path, wheel_ok=_wheel_ok)
    states = log.last_states()
    log.close()
    # the good lines are restored: the last state of each wheel, independent of the poison
    assert {w: (a.level, a.time_s) for w, a in states.items()} == {
        "1L": (2, 2.0),
        "1R": (1, 1.0),
        "2L": (0, 3.0),
    }
    assert (tmp_path / "alerts.jsonl.quarantine").read_text() == bad + "\n"
    assert path.read_text() == "\n".join(good) + "\n"  # moved out of the log
    assert len(log.restore_warnings) == 1
    # the next start is clean
    with AlertLog(path, wheel_ok=_wheel_ok) as again:
        assert again.restore_warnings == []


def test_truncated_last_line_quarantined_and_appends_go_on(tmp_path: Path) -> None:
    good = _good_lines()
    path = tmp_path / "alerts.jsonl"
    path.write_text("\n".join(good) + "\n" + good[0][:30])
    with pytest.warns(AlertLogWarning, match="truncated last line"):
        log = AlertLog(path)
    log.append(AlertStateMachine("2R").update(_check(0.1e-3), 9.0))
    log.close()
    assert [json.loads(x)["wheel_id"] for x in path.read_text().splitlines()] == [
        "1L",
        "1L",
        "1R",
        "2L",
        "2R",
    ]
    assert (tmp_path / "alerts.jsonl.quarantine").read_text() == good[0][:30] + "\n"


def test_pipeline_start_with_poisoned_log(tmp_path: Path) -> None:
    """MonitorPipeline (the monitor's start): quarantines, restores, and an unknown wheel goes."""
    good = _good_lines()
    path = tmp_path / "alerts.jsonl"
    path.write_text("\n".join([*good, _poison("level 99"), _poison("unknown wheel")]) + "\n")
    with pytest.warns(AlertLogWarning):
        pipe = MonitorPipeline(MonitorConfig(alert_log=str(path)))
    assert sorted(pipe.states()) == ["1L", "1R", "2L"]
    assert pipe.states()["1L"].level == 2
    assert len((tmp_path / "alerts.jsonl.quarantine").read_text().splitlines()) == 2
    pipe.close()


def _not_logs(tmp_path: Path) -> dict[str, Path]:
    d = tmp_path / "adir"
    d.mkdir()
    (d / "inner.txt").write_text("keep")
    csv = tmp_path / "oor.csv"
    csv.write_text("wheel_id,runout_m\n1L,0.0002\n1R,0.00015")  # no final newline
    binary = tmp_path / "blob.bin"
    binary.write_bytes(bytes(range(256)) * 8)
    json_list = tmp_path / "list.jsonl"
    json_list.write_text('[1, 2, 3]\n{"wheel_id": "1L"')
    return {"directory": d, "csv": csv, "binary": binary, "other json": json_list}


def _snapshot(p: Path) -> object:
    if p.is_dir():
        return sorted((q.name, q.read_bytes(), q.stat().st_mtime_ns) for q in p.iterdir())
    return (p.read_bytes(), p.stat().st_mtime_ns, stat.S_IMODE(p.stat().st_mode))


def test_non_log_paths_refused_and_untouched(tmp_path: Path) -> None:
    for what, p in _not_logs(tmp_path).items():
        before = _snapshot(p)
        with pytest.raises(InputError) as info:
            AlertLog(p)
        text = str(info.value)
        assert "\n" not in text
        assert text.startswith("alert_log:"), (what, text)
        assert str(p) in text, (what, text)
        assert "JSONL alert log" in text, (what, text)
        assert _snapshot(p) == before, what  # byte for byte, and not even reopened
        assert not p.with_name(p.name + ".quarantine").exists()
        with pytest.raises(InputError):
            MonitorPipeline(MonitorConfig(alert_log=str(p)))
        assert _snapshot(p) == before, what


def test_node_refuses_directory_exit_2(ros_env: dict[str, str], tmp_path: Path) -> None:
    d = tmp_path / "logdir"
    d.mkdir()
    result = polywear(
        ["run", "monitor", "--ros-args", "-p", f"alert_log:={d}"], env=ros_env, timeout=90
    )
    assert result.returncode == 2, result.stderr
    lines = [x for x in result.stderr.splitlines() if x.strip()]
    assert len(lines) == 1, result.stderr
    assert "alert_log" in lines[0]
    assert str(d) in lines[0]
    assert "directory" in lines[0]
    assert list(d.iterdir()) == []


def _alerts(n: int, wheels: tuple[str, ...] = ("1L", "1R", "2L")):
    """N alerts cycling over the wheels, run-out rising; the last alert of each wheel."""
    machines = {w: AlertStateMachine(w) for w in wheels}
    out = []
    for i in range(n):
        w = wheels[i % len(wheels)]
        out.append(machines[w].update(_check(0.05e-3 + 1e-6 * i), float(i)))
    return out


def test_rotation_by_size_keeps_newest_states(tmp_path: Path) -> None:
    path = tmp_path / "alerts.jsonl"
    alerts = _alerts(300)
    line_max = max(len(a.to_json()) + 1 for a in alerts)
    with AlertLog(path, max_bytes=8000, keep=3) as log:
        for a in alerts:
            assert log.append(a)
    files_now = sorted(p.name for p in tmp_path.iterdir())
    assert files_now == ["alerts.jsonl", "alerts.jsonl.1", "alerts.jsonl.2", "alerts.jsonl.3"]
    for p in tmp_path.iterdir():
        assert p.stat().st_size <= 8000 + line_max
    truth = {a.wheel_id: a for a in alerts}  # the newest alert of each wheel
    restored = AlertLog(path)
    assert restored.last_states() == truth
    restored.close()
    # the current file alone restores every wheel (it starts with the snapshot)
    assert {a.wheel_id for a in AlertLog.read(path)} == set(truth)
    # the rotated files hold consecutive, newest-last alerts: .1 ends where the current begins
    newest_rotated = AlertLog.read(tmp_path / "alerts.jsonl.1")[-1].time_s
    current = [a.time_s for a in AlertLog.read(path)]
    assert newest_rotated in current[:3] or newest_rotated < min(current[3:])


def test_rotation_by_age_and_keep_zero(tmp_path: Path) -> None:
    path = tmp_path / "alerts.jsonl"
    alerts = _alerts(100)
    with AlertLog(path, max_age_s=30.0, keep=0) as log:
        for a in alerts:
            log.append(a)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["alerts.jsonl"]
    times = [a.time_s for a in AlertLog.read(path)]
    # the last rotation came at t = 90 s (1L's alert): the snapshot of the other wheels
    # (1R at 88 s, 2L at 89 s), then 90..99
    assert times == [88.0, 89.0, *map(float, range(90, 100))]
    with AlertLog(path) as again:
        assert again.last_states() == {a.wheel_id: a for a in alerts}


def test_restore_fills_wheels_from_rotated_file(tmp_path: Path) -> None:
    good = _good_lines()
    path = tmp_path / "alerts.jsonl"
    (tmp_path / "alerts.jsonl.1").write_text("\n".join(good) + "\n")
    path.write_text(good[-1] + "\n")  # the current file lacks 1L and 1R
    with AlertLog(path) as log:
        assert {w: a.time_s for w, a in log.last_states().items()} == {
            "1L": 2.0,
            "1R": 1.0,
            "2L": 3.0,
        }


def test_modes_under_umask_000(tmp_path: Path) -> None:
    old = os.umask(0)
    try:
        path = tmp_path / "new" / "alerts.jsonl"
        with AlertLog(path, max_bytes=3000, keep=2) as log:
            for a in _alerts(60):
                log.append(a)
        with path.open("a") as fh:
            fh.write(_poison("level 99") + "\n")
        with pytest.warns(AlertLogWarning):
            AlertLog(path).close()  # quarantine + rewrite
        made = sorted(path.parent.iterdir())
        assert [p.name for p in made] == [
            "alerts.jsonl",
            "alerts.jsonl.1",
            "alerts.jsonl.2",
            "alerts.jsonl.quarantine",
        ]
        loop = _loop()
        state = tmp_path / "state.npz"
        loop.save(state)
        made.append(state)
        for p in made:
            mode = stat.S_IMODE(p.stat().st_mode)
            assert mode & ~0o640 == 0, (p.name, oct(mode))
    finally:
        os.umask(old)


def _fail_writes(monkeypatch: pytest.MonkeyPatch, code: int = errno.ENOSPC, half: bool = False):
    real = os.write

    def write(fd: int, data: bytes) -> int:
        if half and len(data) > 1:
            real(fd, bytes(data[: len(data) // 2]))  # a part gets onto the disk, then full
        raise OSError(code, os.strerror(code))

    monkeypatch.setattr(files.os, "write", write)


@pytest.mark.parametrize("half", [False, True])
def test_full_disk_keeps_alerting_and_writes_backlog(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, half: bool
) -> None:
    path = tmp_path / "alerts.jsonl"
    alerts = _alerts(30)
    log = AlertLog(path, backlog_lines=100)
    tracker_levels = []
    for a in alerts[:10]:
        assert log.append(a)
    _fail_writes(monkeypatch, half=half)
    tracker = AlertTracker(log=log)
    for i, a in enumerate(alerts[10:20]):
        # alerts keep coming while the disk is full
        tracker_levels.append(tracker.update("3L", _check(0.21e-3), 100.0 + i).level)
        assert not log.append(a)
    st = log.status
    assert not st.ok
    assert st.backlog_lines == 20
    assert st.lost_lines == 0
    assert st.write_errors == 20
    assert "No space left on device" in st.message
    assert tracker_levels == [2] * 10
    on_disk = path.read_text()
    assert on_disk.endswith("\n")
    assert len(on_disk.splitlines()) == 10
    monkeypatch.undo()  # space returns
    assert log.retry()
    assert log.status.ok
    for a in alerts[20:]:
        assert log.append(a)
    log.close()
    lines = [json.loads(x) for x in path.read_text().splitlines()]
    assert len(lines) == 40
    assert [r["time_s"] for r in lines if r["wheel_id"] != "3L"] == [a.time_s for a in alerts]


def test_backlog_overflow_counts_lost_lines(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "alerts.jsonl"
    alerts = _alerts(12)
    log = AlertLog(path, backlog_lines=5)
    _fail_writes(monkeypatch, errno.EFBIG)
    for a in alerts:
        log.append(a)
    st = log.status
    assert (st.backlog_lines, st.lost_lines) == (5, 7)
    assert "7 line(s) lost" in st.message
    assert log.last_states() == {a.wheel_id: a for a in alerts}  # the states are not lost
    monkeypatch.undo()
    log.close()
    assert [a.time_s for a in AlertLog.read(path)] == [a.time_s for a in alerts[7:]]


_CHILD_LOG = textwrap.dedent(
    """
    import json, resource, signal, sys
    from pathlib import Path
    sys.path.insert(0, sys.argv[2])
    from test_alert_log_files import _alerts
    from polywear_ros.programs.monitoring.alerts import AlertLog
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)  # the write raises EFBIG instead
    alerts = _alerts(40)
    log = AlertLog(sys.argv[1])
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (3000, hard))
    ok = [log.append(a) for a in alerts]
    full = log.status
    resource.setrlimit(resource.RLIMIT_FSIZE, (soft, hard))
    written = log.retry()
    log.close()
    print(json.dumps({"ok": ok, "backlog": full.backlog_lines, "lost": full.lost_lines,
                      "message": full.message, "written": written}))
    """
)


def test_full_disk_rlimit_fsize_child(tmp_path: Path) -> None:
    path = tmp_path / "alerts.jsonl"
    out = subprocess.run(
        [sys.executable, "-c", _CHILD_LOG, str(path), str(Path(__file__).parent)],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    res = json.loads(out.stdout.splitlines()[-1])
    n_fit = res["ok"].index(False)
    assert 0 < n_fit < 40
    assert not any(res["ok"][n_fit:])
    assert res["backlog"] == 40 - n_fit
    assert res["lost"] == 0
    assert "File too large" in res["message"]
    assert res["written"]
    assert [a.time_s for a in AlertLog.read(path)] == [float(i) for i in range(40)]


def _loop() -> PredictionLoop:
    rng = np.random.default_rng(7)
    return PredictionLoop(
        1.0,
        1.0,
        20,
        0.46,
        initial_profiles={w: 1e-5 * rng.standard_normal(GRID_SIZE) for w in ("1L", "1R")},
    )


_CHILD_SAVE = textwrap.dedent(
    """
    import resource, signal, sys
    sys.path.insert(0, sys.argv[2])
    from test_alert_log_files import _loop
    from polywear_ros.core.errors import InputError
    signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
    loop = _loop()
    soft, hard = resource.getrlimit(resource.RLIMIT_FSIZE)
    resource.setrlimit(resource.RLIMIT_FSIZE, (int(sys.argv[3]), hard))
    failed = 0
    for _ in range(50):
        try:
            loop.save(sys.argv[1])
        except InputError as exc:
            failed += 1
            message = str(exc)
    print(failed, message)
    """
)


def test_state_save_failure_leaves_no_temp_file(tmp_path: Path) -> None:
    state = tmp_path / "state.npz"
    _loop().save(state)  # a previous good state
    before = state.read_bytes()
    out = subprocess.run(
        [
            sys.executable,
            "-c",
            _CHILD_SAVE,
            str(state),
            str(Path(__file__).parent),
            str(len(before) // 2),  # the file size limit: half a state file
        ],
        capture_output=True,
        text=True,
        timeout=120,
        check=True,
    )
    failed, message = out.stdout.strip().split(" ", 1)
    assert failed == "50"
    assert "state_file" in message
    assert "File too large" in message
    assert sorted(p.name for p in tmp_path.iterdir()) == ["state.npz"]  # 0 temporary files
    assert state.read_bytes() == before  # the previous state is intact


def test_state_save_enospc_in_process(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    def savez(handle, **arrays):  # a part is written, then the disk is full
        handle.write(b"PK" * 1000)
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(np, "savez", savez)
    state = tmp_path / "state.npz"
    for _ in range(20):
        with pytest.raises(InputError, match="No space left"):
            _loop().save(state)
    assert list(tmp_path.iterdir()) == []


def test_history_trimmed_forecast_on_kept_points() -> None:
    """20 estimates, 5 kept: the linear forecast is that of the 5 newest (analytic line)."""
    cfg = MonitorConfig(history_max_points=5, forecast_model="linear", forecast_min_points=3)
    pipe = MonitorPipeline(cfg)
    slope = 5e-9  # m of run-out per m run, on the newest points
    for i in range(20):
        d = 1000.0 * i
        r = 0.05e-3 if i < 15 else 0.05e-3 + slope * (d - 14000.0)  # flat, then growing
        upd = pipe.process_oor("1L", r, np.full(40, np.nan), 0, float(i), V, d)
    assert len(pipe._history["1L"]) == 5
    expected = (0.2e-3 - (0.05e-3 + slope * 5000.0)) / slope  # (limit - r_last) / slope
    assert math.isclose(upd.distance_to_limit_m, expected, rel_tol=1e-6)
    assert math.isclose(pipe.distance_to_limit("1L"), expected, rel_tol=1e-6)
    with pytest.raises(InputError, match="history_max_points"):
        MonitorPipeline(MonitorConfig(history_max_points=2, forecast_min_points=3))


def test_monitor_node_full_disk_keeps_publishing(
    ros_env: dict[str, str], tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    """Disk full: the alerts are still published, ERROR on ``log``; then the backlog is written."""
    import rclpy
    from polywear_msgs.msg import OorProfile, ReprofilingAlert
    from rclpy.executors import SingleThreadedExecutor
    from rclpy.parameter import Parameter

    from polywear_ros.nodes.base import ALERT_QOS
    from polywear_ros.nodes.monitor import ALERTS_TOPIC, MonitorNode

    path = tmp_path / "alerts.jsonl"
    context = rclpy.Context()
    rclpy.init(context=context, args=[])
    executor = SingleThreadedExecutor(context=context)
    node = MonitorNode(
        context=context,
        parameter_overrides=[
            Parameter("frf_kind", Parameter.Type.STRING, "analytic_sdof"),
            Parameter("alert_log", Parameter.Type.STRING, str(path)),
        ],
    )
    tap = rclpy.create_node("alert_tap", context=context)
    got: list[float] = []
    tap.create_subscription(
        ReprofilingAlert, ALERTS_TOPIC, lambda m: got.append(float(m.runout_m)), ALERT_QOS
    )
    try:
        executor.add_node(node)
        executor.add_node(tap)
        _fail_writes(monkeypatch)
        sent = []
        for k in range(5):
            msg = OorProfile()
            msg.header.stamp.sec = 10 + k
            msg.wheel_id = "1L"
            msg.runout_m = 0.1e-3 + 0.03e-3 * k
            msg.order_level_db = [float("nan")] * 40
            msg.distance_m = 100.0 * k
            msg.source = "measured"
            node._on_estimated(msg)
            sent.append(msg.runout_m)
        assert node.health.level("log") == 2
        assert node.pipeline.log.status.backlog_lines == 5
        deadline = 200
        while not set(sent) <= set(got) and deadline:
            executor.spin_once(timeout_sec=0.05)
            deadline -= 1
        assert set(sent) <= set(got)  # every alert reached the topic while the disk was full
        assert path.read_text() == ""
        monkeypatch.undo()  # space returns: the next retry (alert_period_s timer) writes them
        node._republish()
        assert node.health.level("log") == 0
        runouts = [json.loads(x)["runout_m"] for x in path.read_text().splitlines()]
        assert runouts == pytest.approx(sent)
    finally:
        executor.shutdown()
        node.on_shutdown()
        node.destroy_node()
        tap.destroy_node()
        context.try_shutdown()


def test_monitor_node_starts_on_poisoned_log_with_warn(
    ros_env: dict[str, str], tmp_path: Path
) -> None:
    import rclpy
    from rclpy.parameter import Parameter

    from polywear_ros.nodes.monitor import MonitorNode

    path = tmp_path / "alerts.jsonl"
    good = _good_lines()
    path.write_text("\n".join([*good, _poison("level 300"), _poison("int 1e309")]) + "\n")
    context = rclpy.Context()
    rclpy.init(context=context, args=[])
    with pytest.warns(AlertLogWarning):
        node = MonitorNode(
            context=context,
            parameter_overrides=[
                Parameter("frf_kind", Parameter.Type.STRING, "analytic_sdof"),
                Parameter("alert_log", Parameter.Type.STRING, str(path)),
            ],
        )
    try:
        assert node.health.level("log") == 1  # WARN on /diagnostics
        assert sorted(node.pipeline.states()) == ["1L", "1R", "2L"]
        assert len((tmp_path / "alerts.jsonl.quarantine").read_text().splitlines()) == 2
    finally:
        node.on_shutdown()
        node.destroy_node()
        context.try_shutdown()


_JSON_VALUES = st.recursive(
    st.none()
    | st.booleans()
    | st.integers(min_value=-(2**80), max_value=2**80)
    | st.floats(allow_nan=False, allow_infinity=False)
    | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=4), inner),
    max_leaves=6,
)
_FIELDS = [f.name for f in dataclasses.fields(Alert)]


@settings(
    max_examples=200, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture]
)
@given(
    changes=st.dictionaries(st.sampled_from(_FIELDS), _JSON_VALUES, min_size=1, max_size=4),
    cut=st.integers(min_value=0, max_value=400),
)
def test_fuzzed_lines_never_crash_the_restore(
    tmp_path_factory: pytest.TempPathFactory, changes: dict, cut: int
) -> None:
    """Random field values (any JSON) and a random cut of the last line: the start never fails."""
    good = _good_lines()
    rec = {**json.loads(good[0]), **changes}
    bad = json.dumps(rec, separators=(",", ":"))
    path = tmp_path_factory.mktemp("fuzz") / "alerts.jsonl"
    path.write_text("\n".join([*good, bad, good[0][:cut]]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", AlertLogWarning)
        log = AlertLog(path, wheel_ok=_wheel_ok)
    log.close()
    states = log.last_states()
    assert set(states) == {"1L", "1R", "2L"}
    for alert in states.values():  # whatever was restored is in range
        assert alert.level in (0, 1, 2, 3)
        assert -(2**63) <= alert.dominant_order < 2**63
    kept = len(AlertLog.read(path))  # the log is clean afterwards
    quarantined = path.with_name("alerts.jsonl.quarantine")
    n_bad = len(quarantined.read_text().splitlines()) if quarantined.exists() else 0
    assert kept + n_bad == len(good) + 1 + (1 if good[0][:cut].strip() else 0)  # nothing lost
