"""Tests of monitoring.forecast: distance to the run-out limit, exponential and linear trends."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring import forecast
from polywear_ros.programs.monitoring.forecast import distance_to_limit

LIM = 0.2e-3


def test_exponential_exact() -> None:
    d = np.linspace(0, 40e6, 6)  # 0 .. 40,000 km
    b = math.log(2) / 20e6  # doubling every 20,000 km
    y = 0.05e-3 * np.exp(b * d)  # reaches 0.2 mm (x4) at 40,000 km
    f = distance_to_limit(d[:-1], y[:-1], LIM, interval="fit")
    assert f.model == "exponential"
    assert f.limit_distance_m == pytest.approx(40e6, rel=1e-9)
    assert f.distance_to_limit_m == pytest.approx(8e6, rel=1e-9)  # from 32,000 km
    assert f.slope == pytest.approx(b)
    assert f.lower_m == pytest.approx(f.distance_to_limit_m, rel=1e-6)  # exact data: no spread
    assert f.upper_m == pytest.approx(f.distance_to_limit_m, rel=1e-6)


def test_linear_exact_and_model_choice_matters() -> None:
    d = np.array([0.0, 10e6, 20e6, 30e6])
    y = 0.05e-3 + 4e-12 * d  # 0.05 .. 0.17 mm
    lin = distance_to_limit(d, y, LIM, "linear")
    assert lin.distance_to_limit_m == pytest.approx(7.5e6, rel=1e-9)
    exp = distance_to_limit(d, y, LIM)
    assert math.isfinite(exp.distance_to_limit_m)
    assert exp.distance_to_limit_m != pytest.approx(lin.distance_to_limit_m, rel=0.01)


def test_not_growing_or_too_few_points_is_nan() -> None:
    d = np.array([0.0, 1e6, 2e6, 3e6])
    for y in (np.full(4, 0.1e-3), 0.1e-3 - 1e-11 * d):
        for model in ("exponential", "linear"):
            assert math.isnan(distance_to_limit(d, y, LIM, model).distance_to_limit_m)
    assert math.isnan(distance_to_limit(d[:2], [0.1e-3, 0.12e-3], LIM).distance_to_limit_m)
    assert math.isnan(
        distance_to_limit([1e6, 1e6, 1e6], [1e-4, 1.1e-4, 1.2e-4], LIM).distance_to_limit_m
    )
    # two points are enough when asked for, without an interval
    two = distance_to_limit(d[:2], [0.1e-3, 0.12e-3], LIM, min_points=2)
    assert math.isfinite(two.distance_to_limit_m)
    assert math.isnan(two.lower_m)


def test_already_above_limit_is_zero() -> None:
    d = np.array([0.0, 1e6, 2e6])
    assert distance_to_limit(d, [0.15e-3, 0.2e-3, 0.26e-3], LIM).distance_to_limit_m == 0.0


def test_interval_contains_truth_with_noise() -> None:
    rng = np.random.default_rng(4)
    d = np.linspace(0, 30e6, 12)
    b = math.log(2) / 20e6
    truth = math.log(LIM / 0.05e-3) / b
    hits = 0
    for _ in range(200):
        y = 0.05e-3 * np.exp(b * d + rng.normal(0, 0.05, d.size))
        f = distance_to_limit(d, y, LIM, confidence=0.9, interval="fit")
        assert f.lower_m <= f.distance_to_limit_m <= f.upper_m
        hits += f.lower_m <= truth - d[-1] <= f.upper_m
    assert 0.8 <= hits / 200 <= 0.97


def test_bad_input() -> None:
    with pytest.raises(InputError) as err:
        distance_to_limit([0, 1, np.nan], [1e-4, 1e-4, 1e-4], LIM)
    assert err.value.input_name == "distance_m"
    with pytest.raises(InputError):
        distance_to_limit([0, 1], [1e-4], LIM)
    with pytest.raises(InputError):
        distance_to_limit([0, 1, 2], [1e-4, 1e-4, 1e-4], 0.0)
    with pytest.raises(InputError):
        distance_to_limit([0, 1, 2], [1e-4, 1e-4, 1e-4], LIM, "cubic")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="interval"):
        distance_to_limit([0, 1, 2], [1e-4, 2e-4, 3e-4], LIM, interval="wide")  # type: ignore[arg-type]
    with pytest.raises(InputError, match="confidence"):  # tails outside the calibrated ones
        distance_to_limit([0, 1, 2], [1e-4, 2e-4, 3e-4], LIM, confidence=0.999)


def _table_quantiles(model: str, rho: float, conf: float) -> tuple[float, float]:
    """The shipped table read with plain yaml: the bin of rho, the tails interpolated."""
    path = Path(forecast.__file__).parent / "data" / "forecast_growth_law_error.yaml"
    doc = yaml.safe_load(path.read_text())
    t = doc["models"][model]
    k = sum(rho >= e for e in t["rho_edges"])
    p, q = doc["probabilities"], t["quantiles"][k]
    return float(np.interp(0.5 - conf / 2, p, q)), float(np.interp(0.5 + conf / 2, p, q))


@pytest.mark.parametrize("model", ["exponential", "linear"])
def test_growth_law_interval_is_the_calibrated_score_band(model: str) -> None:
    # a second implementation of D47's interval from the fit, the shipped table and the formula
    d = np.array([0.0, 2.2e6, 4.1e6, 6.5e6, 8.0e6])
    y = np.array([0.050, 0.058, 0.066, 0.081, 0.090]) * 1e-3
    for conf in (0.8, 0.9, 0.95):
        f = distance_to_limit(d, y, LIM, model, confidence=conf)  # type: ignore[arg-type]
        z, target = (np.log(y), math.log(LIM)) if model == "exponential" else (y, LIM)
        b, a = np.polyfit(d, z, 1)
        left = (target - a) / b - d[-1]
        assert f.distance_to_limit_m == pytest.approx(left, rel=1e-9)
        gap = (d[-1] - d[0]) / (d.size - 1)
        rho = (left + gap) / (d[-1] - d[0])
        q_lo, q_hi = _table_quantiles(model, rho, conf)
        assert f.lower_m == pytest.approx(max(0.0, (left + gap) * math.exp(q_lo) - gap))
        assert f.upper_m == pytest.approx((left + gap) * math.exp(q_hi) - gap)
        assert f.interval == "growth_law"
        assert f.lower_m < f.distance_to_limit_m < f.upper_m  # the table's q05 < 0 < q95 here


def test_growth_law_interval_is_wider_than_the_fit_on_exact_data() -> None:
    # exact exponential data: the fit is certain, the growth law is not (D47)
    d = np.linspace(0, 8e6, 5)
    y = 0.05e-3 * np.exp(math.log(2) / 20e6 * d)
    fit = distance_to_limit(d, y, LIM, interval="fit")
    law = distance_to_limit(d, y, LIM)
    assert fit.upper_m - fit.lower_m < 1e-6 * fit.distance_to_limit_m
    assert law.lower_m < 0.9 * law.distance_to_limit_m
    assert law.upper_m > 1.5 * law.distance_to_limit_m
    assert law.distance_to_limit_m == pytest.approx(fit.distance_to_limit_m, rel=1e-12)


def test_window_fits_only_the_recent_growth() -> None:
    # fast growth (doubling every 10,000 km) until 30,000 km, then slower (every 40,000 km):
    # the windowed fit sees only the slow phase and crosses the limit where that phase does
    b_fast, b_slow = math.log(2) / 10e6, math.log(2) / 40e6
    d = np.arange(0.0, 60e6 + 1.0, 5e6)
    y0 = 0.02e-3
    y = np.where(
        d <= 30e6, y0 * np.exp(b_fast * d), y0 * np.exp(b_fast * 30e6 + b_slow * (d - 30e6))
    )
    shuffled = np.random.default_rng(3).permutation(d.size)  # any order
    f = distance_to_limit(d[shuffled], y[shuffled], LIM, window_m=20e6)
    assert f.n_points == 5  # 40,000 .. 60,000 km
    assert f.slope == pytest.approx(b_slow, rel=1e-9)
    d_lim = 30e6 + (math.log(LIM / y0) - b_fast * 30e6) / b_slow  # the slow phase's crossing
    assert f.limit_distance_m == pytest.approx(d_lim, rel=1e-9)
    whole = distance_to_limit(d, y, LIM)  # the whole history: the slope of neither phase
    assert b_slow < whole.slope < b_fast
    # too few points in the window: the last min_points are fitted
    assert distance_to_limit(d, y, LIM, window_m=1.0, min_points=4).n_points == 4
    with pytest.raises(InputError, match="window_m"):
        distance_to_limit(d, y, LIM, window_m=0.0)
