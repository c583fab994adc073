"""Soak of the demo suite (issue 15, item 8): memory, files, alert log and alert latency.

A benchmark, not a test (``make soak``; not run by ``make bench``: it takes an hour). The demo
suite of launch/demo.launch.yaml (bag_replay -> oor_estimator -> monitor, vehicle_dynamics for
its first 40 simulated seconds) replays data/demo_bag in a loop (``loop: true``) at ``--rate``
(5x by default) for ``--duration-s`` (1 hour by default). Every ``--sample-s`` it samples, per
node process, the resident set size (VmRSS of /proc/<pid>/status) and the open file descriptors
(/proc/<pid>/fd), the alert log's size (the log and its rotated files), and the alert latency:
for every alert carrying a new data stamp, the wall time it was received here minus the wall
time the block holding that stamp was received here (the measured blocks are subscribed raw and
only their header stamp is decoded; a republished alert, with an old stamp, is not a latency
sample; the bag's stamps repeat every loop, 40 s / rate of wall time, so a lag longer than one
loop is counted modulo the loop). It writes ``soak.csv`` (one row per sample), ``latency.csv``
(one row per latency sample) and ``soak.png`` into ``--out``, and prints a summary table: per
node the RSS at start (the first sample after ``--warmup-s``), at the end and its maximum, the
growth per hour (least-squares slope of the RSS after the warm-up), the most open files; the
alert log's size; the latency p50/p95/max.

Run: ``make soak`` or ``source tools/env.sh && python bench/soak_suite.py [--duration-s 3600]``.
The numbers depend on the machine's load (2 cores shared with other work here): say so when
quoting them.
"""

from __future__ import annotations

import argparse
import bisect
import csv
import dataclasses
import math
import os
import struct
import sys
import time
from pathlib import Path
from typing import Any

import numpy as np

from polywear_ros.cli.launch_file import load_launch_file
from polywear_ros.cli.launcher import Suite
from polywear_ros.core.paths import REPO_ROOT

DEMO_SUITE = REPO_ROOT / "launch" / "demo.launch.yaml"
DEMO_BAG = REPO_ROOT / "data" / "demo_bag"
MEASURED_TOPIC = "/polywear/axlebox/measured"
ALERTS_TOPIC = "/polywear/alerts"


def rss_mib(pid: int) -> float:
    """Resident set size of a process, MiB (NaN when it has ended)."""
    try:
        with Path(f"/proc/{pid}/status").open(encoding="ascii") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return math.nan


def open_files(pid: int) -> int:
    """Open file descriptors of a process (-1 when it has ended)."""
    try:
        return sum(1 for _ in Path(f"/proc/{pid}/fd").iterdir())
    except OSError:
        return -1


def header_stamp_s(cdr: bytes) -> float:
    """The ``std_msgs/Header`` stamp of a serialized message that starts with one, s.

    CDR: a 4-byte encapsulation header, then ``int32 sec`` and ``uint32 nanosec`` in the
    byte order the encapsulation names (0x0001 little endian).
    """
    order = "<" if cdr[1] == 1 else ">"
    sec, nsec = struct.unpack_from(order + "iI", cdr, 4)
    return sec + nsec * 1e-9


