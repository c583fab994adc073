"""Fixed-step explicit integration of a model's numba right-hand side (shared by all models).

Every model supplies a right-hand side with the one signature

    rhs(t, y, p, irr, oor, dydt, diag) -> None

(numba ``njit``; ``t`` time in s, ``y`` the state, ``p`` the model's float64 parameter vector,
``irr`` the (4, M) track table of :mod:`polywear_ros.physics.dynamics.tables`, ``oor`` the
(wheels, N) radius-deviation table; it writes the state derivative into ``dydt`` and the output
quantities of the model's diagnostic layout into ``diag``). :func:`rk4_loop` integrates it with
the classical fourth-order Runge-Kutta scheme at a fixed step inside one compiled loop and keeps
one sample of the state and the diagnostics every ``n_sub`` steps, so the output is exactly
decimated (no interpolation): the step is chosen by :func:`output_plan` to divide the output
period.

Structure, for numba's on-disk cache (``NUMBA_CACHE_DIR``): a compiled function can be cached
only if every argument type can be found again in a new process; a right-hand side passed as an
argument is a dispatcher-typed argument, which numba never finds in its cache index (it
compiled again in every process, about 4 s for the locomotive, while the index grew by one entry
per process). So the loop is written once here as ``@njit(inline="always")`` with the
right-hand side as its first argument, and every model module has its own module-level entry
point

    @numba.njit(cache=True)
    def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):
        return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)

whose arguments are arrays and numbers only: numba inlines the loop into it at the IR level, with
the model's ``rhs`` a global of that module, so the entry point (and the ``rhs`` it calls, also
cached) loads from the cache in a new process. A factory returning a closure over ``rhs`` would
be cached under one name for all models with the closure pickled into the index key, which is
why each model writes its three-line entry point.

numba keys a cache entry on the source file of the cached function only, not on the files of
the code compiled into it: after editing this loop, or a kernel the right-hand sides call
(:mod:`~polywear_ros.physics.dynamics.tables`, :mod:`~polywear_ros.physics.dynamics.wheel_rail`,
:mod:`~polywear_ros.physics.dynamics.parameters`, the rigid wheelset's helpers in
:mod:`~polywear_ros.physics.dynamics.models.wheelset_cosleeper` used by the flexible models,
:mod:`polywear_ros.physics.contact.creep`), clear ``NUMBA_CACHE_DIR``.
"""

from __future__ import annotations

import math

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = ["MAX_STEP_S", "OutputPlan", "output_plan", "rk4_loop"]

MAX_STEP_S = 1e-4
"""Largest step accepted without ``allow_large_step`` (docs/architecture.md section 4.6)."""


@numba.njit(inline="always")
def rk4_loop(  # noqa: PLR0917 - stable positional signature for numba code
    rhs,
    y0: npt.NDArray[np.float64],
    p: npt.NDArray[np.float64],
    irr: npt.NDArray[np.float64],
    oor: npt.NDArray[np.float64],
    t0: float,
    dt: float,
    n_sub: int,
    n_out: int,
    n_diag: int,
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64], npt.NDArray[np.float64], int]:
    """Classical RK4 with fixed step ``dt``; a sample every ``n_sub`` steps (numba, inlined).

    Called only from a model's cached ``run`` entry point (module docstring). The diagnostics
    of a sample are those of the first stage of the step that starts there (the right-hand side
    at the sampled state), so sampling costs no extra evaluation.

    Args:
        rhs: The model's njit right-hand side (signature in the module docstring).
        y0: Initial state, shape (n_state,).
        p: Parameter vector of the model.
        irr: Track table, shape (4, M).
        oor: Radius-deviation table, shape (wheels, N).
        t0: Start time (s).
        dt: Step (s).
        n_sub: Steps per output sample (>= 1).
        n_out: Number of output samples (>= 1); (n_out - 1) * n_sub steps are taken.
        n_diag: Number of diagnostic columns of the model.

    Returns:
        (t, y, diag, n_valid): sample times (n_out,), states (n_out, n_state), diagnostics
        (n_out, n_diag) and the number of valid samples (n_out unless the state became
        non-finite; the later rows are NaN).
    """
    ny = y0.size
    y = y0.copy()
    k1 = np.empty(ny)
    k2 = np.empty(ny)
    k3 = np.empty(ny)
    k4 = np.empty(ny)
    tmp = np.empty(ny)
    diag = np.empty(n_diag)
    scratch = np.empty(n_diag)
    ts = np.full(n_out, np.nan)
    ys = np.full((n_out, ny), np.nan)
    ds = np.full((n_out, n_diag), np.nan)
    half = 0.5 * dt
    sixth = dt / 6.0
    step = 0
    for i in range(n_out):
        t = t0 + step * dt
        rhs(t, y, p, irr, oor, k1, diag)
        finite = True
        for m in range(ny):
            if not math.isfinite(y[m]):
                finite = False
        if not finite:
            return ts, ys, ds, i
        ts[i] = t
        ys[i, :] = y
        ds[i, :] = diag
        if i == n_out - 1:
            break
        for j in range(n_sub):
            t = t0 + step * dt
            if j > 0:
                rhs(t, y, p, irr, oor, k1, scratch)
            for m in range(ny):
                tmp[m] = y[m] + half * k1[m]
            rhs(t + half, tmp, p, irr, oor, k2, scratch)
            for m in range(ny):
                tmp[m] = y[m] + half * k2[m]
            rhs(t + half, tmp, p, irr, oor, k3, scratch)
            for m in range(ny):
                tmp[m] = y[m] + dt * k3[m]
            rhs(t + dt, tmp, p, irr, oor, k4, scratch)
            for m in range(ny):
                y[m] += sixth * (k1[m] + 2.0 * (k2[m] + k3[m]) + k4[m])
            step += 1
    return ts, ys, ds, n_out


class OutputPlan:
    """Step and decimation that give an exact output rate.

    Attributes:
        dt_s: Integration step actually used (s), <= the requested one.
        n_sub: Steps per output sample.
        n_out: Number of output samples (the first at t = 0).
        output_period_s: 1 / output rate (s).
    """

    __slots__ = ("dt_s", "n_out", "n_sub", "output_period_s")

    def __init__(self, dt_s: float, n_sub: int, n_out: int, output_period_s: float) -> None:
        self.dt_s = dt_s
        self.n_sub = n_sub
        self.n_out = n_out
        self.output_period_s = output_period_s


def output_plan(duration_s: float, dt_s: float, output_rate_hz: float) -> OutputPlan:
    """Choose n_sub = ceil(T_out / dt) steps per output period and dt = T_out / n_sub.

    Args:
        duration_s: Simulated time (s), > 0.
        dt_s: Requested (largest) step (s), > 0.
        output_rate_hz: Output sample rate (Hz), > 0 and <= 1 / dt_s.

    Returns:
        The :class:`OutputPlan` (samples at 0, T_out, ..., floor(duration / T_out) T_out).

    Raises:
        InputError: If the output rate exceeds the step rate.
    """
    period = 1.0 / output_rate_hz
    if period < dt_s * (1.0 - 1e-9):
        raise InputError("output_rate_hz", output_rate_hz, f"a rate <= 1/dt_s = {1.0 / dt_s:g} Hz")
    n_sub = max(1, math.ceil(period / dt_s - 1e-9))
    n_out = math.floor(duration_s / period + 1e-9) + 1
    return OutputPlan(period / n_sub, n_sub, n_out, period)
