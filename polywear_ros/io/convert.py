"""Convert a CSV of measured axle-box acceleration into a rosbag2 bag of AxleBoxAcceleration blocks.

The CSV has a header line with column names, then one row per sample (comma-separated by
default, no comment lines): a time column in seconds, one column per acceleration channel and a
speed column, optionally axle encoder or tacho columns. The bag gets
polywear_msgs/AxleBoxAcceleration blocks (all channels of one block in one message) and one
geometry_msgs/TwistStamped per block with the block-mean speed in ``twist.linear.x``. Header
stamps and log times are the block's first sample time plus the configured start time.

With ``encoders``, one ``sensor_msgs/JointState`` of all of them every ``encoder_rate_hz`` goes
to ``encoder_topic`` (default :data:`~polywear_ros.io.typestore.ENCODER_TOPIC`), one joint per
entry (the key is the joint name: ``axle<N>`` is what the monitor's ``encoder_joint_map`` maps
to axle N by default), stamped like the blocks at the CSV rows it is read at (every
``round(sample rate / encoder_rate_hz)``-th row from the first). Per joint either

- ``angle_column``: the axle's unwrapped rotation angle, ``unit`` ``rad`` or ``pulses`` (a pulse
  count, 2 pi / ``pulses_per_revolution`` rad each); ``velocity`` is the angle difference over
  the last message interval / the interval (the first message: over the interval after it); or
- ``rate_column``: a tacho, the rotation rate, ``unit`` ``rad/s``, ``rev/s`` or ``hz`` (a pulse
  frequency, with ``pulses_per_revolution``), integrated to the angle with the cumulative
  trapezoid from the first row (angle 0 there); ``velocity`` is the rate at the row, rad/s.

Config file schema (YAML; a ROS 2 parameter-file form ``<name>: {ros__parameters: {...}}`` with
one entry is accepted too)::

    channels:                 # required: CSV column -> channel, in message order
      a1l_z_g:                #   CSV column name
        name: axle1_left_z    #   channel name in the message (default: the column name)
        scale: 9.80665        #   factor to m/s^2 (here g -> m/s^2; default 1.0)
    time_column: time_s       # default "time_s"; seconds
    speed_column: speed_mps   # default "speed_mps"
    speed_scale: 1.0          # factor to m/s (1/3.6 for km/h); default 1.0
    block_samples: 500        # samples per block, or instead:
    block_s: 0.1              #   block length, s (exactly one of the two; default 0.1 s)
    sample_rate_hz: 5000.0    # optional: declared rate, checked against the time column
    rate_tolerance: 0.01      # max relative deviation of any time step from the median step
    start_time_s: 0.0         # added to the CSV times for stamps, s since the epoch (default 0)
    start_distance_m: 0.0     # running distance at the first sample, m (default 0)
    keep_partial_block: true  # write a last, shorter block (default true)
    delimiter: ","
    frame_id: axlebox         # header frame of the blocks
    topic: /polywear/axlebox/measured
    speed_topic: /polywear/vehicle/speed
    encoders:                 # optional: joint name -> angle or tacho column
      axle1: {angle_column: enc1, unit: pulses, pulses_per_revolution: 90}
      axle2: {rate_column: tacho2_hz, unit: hz, pulses_per_revolution: 90}
      axle3: {angle_column: phi3_rad, unit: rad}
      axle4: {rate_column: omega4, unit: rad/s}   # or rev/s
    encoder_rate_hz: 100.0    # JointState rate, Hz (<= the sample rate; default 100)
    encoder_topic: /polywear/vehicle/joint_states
    encoder_frame_id: axles

Block speed is the mean of the block's speed samples; ``distance_m`` is the trapezoid integral
of the speed from the first CSV sample (plus ``start_distance_m``) at the block's first sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from polywear_ros.core.bounds import MAX_SAMPLE_RATE_HZ, MAX_SPEED_MPS, MIN_SAMPLE_RATE_HZ
from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.textfiles import check_delimiter, read_text_file
from polywear_ros.io.bags import QOS_SAMPLES, Storage, open_writer
from polywear_ros.io.config import load_yaml
from polywear_ros.io.staging import staged_directory
from polywear_ros.io.typestore import (
    AXLEBOX_TYPE,
    ENCODER_TOPIC,
    JOINT_STATE_TYPE,
    TWIST_STAMPED_TYPE,
    make_axlebox_block,
    make_joint_state,
    make_twist_stamped,
    serialize,
)

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = [
    "ChannelMap",
    "ConvertConfig",
    "ConvertResult",
    "EncoderColumn",
    "convert_csv",
    "load_convert_config",
]

_NS_PER_S = 1_000_000_000
_MAX_STAMP_S = 2.0**31  # builtin_interfaces/Time's int32 seconds

#: ``unit`` of an encoder column -> (angle or rate column, needs pulses_per_revolution).
_ENCODER_UNITS: dict[str, tuple[str, bool]] = {
    "rad": ("angle", False),
    "pulses": ("angle", True),
    "rad/s": ("rate", False),
    "rev/s": ("rate", False),
    "hz": ("rate", True),
}


@dataclass(frozen=True)
class ChannelMap:
    """One CSV column mapped to a message channel.

    Attributes:
        column: CSV column name.
        name: Channel name in the message (e.g. ``axle1_left_z``).
        scale: Factor from the CSV unit to m/s^2.
    """

    column: str
    name: str
    scale: float


@dataclass(frozen=True)
class EncoderColumn:
    """One axle encoder (or tacho) column mapped to a JointState joint (module docstring).

    Attributes:
        joint: Joint name in the JointState (e.g. ``axle1``).
        column: CSV column name.
        kind: ``angle`` (the column is the rotation angle) or ``rate`` (a tacho: the rotation
            rate, integrated to the angle).
        unit: ``rad`` or ``pulses`` (angle); ``rad/s``, ``rev/s`` or ``hz`` (rate).
        pulses_per_revolution: Pulses per revolution (units ``pulses`` and ``hz``), else None.
    """

    joint: str
    column: str
    kind: str
    unit: str
    pulses_per_revolution: int | None = None

    @property
    def scale(self) -> float:
        """Factor from the column's unit to rad (angle) or rad/s (rate)."""
        if self.unit in {"pulses", "hz"}:
            return 2.0 * math.pi / float(self.pulses_per_revolution or 1)
        return 2.0 * math.pi if self.unit == "rev/s" else 1.0


