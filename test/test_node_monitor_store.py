"""The monitor node with a condition store (D34), over a real ROS 2 graph.

Three runs of a vehicle with two growing wheels (test/fleet_synth.py, axles 1-2) are replayed
into the node, each with the run's ``odometer_start_km``; the node is killed with SIGKILL after
each of the first two runs and restarted on the same store. Checked: the node writes every
estimate (one per wheel and run), nothing of a killed node is half-written, each restart reads
the history since the last re-profiling (its log line counts it), the stored run-outs equal the
offline analysis of the same bags, and the distance to the limit of the last run equals that of
one in-process pipeline seeded from the same store (the forecast carried on across the restarts;
without the history one run shows no trend).
"""

from __future__ import annotations

import json
import math
import signal
import time
from pathlib import Path

import fleet_synth as fs
import monitor_synth as ms
from conftest import polywear, start_polywear, wait_for_text

from polywear_ros.cli.analyze import analyze_bag, load_monitor_config
from polywear_ros.io.store import open_store

SPEC = fs.FleetSpec(vehicles=(0,), runs=3, axles=2)
READY = "subscribed to /polywear/axlebox/measured"


def _rows(url: str) -> int:
    with open_store(url) as store:
        return store.counts()["estimates"]


def test_monitor_writes_and_resumes_from_the_store(ros_env: dict[str, str], tmp_path: Path) -> None:
    bags = fs.write_fleet(tmp_path, SPEC)["V01"]
    url = f"sqlite:///{tmp_path / 'store.sqlite'}"
    alert_log = tmp_path / "alerts.jsonl"
    for run, bag in enumerate(bags):
        start_km = fs.odometer_start_km(0) + run * fs.RUN_KM
        cfg = ms.monitor_config(
            tmp_path / f"monitor{run}.yaml",
            rotation_source="speed",
            store_url=url,
            vehicle_id="V01",
            odometer_start_km=start_km,
            alert_log=str(alert_log),
        )
        log = tmp_path / f"monitor{run}.log"
        node = start_polywear(
            ["run", "monitor", "--ros-args", "--params-file", str(cfg)], ros_env, log
        )
        try:
            wait_for_text(log, READY, timeout=60)
            assert f"{4 * run} estimate(s) of {4 if run else 0} wheel(s)" in log.read_text()
            played = polywear(["bag", "play", str(bag), "--rate", "2"], env=ros_env, timeout=90)
            assert played.returncode == 0, played.stderr + played.stdout
            deadline = time.monotonic() + 30
            while _rows(url) < 4 * (run + 1):
                assert time.monotonic() < deadline, log.read_text()
                time.sleep(0.1)
        finally:
            node.send_signal(signal.SIGKILL if run < len(bags) - 1 else signal.SIGINT)
            node.wait(timeout=30)
    # offline: the same estimation settings, no store and no alert log
    config = load_monitor_config(
        ms.monitor_config(tmp_path / "offline.yaml", rotation_source="speed")
    )
    with open_store(url) as store:
        rows = store.estimates("V01")
        assert {r.source for r in rows} == {"live:monitor"}
        assert len(rows) == 12
        for run, bag in enumerate(bags):
            offline = {u.wheel_id: u.runout_m for u in analyze_bag(bag, config).wheels}
            got = {r.wheel_id: r.runout_m for r in rows if abs(
                r.odometer_km - fs.odometer_start_km(0) - run * fs.RUN_KM) < 1.0}  # fmt: skip
            assert got == offline
    # the last run's forecast: the in-process pipeline over the three stored points
    from polywear_ros.core.paths import share_dir
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

    last = {}
    for line in alert_log.read_text().splitlines():
        rec = json.loads(line)
        last[rec["wheel_id"]] = rec
    for wheel in ms.POLYGON_WHEELS:
        ref = MonitorPipeline(config, base_dir=share_dir())
        ref.seed_history(
            wheel, [(r.odometer_km * 1e3, r.runout_m) for r in rows if r.wheel_id == wheel]
        )
        want = ref.distance_to_limit(wheel)
        got = last[wheel]["distance_to_limit_m"]
        assert math.isfinite(want)
        assert math.isclose(got, want, rel_tol=1e-6), (wheel, got, want)
