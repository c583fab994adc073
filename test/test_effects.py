"""Effects of OOR on the locomotive (seed 5.4.4): the map, thresholds, limits file, P2 order."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics import linearize, load_model, static_equilibrium
from polywear_ros.programs.monitoring.limits import RunoutLimits, evaluate, load_order_speed_limits
from polywear_ros.programs.studies.effects import (
    EFFECT_FIELDS,
    EffectsMap,
    EffectsSettings,
    ForceLimits,
    effects_map,
    effects_task,
    explain_most_influential_order,
    load_effects_map,
    most_influential_order,
    runout_thresholds,
    save_effects_map,
    write_limits_file,
)

ROOT = Path(__file__).resolve().parents[1]
V70 = 70 / 3.6
V120 = 120 / 3.6
SHORT = EffectsSettings(settle_s=0.3, measure_s=0.45)  # two revolutions at 70 km/h: 0.40 s
C = 2 * math.pi * 0.625


def _p2_hz_independent(speed: float) -> float:
    """P2 from linearize's eigenvalues: the mode with most kinetic energy in wheelset z."""
    model = load_model(ROOT / "config" / "locomotive.yaml")
    p = model.linearization_vector(model.parameter_vector(speed))
    system = linearize(model, p, static_equilibrium(model, p))
    ev, vec = np.linalg.eig(system.a)
    names = [model.state_names[i] for i in system.state_indices]
    npos = sum(not n.endswith("_rate") for n in names)
    inertia = model.position_inertias()[system.state_indices[:npos]]
    wz = np.array([n.startswith("wheelset_") and n.endswith(".z") for n in names[:npos]])
    best, f_best = -1.0, math.nan
    for k in np.flatnonzero(ev.imag > 0):
        energy = inertia * np.abs(vec[:npos, k]) ** 2
        share = energy[wz].sum() / energy.sum()
        if share > best:
            best, f_best = share, abs(ev[k]) / (2 * math.pi)
    return float(f_best)


@pytest.fixture(scope="module")
def order_map() -> EffectsMap:
    """Orders 3-10, run-out 0 and 0.1 mm, 70 and 120 km/h (serial, short runs)."""
    return effects_map(
        range(3, 11), [0.0, 0.1e-3], [V70, V120], serial=True, settings=SHORT, progress=False
    )


@pytest.fixture(scope="module")
def p2_map() -> EffectsMap:
    """Orders 7-9 around P2 at 70 km/h, run-out 0-0.3 mm."""
    return effects_map(
        [7, 8, 9], [0.0, 0.1e-3, 0.2e-3, 0.3e-3], [V70], serial=True, settings=SHORT, progress=False
    )


def test_dask_map_equals_serial_exactly() -> None:
    """3 orders x 2 run-outs x 1 speed on a local 2-worker Dask cluster == serial (bit for bit)."""
    args = ([4, 8, 23], [0.05e-3, 0.2e-3], [V70])
    serial = effects_map(*args, serial=True, settings=SHORT, progress=False)
    dask = effects_map(*args, n_workers=2, settings=SHORT, progress=False)
    assert serial.values.shape == (1, 3, 2, len(EFFECT_FIELDS))
    assert np.all(np.isfinite(serial.values))
    assert np.array_equal(serial.values, dask.values)
    assert serial.seeds is not None
    assert np.array_equal(serial.seeds, dask.seeds)
    # the larger run-out gives the larger force range at every order (seed 5.4.4)
    rng = serial.field("max_force_n") - serial.field("min_force_n")
    assert np.all(rng[0, :, 1] > rng[0, :, 0])


def test_most_influential_order_is_the_p2_order_and_moves_with_speed(
    order_map: EffectsMap,
) -> None:
    """Seed 5.4.4: the 8th order at 70 km/h (39.6 Hz ~ P2) moves to the 5th at 120 km/h."""
    p2 = _p2_hz_independent(V70)
    assert 35.0 < p2 < 45.0
    for speed, seed_order in ((V70, 8), (V120, 5)):
        nearest = int(order_map.orders[np.argmin(np.abs(speed * order_map.orders / C - p2))])
        got = most_influential_order(order_map, speed)
        print(
            f"{speed * 3.6:.0f} km/h: most influential {got}, nearest P2 ({p2:.2f} Hz) "
            f"{nearest}, seed {seed_order}"
        )
        assert got == nearest == seed_order
        ex = explain_most_influential_order(order_map, speed)
        assert ex.matches_p2
        assert ex.p2_hz == pytest.approx(p2, rel=1e-6)
        # also for the axle-box acceleration (seed Figure 5-23: 8th order for all components)
        assert most_influential_order(order_map, speed, "acc_axlebox") == nearest
    with pytest.raises(InputError, match="speed"):
        most_influential_order(order_map, 100 / 3.6)
    with pytest.raises(InputError, match="metric"):
        most_influential_order(order_map, V70, "nonsense")


