"""Compile (or load from numba's cache) the monitoring kernels before the first block.

A monitor node that meets its first block with cold kernels compiles them there: 30-150 s
on this 2-core machine after an install or a source change, during which the blocks queue,
the replay lags and every wheel can go STALE. :func:`warm_up_kernels` asks numba for each
block-path kernel at the exact signature the pipeline calls it with, so that the cost falls
before the node reports ready. ``Dispatcher.compile`` first looks in the on-disk cache
(``cache=True``), so with a warm cache this takes milliseconds.

Why signatures and not a run on synthetic data: a run would need a whole window (16
revolutions of every channel), and a degenerate tiny input to a numba kernel is not
bounds-checked. The signatures are those the pipeline's call sites produce (C-contiguous
float64 / int64 arrays, Python floats and ints); test/test_monitoring_warmup.py runs the
pipeline after the warm-up and fails if any kernel needed another signature.
"""

from __future__ import annotations

from typing import Any

from numba import types

__all__ = ["BLOCK_PATH_SIGNATURES", "warm_up_kernels"]

_F1 = types.float64[::1]
_F2 = types.float64[:, ::1]
_I1 = types.int64[::1]
_F = types.float64
_I = types.int64

#: (module, kernel name) -> the argument types of the pipeline's call
BLOCK_PATH_SIGNATURES: dict[tuple[str, str], tuple[Any, ...]] = {
    ("estimate", "_sosfiltfilt_kernel"): (_F2, _F2, _F2, _I),
    ("faults", "_peer_ratio_kernel"): (_F2,),
    ("faults", "_block_statistics"): (_F2, _F, _I, _F),
    ("rotation", "_cubic_angle"): (_F1, _F, _F, _F, _F),
    ("rotation", "_track_kernel"): (_F2, _F1, _F, _F, _I1, _F1, _F),
    ("rotation", "_comb_peak"): (_F1, _F1, _I, _I, _F1, _F),
    ("rotation", "_pairwise_sum"): (_F1,),
}


def warm_up_kernels() -> int:
    """Compile or load every block-path kernel of :data:`BLOCK_PATH_SIGNATURES`.

    Returns:
        The number of kernels made ready.
    """
    from polywear_ros.programs.monitoring import (  # noqa: PLC0415 - numba, on demand
        estimate,
        faults,
        rotation,
    )

    modules = {"estimate": estimate, "faults": faults, "rotation": rotation}
    for (module, name), signature in BLOCK_PATH_SIGNATURES.items():
        getattr(modules[module], name).compile(signature)
    return len(BLOCK_PATH_SIGNATURES)
