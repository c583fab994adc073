"""``polywear analyze <bag>``: the monitoring pipeline over a whole bag, offline (no ROS graph).

Reads the bag's ``/polywear/axlebox/measured`` blocks in receive order (the speed from each
block's ``speed_mps``, or, when that is NaN, the latest ``/polywear/vehicle/speed``
TwistStamped ``twist.linear.x`` before it) and, when the bag has them, the axle encoders'
``sensor_msgs/JointState`` messages on ``/polywear/vehicle/joint_states``
(:data:`~polywear_ros.io.typestore.ENCODER_TOPIC`), each fed to
:meth:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline.process_encoder` in receive
order between the blocks (header stamp in s, the blocks' clock); runs
:class:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline` with the ``monitor``
parameters (``--config``, default the schema's defaults, i.e. config/monitor.yaml) and prints
every wheel's last state: a table, or with ``--json`` exactly one JSON object
``{"wheels": [{"wheel_id", "runout_m", "dominant_order", "dominant_order_level_db", "level",
"distance_to_limit_m", "effective_radius_m", "effective_radius_std_m", "rotation_source",
"distance_source", "speed_mps", "speed_min_mps", "speed_max_mps", "rotation_reason",
"model_id", "runout_lower_m", "runout_upper_m", "interval_confidence", "interval_source",
"order_level_db", "level_lower_db", "level_upper_db"}]}`` (NaN as null; ``model_id`` the
identified values of an online re-calibrated FRF, "" for the configured model,
docs/decisions.md D40; the intervals of
:func:`~polywear_ros.programs.monitoring.summary.interval_record`, D44). Per
wheel, of its last window
(:func:`~polywear_ros.programs.monitoring.summary.rotation_record`): the effective rolling
radius of its axle (distance / angle) and its 1-sigma, m (null when unknown);
``rotation_source`` where the rolling angle came from (``encoder``, ``search``, ``speed``,
``prior`` or ``none``); ``distance_source`` where the distance came from
(``sleeper passing``, ``sleeper passing (calibrated before)``, ``sleeper passing (speed
changing)`` or ``speed signal``); the window's mean, lowest and highest speed, m/s; and
``rotation_reason``, why the effective radius is unknown (null when it is known). The table
shows the same (radius in mm, speeds in km/h) and lists the reasons under it. The time of every
update is the block's own time, so the result depends on the bag alone (deterministic). No
alert log is written unless the config names one.
"""

from __future__ import annotations

import json
import math
import sys
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, TextIO

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.bags import open_bag
from polywear_ros.io.config import load_parameter_file, validate_parameters
from polywear_ros.io.schemas import MONITOR
from polywear_ros.io.typestore import (
    ENCODER_TOPIC,
    JOINT_STATE_TYPE,
    TWIST_STAMPED_TYPE,
    decode_axlebox,
    decode_joint_state,
    deserialize,
)
from polywear_ros.programs.monitoring.alerts import AlertLevel
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline, WheelUpdate
from polywear_ros.programs.monitoring.summary import interval_record, rotation_record
from polywear_ros.programs.monitoring.window import BlockRejectedError

__all__ = ["AnalyzeResult", "analyze_bag", "format_table", "load_monitor_config", "to_json"]

MEASURED_TOPIC = "/polywear/axlebox/measured"
SPEED_TOPIC = "/polywear/vehicle/speed"
_NS_PER_S = 1e9


def load_monitor_config(path: str | Path | None, limits_file: str | None = None) -> MonitorConfig:
    """The ``monitor`` parameters of a ROS 2 parameter file, validated (defaults when None).

    Args:
        path: Parameter file, or None for the defaults.
        limits_file: Overrides ``limits_file``.

    Returns:
        The pipeline config.

    Raises:
        ConfigError: Unreadable file or a bad parameter (file, parameter, value, range).
    """
    values: dict[str, Any] = {} if path is None else load_parameter_file(path, "monitor")
    if limits_file is not None:
        values["limits_file"] = limits_file
    return MonitorConfig.from_params(
        validate_parameters(MONITOR, values, "<defaults>" if path is None else str(path))
    )


