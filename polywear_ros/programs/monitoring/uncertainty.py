"""Intervals on an OOR estimate: the noise and the model's remaining uncertainty (D44).

Pure numpy, no ROS. Two sources, combined by sampling (a parametric bootstrap of the estimate):

- **Noise** (the synchronous average's residual): the order coefficient dr_O of the mean
  revolution carries a complex noise whose power is the residual's between-revolution scatter
  over the revolutions averaged, ``s_O^2 / n`` seen through the FRF (``OorEstimate.
  noise_level_db``; the standard error of a mean of n revolutions, sigma / sqrt(n) for white
  noise of standard deviation sigma). A sample adds circular complex Gaussian noise of that
  power to every order.
- **Model** (the FRF parameters still uncertain after a calibration, or the configured prior):
  the log parameters theta = ln(p / p_model) are drawn from N(0, C) (C the calibration's
  widened covariance, :func:`~polywear_ros.programs.monitoring.calibrate.widened_covariance`,
  or the prior's diagonal). The coefficients follow theta to first order in the log
  (delta method): ``ln dr_O(theta) = ln dr_O + sum_j theta_j g_jO`` with the complex
  sensitivities ``g_jO = ln(dr_O^(j) / dr_O) / step_j`` from one inversion through the model at
  ``p_j exp(step_j)`` (``OorEstimate.coefficient_variants_m``; log-linear because a stiffer
  track scales every order's level by a number of dB, D39). test/test_monitoring_uncertainty.py
  compares it with inverting through the FRF of each sampled model.

Each sample's profile is rebuilt from the resolved orders (as the estimate's), giving a run-out
per sample; the interval is the sample quantiles ``(1 - confidence) / 2`` and ``(1 +
confidence) / 2`` (widened to hold the point estimate), and per order the same quantiles of the
level. The draws use a fixed seed, made once and shared by every estimate (common random
numbers: reproducible results, and the drawing paid once); :func:`oor_intervals` takes a
pipeline batch at once.
"""

from __future__ import annotations

import functools
import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.estimate import OorEstimate

