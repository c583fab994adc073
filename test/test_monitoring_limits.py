"""Tests of monitoring.limits: depot limit, WARN fraction, order/speed limits file (CSV, YAML)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.programs.monitoring.limits import (
    OrderSpeedLimits,
    RunoutLimits,
    evaluate,
    load_order_speed_limits,
)

KMH = 1 / 3.6


@dataclass
class FakeOor:
    runout_m: float
    order_level_db: np.ndarray = field(default_factory=lambda: np.full(40, np.nan))


def levels_with(order: int, amplitude_m: float) -> np.ndarray:
    lv = np.full(40, -20.0)
    lv[order - 1] = 20 * math.log10(amplitude_m / 1e-6)
    return lv


def test_depot_limit_levels_and_reasons() -> None:
    lim = RunoutLimits()
    assert lim.depot_runout_m == 0.2e-3
    assert lim.warn_fraction == 0.8
    level, reason, limit = evaluate(FakeOor(0.25e-3), lim, 70 * KMH)
    assert (level, limit) == (2, 0.2e-3)
    assert reason == "run-out 0.25 mm >= depot limit 0.20 mm"
    check = evaluate(FakeOor(0.17e-3), lim, 70 * KMH)
    assert check.level == 1
    assert "80 % of depot limit 0.20 mm" in check.reason
    assert check.ratio == pytest.approx(0.85)
    assert evaluate(FakeOor(0.10e-3), lim, 70 * KMH).level == 0
    assert evaluate(FakeOor(0.16e-3), lim, 70 * KMH).level == 1  # at the WARN threshold
    assert evaluate(FakeOor(0.2e-3), RunoutLimits(warn_fraction=0.9), 1.0).level == 2
    with pytest.raises(InputError):
        RunoutLimits(warn_fraction=1.2)
    with pytest.raises(InputError):
        RunoutLimits(depot_runout_m=0.2)  # mm given as m


CSV = """# order/speed run-out thresholds from the effects study (seed Figure 5-22, 5-24)
speed_kmh,order,runout_limit_m,criterion
70,8,0.16e-3,min vertical force 49 kN
120,8,0.10e-3,min vertical force 49 kN
70,5,0.30e-3,
120,5,0.12e-3,
"""


def test_csv_limits_interpolate_in_speed(tmp_path: Path) -> None:
    p = tmp_path / "limits.csv"
    p.write_text(CSV)
    table = load_order_speed_limits(p)
    np.testing.assert_allclose(table.speeds_mps, [70 * KMH, 120 * KMH])
    orders, lim, crit = table.at_speed(95 * KMH)
    assert list(orders) == [5, 8]
    np.testing.assert_allclose(lim, [0.21e-3, 0.13e-3])
    assert crit[1] == "min vertical force 49 kN"
    # outside the table: the nearest end speed
    np.testing.assert_allclose(table.at_speed(200 * KMH)[1], [0.12e-3, 0.10e-3])
    near = load_order_speed_limits(p, interpolation="nearest")
    np.testing.assert_allclose(near.at_speed(90 * KMH)[1], [0.30e-3, 0.16e-3])


def test_order_limit_trips_before_depot(tmp_path: Path) -> None:
    p = tmp_path / "limits.csv"
    p.write_text(CSV)
    lim = RunoutLimits(order_speed=load_order_speed_limits(p))
    # order 8 amplitude 0.09 mm: its run-out 0.18 mm > 0.16 mm at 70 km/h; wheel run-out 0.19
    est = FakeOor(0.19e-3, levels_with(8, 0.09e-3))
    level, reason, limit = evaluate(est, lim, 70 * KMH)
    assert level == 2
    assert limit == pytest.approx(0.16e-3)
    assert reason == (
        "order 8 run-out 0.18 mm (amplitude 0.09 mm) >= threshold 0.16 mm at 70 km/h "
        "(min vertical force 49 kN)"
    )
    assert evaluate(est, lim, 70 * KMH).order == 8
    # at a speed with a looser order-8 threshold the depot criterion decides (WARN at 0.19)
    loose = RunoutLimits(order_speed=OrderSpeedLimits.from_rows([(70 * KMH, 8, 0.4e-3, "")]))
    c = evaluate(est, loose, 70 * KMH)
    assert c.level == 1
    assert c.order == 0
    assert "depot" in c.reason
    # unresolved orders are not checked
    est.resolved = np.ones(40, dtype=bool)  # type: ignore[attr-defined]
    est.resolved[7] = False  # type: ignore[attr-defined]
    assert evaluate(est, lim, 70 * KMH).order == 0


def test_yaml_limits_same_schema(tmp_path: Path) -> None:
    p = tmp_path / "limits.yaml"
    p.write_text(
        "order_speed_limits:\n"
        "  - {speed_mps: 19.44, order: 8, runout_limit_m: 1.6e-4, criterion: min force 49 kN}\n"
        "  - {speed_mps: 33.33, order: 8, runout_limit_m: 1.0e-4}\n"
    )
    table = load_order_speed_limits(p)
    assert list(table.orders) == [8]
    assert table.at_speed(19.44)[1][0] == pytest.approx(1.6e-4)


@pytest.mark.parametrize(
    ("text", "fragment"),
    [
        ("speed_kmh,order,runout_limit_m\n70,8,0.16\n", "runout_limit_m"),  # mm, not m
        ("speed_kmh,order,runout_limit_m\n70,8.5,1e-4\n", "order"),
        ("speed_kmh,order,runout_limit_m\n-70,8,1e-4\n", "speed_kmh"),
        ("speed_kmh,speed_mps,order,runout_limit_m\n70,19,8,1e-4\n", "speed"),
        ("speed_kmh,order\n70,8\n", "runout_limit_m"),
        ("speed_kmh,order,runout_limit_m\n70,8,1e-4\n70,8,2e-4\n", "rows"),
        ("speed_kmh,order,runout_limit_m\n70,8\n", "line 2"),
    ],
)
def test_bad_limits_file(tmp_path: Path, text: str, fragment: str) -> None:
    p = tmp_path / "bad.csv"
    p.write_text(text)
    with pytest.raises(ConfigError) as err:
        load_order_speed_limits(p)
    assert str(p) in str(err.value)
    assert fragment in str(err.value)


def test_missing_and_unknown_files(tmp_path: Path) -> None:
    with pytest.raises(ConfigError):
        load_order_speed_limits(tmp_path / "nope.csv")
    q = tmp_path / "x.txt"
    q.write_text("a")
    with pytest.raises(ConfigError):
        load_order_speed_limits(q)
