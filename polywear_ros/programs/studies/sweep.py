"""Parameter sweeps: many independent simulations, serially or on a Dask cluster.

A sweep is a list of :class:`SweepTask` (an index, a mapping of plain parameter values and an
explicit integer seed) and a module-level function ``function(parameters, seed) -> result``
that is a pure function of its arguments. :func:`run_sweep` runs it in-process
(``serial=True``, the reference) or on dask.distributed: a :class:`distributed.LocalCluster`
of worker processes created and closed inside the call, or an existing scheduler given by its
address (``"tcp://host:port"``), which is never closed. The results come back in task order and
equal the serial run's exactly, provided the function depends on nothing but its arguments (no
global state, no wall clock, no reductions whose order depends on the thread count).

Order and seeds. :func:`grid` enumerates the cartesian product of its axes in the order the
axes are given, the last axis varying fastest (C order, as ``itertools.product`` and
``numpy.ravel_multi_index``), so that task ``i`` sits at
``numpy.unravel_index(i, shape)``. Task ``i``'s seed is the first 64-bit word of
``numpy.random.SeedSequence(base_seed, spawn_key=(i,))`` (the ``i``-th child of
``SeedSequence(base_seed).spawn``) shifted right by one bit, a non-negative integer below 2**63
(fits an int64, e.g. a numba argument) for ``numpy.random.default_rng(seed)``. It depends only
on the base seed and the index, not on the grid's size or the worker that runs the task.

Local cluster. :func:`local_cluster` (used by :func:`run_sweep`, and usable directly to run
several sweeps on one cluster) starts worker processes with ``NUMBA_NUM_THREADS=1`` set in their
environment before they start, so it holds even when the caller's ``__main__`` (which the
spawned workers re-import) imports numba; ``n_workers`` single-threaded workers then use
``n_workers`` cores and numba's parallel loops do not oversubscribe them. Workers are spawned,
so a script that runs a sweep must guard its entry point with ``if __name__ == "__main__":``.
Workers of an existing cluster are not changed: start them with ``NUMBA_NUM_THREADS=1`` (e.g.
``NUMBA_NUM_THREADS=1 dask worker tcp://host:8786 --nthreads 1``).
"""

from __future__ import annotations

import contextlib
import itertools
import json
import logging
import math
import os
import pickle
from collections import Counter
from collections.abc import Callable, Iterator, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, TypeVar

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError, SweepError
from polywear_ros.programs.progress import progress_bar

if TYPE_CHECKING:
    from distributed import LocalCluster

__all__ = [
    "SweepTask",
    "grid",
    "load_sweep",
    "local_cluster",
    "make_tasks",
    "run_sweep",
    "save_sweep",
    "sweep_to_arrays",
    "task_seed",
]

R = TypeVar("R")

CONNECT_TIMEOUT_S = 30.0
"""How long :func:`run_sweep` waits to connect to an existing scheduler and for a worker."""

SIDECAR_FORMAT = "polywear_ros.programs.studies.sweep/1"
"""Value of the ``format`` field of the JSON sidecar written by :func:`save_sweep`."""

Axis = Sequence[Any] | npt.NDArray[Any]
"""Values of one sweep axis: a list, tuple, range or 1-D array."""

_PLAIN_SCALARS = (bool, int, float, str, type(None))


def _plain_value(name: str, value: Any) -> Any:
    """Return ``value`` as a plain Python value (numpy scalars converted), or raise InputError."""
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, tuple):
        return tuple(_plain_value(name, v) for v in value)
    if not isinstance(value, _PLAIN_SCALARS):
        raise InputError(
            name, value, "a plain value: bool, int, float, str, None or a tuple of them"
        )
    if isinstance(value, float) and not math.isfinite(value):
        raise InputError(name, value, "a finite number")
    return value


def _index_int(name: str, value: Any) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < 0:
        raise InputError(name, value, "an integer >= 0")
    return int(value)


