"""The OOR prediction loop's per-wheel state (seed 3.2.2 steps 3-4, Figures 3-1 and 3-12).

Pure numpy, no ROS: what the ``oor_estimator`` node does in simulation mode, callable
in-process. Wear blocks of each wheel are accumulated with
:class:`polywear_ros.programs.prediction.accumulate.WearAccumulator`; every
``revolutions_per_iteration``
revolutions the average wear per revolution W updates the wheel's profile with
:func:`polywear_ros.programs.prediction.evolution.update_profile` (OOR - k W, mean removed,
modified Fourier
filter). The state (profile, iteration and represented running distance per wheel) is saved to
an NPZ file after every iteration and can be reloaded, so that a stopped run resumes where it
stopped (docs/architecture.md 4.8). The wear accumulated towards an unfinished iteration is not part
of the state: after a restart that iteration starts again from its first block.
"""

from __future__ import annotations

import math
import os
import tempfile
import zipfile
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_vector
from polywear_ros.io.files import remove_quietly
from polywear_ros.physics.oor.profile import GRID_SIZE
from polywear_ros.programs.prediction.accumulate import WearAccumulator
from polywear_ros.programs.prediction.evolution import update_profile

__all__ = ["STATE_FORMAT", "IterationResult", "PredictionLoop"]

FloatArray = npt.NDArray[np.float64]

STATE_FORMAT = 1
"""Version of the NPZ state layout written by :meth:`PredictionLoop.save`."""


@dataclass(frozen=True, eq=False)
class IterationResult:
    """One completed iteration of one wheel.

    Attributes:
        wheel_id: The wheel.
        iteration: The iteration number i (1 for the first update).
        profile_m: OOR^i, m, shape ``(N,)`` on the theta grid.
        wear_per_revolution_m: The W^i that made it, m per revolution, shape ``(N,)``.
        distance_m: Running distance the profile stands for, m: the sum over iterations of
            k * 2 pi r0 (each iteration stands for k revolutions of its average wear).
    """

    wheel_id: str
    iteration: int
    profile_m: FloatArray
    wear_per_revolution_m: FloatArray
    distance_m: float


