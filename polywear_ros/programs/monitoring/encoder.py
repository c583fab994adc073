"""Axle encoders: which JointState joint is which axle, and each axle's recent angle samples.

The ROS convention for a wheel encoder is ``sensor_msgs/JointState`` with one joint per axle:
``position`` the axle's rotation angle in rad (unwrapped, growing while the vehicle runs
forward), ``velocity`` in rad/s. A pulse-wheel encoder gives the angle quantised to
``2 pi / pulses`` (60-120 pulses per revolution are usual): :class:`EncoderBuffer` keeps the raw
samples and :meth:`EncoderBuffer.angle_at` fits the smooth rotation through them, so the
quantisation (a uniform error of one step, standard deviation ``step / sqrt(12)``) averages out
over the window instead of being read as vibration.

Joint names map to axles by ``encoder_joint_map`` entries ``"joint=axle"``; with none, a joint
named ``axle<N>`` or ``axle<N>_joint`` is axle N (:class:`EncoderMap`).
"""

from __future__ import annotations

import math
import re
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from polywear_ros.core.bounds import MAX_ANGLE_STEP_RAD, MAX_ANGULAR_RATE_RAD_S
from polywear_ros.core.errors import ConfigError, InputError

__all__ = ["ENCODER_FIT_DEGREE", "EncoderBuffer", "EncoderMap", "encoder_angle_fit"]

FloatArray = npt.NDArray[np.float64]

_JOINT_RE = re.compile(r"^axle(\d+)(?:_joint)?$")

ENCODER_FIT_DEGREE = 3
"""Polynomial degree of the angle fit over one window (a cubic: a speed that changes
quadratically in a few seconds, more than a train's traction or brake can do)."""

_MAX_SAMPLES = 20000  # per axle: 100 s at 200 Hz, far longer than any window


@dataclass(frozen=True)
class EncoderMap:
    """JointState joint name -> axle number (module docstring).

    Attributes:
        entries: Explicit ``(joint, axle)`` pairs (empty: the ``axle<N>[_joint]`` naming rule).
    """

    entries: tuple[tuple[str, int], ...] = ()

    @classmethod
    def parse(cls, items: Sequence[str], source: str = "<ros parameters>") -> EncoderMap:
        """Parse ``"joint=axle"`` entries (parameter ``encoder_joint_map``).

        Args:
            items: The entries.
            source: Named in errors.

        Returns:
            The map.

        Raises:
            ConfigError: A malformed entry, an axle that is not an integer >= 1, or a joint
                given twice.
        """
        out: list[tuple[str, int]] = []
        seen: set[str] = set()
        for item in items:
            joint, sep, axle = str(item).partition("=")
            joint = joint.strip()
            try:
                n = int(axle.strip())
            except ValueError:
                n = 0
            if not sep or not joint or n < 1:
                raise ConfigError(
                    source, "encoder_joint_map", item, "entries 'joint=axle' (axle an integer >= 1)"
                )
            if joint in seen:
                raise ConfigError(source, "encoder_joint_map", item, "each joint once")
            seen.add(joint)
            out.append((joint, n))
        return cls(tuple(out))

    def axle(self, joint: str) -> int | None:
        """The axle of a joint, or None when the joint is not an axle encoder."""
        if self.entries:
            return next((a for j, a in self.entries if j == joint), None)
        m = _JOINT_RE.match(joint)
        return None if m is None else int(m.group(1))


def encoder_angle_fit(
    sample_time_s: npt.ArrayLike,
    position_rad: npt.ArrayLike,
    time_s: npt.ArrayLike,
    degree: int = ENCODER_FIT_DEGREE,
) -> FloatArray:
    """The smooth rotation angle through encoder samples, evaluated at ``time_s``.

    A least-squares polynomial of ``degree`` in time (centred and scaled, numpy
    ``Polynomial.fit``) through the samples. Why a polynomial and not an interpolation: a
    pulse-wheel encoder's angle is a staircase of ``2 pi / pulses`` steps; interpolating it
    would put the steps into the angle (a phase error of up to one step at every order), while
    the fit's error shrinks with the number of samples in the window.

    Args:
        sample_time_s: Encoder sample times, s, shape ``(m,)``, m > degree, strictly increasing.
        position_rad: Encoder angles, rad, shape ``(m,)`` (unwrapped).
        time_s: Times to evaluate at, s, shape ``(n,)``.
        degree: Polynomial degree (>= 1).

    Returns:
        The angle at ``time_s``, rad, shape ``(n,)``.

    Raises:
        InputError: Mismatched shapes, too few samples, non-finite values.
    """
    ts = np.asarray(sample_time_s, dtype=np.float64)
    ph = np.asarray(position_rad, dtype=np.float64)
    t = np.asarray(time_s, dtype=np.float64)
    if ts.ndim != 1 or ts.shape != ph.shape:
        raise InputError(
            "position_rad", f"shape {ph.shape}", f"the shape of sample_time_s {ts.shape}"
        )
    if ts.size <= degree:
        raise InputError("sample_time_s", f"{ts.size} samples", f"more than {degree}")
    if not (np.all(np.isfinite(ts)) and np.all(np.isfinite(ph)) and np.all(np.isfinite(t))):
        raise InputError("position_rad", "non-finite values", "finite times and angles")
    poly = np.polynomial.Polynomial.fit(ts, ph, int(degree))
    return np.asarray(poly(t), dtype=np.float64)