@dataclass(frozen=True)
class SweepTask:
    """One simulation of a sweep.

    Attributes:
        index: Position of the task in its sweep (>= 0); for :func:`grid`, the C-order flat
            index over the axes.
        parameters: Parameter name -> plain value (bool, int, float, str, None or a tuple of
            them; numpy scalars are converted). A copy is stored.
        seed: Explicit seed (an integer >= 0) for ``numpy.random.default_rng``.

    Raises:
        InputError: A negative or non-integer index or seed, a non-string parameter name or a
            value that is not plain (arrays, lists, objects) or not finite.
    """

    index: int
    parameters: Mapping[str, Any] = field(hash=False)
    seed: int

    def __post_init__(self) -> None:
        object.__setattr__(self, "index", _index_int("index", self.index))
        object.__setattr__(self, "seed", _index_int("seed", self.seed))
        if not isinstance(self.parameters, Mapping):
            raise InputError("parameters", self.parameters, "a mapping name -> plain value")
        params: dict[str, Any] = {}
        for name, value in self.parameters.items():
            if not isinstance(name, str) or not name:
                raise InputError("parameters", name, "non-empty string parameter names")
            params[name] = _plain_value(f"parameters[{name!r}]", value)
        object.__setattr__(self, "parameters", params)


def task_seed(base_seed: int, index: int) -> int:
    """Seed of task ``index`` of a sweep with base seed ``base_seed``.

    Args:
        base_seed: Base seed of the sweep (an integer >= 0).
        index: Task index (an integer >= 0).

    Returns:
        ``SeedSequence(base_seed, spawn_key=(index,)).generate_state(1, uint64)[0] >> 1``, an
        integer in [0, 2**63).

    Raises:
        InputError: A negative or non-integer base seed or index.
    """
    base = _index_int("base_seed", base_seed)
    i = _index_int("index", index)
    word = np.random.SeedSequence(base, spawn_key=(i,)).generate_state(1, np.uint64)[0]
    return int(word) >> 1


def make_tasks(parameter_sets: Sequence[Mapping[str, Any]], base_seed: int = 0) -> list[SweepTask]:
    """Tasks for an explicit list of parameter sets (e.g. model variants that are not a grid).

    Args:
        parameter_sets: One mapping name -> plain value per task, in task order.
        base_seed: Base seed; task ``i`` gets :func:`task_seed` (base_seed, i).

    Returns:
        One :class:`SweepTask` per parameter set, indices 0, 1, ...

    Raises:
        InputError: A bad base seed or parameter set (see :class:`SweepTask`).
    """
    base = _index_int("base_seed", base_seed)
    return [
        SweepTask(index=i, parameters=params, seed=task_seed(base, i))
        for i, params in enumerate(parameter_sets)
    ]


def grid(base_seed: int = 0, /, **axes: Axis) -> list[SweepTask]:
    """Tasks for the cartesian product of parameter axes.

    ``grid(0, order=range(1, 41), runout_mm=[0.0, 0.3, 0.6])`` gives 120 tasks; task ``i`` has
    the parameters at ``numpy.unravel_index(i, (40, 3))``: the axes vary in the order given,
    the last one fastest (C order). Seeds as :func:`task_seed`.

    Args:
        base_seed: Base seed of the sweep (positional only, so any axis name is allowed).
        **axes: Axis name -> non-empty sequence of distinct plain values (not a string).

    Returns:
        The tasks in C order over the axes.

    Raises:
        InputError: No axes, an empty axis or a string given as an axis, repeated values on an
            axis, values that are not plain, or a bad base seed.
    """
    base = _index_int("base_seed", base_seed)
    if not axes:
        raise InputError("axes", {}, "at least one axis name=values")
    values: list[list[Any]] = []
    for name, axis in axes.items():
        if isinstance(axis, str | bytes) or not isinstance(axis, Sequence | range | np.ndarray):
            raise InputError(name, axis, "a sequence of values (list, tuple, range, 1-D array)")
        vals = [_plain_value(name, v) for v in axis]
        if not vals:
            raise InputError(name, axis, "a non-empty sequence of values")
        if len(set(vals)) != len(vals):
            raise InputError(name, axis, "distinct values")
        values.append(vals)
    names = list(axes)
    combos = itertools.product(*values)
    return make_tasks([dict(zip(names, combo, strict=True)) for combo in combos], base)


def _check_function(function: Any) -> None:
    """Raise InputError unless ``function`` is a callable that pickles by reference."""
    expected = (
        "a module-level function function(parameters: dict, seed: int) -> result, picklable "
        "by reference (not a lambda, a nested function or a bound method of a local object)"
    )
    if not callable(function):
        raise InputError("function", function, expected)
    qualname = getattr(function, "__qualname__", "")
    if getattr(function, "__name__", "") == "<lambda>" or "<locals>" in qualname:
        raise InputError("function", function, expected)
    try:
        pickle.loads(pickle.dumps(function))
    except Exception as exc:
        raise InputError("function", function, f"{expected}; pickling failed: {exc}") from exc