class PredictionLoop:
    """Profiles and iteration counters per wheel, updated from wear blocks.

    ``amplification`` and ``max_order`` are plain attributes and may change between
    iterations (docs/architecture.md section 4.8); ``revolutions_per_iteration`` is fixed by the
    accumulator.

    Args:
        revolutions_per_iteration: Revolutions averaged per iteration (seed 3.3.4), >= 1.
        amplification: Amplification coefficient k >= 0 (seed 3.2.2 step 4).
        max_order: Highest order kept by the modified Fourier filter, 1 <= max_order < N/2.
        nominal_radius_m: Nominal wheel radius r0 in m (> 0), for the represented distance.
        n_grid: Number of grid points N.
        initial_profiles: Initial OOR per wheel id, m, shape ``(N,)`` each.
        default_initial_profile: Initial OOR of every other wheel, m; zeros if None.

    Raises:
        InputError: On a bad parameter or initial profile.
    """

    def __init__(
        self,
        revolutions_per_iteration: float,
        amplification: float,
        max_order: int,
        nominal_radius_m: float,
        *,
        n_grid: int = GRID_SIZE,
        initial_profiles: Mapping[str, npt.ArrayLike] | None = None,
        default_initial_profile: npt.ArrayLike | None = None,
    ) -> None:
        self.accumulator = WearAccumulator(n_grid, revolutions_per_iteration)
        self.n_grid = self.accumulator.n_grid
        if (
            isinstance(max_order, bool)
            or not isinstance(max_order, int | np.integer)
            or not 1 <= int(max_order) < self.n_grid / 2
        ):
            raise InputError("max_order", max_order, f"an integer in [1, {self.n_grid / 2:g})")
        self.max_order = int(max_order)
        if not (math.isfinite(float(amplification)) and float(amplification) >= 0.0):
            raise InputError("amplification", amplification, "a finite number >= 0")
        self.amplification = float(amplification)
        if not (math.isfinite(float(nominal_radius_m)) and float(nominal_radius_m) > 0.0):
            raise InputError("nominal_radius_m", nominal_radius_m, "a finite radius > 0 m")
        self.nominal_radius_m = float(nominal_radius_m)
        self._initial = {
            str(w): self._checked(p, f"initial profile of wheel {w}")
            for w, p in (initial_profiles or {}).items()
        }
        self._default = (
            np.zeros(self.n_grid)
            if default_initial_profile is None
            else self._checked(default_initial_profile, "default initial profile")
        )
        self._profiles: dict[str, FloatArray] = {}
        self._iterations: dict[str, int] = {}
        self._distances: dict[str, float] = {}

    def _checked(self, profile: npt.ArrayLike, name: str) -> FloatArray:
        p = finite_vector(name, profile, min_size=4)
        if p.size != self.n_grid:
            raise InputError(name, f"{p.size} points", f"{self.n_grid} points (the grid size)")
        return p.copy()

    @property
    def revolutions_per_iteration(self) -> float:
        """Revolutions averaged per iteration."""
        assert self.accumulator.revolutions_per_iteration is not None
        return self.accumulator.revolutions_per_iteration

    @property
    def wheels(self) -> list[str]:
        """Wheels with a profile (started, resumed or given an initial profile), sorted."""
        return sorted(set(self._profiles) | set(self._initial))

    def profile(self, wheel_id: str) -> FloatArray:
        """The wheel's current OOR, m (its initial profile before the first iteration)."""
        w = str(wheel_id)
        current = self._profiles.get(w)
        if current is None:
            current = self._initial.get(w, self._default)
        return current.copy()

    def iteration(self, wheel_id: str) -> int:
        """Completed iterations of a wheel (0 before the first)."""
        return self._iterations.get(str(wheel_id), 0)

    def distance_m(self, wheel_id: str) -> float:
        """Represented running distance of a wheel's profile, m."""
        return self._distances.get(str(wheel_id), 0.0)

    def add_wear(
        self, wheel_id: str, rolling_angle_rad: npt.ArrayLike, wear_depth_m: npt.ArrayLike
    ) -> list[IterationResult]:
        """Accumulate a wear block; update the profile for every iteration it completes.

        Args:
            wheel_id: The wheel.
            rolling_angle_rad: Unwrapped rolling angles, rad, non-decreasing.
            wear_depth_m: Instantaneous wear depth of each passage, m, >= 0.

        Returns:
            The completed iterations, oldest first (usually none or one).

        Raises:
            InputError: A bad block (nothing is changed; see
                :func:`polywear_ros.programs.prediction.accumulate.check_wear_block`).
        """
        w = str(wheel_id)
        results: list[IterationResult] = []
        for wear in self.accumulator.add(w, rolling_angle_rad, wear_depth_m):
            new = update_profile(self.profile(w), wear, self.amplification, self.max_order)
            self._profiles[w] = new
            self._iterations[w] = self.iteration(w) + 1
            self._distances[w] = (
                self.distance_m(w) + self.amplification * 2.0 * math.pi * self.nominal_radius_m
            )
            results.append(
                IterationResult(w, self._iterations[w], new.copy(), wear, self._distances[w])
            )
        return results

    def save(self, path: str | Path) -> None:
        """Write profiles, iterations and distances of every started wheel to an NPZ file.

        The file is written next to its destination and renamed over it, so a stop during the
        write leaves the previous state intact.

        Args:
            path: Destination file (``.npz`` is not appended).

        Raises:
            InputError: If the file cannot be written.
        """
        target = Path(path)
        wheels = sorted(self._profiles)
        profiles = (
            np.stack([self._profiles[w] for w in wheels]) if wheels else np.zeros((0, self.n_grid))
        )
        try:
            target.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=target.name + ".", suffix=".tmp", dir=target.parent)
            try:
                with os.fdopen(fd, "wb") as handle:
                    np.savez(
                        handle,
                        format=np.int64(STATE_FORMAT),
                        wheel_ids=np.array(wheels, dtype=np.str_),
                        profiles_m=profiles,
                        iterations=np.array([self._iterations[w] for w in wheels], dtype=np.int64),
                        distances_m=np.array([self._distances[w] for w in wheels]),
                        n_grid=np.int64(self.n_grid),
                    )
                Path(tmp).replace(target)
            except BaseException:
                remove_quietly(tmp)  # a full disk leaves no partial temporary file (D42)
                raise
        except OSError as exc:
            raise InputError(
                "state_file", str(target), f"a writable file ({exc.strerror})"
            ) from exc

    def load(self, path: str | Path) -> list[str]:
        """Resume from a state file written by :meth:`save`.

        Args:
            path: The NPZ file.

        Returns:
            The wheels resumed.

        Raises:
            InputError: The file is unreadable, not a state file, of another format version
                or grid size, or holds non-finite profiles.
        """
        source = str(path)
        try:
            with np.load(path, allow_pickle=False) as data:
                fmt = int(data["format"])
                n_grid = int(data["n_grid"])
                wheels = [str(w) for w in data["wheel_ids"]]
                profiles = np.asarray(data["profiles_m"], dtype=np.float64)
                iterations = np.asarray(data["iterations"], dtype=np.int64)
                distances = np.asarray(data["distances_m"], dtype=np.float64)
        except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as exc:
            raise InputError(
                "state_file", source, f"an oor_estimator state file (NPZ) ({exc})"
            ) from exc
        if fmt != STATE_FORMAT:
            raise InputError(
                "state_file", f"{source} (format {fmt})", f"state format {STATE_FORMAT}"
            )
        if n_grid != self.n_grid:
            raise InputError(
                "state_file",
                f"{source} (grid of {n_grid} points)",
                f"a state on the configured grid of {self.n_grid} points",
            )
        if (
            profiles.shape != (len(wheels), n_grid)
            or iterations.shape != (len(wheels),)
            or distances.shape != (len(wheels),)
            or not np.all(np.isfinite(profiles))
        ):
            raise InputError("state_file", source, "consistent, finite profiles per wheel")
        for w, p, i, d in zip(wheels, profiles, iterations, distances, strict=True):
            self._profiles[w] = p.copy()
            self._iterations[w] = int(i)
            self._distances[w] = float(d)
            self.accumulator.reset(w)
        return wheels
