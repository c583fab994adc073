"""Streaming dynamics: a run cut into blocks of ``simulate`` calls, and its track buffer (no ROS).

:class:`BlockSimulator` runs a model block after block. Each block is one
:func:`polywear_ros.physics.dynamics.simulate` call that starts from the previous block's final
state (``initial_state``) at the previous block's final contact position (``start_distance_m``),
so the blocks join into one continuous run; the first block starts from the static equilibrium
at distance 0.

Speed profile: with a :class:`~polywear_ros.physics.dynamics.profile.SpeedProfile` V(t) (t
from the run's start) every block is one ``simulate`` call with the profile's piece within the
block (:meth:`SpeedProfile.window`): constant-acceleration segments between the profile's knots
in it, joined in the block as in one call (docs/decisions.md D23); the block's start position is
the profile's exact distance. Without a profile the speed is the constant ``speed_mps``.

Samples: a block of n output periods covers [t_k, t_k + n / rate); its last output (the state at
the block end) is the first sample of the next block, so it is counted once. A final block
(``final=True``) also carries that end sample, so a run of duration T gives T * rate + 1 samples,
exactly what one ``simulate`` call over the whole distance returns.

OOR profiles: a profile offered for a wheel (:meth:`BlockSimulator.offer`) takes effect at the
wheel's next iteration boundary, the first sample at which its rolling angle reaches the next
multiple of ``2 pi revolutions_per_iteration`` (profiles offered before the first block apply
from the start; ``revolutions_per_iteration = 0`` applies them at the next block). A block that
crosses a boundary where a profile is waiting is cut at that sample and the run goes on from the
state there with the new profile. The profile is passed to ``simulate`` unchanged (N points, value
k for the cell [2 pi k/N, 2 pi (k+1)/N)).

:class:`TrackBuffer` collects consecutive track irregularity blocks on one uniform grid (a gap,
an overlap, another spacing or NaN is refused) and cuts out the part a block of the run needs as
one :class:`polywear_ros.physics.excitation.track.TrackIrregularity`.

:class:`RevolutionWindow` picks, per wheel, the samples of whole revolutions out of the blocks
of a run (after a lead-in): one iteration of the OOR prediction loop.
"""

from __future__ import annotations

import math
import threading
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import ContactLossWarning, SimulationResult, simulate
from polywear_ros.physics.dynamics.profile import SpeedProfile
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.physics.excitation.track import RAILS, TrackIrregularity, track_from_profiles

__all__ = ["BlockSimulator", "RevolutionWindow", "SimulatedBlock", "TrackBuffer"]

_TWO_PI = 2.0 * math.pi

FloatArray = npt.NDArray[np.float64]


