"""Held-out check of the forecast's window and interval (issue 13, D34 "Held-out check", D47).

The window was chosen on the acceptance fleet (test/fleet_synth.py) and the growth-law interval
calibrated on the training laws (programs/studies/forecast_training.py); here the interval of
``forecast_wheel`` is checked on growth laws and seeds never used for either
(polywear_ros/programs/studies/forecast_holdout.py), against each law's analytic limit crossing.

What holds and is asserted: the laws' truths (Table 5-1's published levels, the crossings), the
harness on the forecast's own model (about 90 % for the fit's interval), the window beats the
whole history on every held-out law and the fit interval's misses are early (D34); the
growth-law interval (D47) covers far more than the fit's on every held-out law and >= 85 %
pooled, and >= 85 % on the acceptance fleet's law. What does NOT hold: >= 90 % on EVERY
held-out law (measured 75-94 % per law at 5 % scatter, power p = 0.5 the lowest,
bench/bench_forecast_holdout.py); its test is a strict xfail.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.programs.studies.forecast_holdout import (
    HOLDOUT_LAWS,
    HoldoutWheel,
    LawCoverage,
    format_table,
    holdout_wheel,
    law_coverage,
    observe,
    pooled,
    table5_1_slowing_law,
)

WHEELS = 20
SEED = 41_300_000  # never used to choose the window
NOISE = 0.05


@pytest.fixture(scope="module")
def table() -> dict[str, tuple[LawCoverage, LawCoverage]]:
    """Coverage of the fit's interval per held-out law, 5 % scatter: (10,000 km, whole history)."""
    out = {}
    for i, law in enumerate(HOLDOUT_LAWS):
        win, whole = law_coverage(
            law,
            wheels=WHEELS,
            seed=SEED + i,
            noise=NOISE,
            windows_km=(10_000.0, math.inf),
            interval="fit",
        )
        out[law] = (win, whole)
    print("\n" + format_table([r for pair in out.values() for r in pair]))
    return out


@pytest.fixture(scope="module")
def growth_law_table() -> dict[str, LawCoverage]:
    """Coverage of the growth-law interval (D47) per held-out law, 5 % scatter, 10,000 km."""
    out = {}
    for i, law in enumerate(HOLDOUT_LAWS):
        (out[law],) = law_coverage(law, wheels=WHEELS, seed=SEED + i, noise=NOISE)
    print("\n" + format_table(list(out.values())))
    return out


def test_table5_1_law_through_the_published_levels() -> None:
    l0, rise, scale = table5_1_slowing_law()
    wheel = HoldoutWheel("table5_1", (l0, rise, scale, 1.0), 1.0, math.nan)
    x = np.array([0.0, 27_400.0, 49_800.0])
    level = 20.0 * np.log10(wheel.runout_m(x) / 2e-6)  # run-out 2 x amplitude (Eq. 5-3)
    np.testing.assert_allclose(level, [12.0, 18.96, 22.74], atol=1e-9)
    assert rise > 0.0  # slowing: the rate falls with x
    assert scale > 0.0
    assert (level[1] - level[0]) / 27.4 > (level[2] - level[1]) / 22.4


@pytest.mark.parametrize("law", [*HOLDOUT_LAWS, "exponential", "fleet_synth"])
def test_wheels_reach_their_limit_at_the_analytic_crossing(law: str) -> None:
    rng = np.random.default_rng(SEED)
    for _ in range(10):
        w = holdout_wheel(law, rng)
        assert 15_000.0 < w.limit_km < 80_000.0
        r = w.runout_m([0.0, w.limit_km * (1 - 1e-6), w.limit_km])
        assert r[2] == pytest.approx(w.limit_m, rel=1e-9)
        assert r[0] < r[1] < r[2]  # growing
        x, y = observe(w, rng, 0.0)
        assert x[-2] < w.limit_km <= x[-1]
        assert np.all(np.diff(x) >= 500.0)
        assert np.all(np.diff(x) <= 3000.0)
        np.testing.assert_allclose(y, w.runout_m(x), rtol=1e-12)


