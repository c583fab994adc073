"""Replay timing error and CPU use of bag_replay at rate 1.0 (issue 2 benchmark).

Writes the 60 s, 26-channel, 5000 Hz sample bag (0.1 s blocks plus a 10 Hz speed topic), starts
bag_record on it, replays it with bag_replay at rate 1.0 with a timing log, and prints the timing
error (publish minus scheduled wall time: median, p99, max) and the replay process's CPU use
(user + system time over wall time, from os.wait4). Run with the project environment:
``make bench`` or ``source tools/env.sh && python bench/bench_replay.py``.
"""

from __future__ import annotations

import argparse
import csv
import os
import signal
import subprocess
import tempfile
import time
from pathlib import Path

import numpy as np

from polywear_ros.cli.launcher import node_command
from polywear_ros.io.bags import compare_bags
from polywear_ros.io.samplebag import write_sample_bag


def timing_errors_ms(timing_csv: Path) -> np.ndarray:
    """Publish time minus scheduled time per message (ms), from bag_replay's ``timing_log``."""
    with timing_csv.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    scheduled = np.array([float(r["scheduled_wall_s"]) for r in rows])
    published = np.array([float(r["publish_wall_s"]) for r in rows])
    return (published - scheduled) * 1e3


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=60.0, help="bag length, s")
    parser.add_argument("--rate", type=float, default=1.0)
    args = parser.parse_args()
    env = dict(
        os.environ,
        ROS_DOMAIN_ID=str(200 + os.getpid() % 30),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
    )
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        write_sample_bag(bag, duration_s=args.duration, channels=26)
        recorded = Path(tmp) / "recorded"
        timing = Path(tmp) / "timing.csv"
        recorder = subprocess.Popen(
            node_command(
                "bag_record",
                parameters={
                    "output": str(recorded),
                    "topics": ["/polywear/axlebox/measured", "/polywear/vehicle/speed"],
                },
            ),
            env=env,
            stderr=subprocess.DEVNULL,
        )
        time.sleep(1.0)
        started = time.monotonic()
        replay = subprocess.Popen(
            node_command(
                "bag_replay",
                parameters={"bag_path": str(bag), "rate": args.rate, "timing_log": str(timing)},
            ),
            env=env,
            stderr=subprocess.DEVNULL,
        )
        _, status, usage = os.wait4(replay.pid, 0)
        wall = time.monotonic() - started
        recorder.send_signal(signal.SIGINT)
        recorder.wait(timeout=60)
        errors = timing_errors_ms(timing)
        same = all(ok for _, _, ok in compare_bags(bag, recorded).values())
        cpu = usage.ru_utime + usage.ru_stime
        print(
            f"bag_replay, {args.duration:g} s bag, 26 ch x 5000 Hz, 0.1 s blocks, "
            f"rate {args.rate:g}: {errors.size} messages, exit status {status >> 8}, "
            f"all recorded identical: {same}"
        )
        print(
            f"  timing error: median {np.median(errors):.3f} ms, "
            f"p99 {np.percentile(errors, 99):.3f} ms, max {errors.max():.3f} ms"
        )
        print(
            f"  replay process CPU: {cpu:.2f} s over {wall:.1f} s wall "
            f"({100 * cpu / wall:.1f} % of one core, incl. start-up and discovery)"
        )


if __name__ == "__main__":
    main()