class TrackBuffer:
    """Consecutive track irregularity blocks on one uniform grid, cut out again by distance.

    Thread-safe: blocks may be added from one thread and read from another.

    Args:
        source: Where the blocks came from (e.g. a topic name), the ``spectrum`` of the
            tracks that :meth:`window` returns.
    """

    def __init__(self, *, source: str = "track buffer") -> None:
        self.source = source
        self._lock = threading.Lock()
        self._spacing: float | None = None
        self._first = 0  # grid index of the first buffered point
        self._rows: list[FloatArray] = [np.zeros(0) for _ in RAILS]

    @property
    def spacing_m(self) -> float | None:
        """The grid spacing, m (None before the first block)."""
        return self._spacing

    def add(self, start_m: float, spacing_m: float, channels: Sequence[npt.ArrayLike]) -> None:
        """Append one block at the end of the buffered track.

        Args:
            start_m: Position of its first sample, m; the first block's must be a multiple of
                its spacing, every later one the end of the buffered track.
            spacing_m: Its grid spacing, m, > 0 (the first block's for every later one).
            channels: The four rails (vertical left/right, lateral left/right), m, one length.

        Raises:
            InputError: Another spacing, a gap or an overlap with the buffered track, arrays of
                different lengths, an empty block or NaN/inf.
        """
        if not (math.isfinite(spacing_m) and spacing_m > 0.0):
            raise InputError("spacing_m", spacing_m, "a finite spacing > 0 (m)")
        if not math.isfinite(start_m):
            raise InputError("start_distance_m", start_m, "a finite position (m)")
        rows = [np.asarray(row, dtype=np.float64).reshape(-1) for row in channels]
        if len(rows) != len(RAILS):
            raise InputError("channels", f"{len(rows)} rails", f"the four rails {RAILS}")
        n = rows[0].shape[0]
        for name, row in zip(RAILS, rows, strict=True):
            if row.shape != (n,):
                raise InputError(
                    name, f"{row.shape[0]} samples", f"{n} samples, as vertical_left_m"
                )
            if not np.all(np.isfinite(row)):
                raise InputError(
                    name,
                    f"non-finite sample {int(np.argmin(np.isfinite(row)))}",
                    "finite rail positions (m)",
                )
        if n == 0:
            raise InputError("vertical_left_m", "0 samples", "at least one sample")
        with self._lock:
            if self._spacing is None:
                first = round(start_m / spacing_m)
                if abs(first * spacing_m - start_m) > 1e-6 * spacing_m:
                    raise InputError(
                        "start_distance_m", start_m, f"a multiple of spacing_m = {spacing_m:g} m"
                    )
                self._spacing = spacing_m
                self._first = first
            elif abs(spacing_m - self._spacing) > 1e-9 * self._spacing:
                raise InputError(
                    "spacing_m", spacing_m, f"the buffered spacing {self._spacing:g} m"
                )
            expected = (self._first + self._rows[0].shape[0]) * self._spacing
            if self._rows[0].shape[0] and abs(start_m - expected) > 1e-6 * self._spacing:
                what = "a gap" if start_m > expected else "an overlap"
                raise InputError(
                    "start_distance_m",
                    start_m,
                    f"{expected:.9g} m, the end of the buffered track ({what})",
                )
            self._rows = [
                np.concatenate([old, new]) for old, new in zip(self._rows, rows, strict=True)
            ]

    def extent(self) -> tuple[float, float] | None:
        """The first and last buffered grid positions, m, or None when empty."""
        with self._lock:
            if self._spacing is None or self._rows[0].shape[0] == 0:
                return None
            return (
                self._first * self._spacing,
                (self._first + self._rows[0].shape[0] - 1) * self._spacing,
            )

    def covers(self, x_from_m: float, x_to_m: float) -> bool:
        """Whether the buffer holds the track from ``x_from_m`` to ``x_to_m`` (m, inclusive)."""
        extent = self.extent()
        if extent is None:
            return False
        tol = 1e-9 * max(1.0, abs(x_to_m))
        return extent[0] <= x_from_m + tol and extent[1] >= x_to_m - tol

    def window(self, x_from_m: float, x_to_m: float) -> TrackIrregularity:
        """The buffered grid points that bracket [x_from_m, x_to_m] as one track.

        Args:
            x_from_m: First position needed, m (clipped to the buffered start).
            x_to_m: Last position needed, m (clipped to the buffered end).

        Returns:
            The stitched track on the grid positions index * spacing, m (at least two points).

        Raises:
            InputError: The buffer holds fewer than two points.
        """
        with self._lock:
            n = self._rows[0].shape[0]
            if self._spacing is None or n < 2:
                raise InputError("track buffer", f"{n} points", "at least two buffered points")
            dx = self._spacing
            i0 = min(max(0, math.floor(x_from_m / dx - self._first + 1e-9)), n - 2)
            i1 = max(min(n - 1, math.ceil(x_to_m / dx - self._first - 1e-9)), i0 + 1)
            index = self._first + np.arange(i0, i1 + 1)
            rows = [row[i0 : i1 + 1] for row in self._rows]
        return track_from_profiles(
            index * dx,
            vertical_left_m=rows[0],
            vertical_right_m=rows[1],
            lateral_left_m=rows[2],
            lateral_right_m=rows[3],
            source=self.source,
        )

    def trim(self, x_before_m: float) -> None:
        """Drop the grid points before ``x_before_m`` (m), keeping the one that brackets it.

        At least two points stay buffered, so that :meth:`window` can still interpolate.
        """
        with self._lock:
            if self._spacing is None:
                return
            drop = math.floor(x_before_m / self._spacing + 1e-9) - self._first - 1
            drop = min(drop, self._rows[0].shape[0] - 2)
            if drop > 0:
                self._rows = [row[drop:] for row in self._rows]
                self._first += drop