__all__ = [
    "DEFAULT_INTERVAL_CONFIDENCE",
    "DEFAULT_INTERVAL_SAMPLES",
    "OorInterval",
    "ParameterUncertainty",
    "model_coefficients",
    "oor_interval",
    "oor_intervals",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

DEFAULT_INTERVAL_CONFIDENCE = 0.9
"""Two-sided confidence of the intervals (5 % below, 5 % above)."""

DEFAULT_INTERVAL_SAMPLES = 200
"""Samples per estimate (the 5 % quantile of 200 draws is the 10th smallest)."""

_REF_M = 1e-6  # dB re 1 um
_MAX_LOG_GAIN = math.log(10.0)  # a sample's model factor is held within +-20 dB
_POINTS_PER_CYCLE = 25.6  # of the highest resolved order, in the draws' profiles


@dataclass(frozen=True)
class ParameterUncertainty:
    """The FRF parameters' uncertainty: a covariance of their logs.

    Attributes:
        names: Dotted keys of the model file (``track.kz_npm``).
        covariance: Covariance of ln(p / p_model), shape (k, k).
        source: ``"calibration"`` (a fit's widened covariance) or ``"prior"`` (the configured
            relative range).
    """

    names: tuple[str, ...]
    covariance: FloatArray
    source: str

    def __post_init__(self) -> None:
        c = np.asarray(self.covariance, dtype=np.float64)
        k = len(self.names)
        if c.shape != (k, k) or not np.all(np.isfinite(c)) or np.any(np.diag(c) < 0.0):
            raise InputError(
                "covariance", f"shape {c.shape}", f"a finite ({k}, {k}) covariance, diagonal >= 0"
            )
        object.__setattr__(self, "covariance", readonly_array(c, None))

    @classmethod
    def prior(cls, names: Sequence[str], relative_range: float) -> ParameterUncertainty:
        """Independent parameters, each uniform within ``1 +- relative_range`` of the model's.

        The log of a factor uniform in [1 - r, 1 + r] spans ln(1 - r)..ln(1 + r); its variance
        is taken as that of a uniform over this span, (ln(1 + r) - ln(1 - r))^2 / 12 (0.179^2
        for r = 0.3).

        Args:
            names: The parameters.
            relative_range: r, in (0, 1).

        Returns:
            The prior.

        Raises:
            InputError: r outside (0, 1).
        """
        r = float(relative_range)
        if not (math.isfinite(r) and 0.0 < r < 1.0):
            raise InputError("relative_range", relative_range, "a fraction in (0, 1)")
        var = (math.log1p(r) - math.log1p(-r)) ** 2 / 12.0
        return cls(tuple(names), np.eye(len(names)) * var, "prior")

    @property
    def steps(self) -> FloatArray:
        """The finite-difference step of each log parameter: its 1-sigma."""
        return np.sqrt(np.diag(self.covariance))


@dataclass(frozen=True)
class OorInterval:
    """Intervals of one estimate (maps onto the OorProfile/ReprofilingAlert interval fields).

    Attributes:
        confidence: Two-sided confidence of every interval (0.9: 5 % each side).
        runout_lower_m: Lower bound of the run-out, m.
        runout_upper_m: Upper bound of the run-out, m.
        level_lower_db: Lower bound per order 1..m, dB re 1 um (NaN where the FRF is below
            its floor).
        level_upper_db: Upper bound per order, dB re 1 um.
        source: What entered: ``"noise"``, ``"noise+calibration"`` or ``"noise+prior"``.
        samples: Draws used.
    """

    confidence: float
    runout_lower_m: float
    runout_upper_m: float
    level_lower_db: FloatArray
    level_upper_db: FloatArray
    source: str
    samples: int

    @property
    def runout_width_m(self) -> float:
        """Upper minus lower bound of the run-out, m."""
        return self.runout_upper_m - self.runout_lower_m


def _runouts(coef: ComplexArray, grid_size: int) -> FloatArray:
    """Peak-to-peak of each row's profile (``profile_from_coefficients`` of every row)."""
    n, m = coef.shape
    orders = np.arange(1, m + 1)
    full = np.zeros((n, grid_size // 2 + 1), dtype=np.complex128)
    full[:, 1 : m + 1] = coef * (grid_size / 2j) * np.exp(1j * orders * (math.pi / grid_size))
    prof = np.fft.irfft(full, grid_size, axis=-1)
    return np.asarray(prof.max(axis=-1) - prof.min(axis=-1))


@functools.lru_cache(maxsize=8)
def _trig(orders: int, grid_size: int) -> tuple[FloatArray, FloatArray]:
    """sin(O theta_k), cos(O theta_k) at the theta cell centres, shape (orders, grid)."""
    theta = 2.0 * math.pi * (np.arange(grid_size) + 0.5) / grid_size
    arg = np.arange(1, orders + 1)[:, None] * theta[None, :]
    sin, cos = np.sin(arg), np.cos(arg)
    sin.flags.writeable = False
    cos.flags.writeable = False
    return sin, cos


def _runouts_of(coef: ComplexArray, orders: npt.NDArray[np.int64], grid_size: int) -> FloatArray:
    """:func:`_runouts` of rows holding only ``orders`` (1-based), by a matrix product.

    dr(theta) = sum over the orders of Re(c) sin(O theta) + Im(c) cos(O theta).
    """
    sin, cos = _trig(int(orders.max()), grid_size)
    rows = orders - 1
    prof = coef.real @ sin[rows] + coef.imag @ cos[rows]
    return np.asarray(prof.max(axis=-1) - prof.min(axis=-1))


def model_coefficients(
    estimate: OorEstimate, parameters: ParameterUncertainty, theta: npt.ArrayLike
) -> ComplexArray:
    """The order coefficients at log-parameter offsets ``theta``, to first order (delta method).

    ``dr_O(theta) = dr_O exp(sum_j theta_j g_jO)``, ``g_jO = ln(dr_O^(j) / dr_O) / step_j``
    from the estimate's variant coefficients (the model at ``p_j exp(step_j)``); the real part
    of the exponent is held within +-20 dB.

    Args:
        estimate: The estimate, with one variant per parameter.
        parameters: The parameters (their steps).
        theta: Offsets of ln(p / p_model), shape (draws, k).

    Returns:
        Coefficients, m, shape (draws, m) (the estimate's own where the FRF is below its floor).

    Raises:
        InputError: Variants that do not match the parameters.
    """
    k = len(parameters.names)
    th = np.asarray(theta, dtype=np.float64).reshape(-1, k)
    return _model_draws([estimate], parameters, th)[0]


def _model_draws(
    estimates: Sequence[OorEstimate], parameters: ParameterUncertainty, theta: FloatArray
) -> ComplexArray:
    """:func:`model_coefficients` of several estimates at the same draws, (E, draws, m)."""
    k = len(parameters.names)
    coef = np.stack([np.asarray(e.order_coefficients_m, dtype=np.complex128) for e in estimates])
    ok = np.stack([np.asarray(e.frf_ok, dtype=bool) for e in estimates])
    m = coef.shape[1]
    for e in estimates:
        var = e.coefficient_variants_m
        if var is None or var.shape != (k, m):
            raise InputError(
                "estimate.coefficient_variants_m",
                "none" if var is None else f"shape {var.shape}",
                f"one variant per parameter, shape ({k}, {m})",
            )
    var = np.stack([np.asarray(e.coefficient_variants_m) for e in estimates])  # (E, k, m)
    steps = parameters.steps
    nz = ((np.abs(coef) > 0.0) & ok)[:, None, :]
    ratio = np.where(nz, var / np.where(nz, coef[:, None, :], 1.0), 1.0)
    safe = np.where(steps > 0.0, steps, 1.0)[None, :, None]
    g = np.where(steps[None, :, None] > 0.0, np.log(ratio) / safe, 0.0)
    expo = theta.astype(np.complex128) @ g  # (E, draws, m)
    np.clip(expo.real, -_MAX_LOG_GAIN, _MAX_LOG_GAIN, out=expo.real)
    return np.asarray(coef[:, None, :] * np.exp(expo), dtype=np.complex128)


@functools.lru_cache(maxsize=16)
def _draws(samples: int, orders: int, parameters: int, seed: int) -> tuple[FloatArray, ...]:
    """Standard normal draws (noise real, noise imaginary, parameters), made once per shape.

    Every estimate uses the same draws (common random numbers): each interval is still that
    of its own estimate's distribution; the cost of drawing is paid once.
    """
    rng = np.random.default_rng(seed)
    out = (
        rng.standard_normal((samples, orders)),
        rng.standard_normal((samples, orders)),
        rng.standard_normal((samples, max(parameters, 1))),
    )
    for a in out:
        a.flags.writeable = False
    return out


def oor_interval(
    estimate: OorEstimate,
    *,
    parameters: ParameterUncertainty | None = None,
    confidence: float = DEFAULT_INTERVAL_CONFIDENCE,
    samples: int = DEFAULT_INTERVAL_SAMPLES,
    seed: int = 0,
) -> OorInterval:
    """The run-out and order-level intervals of an estimate (module docstring).

    Args:
        estimate: The estimate; with ``parameters`` its ``coefficient_variants_m`` must hold
            one variant per parameter, the model at ``p_j exp(step_j)``
            (:attr:`ParameterUncertainty.steps`).
        parameters: The model parameters' uncertainty (None: noise only).
        confidence: Two-sided confidence in (0, 1).
        samples: Draws (>= 20).
        seed: Seed of the draws.

    Returns:
        :class:`OorInterval`.

    Raises:
        InputError: A confidence outside (0, 1), too few samples, variants that do not match
            the parameters.
    """
    return oor_intervals(
        [estimate], parameters=parameters, confidence=confidence, samples=samples, seed=seed
    )[0]


def oor_intervals(
    estimates: Sequence[OorEstimate],
    *,
    parameters: ParameterUncertainty | None = None,
    confidence: float = DEFAULT_INTERVAL_CONFIDENCE,
    samples: int = DEFAULT_INTERVAL_SAMPLES,
    seed: int = 0,
) -> tuple[OorInterval, ...]:
    """:func:`oor_interval` of several estimates at once (one array operation for all).

    Args:
        estimates: Estimates with the same orders and profile grid (one pipeline batch).
        parameters: As :func:`oor_interval`, for every estimate.
        confidence: Two-sided confidence in (0, 1).
        samples: Draws (>= 20).
        seed: Seed of the draws.

    Returns:
        One :class:`OorInterval` per estimate.

    Raises:
        InputError: As :func:`oor_interval`; estimates of different orders or grids.
    """
    conf = float(confidence)
    if not (math.isfinite(conf) and 0.0 < conf < 1.0):
        raise InputError("confidence", confidence, "a fraction in (0, 1)")
    n = int(samples)
    if n < 20:
        raise InputError("samples", samples, "at least 20 draws")
    if not estimates:
        return ()
    shapes = {(e.orders.size, e.radius_deviation_m.size) for e in estimates}
    if len(shapes) != 1:
        raise InputError("estimates", sorted(shapes), "one number of orders and one grid")
    m, grid = shapes.pop()
    coef = np.stack([np.asarray(e.order_coefficients_m, dtype=np.complex128) for e in estimates])
    ok = np.stack([np.asarray(e.frf_ok, dtype=bool) for e in estimates])
    resolved = np.stack([np.asarray(e.resolved, dtype=bool) for e in estimates])
    noise_db = np.stack([np.asarray(e.noise_level_db, dtype=np.float64) for e in estimates])
    with np.errstate(over="ignore", invalid="ignore"):
        power = np.where(ok, _REF_M**2 * 10.0 ** (noise_db / 10.0), 0.0)
    power = np.where(np.isfinite(power), power, 0.0)
    k = 0 if parameters is None else len(parameters.names)
    z_re, z_im, z_theta = _draws(n, m, k, int(seed))
    noise = np.sqrt(power / 2.0)[:, None, :] * (z_re + 1j * z_im)[None, :, :]  # (E, S, m)
    source = "noise"
    modelled = np.broadcast_to(coef[:, None, :], noise.shape)
    if parameters is not None and k:
        w, v = np.linalg.eigh(np.asarray(parameters.covariance))
        theta = z_theta[:, :k] @ (v * np.sqrt(np.clip(w, 0.0, None))).T  # (S, k)
        modelled = _model_draws(estimates, parameters, theta)
        source = f"noise+{parameters.source}"
    drawn = modelled + noise
    points = np.array([float(e.runout_m) for e in estimates])
    # the draws' run-outs on a coarser grid: at least _POINTS_PER_CYCLE points per cycle of the
    # highest resolved order (a peak is then missed by at most 1 - cos(pi / 25.6) = 0.75 %),
    # a power of two, scaled by the point estimate's fine / coarse ratio; no resolved order,
    # no run-out (0, as the estimate's)
    runs = np.zeros((len(estimates), n))
    for i in range(len(estimates)):
        orders = np.flatnonzero(resolved[i]) + 1
        if not orders.size:
            continue
        size = int(min(grid, 2 ** math.ceil(math.log2(max(_POINTS_PER_CYCLE * orders[-1], 64)))))
        point_coarse = float(_runouts_of(coef[i, orders - 1][None, :], orders, size)[0])
        scale = points[i] / point_coarse if point_coarse > 0.0 else 1.0
        runs[i] = _runouts_of(drawn[i][:, orders - 1], orders, size) * scale
    a = 0.5 * (1.0 - conf)
    r_lo, r_hi = np.quantile(runs, [a, 1.0 - a], axis=1)
    with np.errstate(divide="ignore"):  # single precision: ample for quantiles of dB levels
        d32 = (drawn / _REF_M).astype(np.complex64)
        levels = 10.0 * np.log10(d32.real**2 + d32.imag**2)
    l_lo, l_hi = np.quantile(levels, [a, 1.0 - a], axis=1)  # (E, m)
    out = []
    for i, e in enumerate(estimates):
        point_db = np.asarray(e.order_level_db, dtype=np.float64)
        lo = np.where(ok[i], np.minimum(l_lo[i], point_db), np.nan)
        hi = np.where(ok[i], np.maximum(l_hi[i], point_db), np.nan)
        out.append(
            OorInterval(
                confidence=conf,
                runout_lower_m=min(float(r_lo[i]), float(points[i])),
                runout_upper_m=max(float(r_hi[i]), float(points[i])),
                level_lower_db=readonly_array(np.asarray(lo, dtype=np.float64), None, copy=False),
                level_upper_db=readonly_array(np.asarray(hi, dtype=np.float64), None, copy=False),
                source=source,
                samples=n,
            )
        )
    return tuple(out)
