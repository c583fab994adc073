"""Held-out check of the distance-to-limit forecast's window (issue 13, D34 "Held-out check").

The 10,000 km window of the forecast (``forecast_window_m``, :data:`FORECAST_WINDOW_KM`) was
chosen on the synthetic fleet of the acceptance test (``test/fleet_synth.py``: a power law
``R0 (1 + x / 10,000 km)^p`` with p in 0.70..1.03). This study measures the interval's coverage
on growth laws and seeds that were never used to choose it, on run-out histories directly (no
bags), through the store's path (:func:`~polywear_ros.programs.fleet.history.forecast_wheel` on
:class:`~polywear_ros.io.store.EstimateRecord` lists).

Growth laws of the run-out r with the km x since the re-profiling (:data:`HOLDOUT_LAWS`); each
wheel draws its parameters from a seeded generator, and its limit odometer is the law's
analytic crossing (the independent number the interval is checked against):

- ``table5_1``: the seed's tracking test (Table 5-1, the order-19 levels in
  ``data/table5_1_history.yaml``: 12 dB at 0 km, 18.96 dB at 27,400 km, 22.74 dB at
  49,800 km) as a level that grows ever more slowly, L(x) = L0 + A (1 - exp(-x / X)), fitted
  exactly to the three points (:func:`table5_1_slowing_law`); run-out 2 x 10^(L/20) um (seed
  Eq. 5-3, as ``programs.fleet.example.level_to_runout_m``). Per wheel the
  distance axis is scaled by 0.7..1.4 and the level shifted by -1..+1 dB (the table is the mean
  of 16 wheels); the limit is that depot's, 21.51 dB (23.8 um, ``example_limit_m``).
- ``linear``: r = R0 + (limit - R0) x / c.
- ``logistic``: r = Rmax / (1 + (Rmax / R0 - 1) exp(-k x)) with Rmax 1.5..3 x the limit
  (saturating), k set by the crossing c.
- ``power_p0.5``, ``power_p1.5``, ``power_p2.5``: r = R0 (1 + x / X0)^p with exponents outside
  fleet_synth's 0.70..1.03, X0 set by the crossing c.

Controls (:data:`CONTROL_LAWS`, not held out, to read the table against): ``exponential``,
r = R0 exp(b x), the forecast's own model (its 90 % interval should cover about 90 %: a check
of this harness, not of the model), and ``fleet_synth``, the acceptance fleet's law
(R0 0.06 mm, X0 10,000 km, crossing 20,000..46,200 km), on this study's runs and scatter.

For the held-out laws but ``table5_1``: limit 0.2 mm (the depot limit,
``depot_runout_limit_m``), R0 0.02..0.06 mm, crossing c 20,000..60,000 km.

Runs every 500..3,000 km (uniform), the first one 500..3,000 km after the re-profiling at 0,
until past the crossing. Each estimate is the true run-out times
(1 + s e), e standard normal: a relative scatter s (not log-normal, so that the exponential's
log-space fit is not given its own noise model). s = 5 % and 10 % (:data:`NOISE_LEVELS`): the
monitor's run-out errors on scenarios not used to tune it were -3.9..+5.7 % (D17 acceptance)
and -12..-0.3 % (D26 field-like scenarios; ramps within 7.8 %).

A forecast is made after every run before the true crossing, from the estimates so far (at
least ``min_points``), with no re-profiling event (the history starts at the re-profiling):
covered when the limit odometer lies in [last + lower, last + upper]. An estimate that the
scatter puts at or over the limit gives 0 km left, an interval [last, last] that misses.
A forecast without an interval (growth not significant: ``forecast_wheel`` gives NaN) is
counted apart (:class:`LawCoverage`), not as covered.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np
import numpy.typing as npt
from scipy import optimize

from polywear_ros.core.errors import InputError
from polywear_ros.io.store import EstimateRecord
from polywear_ros.programs.fleet.example import example_limit_m, read_example
from polywear_ros.programs.fleet.history import FORECAST_WINDOW_KM, forecast_wheel

__all__ = [
    "CONTROL_LAWS",
    "HOLDOUT_LAWS",
    "HOLDOUT_SEED",
    "NOISE_LEVELS",
    "GrowthWheel",
    "HoldoutWheel",
    "LawCoverage",
    "coverage_table",
    "format_table",
    "holdout_wheel",
    "law_coverage",
    "observe",
    "pooled",
    "table5_1_slowing_law",
]

FloatArray = npt.NDArray[np.float64]

#: The held-out growth laws (module docstring).
HOLDOUT_LAWS: tuple[str, ...] = (
    "table5_1",
    "linear",
    "logistic",
    "power_p0.5",
    "power_p1.5",
    "power_p2.5",
)
#: Controls: the forecast's own model and the acceptance fleet's law (module docstring).
CONTROL_LAWS: tuple[str, ...] = ("exponential", "fleet_synth")
#: Relative scatter of the run-out estimates (module docstring: D17, D26).
NOISE_LEVELS: tuple[float, ...] = (0.05, 0.10)
DEPOT_LIMIT_M = 0.2e-3  # config/monitor.yaml depot_runout_limit_m (seed 5.3)
RUN_GAP_KM = (500.0, 3000.0)
CROSSING_KM = (20_000.0, 60_000.0)
R0_M = (0.02e-3, 0.06e-3)
#: Seed of the held-out table (``coverage_table``); the training study's seeds differ (D47).
HOLDOUT_SEED = 13_000_013


def table5_1_slowing_law() -> tuple[float, float, float]:
    """L(x) = L0 + A (1 - exp(-x / X)) through the Table 5-1 levels after the re-profiling.

    Returns:
        (L0 dB re 1 um, A dB, X km): L0 the level just after the re-profiling, A the rise at
        infinity, X the distance scale; exact through the three points of
        ``data/table5_1_history.yaml`` (0, 27,400, 49,800 km after it).
    """
    doc = read_example()
    rp = doc["reprofilings"][0]
    x0, l0 = float(rp["odometer_km"]), float(rp["level_db"])
    after = sorted(
        (float(m["odometer_km"]) - x0, float(m["level_db"]))
        for m in doc["measurements"]
        if float(m["odometer_km"]) > x0
    )
    (x1, l1), (x2, l2) = after[:2]
    ratio = (l2 - l0) / (l1 - l0)  # (1 - e^(-x2/X)) / (1 - e^(-x1/X)), in (1, x2/x1)

    def mismatch(scale_km: float) -> float:
        return -math.expm1(-x2 / scale_km) / -math.expm1(-x1 / scale_km) - ratio

    scale = float(optimize.brentq(mismatch, 1.0, 1e7, xtol=1e-9))
    rise = (l1 - l0) / -math.expm1(-x1 / scale)
    return l0, rise, scale


@dataclass(frozen=True)
class HoldoutWheel:
    """One held-out wheel: its law and parameters, its limit and when it reaches it.

    Attributes:
        law: One of :data:`HOLDOUT_LAWS`.
        params: The law's parameters (see :meth:`runout_m`).
        limit_m: Its run-out limit, m.
        limit_km: Km after the re-profiling at which the true run-out reaches the limit.
    """

    law: str
    params: tuple[float, ...]
    limit_m: float
    limit_km: float

    def runout_m(self, x_km: npt.ArrayLike) -> FloatArray:
        """The true run-out at ``x_km`` km after the re-profiling, m."""
        x = np.asarray(x_km, dtype=np.float64)
        p = self.params
        if self.law == "table5_1":  # L0, A, X (km), distance scale
            level = p[0] + p[1] * -np.expm1(-x / (p[2] * p[3]))
            return 2.0 * 10.0 ** (level / 20.0) * 1e-6
        if self.law == "linear":  # R0, slope (m/km)
            return p[0] + p[1] * x
        if self.law == "logistic":  # R0, Rmax, k (1/km)
            return p[1] / (1.0 + (p[1] / p[0] - 1.0) * np.exp(-p[2] * x))
        if self.law == "exponential":  # R0, b (1/km)
            return p[0] * np.exp(p[1] * x)
        return p[0] * (1.0 + x / p[1]) ** p[2]  # power, fleet_synth: R0, X0 (km), p


def holdout_wheel(law: str, rng: np.random.Generator) -> HoldoutWheel:
    """Draw a wheel of ``law`` (module docstring).

    Raises:
        InputError: An unknown law.
    """
    if law not in HOLDOUT_LAWS + CONTROL_LAWS:
        raise InputError("law", law, f"one of {', '.join(HOLDOUT_LAWS + CONTROL_LAWS)}")
    if law == "table5_1":
        l0, rise, scale = table5_1_slowing_law()
        limit_db = float(read_example()["limit_level_db"])
        stretch = float(rng.uniform(0.7, 1.4))
        start = l0 + float(rng.uniform(-1.0, 1.0))
        crossing = -scale * stretch * math.log1p(-(limit_db - start) / rise)
        return HoldoutWheel(law, (start, rise, scale, stretch), example_limit_m(), crossing)
    lim = DEPOT_LIMIT_M
    if law == "fleet_synth":  # test/fleet_synth.py's R0, X0 and crossings
        crossing = float(rng.uniform(20_000.0, 46_200.0))
        p = math.log(lim / 0.06e-3) / math.log1p(crossing / 10_000.0)
        return HoldoutWheel(law, (0.06e-3, 10_000.0, p), lim, crossing)
    r0 = float(rng.uniform(*R0_M))
    crossing = float(rng.uniform(*CROSSING_KM))
    if law == "linear":
        return HoldoutWheel(law, (r0, (lim - r0) / crossing), lim, crossing)
    if law == "exponential":
        return HoldoutWheel(law, (r0, math.log(lim / r0) / crossing), lim, crossing)
    if law == "logistic":
        rmax = lim * float(rng.uniform(1.5, 3.0))
        k = -math.log((rmax / lim - 1.0) / (rmax / r0 - 1.0)) / crossing
        return HoldoutWheel(law, (r0, rmax, k), lim, crossing)
    p = float(law.removeprefix("power_p"))
    x0 = crossing / ((lim / r0) ** (1.0 / p) - 1.0)
    return HoldoutWheel(law, (r0, x0, p), lim, crossing)


class GrowthWheel(Protocol):
    """A wheel with a true run-out law and its limit crossing (held-out or training)."""

    @property
    def limit_km(self) -> float:
        """Km after the re-profiling at which the true run-out reaches the limit."""
        ...

    def runout_m(self, x_km: npt.ArrayLike) -> FloatArray:
        """The true run-out at ``x_km`` km after the re-profiling, m."""
        ...


def observe(
    wheel: GrowthWheel, rng: np.random.Generator, noise: float
) -> tuple[FloatArray, FloatArray]:
    """The wheel's runs: km after the re-profiling and estimated run-outs, m, until past the limit.

    Args:
        wheel: The wheel.
        rng: The generator (gaps, then scatter).
        noise: Relative scatter s of an estimate (>= 0): true x (1 + s e), e ~ N(0, 1).

    Returns:
        (x_km, runout_m), ascending in x; the last run is the first past ``limit_km``.
    """
    if not noise >= 0.0:
        raise InputError("noise", noise, "a relative scatter >= 0")
    n = int(wheel.limit_km / RUN_GAP_KM[0]) + 2
    x = np.cumsum(rng.uniform(*RUN_GAP_KM, size=n))
    x = x[: int(np.searchsorted(x, wheel.limit_km, side="right")) + 1]
    y = wheel.runout_m(x) * (1.0 + noise * rng.standard_normal(x.size))
    return x, np.maximum(y, 1e-9)


@dataclass(frozen=True)
class LawCoverage:
    """Coverage of the forecast interval on one law, one noise, one window.

    Attributes:
        law: The law.
        noise: The relative scatter.
        window_km: The forecast's window, km (inf: the whole history).
        wheels: Wheels drawn.
        forecasts: Forecasts made (runs before the limit with >= min_points estimates).
        with_interval: Of them, those with an interval (significant growth).
        covered: Of those, the ones whose interval holds the true limit odometer.
        early: Of those, the ones whose interval ends before it (the limit forecast too early:
            the safe side for a depot); the other misses forecast it too late.
        at_limit: Of those, the ones whose latest estimate already read the limit (scatter):
            ``forecast_wheel`` gives 0 km left, an interval [last, last] that misses.
        last_covered: Wheels whose forecast from every run before the limit (the acceptance
            test's case) has an interval holding it.
        near: Forecasts with an interval made within 10,000 km before the limit.
        near_covered: Of those, covered.
        median_width_km: Median width of the intervals, km (NaN: none).
        median_width_near_km: Median width of the near ones, km (NaN: none).
        widths_km: Every interval's width, km.
        near_widths_km: The near ones', km.
    """

    law: str
    noise: float
    window_km: float
    wheels: int
    forecasts: int
    with_interval: int
    covered: int
    early: int
    at_limit: int
    last_covered: int
    near: int
    near_covered: int
    median_width_km: float
    median_width_near_km: float
    widths_km: tuple[float, ...] = field(default=(), repr=False)
    near_widths_km: tuple[float, ...] = field(default=(), repr=False)

    @property
    def coverage(self) -> float:
        """Covered / with an interval (NaN: none)."""
        return self.covered / self.with_interval if self.with_interval else math.nan

    @property
    def near_coverage(self) -> float:
        """Near covered / near (NaN: none)."""
        return self.near_covered / self.near if self.near else math.nan

    @property
    def last_coverage(self) -> float:
        """Wheels covered at their last run before the limit / wheels."""
        return self.last_covered / self.wheels if self.wheels else math.nan


NEAR_KM = 10_000.0


def _records(x_km: FloatArray, y_m: FloatArray) -> list[EstimateRecord]:
    return [
        EstimateRecord(
            vehicle_id="holdout",
            wheel_id="1L",
            source="study:holdout",
            window_ns=i,
            time_s=float(i),
            odometer_km=float(xk),
            runout_m=float(yk),
            dominant_order=0,
            dominant_order_level_db=math.nan,
        )
        for i, (xk, yk) in enumerate(zip(x_km, y_m, strict=True))
    ]


def law_coverage(
    law: str,
    *,
    wheels: int,
    seed: int,
    noise: float,
    windows_km: Sequence[float] = (FORECAST_WINDOW_KM,),
    min_points: int = 3,
    confidence: float = 0.9,
    interval: str = "growth_law",
) -> list[LawCoverage]:
    """Coverage of ``forecast_wheel``'s interval on ``wheels`` wheels of ``law``, per window.

    The same wheels and histories (``np.random.default_rng(seed)``) for every window.

    Args:
        law: One of :data:`HOLDOUT_LAWS`.
        wheels: Wheels to draw (>= 1).
        seed: The generator's seed.
        noise: Relative scatter of the estimates.
        windows_km: The forecast windows to measure, km (inf: the whole history).
        min_points: The forecast's fewest points (``forecast_min_points``).
        confidence: The interval's level.
        interval: ``forecast_wheel``'s interval (``"growth_law"``, D47, or ``"fit"``).

    Returns:
        One :class:`LawCoverage` per window, in order.

    Raises:
        InputError: A bad law, wheel count or noise.
    """
    if isinstance(wheels, bool) or not isinstance(wheels, int) or wheels < 1:
        raise InputError("wheels", wheels, "an integer >= 1")
    rng = np.random.default_rng(seed)
    histories = []
    for _ in range(wheels):
        w = holdout_wheel(law, rng)
        x, y = observe(w, rng, noise)
        histories.append((w, x, _records(x, y)))
    out = []
    for window in windows_km:
        made = with_iv = cov = early = at_lim = last_cov = near = near_cov = 0
        widths: list[float] = []
        near_widths: list[float] = []
        for w, x, recs in histories:
            before = int(np.searchsorted(x, w.limit_km, side="left"))
            last_ok = False
            for k in range(min_points, before + 1):
                fc = forecast_wheel(
                    recs[:k],
                    [],
                    w.limit_m,
                    min_points=min_points,
                    confidence=confidence,
                    window_km=window,
                    interval=interval,
                )
                made += 1
                ok = False
                if math.isfinite(fc.lower_km) and math.isfinite(fc.upper_km):
                    with_iv += 1
                    lo, hi = fc.last_km + fc.lower_km, fc.last_km + fc.upper_km
                    ok = lo <= w.limit_km <= hi
                    cov += ok
                    early += hi < w.limit_km
                    at_lim += fc.distance_to_limit_km == 0.0
                    widths.append(hi - lo)
                    if w.limit_km - fc.last_km <= NEAR_KM:
                        near += 1
                        near_cov += ok
                        near_widths.append(hi - lo)
                last_ok = ok
            last_cov += last_ok
        out.append(
            LawCoverage(
                law=law,
                noise=float(noise),
                window_km=float(window),
                wheels=wheels,
                forecasts=made,
                with_interval=with_iv,
                covered=cov,
                early=early,
                at_limit=at_lim,
                last_covered=last_cov,
                near=near,
                near_covered=near_cov,
                median_width_km=float(np.median(widths)) if widths else math.nan,
                median_width_near_km=float(np.median(near_widths)) if near_widths else math.nan,
                widths_km=tuple(widths),
                near_widths_km=tuple(near_widths),
            )
        )
    return out


def coverage_table(
    *,
    laws: Sequence[str] = HOLDOUT_LAWS,
    noises: Sequence[float] = NOISE_LEVELS,
    windows_km: Sequence[float] = (FORECAST_WINDOW_KM,),
    wheels: int = 40,
    seed: int = HOLDOUT_SEED,
    min_points: int = 3,
    interval: str = "growth_law",
) -> list[LawCoverage]:
    """:func:`law_coverage` for every law and noise (seed ``seed + 1000 i_noise + i_law``)."""
    rows = []
    for i_n, noise in enumerate(noises):
        for i_l, law in enumerate(laws):
            rows += law_coverage(
                law,
                wheels=wheels,
                seed=seed + 1000 * i_n + i_l,
                noise=noise,
                windows_km=windows_km,
                min_points=min_points,
                interval=interval,
            )
    return rows


def pooled(rows: Sequence[LawCoverage], label: str = "all") -> LawCoverage:
    """The rows of one noise and window pooled (counts summed, medians over every interval).

    Raises:
        InputError: No rows, or rows of different noises or windows.
    """
    if not rows:
        raise InputError("rows", "none", "at least one LawCoverage")
    keys = {(r.noise, r.window_km) for r in rows}
    if len(keys) != 1:
        raise InputError("rows", sorted(keys), "one noise and one window")
    widths = [w for r in rows for w in r.widths_km]
    near = [w for r in rows for w in r.near_widths_km]
    return LawCoverage(
        law=label,
        noise=rows[0].noise,
        window_km=rows[0].window_km,
        wheels=sum(r.wheels for r in rows),
        forecasts=sum(r.forecasts for r in rows),
        with_interval=sum(r.with_interval for r in rows),
        covered=sum(r.covered for r in rows),
        early=sum(r.early for r in rows),
        at_limit=sum(r.at_limit for r in rows),
        last_covered=sum(r.last_covered for r in rows),
        near=sum(r.near for r in rows),
        near_covered=sum(r.near_covered for r in rows),
        median_width_km=float(np.median(widths)) if widths else math.nan,
        median_width_near_km=float(np.median(near)) if near else math.nan,
        widths_km=tuple(widths),
        near_widths_km=tuple(near),
    )


def _pct(num: int, den: int) -> str:
    return f"{100.0 * num / den:5.1f} % ({num}/{den})" if den else "   -"


def _share(num: int, den: int) -> str:
    return f"{100.0 * num / den:.0f} %" if den else "-"


def format_table(rows: Sequence[LawCoverage]) -> str:
    """The rows as a plain-text table.

    Columns: forecasts made and those with an interval; coverage of the intervals over all
    runs, over those made 10,000 km or less before the limit, and at each wheel's last run
    before it (a missing interval counts as a miss there); the share of the misses that
    forecast the limit too early; the forecasts whose latest estimate read the limit already;
    the median interval width over all runs and over the near ones, km.
    """
    head = (
        f"{'law':<11} {'noise':>5} {'window km':>9} {'wheels':>6} {'forecasts':>9} "
        f"{'interval':>8}  {'coverage (all runs)':<21} {'<=10,000 km before':<21} "
        f"{'last run':<16} {'early miss':>10} {'at limit':>8} {'median width km':>15} {'near':>7}"
    )
    lines = [head, "-" * len(head)]
    for r in rows:
        win = "all" if math.isinf(r.window_km) else f"{r.window_km:,.0f}"
        lines.append(
            f"{r.law:<11} {100 * r.noise:4.0f}% {win:>9} {r.wheels:6d} {r.forecasts:9d} "
            f"{r.with_interval:8d}  {_pct(r.covered, r.with_interval):<21} "
            f"{_pct(r.near_covered, r.near):<21} {_pct(r.last_covered, r.wheels):<16} "
            f"{_share(r.early, r.with_interval - r.covered):>10} {r.at_limit:8d} "
            f"{r.median_width_km:15,.0f} {r.median_width_near_km:7,.0f}"
        )
    return "\n".join(lines)