def _check_tasks(tasks: Any) -> list[SweepTask]:
    if isinstance(tasks, SweepTask) or not isinstance(tasks, Sequence):
        raise InputError("tasks", tasks, "a sequence of SweepTask (from grid or make_tasks)")
    for task in tasks:
        if not isinstance(task, SweepTask):
            raise InputError("tasks", task, "SweepTask items (from grid or make_tasks)")
    return list(tasks)


def _task_error(task: SweepTask, exc: BaseException) -> SweepError:
    return SweepError(
        f"sweep task {task.index} failed with parameters {dict(task.parameters)!r} "
        f"(seed {task.seed}): {type(exc).__name__}: {exc}",
        index=task.index,
        parameters=task.parameters,
    )


def _restore_environ(name: str, value: str | None) -> None:
    if value is None:
        os.environ.pop(name, None)
    else:
        os.environ[name] = value


def _check_counts(**counts: Any) -> None:
    for arg, (value, low) in counts.items():
        if isinstance(value, bool) or not isinstance(value, int) or value < low:
            raise InputError(arg, value, f"an integer >= {low}")


@contextlib.contextmanager
def local_cluster(n_workers: int = 2, threads_per_worker: int = 1) -> Iterator[LocalCluster]:
    """A LocalCluster as :func:`run_sweep` starts it, to run several sweeps on one cluster.

    ``with local_cluster(2) as cluster: run_sweep(f, tasks, scheduler=cluster.scheduler_address)``.
    Worker processes (``processes=True``), no dashboard (the scheduler's health/metrics HTTP
    server on a free localhost port instead of 8787), logs below ERROR silenced, and
    ``NUMBA_NUM_THREADS=1`` in every worker from its start: it goes into Dask's
    ``distributed.nanny.pre-spawn-environ``, which the nannies (running in this process) put
    into ``os.environ`` just before they spawn a worker; this process's own value is restored
    once the workers are up and again on exit (a worker restarted meanwhile sets it again).

    Args:
        n_workers: Worker processes (>= 1).
        threads_per_worker: Threads per worker (>= 1).

    Yields:
        The running cluster; it is closed when the block exits.

    Raises:
        InputError: A worker or thread count that is not an integer >= 1.
        SweepError: The cluster could not be started.
    """
    _check_counts(n_workers=(n_workers, 1), threads_per_worker=(threads_per_worker, 1))
    import dask  # noqa: PLC0415
    from distributed import LocalCluster  # noqa: PLC0415

    saved = os.environ.get("NUMBA_NUM_THREADS")
    pre_spawn = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    pre_spawn["NUMBA_NUM_THREADS"] = "1"
    try:
        with dask.config.set({"distributed.nanny.pre-spawn-environ": pre_spawn}):
            try:
                cluster = LocalCluster(
                    n_workers=n_workers,
                    threads_per_worker=threads_per_worker,
                    processes=True,
                    dashboard_address=None,
                    scheduler_kwargs={"dashboard_address": "127.0.0.1:0"},
                    silence_logs=logging.ERROR,
                )
            except Exception as exc:
                raise SweepError(f"cannot start a local Dask cluster: {exc}") from exc
        _restore_environ("NUMBA_NUM_THREADS", saved)
        try:
            yield cluster
        finally:
            cluster.close()
    finally:
        _restore_environ("NUMBA_NUM_THREADS", saved)


def _run_serial(
    function: Callable[[dict[str, Any], int], R],
    tasks: list[SweepTask],
    progress: bool,
    label: tuple[str, str],
) -> list[R]:
    results: list[R] = []
    with progress_bar(
        len(tasks), enabled=None if progress else False, desc=label[0], unit=label[1]
    ) as bar:
        for task in tasks:
            try:
                results.append(function(dict(task.parameters), task.seed))
            except Exception as exc:
                raise _task_error(task, exc) from exc
            bar.update(1)
    return results