class EncoderBuffer:
    """Recent encoder samples of every axle (bounded), with the window's angle from them.

    Args:
        max_gap_s: Longest gap between two samples accepted inside a window, s.
        max_samples: Samples kept per axle (the oldest are dropped).
    """

    def __init__(self, max_gap_s: float, max_samples: int = _MAX_SAMPLES) -> None:
        self.max_gap_s = float(max_gap_s)
        self._t: dict[int, deque[float]] = {}
        self._phi: dict[int, deque[float]] = {}
        self._max = int(max_samples)

    def axles(self) -> tuple[int, ...]:
        """Axles with samples."""
        return tuple(sorted(self._t))

    def add(self, axle: int, stamp_s: float, position_rad: float) -> None:
        """Append one sample of an axle (ignored when not after the previous one).

        Args:
            axle: Axle number.
            stamp_s: Sample time, s.
            position_rad: Angle, rad.

        Raises:
            InputError: A non-finite time or angle.
        """
        t, phi = float(stamp_s), float(position_rad)
        if not (math.isfinite(t) and math.isfinite(phi)):
            raise InputError(
                f"encoder axle {axle}", f"stamp {stamp_s!r}, position {position_rad!r}", "finite"
            )
        ts = self._t.setdefault(axle, deque(maxlen=self._max))
        ps = self._phi.setdefault(axle, deque(maxlen=self._max))
        if ts and t <= ts[-1]:
            if t < ts[-1]:  # time went back (a replay restarted): start again
                ts.clear()
                ps.clear()
            else:
                return
        if ts and abs(phi - ps[-1]) > MAX_ANGULAR_RATE_RAD_S * (t - ts[-1]) + MAX_ANGLE_STEP_RAD:
            # faster than any axle turns (D43): the samples so far cannot be joined to it; the
            # axle starts again with the next sample (a window never spans the jump)
            step, dt = phi - ps[-1], t - ts[-1]
            ts.clear()
            ps.clear()
            raise InputError(
                f"encoder axle {axle}",
                f"an angle step of {step:.6g} rad in {dt:.6g} s",
                f"at most {MAX_ANGULAR_RATE_RAD_S:g} rad/s x the time step + "
                f"{MAX_ANGLE_STEP_RAD:.4g} rad (the fastest axle rotation)",
            )
        ts.append(t)
        ps.append(phi)

    def angle_at(self, axle: int, time_s: FloatArray) -> tuple[FloatArray | None, float, str]:
        """The axle's angle at ``time_s`` (absolute, s) from its samples, or why not.

        Needs samples from the first to the last time (the fit may reach past the samples by
        up to the smaller of ``max_gap_s`` and 10 % of the window: the encoder topic may lag the
        acceleration blocks), no gap over ``max_gap_s`` between them, and more than
        :data:`ENCODER_FIT_DEGREE` + 1 of them.

        Returns:
            ``(angle, angle_std, "")`` with the angle relative to its value at ``time_s[0]``
            (rad) and the 1-sigma of its total over the window (rad: the fit's residual RMS
            times 4 sqrt(2 / m), the end-point variance of a cubic fit through m samples), or
            ``(None, NaN, reason)``.
        """
        if axle not in self._t or not self._t[axle]:
            return None, math.nan, f"no encoder samples of axle {axle}"
        ts = np.fromiter(self._t[axle], dtype=np.float64)
        ps = np.fromiter(self._phi[axle], dtype=np.float64)
        t0, t1 = float(time_s[0]), float(time_s[-1])
        # the encoder topic may lag the blocks by a message or two: the fit may reach past its
        # first and last sample by up to the smaller of max_gap_s and 10 % of the window
        reach = min(self.max_gap_s, 0.1 * (t1 - t0))
        lo = max(int(np.searchsorted(ts, t0, side="right")) - 1, 0)
        hi = min(int(np.searchsorted(ts, t1, side="left")), ts.size - 1)
        if ts[lo] > t0 + reach or ts[hi] < t1 - reach:
            return (
                None,
                math.nan,
                (
                    f"encoder samples of axle {axle} span {ts[0]:.3f}-{ts[-1]:.3f} s, not the "
                    f"window {t0:.3f}-{t1:.3f} s"
                ),
            )
        seg_t, seg_p = ts[lo : hi + 1], ps[lo : hi + 1]
        gap = float(np.max(np.diff(seg_t))) if seg_t.size > 1 else math.inf
        if gap > self.max_gap_s:
            return (
                None,
                math.nan,
                f"encoder gap of {gap:.3f} s on axle {axle} (> {self.max_gap_s:g} s)",
            )
        if seg_t.size <= ENCODER_FIT_DEGREE + 1:
            return None, math.nan, f"only {seg_t.size} encoder samples of axle {axle} in the window"
        fit = encoder_angle_fit(seg_t, seg_p, np.concatenate([seg_t, time_s]))
        resid = seg_p - fit[: seg_t.size]
        phi = fit[seg_t.size :]
        std = float(np.sqrt(np.mean(resid**2))) * 4.0 * math.sqrt(2.0 / seg_t.size)
        return phi - phi[0], std, ""