@dataclass(frozen=True)
class ConvertConfig:
    """A validated conversion config (see the module docstring for the file schema).

    Attributes:
        channels: Channel maps, in message order.
        time_column: Name of the time column (s).
        speed_column: Name of the speed column.
        speed_scale: Factor from the CSV speed unit to m/s.
        block_samples: Samples per block, or None to use ``block_s``.
        block_s: Block length, s (used when ``block_samples`` is None).
        sample_rate_hz: Declared sample rate, Hz, or None to take it from the time column.
        rate_tolerance: Allowed relative deviation of a time step from the median step.
        start_time_s: Added to the CSV times for stamps, s since the epoch.
        start_distance_m: Distance at the first sample, m.
        keep_partial_block: Whether a last, shorter block is written.
        delimiter: CSV delimiter.
        frame_id: Header frame id of the blocks.
        topic: Topic of the blocks.
        speed_topic: Topic of the TwistStamped speeds.
        encoders: Axle encoder columns (JointState joints), in message order; empty: none.
        encoder_rate_hz: Rate of the JointState messages, Hz.
        encoder_topic: Topic of the JointState messages.
        encoder_frame_id: Header frame id of the JointState messages.
    """

    channels: tuple[ChannelMap, ...]
    time_column: str = "time_s"
    speed_column: str = "speed_mps"
    speed_scale: float = 1.0
    block_samples: int | None = None
    block_s: float = 0.1
    sample_rate_hz: float | None = None
    rate_tolerance: float = 0.01
    start_time_s: float = 0.0
    start_distance_m: float = 0.0
    keep_partial_block: bool = True
    delimiter: str = ","
    frame_id: str = "axlebox"
    topic: str = "/polywear/axlebox/measured"
    speed_topic: str = "/polywear/vehicle/speed"
    encoders: tuple[EncoderColumn, ...] = ()
    encoder_rate_hz: float = 100.0
    encoder_topic: str = ENCODER_TOPIC
    encoder_frame_id: str = "axles"