def _run_on_client(
    client: Any,
    function: Callable[[dict[str, Any], int], R],
    tasks: list[SweepTask],
    progress: bool,
    retries: int,
    *,
    label: tuple[str, str],
) -> list[R]:
    from dask.base import tokenize  # noqa: PLC0415
    from distributed import as_completed  # noqa: PLC0415

    name = getattr(function, "__name__", type(function).__name__)
    # Key by a hash of (function, parameters, seed): identical tasks share one computation.
    keys = [
        f"sweep-{name}-{tokenize(function, sorted(t.parameters.items()), t.seed)}" for t in tasks
    ]
    copies = Counter(keys)
    first: dict[str, SweepTask] = {}
    for key, task in zip(keys, tasks, strict=True):
        first.setdefault(key, task)
    unique = list(first)
    futures = client.map(
        function,
        [dict(first[k].parameters) for k in unique],
        [first[k].seed for k in unique],
        key=unique,
        pure=True,
        retries=retries,
    )
    by_key: dict[str, Any] = {}
    try:
        with progress_bar(
            len(tasks), enabled=None if progress else False, desc=label[0], unit=label[1]
        ) as bar:
            done = as_completed(futures, loop=client.loop, with_results=True, raise_errors=False)
            for future, result in done:
                if future.status == "error":
                    _, exc, _ = result
                    raise _task_error(first[future.key], exc) from exc
                if future.status == "cancelled":
                    raise SweepError(
                        f"sweep task {first[future.key].index} was cancelled on the cluster",
                        index=first[future.key].index,
                        parameters=first[future.key].parameters,
                    )
                by_key[future.key] = result
                bar.update(copies[future.key])
    except BaseException:
        client.cancel(futures)
        raise
    return [by_key[k] for k in keys]


def run_sweep(
    function: Callable[[dict[str, Any], int], R],
    tasks: Sequence[SweepTask],
    *,
    scheduler: str | None = None,
    n_workers: int = 2,
    threads_per_worker: int = 1,
    progress: bool = True,
    serial: bool = False,
    retries: int = 0,
    label: str = "sweep",
    unit: str = "task",
) -> list[R]:
    """Run ``function(task.parameters, task.seed)`` for every task; results in task order.

    Args:
        function: A module-level function ``(parameters: dict, seed: int) -> result``, pure
            (its result depends on its arguments only) and picklable by reference; it gets a
            fresh dict of the task's parameters. Results must be picklable.
        tasks: The tasks (:func:`grid`, :func:`make_tasks`).
        scheduler: Address of an existing Dask scheduler (``"tcp://host:port"``); it is
            connected to and left running. None (default) starts a LocalCluster of
            ``n_workers`` worker processes with ``threads_per_worker`` threads each, no
            dashboard, NUMBA_NUM_THREADS=1 in the workers, and closes it before returning.
        n_workers: Worker processes of the local cluster (>= 1).
        threads_per_worker: Threads per local worker (>= 1).
        progress: Show a tqdm progress bar on stderr (only when stderr is a terminal).
        serial: Run in this process, one task after the other (the reference; no Dask).
        retries: Times Dask re-runs a task that raised before the sweep fails (>= 0).
        label: The progress bar's description (``"ingest"`` for ``polywear ingest``).
        unit: The progress bar's unit (``"bag"``).

    Returns:
        The results, ``results[i]`` for ``tasks[i]``, equal to the serial run's.

    Raises:
        InputError: A lambda, nested or unpicklable function, tasks that are not SweepTask, a
            bad scheduler address, worker count, thread count or retries, or ``serial`` with a
            scheduler.
        SweepError: A task raised (the message names its index, parameters, seed and the
            original error, chained as ``__cause__``; the other tasks are cancelled), or the
            cluster could not be started or reached.
    """
    _check_function(function)
    task_list = _check_tasks(tasks)
    _check_counts(
        n_workers=(n_workers, 1), threads_per_worker=(threads_per_worker, 1), retries=(retries, 0)
    )
    if scheduler is not None and (
        not isinstance(scheduler, str) or "://" not in scheduler or scheduler.endswith("://")
    ):
        raise InputError("scheduler", scheduler, "None or an address like 'tcp://host:8786'")
    if serial and scheduler is not None:
        raise InputError("serial", serial, "False when a scheduler address is given")
    if serial:
        return _run_serial(function, task_list, progress, (label, unit))
    if not task_list:
        return []

    from distributed import Client  # noqa: PLC0415

    if scheduler is not None:
        try:
            client = Client(scheduler, set_as_default=False, timeout=CONNECT_TIMEOUT_S)
        except OSError as exc:
            raise SweepError(f"cannot connect to the Dask scheduler at {scheduler}: {exc}") from exc
        try:
            try:
                client.wait_for_workers(1, timeout=CONNECT_TIMEOUT_S)
            except TimeoutError as exc:
                raise SweepError(
                    f"no worker joined the Dask scheduler at {scheduler} "
                    f"within {CONNECT_TIMEOUT_S:g} s"
                ) from exc
            return _run_on_client(
                client, function, task_list, progress, retries, label=(label, unit)
            )
        finally:
            client.close()

    with (
        local_cluster(n_workers, threads_per_worker) as cluster,
        Client(cluster, set_as_default=False) as client,
    ):
        return _run_on_client(client, function, task_list, progress, retries, label=(label, unit))


