"""Sensitivity of the monitor's inversion to the model parameters (issue 12 item 2, D39).

The monitor divides the axle-box acceleration at order O by the model's FRF H_model(f_O)
(f_O = V O / (2 pi r), Eq. 5-4). If the vehicle and track really have the FRF H_true, a wheel
of run-out r reads r |H_true(f_O)| / |H_model(f_O)|. This study changes one parameter p of the
model by a factor (1 + delta) at a time and reports

    e(p, delta, V, O) = 20 log10 |H(p (1 + delta), V, f_O)| / |H(p, V, f_O)|   (dB)

for the wheel's own axle box per OOR of that wheel alone
(``frequency_response(model, V, f, "oor_<wheel>", ["axlebox_acceleration"])``): the error in
dB of an order's level read with the nominal model on a vehicle whose parameter is off by
delta (e = 1.9 dB is +25 % run-out). Its maximum over the orders and speeds ranks the
parameters; the ones to identify are those over a threshold (D39).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics.registry import DynamicsModel

__all__ = [
    "SENSITIVITY_PARAMETERS",
    "FrfSensitivity",
    "frf_sensitivity",
    "plot_frf_sensitivity",
]

FloatArray = npt.NDArray[np.float64]

#: Candidate parameters (dotted keys of config/locomotive.yaml) and what they are.
SENSITIVITY_PARAMETERS: tuple[tuple[str, str], ...] = (
    ("track.kz_npm", "track vertical stiffness"),
    ("track.cz_nspm", "track vertical damping"),
    ("sleeper.mass_kg", "track (sleeper) mass"),
    ("wheelset.mass_kg", "wheelset (unsprung) mass"),
    ("motor.mass_kg", "axle-hung motor mass"),
    ("primary.kz_npm", "primary vertical stiffness"),
    ("primary.cz_nspm", "primary vertical damping"),
    ("contact.youngs_modulus_pa", "contact stiffness (E)"),
)


_KEYS = tuple(key for key, _ in SENSITIVITY_PARAMETERS)


@dataclass(frozen=True)
class FrfSensitivity:
    """Result of :func:`frf_sensitivity`.

    Attributes:
        parameters: Dotted parameter keys, shape (n_p,).
        relative_changes: The deltas, shape (n_d,).
        speeds_mps: Speeds, m/s, shape (n_v,).
        orders: OOR orders, shape (n_o,).
        error_db: e(p, delta, V, O) in dB, shape (n_p, n_d, n_v, n_o).
    """

    parameters: tuple[str, ...]
    relative_changes: FloatArray
    speeds_mps: FloatArray
    orders: FloatArray
    error_db: FloatArray

    def max_abs_db(self) -> FloatArray:
        """Largest |e| over deltas, speeds and orders, per parameter (dB)."""
        return np.asarray(np.max(np.abs(self.error_db), axis=(1, 2, 3)), dtype=np.float64)

    def max_runout_error(self) -> FloatArray:
        """Largest relative run-out error |10^(e/20) - 1| per parameter (over all cases)."""
        return np.asarray(
            np.max(np.abs(10.0 ** (self.error_db / 20.0) - 1.0), axis=(1, 2, 3)), dtype=np.float64
        )


def _get(model: DynamicsModel, key: str) -> float:
    items = model.rebuild_items()
    if key not in items:
        raise InputError("parameters", key, "dotted keys of the model (e.g. track.kz_npm)")
    return float(items[key])


def frf_sensitivity(
    model: DynamicsModel,
    *,
    parameters: Sequence[str] = _KEYS,
    relative_changes: Sequence[float] = (-0.3, 0.3),
    speeds_mps: Sequence[float] = (50 / 3.6, 70 / 3.6, 90 / 3.6, 120 / 3.6),
    orders: Sequence[float] = tuple(range(8, 31)),
    wheel_id: str = "1L",
) -> FrfSensitivity:
    """Level error of the inversion per parameter change (module docstring).

    Args:
        model: The nominal model (:func:`polywear_ros.physics.dynamics.load_model`).
        parameters: Dotted keys to change one at a time.
        relative_changes: The deltas (e.g. -0.3, +0.3).
        speeds_mps: Speeds, m/s.
        orders: OOR orders.
        wheel_id: The wheel whose own axle-box FRF is studied.

    Returns:
        The errors in dB.

    Raises:
        InputError: An unknown parameter or wheel, or a delta <= -1.
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415 - numba

    if wheel_id not in model.wheel_ids:
        raise InputError(
            "wheel_id", wheel_id, "a wheel of the model: " + ", ".join(model.wheel_ids)
        )
    deltas = np.asarray(relative_changes, dtype=np.float64)
    if np.any(deltas <= -1.0):
        raise InputError("relative_changes", list(relative_changes), "changes > -1")
    v = np.asarray(speeds_mps, dtype=np.float64)
    o = np.asarray(orders, dtype=np.float64)
    radius = _get(model, "wheelset.radius_m")
    row = model.axle_end_ids().index(wheel_id)

    def h(m: DynamicsModel) -> FloatArray:
        out = np.empty((v.size, o.size))
        for i, speed in enumerate(v):
            f = o * speed / (2.0 * math.pi * radius)
            resp = frequency_response(m, speed, f, f"oor_{wheel_id}", ["axlebox_acceleration"])
            out[i] = np.abs(resp["axlebox_acceleration"][row])
        return out

    nominal = h(model)
    err = np.empty((len(parameters), deltas.size, v.size, o.size))
    for ip, key in enumerate(parameters):
        base = _get(model, key)
        for idl, d in enumerate(deltas):
            changed = model.with_parameters(**{key.replace(".", "__"): base * (1.0 + d)})
            err[ip, idl] = 20.0 * np.log10(h(changed) / nominal)
    return FrfSensitivity(tuple(parameters), deltas, v, o, err)