@dataclass(frozen=True)
class AnalyzeResult:
    """The outcome of :func:`analyze_bag`.

    Attributes:
        wheels: Last update of every wheel, sorted by wheel id.
        blocks: Measured blocks read.
        encoder_messages: JointState messages of the axle encoders fed to the pipeline.
        rejected: Rejected blocks, channels or JointStates (a non-finite stamp or angle), as
            ``(stamp_ns, what)``.
        splits: Window splits (gaps, rate changes), as ``(stamp_ns, channel, reason)``.
        updates: Every update of every wheel, in the order they were made (``polywear
            ingest`` stores them all).
    """

    wheels: tuple[WheelUpdate, ...]
    blocks: int
    rejected: tuple[tuple[int, str], ...]
    splits: tuple[tuple[int, str, str], ...]
    encoder_messages: int = 0
    updates: tuple[WheelUpdate, ...] = ()


def analyze_bag(
    bag: str | Path, config: MonitorConfig, pipeline: MonitorPipeline | None = None
) -> AnalyzeResult:
    """Run the pipeline over a bag (module docstring).

    Args:
        bag: The bag (folder or storage file).
        config: The monitor config.
        pipeline: A pipeline to use (default: built from ``config``, relative files looked up
            in the working directory, then the package share folder).

    Returns:
        :class:`AnalyzeResult`.

    Raises:
        BagError: The bag cannot be opened or read, or a block or a JointState does not
            decode (a JointState without one position per name included).
        InputError: No measured topic, or no wheel with enough revolutions for an estimate.
        ConfigError: Bad config (limits file, model).
    """
    pipe = pipeline or MonitorPipeline(config, base_dir=share_dir())
    rejected: list[tuple[int, str]] = []
    splits: list[tuple[int, str, str]] = []
    updates: list[WheelUpdate] = []
    blocks = 0
    encoder_messages = 0
    try:
        with open_bag(bag) as reader:
            topics = reader.topics
            if MEASURED_TOPIC not in topics:
                raise InputError(
                    f"{bag}: topics",
                    sorted(topics),
                    f"a {MEASURED_TOPIC} topic (AxleBoxAcceleration)",
                )
            wanted = [MEASURED_TOPIC]
            if topics.get(SPEED_TOPIC) == TWIST_STAMPED_TYPE:
                wanted.append(SPEED_TOPIC)
            if topics.get(ENCODER_TOPIC) == JOINT_STATE_TYPE:
                wanted.append(ENCODER_TOPIC)
            speed = math.nan
            for topic, _, _, data in reader.messages(wanted):
                if topic == SPEED_TOPIC:
                    speed = float(deserialize(data, TWIST_STAMPED_TYPE).twist.linear.x)
                    continue
                if topic == ENCODER_TOPIC:
                    stamp_ns, names, position, _ = decode_joint_state(data)
                    try:
                        pipe.process_encoder(names, stamp_ns / _NS_PER_S, position)
                    except InputError as exc:
                        rejected.append((stamp_ns, f"{ENCODER_TOPIC}: {exc}"))
                        continue
                    encoder_messages += 1
                    continue
                block = decode_axlebox(data)
                blocks += 1
                v = block.speed_mps if math.isfinite(block.speed_mps) else speed
                t0 = block.stamp_ns / _NS_PER_S
                try:
                    res = pipe.process_block(
                        block.channels, block.data, block.sample_rate_hz, t0, v, block.distance_m
                    )
                except BlockRejectedError as exc:
                    rejected.append((block.stamp_ns, str(exc)))
                    continue
                updates.extend(res.updates)
                rejected.extend((block.stamp_ns, f"{c}: {r}") for c, r in res.rejected)
                splits.extend((block.stamp_ns, c, r) for c, r in res.splits)
    finally:
        if pipeline is None:
            pipe.close()
    if not pipe.latest:
        raise InputError(
            f"{bag}: {MEASURED_TOPIC}",
            f"{blocks} blocks without an estimate",
            f"at least window_revolutions = {config.window_revolutions} wheel revolutions of "
            "continuous, finite samples at a known speed on a monitored channel "
            "(axle<N>_<left|right>_z or channel_map)",
        )
    wheels = tuple(pipe.latest[w] for w in sorted(pipe.latest))
    return AnalyzeResult(
        wheels, blocks, tuple(rejected), tuple(splits), encoder_messages, tuple(updates)
    )


def _num(x: float) -> float | None:
    return float(x) if math.isfinite(x) else None


def _level_name(level: int) -> str:
    return AlertLevel(level).name