def _stack(name: str, values: Sequence[Any]) -> npt.NDArray[Any]:
    """Stack scalar or array values of one shape into an array of shape (n, *shape)."""
    arrays = [np.asarray(v) for v in values]
    shapes = {a.shape for a in arrays}
    if len(shapes) > 1:
        raise InputError(name, sorted(shapes), "results of one shape")
    if any(a.dtype == object for a in arrays):
        raise InputError(name, "object arrays", "numeric, boolean or string scalars or arrays")
    if not arrays:
        return np.empty((0,))
    return np.stack(arrays)


def sweep_to_arrays(
    tasks: Sequence[SweepTask],
    results: Sequence[Any],
    axes: Mapping[str, Axis] | Sequence[str],
) -> npt.NDArray[Any]:
    """Put the results of a sweep back on its grid: an array over the axes (e.g. order x run-out).

    Args:
        tasks: The tasks, in any order (each grid cell exactly once).
        results: ``results[i]`` for ``tasks[i]``: scalars or arrays of one shape.
        axes: The axes as given to :func:`grid` (name -> values, which fixes the order of each
            axis), or just their names (the values are then taken in the order they first
            appear in ``tasks``).

    Returns:
        Array of shape ``(len(axis_1), ..., len(axis_k)) + result.shape`` with
        ``out[i1, ..., ik]`` the result of the task with the i-th value of each axis.

    Raises:
        InputError: Different numbers of tasks and results, an axis missing from a task's
            parameters, a value not on its axis, a grid cell with no task or with two, or
            results of different shapes.
    """
    task_list = _check_tasks(tasks)
    if len(task_list) != len(results):
        raise InputError("results", f"{len(results)} results", f"{len(task_list)} (one per task)")
    if isinstance(axes, Mapping):
        axis_values = {name: [_plain_value(name, v) for v in vals] for name, vals in axes.items()}
    else:
        if isinstance(axes, str):
            raise InputError("axes", axes, "a mapping name -> values or a sequence of names")
        axis_values = {name: [] for name in axes}
        for task in task_list:
            for name, vals in axis_values.items():
                value = task.parameters.get(name)
                if name in task.parameters and value not in vals:
                    vals.append(value)
    if not axis_values:
        raise InputError("axes", axes, "at least one axis")
    position = {name: {v: i for i, v in enumerate(vals)} for name, vals in axis_values.items()}
    shape = tuple(len(v) for v in axis_values.values())
    cell = np.full(shape, -1, dtype=np.int64)
    for k, task in enumerate(task_list):
        where = []
        for name in axis_values:
            if name not in task.parameters:
                raise InputError(f"tasks[{k}].parameters", dict(task.parameters), f"axis {name!r}")
            value = task.parameters[name]
            if value not in position[name]:
                raise InputError(f"tasks[{k}].parameters[{name!r}]", value, "a value on the axis")
            where.append(position[name][value])
        if cell[tuple(where)] >= 0:
            raise InputError("tasks", dict(task.parameters), "one task per grid cell")
        cell[tuple(where)] = k
    if np.any(cell < 0):
        missing = np.argwhere(cell < 0)[0]
        at = {n: axis_values[n][i] for n, i in zip(axis_values, missing, strict=True)}
        raise InputError("tasks", f"no task at {at}", "one task per grid cell")
    stacked = _stack("results", results)
    return stacked[cell]


def _result_arrays(results: Sequence[Any]) -> dict[str, npt.NDArray[Any]]:
    """NPZ arrays of the results: ``result`` (n, ...) or ``result.<key>`` for mapping results."""
    if results and all(isinstance(r, Mapping) for r in results):
        keys = list(results[0])
        for r in results:
            if list(r) != keys:
                raise InputError("results", list(r), f"the same keys in every result: {keys}")
        for key in keys:
            if not isinstance(key, str) or not key:
                raise InputError("results", key, "non-empty string keys")
        return {f"result.{k}": _stack(f"results[*][{k!r}]", [r[k] for r in results]) for k in keys}
    return {"result": _stack("results", results)}


