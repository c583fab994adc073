"""A deterministic synthetic sample bag of axle-box acceleration blocks and vehicle speed.

This is a transport test fixture, not physics: the samples are Gaussian noise plus a few fixed
sinusoids (one of them at the passing frequency of a 20th-order polygon), generated from a seed,
so that replay/record round trips and read benchmarks have realistic sizes and exactly
reproducible content.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import positive_float
from polywear_ros.io.bags import QOS_SAMPLES, Storage, open_writer
from polywear_ros.io.staging import staged_directory
from polywear_ros.io.typestore import (
    AXLEBOX_TYPE,
    TWIST_STAMPED_TYPE,
    make_axlebox_block,
    make_twist_stamped,
    serialize,
)

if TYPE_CHECKING:
    from numpy.typing import NDArray

__all__ = [
    "AXLEBOX_TOPIC",
    "DEFAULT_START_NS",
    "SPEED_TOPIC",
    "SampleBag",
    "sample_channel_names",
    "write_sample_bag",
]

AXLEBOX_TOPIC = "/polywear/axlebox/measured"
SPEED_TOPIC = "/polywear/vehicle/speed"
DEFAULT_START_NS = 1_700_000_000 * 1_000_000_000
"""Fixed start stamp (2023-11-14T22:13:20Z), so the bag does not depend on the wall clock."""

_NS_PER_S = 1_000_000_000
_SPEED_RATE_HZ = 10.0
_WHEEL_CIRCUMFERENCE_M = math.pi * 0.92


@dataclass(frozen=True)
class SampleBag:
    """What :func:`write_sample_bag` wrote.

    Attributes:
        path: The bag folder.
        channels: Channel names of the blocks.
        sample_rate_hz: Sample rate, Hz.
        samples_per_block: Samples per channel and block.
        n_blocks: Number of AxleBoxAcceleration blocks.
        n_speed: Number of TwistStamped speed messages.
        start_ns: Stamp of the first sample, ns since the epoch.
    """

    path: Path
    channels: tuple[str, ...]
    sample_rate_hz: float
    samples_per_block: int
    n_blocks: int
    n_speed: int
    start_ns: int


def sample_channel_names(n: int) -> tuple[str, ...]:
    """Channel names ``axle{a}_{left|right}_{z|y|x}``, axle by axle, the first ``n`` of them.

    Args:
        n: Number of channels (>= 1).

    Returns:
        The names.
    """
    axles = -(-n // 6)
    names = [
        f"axle{a}_{side}_{d}"
        for a in range(1, axles + 1)
        for side in ("left", "right")
        for d in ("z", "y", "x")
    ]
    return tuple(names[:n])


def write_sample_bag(  # noqa: PLR0917 - the documented positional signature
    path: str | Path,
    duration_s: float = 60.0,
    channels: int = 26,
    sample_rate_hz: float = 5000.0,
    block_s: float = 0.1,
    speed_mps: float = 19.44,
    storage: Storage = "mcap",
    seed: int = 0,
    *,
    start_ns: int = DEFAULT_START_NS,
) -> SampleBag:
    """Write a synthetic bag: AxleBoxAcceleration blocks plus a 10 Hz TwistStamped speed topic.

    Blocks go on ``/polywear/axlebox/measured`` (``round(block_s * sample_rate_hz)`` samples per
    channel, whole blocks only, so the bag covers ``floor`` of ``duration_s`` in blocks), speed
    on ``/polywear/vehicle/speed`` (``twist.linear.x``). Every log time equals its header stamp.
    Block speed is ``speed_mps``, distance ``speed_mps`` times the time since the start.

    Args:
        path: Bag folder to create (must not exist).
        duration_s: Length, s (> 0).
        channels: Number of channels (>= 1).
        sample_rate_hz: Sample rate, Hz (> 0).
        block_s: Block length, s (> 0, at least one sample).
        speed_mps: Constant vehicle speed, m/s (>= 0).
        storage: ``mcap`` or ``sqlite3``.
        seed: Seed of the noise and of the sinusoids' phases.
        start_ns: Stamp of the first sample, ns since the epoch.

    Returns:
        A :class:`SampleBag` describing the bag.

    Raises:
        InputError: A parameter is out of range.
        BagError: The bag cannot be written (e.g. the path exists).
    """
    positive_float("duration_s", duration_s)
    positive_float("sample_rate_hz", sample_rate_hz)
    positive_float("block_s", block_s)
    if not (math.isfinite(speed_mps) and speed_mps >= 0):
        raise InputError("speed_mps", speed_mps, "a finite number >= 0")
    if channels < 1:
        raise InputError("channels", channels, "an integer >= 1")
    n_block = round(block_s * sample_rate_hz)
    if n_block < 1:
        raise InputError("block_s", block_s, f">= one sample (1/{sample_rate_hz:g} s)")
    n_blocks = int(duration_s * sample_rate_hz + 1e-9) // n_block
    if n_blocks < 1:
        raise InputError("duration_s", duration_s, f">= one block ({n_block / sample_rate_hz} s)")

    names = sample_channel_names(channels)
    rng = np.random.default_rng(seed)
    # A few sinusoids per channel: polygon order 20 at this speed, 1/3 and 3 times it, 60 Hz.
    f_poly = max(speed_mps, 1.0) * 20.0 / _WHEEL_CIRCUMFERENCE_M
    freqs = np.array([f_poly, f_poly / 3.0, 3.0 * f_poly, 60.0])
    amps = rng.uniform(0.5, 5.0, size=(channels, freqs.size)).astype(np.float64)
    phases = rng.uniform(0.0, 2.0 * np.pi, size=(channels, freqs.size))
    k = np.arange(n_block)

    def block(b: int) -> NDArray[np.float32]:
        t = (b * n_block + k) / sample_rate_hz  # s since the start, (n_block,)
        arg = 2.0 * np.pi * freqs[np.newaxis, :, np.newaxis] * t + phases[:, :, np.newaxis]
        tone = np.einsum("cf,cfn->cn", amps, np.sin(arg))
        noise = rng.standard_normal((channels, n_block))
        return (tone + noise).astype(np.float32)

    block_ns = [start_ns + round(b * n_block * _NS_PER_S / sample_rate_hz) for b in range(n_blocks)]
    end_ns = start_ns + round(n_blocks * n_block * _NS_PER_S / sample_rate_hz)
    n_speed = math.ceil((end_ns - start_ns) / _NS_PER_S * _SPEED_RATE_HZ - 1e-9)
    speed_ns = [start_ns + round(j * _NS_PER_S / _SPEED_RATE_HZ) for j in range(n_speed)]

    with staged_directory(path) as staged, open_writer(staged, storage) as bag:
        bag.add_topic(AXLEBOX_TOPIC, AXLEBOX_TYPE, QOS_SAMPLES)
        bag.add_topic(SPEED_TOPIC, TWIST_STAMPED_TYPE, QOS_SAMPLES)
        j = 0
        for b, stamp in enumerate(block_ns):
            while j < n_speed and speed_ns[j] <= stamp:
                bag.write(
                    SPEED_TOPIC, speed_ns[j], serialize(make_twist_stamped(speed_ns[j], speed_mps))
                )
                j += 1
            msg = make_axlebox_block(
                names,
                block(b),
                sample_rate_hz,
                stamp,
                speed_mps=speed_mps,
                distance_m=speed_mps * (stamp - start_ns) / _NS_PER_S,
                frame_id="axlebox",
            )
            bag.write(AXLEBOX_TOPIC, stamp, serialize(msg))
        for stamp in speed_ns[j:]:
            bag.write(SPEED_TOPIC, stamp, serialize(make_twist_stamped(stamp, speed_mps)))

    return SampleBag(
        path=Path(path),
        channels=names,
        sample_rate_hz=float(sample_rate_hz),
        samples_per_block=n_block,
        n_blocks=n_blocks,
        n_speed=n_speed,
        start_ns=start_ns,
    )
