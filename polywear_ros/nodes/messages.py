"""Message conversion of the nodes: polywear messages <-> numpy arrays and library dataclasses.

The one place where the nodes turn a received message into the arrays the library takes and a
library result into the message they publish. Array fields are converted without a copy where
rclpy allows it: a received ``float64[]`` field is an ``array.array('d')`` that numpy views in
place (:func:`as_float64`), and a field is set from the bytes of a numpy array
(:func:`to_array_d`, :func:`to_array_f`), which rclpy takes without a per-element check.
Message classes by type name (bag replay and record) are in :mod:`polywear_ros.nodes.msgtypes`.
"""

from __future__ import annotations

import array
import math
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
import numpy.typing as npt
from builtin_interfaces.msg import Time
from polywear_msgs.msg import (
    AccelerationComparison,
    AxleBoxAcceleration,
    ContactState,
    OorProfile,
    ReprofilingAlert,
    TrackIrregularity,
    WearIncrement,
)

from polywear_ros.core.bounds import (
    MAX_CHANNEL_NAME_CHARS,
    MAX_SAMPLES_PER_BLOCK,
    MAX_SPEED_MPS,
    check_block_fields,
    quote,
)
from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation.track import RAILS

if TYPE_CHECKING:
    # Annotations only: every node imports this module, and a node that converts track or
    # alert messages must not pay for numba, the dynamics models or scipy.signal at start.
    from polywear_ros.physics.dynamics import SimulationResult, WheelContact
    from polywear_ros.physics.wear.block import ContactBlock
    from polywear_ros.programs.monitoring.alerts import Alert
    from polywear_ros.programs.monitoring.compare import AccelerationComparisonResult
    from polywear_ros.programs.monitoring.reference import ReferenceComparison
    from polywear_ros.programs.monitoring.uncertainty import OorInterval

__all__ = [
    "acceleration_comparison_message",
    "as_float64",
    "axlebox_channels",
    "axlebox_message",
    "axlebox_samples",
    "contact_block",
    "contact_state_message",
    "float32_as_float64",
    "joint_state_positions",
    "oor_profile_interval",
    "oor_profile_message",
    "reference_comparison_message",
    "reprofiling_alert_message",
    "stamp_from_s",
    "stamp_s",
    "to_array_d",
    "to_array_f",
    "track_irregularity_message",
    "track_rails",
    "wear_increment_message",
]

FloatArray = npt.NDArray[np.float64]

#: ContactState's per-sample fields and the WheelContact arrays they carry.
_CONTACT_FIELDS = (
    ("rolling_angle_rad", "rolling_angle_rad"),
    ("normal_force_n", "normal_force_n"),
    ("creepage_longitudinal", "creepage_longitudinal"),
    ("creepage_lateral", "creepage_lateral"),
    ("spin_1pm", "spin_1pm"),
    ("semi_axis_a_m", "semi_axis_a_m"),
    ("semi_axis_b_m", "semi_axis_b_m"),
    ("kalker_c11", "c11"),
    ("kalker_c22", "c22"),
    ("kalker_c23", "c23"),
)


# --- array fields ---------------------------------------------------------------------------


#: numpy dtype of the ``array.array`` typecode of a float64[] ("d") or float32[] ("f") field.
_DTYPES = {"d": np.float64, "f": np.float32}


def _field_values(values: Any, typecode: str) -> npt.NDArray[Any]:
    """An array field as numpy, a view of a received ``array.array`` of that typecode."""
    if isinstance(values, array.array) and values.typecode == typecode:
        return np.frombuffer(values, dtype=_DTYPES[typecode])
    return np.asarray(values, dtype=_DTYPES[typecode]).reshape(-1)


def _array_field(values: npt.ArrayLike, typecode: str) -> array.array[float]:
    out: array.array[float] = array.array(typecode)
    out.frombytes(np.ascontiguousarray(values, dtype=_DTYPES[typecode]).tobytes())
    return out


def as_float64(values: Any) -> FloatArray:
    """A float64[] field of a message as a numpy array (no copy for a received field).

    Args:
        values: The field (``array.array('d')`` when received, a list or array when built).

    Returns:
        1-D float64 array (read-only when it views a received field).
    """
    return _field_values(values, "d")


def float32_as_float64(values: Any) -> FloatArray:
    """A float32[] field of a message as a float64 array.

    Args:
        values: The field (``array.array('f')`` when received, a list or array when built).

    Returns:
        1-D float64 array (a new one).
    """
    return _field_values(values, "f").astype(np.float64)


