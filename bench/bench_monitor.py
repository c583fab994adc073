"""Benchmark of the condition monitoring (issue 6): estimation throughput and replay lag.

Plain script (``source tools/env.sh && python bench/bench_monitor.py [--skip-replay]
[--skip-throughput] [--skip-calibration]``):

1. Throughput (``--skip-replay``; ``--only-intervals`` runs the four rows with and without the
   intervals only): 40 s of 26 channels at 5 kHz (a 70 km/h locomotive-model record of the demo
   generator, its 8 axle-box channels tiled to 26) through
   :class:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline` with an explicit channel
   map of 26 wheels (monitor defaults: model FRF, 16-revolution windows, hop 8), 0.1 s blocks,
   three ways: the defaults (rotation search and fault detection), without the fault detection,
   and with ``rotation_source: speed`` without it, each without the online FRF calibration (it
   fits once per 600 s of data; a fourth run shows the 40 s with its first pre-fit); and one
   ``estimate_oor_batch`` call over the 40 s of the 26 channels. Real-time factor = data seconds
   / wall seconds (target >= 50), and the same on the process's CPU time (``time.process_time``:
   what other jobs on the machine do not inflate as much), with the CPU time of the fault
   detection, the rotation search and the estimation per second of data.
2. Online FRF calibration on a rough track (D40, D46): 40 s of the 8 axle-box channels of a
   demo-generator record at 100 km/h on ISO 3095 + 6 dB roughness with a generating track 25 %
   stiffer and 20 % less damped than the monitor's model, through the pipeline with the
   defaults and ``online_calibration_first_s`` 10 s (one full fit in the 40 s), three ways:
   without the calibration, with the fit in the block that makes it due (synchronous, the
   library's default) and in the worker thread (``calibration_in_background``, the monitor
   node). Prints the main thread's CPU time (``time.thread_time``) over all blocks and its
   largest block (where a synchronous fit lands), the fit's own CPU time (pre-fit + fit, on
   whichever thread ran it), the identified stiffness and the block that first used it.
3. Replay lag: a 60 s bag of the demo generator (2L/2R polygon) replayed at rate 1.0
   (``polywear bag play``) into the monitor node (estimating, model FRF). This process
   receives the blocks and the alerts; the block that triggered each alert is known from an
   offline run of the same pipeline over the same bag (deterministic), so
   lag = receive time of the alert - receive time of its triggering block. Prints the slope of
   the lag over the run (least squares, ms per s) and its maximum (with and without the first
   alert of each wheel, which carries the one-off FRF linearization).
"""

from __future__ import annotations

import argparse
import contextlib
import os
import signal
import subprocess
import sys
import tempfile
import time
from collections.abc import Iterator
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from polywear_ros.programs.monitoring.config import MonitorConfig  # noqa: E402
from polywear_ros.programs.monitoring.estimate import estimate_oor_batch  # noqa: E402
from polywear_ros.programs.monitoring.frf import build_frf_provider  # noqa: E402
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline  # noqa: E402
from polywear_ros.programs.studies.demo_data import (  # noqa: E402
    DemoBagConfig,
    acquisition_chain,
    load_demo_bag_config,
    simulate_channels,
    wheel_profiles,
    write_demo_bag,
)


@contextlib.contextmanager
def _timed(split: dict[str, float]) -> Iterator[None]:
    """CPU seconds (``time.process_time``) of the pipeline's parts, summed into ``split``."""
    from polywear_ros.programs.monitoring import faults, pipeline

    parts = (
        (faults.SensorFaultDetector, "check", "fault detection"),
        (pipeline.MonitorPipeline, "_rotations", "rotation search"),
        (pipeline, "estimate_oor_groups", "estimation"),
        (pipeline, "oor_intervals", "intervals"),
    )
    saved = [(owner, name, getattr(owner, name)) for owner, name, _ in parts]

    def wrap(f: Any, label: str) -> Any:
        def timed(*args: Any, **kwargs: Any) -> Any:
            t = time.process_time()
            try:
                return f(*args, **kwargs)
            finally:
                split[label] = split.get(label, 0.0) + time.process_time() - t

        return timed

    for owner, name, label in parts:
        setattr(owner, name, wrap(getattr(owner, name), label))
    try:
        yield
    finally:
        for owner, name, f in saved:
            setattr(owner, name, f)


