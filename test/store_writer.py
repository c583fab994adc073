"""A writer process for the store's crash tests: writes batches until it is killed.

``python test/store_writer.py URL PREFIX ROWS`` writes batch after batch of ROWS estimates of
vehicle ``PREFIX`` (one transaction each, source ``bag:PREFIX-<k>``) and prints ``committed k``
(flushed) after each commit. The parent kills it with SIGKILL at some point.
"""

from __future__ import annotations

import sys

from polywear_ros.io.store import EstimateRecord, open_store


def batch(prefix: str, k: int, rows: int) -> list[EstimateRecord]:
    """The k-th batch: ``rows`` estimates of wheel 1L, odometer growing with k."""
    return [
        EstimateRecord(
            vehicle_id=prefix,
            wheel_id="1L",
            source=f"bag:{prefix}-{k}",
            window_ns=(k * rows + i) * 1_000_000_000,
            time_s=1.7e9 + k * rows + i,
            odometer_km=(k * rows + i) * 0.01,
            runout_m=1e-4 * (1.0 + 1e-3 * i),
            dominant_order=19,
            dominant_order_level_db=20.0,
            order_levels_db=tuple(float(o) for o in range(40)),
            level="OK",
        )
        for i in range(rows)
    ]


def main() -> None:
    """Write batches forever (module docstring)."""
    url, prefix, rows = sys.argv[1], sys.argv[2], int(sys.argv[3])
    store = open_store(url)
    k = 0
    while True:
        store.write_estimates(batch(prefix, k, rows))
        print(f"committed {k}", flush=True)
        k += 1


if __name__ == "__main__":
    main()