def to_array_d(values: npt.ArrayLike) -> array.array[float]:
    """Values as the ``array.array('d')`` a message's float64[] field takes.

    Args:
        values: The values (cast to float64).

    Returns:
        The array (one copy of the bytes).
    """
    return _array_field(values, "d")


def to_array_f(values: npt.ArrayLike) -> array.array[float]:
    """Values as the ``array.array('f')`` a message's float32[] field takes.

    Args:
        values: The values (cast to float32).

    Returns:
        The array (one copy of the bytes).
    """
    return _array_field(values, "f")


# --- stamps ---------------------------------------------------------------------------------


def stamp_s(msg: Any) -> float:
    """The header stamp of a message, s."""
    return float(msg.header.stamp.sec) + 1e-9 * float(msg.header.stamp.nanosec)


def stamp_from_s(seconds: float) -> Any:
    """A ``builtin_interfaces/Time`` of a time in s (nanoseconds rounded, never 1e9)."""
    sec = math.floor(seconds)
    return Time(sec=int(sec), nanosec=min(999_999_999, round((seconds - sec) * 1e9)))


# --- JointState (axle encoders) ------------------------------------------------------------


def joint_state_positions(msg: Any) -> tuple[list[str], float, FloatArray]:
    """The joints of a ``sensor_msgs/JointState`` as the pipeline's ``process_encoder`` takes.

    Args:
        msg: A JointState of the axle encoders (one joint per axle, ``position`` in rad).

    Returns:
        ``(names, stamp_s, position_rad)``: the joint names, the header stamp in s and the
        angles (a view of a received ``position`` field).

    Raises:
        InputError: ``position`` does not hold one value per name.
    """
    names = [str(x) for x in msg.name]
    position = as_float64(msg.position)
    if position.size != len(names):
        raise InputError(
            "position", f"{position.size} values for {len(names)} joints", "one per joint name"
        )
    return names, stamp_s(msg), position


# --- AxleBoxAcceleration --------------------------------------------------------------------


def axlebox_channels(axle_end_ids: Sequence[str]) -> list[str]:
    """Channel names of the axle-box message: ``axle<n>_<left|right>_<z|y|x>`` per axle end.

    Args:
        axle_end_ids: The model's axle-end ids, named after their wheel (``1L``, ``1R``, ...).

    Returns:
        Three names per axle end (z, y, x), in the given order; an id that is not
        ``<number><L|R>`` keeps its own name (``<id>_z`` ...).
    """
    names: list[str] = []
    for end in axle_end_ids:
        match = re.fullmatch(r"(\d+)([LR])", end)
        base = (
            f"axle{match.group(1)}_{'left' if match.group(2) == 'L' else 'right'}" if match else end
        )
        names.extend(f"{base}_{axis}" for axis in ("z", "y", "x"))
    return names


def axlebox_samples(msg: Any) -> npt.NDArray[np.float32]:
    """The samples of an AxleBoxAcceleration, shape (channels, samples_per_channel), m/s^2.

    The sizing fields are checked against the physical bounds of
    :mod:`polywear_ros.core.bounds` (channel count, samples per channel, sample rate, speed,
    distance; D43) before any array is built.

    Args:
        msg: A ``polywear_msgs/AxleBoxAcceleration`` (channel-major ``data``).

    Returns:
        float32 array (a view of a received message's data).

    Raises:
        InputError: A field outside its bound, or a data length that does not match
            channels x samples_per_channel.
    """
    n_ch = len(msg.channels)
    n, _, _, _ = check_block_fields(
        n_channels=n_ch,
        samples_per_channel=msg.samples_per_channel,
        sample_rate_hz=msg.sample_rate_hz,
        speed_mps=msg.speed_mps,
        distance_m=msg.distance_m,
    )
    if len(msg.data) != n_ch * n:  # before the conversion: a list is not copied when too long
        raise InputError(
            "data", f"{len(msg.data)} samples", f"{n_ch} channels x {n} samples_per_channel"
        )
    for k, name in enumerate(msg.channels):
        if not isinstance(name, str) or not name or len(name) > MAX_CHANNEL_NAME_CHARS:
            raise InputError(
                f"channels[{k}]", quote(name), f"a name of 1-{MAX_CHANNEL_NAME_CHARS} characters"
            )
    data = (
        np.asarray(msg.data, dtype=np.float32)
        if isinstance(msg.data, list)
        else np.frombuffer(msg.data, dtype=np.float32)
    )
    return data.reshape(n_ch, n)