def test_harness_on_the_forecasts_own_model() -> None:
    # the exponential is the forecast's own model: this checks the harness (about 90 %), not
    # the forecast (measured 87.6 % over all runs on 60 wheels)
    (r,) = law_coverage("exponential", wheels=WHEELS, seed=SEED + 99, noise=NOISE, interval="fit")
    assert r.with_interval > 0.7 * r.forecasts
    assert 0.8 <= r.coverage <= 0.97, r


def test_window_beats_the_whole_history_on_every_held_out_law(
    table: dict[str, tuple[LawCoverage, LawCoverage]],
) -> None:
    # D34's reason for a window, on laws it was not chosen on
    for law, (win, whole) in table.items():
        assert win.coverage > whole.coverage + 0.1, (law, win.coverage, whole.coverage)


def test_misses_forecast_the_limit_too_early(
    table: dict[str, tuple[LawCoverage, LawCoverage]],
) -> None:
    # every held-out law slows down in log space, so the exponential is early: the safe side
    for law, (win, _) in table.items():
        misses = win.with_interval - win.covered
        assert misses > 0, law
        assert win.early >= 0.9 * misses, (law, win.early, misses)


def test_growth_law_interval_covers_far_more_than_the_fit(
    table: dict[str, tuple[LawCoverage, LawCoverage]],
    growth_law_table: dict[str, LawCoverage],
) -> None:
    # the same wheels and runs; D47 measured +23..+44 points per law on the bench's seeds
    for law, (fit, _) in table.items():
        law_iv = growth_law_table[law]
        assert law_iv.coverage > fit.coverage + 0.15, (law, law_iv.coverage, fit.coverage)
        assert law_iv.with_interval >= 0.95 * fit.with_interval, law


def test_growth_law_interval_pooled_over_held_out_laws(
    growth_law_table: dict[str, LawCoverage],
) -> None:
    # measured 89.5 % pooled on the bench's seeds (60 wheels per law)
    assert pooled(list(growth_law_table.values())).coverage >= 0.85


def test_growth_law_interval_on_the_acceptance_fleets_law() -> None:
    # fleet_synth's power law (not held out from the window choice, but from the calibration)
    (r,) = law_coverage("fleet_synth", wheels=WHEELS, seed=SEED + 98, noise=NOISE)
    assert r.coverage >= 0.85, r


@pytest.mark.xfail(
    strict=True,
    reason="known limitation (D47): the growth-law interval covers 75-94 % per held-out law at "
    "5 % scatter on the bench's seeds, 68-94 % on these (power p = 0.5 the lowest: more concave "
    "than every training law but p = 0.35); not tuned on these laws",
)
def test_coverage_90_percent_on_every_held_out_law(
    growth_law_table: dict[str, LawCoverage],
) -> None:
    for law, r in growth_law_table.items():
        assert r.coverage >= 0.9, (law, r.coverage)


def test_pooled_sums_the_laws(table: dict[str, tuple[LawCoverage, LawCoverage]]) -> None:
    rows = [win for win, _ in table.values()]
    all_laws = pooled(rows)
    assert all_laws.covered == sum(r.covered for r in rows)
    assert all_laws.with_interval == sum(r.with_interval for r in rows)
    widths = np.concatenate([r.widths_km for r in rows])
    assert all_laws.median_width_km == pytest.approx(float(np.median(widths)))
    assert len(widths) == all_laws.with_interval
    with pytest.raises(InputError, match="one noise and one window"):
        pooled([rows[0], table["linear"][1]])


def test_bad_input_is_one_line() -> None:
    rng = np.random.default_rng(0)
    with pytest.raises(InputError, match="law"):
        holdout_wheel("cubic", rng)
    with pytest.raises(InputError, match="noise"):
        observe(holdout_wheel("linear", rng), rng, -0.1)
    with pytest.raises(InputError, match="wheels"):
        law_coverage("linear", wheels=0, seed=0, noise=0.05)
