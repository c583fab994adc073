"""The monitor's store link (programs/fleet/live.py): the forecast carries on across restarts.

Six runs of a growing wheel (test/fleet_synth.py), each analysed by a fresh pipeline (a monitor
restarted between runs) that is seeded from the store and writes its updates to it. Checked:
after the restarts the pipeline's distance to the limit equals that of one pipeline given the
whole history at once (the same points), a monitor restarted once more on the same store shows
the same distance before any new data, and without the store the forecast is unknown (one run's
points show no growth).
"""

from __future__ import annotations

import math
from pathlib import Path

import fleet_synth as fs
import monitor_synth as ms

from polywear_ros.cli.analyze import analyze_bag, load_monitor_config
from polywear_ros.core.paths import share_dir
from polywear_ros.io.store import open_store
from polywear_ros.programs.fleet.live import LiveStore
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

SPEC = fs.FleetSpec(vehicles=(0,), runs=6, axles=2)


def test_forecast_carries_on_across_restarts(tmp_path: Path) -> None:
    bags = fs.write_fleet(tmp_path, SPEC)["V01"]
    config = load_monitor_config(ms.monitor_config(tmp_path / "m.yaml", rotation_source="speed"))
    url = f"sqlite:///{tmp_path / 'live.sqlite'}"
    last: dict[str, float] = {}
    for run, bag in enumerate(bags):
        start_km = fs.odometer_start_km(0) + run * fs.RUN_KM
        live = LiveStore(url, "V01", start_km, "live:monitor")
        pipe = MonitorPipeline(config, base_dir=share_dir())
        seeded = live.seed(pipe)
        assert sum(seeded.values()) == 4 * run  # one estimate per wheel and run before
        result = analyze_bag(bag, config, pipe)
        assert live.record(result.updates) == 4
        last = {u.wheel_id: u.distance_to_limit_m for u in result.wheels}
        live.close()
    # a monitor restarted once more shows the same distance to the limit
    live = LiveStore(url, "V01", fs.odometer_start_km(0) + 6 * fs.RUN_KM, "live:monitor")
    pipe = MonitorPipeline(config, base_dir=share_dir())
    live.seed(pipe)
    for wheel in ms.POLYGON_WHEELS:
        assert math.isfinite(last[wheel])
        assert last[wheel] > 0.0
        assert math.isclose(pipe.distance_to_limit(wheel), last[wheel], rel_tol=1e-9)
    # one pipeline fed the whole history directly (no store) gives the same
    with open_store(url) as store:
        rows = store.estimates("V01", "2L")
    ref = MonitorPipeline(config, base_dir=share_dir())
    ref.seed_history("2L", [(r.odometer_km * 1e3, r.runout_m) for r in rows])
    assert math.isclose(ref.distance_to_limit("2L"), last["2L"], rel_tol=1e-6)
    # without the store: the last run's single estimate says nothing
    alone = analyze_bag(bags[-1], config)
    assert all(math.isnan(u.distance_to_limit_m) for u in alone.wheels)