@dataclass(frozen=True)
class SimulatedBlock:
    """One simulated block of a :class:`BlockSimulator` run.

    Attributes:
        first_sample: Index of its first sample in the run (time = index / rate, s).
        count: Samples that belong to the block (the first ``count`` rows of ``result``); the
            rest of ``result`` is the start of the next block.
        result: The library's result of the block's ``simulate`` call.
        applied: Wheels whose new OOR profile took effect at the block's first sample.
        lost: Wheel id -> samples without contact among the ``count`` samples.
    """

    first_sample: int
    count: int
    result: SimulationResult
    applied: tuple[str, ...]
    lost: Mapping[str, int]


class BlockSimulator:
    """Runs a dynamics model block after block with ``simulate`` (see the module docstring).

    Profiles may be offered from another thread (:meth:`offer`); everything else is called from
    the thread that runs the blocks.

    Args:
        model: A model from :func:`polywear_ros.physics.dynamics.load_model`.
        speed_mps: Speed V, m/s.
        output_rate_hz: Output rate, Hz.
        dt_s: Largest integration step, s.
        traction_torque_nm: Traction torque per axle, N m.
        revolutions_per_iteration: Revolutions per OOR iteration (0: offered profiles apply at
            the next block).
        speed_profile: Speed V(t) of the run, t from its start (None: the constant
            ``speed_mps``, which must otherwise be the profile's start speed).

    Raises:
        InputError: A speed profile that is not a SpeedProfile or does not start at speed_mps.
    """

    def __init__(
        self,
        model: DynamicsModel,
        speed_mps: float,
        output_rate_hz: float,
        dt_s: float,
        *,
        traction_torque_nm: float = 0.0,
        revolutions_per_iteration: int = 0,
        speed_profile: SpeedProfile | None = None,
    ) -> None:
        if speed_profile is not None:
            if not isinstance(speed_profile, SpeedProfile):
                raise InputError("speed_profile", speed_profile, "None or a SpeedProfile")
            if abs(speed_profile.start_speed_mps - speed_mps) > 1e-9 * abs(speed_mps):
                raise InputError(
                    "speed_mps",
                    speed_mps,
                    f"the speed profile's start speed {speed_profile.start_speed_mps:g} m/s",
                )
        self.model = model
        self.profile = speed_profile
        self.speed_mps = float(speed_mps)
        self.rate_hz = float(output_rate_hz)
        self.dt_s = float(dt_s)
        self.torque_nm = float(traction_torque_nm)
        self.revolutions = int(revolutions_per_iteration)
        #: Index of the next block's first sample in the run.
        self.sample = 0
        #: The state at that sample (None: the static equilibrium at distance 0).
        self.state: FloatArray | None = None
        #: Wheel id -> the OOR profile in effect, m.
        self.active: dict[str, FloatArray] = {}
        #: Wheel id -> a profile waiting for the wheel's next boundary, m.
        self.pending: dict[str, FloatArray] = {}
        self._incoming: dict[str, FloatArray] = {}
        self._due: dict[str, float] = {}
        self._lock = threading.Lock()
        self._angle_index = dict(zip(model.wheel_ids, model.rolling_angle_index, strict=True))

    def offer(self, wheel_id: str, profile: npt.ArrayLike) -> None:
        """Offer a new OOR profile of a wheel (thread-safe); it waits for the next boundary.

        Args:
            wheel_id: A wheel of the model.
            profile: Radius deviation over one revolution, m (>= 2 points).

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        values = self.check_profile(wheel_id, profile)
        with self._lock:
            self._incoming[wheel_id] = values

    def restart(self, profiles: Mapping[str, npt.ArrayLike]) -> None:
        """Start a new run from the static equilibrium at sample 0 with these profiles.

        Profiles offered before are dropped (the run's profiles are given here).

        Args:
            profiles: Wheel id -> OOR profile, m, checked as :meth:`offer` does.

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        active = {w: self.check_profile(w, p) for w, p in profiles.items()}
        with self._lock:
            self._incoming.clear()
        self.pending.clear()
        self._due.clear()
        self.active = active
        self.state = None
        self.sample = 0

    def check_profile(self, wheel_id: str, profile: npt.ArrayLike) -> FloatArray:
        """A profile of a wheel of the model as a float64 array.

        Args:
            wheel_id: The wheel.
            profile: Radius deviation over one revolution, m.

        Returns:
            The profile, a new 1-D float64 array, m.

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        if wheel_id not in self._angle_index:
            raise InputError(
                "wheel_id", wheel_id, f"a wheel of the model: {', '.join(self.model.wheel_ids)}"
            )
        values = np.array(profile, dtype=np.float64).reshape(-1)
        if values.size < 2 or not np.all(np.isfinite(values)):
            raise InputError(
                "radius_deviation_m",
                f"{values.size} points, finite: {bool(np.all(np.isfinite(values)))}",
                ">= 2 finite values (m)",
            )
        return values

    def time_s(self, sample: int | None = None) -> float:
        """Simulated time of a sample (default: the next block's first), s."""
        return (self.sample if sample is None else sample) / self.rate_hz

    def distance_m(self, sample: int | None = None) -> float:
        """Contact position of a sample (default: the next block's first), m.

        V t at constant speed, the profile's exact distance s(t) with a speed profile.
        """
        if self.profile is None:
            return self.speed_mps * self.time_s(sample)
        return self.profile.distance_at(self.time_s(sample))

    def speed_at(self, sample: int | None = None) -> float:
        """Speed at a sample (default: the next block's first), m/s."""
        if self.profile is None:
            return self.speed_mps
        return self.profile.speed_at(self.time_s(sample))

    def angle(self, wheel_id: str) -> float:
        """Rolling angle of a wheel at the next block's first sample, rad."""
        return 0.0 if self.state is None else float(self.state[self._angle_index[wheel_id]])

    def due_angle(self, wheel_id: str) -> float:
        """Rolling angle at which a profile offered now takes effect, rad."""
        if self.sample == 0 or self.revolutions == 0:
            return self.angle(wheel_id)
        period = _TWO_PI * self.revolutions
        return period * (math.floor(self.angle(wheel_id) / period) + 1)

    def _apply_due(self) -> tuple[str, ...]:
        with self._lock:
            self.pending.update(self._incoming)
            self._incoming.clear()
        applied = []
        for wheel in list(self.pending):
            if (
                self.sample == 0
                or self.revolutions == 0
                or (self.angle(wheel) >= self._due.get(wheel, math.inf))
            ):
                self.active[wheel] = self.pending.pop(wheel)
                self._due.pop(wheel, None)
                applied.append(wheel)
            else:
                self._due.setdefault(wheel, self.due_angle(wheel))
        return tuple(applied)

    def run_block(
        self, samples: int, irregularity: TrackIrregularity | None = None, *, final: bool = False
    ) -> SimulatedBlock:
        """Simulate the next ``samples`` output periods (fewer if an OOR boundary cuts them).

        Args:
            samples: Output periods to simulate, >= 1.
            irregularity: Track covering the block's contact positions (m), or None (perfect).
            final: The run ends with this block: its end sample belongs to it too.

        Returns:
            The block.

        Raises:
            InputError: The library refused an input, or ``samples`` output periods are not a
                whole number of the library's output periods.
            ModelError: No static equilibrium, or the integration became non-finite.
        """
        applied = self._apply_due()
        first = self.sample
        with warnings.catch_warnings():
            # contact loss is counted per block (SimulatedBlock.lost), not warned every block
            warnings.simplefilter("ignore", ContactLossWarning)
            if self.profile is None:
                speed, piece = self.speed_mps, None
                distance = self.speed_mps * samples / self.rate_hz
            else:
                piece = self.profile.window(self.time_s(first), self.time_s(first + samples))
                speed = piece.start_speed_mps
                distance = self.distance_m(first + samples) - self.distance_m(first)
            result = simulate(
                self.model,
                speed,
                distance,
                irregularity=irregularity,
                oor=dict(self.active) or None,
                traction_torque_nm=self.torque_nm,
                dt_s=self.dt_s,
                output_rate_hz=self.rate_hz,
                start_distance_m=self.distance_m(first),
                initial_state=self.state,
                speed_profile=piece,
            )
        rows = result.time_s.shape[0]
        if rows != samples + 1:  # the library's output plan must end on the block end
            raise InputError(
                "block_s",
                samples / self.rate_hz,
                f"a whole number of output periods ({rows - 1} simulated, {samples} asked)",
            )
        cut = samples
        for wheel, due in self._due.items():
            phi = result.contact[wheel].rolling_angle_rad
            crossed = np.flatnonzero(phi[1:] >= due)
            if crossed.size:
                cut = min(cut, int(crossed[0]) + 1)
        count = cut + 1 if final and cut == samples else cut
        self.state = np.array(result.state[cut])
        self.sample = first + cut
        lost = {
            wid: int(np.count_nonzero(c.contact_lost[:count])) for wid, c in result.contact.items()
        }
        return SimulatedBlock(
            first_sample=first, count=count, result=result, applied=applied, lost=lost
        )


class RevolutionWindow:
    """Per wheel, the samples of whole revolutions in the blocks of one run.

    A wheel's window starts at the first sample after the lead-in and ends with the first sample
    whose rolling angle reaches the angle there plus ``2 pi revolutions`` (that sample
    included): the samples the prediction loop accumulates as one iteration.

    Args:
        wheel_ids: The wheels.
        lead_samples: Samples of the run's lead-in (settling), not in the window, >= 0.
        revolutions: Revolutions of the window, >= 1.

    Raises:
        InputError: A negative lead-in or fewer than one revolution.
    """

    def __init__(self, wheel_ids: Sequence[str], lead_samples: int, revolutions: int) -> None:
        if lead_samples < 0:
            raise InputError("lead_samples", lead_samples, "an integer >= 0")
        if revolutions < 1:
            raise InputError("revolutions_per_iteration", revolutions, "an integer >= 1")
        self.wheel_ids = tuple(wheel_ids)
        self.lead_samples = int(lead_samples)
        self.revolutions = int(revolutions)
        #: Wheel id -> rolling angle at which its window ends, rad (once it has started).
        self.end_angle_rad: dict[str, float] = {}
        #: Wheels whose window has ended.
        self.done: set[str] = set()

    @property
    def complete(self) -> bool:
        """Whether every wheel's window has ended."""
        return len(self.done) == len(self.wheel_ids)

    def missing(self) -> list[str]:
        """The wheels whose window has not ended yet, in wheel order."""
        return [w for w in self.wheel_ids if w not in self.done]

    def rows(self, block: SimulatedBlock) -> dict[str, tuple[int, int]]:
        """The rows [lo, hi) of a block that are in each wheel's window.

        Args:
            block: The next block of the run (blocks in order, each once).

        Returns:
            Wheel id -> (lo, hi) for the wheels with samples in this block (none before the
            lead-in ends or after the wheel's window ended).
        """
        lo = max(0, self.lead_samples - block.first_sample)
        out: dict[str, tuple[int, int]] = {}
        if lo >= block.count:
            return out
        for wheel in self.wheel_ids:
            if wheel in self.done:
                continue
            phi = block.result.contact[wheel].rolling_angle_rad[: block.count]
            end = self.end_angle_rad.setdefault(wheel, float(phi[lo]) + _TWO_PI * self.revolutions)
            hit = np.flatnonzero(phi[lo:] >= end)
            out[wheel] = (lo, lo + int(hit[0]) + 1 if hit.size else block.count)
            if hit.size:
                self.done.add(wheel)
        return out