def axlebox_message(
    result: SimulationResult,
    axle_end_ids: Sequence[str],
    rows: tuple[int, int],
    *,
    channels: Sequence[str],
    stamp: Any,
    frame_id: str,
    rate_hz: float,
) -> Any:
    """The AxleBoxAcceleration of rows [lo, hi) of a dynamics result.

    Args:
        result: The library's result.
        axle_end_ids: The axle ends to publish, in channel order.
        rows: (lo, hi), the samples to publish.
        channels: The channel names, three per axle end (:func:`axlebox_channels`).
        stamp: Header stamp (the time of sample lo).
        frame_id: Header frame.
        rate_hz: Sample rate, Hz.

    Returns:
        The message: z, y, x of every axle end, channel-major float32, m/s^2; ``distance_m``
        the contact position of sample lo, m; ``speed_mps`` the mean speed of the rows, m/s
        (the constant speed, or the mean of a speed profile's V(t)).
    """
    lo, hi = rows
    msg = AxleBoxAcceleration()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.channels = list(channels)
    msg.sample_rate_hz = float(rate_hz)
    msg.samples_per_channel = hi - lo
    msg.data = to_array_f(
        np.concatenate(
            [
                axis[lo:hi]
                for end in axle_end_ids
                for axis in (
                    result.axlebox[end].vertical_mps2,
                    result.axlebox[end].lateral_mps2,
                    result.axlebox[end].longitudinal_mps2,
                )
            ]
        )
    )
    msg.speed_mps = result.mean_speed_mps(lo, hi)
    msg.distance_m = float(result.distance_m[lo])
    return msg


# --- ContactState and WearIncrement ---------------------------------------------------------


def contact_state_message(
    contact: WheelContact,
    rows: tuple[int, int],
    *,
    wheel_id: str,
    stamp: Any,
    frame_id: str,
    rate_hz: float,
    speed_mps: float,
    nominal_radius_m: float,
) -> Any:
    """The ContactState of rows [lo, hi) of one wheel's contact in a dynamics result.

    Args:
        contact: The wheel's contact arrays.
        rows: (lo, hi), the samples to publish.
        wheel_id: The wheel.
        stamp: Header stamp (the time of sample lo).
        frame_id: Header frame.
        rate_hz: Sample rate, Hz.
        speed_mps: Rolling speed, m/s.
        nominal_radius_m: Nominal wheel radius, m.

    Returns:
        The message with the nine contact parameters and the unwrapped rolling angle.
    """
    lo, hi = rows
    msg = ContactState()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.wheel_id = wheel_id
    msg.sample_rate_hz = float(rate_hz)
    msg.speed_mps = float(speed_mps)
    msg.nominal_radius_m = float(nominal_radius_m)
    for field, attribute in _CONTACT_FIELDS:
        setattr(msg, field, to_array_d(getattr(contact, attribute)[lo:hi]))
    return msg


def contact_block(msg: Any) -> ContactBlock:
    """A received ContactState as a checked block of the wear library.

    Args:
        msg: A ``polywear_msgs/ContactState``.

    Returns:
        The block (:func:`polywear_ros.physics.wear.block.check_contact_block`).

    Raises:
        BadBlockError: Naming the field and the first bad sample; a speed above 120 m/s or a
            field of more than 1e6 samples (D43).
    """
    # Imported here: it brings in FASTSIM (numba), which only the wear-computing nodes need.
    from polywear_ros.physics.wear.block import (  # noqa: PLC0415
        SAMPLE_FIELDS,
        BadBlockError,
        check_contact_block,
    )

    speed = float(msg.speed_mps)
    if abs(speed) > MAX_SPEED_MPS:  # D43 (NaN and <= 0 are check_contact_block's)
        raise BadBlockError(
            "speed_mps", None, f"{speed!r} m/s (expected at most {MAX_SPEED_MPS:g} m/s)"
        )
    for name in SAMPLE_FIELDS:  # D43: sized before any conversion
        if len(getattr(msg, name)) > MAX_SAMPLES_PER_BLOCK:
            raise BadBlockError(
                name, None, f"{len(getattr(msg, name))} samples (at most {MAX_SAMPLES_PER_BLOCK})"
            )
    return check_contact_block(
        speed, {name: as_float64(getattr(msg, name)) for name in SAMPLE_FIELDS}
    )


def wear_increment_message(
    header: Any, wheel_id: str, wear_model: str, rolling_angle_rad: Any, wear_depth_m: Any
) -> Any:
    """The WearIncrement of a block.

    Args:
        header: Header (the ContactState's).
        wheel_id: The wheel.
        wear_model: ``model/method``, e.g. ``kth/local``.
        rolling_angle_rad: Rolling angle per sample, rad.
        wear_depth_m: Wear depth per sample, m.

    Returns:
        The message.
    """
    msg = WearIncrement()
    msg.header = header
    msg.wheel_id = wheel_id
    msg.wear_model = wear_model
    msg.rolling_angle_rad = to_array_d(rolling_angle_rad)
    msg.wear_depth_m = to_array_d(wear_depth_m)
    return msg


