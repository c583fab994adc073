"""The monitor node's link to the condition store: live writes and the history at start (D34).

:class:`LiveStore` opens the store of the node's ``store_url`` parameter. At start,
:meth:`LiveStore.seed` gives every wheel of the vehicle its stored history since the last
re-profiling (recorded or detected) in the run's distance frame, distance = (odometer -
``odometer_start_km``) x 1000 m, so the forecast carries on across restarts and runs;
:meth:`LiveStore.record` writes each update as it comes (one transaction per call, source
``live:<node>``; the odometer = ``odometer_start_km`` + the blocks' ``distance_m``). The JSONL
alert log stays the node's own journal.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

from polywear_ros.core.errors import InputError
from polywear_ros.io.store import ConditionStore, open_store
from polywear_ros.programs.fleet.history import since_last_reprofiling
from polywear_ros.programs.fleet.records import estimate_record
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline, WheelUpdate

__all__ = ["LiveStore"]


class LiveStore:
    """The store of a live monitor (module docstring).

    Args:
        store_url: The store URL or SQLite file.
        vehicle_id: The vehicle.
        odometer_start_km: The vehicle's odometer at this run's distance 0, km.
        source: The rows' source, ``live:<node>``.

    Raises:
        InputError: An empty vehicle id or a bad odometer.
        StoreError: The store cannot be opened.
    """

    def __init__(
        self, store_url: str, vehicle_id: str, odometer_start_km: float, source: str
    ) -> None:
        if not vehicle_id:
            raise InputError("vehicle_id", vehicle_id, "a vehicle id (with store_url set)")
        if not (math.isfinite(odometer_start_km) and odometer_start_km >= 0.0):
            raise InputError("odometer_start_km", odometer_start_km, "a number of km >= 0")
        self.store: ConditionStore = open_store(store_url)
        self.vehicle_id = vehicle_id
        self.odometer_start_km = float(odometer_start_km)
        self.source = source
        self.store.add_vehicle(vehicle_id)

    def seed(self, pipeline: MonitorPipeline) -> dict[str, int]:
        """Give the pipeline every stored wheel's history since its last re-profiling.

        Returns:
            Estimates seeded per wheel.
        """
        seeded: dict[str, int] = {}
        for wheel in self.store.wheels(self.vehicle_id):
            rows = since_last_reprofiling(
                self.store.estimates(self.vehicle_id, wheel),
                self.store.events(self.vehicle_id, wheel),
            )
            history = [((r.odometer_km - self.odometer_start_km) * 1e3, r.runout_m) for r in rows]
            pipeline.seed_history(wheel, history)
            seeded[wheel] = len(history)
        return seeded

    def record(self, updates: Sequence[WheelUpdate]) -> int:
        """Write the updates that have a running distance; rows added."""
        records = [
            estimate_record(u, self.vehicle_id, self.source, self.odometer_start_km)
            for u in updates
            if math.isfinite(u.distance_m)
        ]
        return self.store.write_estimates(records)

    def close(self) -> None:
        """Close the store."""
        self.store.close()
