"""Registry of the dynamics models, keyed by name (``wheelset_cosleeper``, ``locomotive``, ...).

A model module calls :func:`register_model` with a builder ``build(section, source) -> model``
that validates its ``dynamics`` parameter section. Every built model is a
:class:`DynamicsModel`: it provides what :func:`polywear_ros.physics.dynamics.simulate` and
:func:`polywear_ros.physics.dynamics.frequency_response` use, its wheel ids, the numba
right-hand side and cached run entry point, the parameter vector of a run, the nominal state,
the unknowns of the static equilibrium, the state indices of the linearization and the
diagnostic layout of :mod:`polywear_ros.physics.dynamics.wheel_rail`.
"""

from __future__ import annotations

import abc
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, Self

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics.parameters import parameter_vector_head
from polywear_ros.physics.dynamics.wheel_rail import ContactSetup

__all__ = ["Curve", "DynamicsModel", "build_model", "model_names", "register_model"]


@dataclass(frozen=True)
class Curve:
    """A steady curve (curves enter the models as steady-state terms, docs/architecture.md 4.6).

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


class DynamicsModel(abc.ABC):
    """Base of every built model: what the simulation and the linearization use of it.

    Every model declares the attributes below as a dataclass field, a class attribute or a
    property (a flexible model's state size depends on its modes); they are declared here for
    the type checker only, because a value in this class would become the default of a model's
    dataclass field. The members with a default here are those of the optional features,
    declared rather than probed for: a model without flange contact, vehicle bodies, per-axle
    rail inputs or a time-varying track keeps them.

    Attributes:
        name: Model name (``dynamics.model``).
        source: Where the parameters came from (a file name or ``"<dict>"``).
        parameters: Validated parameters by dotted key (SI).
        contact: The :class:`~polywear_ros.physics.dynamics.wheel_rail.ContactSetup`.
        wheel_ids: Wheel ids in the OOR-table and diagnostic order.
        n_state: State size.
        n_diag: Diagnostic columns (:mod:`~polywear_ros.physics.dynamics.wheel_rail` layout).
        rolling_angle_index: State index of each wheel's rolling angle.
        spin_rate_index: State index of the (first) spin rate.
        n_param: Length of the parameter vector.
        rhs: The numba right-hand side (signature of :mod:`~.dynamics.integrator`), a class
            attribute (``rhs = staticmethod(rhs)`` of the model's module).
        run: The model's cached RK4 entry point (:mod:`~.dynamics.integrator`), likewise.
        flange_diag_base: First diagnostic column of the flange contacts (FLANGE_DIAG columns
            per wheel), or None for a model without flange contact.
    """

    if TYPE_CHECKING:  # read-only for the type checker: a field, class attribute or property

        @property
        def name(self) -> str: ...  # noqa: D102

        @property
        def source(self) -> str: ...  # noqa: D102

        @property
        def parameters(self) -> Mapping[str, float]: ...  # noqa: D102

        @property
        def contact(self) -> ContactSetup: ...  # noqa: D102

        @property
        def wheel_ids(self) -> tuple[str, ...]: ...  # noqa: D102

        @property
        def n_state(self) -> int: ...  # noqa: D102

        @property
        def n_diag(self) -> int: ...  # noqa: D102

        @property
        def rolling_angle_index(self) -> tuple[int, ...]: ...  # noqa: D102

        @property
        def spin_rate_index(self) -> int: ...  # noqa: D102

        @property
        def n_param(self) -> int: ...  # noqa: D102

        @property
        def rhs(self) -> Any: ...  # noqa: D102

        @property
        def run(self) -> Any: ...  # noqa: D102

    flange_diag_base: int | None = None

    @property
    @abc.abstractmethod
    def static_normal_force_n(self) -> float:
        """Nominal static wheel load (N)."""

    @property
    def spin_rate_indices(self) -> tuple[int, ...]:
        """State indices of every spin rate (one per wheelset); the single one by default."""
        return (self.spin_rate_index,)

    def parameter_vector(  # noqa: PLR0917 - positional like the numba code
        self,
        speed_mps: float,
        traction_torque_nm: float = 0.0,
        curve: Curve | None = None,
        irr_x0_m: float = 0.0,
        irr_dx_m: float = 1.0,
        start_distance_m: float = 0.0,
        *,
        accel_mps2: float = 0.0,
    ) -> npt.NDArray[np.float64]:
        """The njit parameter vector of a run: the shared head, then the model's slots.

        Args:
            speed_mps: V (m/s), > 0.
            traction_torque_nm: Torque on each axle about +y (N m); > 0 tractive.
            curve: Steady curve, or None for straight track.
            irr_x0_m: First grid position of the track table (m).
            irr_dx_m: Track table spacing (m).
            start_distance_m: Contact position along the track at t = 0 (m).
            accel_mps2: Constant acceleration of the run (m/s^2), V(t) = V + a t.

        Returns:
            Array of shape (n_param,) (head: :mod:`~polywear_ros.physics.dynamics.parameters`).

        Raises:
            InputError: A curve the model does not accept.
        """
        p = parameter_vector_head(
            self.n_param,
            self.parameters,
            self.contact,
            self.static_normal_force_n,
            speed_mps,
            traction_torque_nm,
            irr_x0_m,
            irr_dx_m,
            start_distance_m,
            accel_mps2,
        )
        self.pack_parameters(p, curve)
        return p

    @property
    @abc.abstractmethod
    def vehicle_mass_per_axle_kg(self) -> float:
        """Mass of the vehicle the model's wheelsets carry, per axle (kg).

        The mass a speed profile accelerates: the drive torque per axle is
        T = r0 M_axle a + I_axle a / r0 (docs/decisions.md D23).
        """

    @property
    @abc.abstractmethod
    def spin_inertia_kgm2(self) -> float:
        """Spin inertia of one axle about its axis, with the reflected motor inertia (kg m^2)."""

    @property
    def n_axles(self) -> int:
        """Number of wheelsets (one spin freedom each)."""
        return len(self.spin_rate_indices)

    @abc.abstractmethod
    def pack_parameters(self, p: npt.NDArray[np.float64], curve: Curve | None) -> None:
        """Fill the model's own slots (after the head) of a parameter vector in place.

        Args:
            p: The vector, head filled (speed at ``P_V``).
            curve: Steady curve, or None for straight track.

        Raises:
            InputError: A curve the model does not accept.
        """

    def rebuild_items(self) -> dict[str, Any]:
        """The model's section as dotted keys (parameters and options), for with_parameters."""
        return dict(self.parameters)

    def with_parameters(self, **changes: Any) -> Self:
        """A copy with some parameters changed (dotted keys with '.' written as '__').

        Args:
            **changes: e.g. ``primary__cz_nspm=0.0`` or ``track__kind="rigid"``.

        Returns:
            The new model (re-validated by its builder).
        """
        section = nest_parameters(self.rebuild_items(), changes=changes)
        model = build_model(self.name, section, self.source)
        assert isinstance(model, type(self))  # the builder registered under this name
        return model

    @abc.abstractmethod
    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]:
        """Static position with pure rolling (omega = V / r0), the equilibrium's start guess."""

    @abc.abstractmethod
    def equilibrium_unknowns(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """(unknowns, residuals): state indices solved for at equilibrium, derivatives set to 0."""

    @abc.abstractmethod
    def linear_state_indices(self) -> npt.NDArray[np.intp]:
        """State indices of the linearization (all but the rolling angles, and fixed DOFs)."""

    @abc.abstractmethod
    def axle_end_ids(self) -> tuple[str, ...]:
        """Axle-end (axle box) ids in diagnostic order, named after their wheel."""

    def body_point_ids(self) -> tuple[str, ...]:
        """Output points of vehicle bodies in diagnostic order (after the axle boxes); none."""
        return ()

    def rail_inputs(self) -> tuple[tuple[str, int, float], ...]:
        """Per-axle rail inputs of the linearization; none: one pair (left, right) for all.

        Returns:
            Per axle: (suffix, index of its irregularity multiplier in p, distance behind the
            reference contact in m).
        """
        return ()

    def imbalance_slots(self) -> tuple[int, int] | None:
        """Slots (imbalance U in kg m, phase in rad) of the wheelset imbalance in p; none.

        A model with a wheelset imbalance (docs/decisions.md D60) returns them: the
        linearization is then about the balanced wheelset (U = 0 there) and has the unit forces
        on the axle, ``imbalance_vertical`` and ``imbalance_longitudinal`` (N), as inputs.
        """
        return None

    def linearization_vector(self, p: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The parameter vector of the linearization; the run's own by default.

        Args:
            p: The run's vector.

        Returns:
            The vector to linearize at (e.g. the mean track without sleeper passing).
        """
        return p


Builder = Callable[[Mapping[str, Any], str], DynamicsModel]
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


def build_model(name: Any, section: Mapping[str, Any], source: str) -> DynamicsModel:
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