def save_sweep(
    path: str | os.PathLike[str], tasks: Sequence[SweepTask], results: Sequence[Any]
) -> tuple[Path, Path]:
    """Write a sweep's results to NPZ and its tasks (parameters and seeds) to a JSON sidecar.

    The NPZ holds ``index`` and ``seed`` (int64, task order) and ``result`` of shape
    ``(n_tasks, *result_shape)``, or, for results that are mappings name -> scalar/array (the
    same names in every result), one ``result.<name>`` per name. The sidecar (same path with
    ``.json``) holds ``format`` (:data:`SIDECAR_FORMAT`), the NPZ file name, the result array
    names and, per task, ``index``, ``seed`` and ``parameters`` (tuples become lists). Both are
    written to temporary files first and renamed, so an existing pair is never half-replaced.

    Args:
        path: NPZ file path (``.npz`` is appended if missing).
        tasks: The tasks.
        results: ``results[i]`` for ``tasks[i]``: scalars or arrays of one shape, or mappings.

    Returns:
        (npz path, json path).

    Raises:
        InputError: Different numbers of tasks and results, results of different shapes or
            keys, or object results.
    """
    task_list = _check_tasks(tasks)
    if len(task_list) != len(results):
        raise InputError("results", f"{len(results)} results", f"{len(task_list)} (one per task)")
    npz = Path(path)
    if npz.suffix != ".npz":
        npz = npz.with_name(npz.name + ".npz")
    sidecar = npz.with_suffix(".json")
    arrays = _result_arrays(results)
    arrays["index"] = np.array([t.index for t in task_list], dtype=np.int64)
    arrays["seed"] = np.array([t.seed for t in task_list], dtype=np.int64)
    meta = {
        "format": SIDECAR_FORMAT,
        "npz": npz.name,
        "results": [k for k in arrays if k.startswith("result")],
        "tasks": [
            {"index": t.index, "seed": t.seed, "parameters": dict(t.parameters)} for t in task_list
        ],
    }
    npz.parent.mkdir(parents=True, exist_ok=True)
    tmp_npz = npz.with_name(npz.name + ".tmp")
    tmp_json = sidecar.with_name(sidecar.name + ".tmp")
    with tmp_npz.open("wb") as fh:
        np.savez(fh, allow_pickle=False, **arrays)
    tmp_json.write_text(json.dumps(meta, indent=1, allow_nan=False) + "\n", encoding="utf-8")
    tmp_npz.replace(npz)
    tmp_json.replace(sidecar)
    return npz, sidecar


def _from_json(value: Any) -> Any:
    return tuple(_from_json(v) for v in value) if isinstance(value, list) else value


def load_sweep(path: str | os.PathLike[str]) -> tuple[list[SweepTask], list[Any]]:
    """Read a sweep written by :func:`save_sweep`.

    Args:
        path: The NPZ path (or the sidecar's).

    Returns:
        (tasks, results): results as numpy scalars/arrays, or dicts for mapping results.

    Raises:
        InputError: Missing files, a sidecar of another format, or NPZ and sidecar that do not
            match.
    """
    npz = Path(path).with_suffix(".npz")
    sidecar = npz.with_suffix(".json")
    for p in (npz, sidecar):
        if not p.is_file():
            raise InputError("path", str(p), "an existing file written by save_sweep")
    try:
        meta = json.loads(sidecar.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise InputError("path", str(sidecar), f"a JSON sweep sidecar ({exc})") from exc
    if not isinstance(meta, dict) or meta.get("format") != SIDECAR_FORMAT:
        raise InputError("path", str(sidecar), f"a sidecar with format {SIDECAR_FORMAT!r}")
    tasks = [
        SweepTask(
            index=t["index"],
            parameters={k: _from_json(v) for k, v in t["parameters"].items()},
            seed=t["seed"],
        )
        for t in meta["tasks"]
    ]
    with np.load(npz, allow_pickle=False) as data:
        arrays = {k: data[k] for k in data.files}
    n = len(tasks)
    names = meta["results"]
    if any(k not in arrays or len(arrays[k]) != n for k in [*names, "index", "seed"]) or (
        arrays["index"].tolist() != [t.index for t in tasks]
        or arrays["seed"].tolist() != [t.seed for t in tasks]
    ):
        raise InputError("path", str(npz), f"an NPZ matching its sidecar {sidecar.name}")
    if names == ["result"]:
        return tasks, list(arrays["result"])
    return tasks, [{k.removeprefix("result."): arrays[k][i] for k in names} for i in range(n)]