def plot_frf_sensitivity(result: FrfSensitivity, path: str | Path) -> Path:
    """Figure: per parameter, e(O) at each speed for each delta; a bar chart of max |e|.

    Args:
        result: From :func:`frf_sensitivity`.
        path: PNG to write.

    Returns:
        The path.
    """
    import matplotlib  # noqa: PLC0415 - optional, only for figures

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    n_p = len(result.parameters)
    ncol = 3
    nrow = math.ceil((n_p + 1) / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.2 * ncol, 3.0 * nrow), squeeze=False)
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for ip, key in enumerate(result.parameters):
        ax = axes.flat[ip]
        for iv, speed in enumerate(result.speeds_mps):
            for idl, d in enumerate(result.relative_changes):
                ax.plot(
                    result.orders,
                    result.error_db[ip, idl, iv],
                    color=colours[iv % len(colours)],
                    ls="-" if d > 0 else "--",
                    label=f"{speed * 3.6:.0f} km/h {d:+.0%}" if ip == 0 else None,
                )
        ax.axhline(0.0, color="k", lw=0.5)
        ax.set_title(key, fontsize=9)
        ax.set_xlabel("order")
        ax.set_ylabel("level error, dB")
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=6, ncol=2)
    ax = axes.flat[n_p]
    ax.barh(range(n_p), result.max_abs_db())
    ax.set_yticks(
        range(n_p),
        [k.split(".")[0] + "." + k.split(".")[1][:6] for k in result.parameters],
        fontsize=7,
    )
    ax.set_xlabel("max |error|, dB")
    ax.grid(alpha=0.3)
    for extra in list(axes.flat)[n_p + 1 :]:
        extra.set_visible(False)
    fig.suptitle(
        "FRF level error at the OOR orders for "
        + ", ".join(f"{d:+.0%}" for d in result.relative_changes)
        + " of one parameter (nominal model inverts)",
        fontsize=10,
    )
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out