@dataclass(frozen=True)
class ConvertResult:
    """What :func:`convert_csv` wrote.

    Attributes:
        path: The bag folder.
        n_samples: Samples per channel converted.
        n_blocks: AxleBoxAcceleration blocks written (as many TwistStamped speeds).
        samples_per_block: Samples per channel of a full block.
        sample_rate_hz: Sample rate written, Hz.
        channels: Channel names.
        duration_s: Time from the first to the last sample, s.
        n_encoder: JointState messages written (0: no encoders configured).
        encoder_rate_hz: Their rate, Hz (the CSV rate over the row step; 0 without).
    """

    path: Path
    n_samples: int
    n_blocks: int
    samples_per_block: int
    sample_rate_hz: float
    channels: tuple[str, ...]
    duration_s: float
    n_encoder: int = 0
    encoder_rate_hz: float = 0.0


_SCALARS: dict[str, tuple[type, ...]] = {
    "time_column": (str,),
    "speed_column": (str,),
    "speed_scale": (float, int),
    "block_samples": (int,),
    "block_s": (float, int),
    "sample_rate_hz": (float, int),
    "rate_tolerance": (float, int),
    "start_time_s": (float, int),
    "start_distance_m": (float, int),
    "keep_partial_block": (bool,),
    "delimiter": (str,),
    "frame_id": (str,),
    "topic": (str,),
    "speed_topic": (str,),
    "encoder_rate_hz": (float, int),
    "encoder_topic": (str,),
    "encoder_frame_id": (str,),
}


def _positive(src: str, key: str, value: Any) -> float:
    """A finite number > 0 (bools rejected)."""
    if isinstance(value, bool) or not isinstance(value, int | float) or not value > 0:
        raise ConfigError(src, key, value, "a finite number > 0")
    if not math.isfinite(value):
        raise ConfigError(src, key, value, "a finite number > 0")
    return float(value)


def load_convert_config(config_path: str | Path) -> ConvertConfig:
    """Read and validate a conversion config file.

    Args:
        config_path: YAML file (schema in the module docstring).

    Returns:
        The :class:`ConvertConfig`.

    Raises:
        ConfigError: The file is missing or malformed, a key is unknown, or a value is out of
            range (the message names the file, the parameter and the value).
    """
    src = str(config_path)
    data = load_yaml(config_path)  # aliases allowed, up to MAX_YAML_NODES expanded
    if isinstance(data, dict) and len(data) == 1:
        (inner,) = data.values()
        if isinstance(inner, dict) and set(inner) == {"ros__parameters"}:
            data = inner["ros__parameters"]
    if not isinstance(data, dict):
        raise ConfigError(src, "<file>", type(data).__name__, "a mapping of parameters")
    unknown = sorted(set(data) - set(_SCALARS) - {"channels", "encoders"})
    if unknown:
        raise ConfigError(
            src, unknown[0], data[unknown[0]], f"one of {sorted(_SCALARS)}, channels or encoders"
        )
    kwargs: dict[str, Any] = {}
    for key, types in _SCALARS.items():
        if key not in data or (data[key] is None and key == "sample_rate_hz"):
            continue
        value = data[key]
        bad_bool = isinstance(value, bool) and bool not in types
        if bad_bool or not isinstance(value, types):
            names = " or ".join(t.__name__ for t in types)
            raise ConfigError(src, key, value, f"a {names}")
        kwargs[key] = value
    for key in ("speed_scale", "block_s", "sample_rate_hz", "rate_tolerance", "encoder_rate_hz"):
        if key in kwargs:
            kwargs[key] = _positive(src, key, kwargs[key])
    for key in ("start_time_s", "start_distance_m"):
        if key in kwargs and not math.isfinite(kwargs[key]):
            raise ConfigError(src, key, kwargs[key], "a finite number")
    if "block_samples" in kwargs and "block_s" in kwargs:
        raise ConfigError(src, "block_samples", kwargs["block_samples"], "not both it and block_s")
    if "block_samples" in kwargs and kwargs["block_samples"] < 1:
        raise ConfigError(src, "block_samples", kwargs["block_samples"], "an integer >= 1")
    if "delimiter" in kwargs:
        try:
            check_delimiter("delimiter", kwargs["delimiter"])
        except InputError as exc:
            raise ConfigError(src, "delimiter", kwargs["delimiter"], exc.expected) from exc
    kwargs["channels"] = _channels(src, data.get("channels"))
    if data.get("encoders") is not None:
        kwargs["encoders"] = _encoders(src, data["encoders"])
    return ConvertConfig(**kwargs)


