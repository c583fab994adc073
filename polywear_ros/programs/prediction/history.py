"""Persistence of the prediction loop: the history file beside the PredictionLoop state.

The loop state (PredictionLoop NPZ: profile, iteration and represented distance per wheel) is
saved after every iteration, with a history file beside it (:func:`history_path`: the profiles
and W of every completed iteration and each iteration's parameters, :func:`save_history`). A
resumed run (:func:`resume_history`) continues from the last saved iteration once the state and
history are checked to belong to it (same :func:`run_fingerprint`, same plans, same initial OOR),
and gives exactly the result of an uninterrupted run (every iteration is its own deterministic
run).
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.io.files import remove_quietly
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.programs.prediction.loop import PredictionLoop
from polywear_ros.programs.prediction.plans import IterationPlan

__all__ = ["HISTORY_FORMAT", "history_path", "resume_history", "run_fingerprint", "save_history"]

FloatArray = npt.NDArray[np.float64]

HISTORY_FORMAT = 1
"""Version of the history NPZ written beside the PredictionLoop state."""


def history_path(state_file: str | Path) -> Path:
    """The history file written beside a state file (``<state>.history.npz``)."""
    p = Path(state_file)
    return p.with_name(p.name + ".history.npz")


def _save_npz(path: Path, **arrays: Any) -> None:
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=path.name + ".", suffix=".tmp", dir=path.parent)
        try:
            with os.fdopen(fd, "wb") as handle:
                np.savez(handle, **arrays)
            Path(tmp).replace(path)
        except BaseException:
            remove_quietly(tmp)  # a full disk leaves no partial temporary file (D42)
            raise
    except OSError as exc:
        raise InputError("state_file", str(path), f"a writable file ({exc.strerror})") from exc


def run_fingerprint(
    model: DynamicsModel, initial: FloatArray, wheels: Sequence[str], settings: Mapping[str, Any]
) -> str:
    """What a saved run must share with this one to be resumed (a canonical JSON text).

    Args:
        model: The dynamics model (name and parameters).
        initial: The initial profiles, ``(wheels, N)`` (m).
        wheels: The wheel ids.
        settings: The loop settings that change the result (revolutions, wear, rates...).

    Returns:
        The fingerprint.
    """
    params = {k: float(v) for k, v in sorted(model.parameters.items())}
    digest = float(np.sum(initial * np.arange(1, initial.size + 1).reshape(initial.shape)))
    return json.dumps(
        {
            "model": model.name,
            "parameters": params,
            "wheels": list(wheels),
            "initial": repr(digest),
            **settings,
        },
        sort_keys=True,
    )


def save_history(  # noqa: PLR0917 - one array per argument
    state: Path,
    fingerprint: str,
    plans: Sequence[IterationPlan],
    profiles: Sequence[FloatArray],
    wears: Sequence[FloatArray],
    lost: Sequence[bool],
) -> None:
    """Write the history file beside a state file (written before the state itself).

    Args:
        state: The state file (:func:`history_path` names the history).
        fingerprint: :func:`run_fingerprint` of the run.
        plans: The plans of the completed iterations.
        profiles: OOR^0..OOR^i per iteration, each ``(wheels, N)`` (m).
        wears: W^1..W^i per iteration, each ``(wheels, N)`` (m per revolution).
        lost: Per completed iteration, True if a wheel lost contact.

    Raises:
        InputError: The file cannot be written.
    """
    _save_npz(
        history_path(state),
        format=np.int64(HISTORY_FORMAT),
        fingerprint=np.array(fingerprint),
        plans=np.array([p.key() for p in plans]),
        profiles_m=np.stack(profiles),
        wear_m=np.stack(wears),
        contact_lost=np.array(lost, dtype=np.bool_),
    )


def resume_history(  # noqa: PLR0917 - the run to check against
    loop: PredictionLoop,
    state: Path,
    wheels: Sequence[str],
    fingerprint: str,
    plans: Sequence[IterationPlan],
    initial: FloatArray,
) -> tuple[int, list[FloatArray], list[FloatArray], list[bool]]:
    """Load a saved state into ``loop`` and its history, checked against this run.

    Args:
        loop: The run's loop (its state is replaced by the saved one).
        state: The state file.
        wheels: The run's wheel ids.
        fingerprint: :func:`run_fingerprint` of the run.
        plans: The run's plans (the saved iterations must have the same).
        initial: The run's initial profiles, ``(wheels, N)`` (m).

    Returns:
        ``(iterations done, profiles 0..done, wears 1..done, contact lost 1..done)``.

    Raises:
        InputError: A state or history that does not belong to this run.
    """
    resumed = loop.load(state)
    if sorted(resumed) != sorted(wheels):
        raise InputError("state_file", f"{state} (wheels {resumed})", f"a state of {list(wheels)}")
    done = {loop.iteration(w) for w in wheels}
    if len(done) != 1:
        raise InputError(
            "state_file",
            f"{state} (iterations {sorted(done)})",
            "the same iteration for every wheel",
        )
    n_done = done.pop()
    hist = history_path(state)
    try:
        with np.load(hist, allow_pickle=False) as data:
            fmt = int(data["format"])
            fp = str(data["fingerprint"])
            keys = [str(k) for k in data["plans"]]
            profiles = np.asarray(data["profiles_m"], dtype=np.float64)
            wears = np.asarray(data["wear_m"], dtype=np.float64)
            lost = [bool(b) for b in data["contact_lost"]]
    except (OSError, KeyError, ValueError, EOFError, zipfile.BadZipFile) as exc:
        raise InputError("state_file", f"{hist}", f"the history of the state file ({exc})") from exc
    if fmt != HISTORY_FORMAT:
        raise InputError("state_file", f"{hist} (format {fmt})", f"format {HISTORY_FORMAT}")
    if fp != fingerprint:
        raise InputError(
            "state_file",
            str(state),
            "a state of the same model, initial OOR and loop settings (use a new "
            "output folder or drop --resume)",
        )
    if len(keys) < n_done:
        raise InputError(
            "state_file",
            f"{hist} ({len(keys)} iterations)",
            f"a history of at least the state's {n_done} iterations",
        )
    # the history is written before the state: it may hold one more (unsaved) iteration
    for i in range(min(n_done, len(plans))):
        if keys[i] != plans[i].key():
            raise InputError(
                "state_file",
                f"{state} (iteration {i + 1}: {keys[i]})",
                f"the same parameters as this run ({plans[i].key()})",
            )
    if not np.array_equal(profiles[0], initial):
        raise InputError("state_file", str(state), "a state started from the same initial OOR")
    for j, w in enumerate(wheels):
        if not np.array_equal(loop.profile(w), profiles[n_done][j]):
            raise InputError("state_file", str(state), "a state that matches its history file")
    return (n_done, list(profiles[: n_done + 1]), list(wears[:n_done]), lost[:n_done])