def test_thresholds_interpolate_and_limits_file_round_trips(
    tmp_path: Path, p2_map: EffectsMap
) -> None:
    th = runout_thresholds(p2_map)
    j8 = int(np.flatnonzero(p2_map.orders == 8)[0])
    t8 = th.runout_limit_m[0, j8]
    print(
        f"order 8 at 70 km/h: 200 kN at {th.max_force_m[0, j8] * 1e3:.3f} mm, 49 kN at "
        f"{th.min_force_m[0, j8] * 1e3:.3f} mm (seed 0.24 / 0.16 mm)"
    )
    assert 0.1e-3 < t8 < 0.3e-3  # seed: 0.16 mm (49 kN), 0.24 mm (200 kN)
    # the interpolated crossing lies between the grid points around it
    fmin = p2_map.field("min_force_n")[0, j8]
    k = int(np.flatnonzero(fmin <= 49e3)[0])
    assert p2_map.runouts_m[k - 1] <= th.min_force_m[0, j8] <= p2_map.runouts_m[k]
    for suffix in (".yaml", ".csv"):
        path = write_limits_file(tmp_path / f"limits{suffix}", th)
        table = load_order_speed_limits(path)
        orders, lim, crit = table.at_speed(V70)
        finite = np.isfinite(th.runout_limit_m[0])
        assert orders.tolist() == th.orders[finite].tolist()
        assert np.allclose(lim, th.runout_limit_m[0, finite], rtol=1e-12, atol=0.0)
        assert all("vertical force" in c for c in crit)
    empty = runout_thresholds(p2_map, ForceLimits(max_force_n=1e9, min_force_n=0.0))
    assert np.all(np.isnan(empty.runout_limit_m))
    with pytest.raises(InputError, match="threshold"):
        write_limits_file(tmp_path / "none.yaml", empty)
    with pytest.raises(InputError, match="path"):
        write_limits_file(tmp_path / "limits.txt", th)


@dataclass(frozen=True)
class _Estimate:
    runout_m: float
    order_level_db: npt.NDArray[np.float64]


def test_order_threshold_alerts_below_the_depot_limit(tmp_path: Path, p2_map: EffectsMap) -> None:
    """Issue acceptance: under the depot limit, over the P2 order's threshold -> WARN/ERROR."""
    th = runout_thresholds(p2_map)
    j8 = int(np.flatnonzero(p2_map.orders == 8)[0])
    t8 = float(th.runout_limit_m[0, j8])
    depot = RunoutLimits()
    assert t8 < depot.depot_runout_m  # our model: the P2 order is critical below 0.2 mm
    runout = 0.5 * (t8 + depot.depot_runout_m)  # over the order threshold, under the depot limit
    levels = np.zeros(40)  # 1 um on every order...
    levels[7] = 20 * np.log10(runout / 2 / 1e-6)  # ...and the 8th order of that run-out
    wheel = _Estimate(runout, levels)
    depot_only = evaluate(wheel, depot, V70)
    assert runout < depot.depot_runout_m
    assert depot_only.order == 0
    table = load_order_speed_limits(write_limits_file(tmp_path / "limits.yaml", th))
    check = evaluate(wheel, RunoutLimits(order_speed=table), V70)
    print(check.reason)
    assert check.level == 2 > depot_only.level
    assert check.order == 8
    assert "order 8" in check.reason


def test_task_validation_and_map_files(tmp_path: Path, p2_map: EffectsMap) -> None:
    with pytest.raises(InputError, match="order"):
        effects_task({"order": 0, "runout_m": 1e-4, "speed_mps": V70}, 0)
    with pytest.raises(InputError, match="runout_m"):
        effects_task({"order": 8, "runout_m": 0.2, "speed_mps": V70}, 0)  # 0.2 m: mm given as m
    with pytest.raises(InputError, match="measure_s"):
        effects_task({"order": 8, "runout_m": 1e-4, "speed_mps": V70, "measure_s": 0.1}, 0)
    with pytest.raises(InputError, match="parameters"):
        effects_task({"order": 8, "runout_m": 1e-4, "speed_mps": V70, "speed_kmh": 70}, 0)
    with pytest.raises(InputError, match="orders"):
        effects_map([8, 8], [0.0], [V70], serial=True)
    npz, csv = save_effects_map(tmp_path, p2_map)
    back = load_effects_map(npz)
    assert np.array_equal(back.values, p2_map.values)
    assert back.settings == p2_map.settings
    assert len(csv.read_text().splitlines()) == 1 + p2_map.values[..., 0].size
    # zero run-out: the sleeper passing alone, a few kN about the static load
    f0 = p2_map.field("max_force_n")[0, :, 0]
    assert np.all(np.abs(f0 - p2_map.static_force_n) < 15e3)
