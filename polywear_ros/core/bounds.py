"""Physical bounds of the fields of a received message (docs/decisions.md D43).

One table of the largest and smallest values a railway vehicle's measurement can have, for every
message field that sizes work or memory (sample rate, speed, samples per block, channel count,
angle step, distance). A handler checks a message against these bounds *before* it allocates
anything from it, so a finite but absurd value (``sample_rate_hz`` 0.01, ``speed_mps`` 1e12, an
angle jump of 1e9 rad) is rejected with an :class:`~polywear_ros.core.errors.InputError` naming
the field, instead of a grid of gigabytes or a loop of a billion turns. Each bound carries the
physical reason it is plausible; a value outside it is a broken sender, not a train.

Contents: the bound constants, :func:`bounded_float`, :func:`bounded_count`,
:func:`check_block_fields` (the fields of one acceleration block), :func:`check_angle_steps`
(an unwrapped angle series) and :func:`quote` (a value shortened for an error message).
"""

from __future__ import annotations

import math
import reprlib
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = [
    "MAX_ANGLE_STEP_RAD",
    "MAX_ANGULAR_RATE_RAD_S",
    "MAX_AXLE_NUMBER",
    "MAX_CHANNELS",
    "MAX_CHANNEL_NAME_CHARS",
    "MAX_DISTANCE_M",
    "MAX_ORDERS",
    "MAX_RUNOUT_M",
    "MAX_SAMPLES_PER_BLOCK",
    "MAX_SAMPLE_RATE_HZ",
    "MAX_SPEED_MPS",
    "MAX_TOTAL_SAMPLES",
    "MAX_VALUE_CHARS",
    "MIN_SAMPLE_RATE_HZ",
    "bounded_count",
    "bounded_float",
    "check_angle_steps",
    "check_block_fields",
    "quote",
]

MIN_SAMPLE_RATE_HZ = 50.0
"""Smallest axle-box sample rate accepted, Hz. Wheel polygons of orders 1-40 at 30-120 km/h
excite 5-700 Hz; a rate below 50 Hz cannot resolve even the first orders at speed, and a rate of
0.01 Hz turns a 20 kB block into 5 days of data (the angle grid of issue 15: 4.7 GiB)."""

MAX_SAMPLE_RATE_HZ = 100_000.0
"""Largest sample rate accepted, Hz. Axle-box accelerometers used for OOR and rail roughness
(ISO 3095 pass-by, EN 15610) are sampled at 1-51.2 kHz; 100 kHz is twice the fastest common
data-acquisition rate."""

MAX_SPEED_MPS = 120.0
"""Largest speed accepted, m/s (432 km/h). The fastest trains in service run about 100 m/s
(350 km/h: CR400, Fuxing; TGV/ICE 320 km/h); 120 m/s leaves margin; 1e12 m/s is a unit or
encoding error."""

MAX_SAMPLES_PER_BLOCK = 1_000_000
"""Most samples per channel in one block. A block is a fraction of a second to a few seconds
(the suite publishes 0.1-0.5 s); 1e6 samples is 20 s at 51.2 kHz, 4 MB of float32 per channel."""

MAX_CHANNELS = 256
"""Most channels in one block. A vehicle carries 3 axes x 2 axle boxes x 2-6 axles = 12-36
acceleration channels; 256 covers a whole trainset's channels on one data logger."""

MAX_TOTAL_SAMPLES = 16_000_000
"""Most samples in one block over all its channels (64 MB of float32; the pipeline converts to
float64, 128 MB). 36 channels x 51.2 kHz x 8 s; more is a memory attack, not a vehicle."""

MAX_CHANNEL_NAME_CHARS = 128
"""Longest channel or wheel id accepted, characters (``axle12_right_z`` is 14; a name is kept
per channel in the windows and the /diagnostics statuses)."""

MAX_AXLE_NUMBER = 64
"""Largest axle number of a wheel id ``<axle><L|R>`` without an explicit channel map. A vehicle
has 2-6 axles; a 400 m high-speed trainset (ICE 3: 8 cars) has 32; 64 covers a double unit."""

MAX_ANGLE_STEP_RAD = 2.0 * math.pi
"""Largest rolling-angle step between two consecutive samples, rad (one revolution). The wear
accumulator spreads a step's wear linearly over the angle it covers; over more than a turn the
samples no longer say where on the wheel the wear was. A wear block of the dynamics at >= 1 kHz
steps < 0.8 rad even at 120 m/s on a 0.15 m wheel. A jump of 1e9 rad (issue 15) would be
1.6e8 revolutions of iterating."""

