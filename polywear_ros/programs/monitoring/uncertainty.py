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
level. The draws use a fixed seed (the same draws for every estimate: reproducible results).
"""

from __future__ import annotations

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
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

DEFAULT_INTERVAL_CONFIDENCE = 0.9
"""Two-sided confidence of the intervals (5 % below, 5 % above)."""

DEFAULT_INTERVAL_SAMPLES = 200
"""Samples per estimate (the 5 % quantile of 200 draws is the 10th smallest)."""

_REF_M = 1e-6  # dB re 1 um
_MAX_LOG_GAIN = math.log(10.0)  # a sample's model factor is held within +-20 dB
_RUNOUT_GRID = 1024  # points per turn of the draws' profiles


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


def _quantiles(x: FloatArray, confidence: float) -> tuple[FloatArray, FloatArray]:
    a = 0.5 * (1.0 - confidence)
    lo, hi = np.quantile(x, [a, 1.0 - a], axis=0)
    return np.asarray(lo), np.asarray(hi)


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
    coef = np.asarray(estimate.order_coefficients_m, dtype=np.complex128)
    ok = np.asarray(estimate.frf_ok, dtype=bool)
    var = estimate.coefficient_variants_m
    k = len(parameters.names)
    if var is None or var.shape != (k, coef.size):
        raise InputError(
            "estimate.coefficient_variants_m",
            "none" if var is None else f"shape {var.shape}",
            f"one variant per parameter, shape ({k}, {coef.size})",
        )
    steps = parameters.steps
    nz = (np.abs(coef) > 0.0) & ok
    ratio = np.where(nz, var / np.where(nz, coef, 1.0), 1.0)
    safe = np.where(steps > 0.0, steps, 1.0)[:, None]
    g = np.where(steps[:, None] > 0.0, np.log(ratio) / safe, 0.0)
    expo = np.asarray(theta, dtype=np.float64).reshape(-1, k) @ g
    expo = np.clip(expo.real, -_MAX_LOG_GAIN, _MAX_LOG_GAIN) + 1j * expo.imag
    return np.asarray(coef[None, :] * np.exp(expo), dtype=np.complex128)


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
    conf = float(confidence)
    if not (math.isfinite(conf) and 0.0 < conf < 1.0):
        raise InputError("confidence", confidence, "a fraction in (0, 1)")
    n = int(samples)
    if n < 20:
        raise InputError("samples", samples, "at least 20 draws")
    coef = np.asarray(estimate.order_coefficients_m, dtype=np.complex128)
    ok = np.asarray(estimate.frf_ok, dtype=bool)
    resolved = np.asarray(estimate.resolved, dtype=bool)
    grid = int(estimate.radius_deviation_m.size)
    with np.errstate(over="ignore"):
        power = np.where(ok, _REF_M**2 * 10.0 ** (np.asarray(estimate.noise_level_db) / 10.0), 0.0)
    power = np.where(np.isfinite(power), power, 0.0)
    rng = np.random.default_rng(seed)
    noise = np.sqrt(power / 2.0) * (
        rng.standard_normal((n, coef.size)) + 1j * rng.standard_normal((n, coef.size))
    )
    source = "noise"
    modelled = np.broadcast_to(coef, (n, coef.size))
    if parameters is not None and len(parameters.names):
        k = len(parameters.names)
        w, v = np.linalg.eigh(np.asarray(parameters.covariance))
        theta = rng.standard_normal((n, k)) @ (v * np.sqrt(np.clip(w, 0.0, None))).T
        modelled = model_coefficients(estimate, parameters, theta)
        source = f"noise+{parameters.source}"
    drawn = modelled + noise
    kept = np.where(resolved[None, :], drawn, 0.0)
    point = float(estimate.runout_m)
    # the draws' run-outs on a coarser grid (orders <= 40 on 1024 points: a peak is missed by
    # at most 1 - cos(pi 40 / 1024) = 0.75 %), scaled by the point estimate's fine / coarse
    # ratio: a fourth of the cost of the estimate's own 4096 points
    coarse = min(grid, _RUNOUT_GRID)
    point_coarse = float(_runouts(np.where(resolved, coef, 0.0)[None, :], coarse)[0])
    scale = point / point_coarse if point_coarse > 0.0 else 1.0
    r_lo, r_hi = _quantiles(_runouts(kept, coarse) * scale, conf)
    with np.errstate(divide="ignore"):
        levels = 20.0 * np.log10(np.abs(drawn) / _REF_M)
    l_lo, l_hi = _quantiles(levels, conf)
    point_db = np.asarray(estimate.order_level_db, dtype=np.float64)
    l_lo = np.where(ok, np.minimum(l_lo, point_db), np.nan)
    l_hi = np.where(ok, np.maximum(l_hi, point_db), np.nan)
    return OorInterval(
        confidence=conf,
        runout_lower_m=min(float(r_lo), point),
        runout_upper_m=max(float(r_hi), point),
        level_lower_db=readonly_array(np.asarray(l_lo, dtype=np.float64), None, copy=False),
        level_upper_db=readonly_array(np.asarray(l_hi, dtype=np.float64), None, copy=False),
        source=source,
        samples=n,
    )
