"""Speed profiles V(t) of a dynamics run: piecewise linear in time (docs/decisions.md D23).

A :class:`SpeedProfile` is a list of knots (t_k, V_k), t_0 = 0 < t_1 < ... (s), V_k > 0 (m/s);
between two knots the speed is linear, V(t) = V_k + a_k (t - t_k) with the constant acceleration
a_k = (V_{k+1} - V_k) / (t_{k+1} - t_k), and after the last knot the last speed is held. The
distance is the exact integral of that speed,

    s(t) = s_k + V_k (t - t_k) + a_k (t - t_k)^2 / 2,    s_k = sum_{j<k} (V_j + V_{j+1}) h_j / 2

(h_j = t_{j+1} - t_j), so a run of :func:`polywear_ros.physics.dynamics.simulate` made of
constant-acceleration segments (one per piece) covers exactly s(t).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, overload

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_float, finite_vector, summarize

__all__ = ["SpeedProfile"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class SpeedProfile:
    """A piecewise-linear speed V(t) from t = 0, held constant after its last knot.

    Build it with :meth:`ramp` or :meth:`samples` (the constructor validates the same way).

    Attributes:
        time_s: Knot times (k,), s: 0 first, strictly increasing, finite (read-only).
        speed_mps: Speed at the knots (k,), m/s, finite and > 0 (read-only).
    """

    time_s: FloatArray
    speed_mps: FloatArray

    def __post_init__(self) -> None:
        t = finite_vector(
            "speed_profile.time_s", self.time_s, "finite times (s)", min_size=1
        ).copy()
        v = finite_vector("speed_profile.speed_mps", self.speed_mps, "finite speeds > 0 (m/s)")
        if v.shape != t.shape:
            raise InputError(
                "speed_profile.speed_mps",
                f"{v.size} speeds",
                f"one speed per time ({t.size} times)",
            )
        if t[0] != 0.0:
            raise InputError("speed_profile.time_s", summarize(t), "times starting at 0 s")
        steps = np.diff(t)
        if np.any(steps <= 0.0):
            k = int(np.flatnonzero(steps <= 0.0)[0])
            raise InputError(
                "speed_profile.time_s",
                f"{t[k + 1]!r} after {t[k]!r} (index {k + 1})",
                "strictly increasing times (s)",
            )
        if np.any(v <= 0.0):
            k = int(np.flatnonzero(v <= 0.0)[0])
            raise InputError(
                "speed_profile.speed_mps", f"{v[k]!r} at index {k}", "speeds > 0 (m/s)"
            )
        object.__setattr__(self, "time_s", readonly_array(t))
        object.__setattr__(self, "speed_mps", readonly_array(v))

    @classmethod
    def samples(cls, time_s: npt.ArrayLike, speed_mps: npt.ArrayLike) -> SpeedProfile:
        """The profile through the samples (t_k, V_k), linear between them.

        Args:
            time_s: Sample times, s: 0 first, strictly increasing.
            speed_mps: Speeds at the samples, m/s, > 0.

        Returns:
            The profile.

        Raises:
            InputError: NaN/inf, times not strictly increasing from 0, a speed <= 0, or arrays
                of different lengths (the message names ``speed_profile.time_s`` or
                ``speed_profile.speed_mps``).
        """
        return cls(np.asarray(time_s, dtype=np.float64), np.asarray(speed_mps, dtype=np.float64))

    @classmethod
    def ramp(
        cls,
        v0_mps: float,
        v1_mps: float,
        duration_s: float,
        hold_before_s: float = 0.0,
        hold_after_s: float = 0.0,
    ) -> SpeedProfile:
        """A constant acceleration from v0 to v1, optionally between two holds.

        V = v0 for hold_before_s, then linear to v1 over duration_s, then v1 (held for
        hold_after_s, and after it, like after every profile's end).

        Args:
            v0_mps: Start speed, m/s, > 0.
            v1_mps: End speed, m/s, > 0.
            duration_s: Duration of the ramp, s, > 0.
            hold_before_s: Time at v0 before the ramp, s, >= 0.
            hold_after_s: Time at v1 after the ramp, s, >= 0.

        Returns:
            The profile.

        Raises:
            InputError: A non-finite value, a speed <= 0, a duration <= 0 or a negative hold.
        """
        v0 = finite_float(
            "speed_profile.v0_mps",
            v0_mps,
            "a finite speed > 0 (m/s)",
            minimum=0.0,
            strict_minimum=True,
        )
        v1 = finite_float(
            "speed_profile.v1_mps",
            v1_mps,
            "a finite speed > 0 (m/s)",
            minimum=0.0,
            strict_minimum=True,
        )
        ramp = finite_float(
            "speed_profile.duration_s",
            duration_s,
            "a finite duration > 0 (s)",
            minimum=0.0,
            strict_minimum=True,
        )
        before = finite_float(
            "speed_profile.hold_before_s", hold_before_s, "a finite time >= 0 (s)", minimum=0.0
        )
        after = finite_float(
            "speed_profile.hold_after_s", hold_after_s, "a finite time >= 0 (s)", minimum=0.0
        )
        times = [0.0]
        speeds = [v0]
        if before > 0.0:
            times.append(before)
            speeds.append(v0)
        times.append(before + ramp)
        speeds.append(v1)
        if after > 0.0:
            times.append(before + ramp + after)
            speeds.append(v1)
        return cls(np.array(times), np.array(speeds))

    @property
    def duration_s(self) -> float:
        """Time of the last knot, s (the speed is held after it)."""
        return float(self.time_s[-1])

    @property
    def start_speed_mps(self) -> float:
        """V(0), m/s."""
        return float(self.speed_mps[0])

    @property
    def accelerations_mps2(self) -> FloatArray:
        """Acceleration of every piece between two knots (k - 1,), m/s^2."""
        return np.diff(self.speed_mps) / np.diff(self.time_s)

    def _knot_distances(self) -> FloatArray:
        """s(t_k) at every knot (trapezoids: exact for a linear speed), m."""
        pieces = 0.5 * (self.speed_mps[1:] + self.speed_mps[:-1]) * np.diff(self.time_s)
        return np.concatenate([[0.0], np.cumsum(pieces)])

    @overload
    def speed_at(self, t_s: float) -> float: ...

    @overload
    def speed_at(self, t_s: FloatArray) -> FloatArray: ...

    def speed_at(self, t_s: Any) -> Any:
        """V(t), m/s (linear between the knots, the last speed after the last knot).

        Args:
            t_s: Time(s), s, >= 0 (a scalar or an array).

        Returns:
            The speed(s), m/s, a float for a scalar.

        Raises:
            InputError: A NaN or negative time.
        """
        t = self._times("t_s", t_s)
        v = np.interp(t, self.time_s, self.speed_mps)
        return float(v) if np.ndim(t_s) == 0 else v

    @overload
    def distance_at(self, t_s: float) -> float: ...

    @overload
    def distance_at(self, t_s: FloatArray) -> FloatArray: ...

    def distance_at(self, t_s: Any) -> Any:
        """s(t) = integral of V from 0 to t, m (exact for the piecewise-linear speed).

        Args:
            t_s: Time(s), s, >= 0 (a scalar or an array).

        Returns:
            The distance(s) from the start, m, a float for a scalar.

        Raises:
            InputError: A NaN or negative time.
        """
        t = np.atleast_1d(self._times("t_s", t_s))
        k = np.clip(np.searchsorted(self.time_s, t, side="right") - 1, 0, self.time_s.size - 1)
        tau = t - self.time_s[k]
        acc = np.concatenate([self.accelerations_mps2, [0.0]])[k]
        s = self._knot_distances()[k] + self.speed_mps[k] * tau + 0.5 * acc * tau * tau
        return float(s[0]) if np.ndim(t_s) == 0 else s

    def time_at_distance(self, distance_m: float) -> float:
        """The time t at which s(t) = distance_m, s (the inverse of :meth:`distance_at`).

        Args:
            distance_m: Distance from the start, m, >= 0.

        Returns:
            t, s.

        Raises:
            InputError: A NaN or negative distance.
        """
        d = finite_float("distance_m", distance_m, "a finite distance >= 0 (m)", minimum=0.0)
        knots = self._knot_distances()
        k = int(np.clip(np.searchsorted(knots, d, side="right") - 1, 0, knots.size - 1))
        rest = d - float(knots[k])
        v = float(self.speed_mps[k])
        a = float(self.accelerations_mps2[k]) if k < knots.size - 1 else 0.0
        if a == 0.0:
            tau = rest / v
        else:  # v tau + a tau^2 / 2 = rest, the root of the moving vehicle (V stays > 0)
            tau = 2.0 * rest / (v + math.sqrt(max(v * v + 2.0 * a * rest, 0.0)))
        return float(self.time_s[k]) + tau

    def window(self, t0_s: float, t1_s: float) -> SpeedProfile:
        """The piece of the profile between t0 and t1, shifted to start at 0.

        Args:
            t0_s: Start, s, >= 0.
            t1_s: End, s, > t0_s.

        Returns:
            The knots inside (t0, t1) and the speeds at t0 and t1, at times t - t0.

        Raises:
            InputError: A NaN or negative time, or t1 <= t0.
        """
        t0 = float(self._times("t0_s", t0_s))
        t1 = float(self._times("t1_s", t1_s))
        if not t1 > t0:
            raise InputError("t1_s", t1_s, f"a time > t0_s = {t0:g} s")
        inner = self.time_s[(self.time_s > t0) & (self.time_s < t1)]
        times = np.concatenate([[t0], inner, [t1]])
        return SpeedProfile(times - t0, np.interp(times, self.time_s, self.speed_mps))

    @staticmethod
    def _times(name: str, t_s: Any) -> Any:
        try:
            t = np.asarray(t_s, dtype=np.float64)
        except (TypeError, ValueError):
            raise InputError(name, t_s, "finite times >= 0 (s)") from None
        if not np.all(np.isfinite(t)) or np.any(t < 0.0):
            raise InputError(name, summarize(t), "finite times >= 0 (s)")
        return t
