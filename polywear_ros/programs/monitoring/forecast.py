"""Forecast of the running distance left until a run-out limit, from the trend of the estimates.

Pure numpy/scipy, no ROS. Distances in m, run-outs in m.

Models (``model=``):

- ``"exponential"`` (default): ln(run-out) linear in distance, run-out = exp(a + b d). Chosen
  because polygonal wear grows geometrically: the seed's prediction multiplies each order by a
  constant growth ratio per iteration (Eq. 3-2/3-3, a linear feedback loop, so orders grow
  exponentially with distance), and the tracking test (seed 5.3, Table 5-1 and Figure 5-9) shows
  the 19th-order level rising roughly linearly in dB: 12 dB after re-profiling, 18.96 dB after
  27,400 km, 22.74 dB after 49,800 km. A level linear in dB is an exponential amplitude. It is
  also the cautious choice: for a growing trend it reaches the limit earlier than a straight
  line through the same points would once the growth accelerates.
- ``"linear"``: run-out = a + b d (ordinary least squares), for short spans or when the growth
  is not yet geometric.

Both fit by least squares (the exponential in log space). The distance to the limit is
``d_limit - d_last`` with d_limit the distance where the fitted trend reaches the limit and
d_last the distance of the latest estimate (0 when the latest fitted value is already at or above
the limit). NaN is returned when the trend does not grow (slope <= 0), with fewer than
``min_points`` points, or with a non-positive run-out in the exponential model.

Intervals (``interval=``):

- ``"growth_law"`` (default, docs/decisions.md D47): a prediction interval of the distance left
  that includes the error of the growth law, not only the fit's. Split conformal prediction
  (Vovk, Gammerman and Shafer, Algorithmic Learning in a Random World, 2005; Lei, G'Sell,
  Rinaldo, Tibshirani and Wasserman, J. Am. Stat. Assoc. 113 (2018) 1094-1111) in its Mondrian
  form (the calibration split into bins of a taxonomy known at forecast time; Vovk et al. 2005
  ch. 4; Bostrom and Johansson, Mondrian conformal regressors, PMLR 128, 2020): the score of a
  forecast is s = ln((D + g) / (D_hat + g)) with D the true distance left, D_hat >= 0 the fitted
  trend's (0 when it crossed already), g the mean gap between the fitted estimates (so that a
  trend at the limit has a finite score); the bins are the extrapolation ratio
  rho = (D_hat + g) / span of the fitted estimates. The quantiles of s per bin come from
  TRAINING histories (``programs/studies/forecast_training.py``: growth laws, parameters and
  seeds disjoint from the held-out check's) and ship as ``data/forecast_growth_law_error.yaml``;
  the interval is ``[(D_hat + g) e^q_lo - g, (D_hat + g) e^q_hi - g]`` (lower clipped at 0), q
  the (1 -+ confidence) / 2 quantiles of the trend's bin. Its coverage holds for histories
  like the training ones (exchangeable with them), which the held-out laws check
  (``programs/studies/forecast_holdout.py``).
- ``"fit"``: the parameter uncertainty of the fitted trend only (the interval before D47): the
  crossing distance d_limit = (y_L - a) / b is a ratio of fitted parameters; its standard error
  follows from the parameter covariance by the delta method,
  ``var(d) = (var(a) + d^2 var(b) + 2 d cov(a, b)) / b^2``, and the interval is d +- t s with the
  Student-t quantile on n - 2 degrees of freedom. It assumes the model is the true law: on
  growth that slows it held 31-69 % of the held-out forecasts (D34).

Both need n >= 3 (NaN bounds otherwise). The upper bound is inf when the slope is not
significantly > 0 (b <= t s_b, t the two-sided 90 % quantile on n - 2 degrees of freedom): the
crossing may then be arbitrarily far. The caller passes the estimates since the last
re-profiling only (a re-profiling breaks the trend).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass
from importlib import resources
from typing import Literal

import numpy as np
import numpy.typing as npt
import yaml
from scipy import stats

from polywear_ros.core.errors import InputError

__all__ = [
    "SIGNIFICANCE_CONFIDENCE",
    "Forecast",
    "GrowthLawError",
    "TrendCrossing",
    "distance_to_limit",
    "growth_law_error",
    "recent_window",
    "trend_crossing",
]

FloatArray = npt.NDArray[np.float64]

#: The slope counts as growing when b > t s_b, t the two-sided quantile of this level (D34).
SIGNIFICANCE_CONFIDENCE = 0.9
GROWTH_LAW_ERROR_FILE = "forecast_growth_law_error.yaml"


@dataclass(frozen=True)
class Forecast:
    """Result of :func:`distance_to_limit`.

    Attributes:
        distance_to_limit_m: Running distance left from the latest estimate until the fitted
            trend reaches the limit, m (NaN: no growing trend or too few points; 0: at or above).
        lower_m: Lower bound of the interval of the distance left, m (NaN when not available).
        upper_m: Upper bound, m (inf when the slope is not significantly > 0).
        limit_distance_m: Distance (same origin as the input) at which the limit is reached, m.
        model: ``"exponential"`` or ``"linear"``.
        slope: b of the fit: 1/m (exponential: growth rate of ln run-out) or m/m (linear).
        intercept: a of the fit: ln(m) (exponential) or m (linear).
        n_points: Points used.
        confidence: The interval's level.
        interval: ``"growth_law"`` (prediction interval with the growth-law error, D47) or
            ``"fit"`` (the fit's parameter uncertainty only).
    """

    distance_to_limit_m: float
    lower_m: float
    upper_m: float
    limit_distance_m: float
    model: str
    slope: float
    intercept: float
    n_points: int
    confidence: float
    interval: str = "growth_law"


@dataclass(frozen=True)
class TrendCrossing:
    """The fitted trend's crossing of the limit and what the interval needs (module docstring).

    Attributes:
        model: ``"exponential"`` or ``"linear"``.
        n_points: Estimates fitted.
        slope: b, 1/m (exponential) or m/m (linear); NaN without a fit.
        intercept: a, ln(m) or m (at distance 0).
        limit_distance_m: Where the trend reaches the limit, m (NaN: slope <= 0).
        left_m: ``limit_distance_m`` - the latest estimate's distance, m (may be < 0).
        span_m: Distance from the first to the latest fitted estimate, m.
        gap_m: Mean gap between the fitted estimates, span / (n - 1), m.
        delta_sd_m: Delta-method standard error of the crossing, m (NaN for n < 3).
        slope_sd: Standard error of b (NaN for n < 3).
        significant: b > t s_b at :data:`SIGNIFICANCE_CONFIDENCE` (False for n < 3).
    """

    model: str
    n_points: int
    slope: float
    intercept: float
    limit_distance_m: float
    left_m: float
    span_m: float
    gap_m: float
    delta_sd_m: float
    slope_sd: float
    significant: bool

    @property
    def extrapolation_ratio(self) -> float:
        """Rho = (max(left, 0) + gap) / span: how far past the data the trend is read."""
        return (max(self.left_m, 0.0) + self.gap_m) / self.span_m


@dataclass(frozen=True)
class GrowthLawError:
    """Calibrated quantiles of the growth-law score s = ln((D + g) / (D_hat + g)) (module doc).

    Attributes:
        model: The trend model it was calibrated for.
        rho_edges: Inner edges of the extrapolation-ratio bins, ascending (k edges: k+1 bins).
        probabilities: The tail probabilities of the quantiles, ascending in (0, 1).
        quantiles: Per bin, the score's quantile at each probability.
        counts: Training forecasts per bin.
        source: How the table was made (laws, seeds, noise, window).
    """

    model: str
    rho_edges: tuple[float, ...]
    probabilities: tuple[float, ...]
    quantiles: tuple[tuple[float, ...], ...]
    counts: tuple[int, ...]
    source: str

    def score_bounds(self, rho: float, confidence: float) -> tuple[float, float]:
        """The (1 - c) / 2 and (1 + c) / 2 quantiles of s in the bin of ``rho``.

        Raises:
            InputError: A confidence whose tails lie outside the table's probabilities.
        """
        lo_p, hi_p = 0.5 - confidence / 2.0, 0.5 + confidence / 2.0
        p = np.asarray(self.probabilities)
        if lo_p < p[0] - 1e-12 or hi_p > p[-1] + 1e-12:
            raise InputError(
                "confidence",
                confidence,
                f"a level whose tails lie in the calibrated {p[0]:g}..{p[-1]:g}",
            )
        q = np.asarray(self.quantiles[int(np.searchsorted(self.rho_edges, rho, side="right"))])
        return float(np.interp(lo_p, p, q)), float(np.interp(hi_p, p, q))


@functools.cache
def growth_law_error(model: str = "exponential") -> GrowthLawError:
    """The shipped calibration of ``model`` (``data/forecast_growth_law_error.yaml``, D47).

    Raises:
        InputError: A model without a calibration.
    """
    text = resources.files(__package__).joinpath("data", GROWTH_LAW_ERROR_FILE).read_text()
    doc = yaml.safe_load(text)
    tables = doc["models"]
    if model not in tables:
        raise InputError("model", model, f"one of the calibrated {', '.join(sorted(tables))}")
    t = tables[model]
    return GrowthLawError(
        model=model,
        rho_edges=tuple(float(v) for v in t["rho_edges"]),
        probabilities=tuple(float(v) for v in doc["probabilities"]),
        quantiles=tuple(tuple(float(v) for v in row) for row in t["quantiles"]),
        counts=tuple(int(v) for v in t["counts"]),
        source=str(doc["source"]),
    )


def _vector(x: npt.ArrayLike, name: str) -> FloatArray:
    try:
        a = np.asarray(x, dtype=np.float64)
    except (TypeError, ValueError) as exc:
        raise InputError(name, x, "a 1-D array of numbers") from exc
    if a.ndim != 1:
        raise InputError(name, f"array of shape {a.shape}", "a 1-D array")
    if not np.all(np.isfinite(a)):
        k = int(np.flatnonzero(~np.isfinite(a))[0])
        raise InputError(name, f"non-finite value {a[k]!r} at index {k}", "finite numbers")
    return a


def recent_window(
    distance_m: npt.ArrayLike, window_m: float, min_points: int
) -> npt.NDArray[np.bool_]:
    """Which estimates the forecast fits: those within ``window_m`` before the latest.

    Args:
        distance_m: Running distance of each estimate, m, shape ``(n,)``, ascending.
        window_m: The window, m (> 0; inf: all).
        min_points: At least this many of the latest are kept (the window is extended back).

    Returns:
        Boolean mask, shape ``(n,)``.
    """
    d = np.asarray(distance_m, dtype=np.float64)
    if d.size == 0:
        return np.zeros(0, dtype=bool)
    recent = d >= d[-1] - float(window_m)
    if int(recent.sum()) >= min_points:
        return recent
    return np.arange(d.size) >= d.size - min_points


def _fit(d: FloatArray, z: FloatArray, target: float, model: str) -> TrendCrossing:
    """Least squares of z on d (ascending, n >= 2, span > 0) and the crossing of ``target``."""
    nan = math.nan
    n = d.size
    dm = float(d.mean())
    x = d - dm  # centred: a (at the mean distance) and b are uncorrelated
    sxx = float(np.sum(x * x))
    b = float(np.sum(x * (z - z.mean())) / sxx)
    a_c = float(z.mean())
    span = float(d[-1] - d[0])
    gap = span / (n - 1)
    d_lim = dm + (target - a_c) / b if b > 0.0 else nan
    sd = sd_b = nan
    significant = False
    if n >= 3:
        resid = z - (a_c + b * x)
        s2 = float(np.sum(resid**2) / (n - 2))
        var_a, var_b = s2 / n, s2 / sxx
        sd_b = math.sqrt(var_b)
        tq = float(stats.t.ppf(0.5 + SIGNIFICANCE_CONFIDENCE / 2.0, n - 2))
        significant = b > tq * sd_b
        if b > 0.0:
            xc = d_lim - dm
            sd = math.sqrt(max(0.0, (var_a + xc * xc * var_b) / (b * b)))
    return TrendCrossing(
        model, n, b, a_c - b * dm, d_lim, d_lim - float(d[-1]), span, gap, sd, sd_b, significant
    )


def trend_crossing(
    distance_m: npt.ArrayLike,
    runout_m: npt.ArrayLike,
    limit_m: float,
    model: Literal["exponential", "linear"] = "exponential",
    *,
    min_points: int = 3,
    window_m: float = math.inf,
) -> TrendCrossing | None:
    """The trend fitted over the window and its crossing of the limit (no interval).

    The part of :func:`distance_to_limit` that the calibration of its growth-law interval
    (``programs/studies/forecast_training.py``) shares with it: the same selection and fit.

    Args:
        distance_m: Running distance of each estimate, m, shape ``(n,)`` (any order).
        runout_m: Run-out estimates, m, shape ``(n,)``.
        limit_m: The run-out limit, m (> 0).
        model: ``"exponential"`` or ``"linear"``.
        min_points: Fewest points for a fit (>= 2).
        window_m: Fit only the estimates within this distance before the latest one, m (at
            least the last ``min_points``; inf: all).

    Returns:
        The :class:`TrendCrossing`, or None with fewer than ``min_points`` points, no spread
        of distance, or a non-positive run-out in the exponential model.

    Raises:
        InputError: Non-finite or mismatched inputs, a bad limit, model, min_points or window.
    """
    d = _vector(distance_m, "distance_m")
    y = _vector(runout_m, "runout_m")
    if d.shape != y.shape:
        raise InputError("runout_m", f"shape {y.shape}", f"the shape of distance_m {d.shape}")
    lim = float(limit_m)
    if not math.isfinite(lim) or lim <= 0.0:
        raise InputError("limit_m", limit_m, "a run-out limit > 0 m")
    if model not in ("exponential", "linear"):
        raise InputError("model", model, "'exponential' or 'linear'")
    if isinstance(min_points, bool) or not isinstance(min_points, int) or min_points < 2:
        raise InputError("min_points", min_points, "an integer >= 2")
    window = float(window_m)
    if not window > 0.0:
        raise InputError("window_m", window_m, "a distance > 0 m (inf: the whole history)")
    order = np.argsort(d, kind="stable")
    d, y = d[order], y[order]
    if math.isfinite(window) and d.size:
        keep = recent_window(d, window, min_points)
        d, y = d[keep], y[keep]
    if d.size < min_points or d.size < 2 or np.ptp(d) <= 0.0:
        return None
    if model == "exponential":
        if np.any(y <= 0.0):
            return None
        return _fit(d, np.log(y), math.log(lim), model)
    return _fit(d, y, lim, model)


def distance_to_limit(
    distance_m: npt.ArrayLike,
    runout_m: npt.ArrayLike,
    limit_m: float,
    model: Literal["exponential", "linear"] = "exponential",
    *,
    min_points: int = 3,
    confidence: float = 0.9,
    window_m: float = math.inf,
    interval: Literal["growth_law", "fit"] = "growth_law",
) -> Forecast:
    """Forecast the running distance left until the run-out reaches ``limit_m`` (module docstring).

    Args:
        distance_m: Running distance of each estimate, m, shape ``(n,)`` (any order; at least
            two distinct values).
        runout_m: Run-out estimates, m, shape ``(n,)`` (> 0 for the exponential model).
        limit_m: The run-out limit, m (> 0; e.g. the depot 0.2 mm).
        model: ``"exponential"`` (default) or ``"linear"``.
        min_points: Fewest points for a forecast (>= 2).
        confidence: Level of the interval, in (0, 1) (``"growth_law"``: 0.01..0.99, the
            calibrated tails).
        window_m: Fit only the estimates within this distance before the latest one, m (at
            least the last ``min_points``; inf: all). Polygonal growth slows with distance
            (seed Table 5-1), so a trend over the whole history crosses the limit too early
            (docs/decisions.md D34: 10,000 km in the monitor and the store alike).
        interval: ``"growth_law"`` (default: the prediction interval with the growth-law
            error, calibrated for the 10,000 km window, D47) or ``"fit"`` (the fit's
            parameter uncertainty only).

    Returns:
        :class:`Forecast` (NaN distance when no growing trend can be fitted; ``n_points``
        counts the estimates fitted).

    Raises:
        InputError: Non-finite or mismatched inputs, a bad limit, model, min_points,
            confidence or interval.
    """
    conf = float(confidence)
    if not 0.0 < conf < 1.0:
        raise InputError("confidence", confidence, "a level in (0, 1)")
    if interval not in ("growth_law", "fit"):
        raise InputError("interval", interval, "'growth_law' or 'fit'")
    table = growth_law_error(model) if interval == "growth_law" else None
    if table is not None:
        table.score_bounds(1.0, conf)  # checks the level
    tc = trend_crossing(
        distance_m, runout_m, limit_m, model, min_points=min_points, window_m=window_m
    )
    nan = math.nan
    if tc is None:
        d = np.sort(np.asarray(distance_m, dtype=np.float64))
        n = int(recent_window(d, window_m, min_points).sum()) if math.isfinite(window_m) else d.size
        return Forecast(nan, nan, nan, nan, model, nan, nan, n, conf, interval)
    if not tc.slope > 0.0:
        return Forecast(
            nan, nan, nan, nan, model, tc.slope, tc.intercept, tc.n_points, conf, interval
        )
    left = max(0.0, tc.left_m)
    lower = upper = nan
    if tc.n_points >= 3:
        if table is not None:
            q_lo, q_hi = table.score_bounds(tc.extrapolation_ratio, conf)
            base = left + tc.gap_m
            lower = max(0.0, base * math.exp(q_lo) - tc.gap_m)
            upper = base * math.exp(q_hi) - tc.gap_m
        else:
            tq = float(stats.t.ppf(0.5 + conf / 2.0, tc.n_points - 2))
            lower = max(0.0, tc.left_m - tq * tc.delta_sd_m)
            upper = tc.left_m + tq * tc.delta_sd_m
        # if the slope is not significantly positive the crossing may be arbitrarily far
        if not tc.significant:
            upper = math.inf
    return Forecast(
        left,
        lower,
        upper,
        tc.limit_distance_m,
        model,
        tc.slope,
        tc.intercept,
        tc.n_points,
        conf,
        interval,
    )