class _Probe:
    """This process's rclpy node: the measured blocks' stamps and the alerts."""

    def __init__(self) -> None:
        import rclpy
        from polywear_msgs.msg import AxleBoxAcceleration, ReprofilingAlert
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import ALERT_QOS, SENSOR_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("polywear_soak_probe", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        # block start stamp (s, rounded to us) -> receive wall times (the bag loops: repeats)
        self.block_rx: dict[float, list[float]] = {}
        self.sorted_stamps: list[float] = []
        self.last_stamp: dict[str, float] = {}
        self.latencies: list[tuple[float, str, float]] = []  # (wall s, wheel, latency s)
        self.alerts = 0
        self.node.create_subscription(
            AxleBoxAcceleration, MEASURED_TOPIC, self._on_block, SENSOR_QOS, raw=True
        )
        self.node.create_subscription(ReprofilingAlert, ALERTS_TOPIC, self._on_alert, ALERT_QOS)

    def _on_block(self, data: bytes) -> None:
        stamp = round(header_stamp_s(data), 6)
        times = self.block_rx.get(stamp)
        if times is None:
            self.block_rx[stamp] = times = []
            bisect.insort(self.sorted_stamps, stamp)
        times.append(time.monotonic())
        del times[:-3]

    def _on_alert(self, msg: Any) -> None:
        now = time.monotonic()
        self.alerts += 1
        wheel = str(msg.wheel_id)
        stamp = msg.header.stamp.sec + msg.header.stamp.nanosec * 1e-9
        if self.last_stamp.get(wheel) == stamp or int(msg.level) == 3:
            return  # a republished state or a STALE (stamped with the node's clock)
        self.last_stamp[wheel] = stamp
        i = bisect.bisect_right(self.sorted_stamps, stamp + 1e-6) - 1
        if i < 0:
            return
        received = [t for t in self.block_rx[self.sorted_stamps[i]] if t <= now]
        if received:
            self.latencies.append((now, wheel, now - received[-1]))

    def spin(self, seconds: float) -> None:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            self.executor.spin_once(timeout_sec=0.05)

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def log_bytes(alert_log: Path) -> int:
    """Size of the alert log and its rotated files, bytes."""
    return sum(p.stat().st_size for p in alert_log.parent.glob(alert_log.name + "*") if p.is_file())


def _summary(rows: list[dict[str, float]], names: list[str], warmup_s: float) -> list[str]:
    t = np.array([r["time_s"] for r in rows])
    lines = [
        f"{'node':<18}{'RSS start':>11}{'RSS end':>10}{'RSS max':>10}{'growth':>12}{'max fds':>9}",
        f"{'':<18}{'MiB':>11}{'MiB':>10}{'MiB':>10}{'MiB/h':>12}{'':>9}",
    ]
    after = t >= min(warmup_s, t[-1])
    for name in names:
        rss = np.array([r[f"rss_mib_{name}"] for r in rows])
        fds = np.array([r[f"fds_{name}"] for r in rows])
        ok = after & np.isfinite(rss)
        if not ok.any():
            lines.append(f"{name:<18}{'(ended before the warm-up)':>52}")
            continue
        slope = np.polyfit(t[ok], rss[ok], 1)[0] * 3600.0 if ok.sum() >= 3 else math.nan
        lines.append(
            f"{name:<18}{rss[ok][0]:>11.1f}{rss[ok][-1]:>10.1f}{np.nanmax(rss):>10.1f}"
            f"{slope:>12.2f}{int(fds.max()):>9d}"
        )
    return lines


def _figure(rows: list[dict[str, float]], names: list[str], lat: list[Any], path: Path) -> None:
    import matplotlib.pyplot as plt

    t = np.array([r["time_s"] for r in rows]) / 60.0
    fig, axes = plt.subplots(4, 1, figsize=(8, 10), sharex=True)
    for name in names:
        axes[0].plot(t, [r[f"rss_mib_{name}"] for r in rows], label=name)
        axes[1].plot(t, [r[f"fds_{name}"] for r in rows], label=name)
    axes[0].set_ylabel("RSS, MiB")
    axes[0].legend(fontsize=8)
    axes[1].set_ylabel("open files")
    axes[2].plot(t, [r["log_bytes"] / 1e6 for r in rows])
    axes[2].set_ylabel("alert log, MB")
    if lat:
        began = rows[0]["wall_start"]
        axes[3].plot(
            [(w - began) / 60.0 for w, _, _ in lat], [x * 1e3 for _, _, x in lat], ".", ms=2
        )
    axes[3].set_ylabel("alert latency, ms")
    axes[3].set_xlabel("time, min")
    fig.suptitle("polywear demo suite soak (data/demo_bag looped)")
    fig.tight_layout()
    fig.savefig(path, dpi=100)
    plt.close(fig)


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=3600.0, help="soak length, s")
    parser.add_argument("--rate", type=float, default=5.0, help="replay rate (bag s per wall s)")
    parser.add_argument("--sample-s", type=float, default=10.0, help="sampling period, s")
    parser.add_argument(
        "--warmup-s", type=float, default=120.0, help="left out of the growth fit, s"
    )
    parser.add_argument("--bag", type=Path, default=DEMO_BAG)
    parser.add_argument("--out", type=Path, default=REPO_ROOT / "out" / "soak")
    args = parser.parse_args()
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    os.environ.setdefault("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST")
    os.environ.setdefault("ROS_DOMAIN_ID", str(150 + os.getpid() % 50))
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    alert_log = out / "alerts.jsonl"
    for old in [*out.glob("alerts.jsonl*"), out / "suite.log"]:
        old.unlink(missing_ok=True)
    plan = load_launch_file(
        DEMO_SUITE,
        {"bag": str(args.bag.resolve()), "rate": repr(args.rate), "alert_log": str(alert_log)},
    )
    nodes = [
        dataclasses.replace(s, parameters={**s.parameters, "loop": True})
        if s.executable == "bag_replay"
        else s
        for s in plan.nodes
    ]
    names = [s.name for s in nodes]
    probe = _Probe()
    suite = Suite(nodes, output=out / "suite.log")
    rows: list[dict[str, float]] = []
    wall_start = time.monotonic()
    print(
        f"soak: {len(nodes)} nodes ({', '.join(names)}), {args.bag} looped at {args.rate:g}x "
        f"for {args.duration_s:g} s, a sample every {args.sample_s:g} s, into {out} "
        f"(ROS_DOMAIN_ID {os.environ['ROS_DOMAIN_ID']})",
        flush=True,
    )
    code = 0
    try:
        suite.start()
        next_sample = time.monotonic()
        while time.monotonic() - wall_start < args.duration_s:
            probe.spin(max(0.0, next_sample - time.monotonic()))
            next_sample += args.sample_s
            row: dict[str, float] = {
                "time_s": time.monotonic() - wall_start,
                "wall_start": wall_start,
            }
            for name, process in suite.processes.items():
                row[f"rss_mib_{name}"] = rss_mib(process.pid)
                row[f"fds_{name}"] = open_files(process.pid)
            for name in names:
                row.setdefault(f"rss_mib_{name}", math.nan)
                row.setdefault(f"fds_{name}", -1)
            row["log_bytes"] = log_bytes(alert_log)
            row["alerts"] = probe.alerts
            recent = [x for w, _, x in probe.latencies if w >= wall_start + row["time_s"] - 60]
            row["latency_p50_ms_last_min"] = float(np.median(recent)) * 1e3 if recent else math.nan
            rows.append(row)
            ended = [
                (s.name, suite.processes[s.name].returncode)
                for s in nodes
                if s.on_exit == "shutdown"
                and s.name in suite.processes
                and suite.processes[s.name].poll() is not None
            ]
            if ended:
                print(f"soak: {ended[0][0]} exited with code {ended[0][1]}: stopped early")
                code = 1
                break
            if len(rows) % max(1, int(300 / args.sample_s)) == 0:
                print(
                    f"soak: {row['time_s']:.0f} s, {probe.alerts} alerts, "
                    + ", ".join(f"{n} {row[f'rss_mib_{n}']:.0f} MiB" for n in names),
                    flush=True,
                )
    finally:
        suite.stop()
        probe.close()
    fields = list(rows[0])
    with (out / "soak.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.DictWriter(f, fieldnames=fields)
        writer.writeheader()
        writer.writerows(rows)
    with (out / "latency.csv").open("w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(["time_s", "wheel", "latency_ms"])
        writer.writerows((w - wall_start, wheel, x * 1e3) for w, wheel, x in probe.latencies)
    _figure(rows, names, probe.latencies, out / "soak.png")
    lat = np.array([x for _, _, x in probe.latencies]) * 1e3
    print(
        f"soak: {rows[-1]['time_s']:.0f} s at {args.rate:g}x, {len(rows)} samples, "
        f"{probe.alerts} alerts received, load average {os.getloadavg()[0]:.1f} at the end"
    )
    for line in _summary(rows, names, args.warmup_s):
        print(line)
    print(f"alert log: {rows[-1]['log_bytes'] / 1e6:.2f} MB (the log and its rotated files)")
    if lat.size:
        print(
            f"alert latency (block received -> alert received, {lat.size} new-data alerts): "
            f"p50 {np.percentile(lat, 50):.0f} ms, p95 {np.percentile(lat, 95):.0f} ms, "
            f"max {lat.max():.0f} ms"
        )
    else:
        print("alert latency: no new-data alert received")
    print(f"wrote {out / 'soak.csv'}, {out / 'latency.csv'}, {out / 'soak.png'}")
    return code


if __name__ == "__main__":
    sys.exit(main())
