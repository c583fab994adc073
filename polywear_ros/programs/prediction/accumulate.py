"""Wear accumulation on the circumferential grid (seed 3.2.2 step 3, Figure 3-1).

See docs/conventions.md section 10.

Pure numpy/numba, no ROS. The instantaneous wear depth ``w_j`` (m, >= 0) of the contact passage
at the unwrapped rolling angle ``phi_j`` is added to the material point
``theta = phi_j mod 2 pi`` of the wheel (docs/conventions.md 5); cell ``k`` of the ``N``-point grid
covers [2 pi k/N, 2 pi (k+1)/N) (:func:`polywear_ros.physics.oor.profile.theta_grid` gives its
centre).

Weighting (what a sample stands for). ``w_j`` is the depth that **one passage** of the material
under the contact at time t_j loses; it is not a depth per second or per sample. Between two
output samples the wheel turns by ``d_phi = omega dt`` and every material point in that arc
passes the contact once, losing a depth between ``w_j`` and ``w_{j+1}``. So the block is read as
the piecewise-linear function w(phi) through the samples (the seed's "interpolated, so as to be
equally distributed for every circle (4096 points)") and each cell receives the **cell average**
of w over every arc of the unwrapped angle that falls into it:

    sum_k = (1 / d_theta) * integral over {phi in span : phi mod 2 pi in cell k} of w(phi) dphi,

with d_theta = 2 pi / N (the seed's trapezoid rule: each sample covers half the arc to each
neighbour, and its depth is spread over the cells that arc covers, in proportion to the
overlap). One full revolution adds exactly one passage to every cell, so after n revolutions a
uniform wear w gives sum_k = n w, and the per-revolution average

    W(theta_k) = sum_k / n,     n = (phi_last - phi_first) / (2 pi)

is the wear depth per revolution at theta_k (= w for a uniform wear), the W of the OOR
update of docs/conventions.md 10. This holds whether the samples are sparser than the grid (a 4 kHz
output at 70 km/h gives about 800 samples per revolution against 4096 cells: a plain "add each
sample into its cell" would leave most cells empty) or denser (it would count an uneven number of
samples per cell). Consecutive blocks of one wheel are bridged by the segment from the previous
block's last sample to the next block's first one; a block that starts at a smaller angle than the
previous one ended (a new dynamics run starting again at phi = 0, docs/conventions.md 5) starts a
new chain without a bridge. ``n`` is then the total angle covered by all chains over 2 pi.

Contents: :func:`accumulate_wear` (one block, the ``numba`` kernel
:func:`accumulate_kernel`), :func:`check_wear_block` (validation of a received block) and
:class:`WearAccumulator` (per-wheel sums over many blocks, cut into iterations of exactly n
revolutions).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from typing import TypeVar

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.bounds import MAX_ANGLE_STEP_RAD, MAX_SAMPLES_PER_BLOCK, check_angle_steps
from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import GRID_SIZE

__all__ = [
    "MAX_PLAUSIBLE_DEPTH_M",
    "WearAccumulator",
    "accumulate_kernel",
    "accumulate_wear",
    "check_wear_block",
    "feed_in_blocks",
]

FloatArray = npt.NDArray[np.float64]

_TWO_PI = 2.0 * math.pi

MAX_PLAUSIBLE_DEPTH_M = 1.0e-4
"""Largest wear depth of one contact passage accepted, m. Seed Table 4-3 depths are about 1e-9 m
per passage; 0.1 mm per passage means a wrong unit (e.g. um sent as m) or a broken model."""

#: Angle tolerance (rad) for completing an iteration: a chain that ends within this of the target
#: angle completes it (float round-off of n * 2 pi in the sender).
_ANGLE_TOLERANCE_RAD = 1.0e-9

_Result = TypeVar("_Result")


@numba.njit(cache=True)
def accumulate_kernel(phi: FloatArray, w: FloatArray, n_grid: int, out: FloatArray) -> None:
    """Add the cell averages of the piecewise-linear wear w(phi) to ``out`` (in place).

    See the module docstring: for every segment [phi_j, phi_{j+1}] the integral of the linear
    interpolant over each part of the segment inside one cell, divided by the cell width
    2 pi / n_grid, is added to that cell (index taken modulo n_grid). Zero-length segments add
    nothing. No checks: the caller (:func:`accumulate_wear`) validates.

    Args:
        phi: Unwrapped rolling angles, rad, non-decreasing, shape ``(m,)``.
        w: Wear depth of each passage, m, shape ``(m,)``.
        n_grid: Number of grid cells N.
        out: Sums per cell, m, shape ``(n_grid,)``; added to.
    """
    d = 2.0 * np.pi / n_grid
    for j in range(phi.shape[0] - 1):
        a = phi[j]
        b = phi[j + 1]
        if b <= a:
            continue
        wa = w[j]
        slope = (w[j + 1] - wa) / (b - a)
        k = math.floor(a / d)
        x0 = a
        w0 = wa
        while True:
            edge = (k + 1) * d
            if edge <= x0:  # round-off in floor(a / d)
                k += 1
                continue
            x1 = edge if edge < b else b
            w1 = wa + slope * (x1 - a)
            idx = k % n_grid
            if idx < 0:
                idx += n_grid
            out[idx] += 0.5 * (x1 - x0) * (w0 + w1) / d
            if x1 >= b:
                break
            x0 = x1
            w0 = w1
            k += 1


def _grid_size(n_grid: int) -> int:
    if isinstance(n_grid, bool) or not isinstance(n_grid, int | np.integer) or n_grid < 1:
        raise InputError("n_grid", n_grid, "an integer >= 1")
    return int(n_grid)


def _first(mask: npt.NDArray[np.bool_]) -> int | None:
    return int(np.argmax(mask)) if mask.any() else None


def check_wear_block(
    rolling_angle_rad: npt.ArrayLike,
    wear_depth_m: npt.ArrayLike,
    max_depth_m: float = MAX_PLAUSIBLE_DEPTH_M,
) -> tuple[FloatArray, FloatArray]:
    """Validate one block of (rolling angle, wear depth) samples of one wheel.

    Args:
        rolling_angle_rad: Unwrapped rolling angle phi of each sample, rad, shape ``(m,)``.
        wear_depth_m: Wear depth of each contact passage, m, shape ``(m,)``.
        max_depth_m: Largest plausible depth of one passage, m (see
            :data:`MAX_PLAUSIBLE_DEPTH_M`).

    Returns:
        ``(phi, w)`` as contiguous 1-D float64 arrays.

    Raises:
        InputError: Naming the array and the first bad sample: not 1-D, lengths that differ,
            a NaN/inf angle or depth, a negative depth, a depth above ``max_depth_m`` (wrong
            unit), an angle smaller than the previous sample's (the angle is unwrapped and
            never decreases), a step above
            :data:`~polywear_ros.core.bounds.MAX_ANGLE_STEP_RAD` between two samples, or more
            than :data:`~polywear_ros.core.bounds.MAX_SAMPLES_PER_BLOCK` samples (D43).
    """
    try:
        phi = np.ascontiguousarray(rolling_angle_rad, dtype=np.float64)
        w = np.ascontiguousarray(wear_depth_m, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError("wear block", "non-numeric values", "arrays of real numbers") from exc
    if phi.ndim != 1:
        raise InputError("rolling_angle_rad", f"array of shape {phi.shape}", "a 1-D array")
    if w.ndim != 1:
        raise InputError("wear_depth_m", f"array of shape {w.shape}", "a 1-D array")
    if phi.size > MAX_SAMPLES_PER_BLOCK:
        raise InputError(
            "rolling_angle_rad", f"{phi.size} samples", f"at most {MAX_SAMPLES_PER_BLOCK} (D43)"
        )
    if w.shape != phi.shape:
        raise InputError(
            "wear_depth_m",
            f"{w.size} samples (first missing or extra sample {min(w.size, phi.size)})",
            f"as many samples as rolling_angle_rad ({phi.size})",
        )
    k = _first(~np.isfinite(phi))
    if k is not None:
        raise InputError("rolling_angle_rad", f"{phi[k]!r} at sample {k}", "finite angles in rad")
    k = _first(~np.isfinite(w))
    if k is not None:
        raise InputError("wear_depth_m", f"{w[k]!r} at sample {k}", "finite depths >= 0 m")
    k = _first(w < 0.0)
    if k is not None:
        raise InputError(
            "wear_depth_m", f"{w[k]!r} at sample {k}", "depths >= 0 m (wear removes material)"
        )
    k = _first(w > max_depth_m)
    if k is not None:
        raise InputError(
            "wear_depth_m",
            f"{w[k]!r} m at sample {k}",
            f"at most {max_depth_m:g} m per passage (check the unit: m)",
        )
    check_angle_steps("rolling_angle_rad", phi)  # D43: a jump is not iterated over
    if phi.size > 1:
        k = _first(np.diff(phi) < 0.0)
        if k is not None:
            raise InputError(
                "rolling_angle_rad",
                f"{phi[k + 1]!r} at sample {k + 1} after {phi[k]!r}",
                "a non-decreasing unwrapped angle",
            )
    return phi, w


def accumulate_wear(
    rolling_angle_rad: npt.ArrayLike,
    wear_depth_m: npt.ArrayLike,
    n_grid: int = GRID_SIZE,
) -> tuple[FloatArray, float]:
    """Accumulate one block of instantaneous wear onto the circumferential grid.

    The samples are weighted as the module docstring says: w(phi) is interpolated linearly
    between samples and every cell k receives the cell average of w over each arc of
    [phi_first, phi_last] that falls into it (theta = phi mod 2 pi, cell
    floor(theta N / 2 pi)). ``sum_m / revolutions`` is then the wear depth per revolution
    W(theta) of docs/conventions.md 10; for a uniform depth w over a whole number of revolutions it
    is w in every cell.

    Args:
        rolling_angle_rad: Unwrapped rolling angle phi of each sample, rad, non-decreasing,
            shape ``(m,)``.
        wear_depth_m: Instantaneous wear depth of each contact passage, m, >= 0, shape ``(m,)``.
        n_grid: Number of grid points N (4096 by default, docs/conventions.md section 5).

    Returns:
        ``(sum_m, revolutions)``: the accumulated depth per cell, m, shape ``(n_grid,)``, and
        the revolutions covered, ``(phi_last - phi_first) / (2 pi)`` (0 for fewer than two
        samples).

    Raises:
        InputError: A bad block (see :func:`check_wear_block`) or a bad ``n_grid``.
    """
    n = _grid_size(n_grid)
    phi, w = check_wear_block(rolling_angle_rad, wear_depth_m)
    out = np.zeros(n)
    if phi.size < 2:
        return out, 0.0
    accumulate_kernel(phi, w, n, out)
    return out, float(phi[-1] - phi[0]) / _TWO_PI


class _WheelState:
    """Sums and chain end of one wheel (internal to :class:`WearAccumulator`)."""

    __slots__ = ("blocks", "covered_rad", "last", "restarts", "sums")

    def __init__(self, n_grid: int) -> None:
        self.sums = np.zeros(n_grid)
        self.covered_rad = 0.0
        self.last: tuple[float, float] | None = None
        self.blocks = 0
        self.restarts = 0


class WearAccumulator:
    """Per-wheel wear sums over many blocks, averaged per revolution (seed 3.2.2 step 3).

    Each wheel (by id) has its own sums, covered angle and chain end (the last sample, which
    bridges to the next block, see the module docstring). With ``revolutions_per_iteration``
    set, :meth:`add` cuts the stream into iterations of exactly that many revolutions: the
    segment that crosses the target angle is split there (the depth at the cut is interpolated
    linearly), the completed iteration's W(theta) is returned, and the rest of the block starts
    the next iteration. Without it the sums grow until :meth:`reset`.

    Args:
        n_grid: Number of grid points N.
        revolutions_per_iteration: Revolutions of one iteration (> 0), or None for no cut.

    Raises:
        InputError: On a bad ``n_grid`` or ``revolutions_per_iteration``.
    """

    def __init__(
        self, n_grid: int = GRID_SIZE, revolutions_per_iteration: float | None = None
    ) -> None:
        self.n_grid = _grid_size(n_grid)
        if revolutions_per_iteration is not None:
            r = revolutions_per_iteration
            if (
                isinstance(r, bool)
                or not isinstance(r, int | float | np.integer | np.floating)
                or not (math.isfinite(float(r)) and float(r) > 0.0)
            ):
                raise InputError("revolutions_per_iteration", r, "a finite number > 0 or None")
        self.revolutions_per_iteration = (
            None if revolutions_per_iteration is None else float(revolutions_per_iteration)
        )
        self._wheels: dict[str, _WheelState] = {}

    @property
    def wheels(self) -> list[str]:
        """The wheel ids seen so far, sorted."""
        return sorted(self._wheels)

    def _state(self, wheel_id: str) -> _WheelState:
        state = self._wheels.get(wheel_id)
        if state is None:
            state = self._wheels[wheel_id] = _WheelState(self.n_grid)
        return state

    def add(
        self, wheel_id: str, rolling_angle_rad: npt.ArrayLike, wear_depth_m: npt.ArrayLike
    ) -> list[FloatArray]:
        """Add one block of a wheel; return the W(theta) of every iteration it completes.

        The block is validated first; a rejected block changes nothing.

        Args:
            wheel_id: The wheel (e.g. ``"1L"``).
            rolling_angle_rad: Unwrapped rolling angles, rad, non-decreasing, shape ``(m,)``.
            wear_depth_m: Instantaneous wear depth of each passage, m, >= 0, shape ``(m,)``.

        Returns:
            The per-revolution average wear W(theta), m per revolution, shape ``(n_grid,)``,
            of each iteration completed by this block, oldest first (usually none or one).

        A block whose first angle is below the wheel's last one, or more than
        :data:`~polywear_ros.core.bounds.MAX_ANGLE_STEP_RAD` above it (a lost block), starts a
        new chain: the gap is never bridged.

        Raises:
            InputError: A bad block (see :func:`check_wear_block`).
        """
        phi, w = check_wear_block(rolling_angle_rad, wear_depth_m)
        state = self._state(str(wheel_id))
        state.blocks += 1
        if phi.size == 0:
            return []
        if state.last is not None and 0.0 <= phi[0] - state.last[0] <= MAX_ANGLE_STEP_RAD:
            phi = np.concatenate(([state.last[0]], phi))
            w = np.concatenate(([state.last[1]], w))
        elif state.last is not None:
            state.restarts += 1
        completed: list[FloatArray] = []
        target = self.revolutions_per_iteration
        while True:
            span = float(phi[-1] - phi[0])
            need = math.inf if target is None else target * _TWO_PI - state.covered_rad
            if span < need - _ANGLE_TOLERANCE_RAD:
                accumulate_kernel(phi, w, self.n_grid, state.sums)
                state.covered_rad += span
                break
            cut = min(float(phi[0]) + need, float(phi[-1]))
            j = int(np.searchsorted(phi, cut, side="right")) - 1  # phi[j] <= cut
            if j >= phi.size - 1:
                w_cut = float(w[-1])
            else:
                frac = (cut - phi[j]) / (phi[j + 1] - phi[j])
                w_cut = float(w[j] + frac * (w[j + 1] - w[j]))
            accumulate_kernel(
                np.append(phi[: j + 1], cut), np.append(w[: j + 1], w_cut), self.n_grid, state.sums
            )
            assert target is not None
            completed.append(state.sums / target)
            state.sums = np.zeros(self.n_grid)
            state.covered_rad = 0.0
            phi = np.concatenate(([cut], phi[j + 1 :]))
            w = np.concatenate(([w_cut], w[j + 1 :]))
        state.last = (float(phi[-1]), float(w[-1]))
        return completed

    def revolutions(self, wheel_id: str) -> float:
        """Revolutions accumulated for a wheel since its last completed iteration or reset.

        Args:
            wheel_id: The wheel.

        Returns:
            Angle covered / (2 pi); 0 for a wheel not seen.
        """
        state = self._wheels.get(str(wheel_id))
        return 0.0 if state is None else state.covered_rad / _TWO_PI

    def sum_m(self, wheel_id: str) -> FloatArray:
        """A copy of a wheel's accumulated depth per cell, m (zeros for a wheel not seen)."""
        state = self._wheels.get(str(wheel_id))
        return np.zeros(self.n_grid) if state is None else state.sums.copy()

    def blocks(self, wheel_id: str) -> int:
        """Number of blocks accepted for a wheel."""
        state = self._wheels.get(str(wheel_id))
        return 0 if state is None else state.blocks

    def restarts(self, wheel_id: str) -> int:
        """Number of blocks of a wheel that started a new chain (angle went back)."""
        state = self._wheels.get(str(wheel_id))
        return 0 if state is None else state.restarts

    def average(self, wheel_id: str) -> FloatArray:
        """The per-revolution average wear W(theta) of the revolutions accumulated so far.

        Args:
            wheel_id: The wheel.

        Returns:
            ``sum_m / revolutions``, m per revolution, shape ``(n_grid,)`` (module docstring).

        Raises:
            InputError: If no angle has been covered for the wheel yet.
        """
        state = self._wheels.get(str(wheel_id))
        if state is None or state.covered_rad <= 0.0:
            raise InputError("wheel_id", wheel_id, "a wheel with wear over a non-zero angle span")
        return state.sums / (state.covered_rad / _TWO_PI)

    def reset(self, wheel_id: str | None = None) -> None:
        """Forget the sums and the chain end of one wheel (or of every wheel if None)."""
        if wheel_id is None:
            self._wheels.clear()
        else:
            self._wheels.pop(str(wheel_id), None)


