"""Registry of the dynamics models, keyed by name (``wheelset_cosleeper``; later ``locomotive``).

A model module calls :func:`register_model` with a builder ``build(section, source) -> model``
that validates its ``dynamics`` parameter section. A built model provides what
:func:`polywear_ros.physics.dynamics.simulate` and
:func:`polywear_ros.physics.dynamics.frequency_response`
use (see :class:`DynamicsModel`): its wheel ids, the numba right-hand side, the parameter
vector of a run, the nominal state, the unknowns of the static equilibrium, the state indices
of the linearization and the diagnostic layout of :mod:`polywear_ros.physics.dynamics.wheel_rail`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError

__all__ = ["Curve", "DynamicsModel", "build_model", "model_names", "register_model"]


@dataclass(frozen=True)
class Curve:
    """A steady curve (curves enter the models as steady-state terms, DESIGN.md 6).

    Attributes:
        radius_m: Curve radius (m), > 0 for a left-hand curve, < 0 for a right-hand one.
        cant_m: Cant (superelevation of the outer rail, m), >= 0 towards the curve centre.
    """

    radius_m: float
    cant_m: float = 0.0

    def __post_init__(self) -> None:
        if not math.isfinite(self.radius_m) or self.radius_m == 0.0:
            raise InputError("curve.radius_m", self.radius_m, "a finite non-zero radius (m)")
        if not math.isfinite(self.cant_m) or self.cant_m < 0.0:
            raise InputError("curve.cant_m", self.cant_m, "a finite cant >= 0 (m)")


class DynamicsModel(Protocol):
    """What the generic simulation and linearization need from a built model."""

    name: str
    wheel_ids: tuple[str, ...]
    n_state: int
    n_diag: int
    rolling_angle_index: tuple[int, ...]
    spin_rate_index: int

    @property
    def rhs(self) -> Any:
        """The numba right-hand side."""

    @property
    def contact(self) -> Any:
        """The ContactSetup (Kalker coefficients, material)."""

    @property
    def static_normal_force_n(self) -> float:
        """Nominal static wheel load (N)."""

    def parameter_vector(  # noqa: D102, PLR0917
        self,
        speed_mps: float,
        traction_torque_nm: float = 0.0,
        curve: Curve | None = None,
        irr_x0_m: float = 0.0,
        irr_dx_m: float = 1.0,
        start_distance_m: float = 0.0,
    ) -> npt.NDArray[np.float64]: ...

    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]: ...  # noqa: D102

    def equilibrium_unknowns(  # noqa: D102
        self,
    ) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]: ...

    def linear_state_indices(self) -> npt.NDArray[np.intp]: ...  # noqa: D102

    def axle_end_ids(self) -> tuple[str, ...]: ...  # noqa: D102


Builder = Callable[[Mapping[str, Any], str], Any]
_BUILDERS: dict[str, Builder] = {}


def nest_parameters(
    flat: Mapping[str, Any],
    tree: dict[str, Any] | None = None,
    changes: Mapping[str, Any] | None = None,
) -> dict[str, Any]:
    """Turn dotted parameter names (``"wheelset.mass_kg"``) back into a nested section.

    Used by the models' ``with_parameters`` to rebuild a model from its flat parameters.

    Args:
        flat: Dotted name -> value.
        tree: A section to add to (e.g. pre-filled options), or None for a new one.
        changes: Overrides applied first, named with ``__`` for ``.`` (keyword-friendly:
            ``wheelset__mass_kg``).

    Returns:
        The nested mapping (``tree`` itself when given).
    """
    tree = {} if tree is None else tree
    merged = dict(flat)
    for key, value in (changes or {}).items():
        merged[key.replace("__", ".")] = value
    for key, value in merged.items():
        node = tree
        *parents, leaf = key.split(".")
        for part in parents:
            node = node.setdefault(part, {})
        node[leaf] = value
    return tree


def register_model(name: str, builder: Builder) -> None:
    """Register a model builder under a name (a model module calls this on import).

    Args:
        name: Model name as written in config (``dynamics.model``).
        builder: ``build(section, source) -> model``.
    """
    _BUILDERS[name] = builder


def model_names() -> tuple[str, ...]:
    """Names of the registered models."""
    return tuple(sorted(_BUILDERS))


def build_model(name: Any, section: Mapping[str, Any], source: str) -> Any:
    """Build a registered model from its parameter section.

    Args:
        name: The model name.
        section: The ``dynamics`` section.
        source: File name for error messages.

    Returns:
        The built model.

    Raises:
        InputError: Unknown model name.
    """
    if not isinstance(name, str) or name not in _BUILDERS:
        raise InputError("model", name, f"one of {', '.join(model_names())}")
    return _BUILDERS[name](section, source)
