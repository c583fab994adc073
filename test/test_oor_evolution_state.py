"""Tests of prediction.loop: the per-wheel prediction loop and its NPZ state (resume)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.core.errors import InputError
from polywear_ros.physics.oor.profile import theta_grid
from polywear_ros.programs.prediction.accumulate import accumulate_wear
from polywear_ros.programs.prediction.evolution import update_profile
from polywear_ros.programs.prediction.loop import IterationResult, PredictionLoop

TWO_PI = 2.0 * math.pi


def _run(loop: PredictionLoop, wheel: str, revolutions: int) -> list[IterationResult]:
    phi = np.linspace(0.0, revolutions * TWO_PI, revolutions * 900 + 1)
    return loop.add_wear(wheel, phi, 2e-9 + 0.3e-9 * np.sin(9 * phi + 2.0))


def test_iterations_update_with_the_library_and_count_distance() -> None:
    start = 1e-6 * np.sin(9 * theta_grid())
    loop = PredictionLoop(2, 1e6, 40, 0.625, initial_profiles={"1L": start})
    done = _run(loop, "1L", 4)
    assert [r.iteration for r in done] == [1, 2]
    phi = np.linspace(0.0, 2 * TWO_PI, 1801)
    sums, revs = accumulate_wear(phi, 2e-9 + 0.3e-9 * np.sin(9 * phi + 2.0))
    first = update_profile(start, sums / revs, 1e6, 40)
    np.testing.assert_allclose(done[0].profile_m, first, rtol=1e-9, atol=1e-20)
    assert loop.iteration("1L") == 2
    assert loop.distance_m("1L") == pytest.approx(2 * 1e6 * TWO_PI * 0.625)
    np.testing.assert_array_equal(loop.profile("9X"), np.zeros(4096))  # default: zeros


def test_state_round_trip_and_resume(tmp_path: Path) -> None:
    loop = PredictionLoop(1, 1e5, 30, 0.46)
    _run(loop, "1L", 3)
    _run(loop, "2R", 1)
    state = tmp_path / "sub" / "state.npz"
    loop.save(state)
    assert sorted(p.name for p in state.parent.iterdir()) == ["state.npz"]  # no temp file left
    again = PredictionLoop(1, 1e5, 30, 0.46)
    assert again.load(state) == ["1L", "2R"]
    for wheel in ("1L", "2R"):
        np.testing.assert_array_equal(again.profile(wheel), loop.profile(wheel))
        assert again.iteration(wheel) == loop.iteration(wheel)
        assert again.distance_m(wheel) == loop.distance_m(wheel)
    # continuing after the resume gives what the uninterrupted loop gives
    np.testing.assert_array_equal(
        _run(again, "1L", 1)[0].profile_m, _run(loop, "1L", 1)[0].profile_m
    )


def test_bad_state_files(tmp_path: Path) -> None:
    loop = PredictionLoop(1, 1e5, 30, 0.46, n_grid=1024)
    _run(loop, "1L", 1)
    state = tmp_path / "state.npz"
    loop.save(state)
    with pytest.raises(InputError, match="grid of 1024 points"):
        PredictionLoop(1, 1e5, 30, 0.46).load(state)
    broken = tmp_path / "broken.npz"
    broken.write_bytes(state.read_bytes()[:100])
    with pytest.raises(InputError, match="state_file"):
        PredictionLoop(1, 1e5, 30, 0.46, n_grid=1024).load(broken)


def test_bad_arguments_and_blocks() -> None:
    with pytest.raises(InputError, match="max_order"):
        PredictionLoop(1, 1.0, 2048, 0.5)
    with pytest.raises(InputError, match="initial profile"):
        PredictionLoop(1, 1.0, 40, 0.5, initial_profiles={"1L": np.zeros(100)})
    loop = PredictionLoop(1, 1.0, 40, 0.5)
    with pytest.raises(InputError, match="sample 1"):
        loop.add_wear("1L", [0.0, 1.0], [0.0, np.nan])
    assert loop.iteration("1L") == 0