def feed_in_blocks(
    add: Callable[[str, FloatArray, FloatArray], list[_Result]],
    wheel_id: str,
    rolling_angle_rad: npt.ArrayLike,
    wear_depth_m: npt.ArrayLike,
) -> list[_Result]:
    """Feed one wheel's run to ``add`` in consecutive blocks within D43's bound per block.

    A run may be longer than :data:`~polywear_ros.core.bounds.MAX_SAMPLES_PER_BLOCK` samples
    (1000 revolutions at 5 kHz are about 1.01e6), which :func:`check_wear_block` refuses in one
    block. The run is cut into consecutive blocks of at most that many samples; the accumulator
    bridges each block to the next by the segment from one block's last sample to the next
    block's first (module docstring), so the blocks integrate the same piecewise-linear wear as
    one block would (the same segments, summed per block: equal to round-off). A run within the
    bound is one call, as before. Used by every in-process caller that accumulates a whole run
    (the prediction loop, the convergence study).

    Args:
        add: :meth:`WearAccumulator.add` or
            :meth:`polywear_ros.programs.prediction.loop.PredictionLoop.add_wear` (anything
            taking ``(wheel_id, rolling_angle_rad, wear_depth_m)`` and returning a list).
        wheel_id: The wheel.
        rolling_angle_rad: Unwrapped rolling angles of the run, rad, non-decreasing, ``(m,)``.
        wear_depth_m: Wear depth of each passage, m, ``(m,)``.

    Returns:
        The concatenated results of every block's call, oldest first.

    Raises:
        InputError: ``rolling_angle_rad`` and ``wear_depth_m`` of different lengths, or a bad
            block (see :func:`check_wear_block`; the blocks before it stay accumulated).
    """
    phi = np.asarray(rolling_angle_rad)
    w = np.asarray(wear_depth_m)
    if phi.ndim != 1 or phi.shape != w.shape:
        raise InputError(
            "wear_depth_m", f"shape {w.shape}", f"one depth per rolling angle {phi.shape} (1-D)"
        )
    bound = MAX_SAMPLES_PER_BLOCK
    results: list[_Result] = []
    for lo in range(0, max(phi.size, 1), bound):
        results.extend(add(wheel_id, phi[lo : lo + bound], w[lo : lo + bound]))
    return results
