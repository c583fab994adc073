"""Parameter sweeps (studies.sweep): grid order and seeds, Dask vs serial, errors, storage.

One LocalCluster (module fixture) serves the tests that use an existing scheduler; the tests of
run_sweep's own local cluster (equality with serial, NUMBA_NUM_THREADS, shutdown after a failing
task) start one each.
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Iterator
from typing import Any

import numba
import numpy as np
import psutil
import pytest
from distributed import Client, LocalCluster

from polywear_ros.core.errors import InputError, SweepError
from polywear_ros.physics.contact import fastsim
from polywear_ros.programs.studies import sweep
from polywear_ros.programs.studies.sweep import (
    SweepTask,
    grid,
    load_sweep,
    local_cluster,
    make_tasks,
    run_sweep,
    save_sweep,
    sweep_to_arrays,
    task_seed,
)

# Module-level task functions (workers import this module to unpickle them).


def fastsim_task(parameters: dict[str, Any], seed: int) -> np.ndarray:
    """FASTSIM totals of 40 patches with random creepages drawn from the seed."""
    rng = np.random.default_rng(seed)
    n = 40
    creep = parameters["creep"] * rng.standard_normal((2, n))
    spin = parameters["spin"] * rng.standard_normal(n)
    normal = 1.0e5 * (1.0 + 0.1 * rng.random(n))
    res = fastsim.solve_batch(
        np.full(n, 8.4e-3), np.full(n, 6.5e-3), normal, creep[0], creep[1], spin,
        0.3, 8.1e10, 0.3, nx=20, ny=20,
    )  # fmt: skip
    return np.stack([res.fx_n, res.fy_n, res.mz_nm])


def walk_task(parameters: dict[str, Any], seed: int) -> float:
    """End point of a random walk of 1000 steps with drift = order * runout."""
    rng = np.random.default_rng(seed)
    steps = rng.standard_normal(1000) + parameters["order"] * parameters["runout"]
    return float(np.cumsum(steps)[-1])


def failing_task(parameters: dict[str, Any], seed: int) -> float:
    if parameters["order"] == 3:
        raise ValueError("synthetic failure at order 3")
    return walk_task({"order": parameters["order"], "runout": 0.1}, seed)


def env_task(parameters: dict[str, Any], seed: int) -> tuple[str | None, int, int, int]:
    return (
        os.environ.get("NUMBA_NUM_THREADS"),
        numba.config.NUMBA_NUM_THREADS,  # type: ignore[attr-defined]
        numba.get_num_threads(),
        os.getpid(),
    )


NUMBA_ENV_AT_IMPORT = os.environ.get("NUMBA_NUM_THREADS")
FASTSIM_AXES: dict[str, list[float]] = {"creep": [1e-4, 1e-3, 5e-3], "spin": [0.0, 0.5]}


@pytest.fixture(scope="module")
def cluster() -> Iterator[LocalCluster]:
    with local_cluster(n_workers=2) as c:
        yield c


def _new_children(before: set[int], wait_s: float = 10.0) -> list[psutil.Process]:
    """Child processes not in ``before`` alive after up to ``wait_s`` (not the resource tracker)."""
    deadline = time.monotonic() + wait_s
    while True:
        alive = []
        for p in psutil.Process().children(recursive=True):
            try:
                if p.pid in before or "resource_tracker" in " ".join(p.cmdline()):
                    continue
                if p.status() != psutil.STATUS_ZOMBIE:
                    alive.append(p)
            except psutil.NoSuchProcess:
                continue
        if not alive or time.monotonic() > deadline:
            return alive
        time.sleep(0.2)


def _children() -> set[int]:
    return {p.pid for p in psutil.Process().children(recursive=True)}


# Grid and seeds


def test_grid_c_order_and_spawned_seeds() -> None:
    tasks = grid(7, order=[1, 2, 3], runout=[0.0, 0.3])
    assert [t.index for t in tasks] == list(range(6))
    assert [(t.parameters["order"], t.parameters["runout"]) for t in tasks] == [
        (1, 0.0), (1, 0.3), (2, 0.0), (2, 0.3), (3, 0.0), (3, 0.3),
    ]  # fmt: skip
    children = np.random.SeedSequence(7).spawn(6)
    assert [t.seed for t in tasks] == [
        int(c.generate_state(1, np.uint64)[0]) >> 1 for c in children
    ]
    assert [t.seed for t in tasks] == [task_seed(7, i) for i in range(6)]
    assert all(0 <= t.seed < 2**63 for t in tasks)
    assert len({t.seed for t in tasks}) == 6
    assert grid(7, order=[1, 2, 3], runout=[0.0, 0.3]) == tasks  # stable on a re-run
    assert [t.seed for t in grid(8, order=[1, 2, 3], runout=[0.0, 0.3])] != [t.seed for t in tasks]
    # A seed depends on the base seed and the index only, not on the grid's size.
    assert [t.seed for t in grid(7, x=range(10))][:6] == [t.seed for t in tasks]
    # Any keyword is an axis name (the base seed is positional only).
    assert grid(base_seed=[1, 2])[1].parameters == {"base_seed": 2}


def test_task_and_grid_validation() -> None:
    task = SweepTask(0, {"order": np.int64(3), "speed_kmh": np.float64(80.0)}, 5)
    assert task.parameters == {"order": 3, "speed_kmh": 80.0}
    assert type(task.parameters["order"]) is int
    assert hash(task) == hash(SweepTask(0, {"other": 1}, 5))  # hashable despite the dict
    with pytest.raises(InputError, match=r"parameters\['x'\].*plain value"):
        SweepTask(0, {"x": np.zeros(3)}, 0)
    with pytest.raises(InputError, match="finite"):
        SweepTask(0, {"x": float("nan")}, 0)
    with pytest.raises(InputError, match="seed"):
        SweepTask(0, {}, -1)
    with pytest.raises(InputError, match=r"order.*sequence"):
        grid(order="abc")
    with pytest.raises(InputError, match="distinct"):
        grid(order=[1, 1, 2])
    with pytest.raises(InputError, match="non-empty"):
        grid(order=[])
    with pytest.raises(InputError, match="at least one axis"):
        grid(3)
    assert [t.parameters for t in make_tasks([{"variant": "rigid"}, {"variant": "flexible"}])] == [
        {"variant": "rigid"},
        {"variant": "flexible"},
    ]


# run_sweep


def test_local_cluster_equals_serial_exactly() -> None:
    tasks = grid(2026, **FASTSIM_AXES)
    reference = run_sweep(fastsim_task, tasks, serial=True, progress=False)
    assert all(np.all(np.isfinite(r)) and np.any(r != 0.0) for r in reference)
    distributed = run_sweep(fastsim_task, tasks, n_workers=2, progress=False)
    assert len(distributed) == len(tasks)
    for ref, got in zip(reference, distributed, strict=True):
        assert got.shape == (3, 40)
        assert np.array_equal(ref, got)
    # Each task's result is its own (order preserved): different tasks give different forces.
    assert not np.array_equal(reference[0], reference[1])


def test_local_workers_have_numba_single_threaded() -> None:
    before = os.environ.get("NUMBA_NUM_THREADS")
    out = run_sweep(env_task, make_tasks([{}] * 6, base_seed=1), n_workers=2, progress=False)
    assert {o[:3] for o in out} == {("1", 1, 1)}
    assert all(pid != os.getpid() for *_, pid in out)
    assert os.environ.get("NUMBA_NUM_THREADS") == before  # the caller's environment is restored


def test_local_cluster_workers_single_threaded(cluster: LocalCluster) -> None:
    out = run_sweep(
        env_task, make_tasks([{}] * 4), scheduler=cluster.scheduler_address, progress=False
    )
    assert {o[:3] for o in out} == {("1", 1, 1)}
    assert os.environ.get("NUMBA_NUM_THREADS") == NUMBA_ENV_AT_IMPORT  # restored once started


def test_existing_scheduler_order_reruns_and_left_running(cluster: LocalCluster) -> None:
    tasks = grid(11, order=list(range(1, 9)), runout=[0.0, 0.2, 0.6])
    reference = run_sweep(walk_task, tasks, serial=True, progress=False)
    got = run_sweep(walk_task, tasks, scheduler=cluster.scheduler_address, progress=False)
    assert got == reference
    # Results follow the order of the tasks given, not of completion.
    reversed_tasks = tasks[::-1]
    assert (
        run_sweep(walk_task, reversed_tasks, scheduler=cluster.scheduler_address, progress=False)
        == reference[::-1]
    )
    # A re-run (fresh grid, same base seed) has the same seeds and results.
    again = grid(11, order=list(range(1, 9)), runout=[0.0, 0.2, 0.6])
    assert [t.seed for t in again] == [t.seed for t in tasks]
    assert run_sweep(walk_task, again, scheduler=cluster.scheduler_address, progress=False) == got
    # Array results over the scheduler equal serial too.
    ftasks = grid(3, **FASTSIM_AXES)
    fref = run_sweep(fastsim_task, ftasks, serial=True, progress=False)
    fgot = run_sweep(fastsim_task, ftasks, scheduler=cluster.scheduler_address, progress=False)
    assert all(np.array_equal(a, b) for a, b in zip(fref, fgot, strict=True))
    # The scheduler and its workers are still there and usable.
    assert cluster.status.name == "running"
    with Client(cluster.scheduler_address, set_as_default=False) as client:
        assert client.submit(sum, [1, 2], pure=False).result() == 3
        assert len(client.scheduler_info()["workers"]) == 2


def test_failing_task_names_parameters_on_existing_scheduler(cluster: LocalCluster) -> None:
    tasks = grid(0, order=list(range(6)))
    with pytest.raises(SweepError) as info:
        run_sweep(failing_task, tasks, scheduler=cluster.scheduler_address, progress=False)
    assert info.value.index == 3
    assert info.value.parameters == {"order": 3}
    assert cluster.status.name == "running"


def test_failing_task_gives_sweep_error_and_closes_cluster() -> None:
    tasks = grid(0, order=list(range(8)))
    before = _children()
    with pytest.raises(SweepError) as info:
        run_sweep(failing_task, tasks, n_workers=2, progress=False)
    err = info.value
    message = str(err)
    assert "sweep task 3" in message
    assert "{'order': 3}" in message
    assert f"seed {tasks[3].seed}" in message
    assert "ValueError: synthetic failure at order 3" in message
    assert err.index == 3
    assert err.parameters == {"order": 3}
    assert isinstance(err.__cause__, ValueError)
    leftover = _new_children(before)
    assert not leftover, f"processes left running: {[p.cmdline() for p in leftover]}"
    # The serial reference fails the same way.
    with pytest.raises(SweepError, match=r"sweep task 3 failed with parameters \{'order': 3\}"):
        run_sweep(failing_task, tasks, serial=True, progress=False)


def test_rejects_lambda_nested_function_and_bad_arguments() -> None:
    tasks = grid(0, order=[1, 2])
    before = _children()
    with pytest.raises(InputError, match=r"function: .*module-level function.*not a lambda"):
        run_sweep(lambda p, s: 0.0, tasks, progress=False)

    def local(parameters: dict[str, Any], seed: int) -> float:
        return 0.0

    with pytest.raises(InputError, match="function"):
        run_sweep(local, tasks, progress=False)
    with pytest.raises(InputError, match="function"):
        run_sweep(local, tasks, serial=True, progress=False)
    with pytest.raises(InputError, match="tasks"):
        run_sweep(walk_task, [{"order": 1}], progress=False)  # type: ignore[list-item]
    with pytest.raises(InputError, match="scheduler"):
        run_sweep(walk_task, tasks, scheduler="localhost:8786", progress=False)
    with pytest.raises(InputError, match="serial"):
        run_sweep(walk_task, tasks, scheduler="tcp://127.0.0.1:1", serial=True)
    with pytest.raises(InputError, match="n_workers"):
        run_sweep(walk_task, tasks, n_workers=0)
    with pytest.raises(InputError, match="retries"):
        run_sweep(walk_task, tasks, retries=-1)
    assert not _children() - before  # rejected before any cluster was started
    assert run_sweep(walk_task, [], progress=False) == []


def test_unreachable_scheduler_is_a_sweep_error(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(sweep, "CONNECT_TIMEOUT_S", 1.0)
    with pytest.raises(SweepError, match=r"cannot connect to the Dask scheduler at tcp://127"):
        run_sweep(walk_task, grid(0, order=[1]), scheduler="tcp://127.0.0.1:9", progress=False)


# Results on the grid and on disk


def test_sweep_to_arrays_maps_results_onto_the_axes() -> None:
    axes: dict[str, list[Any]] = {"order": [1, 2, 5], "runout": [0.0, 0.3]}
    tasks = grid(4, **axes)
    results = run_sweep(walk_task, tasks, serial=True, progress=False)
    table = sweep_to_arrays(tasks, results, axes)
    assert table.shape == (3, 2)
    for task, result in zip(tasks, results, strict=True):
        i = axes["order"].index(task.parameters["order"])
        j = axes["runout"].index(task.parameters["runout"])
        assert table[i, j] == result
    # Names only (values in order of appearance), shuffled tasks, reversed axis order.
    perm = np.random.default_rng(0).permutation(len(tasks))
    shuffled = [tasks[k] for k in perm]
    assert np.array_equal(sweep_to_arrays(shuffled, [results[k] for k in perm], axes), table)
    assert np.array_equal(sweep_to_arrays(tasks, results, ["order", "runout"]), table)
    assert np.array_equal(
        sweep_to_arrays(tasks, results, {"runout": [0.0, 0.3], "order": [1, 2, 5]}), table.T
    )
    # Array results gain the trailing dimensions.
    arrays = [np.array([r, 2 * r]) for r in results]
    stacked = sweep_to_arrays(tasks, arrays, axes)
    assert stacked.shape == (3, 2, 2)
    assert np.array_equal(stacked[..., 1], 2 * table)
    with pytest.raises(InputError, match="one task per grid cell"):
        sweep_to_arrays(tasks[:-1], results[:-1], axes)
    with pytest.raises(InputError, match="one per task"):
        sweep_to_arrays(tasks, results[:-1], axes)
    with pytest.raises(InputError, match="one shape"):
        sweep_to_arrays(tasks, [np.zeros(k) for k in range(len(tasks))], axes)


def test_save_and_load_sweep_round_trip(tmp_path: Any) -> None:
    tasks = grid(9, creep=[1e-4, 1e-3], variant=["rigid", "flexible"], pair=[(1, 2)])
    results = run_sweep(fastsim_task_variant, tasks, serial=True, progress=False)
    npz, side = save_sweep(tmp_path / "out" / "map", tasks, results)
    assert npz.name == "map.npz"
    assert side.name == "map.json"
    meta = json.loads(side.read_text())
    assert meta["format"] == sweep.SIDECAR_FORMAT
    assert meta["tasks"][3] == {
        "index": 3,
        "seed": tasks[3].seed,
        "parameters": {"creep": 1e-3, "variant": "flexible", "pair": [1, 2]},
    }
    with np.load(npz) as data:
        assert data["result.forces"].shape == (4, 3, 40)
        assert np.array_equal(data["seed"], [t.seed for t in tasks])
    loaded_tasks, loaded = load_sweep(npz)
    assert loaded_tasks == tasks
    for a, b in zip(results, loaded, strict=True):
        assert np.array_equal(a["forces"], b["forces"])
        assert a["peak_n"] == b["peak_n"]
    # Plain array results are stored as one "result" array.
    plain = [r["forces"] for r in results]
    save_sweep(tmp_path / "plain.npz", tasks, plain)
    _, back = load_sweep(tmp_path / "plain.npz")
    assert all(np.array_equal(a, b) for a, b in zip(plain, back, strict=True))
    with pytest.raises(InputError, match="path"):
        load_sweep(tmp_path / "missing.npz")


def fastsim_task_variant(parameters: dict[str, Any], seed: int) -> dict[str, Any]:
    forces = fastsim_task({"creep": parameters["creep"], "spin": 0.1}, seed)
    return {"forces": forces, "peak_n": float(np.max(np.abs(forces[:2])))}