def throughput(duration_s: float = 40.0, *, only_intervals: bool = False) -> None:
    """Part 1 (module docstring)."""
    from polywear_ros.physics.dynamics import load_model

    cfg = replace(DemoBagConfig(), duration_s=duration_s, model_config="config/locomotive.yaml")
    model = load_model(ROOT / "config" / "locomotive.yaml")
    profiles = wheel_profiles(cfg, tuple(model.wheel_ids))
    raw = simulate_channels(cfg, model, profiles, progress=False).data
    data12 = acquisition_chain(raw, cfg, np.random.default_rng([cfg.seed, 1]))
    # 26 channels, every one an axle box (the 8 of the record tiled): a channel mapped to a
    # wheel is an axle box, and the fault detection rightly flags a bogie-frame or cab channel
    # mapped as one (it was so before the fault detection existed)
    # without the simulation's start transient (its first 0.2 s: the fault detection rightly
    # reads it as spikes, repairs them on some channels and leaves the block out on others,
    # which splits the vehicle's windows into two layouts, each with its own search)
    boxes = data12[:8, round(0.2 * cfg.sample_rate_hz) :]
    data = np.concatenate([boxes, boxes, boxes, boxes[:2]]).astype(np.float64)
    channels = [f"ch{i:02d}" for i in range(26)]
    mapping = tuple(f"{c}={i // 2 + 1}{'LR'[i % 2]}" for i, c in enumerate(channels))
    fs, v = cfg.sample_rate_hz, cfg.speed_mps
    per = round(0.1 * fs)
    n_blocks = data.shape[1] // per
    duration_s = n_blocks * per / fs  # the data fed (the transient cut off)
    print(f"machine: {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f} before")
    # the online FRF calibration (D40) fits once per online_calibration_interval_s (600 s) of
    # data; the 40 s record would carry its first-window pre-fit (0.5 s, a smooth track's
    # level-only fit), which a steady run spreads over 600 s: the steady rows go without it,
    # the last row shows the 40 s with it
    off = {"online_calibration": False}
    # intervals (D44) are on by default; "no intervals" rows give their cost (the extra
    # inversions through the +1-sigma models are inside "estimation", the sampling is
    # "intervals"; the +1-sigma models' FRF linearizations are made in the warm-up)
    speed = {"rotation_source": "speed", "fault_detection": False}
    variants: tuple[tuple[str, dict[str, Any]], ...] = (
        ("defaults (rotation search, fault detection, intervals)", off),
        ("defaults without intervals", {**off, "intervals": False}),
        ("rotation search, no fault detection", {**off, "fault_detection": False}),
        ("rotation_source speed, no fault detection, intervals", {**off, **speed}),
        ("rotation_source speed, no fault detection, no intervals",
         {**off, **speed, "intervals": False}),
        ("rotation_source speed, no fault detection, intervals of 100 draws",
         {**off, **speed, "interval_samples": 100}),
        ("defaults with the online calibration's first fit (pre-fit) in the 40 s", {}),
    )  # fmt: skip
    if only_intervals:
        variants = variants[:2] + variants[3:6]
    provider = None
    for label, overrides in variants:
        mcfg = MonitorConfig(channel_map=mapping, **overrides)
        provider = provider or build_frf_provider(mcfg, ROOT)
        # warm the FRF cache and the kernels (one linearization per speed bin, once)
        warm = MonitorPipeline(mcfg, frf_provider=provider)
        for k in range(60):
            warm.process_block(channels, data[:, k * per : (k + 1) * per], fs, k * 0.1, v)
        pipe = MonitorPipeline(mcfg, frf_provider=provider)
        updates = 0
        split: dict[str, float] = {}
        with _timed(split):
            t0, c0 = time.perf_counter(), time.process_time()
            for k in range(n_blocks):
                res = pipe.process_block(
                    channels, data[:, k * per : (k + 1) * per], fs, k * 0.1, v, v * k * 0.1
                )
                updates += len(res.updates)
            wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        rest = cpu - sum(split.values())
        parts = ", ".join(f"{k} {t / duration_s * 1e3:.1f}" for k, t in split.items())
        print(
            f"pipeline, 26 channels x {fs:g} Hz, {duration_s:g} s, 0.1 s blocks, {label}: "
            f"{wall:.2f} s wall ({duration_s / wall:.0f}x real time), {cpu:.2f} s CPU "
            f"({duration_s / cpu:.0f}x), {updates} estimates; CPU ms per s of data: {parts}, "
            f"the rest {rest / duration_s * 1e3:.1f}; load average {os.getloadavg()[0]:.2f}"
        )
    assert provider is not None
    t = np.arange(data.shape[1]) / fs
    frf = provider(MonitorPipeline(MonitorConfig(channel_map=mapping)).channel_map.entries[0])
    t1, c1 = time.perf_counter(), time.process_time()
    estimate_oor_batch(t, data, v, 0.625, frf, 40)
    wall_b, cpu_b = time.perf_counter() - t1, time.process_time() - c1
    print(
        f"estimate_oor_batch, 26 channels, {duration_s:g} s in one window: {wall_b:.2f} s "
        f"wall, {duration_s / wall_b:.0f}x real time ({duration_s / cpu_b:.0f}x on CPU time)"
    )