# --- OorProfile -----------------------------------------------------------------------------


def oor_profile_message(
    *,
    stamp: Any,
    frame_id: str,
    wheel_id: str,
    source: str,
    iteration: int,
    distance_m: float,
    nominal_radius_m: float,
    radius_deviation_m: npt.ArrayLike,
    order_level_db: npt.ArrayLike,
    runout_m: float,
    dominant_order: int,
    interval: OorInterval | None = None,
) -> Any:
    """An OorProfile.

    Args:
        stamp: Header stamp.
        frame_id: Header frame.
        wheel_id: The wheel.
        source: ``simulated`` or ``estimated``.
        iteration: Prediction iteration or estimate count.
        distance_m: Running distance of the profile, m.
        nominal_radius_m: Nominal wheel radius, m.
        radius_deviation_m: Radius deviation on the theta grid, m.
        order_level_db: Order levels 1..max_order, dB re 1 um.
        runout_m: Peak-to-peak run-out, m.
        dominant_order: Dominant order (a negative one, "none", is published as 0).
        interval: The estimate's intervals (D44); None leaves the interval fields NaN and
            empty.

    Returns:
        The message.
    """
    msg = OorProfile()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.wheel_id = wheel_id
    msg.source = source
    msg.iteration = int(iteration)
    msg.distance_m = float(distance_m)
    msg.nominal_radius_m = float(nominal_radius_m)
    msg.radius_deviation_m = to_array_d(radius_deviation_m)
    msg.order_level_db = to_array_d(order_level_db)
    msg.runout_m = float(runout_m)
    msg.dominant_order = max(0, int(dominant_order))
    if interval is None:
        msg.runout_lower_m = msg.runout_upper_m = msg.interval_confidence = math.nan
    else:
        msg.runout_lower_m = float(interval.runout_lower_m)
        msg.runout_upper_m = float(interval.runout_upper_m)
        msg.level_lower_db = to_array_d(interval.level_lower_db)
        msg.level_upper_db = to_array_d(interval.level_upper_db)
        msg.interval_confidence = float(interval.confidence)
    return msg


def oor_profile_interval(msg: Any) -> OorInterval | None:
    """The interval of a received OorProfile (its appended fields, D44), or None.

    None when the run-out bounds or the confidence are NaN (a profile without an interval,
    or a record written before the fields existed), or when the confidence is not in (0, 1):
    a publisher that does not know the appended fields sends them at the message defaults
    (0.0), which is no interval, not the interval [0, 0] at confidence 0.

    Args:
        msg: The OorProfile.

    Returns:
        The interval (source ``"external"``), or None.
    """
    from polywear_ros.programs.monitoring.uncertainty import OorInterval  # noqa: PLC0415

    lo, hi = float(msg.runout_lower_m), float(msg.runout_upper_m)
    conf = float(msg.interval_confidence)
    if not (math.isfinite(lo) and math.isfinite(hi) and math.isfinite(conf)):
        return None
    if not 0.0 < conf < 1.0:
        return None
    return OorInterval(
        confidence=conf,
        runout_lower_m=lo,
        runout_upper_m=hi,
        level_lower_db=as_float64(msg.level_lower_db),
        level_upper_db=as_float64(msg.level_upper_db),
        source="external",
        samples=0,
    )


# --- TrackIrregularity ----------------------------------------------------------------------


def track_irregularity_message(
    rails: Sequence[npt.ArrayLike],
    *,
    start_distance_m: float,
    spacing_m: float,
    stamp: Any,
    frame_id: str,
) -> Any:
    """A TrackIrregularity block.

    Args:
        rails: The four rails (vertical left/right, lateral left/right), m.
        start_distance_m: Position of the first sample, m.
        spacing_m: Grid spacing, m.
        stamp: Header stamp.
        frame_id: Header frame.

    Returns:
        The message (float32 samples).
    """
    msg = TrackIrregularity()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.start_distance_m = float(start_distance_m)
    msg.spacing_m = float(spacing_m)
    for name, values in zip(RAILS, rails, strict=True):
        setattr(msg, name, to_array_f(values))
    return msg


def track_rails(msg: Any) -> list[FloatArray]:
    """The four rails of a received TrackIrregularity as float64 arrays, m."""
    return [float32_as_float64(getattr(msg, name)) for name in RAILS]