MIN_WHEEL_RADIUS_M = 0.15
"""Smallest rolling radius of a railway wheel, m (the 360 mm wheels of low-floor car-carrier
wagons; passenger wheels are 0.3-0.5 m)."""

MAX_ANGULAR_RATE_RAD_S = MAX_SPEED_MPS / MIN_WHEEL_RADIUS_M
"""Fastest rotation of an axle, rad/s (800: :data:`MAX_SPEED_MPS` on the smallest wheel). An
encoder angle that changes faster between two samples is not a rotating axle."""

MAX_ORDERS = 1000
"""Most OOR orders of an ``order_level_db`` array. Polygon orders of interest are 1-40; order
1000 of a 0.46 m wheel is a 3 mm wavelength, below the contact patch (no wheel-rail effect)."""

MAX_RUNOUT_M = 0.01
"""Largest radial run-out accepted from an OorProfile, m. Depot limits are 0.1-0.5 mm and a
wheel with a flat of 60 mm length has about 1 mm; 10 mm is a unit error (mm sent as m)."""

MAX_DISTANCE_M = 1.0e10
"""Largest running distance accepted, m (1e7 km). A wheelset runs 1-3 million km over its life,
a vehicle 10-20 million km; larger values are an encoding error."""

MAX_VALUE_CHARS = 200
"""Most characters of a received value quoted in an error message or a /diagnostics status."""


def quote(value: Any, limit: int = MAX_VALUE_CHARS) -> str:
    """``repr`` of a value, cut to ``limit`` characters, in time bounded by ``limit``.

    A received string can be megabytes and a YAML document with aliases can be a list of
    billions of shared items ("billion laughs"), whose plain ``repr`` takes minutes. Containers
    are therefore written by :class:`reprlib.Repr` (at most a few items per level and a few
    levels, ``...`` for the rest), strings are cut before ``repr``, and the text is cut to
    ``limit`` characters.

    Args:
        value: The value.
        limit: Most characters kept (an ellipsis is appended when cut, and a string's length).

    Returns:
        The text.
    """
    size = ""
    if isinstance(value, str | bytes) and len(value) > limit:
        size = f" ({len(value)} characters)"
        value = value[: 4 * limit]  # repr of a huge string is never built
    if isinstance(value, list | tuple | dict | set | frozenset):
        text = _SHORT_REPR.repr(value)
    else:
        text = repr(value)
    return text if len(text) <= limit else f"{text[:limit]}...{size}"


_SHORT_REPR = reprlib.Repr()
for _attribute in ("maxtuple", "maxlist", "maxarray", "maxdict", "maxset", "maxfrozenset"):
    setattr(_SHORT_REPR, _attribute, 8)
_SHORT_REPR.maxlevel = 3
_SHORT_REPR.maxstring = _SHORT_REPR.maxother = MAX_VALUE_CHARS
_SHORT_REPR.maxlong = MAX_VALUE_CHARS
"""The bounded writer of containers of :func:`quote` (items per level, levels, characters)."""


def bounded_float(
    name: str,
    value: Any,
    minimum: float,
    maximum: float,
    *,
    unit: str,
    reason: str = "",
    allow_nan: bool = False,
) -> float:
    """A float inside ``[minimum, maximum]`` (NaN only when ``allow_nan``: "unknown").

    Args:
        name: Field name used in the error.
        value: The value.
        minimum: Smallest value accepted.
        maximum: Largest value accepted.
        unit: Unit of the bounds, in the error.
        reason: Why the bound is plausible, appended to the error.
        allow_nan: Accept NaN (returned as NaN).

    Returns:
        The value as a float.

    Raises:
        InputError: Not a number, inf, NaN (unless allowed) or outside the bounds.
    """
    expected = f"a number in [{minimum:g}, {maximum:g}] {unit}" + (f" ({reason})" if reason else "")
    if isinstance(value, bool | np.bool_):
        raise InputError(name, quote(value), expected)
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(name, quote(value), expected) from exc
    if math.isnan(number) and allow_nan:
        return number
    if not (minimum <= number <= maximum):  # False for NaN
        raise InputError(name, number, expected)
    return number