def online_calibration_rough(duration_s: float = 40.0) -> None:
    """Part 2 (module docstring)."""
    import yaml

    from polywear_ros.physics.dynamics import load_model

    doc = yaml.safe_load((ROOT / "config" / "locomotive.yaml").read_text(encoding="utf-8"))
    track = doc["/**"]["ros__parameters"]["dynamics"]["track"]
    track["kz_npm"] = 1.25 * float(track["kz_npm"])
    track["cz_nspm"] = 0.8 * float(track["cz_nspm"])
    with tempfile.TemporaryDirectory() as tmp:
        gen_file = Path(tmp) / "generator.yaml"
        gen_file.write_text(yaml.safe_dump(doc), encoding="utf-8")
        cfg = replace(
            DemoBagConfig(),
            model_config=str(gen_file),
            duration_s=duration_s,
            speed_kmh=100.0,
            rail_roughness="iso3095",
            rail_roughness_offset_db=6.0,
            seed=41,
            track_seed=42,
            track_length_m=duration_s * 100.0 / 3.6 + 60.0,
        )
        gen = load_model(gen_file)
        run = simulate_channels(cfg, gen, wheel_profiles(cfg, tuple(gen.wheel_ids)), False)
    data = acquisition_chain(run.data, cfg, np.random.default_rng([cfg.seed, 1]))
    fs, v = cfg.sample_rate_hz, cfg.speed_mps
    boxes = data[:8, round(0.2 * fs) :].astype(np.float64)
    channels = list(run.channels[:8])
    per = round(0.1 * fs)
    n_blocks = boxes.shape[1] // per
    model = str(ROOT / "config" / "locomotive.yaml")
    print(
        f"online calibration, rough track (ISO 3095 + 6 dB, track kz x1.25, cz x0.8), 8 "
        f"channels, {n_blocks * 0.1:g} s at 100 km/h, first fit after 10 s; load average "
        f"{os.getloadavg()[0]:.2f}"
    )
    for label, over, background in (
        ("without the online calibration", {"online_calibration": False}, False),
        ("fit in the block (synchronous)", {}, False),
        ("fit in the worker thread", {}, True),
    ):
        mcfg = MonitorConfig(model_config=model, online_calibration_first_s=10.0, **over)
        pipe = MonitorPipeline(mcfg, base_dir=ROOT, calibration_in_background=background)
        fit_cpu: list[float] = []
        if pipe.online is not None:
            inner = pipe.online._fit

            def timed(request: Any, inner: Any = inner, out: list[float] = fit_cpu) -> Any:
                c = time.thread_time()
                try:
                    return inner(request)
                finally:
                    out.append(time.thread_time() - c)

            pipe.online._fit = timed
        cpu = np.empty(n_blocks)
        updates = 0
        for k in range(n_blocks):
            c = time.thread_time()
            res = pipe.process_block(
                channels, boxes[:, k * per : (k + 1) * per], fs, k * 0.1, v, v * k * 0.1
            )
            cpu[k] = time.thread_time() - c
            updates += len(res.updates)
        if pipe.online is not None:
            pipe.online.wait()
        worst = int(np.argmax(cpu))
        online = pipe.online
        found = ""
        if online is not None and online.result is not None:
            kz = online.result.value("track.kz_npm")
            used = online.adopted[0] if online.adopted else None
            found = (
                f"; kz {kz / float(track['kz_npm']) - 1:+.1%} from the generator's, fit 1 "
                f"requested in block {used[1] if used else '-'} and used from block "
                f"{used[2] if used else '-'}"
            )
        elif online is not None:
            found = f"; rejected: {online.rejected}"
        print(
            f"  {label}: main thread {cpu.sum():.2f} s CPU over {n_blocks} blocks "
            f"({n_blocks * 0.1 / cpu.sum():.0f}x real time), largest block {cpu[worst]:.2f} s "
            f"CPU (block {worst + 1}), median {np.median(cpu) * 1e3:.1f} ms; fit CPU "
            f"{', '.join(f'{t:.2f} s' for t in fit_cpu) or '-'}; {updates} estimates{found}"
        )
        pipe.close()


