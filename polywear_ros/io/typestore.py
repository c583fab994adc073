"""The project's rosbags type store: ROS 2 Jazzy types plus the seven polywear_msgs messages.

No rclpy here: messages are rosbags dataclasses, serialized to and from CDR bytes by rosbags, so
bags can be read and written offline. The ``.msg`` files are looked up, in this order, in every
``<prefix>/share/polywear_msgs/msg/`` of ``AMENT_PREFIX_PATH`` (an installed interface package)
and then in the source tree (``msg/`` beside the ``polywear_ros`` package folder).

The ``make_*`` helpers build message objects from numpy arrays and plain numbers; times are
integer nanoseconds since the epoch (``stamp_ns``), everything else SI as in
docs/architecture.md 5.2.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
from rosbags.serde import SerdeError
from rosbags.typesys import Stores, TypesysError, get_types_from_msg
from rosbags.typesys import get_typestore as _rb_store

from polywear_ros.core.errors import BagError, InputError, MessageTypeError
from polywear_ros.core.paths import REPO_ROOT

if TYPE_CHECKING:
    from collections.abc import Iterable, Mapping, Sequence

    from numpy.typing import ArrayLike, NDArray
    from rosbags.typesys.store import Typestore

__all__ = [
    "AXLEBOX_TYPE",
    "ENCODER_TOPIC",
    "JOINT_STATE_TYPE",
    "MSG_PACKAGE",
    "POLYWEAR_TYPES",
    "TWIST_STAMPED_TYPE",
    "AxleBoxBlock",
    "decode_axlebox",
    "decode_joint_state",
    "deserialize",
    "find_msg_dir",
    "get_typestore",
    "make_acceleration_comparison",
    "make_axlebox_block",
    "make_contact_state",
    "make_header",
    "make_joint_state",
    "make_oor_profile",
    "make_reprofiling_alert",
    "make_track_irregularity",
    "make_twist_stamped",
    "make_wear_increment",
    "msgdef",
    "serialize",
    "stamp_to_ns",
]

MSG_PACKAGE = "polywear_msgs"
"""Name of the interface package (folder ``msg/`` of the repository)."""

POLYWEAR_TYPES: tuple[str, ...] = (
    "AccelerationComparison",
    "AxleBoxAcceleration",
    "ContactState",
    "OorProfile",
    "ReprofilingAlert",
    "TrackIrregularity",
    "WearIncrement",
)
"""Short names of the seven polywear_msgs messages."""

AXLEBOX_TYPE = f"{MSG_PACKAGE}/msg/AxleBoxAcceleration"
TWIST_STAMPED_TYPE = "geometry_msgs/msg/TwistStamped"
JOINT_STATE_TYPE = "sensor_msgs/msg/JointState"

ENCODER_TOPIC = "/polywear/vehicle/joint_states"
"""Topic of the axle encoders: ``sensor_msgs/JointState``, one joint per axle (``axle<N>``),
``position`` the axle's unwrapped rotation angle in rad, ``velocity`` in rad/s (the one
definition: the demo-bag generator, ``polywear bag convert``, ``polywear analyze`` and the nodes
import it)."""

_NS_PER_S = 1_000_000_000
_SOURCE_MSG_DIR = REPO_ROOT / "msg"


def _candidate_msg_dirs() -> list[Path]:
    """Folders that may hold the polywear_msgs ``.msg`` files, in lookup order."""
    dirs = [
        Path(prefix) / "share" / MSG_PACKAGE / "msg"
        for prefix in os.environ.get("AMENT_PREFIX_PATH", "").split(os.pathsep)
        if prefix
    ]
    dirs.append(_SOURCE_MSG_DIR)
    return dirs


def find_msg_dir() -> Path:
    """Find the folder holding all seven polywear_msgs ``.msg`` files.

    Returns:
        The first folder, in the order of the module docstring, that has every ``.msg`` file.

    Raises:
        MessageTypeError: No searched folder has all seven files.
    """
    searched = _candidate_msg_dirs()
    for folder in searched:
        if all((folder / f"{name}.msg").is_file() for name in POLYWEAR_TYPES):
            return folder
    where = ", ".join(str(x) for x in searched)
    msg = f"{MSG_PACKAGE}: the .msg files were not found (searched {where})"
    raise MessageTypeError(msg)


@lru_cache(maxsize=1)
def get_typestore() -> Typestore:
    """Return the ROS 2 Jazzy type store with the polywear_msgs types registered.

    The standard Jazzy types (std_msgs, builtin_interfaces, geometry_msgs, sensor_msgs,
    diagnostic_msgs, rosgraph_msgs, ...) come with rosbags. The store is built once per process
    and shared: do not register further types in it.

    Returns:
        A rosbags ``Typestore``.

    Raises:
        MessageTypeError: The ``.msg`` files are missing or do not parse.
    """
    folder = find_msg_dir()
    store = _rb_store(Stores.ROS2_JAZZY)
    types: dict[str, Any] = {}
    for name in POLYWEAR_TYPES:
        path = folder / f"{name}.msg"
        try:
            text = path.read_text("utf-8")
            types.update(get_types_from_msg(text, f"{MSG_PACKAGE}/msg/{name}"))
            if _APPENDED_MARK in text:  # the definition before its appended fields (D44)
                legacy = text.split(_APPENDED_MARK, 1)[0]
                types.update(get_types_from_msg(legacy, f"{_LEGACY_PACKAGE}/msg/{name}"))
        except (OSError, TypesysError) as exc:
            msg = f"{path}: cannot load message definition: {exc}"
            raise MessageTypeError(msg) from exc
    try:
        store.register(types)
    except TypesysError as exc:
        msg = f"{folder}: cannot register {MSG_PACKAGE} types: {exc}"
        raise MessageTypeError(msg) from exc
    return store


_APPENDED_MARK = "# --- appended fields"
"""A ``.msg`` line after which every field was added later: records written before (older
bags) end there, and :func:`deserialize` reads them with the appended fields at their
defaults (NaN, empty arrays, empty strings)."""

_LEGACY_PACKAGE = f"{MSG_PACKAGE}_before_appended"


def _from_legacy(raw: bytes | memoryview, typename: str, store: Typestore) -> Any:
    """A record of the definition before its appended fields, as the current type."""
    pkg, _, name = typename.partition("/msg/")
    legacy_name = f"{_LEGACY_PACKAGE}/msg/{name}"
    if pkg != MSG_PACKAGE or legacy_name not in store.fielddefs:
        return None
    try:
        old = store.deserialize_cdr(raw, legacy_name)
    except (SerdeError, IndexError, ValueError):
        return None
    values = []
    for field, (kind, spec) in store.fielddefs[typename][1]:
        if hasattr(old, field):
            values.append(getattr(old, field))
        elif kind.name == "BASE" and str(spec[0]) == "string":
            values.append("")
        elif kind.name == "BASE":
            values.append(math.nan if str(spec[0]).startswith("float") else 0)
        else:  # a sequence
            values.append(np.zeros(0, dtype=np.float64))
    return store.types[typename](*values)


def _check_known(msgtype: str, store: Typestore) -> None:
    """Raise MessageTypeError when ``msgtype`` is not in ``store``."""
    if msgtype not in store.fielddefs:
        msg = (
            f"unknown message type {msgtype!r} (known: the ROS 2 Jazzy standard types and "
            f"{MSG_PACKAGE}/msg/{{{','.join(POLYWEAR_TYPES)}}})"
        )
        raise MessageTypeError(msg)


def msgdef(typename: str) -> tuple[str, str]:
    """Message definition text of a type in ros2msg form, as rosbag2 stores it in a bag.

    Args:
        typename: Full type name, e.g. ``"polywear_msgs/msg/AxleBoxAcceleration"``.

    Returns:
        ``(definition, rihs01_hash)``: the concatenated ``.msg`` text of the type and of its
        dependencies (separated by ``MSG:`` lines), and its REP-2011 type hash.

    Raises:
        MessageTypeError: The type is unknown.
    """
    store = get_typestore()
    _check_known(typename, store)
    text, _ = store.generate_msgdef(typename, ros_version=2)
    return text, store.hash_rihs01(typename)


def serialize(message: object, typename: str | None = None) -> bytes:
    """Serialize a rosbags message object to CDR (little endian, as rclpy does here).

    Args:
        message: A message object built with the ``make_*`` helpers or the store's classes.
        typename: Type name; by default the object's ``__msgtype__``.

    Returns:
        The CDR bytes, with their 4-byte encapsulation header.

    Raises:
        MessageTypeError: The type is unknown.
        InputError: A field does not fit its declared type.
    """
    store = get_typestore()
    name = str(typename or getattr(message, "__msgtype__", ""))
    _check_known(name, store)
    try:
        return bytes(store.serialize_cdr(message, name, little_endian=True))
    except (AttributeError, TypeError, ValueError, SerdeError, OverflowError) as exc:
        raise InputError(
            f"{name} message", type(message).__name__, f"valid fields ({exc})"
        ) from exc


def deserialize(raw: bytes | memoryview, typename: str) -> Any:
    """Deserialize CDR bytes to a rosbags message object.

    Primitive arrays come back as numpy arrays viewing ``raw`` (no copy). A record of a type
    whose definition has appended fields (``# --- appended fields``), written before they
    were added (an older bag), is read with them at their defaults (NaN, empty, "").

    Args:
        raw: CDR bytes with their encapsulation header.
        typename: Full type name.

    Returns:
        The message object.

    Raises:
        MessageTypeError: The type is unknown.
        BagError: The bytes are not a valid CDR message of that type.
    """
    store = get_typestore()
    _check_known(typename, store)
    try:
        return store.deserialize_cdr(raw, typename)
    except (SerdeError, IndexError, ValueError) as exc:
        older = _from_legacy(raw, typename, store)
        if older is not None:
            return older
        msg = f"cannot deserialize {len(raw)} bytes as {typename}: {exc}"
        raise BagError(msg) from exc


def _stamp(stamp_ns: int) -> Any:
    """builtin_interfaces/Time from integer nanoseconds since the epoch (>= 0)."""
    if isinstance(stamp_ns, bool) or not isinstance(stamp_ns, int | np.integer):
        raise InputError("stamp_ns", stamp_ns, "an integer number of nanoseconds")
    sec, nanosec = divmod(int(stamp_ns), _NS_PER_S)
    if not 0 <= sec < 2**31:
        raise InputError("stamp_ns", stamp_ns, "0 <= stamp_ns < 2**31 s (int32 seconds)")
    time_cls = get_typestore().types["builtin_interfaces/msg/Time"]
    return time_cls(sec=sec, nanosec=nanosec)


def make_header(stamp_ns: int, frame_id: str = "") -> Any:
    """Build a std_msgs/Header.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        frame_id: Frame id.

    Returns:
        The header object.

    Raises:
        InputError: ``stamp_ns`` is not a non-negative integer that fits int32 seconds.
    """
    return get_typestore().types["std_msgs/msg/Header"](stamp=_stamp(stamp_ns), frame_id=frame_id)


def stamp_to_ns(header: Any) -> int:
    """Nanoseconds since the epoch of a std_msgs/Header (rosbags object)."""
    return int(header.stamp.sec) * _NS_PER_S + int(header.stamp.nanosec)


def _vec(name: str, values: ArrayLike, dtype: type[np.floating[Any]]) -> NDArray[Any]:
    """A contiguous 1-D array of ``dtype`` (the form rosbags serializes)."""
    arr = np.ascontiguousarray(values, dtype=dtype)
    if arr.ndim != 1:
        raise InputError(name, f"array of shape {arr.shape}", "a 1-D array")
    return arr


def _same_length(names: Sequence[str], arrays: Iterable[NDArray[Any]]) -> None:
    """Raise InputError unless all arrays have the length of the first."""
    arrs = list(arrays)
    for name, arr in zip(names[1:], arrs[1:], strict=True):
        if arr.size != arrs[0].size:
            raise InputError(name, f"{arr.size} values", f"{arrs[0].size} values, as {names[0]}")


def make_axlebox_block(
    channels: Sequence[str],
    data: ArrayLike,
    sample_rate_hz: float,
    stamp_ns: int,
    *,
    speed_mps: float = math.nan,
    distance_m: float = math.nan,
    frame_id: str = "",
) -> Any:
    """Build a polywear_msgs/AxleBoxAcceleration block.

    Args:
        channels: Channel names, one per row of ``data`` (e.g. ``axle1_left_z``).
        data: Samples, shape (n_channels, samples_per_channel), m/s^2 (stored as float32,
            channel-major).
        sample_rate_hz: Sample rate, Hz (> 0).
        stamp_ns: Time of the first sample, ns since the epoch.
        speed_mps: Block-mean speed, m/s (NaN if unknown).
        distance_m: Running distance at the first sample, m (NaN if unknown).
        frame_id: Header frame id.

    Returns:
        The message object.

    Raises:
        InputError: Shapes disagree, the rate is not > 0 or the stamp is invalid.
    """
    arr = np.asarray(data, dtype=np.float32)
    if arr.ndim == 1 and len(channels) == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[0] != len(channels):
        raise InputError(
            "data", f"array of shape {arr.shape}", f"shape ({len(channels)}, samples_per_channel)"
        )
    if not (math.isfinite(sample_rate_hz) and sample_rate_hz > 0):
        raise InputError("sample_rate_hz", sample_rate_hz, "a finite number > 0")
    cls = get_typestore().types[AXLEBOX_TYPE]
    return cls(
        header=make_header(stamp_ns, frame_id),
        channels=[str(x) for x in channels],
        sample_rate_hz=float(sample_rate_hz),
        samples_per_channel=int(arr.shape[1]),
        data=np.ascontiguousarray(arr).reshape(-1),
        speed_mps=float(speed_mps),
        distance_m=float(distance_m),
    )


@dataclass(frozen=True)
class AxleBoxBlock:
    """An AxleBoxAcceleration block as arrays.

    Attributes:
        stamp_ns: Time of the first sample, ns since the epoch.
        frame_id: Header frame id.
        channels: Channel names.
        sample_rate_hz: Sample rate, Hz.
        data: Samples, float32, shape (n_channels, samples_per_channel), m/s^2 (read-only view
            of the message bytes when decoded).
        speed_mps: Block-mean speed, m/s (NaN if unknown).
        distance_m: Running distance at the first sample, m (NaN if unknown).
    """

    stamp_ns: int
    frame_id: str
    channels: tuple[str, ...]
    sample_rate_hz: float
    data: NDArray[np.float32]
    speed_mps: float
    distance_m: float


def decode_axlebox(raw: bytes | memoryview) -> AxleBoxBlock:
    """Decode AxleBoxAcceleration CDR bytes to an :class:`AxleBoxBlock` (no sample copy).

    Args:
        raw: CDR bytes of one polywear_msgs/AxleBoxAcceleration.

    Returns:
        The block.

    Raises:
        BagError: The bytes do not decode, or ``data`` does not hold
            ``len(channels) * samples_per_channel`` samples.
    """
    msg = deserialize(raw, AXLEBOX_TYPE)
    n_ch, n_s = len(msg.channels), int(msg.samples_per_channel)
    data = np.frombuffer(msg.data, dtype=np.float32)
    if data.size != n_ch * n_s:
        text = (
            f"{AXLEBOX_TYPE}: data has {data.size} samples, expected "
            f"{n_ch} channels x {n_s} samples_per_channel"
        )
        raise BagError(text)
    return AxleBoxBlock(
        stamp_ns=stamp_to_ns(msg.header),
        frame_id=msg.header.frame_id,
        channels=tuple(msg.channels),
        sample_rate_hz=float(msg.sample_rate_hz),
        data=data.reshape(n_ch, n_s),
        speed_mps=float(msg.speed_mps),
        distance_m=float(msg.distance_m),
    )


def make_twist_stamped(stamp_ns: int, speed_mps: float, frame_id: str = "base_link") -> Any:
    """Build a geometry_msgs/TwistStamped carrying the vehicle speed in ``twist.linear.x``.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        speed_mps: Forward speed, m/s.
        frame_id: Header frame id.

    Returns:
        The message object.
    """
    types = get_typestore().types
    vec = types["geometry_msgs/msg/Vector3"]
    twist = types["geometry_msgs/msg/Twist"](
        linear=vec(x=float(speed_mps), y=0.0, z=0.0), angular=vec(x=0.0, y=0.0, z=0.0)
    )
    return types[TWIST_STAMPED_TYPE](header=make_header(stamp_ns, frame_id), twist=twist)


def make_joint_state(
    stamp_ns: int,
    names: Sequence[str],
    position_rad: ArrayLike,
    velocity_radps: ArrayLike | None = None,
    frame_id: str = "",
) -> Any:
    """Build a sensor_msgs/JointState of the axle encoders (:data:`ENCODER_TOPIC`).

    Args:
        stamp_ns: Stamp, ns since the epoch.
        names: Joint names, one per axle (e.g. ``axle1``).
        position_rad: Rotation angle of every joint, rad (unwrapped).
        velocity_radps: Rotation rate of every joint, rad/s; None leaves ``velocity`` empty
            (allowed by sensor_msgs/JointState).
        frame_id: Header frame id.

    Returns:
        The message object (``effort`` empty).

    Raises:
        InputError: ``position_rad`` (or ``velocity_radps``) not one finite value per name, or
            a bad stamp.
    """
    pos = _vec("position_rad", position_rad, np.float64)
    if pos.size != len(names):
        raise InputError("position_rad", f"{pos.size} values", f"one per name ({len(names)})")
    if not np.all(np.isfinite(pos)):
        raise InputError("position_rad", pos.tolist(), "finite angles (rad)")
    vel = np.zeros(0, dtype=np.float64)
    if velocity_radps is not None:
        vel = _vec("velocity_radps", velocity_radps, np.float64)
        if vel.size != len(names):
            raise InputError("velocity_radps", f"{vel.size} values", f"one per name ({len(names)})")
    cls = get_typestore().types[JOINT_STATE_TYPE]
    return cls(
        header=make_header(stamp_ns, frame_id),
        name=[str(x) for x in names],
        position=pos,
        velocity=vel,
        effort=np.zeros(0, dtype=np.float64),
    )


def decode_joint_state(
    raw: bytes | memoryview,
) -> tuple[int, tuple[str, ...], NDArray[np.float64], NDArray[np.float64]]:
    """Decode sensor_msgs/JointState CDR bytes (the axle encoders, :data:`ENCODER_TOPIC`).

    Args:
        raw: CDR bytes of one sensor_msgs/JointState.

    Returns:
        ``(stamp_ns, names, position_rad, velocity_radps)``: the header stamp (ns since the
        epoch), the joint names, the angles (rad) and the rates (rad/s; empty when the message
        has none). The arrays view ``raw`` (read-only, no copy).

    Raises:
        BagError: The bytes do not decode, or ``position`` (or a non-empty ``velocity``) does
            not hold one value per name.
    """
    msg = deserialize(raw, JOINT_STATE_TYPE)
    names = tuple(str(x) for x in msg.name)
    pos = np.asarray(msg.position, dtype=np.float64)
    vel = np.asarray(msg.velocity, dtype=np.float64)
    if pos.size != len(names) or vel.size not in {0, len(names)}:
        text = (
            f"{JOINT_STATE_TYPE}: {len(names)} names with {pos.size} positions and "
            f"{vel.size} velocities, expected one position (and none or one velocity) per name"
        )
        raise BagError(text)
    return stamp_to_ns(msg.header), names, pos, vel


def make_track_irregularity(
    stamp_ns: int,
    *,
    start_distance_m: float,
    spacing_m: float,
    vertical_left_m: ArrayLike,
    vertical_right_m: ArrayLike,
    lateral_left_m: ArrayLike,
    lateral_right_m: ArrayLike,
    frame_id: str = "",
) -> Any:
    """Build a polywear_msgs/TrackIrregularity block.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        start_distance_m: Track position of the first sample, m.
        spacing_m: Distance between samples, m (> 0).
        vertical_left_m: Vertical irregularity of the left rail, m.
        vertical_right_m: Vertical irregularity of the right rail, m.
        lateral_left_m: Lateral irregularity of the left rail, m.
        lateral_right_m: Lateral irregularity of the right rail, m.
        frame_id: Header frame id.

    Returns:
        The message object.

    Raises:
        InputError: The four arrays differ in length or the spacing is not > 0.
    """
    if not (math.isfinite(spacing_m) and spacing_m > 0):
        raise InputError("spacing_m", spacing_m, "a finite number > 0")
    names = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
    arrs = [
        _vec(n, v, np.float32)
        for n, v in zip(
            names, (vertical_left_m, vertical_right_m, lateral_left_m, lateral_right_m), strict=True
        )
    ]
    _same_length(names, arrs)
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/TrackIrregularity"]
    return cls(make_header(stamp_ns, frame_id), float(start_distance_m), float(spacing_m), *arrs)


_CONTACT_ARRAYS = (
    "rolling_angle_rad",
    "normal_force_n",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin_1pm",
    "semi_axis_a_m",
    "semi_axis_b_m",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
)


def make_contact_state(
    stamp_ns: int,
    wheel_id: str,
    *,
    sample_rate_hz: float,
    speed_mps: float,
    nominal_radius_m: float,
    arrays: Mapping[str, ArrayLike],
    frame_id: str = "",
) -> Any:
    """Build a polywear_msgs/ContactState block.

    Args:
        stamp_ns: Stamp of the first sample, ns since the epoch.
        wheel_id: Wheel id, e.g. ``"1L"``.
        sample_rate_hz: Sample rate, Hz.
        speed_mps: Speed, m/s.
        nominal_radius_m: Nominal rolling radius, m.
        arrays: The ten per-sample arrays by field name (``rolling_angle_rad``,
            ``normal_force_n``, ``creepage_longitudinal``, ``creepage_lateral``, ``spin_1pm``,
            ``semi_axis_a_m``, ``semi_axis_b_m``, ``kalker_c11``, ``kalker_c22``,
            ``kalker_c23``), equal lengths.
        frame_id: Header frame id.

    Returns:
        The message object.

    Raises:
        InputError: A field is missing or unknown, or lengths differ.
    """
    if set(arrays) != set(_CONTACT_ARRAYS):
        raise InputError("arrays", sorted(arrays), f"exactly the fields {list(_CONTACT_ARRAYS)}")
    arrs = [_vec(n, arrays[n], np.float64) for n in _CONTACT_ARRAYS]
    _same_length(_CONTACT_ARRAYS, arrs)
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/ContactState"]
    return cls(
        make_header(stamp_ns, frame_id),
        wheel_id,
        float(sample_rate_hz),
        float(speed_mps),
        float(nominal_radius_m),
        *arrs,
    )


def make_wear_increment(
    stamp_ns: int,
    wheel_id: str,
    *,
    wear_model: str,
    rolling_angle_rad: ArrayLike,
    wear_depth_m: ArrayLike,
    frame_id: str = "",
) -> Any:
    """Build a polywear_msgs/WearIncrement.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        wheel_id: Wheel id, e.g. ``"1L"``.
        wear_model: ``brr``, ``kth``, ``usfd`` or ``zobory`` (optionally with ``/method``).
        rolling_angle_rad: Rolling angle of each passage, rad.
        wear_depth_m: Removed depth of each passage, m.
        frame_id: Header frame id.

    Returns:
        The message object.

    Raises:
        InputError: The arrays differ in length.
    """
    names = ("rolling_angle_rad", "wear_depth_m")
    arrs = [
        _vec(n, v, np.float64)
        for n, v in zip(names, (rolling_angle_rad, wear_depth_m), strict=True)
    ]
    _same_length(names, arrs)
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/WearIncrement"]
    return cls(make_header(stamp_ns, frame_id), wheel_id, wear_model, *arrs)


def make_oor_profile(
    stamp_ns: int,
    wheel_id: str,
    source: str,
    radius_deviation_m: ArrayLike,
    order_level_db: ArrayLike,
    *,
    iteration: int = 0,
    distance_m: float = math.nan,
    nominal_radius_m: float = math.nan,
    runout_m: float = math.nan,
    dominant_order: int = 0,
    frame_id: str = "",
    runout_lower_m: float = math.nan,
    runout_upper_m: float = math.nan,
    level_lower_db: ArrayLike = (),
    level_upper_db: ArrayLike = (),
    interval_confidence: float = math.nan,
) -> Any:
    """Build a polywear_msgs/OorProfile.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        wheel_id: Wheel id.
        source: ``simulated``, ``measured`` or ``estimated``.
        radius_deviation_m: Radius deviation over one turn, m.
        order_level_db: Levels of orders 1..len, dB re 1 um.
        iteration: Prediction iteration.
        distance_m: Running distance, m.
        nominal_radius_m: Nominal radius, m.
        runout_m: Radius run-out, m.
        dominant_order: Dominant order.
        frame_id: Header frame id.
        runout_lower_m: Lower bound of the run-out's interval, m (NaN: none).
        runout_upper_m: Upper bound, m.
        level_lower_db: Lower level bounds of orders 1..len, dB re 1 um (empty: none).
        level_upper_db: Upper level bounds, dB re 1 um.
        interval_confidence: Two-sided confidence of the intervals (NaN: none).

    Returns:
        The message object.
    """
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/OorProfile"]
    return cls(
        make_header(stamp_ns, frame_id),
        wheel_id,
        source,
        int(iteration),
        float(distance_m),
        float(nominal_radius_m),
        _vec("radius_deviation_m", radius_deviation_m, np.float64),
        _vec("order_level_db", order_level_db, np.float64),
        float(runout_m),
        int(dominant_order),
        float(runout_lower_m),
        float(runout_upper_m),
        _vec("level_lower_db", level_lower_db, np.float64),
        _vec("level_upper_db", level_upper_db, np.float64),
        float(interval_confidence),
    )


def make_reprofiling_alert(
    stamp_ns: int,
    wheel_id: str,
    level: int,
    reason: str,
    *,
    runout_m: float = math.nan,
    runout_limit_m: float = math.nan,
    dominant_order: int = 0,
    dominant_order_level_db: float = math.nan,
    speed_mps: float = math.nan,
    distance_to_limit_m: float = math.nan,
    source: str = "",
    frame_id: str = "",
    speed_min_mps: float = math.nan,
    speed_max_mps: float = math.nan,
    effective_radius_m: float = math.nan,
    effective_radius_std_m: float = math.nan,
    runout_lower_m: float = math.nan,
    runout_upper_m: float = math.nan,
    dominant_order_level_lower_db: float = math.nan,
    dominant_order_level_upper_db: float = math.nan,
    interval_confidence: float = math.nan,
    model_id: str = "",
) -> Any:
    """Build a polywear_msgs/ReprofilingAlert.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        wheel_id: Wheel id.
        level: ``OK=0``, ``WARN=1``, ``ERROR=2`` or ``STALE=3``.
        reason: Human-readable reason.
        runout_m: Run-out, m.
        runout_limit_m: Run-out limit, m.
        dominant_order: Dominant order.
        dominant_order_level_db: Its level, dB re 1 um.
        speed_mps: Speed, m/s.
        distance_to_limit_m: Distance left until the limit, m (NaN if unknown).
        source: Source of the OOR estimate.
        frame_id: Header frame id.
        speed_min_mps: Lowest speed of the estimate's window, m/s.
        speed_max_mps: Highest speed of the estimate's window, m/s.
        effective_radius_m: Effective rolling radius of the wheel's axle, m (NaN unknown).
        effective_radius_std_m: Its 1-sigma, m.
        runout_lower_m: Lower bound of the run-out's interval, m (NaN: none).
        runout_upper_m: Upper bound, m.
        dominant_order_level_lower_db: Lower bound of the dominant order's level, dB re 1 um.
        dominant_order_level_upper_db: Upper bound, dB re 1 um.
        interval_confidence: Two-sided confidence of the intervals (NaN: none).
        model_id: The calibrated model's identified values ("" the configured model).

    Returns:
        The message object.

    Raises:
        InputError: ``level`` is not 0..3.
    """
    if level not in {0, 1, 2, 3}:
        raise InputError("level", level, "0 (OK), 1 (WARN), 2 (ERROR) or 3 (STALE)")
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/ReprofilingAlert"]
    return cls(
        make_header(stamp_ns, frame_id),
        wheel_id,
        int(level),
        reason,
        float(runout_m),
        float(runout_limit_m),
        int(dominant_order),
        float(dominant_order_level_db),
        float(speed_mps),
        float(speed_min_mps),
        float(speed_max_mps),
        float(distance_to_limit_m),
        source,
        float(effective_radius_m),
        float(effective_radius_std_m),
        float(runout_lower_m),
        float(runout_upper_m),
        float(dominant_order_level_lower_db),
        float(dominant_order_level_upper_db),
        float(interval_confidence),
        str(model_id),
    )


def make_acceleration_comparison(
    stamp_ns: int,
    channel: str,
    *,
    speed_mps: float,
    measured_rms_mps2: float,
    simulated_rms_mps2: float,
    band_center_hz: ArrayLike,
    measured_band_db: ArrayLike,
    simulated_band_db: ArrayLike,
    correlation: float,
    frame_id: str = "",
    reference_source: str = "",
    reference_speed_mps: float = float("nan"),
    k_sigma: float = float("nan"),
    band_kind: Sequence[str] = (),
    band_label: Sequence[str] = (),
    reference_spread_db: ArrayLike = (),
    band_z: ArrayLike = (),
    band_excess_db: ArrayLike = (),
    band_z_relative: ArrayLike = (),
    band_above: Sequence[bool] = (),
) -> Any:
    """Build a polywear_msgs/AccelerationComparison.

    Args:
        stamp_ns: Stamp, ns since the epoch.
        channel: Channel name.
        speed_mps: Speed, m/s.
        measured_rms_mps2: Measured RMS, m/s^2.
        simulated_rms_mps2: Simulated RMS, m/s^2.
        band_center_hz: One-third octave band centres, Hz.
        measured_band_db: Measured band levels, dB re 1 m/s^2.
        simulated_band_db: Simulated band levels, dB re 1 m/s^2.
        correlation: Correlation coefficient.
        frame_id: Header frame id.
        reference_source: What made the reference spread (docs/decisions.md D41; empty: none).
        reference_speed_mps: Speed of the reference, m/s.
        k_sigma: Upper edge of the spread, in spreads.
        band_kind: Per band ``third_octave`` / ``order`` (empty: no reference spread).
        band_label: Per band label.
        reference_spread_db: Per band reference spread, dB.
        band_z: Per band z.
        band_excess_db: Per band excess over the spread's upper edge, dB.
        band_z_relative: Per band cross-channel z.
        band_above: Per band flag.

    Returns:
        The message object.

    Raises:
        InputError: The band arrays differ in length.
    """
    names = ("band_center_hz", "measured_band_db", "simulated_band_db")
    arrs = [
        _vec(n, v, np.float64)
        for n, v in zip(names, (band_center_hz, measured_band_db, simulated_band_db), strict=True)
    ]
    _same_length(names, arrs)
    cls = get_typestore().types[f"{MSG_PACKAGE}/msg/AccelerationComparison"]
    return cls(
        make_header(stamp_ns, frame_id),
        channel,
        float(speed_mps),
        float(measured_rms_mps2),
        float(simulated_rms_mps2),
        *arrs,
        float(correlation),
        str(reference_source),
        float(reference_speed_mps),
        float(k_sigma),
        [str(x) for x in band_kind],
        [str(x) for x in band_label],
        *(
            _vec(n, v, np.float64)
            for n, v in (
                ("reference_spread_db", reference_spread_db),
                ("band_z", band_z),
                ("band_excess_db", band_excess_db),
                ("band_z_relative", band_z_relative),
            )
        ),
        np.asarray([bool(x) for x in band_above], dtype=np.bool_),
    )