def _encoders(src: str, raw: Any) -> tuple[EncoderColumn, ...]:
    """Validate the ``encoders`` mapping (module docstring)."""
    expected = (
        "a non-empty mapping joint name -> {angle_column or rate_column, unit, "
        "pulses_per_revolution}"
    )
    if not isinstance(raw, dict) or not raw:
        raise ConfigError(src, "encoders", raw, expected)
    out = []
    for joint, spec in raw.items():
        key = f"encoders.{joint}"
        if not isinstance(joint, str) or not joint:
            raise ConfigError(src, "encoders", joint, "joint names that are non-empty strings")
        allowed = {"angle_column", "rate_column", "unit", "pulses_per_revolution"}
        if not isinstance(spec, dict) or set(spec) - allowed:
            raise ConfigError(src, key, spec, f"a mapping with keys among {sorted(allowed)}")
        columns = [k for k in ("angle_column", "rate_column") if k in spec]
        if len(columns) != 1:
            raise ConfigError(src, key, spec, "exactly one of angle_column and rate_column")
        kind = columns[0].removesuffix("_column")
        column = spec[columns[0]]
        if not isinstance(column, str) or not column:
            raise ConfigError(src, f"{key}.{columns[0]}", column, "a CSV column name")
        units = [u for u, (k, _) in _ENCODER_UNITS.items() if k == kind]
        unit = spec.get("unit")
        if unit not in units:
            raise ConfigError(src, f"{key}.unit", unit, f"one of {units} for a {kind} column")
        pulses = spec.get("pulses_per_revolution")
        if _ENCODER_UNITS[unit][1]:
            if isinstance(pulses, bool) or not isinstance(pulses, int) or pulses < 1:
                raise ConfigError(
                    src,
                    f"{key}.pulses_per_revolution",
                    pulses,
                    f"an integer >= 1 (needed for unit {unit})",
                )
        elif pulses is not None:
            raise ConfigError(src, f"{key}.pulses_per_revolution", pulses, f"none with unit {unit}")
        out.append(EncoderColumn(joint, column, kind, unit, pulses))
    return tuple(out)


def _channels(src: str, raw: Any) -> tuple[ChannelMap, ...]:
    """Validate the ``channels`` mapping."""
    if not isinstance(raw, dict) or not raw:
        raise ConfigError(src, "channels", raw, "a non-empty mapping CSV column -> {name, scale}")
    maps = []
    for column, given in raw.items():
        key = f"channels.{column}"
        spec = {} if given is None else given
        if not isinstance(spec, dict) or set(spec) - {"name", "scale"}:
            raise ConfigError(src, key, spec, "a mapping with optional keys name and scale")
        name = spec.get("name", str(column))
        if not isinstance(name, str) or not name:
            raise ConfigError(src, f"{key}.name", name, "a non-empty string")
        scale = spec.get("scale", 1.0)
        if isinstance(scale, bool) or not isinstance(scale, int | float) or not scale != 0:
            raise ConfigError(src, f"{key}.scale", scale, "a finite non-zero number")
        if not math.isfinite(scale):
            raise ConfigError(src, f"{key}.scale", scale, "a finite non-zero number")
        maps.append(ChannelMap(str(column), name, float(scale)))
    names = [m.name for m in maps]
    dup = next((n for n in names if names.count(n) > 1), None)
    if dup is not None:
        raise ConfigError(src, "channels", dup, "distinct channel names")
    return tuple(maps)