def to_json(result: AnalyzeResult) -> str:
    """The ``--json`` output: one object ``{"wheels": [...]}`` (module docstring)."""
    wheels = [
        {
            "wheel_id": u.wheel_id,
            "runout_m": _num(u.runout_m),
            "dominant_order": int(u.dominant_order),
            "dominant_order_level_db": _num(u.dominant_order_level_db),
            "level": _level_name(u.alert.level),
            "distance_to_limit_m": _num(u.distance_to_limit_m),
            **rotation_record(u),
            "model_id": u.model_id,
            **interval_record(u),
        }
        for u in result.wheels
    ]
    return json.dumps({"wheels": wheels}, allow_nan=False)


def _fmt(x: object, scale: float = 1.0, digits: int = 1) -> str:
    """A number in the table ("-" unless a finite float or int)."""
    if not isinstance(x, int | float) or not math.isfinite(x):
        return "-"
    return f"{x * scale:.{digits}f}"


def format_table(result: AnalyzeResult) -> str:
    """A per-wheel table (module docstring).

    Run-out in mm, level in dB re 1 um, distance in km, the effective radius and its 1-sigma in
    mm, the window's speed range in km/h, the run-out's interval in mm; the distance source
    last (it has spaces), then the reasons of the wheels whose rotation is unknown.
    """
    head = (
        f"{'wheel':<6} {'run-out mm':>10} {'order':>5} {'level dB':>8} {'state':<5} "
        f"{'to limit km':>11} {'r_eff mm':>9} {'1-sigma mm':>10} {'rotation':<8} "
        f"{'speed km/h':>11} {'run-out interval':>16} distance"
    )
    lines = [head, "-" * len(head)]
    reasons = []
    for u in result.wheels:
        rec = rotation_record(u)
        lv = _fmt(u.dominant_order_level_db)
        dl = _fmt(u.distance_to_limit_m, 1e-3)
        r_eff = _fmt(rec["effective_radius_m"], 1e3, 2)
        r_std = _fmt(rec["effective_radius_std_m"], 1e3, 3)
        v_lo = _fmt(rec["speed_min_mps"], 3.6)
        v_hi = _fmt(rec["speed_max_mps"], 3.6)
        iv = u.interval
        span = "-" if iv is None else f"{iv.runout_lower_m * 1e3:.3f}-{iv.runout_upper_m * 1e3:.3f}"
        lines.append(
            f"{u.wheel_id:<6} {u.runout_m * 1e3:>10.3f} {u.dominant_order:>5d} "
            f"{lv:>8} {_level_name(u.alert.level):<5} {dl:>11} {r_eff:>9} {r_std:>10} "
            f"{rec['rotation_source']!s:<8} {v_lo + '-' + v_hi:>11} {span:>16} "
            f"{rec['distance_source'] or '-'}"
        )
        if rec["rotation_reason"]:
            reasons.append(f"{u.wheel_id}: effective radius unknown ({rec['rotation_reason']})")
    lines.append(
        f"{result.blocks} blocks; {len(result.rejected)} rejected; "
        f"{len(result.splits)} window splits (gaps or rate changes)"
    )
    lines.extend(reasons)
    return "\n".join(lines)


def run(
    bag: str,
    *,
    as_json: bool,
    config: str | None,
    limits: str | None,
    model: str | None = None,
    out: TextIO | None = None,
    err: TextIO | None = None,
) -> int:
    """The ``analyze`` subcommand (errors propagate as PolywearError: exit 2 in the CLI).

    Args:
        bag: The bag.
        as_json: Print the JSON object instead of the table.
        config: ``monitor`` parameter file, or None.
        limits: Order/speed limits file, or None.
        model: Model file of the FRF (e.g. a calibrated one), overriding ``model_config``.
        out: Output stream (stdout).
        err: Stream for notes on rejected blocks (stderr).

    Returns:
        0.
    """
    out = out or sys.stdout
    err = err or sys.stderr
    cfg = load_monitor_config(config, limits)
    if model is not None:
        if not Path(model).is_file():
            raise InputError("--model", model, "an existing model parameter file")
        cfg = replace(cfg, model_config=str(Path(model).resolve()))
    result = analyze_bag(bag, cfg)
    if result.rejected:
        stamp, what = result.rejected[0]
        print(
            f"polywear: note: {len(result.rejected)} block(s) or channel(s) rejected, first "
            f"at {stamp} ns: {what}",
            file=err,
        )
    print(to_json(result) if as_json else format_table(result), file=out)
    return 0
