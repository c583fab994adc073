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

Confidence interval: the crossing distance d_limit = (y_L - a) / b is a ratio of fitted
parameters; its standard error follows from the parameter covariance by the delta method,
``var(d) = (var(a) + d^2 var(b) + 2 d cov(a, b)) / b^2``, and the interval is d +- t s with the
Student-t quantile on n - 2 degrees of freedom (needs n >= 3; NaN bounds otherwise). The lower
bound is clipped at 0. The caller passes the estimates since the last re-profiling only (a
re-profiling breaks the trend).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np
import numpy.typing as npt
from scipy import stats

from polywear_ros.core.errors import InputError

__all__ = ["Forecast", "distance_to_limit", "recent_window"]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class Forecast:
    """Result of :func:`distance_to_limit`.

    Attributes:
        distance_to_limit_m: Running distance left from the latest estimate until the fitted
            trend reaches the limit, m (NaN: no growing trend or too few points; 0: at or above).
        lower_m: Lower bound of the confidence interval, m (NaN when not available).
        upper_m: Upper bound, m (inf when the slope is not significantly > 0 at that level).
        limit_distance_m: Distance (same origin as the input) at which the limit is reached, m.
        model: ``"exponential"`` or ``"linear"``.
        slope: b of the fit: 1/m (exponential: growth rate of ln run-out) or m/m (linear).
        intercept: a of the fit: ln(m) (exponential) or m (linear).
        n_points: Points used.
        confidence: The interval's confidence level.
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


def distance_to_limit(
    distance_m: npt.ArrayLike,
    runout_m: npt.ArrayLike,
    limit_m: float,
    model: Literal["exponential", "linear"] = "exponential",
    *,
    min_points: int = 3,
    confidence: float = 0.9,
    window_m: float = math.inf,
) -> Forecast:
    """Forecast the running distance left until the run-out reaches ``limit_m`` (module docstring).

    Args:
        distance_m: Running distance of each estimate, m, shape ``(n,)`` (any order; at least
            two distinct values).
        runout_m: Run-out estimates, m, shape ``(n,)`` (> 0 for the exponential model).
        limit_m: The run-out limit, m (> 0; e.g. the depot 0.2 mm).
        model: ``"exponential"`` (default) or ``"linear"``.
        min_points: Fewest points for a forecast (>= 2).
        confidence: Confidence level of the interval, in (0, 1).
        window_m: Fit only the estimates within this distance before the latest one, m (at
            least the last ``min_points``; inf: all). Polygonal growth slows with distance
            (seed Table 5-1), so a trend over the whole history crosses the limit too early
            (docs/decisions.md D34: 10,000 km in the monitor and the store alike).

    Returns:
        :class:`Forecast` (NaN distance when no growing trend can be fitted; ``n_points``
        counts the estimates fitted).

    Raises:
        InputError: Non-finite or mismatched inputs, a bad limit, model, min_points or
            confidence.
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
    conf = float(confidence)
    if not 0.0 < conf < 1.0:
        raise InputError("confidence", confidence, "a level in (0, 1)")
    window = float(window_m)
    if not window > 0.0:
        raise InputError("window_m", window_m, "a distance > 0 m (inf: the whole history)")
    if math.isfinite(window) and d.size:
        order = np.argsort(d, kind="stable")
        keep = recent_window(d[order], window, min_points)
        d, y = d[order][keep], y[order][keep]
    nan = math.nan
    n = d.size
    empty = Forecast(nan, nan, nan, nan, model, nan, nan, n, conf)
    if n < min_points or np.ptp(d) <= 0.0:
        return empty
    if model == "exponential":
        if np.any(y <= 0.0):
            return empty
        z, target = np.log(y), math.log(lim)
    else:
        z, target = y, lim
    dm = float(d.mean())
    x = d - dm  # centred: a (at the mean distance) and b are uncorrelated
    sxx = float(np.sum(x * x))
    b = float(np.sum(x * (z - z.mean())) / sxx)
    a_c = float(z.mean())
    intercept = a_c - b * dm
    d_last = float(d.max())
    if not b > 0.0:
        return Forecast(nan, nan, nan, nan, model, b, intercept, n, conf)
    d_lim = dm + (target - a_c) / b
    left = max(0.0, d_lim - d_last)
    lower = upper = nan
    if n >= 3:
        resid = z - (a_c + b * x)
        s2 = float(np.sum(resid**2) / (n - 2))
        var_a, var_b = s2 / n, s2 / sxx
        xc = d_lim - dm
        sd = math.sqrt(max(0.0, (var_a + xc * xc * var_b) / (b * b)))
        tq = float(stats.t.ppf(0.5 + conf / 2.0, n - 2))
        lower = max(0.0, d_lim - tq * sd - d_last)
        # if the slope is not significantly positive the crossing may be arbitrarily far
        upper = d_lim + tq * sd - d_last if b > tq * math.sqrt(var_b) else math.inf
    return Forecast(left, lower, upper, d_lim, model, b, intercept, n, conf)