def _offline_triggers(bag: Path, cfg: MonitorConfig) -> dict[str, list[int]]:
    """Wheel -> stamps (ns) of the blocks that triggered each estimate, in order."""
    from polywear_ros.io.bags import iter_messages
    from polywear_ros.io.typestore import decode_axlebox

    pipe = MonitorPipeline(cfg, base_dir=ROOT)
    out: dict[str, list[int]] = {}
    for m in iter_messages(bag, ["/polywear/axlebox/measured"]):
        b = decode_axlebox(m.data)
        res = pipe.process_block(
            b.channels, b.data, b.sample_rate_hz, b.stamp_ns / 1e9, b.speed_mps, b.distance_m
        )
        for u in res.updates:
            out.setdefault(u.wheel_id, []).append(b.stamp_ns)
    return out


def replay_lag(duration_s: float = 60.0) -> None:
    """Part 3 (module docstring)."""
    import rclpy
    from polywear_msgs.msg import AxleBoxAcceleration, ReprofilingAlert
    from rclpy.executors import SingleThreadedExecutor

    from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS

    env = dict(
        os.environ,
        ROS_DOMAIN_ID=str(150 + os.getpid() % 30),
        ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST",
        PYTHONUNBUFFERED="1",
    )
    os.environ.update({k: env[k] for k in ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")})
    with tempfile.TemporaryDirectory() as tmp:
        bag = Path(tmp) / "bag"
        cfg = replace(
            load_demo_bag_config(ROOT / "config" / "demo.yaml"),
            duration_s=duration_s,
            track_length_m=1500.0,
        )
        write_demo_bag(bag, cfg, base_dir=ROOT, progress=False)
        params = Path(tmp) / "monitor.yaml"
        params.write_text(
            "monitor:\n  ros__parameters:\n    alert_period_s: 1000.0\n"
            "    stale_timeout_s: 600.0\n"
            f"    model_config: {ROOT / 'config' / 'locomotive.yaml'}\n"
        )
        triggers = _offline_triggers(
            bag, MonitorConfig(model_config=str(ROOT / "config" / "locomotive.yaml"))
        )
        log = (Path(tmp) / "monitor.log").open("wb")
        node = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "polywear_ros.cli.main",
                "run",
                "monitor",
                "--ros-args",
                "--params-file",
                str(params),
            ],
            env=env,
            stdout=log,
            stderr=subprocess.STDOUT,
        )
        ctx = rclpy.Context()
        rclpy.init(context=ctx)
        tap = rclpy.create_node("bench_monitor", context=ctx)
        ex = SingleThreadedExecutor(context=ctx)
        ex.add_node(tap)
        block_t: dict[int, float] = {}
        alerts: dict[str, list[float]] = {}

        def on_block(msg: Any) -> None:
            block_t[msg.header.stamp.sec * 1_000_000_000 + msg.header.stamp.nanosec] = (
                time.monotonic()
            )

        def on_alert(msg: Any) -> None:
            alerts.setdefault(msg.wheel_id, []).append(time.monotonic())

        tap.create_subscription(
            AxleBoxAcceleration, "/polywear/axlebox/measured", on_block, SAMPLE_QOS
        )
        tap.create_subscription(ReprofilingAlert, "/polywear/alerts", on_alert, ALERT_QOS)
        try:
            deadline = time.monotonic() + 90
            while tap.count_publishers("/polywear/alerts") < 1:
                assert time.monotonic() < deadline, "monitor did not start"
                ex.spin_once(timeout_sec=0.1)
            end = time.monotonic() + 2.0
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)
            player = subprocess.Popen(
                [
                    sys.executable,
                    "-m",
                    "polywear_ros.cli.main",
                    "bag",
                    "play",
                    str(bag),
                    "--rate",
                    "1",
                ],
                env=env,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
            )
            while player.poll() is None:
                ex.spin_once(timeout_sec=0.02)
            end = time.monotonic() + 5.0
            while time.monotonic() < end:
                ex.spin_once(timeout_sec=0.05)
        finally:
            node.send_signal(signal.SIGINT)
            node.wait(timeout=30)
            tap.destroy_node()
            ctx.try_shutdown()
        t_start = min(block_t.values())
        rows = []  # (bag-relative time of the trigger, lag s, first of its wheel)
        for wheel, stamps in triggers.items():
            got = alerts.get(wheel, [])
            for n, stamp in enumerate(stamps):
                if n < len(got) and stamp in block_t:
                    rows.append((block_t[stamp] - t_start, got[n] - block_t[stamp], n == 0))
        arr = np.array([(t, lag) for t, lag, _ in rows])
        later = np.array([(t, lag) for t, lag, first in rows if not first])
        expected = sum(len(s) for s in triggers.values())
        slope = np.polyfit(later[:, 0], later[:, 1], 1)[0]
        print(
            f"replay at rate 1.0 of a {duration_s:g} s demo-generator bag into the monitor "
            f"(estimating, model FRF): {len(block_t)} blocks received, {len(rows)} of "
            f"{expected} expected alerts matched"
        )
        print(
            f"  lag alert - triggering block: max {arr[:, 1].max() * 1e3:.0f} ms (first "
            f"alerts, FRF linearization), later alerts: median "
            f"{np.median(later[:, 1]) * 1e3:.0f} ms, max {later[:, 1].max() * 1e3:.0f} ms, "
            f"slope {slope * 1e3:+.2f} ms per s over {later[:, 0].max():.0f} s"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-replay", action="store_true")
    parser.add_argument("--skip-throughput", action="store_true")
    parser.add_argument("--skip-calibration", action="store_true")
    parser.add_argument("--only-intervals", action="store_true")
    args = parser.parse_args()
    if not args.skip_throughput:
        throughput(only_intervals=args.only_intervals)
    if not args.skip_calibration and not args.only_intervals:
        online_calibration_rough()
    if not args.skip_replay:
        replay_lag()


if __name__ == "__main__":
    main()
