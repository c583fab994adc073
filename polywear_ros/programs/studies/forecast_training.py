"""Training histories for the forecast's growth-law interval and its calibration (D47).

The distance-to-limit interval (``forecast.distance_to_limit``, ``interval="growth_law"``)
widens the fitted trend's crossing by the error a trend makes on growth laws it does not know.
That error is calibrated here on TRAINING histories, disjoint
from the held-out check (``programs/studies/forecast_holdout.py``: its laws table5_1, linear,
logistic, power p = 0.5 / 1.5 / 2.5, its seeds from ``HOLDOUT_SEED`` and the test's 41,300,000)
and from the acceptance fleet (``test/fleet_synth.py``: a power law with p 0.70..1.03).

Training laws of the run-out r with the km x since the re-profiling (:data:`TRAINING_LAWS`),
each wheel with R0 0.02..0.06 mm, the 0.2 mm depot limit reached at c = 20,000..60,000 km
(the held-out ranges: the depot's, not a law):

- ``power_p0.35``, ``power_p1.2``, ``power_p2``, ``power_p3.5``: r = R0 (1 + x / X0)^p, X0 set
  by c (exponents outside the held-out 0.5 / 1.5 / 2.5 and the fleet's 0.70..1.03);
- ``exponential``: r = R0 exp(b x) (the trend's own model);
- ``gompertz``: r = Rmax exp(ln(R0 / Rmax) exp(-k x)), Rmax 1.3..4 x the limit (saturating,
  another shape than the held-out logistic);
- ``log_sqrt``: ln r = ln R0 + beta sqrt(x) (a level in dB growing as sqrt(x): slowing in dB,
  another shape than the held-out Table 5-1 law);
- ``quadratic``: r = R0 + a x + b x^2, the quadratic term 30..100 % of the rise at c;
- ``two_phase``: an exponential whose rate falls to 25..60 % of it at 30..70 % of c (as D34's
  two-phase test).

Runs and scatter as the held-out check (``forecast_holdout.observe``: runs every 500..3,000 km,
estimates x (1 + s e)), s = 2 %, 5 % and 10 % (:data:`TRAINING_NOISE`: the pipeline's scatter
on the fleet's bags and the D17 / D26 error ranges), 60 wheels per law and noise, seeds
``TRAINING_SEED + 1000 i_noise + i_law``. A forecast after every run before the crossing, the
monitor's selection (the last 10,000 km, at least 3 estimates) and trend
(:func:`~polywear_ros.programs.monitoring.forecast.trend_crossing`); only forecasts with a
significantly growing trend are scored (the others get an infinite upper bound, as at use).

``python -m polywear_ros.programs.studies.forecast_training --write`` rewrites the shipped
table (``programs/monitoring/data/forecast_growth_law_error.yaml``) and prints a
leave-one-law-out check (calibrated on the other training laws, scored on the one left out).
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import yaml

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.forecast import (
    GROWTH_LAW_ERROR_FILE,
    GrowthLawError,
    trend_crossing,
)
from polywear_ros.programs.studies.forecast_holdout import (
    CROSSING_KM,
    DEPOT_LIMIT_M,
    R0_M,
    observe,
)

__all__ = [
    "PROBABILITIES",
    "RHO_EDGES",
    "TRAINING_LAWS",
    "TRAINING_NOISE",
    "TRAINING_SEED",
    "TrainingScores",
    "TrainingWheel",
    "calibrate",
    "leave_one_law_out",
    "training_scores",
    "training_wheel",
]

FloatArray = npt.NDArray[np.float64]

TRAINING_LAWS: tuple[str, ...] = (
    "power_p0.35",
    "power_p1.2",
    "power_p2",
    "power_p3.5",
    "exponential",
    "gompertz",
    "log_sqrt",
    "quadratic",
    "two_phase",
)
TRAINING_NOISE: tuple[float, ...] = (0.02, 0.05, 0.10)
TRAINING_SEED = 7_700_000
#: Inner edges of the extrapolation-ratio bins rho = (D_hat + g) / span (Mondrian taxonomy).
RHO_EDGES: tuple[float, ...] = (0.25, 0.5, 1.0, 2.0, 4.0, 8.0)
#: Tail probabilities of the shipped quantiles (levels 0.5 .. 0.99 interpolate between them).
PROBABILITIES: tuple[float, ...] = (
    0.005,
    0.01,
    0.025,
    0.05,
    0.1,
    0.15,
    0.2,
    0.25,
    0.5,
    0.75,
    0.8,
    0.85,
    0.9,
    0.95,
    0.975,
    0.99,
    0.995,
)
WINDOW_M = MonitorConfig.forecast_window_m
MIN_POINTS = 3


@dataclass(frozen=True)
class TrainingWheel:
    """One training wheel (module docstring).

    Attributes:
        law: One of :data:`TRAINING_LAWS`.
        params: The law's parameters.
        limit_m: Its run-out limit, m.
        limit_km: Km after the re-profiling at which the true run-out reaches it.
    """

    law: str
    params: tuple[float, ...]
    limit_m: float
    limit_km: float

    def runout_m(self, x_km: npt.ArrayLike) -> FloatArray:
        """The true run-out at ``x_km`` km after the re-profiling, m."""
        x = np.asarray(x_km, dtype=np.float64)
        p = self.params
        if self.law == "exponential":  # R0, b
            return p[0] * np.exp(p[1] * x)
        if self.law == "gompertz":  # Rmax, ln(R0 / Rmax), k
            return p[0] * np.exp(p[1] * np.exp(-p[2] * x))
        if self.law == "log_sqrt":  # R0, beta
            return p[0] * np.exp(p[1] * np.sqrt(x))
        if self.law == "quadratic":  # R0, a, b
            return p[0] + p[1] * x + p[2] * x * x
        if self.law == "two_phase":  # R0, b1, x1, b2
            return p[0] * np.exp(p[1] * np.minimum(x, p[2]) + p[3] * np.maximum(x - p[2], 0.0))
        return p[0] * (1.0 + x / p[1]) ** p[2]  # power: R0, X0, p


def training_wheel(law: str, rng: np.random.Generator) -> TrainingWheel:
    """Draw a training wheel of ``law`` (module docstring).

    Raises:
        InputError: An unknown law.
    """
    if law not in TRAINING_LAWS:
        raise InputError("law", law, f"one of {', '.join(TRAINING_LAWS)}")
    lim = DEPOT_LIMIT_M
    r0 = float(rng.uniform(*R0_M))
    c = float(rng.uniform(*CROSSING_KM))
    if law == "exponential":
        return TrainingWheel(law, (r0, math.log(lim / r0) / c), lim, c)
    if law == "gompertz":
        rmax = lim * float(rng.uniform(1.3, 4.0))
        a = math.log(r0 / rmax)
        k = -math.log(math.log(lim / rmax) / a) / c
        return TrainingWheel(law, (rmax, a, k), lim, c)
    if law == "log_sqrt":
        return TrainingWheel(law, (r0, math.log(lim / r0) / math.sqrt(c)), lim, c)
    if law == "quadratic":
        q = float(rng.uniform(0.3, 1.0))
        rise = lim - r0
        return TrainingWheel(law, (r0, rise * (1.0 - q) / c, rise * q / c**2), lim, c)
    if law == "two_phase":
        x1 = c * float(rng.uniform(0.3, 0.7))
        f = float(rng.uniform(0.25, 0.6))
        b1 = math.log(lim / r0) / (x1 + f * (c - x1))
        return TrainingWheel(law, (r0, b1, x1, f * b1), lim, c)
    p = float(law.removeprefix("power_p"))
    return TrainingWheel(law, (r0, c / ((lim / r0) ** (1.0 / p) - 1.0), p), lim, c)


@dataclass(frozen=True)
class TrainingScores:
    """The scored training forecasts (module docstring), one entry per forecast.

    Attributes:
        model: The trend model.
        law: The law of each forecast.
        noise: Its relative scatter.
        score: s = ln((D + g) / (D_hat + g)).
        rho: The extrapolation ratio.
        left_km: The trend's distance left D_hat >= 0, km.
        gap_km: g, km.
        truth_km: The true distance left D, km.
        unscored: Forecasts made but not scored (no significant growth), per law.
    """

    model: str
    law: tuple[str, ...]
    noise: FloatArray
    score: FloatArray
    rho: FloatArray
    left_km: FloatArray
    gap_km: FloatArray
    truth_km: FloatArray
    unscored: dict[str, int]

    def subset(self, keep: npt.NDArray[np.bool_]) -> TrainingScores:
        """The forecasts where ``keep`` is true."""
        laws = tuple(w for w, k in zip(self.law, keep, strict=True) if k)
        return TrainingScores(
            self.model,
            laws,
            self.noise[keep],
            self.score[keep],
            self.rho[keep],
            self.left_km[keep],
            self.gap_km[keep],
            self.truth_km[keep],
            {w: n for w, n in self.unscored.items() if w in laws},
        )


def training_scores(
    *,
    model: str = "exponential",
    laws: Sequence[str] = TRAINING_LAWS,
    noises: Sequence[float] = TRAINING_NOISE,
    wheels: int = 60,
    seed: int = TRAINING_SEED,
) -> TrainingScores:
    """Score the trend's crossing on the training histories (module docstring).

    Raises:
        InputError: A bad law or wheel count.
    """
    if isinstance(wheels, bool) or not isinstance(wheels, int) or wheels < 1:
        raise InputError("wheels", wheels, "an integer >= 1")
    law_of: list[str] = []
    cols: list[tuple[float, float, float, float, float, float]] = []
    unscored: dict[str, int] = {}
    for i_n, noise in enumerate(noises):
        for i_l, law in enumerate(laws):
            rng = np.random.default_rng(seed + 1000 * i_n + i_l)
            for _ in range(wheels):
                w = training_wheel(law, rng)
                x, y = observe(w, rng, noise)
                before = int(np.searchsorted(x, w.limit_km, side="left"))
                for k in range(MIN_POINTS, before + 1):
                    tc = trend_crossing(
                        x[:k] * 1e3,
                        y[:k],
                        w.limit_m,
                        model,  # type: ignore[arg-type]
                        min_points=MIN_POINTS,
                        window_m=WINDOW_M,
                    )
                    if tc is None or not tc.slope > 0.0 or not tc.significant:
                        unscored[law] = unscored.get(law, 0) + 1
                        continue
                    truth = (w.limit_km - float(x[k - 1])) * 1e3
                    left = max(tc.left_m, 0.0)
                    s = math.log((truth + tc.gap_m) / (left + tc.gap_m))
                    law_of.append(law)
                    cols.append(
                        (
                            noise,
                            s,
                            tc.extrapolation_ratio,
                            left * 1e-3,
                            tc.gap_m * 1e-3,
                            truth * 1e-3,
                        )
                    )
    a = np.array(cols, dtype=np.float64).reshape(-1, 6)
    return TrainingScores(
        model, tuple(law_of), a[:, 0], a[:, 1], a[:, 2], a[:, 3], a[:, 4], a[:, 5], unscored
    )


def _conformal_quantile(sorted_scores: FloatArray, p: float) -> float:
    """The split-conformal order statistic for tail probability p (Lei et al. 2018)."""
    n = sorted_scores.size
    if p < 0.5:
        k = max(1, math.floor((n + 1) * p))
    elif p > 0.5:
        k = min(n, math.ceil((n + 1) * p))
    else:
        return float(np.median(sorted_scores))
    return float(sorted_scores[k - 1])


def calibrate(
    scores: TrainingScores,
    *,
    rho_edges: Sequence[float] = RHO_EDGES,
    probabilities: Sequence[float] = PROBABILITIES,
    source: str = "",
) -> GrowthLawError:
    """The per-bin conformal quantiles of the scores (Mondrian split conformal, D47).

    Raises:
        InputError: A bin with fewer than 100 scores (its tails would be guesses).
    """
    edges = np.asarray(rho_edges, dtype=np.float64)
    bins = np.searchsorted(edges, scores.rho, side="right")
    quantiles = []
    counts = []
    for b in range(edges.size + 1):
        s = np.sort(scores.score[bins == b])
        if s.size < 100:
            raise InputError(f"training scores in rho bin {b}", s.size, "at least 100")
        quantiles.append(tuple(_conformal_quantile(s, p) for p in probabilities))
        counts.append(int(s.size))
    return GrowthLawError(
        model=scores.model,
        rho_edges=tuple(float(e) for e in edges),
        probabilities=tuple(float(p) for p in probabilities),
        quantiles=tuple(quantiles),
        counts=tuple(counts),
        source=source,
    )


def interval_km(
    table: GrowthLawError, left_km: FloatArray, gap_km: FloatArray, rho: FloatArray, conf: float
) -> tuple[FloatArray, FloatArray]:
    """The growth-law interval of the distance left for scored forecasts, km (as at use)."""
    lo = np.empty(left_km.size)
    hi = np.empty(left_km.size)
    for i, r in enumerate(rho):
        q_lo, q_hi = table.score_bounds(float(r), conf)
        base = left_km[i] + gap_km[i]
        lo[i] = max(0.0, base * math.exp(q_lo) - gap_km[i])
        hi[i] = base * math.exp(q_hi) - gap_km[i]
    return lo, hi


def leave_one_law_out(
    scores: TrainingScores, *, confidence: float = 0.9
) -> dict[str, tuple[float, float, int]]:
    """Per training law: coverage and median width (km) of the interval calibrated without it.

    Returns:
        law -> (coverage of the scored forecasts, median width km, scored forecasts).
    """
    out = {}
    laws = np.array(scores.law)
    for law in dict.fromkeys(scores.law):
        table = calibrate(scores.subset(laws != law))
        test = scores.subset(laws == law)
        lo, hi = interval_km(table, test.left_km, test.gap_km, test.rho, confidence)
        ok = (lo <= test.truth_km) & (test.truth_km <= hi)
        out[law] = (float(ok.mean()), float(np.median(hi - lo)), int(ok.size))
    return out


def table_document(table: GrowthLawError) -> dict[str, object]:
    """The YAML document of the shipped table (one model)."""
    return {
        "source": table.source,
        "probabilities": list(table.probabilities),
        "models": {
            table.model: {
                "rho_edges": list(table.rho_edges),
                "counts": list(table.counts),
                "quantiles": [[round(q, 6) for q in row] for row in table.quantiles],
            }
        },
    }


SOURCE = (
    "programs/studies/forecast_training.py (D47): Mondrian split-conformal quantiles of "
    "s = ln((D + g) / (D_hat + g)) per extrapolation-ratio bin; training laws "
    f"{', '.join(TRAINING_LAWS)}; scatter {', '.join(f'{n:.0%}' for n in TRAINING_NOISE)}; "
    f"60 wheels per law and scatter, seeds {TRAINING_SEED} + 1000 i_noise + i_law; the last "
    f"{WINDOW_M * 1e-3:,.0f} km, >= {MIN_POINTS} estimates; significant growth only"
)


def main(argv: Sequence[str] | None = None) -> None:
    """Calibrate, print the leave-one-law-out check, and with --write ship the table."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--write", action="store_true", help="rewrite the shipped table")
    args = parser.parse_args(argv)
    doc: dict[str, object] = {"source": SOURCE, "probabilities": list(PROBABILITIES)}
    models: dict[str, object] = {}
    for model in ("exponential", "linear"):
        scores = training_scores(model=model)
        table = calibrate(scores, source=SOURCE)
        models[model] = table_document(table)["models"][model]  # type: ignore[index]
        print(f"{model}: {scores.score.size} scored forecasts, unscored {scores.unscored}")
        print("  bins (rho edges " + ", ".join(f"{e:g}" for e in RHO_EDGES) + "):")
        for cnt, row in zip(table.counts, table.quantiles, strict=True):
            q = dict(zip(PROBABILITIES, row, strict=True))
            print(f"    n={cnt:5d} q05={q[0.05]:+.3f} q50={q[0.5]:+.3f} q95={q[0.95]:+.3f}")
        for law, (cov, width, n) in leave_one_law_out(scores).items():
            print(
                f"  leave-one-law-out {law:<12} coverage {cov:6.1%} ({n}) "
                f"median width {width:,.0f} km"
            )
    doc["models"] = models
    if args.write:
        path = Path(__file__).resolve().parents[1] / "monitoring" / "data" / GROWTH_LAW_ERROR_FILE
        header = (
            "# The forecast's growth-law error (docs/decisions.md D47), made by\n"
            "# python -m polywear_ros.programs.studies.forecast_training --write\n"
        )
        path.write_text(header + yaml.safe_dump(doc, sort_keys=False, width=100))
        print(f"wrote {path}")


if __name__ == "__main__":
    main()