def _read_csv(path: Path, delimiter: str) -> tuple[list[str], NDArray[np.float64], NDArray[Any]]:
    """Read header, numbers (rows x columns) and the file line number of each row.

    The shape is checked before any number is parsed: a header of distinct, non-empty column
    names, at least 2 sample rows (blank lines are skipped), each with as many fields as the
    header.
    """
    src = str(path)
    text = read_text_file(path, what="CSV file")
    lines = text.splitlines()
    if not lines or not lines[0].strip():
        raise InputError(src, "no header line", "a header line and sample rows")
    header = [h.strip() for h in lines[0].split(delimiter)]
    if "" in header or len(set(header)) != len(header):
        blank_or_twice = next(h for h in header if h == "" or header.count(h) > 1)
        raise InputError(
            f"{src}: line 1 (header)",
            blank_or_twice,
            f"distinct non-empty column names separated by {delimiter!r}",
        )
    body = np.array(lines[1:], dtype=str)
    keep = np.flatnonzero(np.char.str_len(np.char.strip(body)) > 0)
    rows = body[keep]
    line_no = np.asarray(keep, dtype=np.int64) + 2
    if line_no.size < 2:
        raise InputError(src, f"{line_no.size} sample rows", "at least 2 sample rows")
    fields = np.char.count(rows, delimiter) + 1
    if (ragged := np.flatnonzero(fields != len(header))).size:
        k = int(ragged[0])
        where = f"{src}: line {line_no[k]}"
        raise InputError(where, f"{fields[k]} fields", f"{len(header)} fields, as the header")
    try:
        data = np.loadtxt(list(rows), delimiter=delimiter, comments=None, ndmin=2, dtype=np.float64)
    except ValueError as exc:
        raise _parse_error(src, header, line_no, rows, delimiter) from exc
    return header, data, line_no


def _parse_error(
    src: str, header: list[str], line_no: NDArray[Any], rows: NDArray[Any], delimiter: str
) -> InputError:
    """An InputError naming the first cell that is not a number (error path only)."""
    for k, row in enumerate(rows.tolist()):
        for j, cell in enumerate(row.split(delimiter)):
            try:
                float(cell)
            except ValueError:
                where = f"{src}: line {line_no[k]}, column {header[j]!r}"
                return InputError(where, cell.strip(), "a number")
    return InputError(src, "unparsable rows", "numeric CSV rows")  # pragma: no cover


def _column(src: str, header: list[str], name: str, role: str) -> int:
    """Index of a column, InputError naming the file and the available columns if missing."""
    if name not in header:
        raise InputError(f"{src}: {role} column", name, f"one of the CSV columns {header}")
    return header.index(name)


def _blocks(n: int, n_block: int, keep_partial: bool) -> NDArray[np.int64]:
    """Block start indices."""
    starts = np.arange(0, n, n_block, dtype=np.int64)
    if not keep_partial and n % n_block:
        starts = starts[:-1]
    return starts


