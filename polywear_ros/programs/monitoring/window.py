"""Sliding window of whole acceleration blocks of one wheel's channel (:class:`WheelWindow`).

A window holds at least ``window_revolutions`` wheel revolutions of whole blocks. A new estimate
is due every ``hop_revolutions`` revolutions of new data once the window is full. The window is
emptied (split) when a block does not continue the previous one: a gap or an overlap of more
than ``gap_tolerance`` sample periods between the expected and the actual first-sample time, or
a sample-rate change (relative change above 1e-6). The pipeline rejects a block with a NaN/inf
sample or without a speed > 0 (:class:`BlockRejectedError`) and empties the windows it touches.
"""

from __future__ import annotations

import math
from collections import deque
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.channels import ChannelSpec

__all__ = ["BlockRejectedError", "WheelWindow"]

FloatArray = npt.NDArray[np.float64]

_TWO_PI = 2.0 * math.pi
_RATE_TOLERANCE = 1e-6


class BlockRejectedError(InputError):
    """A block the pipeline cannot use (NaN/inf samples, no speed, bad shape)."""


@dataclass(frozen=True)
class _Segment:
    t0_s: float
    samples: FloatArray
    speed_mps: float
    distance_m: float  # at the first sample (the odometer when the block had none)


class WheelWindow:
    """Sliding window of whole blocks of one wheel's channel (module docstring).

    Args:
        spec: The channel and wheel.
        window_revolutions: Revolutions the window holds before an estimate.
        hop_revolutions: New revolutions between estimates.
        gap_tolerance: Allowed mismatch of a block's start time, in sample periods.
    """

    def __init__(
        self,
        spec: ChannelSpec,
        window_revolutions: int,
        hop_revolutions: int,
        gap_tolerance: float = 0.5,
    ) -> None:
        self.spec = spec
        self.window_revolutions = int(window_revolutions)
        self.hop_revolutions = int(hop_revolutions)
        self.gap_tolerance = float(gap_tolerance)
        self._segments: deque[_Segment] = deque()
        self._revs: deque[float] = deque()
        self._rate = math.nan
        self._next_t = math.nan
        self._new_revs = 0.0
        self._was_full = False
        self.just_filled = False
        self.odometer_m = 0.0
        self.splits = 0
        self.last_split_reason = ""

    @property
    def revolutions(self) -> float:
        """Revolutions held."""
        return float(sum(self._revs))

    def reset(self, reason: str) -> None:
        """Empty the window (a gap, a rate change, a rejected block)."""
        if self._segments:
            self.splits += 1
        self.last_split_reason = reason
        self._segments.clear()
        self._revs.clear()
        self._new_revs = 0.0
        self._next_t = math.nan
        self._was_full = False
        self.just_filled = False

    @property
    def full(self) -> bool:
        """The window holds ``window_revolutions``."""
        return sum(self._revs) >= self.window_revolutions

    def align_hop(self, other: WheelWindow) -> None:
        """Count the revolutions towards the next estimate from where ``other`` counts.

        A window that restarted (a fault, a gap) refills on its own schedule; aligned to a
        window that went on, it is due in the same block as that one from then on.

        Args:
            other: A window over the same blocks.
        """
        self._new_revs = other._new_revs

    def add(
        self,
        t0_s: float,
        sample_rate_hz: float,
        samples: FloatArray,
        speed_mps: float,
        distance_m: float,
    ) -> bool:
        """Append a block; split first when it does not continue the window.

        Args:
            t0_s: Time of the first sample, s.
            sample_rate_hz: Sample rate, Hz.
            samples: The channel's samples, m/s^2 (finite).
            speed_mps: Block speed, m/s (> 0).
            distance_m: Running distance at the first sample, m (NaN: odometer).

        Returns:
            True when an estimate is due (window full and ``hop_revolutions`` new).
        """
        n = samples.size
        if self._segments:
            if abs(sample_rate_hz - self._rate) > _RATE_TOLERANCE * self._rate:
                self.reset(f"sample rate changed from {self._rate:g} to {sample_rate_hz:g} Hz")
            elif abs(t0_s - self._next_t) > self.gap_tolerance / sample_rate_hz:
                what = "gap" if t0_s > self._next_t else "overlap"
                self.reset(
                    f"{what} of {abs(t0_s - self._next_t):.6g} s before the block at {t0_s:.6f} s"
                )
        self._rate = float(sample_rate_hz)
        duration = n / self._rate
        d = float(distance_m) if math.isfinite(distance_m) else self.odometer_m
        self.odometer_m = d + speed_mps * duration
        revs = speed_mps * duration / (_TWO_PI * self.spec.radius_m)
        self._segments.append(_Segment(float(t0_s), samples, float(speed_mps), d))
        self._revs.append(revs)
        self._new_revs += revs
        self._next_t = float(t0_s) + duration
        # drop the oldest blocks while the rest still holds a full window
        while len(self._revs) > 1 and sum(self._revs) - self._revs[0] >= self.window_revolutions:
            self._segments.popleft()
            self._revs.popleft()
        full = sum(self._revs) >= self.window_revolutions
        # full for the first time since the last restart (the pipeline may realign its hop)
        self.just_filled = full and not self._was_full
        self._was_full = full
        if full and self._new_revs >= self.hop_revolutions:
            self._new_revs = 0.0
            return True
        return False

    def layout(self) -> tuple[Any, ...]:
        """The blocks held: rate, radius, start time, length and speed of each.

        Windows with the same layout share the rolling angle.
        """
        return (
            self._rate,
            self.spec.radius_m,
            *((s.t0_s, s.samples.size, s.speed_mps) for s in self._segments),
        )

    @property
    def start_time_s(self) -> float:
        """Time of the window's first sample, s (NaN when empty)."""
        return self._segments[0].t0_s if self._segments else math.nan

    def signal_distance(self) -> float:
        """Distance the blocks' speeds give from the first to the last sample, m.

        The sum of every block's speed times its duration, less the last sample period
        ((n - 1) / n of it: the window spans n - 1 sample periods).
        """
        n = sum(s.samples.size for s in self._segments)
        if n < 2:
            return 0.0
        total = sum(s.speed_mps * s.samples.size for s in self._segments) / self._rate
        return float(total) * (n - 1) / n

    def samples(self) -> FloatArray:
        """The window's samples, m/s^2."""
        return np.concatenate([s.samples for s in self._segments])

    def centre_distance(self) -> float:
        """Running distance at the centre of the window, m (as :meth:`arrays`)."""
        segs = list(self._segments)
        sizes = np.array([s.samples.size for s in segs], dtype=np.float64)
        n = float(sizes.sum())
        t_mid = 0.5 * (n - 1) / self._rate
        block_t0 = np.cumsum([0.0, *sizes[:-1]]) / self._rate
        k = int(np.searchsorted(block_t0, t_mid, side="right")) - 1
        return float(segs[k].distance_m + segs[k].speed_mps * (t_mid - block_t0[k]))

    def arrays(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, float, float]:
        """The window as arrays.

        Returns:
            ``(time_s, acceleration, speed per block, block centre times, mean speed,
            distance at the window centre)``; times relative to the window's first sample.
        """
        segs = list(self._segments)
        sizes = [s.samples.size for s in segs]
        n = int(sum(sizes))
        # times relative to the window's first sample (an epoch stamp would cost precision)
        time = np.arange(n, dtype=np.float64) / self._rate
        acc = np.concatenate([s.samples for s in segs])
        speeds = np.array([s.speed_mps for s in segs])
        starts = np.cumsum([0, *sizes[:-1]])
        centres = (starts + 0.5 * np.asarray(sizes)) / self._rate
        # distance at the centre of the window (linear in time between block starts)
        t_mid = 0.5 * (time[0] + time[-1])
        d0 = np.array([s.distance_m for s in segs])
        block_t0 = starts / self._rate
        k = int(np.searchsorted(block_t0, t_mid, side="right")) - 1
        dist = float(d0[k] + speeds[k] * (t_mid - block_t0[k]))
        v_mean = float(np.average(speeds, weights=np.asarray(sizes, dtype=np.float64)))
        return time, acc, speeds, centres, v_mean, dist