def bounded_count(
    name: str, value: Any, maximum: int, *, minimum: int = 0, reason: str = ""
) -> int:
    """An integer count inside ``[minimum, maximum]``.

    Args:
        name: Field name used in the error.
        value: The value (an int, or a float with an integer value).
        maximum: Largest count accepted.
        minimum: Smallest count accepted.
        reason: Why the bound is plausible, appended to the error.

    Returns:
        The count.

    Raises:
        InputError: Not an integer, or outside the bounds.
    """
    expected = f"an integer in [{minimum}, {maximum}]" + (f" ({reason})" if reason else "")
    if isinstance(value, bool | np.bool_):
        raise InputError(name, quote(value), expected)
    try:
        number = float(value)
    except (TypeError, ValueError, OverflowError) as exc:
        raise InputError(name, quote(value), expected) from exc
    if not (math.isfinite(number) and number == int(number) and minimum <= number <= maximum):
        raise InputError(name, quote(value), expected)
    return int(number)


def check_block_fields(
    *,
    n_channels: int,
    samples_per_channel: Any,
    sample_rate_hz: Any,
    speed_mps: Any,
    distance_m: Any,
) -> tuple[int, float, float, float]:
    """The sizing fields of one acceleration block checked against the bounds of this module.

    Called before any array of the block is built. NaN is accepted for the speed and the
    distance ("unknown": the speed then comes from the speed topic); a speed of 0 or below is
    left to the pipeline (a standing vehicle is not an absurd value, only not usable).

    Args:
        n_channels: Number of channels (length of ``channels``).
        samples_per_channel: Declared samples per channel.
        sample_rate_hz: Sample rate, Hz.
        speed_mps: Block-mean speed, m/s (NaN: unknown).
        distance_m: Running distance at the first sample, m (NaN: unknown).

    Returns:
        ``(samples_per_channel, sample_rate_hz, speed_mps, distance_m)`` converted.

    Raises:
        InputError: Naming the first field outside its bound.
    """
    channels = bounded_count(
        "channels", n_channels, MAX_CHANNELS, reason="12-36 channels on a vehicle"
    )
    n = bounded_count(
        "samples_per_channel",
        samples_per_channel,
        MAX_SAMPLES_PER_BLOCK,
        reason="a block of at most 20 s at 51.2 kHz",
    )
    if channels * n > MAX_TOTAL_SAMPLES:
        raise InputError(
            "data",
            f"{channels} channels x {n} samples_per_channel",
            f"at most {MAX_TOTAL_SAMPLES} samples in one block",
        )
    fs = bounded_float(
        "sample_rate_hz",
        sample_rate_hz,
        MIN_SAMPLE_RATE_HZ,
        MAX_SAMPLE_RATE_HZ,
        unit="Hz",
        reason="axle-box accelerometers are sampled at 1-51.2 kHz",
    )
    v = bounded_float(
        "speed_mps",
        speed_mps,
        -MAX_SPEED_MPS,
        MAX_SPEED_MPS,
        unit="m/s",
        reason="the fastest trains run about 100 m/s; NaN: from the speed topic",
        allow_nan=True,
    )
    d = bounded_float(
        "distance_m",
        distance_m,
        -MAX_DISTANCE_M,
        MAX_DISTANCE_M,
        unit="m",
        reason="a vehicle's life is 1e7 km at most; NaN: unknown",
        allow_nan=True,
    )
    return n, fs, v, d


def check_angle_steps(name: str, angle_rad: npt.NDArray[np.float64]) -> None:
    """An unwrapped angle series whose steps are at most :data:`MAX_ANGLE_STEP_RAD`.

    Args:
        name: Field name used in the error.
        angle_rad: The angles, rad, 1-D (finite: checked by the caller).

    Raises:
        InputError: Naming the first step above the bound.
    """
    if angle_rad.size < 2:
        return
    too_large = np.abs(np.diff(angle_rad)) > MAX_ANGLE_STEP_RAD
    if too_large.any():
        k = int(np.argmax(too_large))
        raise InputError(
            name,
            f"a step of {float(angle_rad[k + 1] - angle_rad[k]):.6g} rad from sample {k} to "
            f"{k + 1}",
            f"steps of at most {MAX_ANGLE_STEP_RAD:.4g} rad per sample (at least one sample "
            "per revolution)",
        )