def _encoder_messages(
    cfg: ConvertConfig,
    config_path: str | Path,
    data: NDArray[np.float64],
    i_enc: list[int],
    *,
    t: NDArray[np.float64],
    fs: float,
) -> tuple[NDArray[np.int64], NDArray[np.float64], NDArray[np.float64]]:
    """Rows of the JointState messages and the angle (rad) and rate (rad/s) of every joint there.

    Returns:
        ``(rows, position (rows, joints), velocity (rows, joints))``; no rows without encoders.

    Raises:
        ConfigError: ``encoder_rate_hz`` above the sample rate.
    """
    if not cfg.encoders:
        return np.zeros(0, np.int64), np.zeros((0, 0)), np.zeros((0, 0))
    if cfg.encoder_rate_hz > fs * (1 + cfg.rate_tolerance):
        raise ConfigError(
            str(config_path),
            "encoder_rate_hz",
            cfg.encoder_rate_hz,
            f"at most the sample rate of the CSV, {fs:g} Hz",
        )
    step = max(1, round(fs / cfg.encoder_rate_hz))
    rows = np.arange(0, t.size, step, dtype=np.int64)
    dt = np.diff(t)
    position = np.empty((rows.size, len(cfg.encoders)))
    velocity = np.empty_like(position)
    for j, (enc, col) in enumerate(zip(cfg.encoders, i_enc, strict=True)):
        values = data[:, col] * enc.scale
        if enc.kind == "rate":
            # cumulative trapezoid from the first row (angle 0 there)
            angle = np.concatenate(([0.0], np.cumsum(0.5 * (values[1:] + values[:-1]) * dt)))
            position[:, j] = angle[rows]
            velocity[:, j] = values[rows]
        else:
            position[:, j] = values[rows]
            if rows.size > 1:
                rate = np.diff(position[:, j]) / np.diff(t[rows])
                velocity[:, j] = np.concatenate((rate[:1], rate))
            else:
                velocity[:, j] = 0.0
    return rows, position, velocity


def _write_joint_state(  # noqa: PLR0917 - internal helper
    bag: Any,
    cfg: ConvertConfig,
    stamp: int,
    names: list[str],
    position: NDArray[np.float64],
    velocity: NDArray[np.float64],
    k: int,
) -> None:
    """Write the k-th JointState of the encoders."""
    msg = make_joint_state(stamp, names, position[k], velocity[k], frame_id=cfg.encoder_frame_id)
    bag.write(cfg.encoder_topic, stamp, serialize(msg))