# --- monitoring -----------------------------------------------------------------------------


def reprofiling_alert_message(alert: Alert, *, stamp: Any, frame_id: str) -> Any:
    """The ReprofilingAlert of a monitoring alert.

    Args:
        alert: The alert.
        stamp: Header stamp.
        frame_id: Header frame.

    Returns:
        The message.
    """
    msg = ReprofilingAlert()
    msg.header.stamp = stamp
    msg.header.frame_id = frame_id
    msg.wheel_id = alert.wheel_id
    msg.level = int(alert.level)
    msg.reason = alert.reason
    msg.runout_m = float(alert.runout_m)
    msg.runout_limit_m = float(alert.runout_limit_m)
    msg.dominant_order = max(0, int(alert.dominant_order))
    msg.dominant_order_level_db = float(alert.dominant_order_level_db)
    msg.speed_mps = float(alert.speed_mps)
    msg.speed_min_mps = float(alert.speed_min_mps)
    msg.speed_max_mps = float(alert.speed_max_mps)
    msg.distance_to_limit_m = float(alert.distance_to_limit_m)
    msg.source = alert.source
    msg.effective_radius_m = float(alert.effective_radius_m)
    msg.effective_radius_std_m = float(alert.effective_radius_std_m)
    msg.runout_lower_m = float(alert.runout_lower_m)
    msg.runout_upper_m = float(alert.runout_upper_m)
    msg.dominant_order_level_lower_db = float(alert.dominant_order_level_lower_db)
    msg.dominant_order_level_upper_db = float(alert.dominant_order_level_upper_db)
    msg.interval_confidence = float(alert.interval_confidence)
    msg.model_id = alert.model_id
    return msg


def reference_comparison_message(result: ReferenceComparison, *, stamp: Any) -> Any:
    """The AccelerationComparison of one channel against the track-class reference (D41).

    The simulated fields carry the reference: ``simulated_band_db`` its mean, ``correlation``
    the Pearson correlation of the measured and the mean band levels; the per-band z, excess
    and flags are in the reference fields.

    Args:
        result: The comparison.
        stamp: Header stamp.

    Returns:
        The message.
    """
    msg = AccelerationComparison()
    msg.header.stamp = stamp
    msg.channel = result.channel
    msg.speed_mps = float(result.speed_mps)
    msg.measured_rms_mps2 = math.nan
    msg.simulated_rms_mps2 = math.nan
    msg.band_center_hz = [float(x) for x in result.bands.centre_hz]
    msg.measured_band_db = [float(x) for x in result.measured_db]
    msg.simulated_band_db = [float(x) for x in result.reference_mean_db]
    both = np.isfinite(result.measured_db) & np.isfinite(result.reference_mean_db)
    a, b = result.measured_db[both], result.reference_mean_db[both]
    msg.correlation = (
        float(np.corrcoef(a, b)[0, 1])
        if a.size >= 2 and np.std(a) > 0 and np.std(b) > 0
        else math.nan
    )
    msg.reference_source = result.source
    msg.reference_speed_mps = float(result.reference_speed_mps)
    msg.k_sigma = float(result.k_sigma)
    msg.band_kind = list(result.bands.kind)
    msg.band_label = list(result.bands.label)
    msg.reference_spread_db = [float(x) for x in result.reference_spread_db]
    msg.band_z = [float(x) for x in result.z]
    msg.band_excess_db = [float(x) for x in result.excess_db]
    msg.band_z_relative = (
        [float(x) for x in result.z_relative]
        if result.z_relative.size
        else [math.nan] * result.bands.size
    )
    msg.band_above = [bool(x) for x in result.above]
    return msg


def acceleration_comparison_message(result: AccelerationComparisonResult, *, stamp: Any) -> Any:
    """The AccelerationComparison of one channel's measured/simulated comparison.

    Args:
        result: The comparison.
        stamp: Header stamp.

    Returns:
        The message.
    """
    msg = AccelerationComparison()
    msg.header.stamp = stamp
    msg.channel = result.channel
    msg.speed_mps = float(result.speed_mps)
    msg.measured_rms_mps2 = float(result.measured_rms_mps2)
    msg.simulated_rms_mps2 = float(result.simulated_rms_mps2)
    msg.band_center_hz = [float(x) for x in result.band_center_hz]
    msg.measured_band_db = [float(x) for x in result.measured_band_db]
    msg.simulated_band_db = [float(x) for x in result.simulated_band_db]
    msg.correlation = float(result.correlation)
    return msg
