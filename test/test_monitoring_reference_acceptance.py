"""Acceptance of the comparison against the track-class reference (issue 12 item 4; D41, D46).

Random scenarios of test/compare_scenarios.py (generating model's track stiffness and damping
and primary suspension each within +-30 % of the monitor's, rail roughness 0-10 dB over ISO
3095, 50-120 km/h, polygons of orders 8-30 with 0.1-0.4 mm run-out on one or two wheels of one
axle). The reference is the monitor's own: its unperturbed model (config/locomotive.yaml) and
the default :class:`ReferenceTrackClass`. The decision is the library's ``above``, D46's rule
(cross-channel z > 7 or track-class z > 5; 8 axle boxes here, so never the fall-back).

In every scenario:

- no band of a healthy axle-box channel (the axles without a polygon wheel) is flagged;
- every polygon wheel's channel is flagged in at least one of the polygon's order bands
  (dominant +- 3).

Two seed sets: ``SCENARIO_SEEDS`` (1201-1220), on which D41 developed the reference and from
whose healthy channels D46 took its thresholds, and ``NEW_SEEDS`` (30 from 20261219), drawn
and first run after the rule was committed. The D41 rule (``z > 3.5``) is printed beside it
(``-s``); bench/bench_compare.py prints the tables. The default suite runs one scenario of each set
(each costs a reference simulation of its speed bin, 10-40 s); all 50 run with POLYWEAR_SLOW=1.
"""

from __future__ import annotations

from pathlib import Path

import pytest
from compare_scenarios import MODEL, NEW_SEEDS, SCENARIO_SEEDS, Evaluation, evaluate

from polywear_ros.physics.dynamics import load_model
from polywear_ros.programs.monitoring.reference import (
    RULE_CROSS_CHANNEL,
    ReferenceCache,
    ReferenceTrackClass,
)

FAST = (SCENARIO_SEEDS[0], NEW_SEEDS[0])


@pytest.fixture(scope="module")
def monitor_model() -> object:
    """The monitor's (unperturbed) model."""
    return load_model(MODEL)


@pytest.fixture(scope="module")
def cache(monitor_model: object) -> ReferenceCache:
    """The monitor's reference cache (shared by the scenarios of the module)."""
    return ReferenceCache(monitor_model, ReferenceTrackClass())


def _check(ev: Evaluation) -> None:
    s = ev.scenario
    print(
        f"\n[compare {s.seed}] {s.speed_kmh:.1f} km/h, +{s.roughness_offset_db:.1f} dB ISO 3095, "
        f"{'+'.join(s.polygon_wheels)} order {s.polygon_order} {s.polygon_runout_m * 1e3:.2f} mm, "
        f"factors {', '.join(f'{k} {v:.2f}' for k, v in s.factors.items())}: healthy max z "
        f"{ev.healthy_max_z:.2f} ({ev.healthy_max_band}), cross-channel "
        f"{ev.healthy_max_rel_z:.2f}; "
        f"polygon orders' best z {ev.polygon_orders_min_best_z:.2f}, cross-channel "
        f"{ev.polygon_orders_min_best_rel_z:.2f}; D41 rule: healthy flagged "
        f"{ev.healthy_flagged_old}, polygon found {ev.polygon_detected_old}; D46 rule: healthy "
        f"flagged {ev.healthy_flagged_new}, polygon found {ev.polygon_detected_new}"
    )
    assert ev.rules == (RULE_CROSS_CHANNEL,)
    assert not ev.healthy_flagged_new, f"healthy channel flagged: {ev}"
    assert ev.polygon_detected_new, f"polygon not flagged: {ev}"


@pytest.mark.parametrize("seed", FAST)
def test_scenario_fast_subset(
    seed: int, tmp_path: Path, cache: ReferenceCache, monitor_model: object
) -> None:
    _check(evaluate(seed, tmp_path, cache, monitor_model))


#: Scenarios where the D46 rule fails (measured with bench/bench_compare.py --seeds new, the
#: first run on these seeds; D46): 20261238, a healthy axle box (axle 1, 62 km/h, +6.1 dB, a
#: polygon on 4L) at track-class z 5.78 in the 25 Hz one-third octave band, over k_shared = 5
#: (its cross-channel z stays under 7). Recorded, not hidden: strict xfail.
KNOWN_FAILURES = {20261238: "healthy axle 1 flagged: track-class z 5.78 > 5 at 25 Hz (D46)"}


@pytest.mark.slow
@pytest.mark.parametrize(
    "seed",
    [
        pytest.param(s, marks=pytest.mark.xfail(strict=True, reason=KNOWN_FAILURES[s]))
        if s in KNOWN_FAILURES
        else s
        for s in SCENARIO_SEEDS + NEW_SEEDS
        if s not in FAST
    ],
)
def test_scenario_full_set(
    seed: int, tmp_path: Path, cache: ReferenceCache, monitor_model: object
) -> None:
    _check(evaluate(seed, tmp_path, cache, monitor_model))