def convert_csv(
    csv_path: str | Path,
    config_path: str | Path,
    out_path: str | Path,
    storage: Storage = "mcap",
) -> ConvertResult:
    """Convert a measured axle-box acceleration CSV into a rosbag2 bag.

    Everything is validated before the bag is created, so a bad input leaves no bag behind.

    Args:
        csv_path: The CSV file (time in s, one column per channel, speed, optional encoder
            columns).
        config_path: The YAML config (schema in the module docstring).
        out_path: Bag folder to create (must not exist).
        storage: ``mcap`` (default) or ``sqlite3``.

    Returns:
        A :class:`ConvertResult`.

    Raises:
        ConfigError: Bad config file, or ``encoder_rate_hz`` above the CSV's sample rate.
        InputError: Bad CSV: a missing time, speed, channel or encoder column, a non-numeric, NaN or
            infinite value, a non-increasing or duplicated time, a time step off the median by
            more than the tolerance, a rate that disagrees with ``sample_rate_hz``, or a negative
            speed (the message names the file, the line, the column and the value).
        BagError: The bag cannot be written (e.g. ``out_path`` exists).
    """
    cfg = load_convert_config(config_path)
    path = Path(csv_path)
    src = str(path)
    header, data, line_no = _read_csv(path, cfg.delimiter)
    i_t = _column(src, header, cfg.time_column, "time")
    i_v = _column(src, header, cfg.speed_column, "speed")
    i_ch = [_column(src, header, m.column, "channel") for m in cfg.channels]
    i_enc = [_column(src, header, e.column, f"encoder {e.joint!r}") for e in cfg.encoders]

    used = [i_t, i_v, *i_ch, *i_enc]
    bad = ~np.isfinite(data[:, used])
    if bad.any():
        row, j = (int(x) for x in np.argwhere(bad)[0])
        where = f"{src}: line {line_no[row]}, column {header[used[j]]!r}"
        raise InputError(where, float(data[row, used[j]]), "a finite number (no NaN/inf rows)")

    t = data[:, i_t]
    dt = np.diff(t)
    tcol = f"column {cfg.time_column!r}"
    if (dup := np.flatnonzero(dt == 0)).size:
        k = int(dup[0]) + 1
        where = f"{src}: line {line_no[k]}, {tcol}"
        raise InputError(where, float(t[k]), f"a time > {float(t[k - 1])!r} s (duplicated time)")
    if (back := np.flatnonzero(dt < 0)).size:
        k = int(back[0]) + 1
        where = f"{src}: line {line_no[k]}, {tcol}"
        raise InputError(where, float(t[k]), f"a time > {float(t[k - 1])!r} s (time must increase)")
    step = float(np.median(dt))
    dev = np.abs(dt - step) / step
    if (off := np.flatnonzero(dev > cfg.rate_tolerance)).size:
        k = int(off[0]) + 1
        where = f"{src}: line {line_no[k]}, {tcol}"
        expected = (
            f"a time step of {step:.6g} s +- {cfg.rate_tolerance:.0%} (uniform sample rate), "
            f"got a step of {dt[k - 1]:.6g} s"
        )
        raise InputError(where, float(t[k]), expected)
    fs_data = (t.size - 1) / float(t[-1] - t[0])
    fs = fs_data
    if cfg.sample_rate_hz is not None:
        if abs(fs_data - cfg.sample_rate_hz) > cfg.rate_tolerance * cfg.sample_rate_hz:
            where = f"{src}: {tcol}"
            expected = f"{cfg.sample_rate_hz:g} Hz (sample_rate_hz of {config_path})"
            raise InputError(where, f"{fs_data:.6g} Hz", expected)
        fs = cfg.sample_rate_hz

    if not MIN_SAMPLE_RATE_HZ <= fs <= MAX_SAMPLE_RATE_HZ:
        raise InputError(
            f"{src}: {tcol}",
            f"a sample rate of {fs:.6g} Hz",
            f"{MIN_SAMPLE_RATE_HZ:g}-{MAX_SAMPLE_RATE_HZ:g} Hz (what the monitor accepts, "
            "docs/decisions.md D43; check the time unit: seconds)",
        )

    v = data[:, i_v] * cfg.speed_scale
    if (neg := np.flatnonzero(~(v >= 0))).size:
        k = int(neg[0])
        where = f"{src}: line {line_no[k]}, column {cfg.speed_column!r}"
        raise InputError(where, float(data[k, i_v]), "a speed >= 0")
    if (fast := np.flatnonzero(v > MAX_SPEED_MPS)).size:
        k = int(fast[0])
        where = f"{src}: line {line_no[k]}, column {cfg.speed_column!r}"
        raise InputError(
            where,
            float(data[k, i_v]),
            f"a speed x speed_scale ({cfg.speed_scale:g}) of at most {MAX_SPEED_MPS:g} m/s "
            "(the fastest trains run about 100 m/s; km/h needs speed_scale 1/3.6)",
        )

    # Stamps in nanoseconds, checked in float before the integer conversion (an int64 overflow
    # would wrap silently): every one in [0, 2**31) s, the range of builtin_interfaces/Time.
    stamp_s = cfg.start_time_s + t
    if (out := np.flatnonzero(~((stamp_s >= 0) & (stamp_s < _MAX_STAMP_S)))).size:
        k = int(out[0])
        where = f"{src}: line {line_no[k]}, {tcol}"
        expected = (
            f"a time in [{-cfg.start_time_s!r}, {_MAX_STAMP_S - cfg.start_time_s!r}) s: "
            f"start_time_s ({cfg.start_time_s!r} s) + time is a stamp in [0, 2**31) s"
        )
        raise InputError(where, float(t[k]), expected)
    start_ns = round(cfg.start_time_s * _NS_PER_S)
    stamps = start_ns + np.round(t * _NS_PER_S).astype(np.int64)

    if cfg.block_samples is not None:
        n_block = cfg.block_samples
    else:
        n_block = round(cfg.block_s * fs)
        if n_block < 1:
            raise ConfigError(str(config_path), "block_s", cfg.block_s, f">= 1/{fs:g} s")
    encoder = _encoder_messages(cfg, config_path, data, i_enc, t=t, fs=fs)
    encoder_rate = fs / max(1, round(fs / cfg.encoder_rate_hz))
    starts = _blocks(t.size, n_block, cfg.keep_partial_block)
    if starts.size == 0:
        raise InputError(src, f"{t.size} samples", f">= block_samples ({n_block}) samples")
    stops = np.minimum(starts + n_block, t.size)
    counts = stops - starts
    mean_v = np.add.reduceat(v, starts) / counts
    dist = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * dt))) + cfg.start_distance_m
    scales = np.array([m.scale for m in cfg.channels])
    with np.errstate(over="ignore"):
        acc = (data[:, i_ch] * scales).T.astype(np.float32)  # (channels, samples), m/s^2
    # The finite check above saw float64 cells; a cell (x scale) beyond float32's range
    # (3.4e38) becomes inf in the bag: checked again after the conversion.
    if (bad32 := np.argwhere(~np.isfinite(acc))).size:
        j, row = (int(x) for x in bad32[0])
        m = cfg.channels[j]
        where = f"{src}: line {line_no[row]}, column {m.column!r}"
        expected = (
            f"a value x scale ({m.scale:g}) within float32 range, |a| <= "
            f"{float(np.finfo(np.float32).max):.4g} m/s^2 (the bag stores float32)"
        )
        raise InputError(where, float(data[row, i_ch[j]]), expected)
    if not (np.isfinite(mean_v).all() and np.isfinite(dist).all()):
        raise InputError(  # not reachable with the speed bound above; kept as the last guard
            f"{src}: column {cfg.speed_column!r}", "a speed or distance that overflows", "finite"
        )
    names = [m.name for m in cfg.channels]

    rows, position, velocity = encoder
    rows = rows[rows < int(stops[-1])]  # the rows converted
    joints = [e.joint for e in cfg.encoders]
    with staged_directory(out_path) as staged, open_writer(staged, storage) as bag:
        bag.add_topic(cfg.topic, AXLEBOX_TYPE, QOS_SAMPLES)
        bag.add_topic(cfg.speed_topic, TWIST_STAMPED_TYPE, QOS_SAMPLES)
        if rows.size:
            bag.add_topic(cfg.encoder_topic, JOINT_STATE_TYPE, QOS_SAMPLES)
        j = 0
        for b, (i0, i1) in enumerate(zip(starts.tolist(), stops.tolist(), strict=True)):
            stamp = int(stamps[i0])
            while j < rows.size and rows[j] <= i0:  # in receive order: encoders up to the block
                _write_joint_state(bag, cfg, int(stamps[rows[j]]), joints, position, velocity, j)
                j += 1
            block = make_axlebox_block(
                names,
                acc[:, i0:i1],
                fs,
                stamp,
                speed_mps=float(mean_v[b]),
                distance_m=float(dist[i0]),
                frame_id=cfg.frame_id,
            )
            bag.write(cfg.topic, stamp, serialize(block))
            speed = make_twist_stamped(stamp, float(mean_v[b]))
            bag.write(cfg.speed_topic, stamp, serialize(speed))
        for k in range(j, rows.size):  # the last block's rows after its first
            _write_joint_state(bag, cfg, int(stamps[rows[k]]), joints, position, velocity, k)

    return ConvertResult(
        path=Path(out_path),
        n_samples=int(stops[-1]),
        n_blocks=int(starts.size),
        samples_per_block=int(n_block),
        sample_rate_hz=float(fs),
        channels=tuple(names),
        duration_s=float(t[-1] - t[0]),
        n_encoder=int(rows.size),
        encoder_rate_hz=encoder_rate if rows.size else 0.0,
    )
