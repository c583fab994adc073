"""Parameters shared by the dynamics models: validation of a section and the vector's head.

Every model validates its ``dynamics`` section with :func:`validate_parameters` against its
table of :class:`ParameterSpec` (the models compose their tables from shared ones: the contact
specs here, the rigid wheelset's in
:mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`), and every model's njit
parameter vector starts with the same head of run and wheel-rail contact slots (``P_V`` ..
``P_ACCEL``), filled by :func:`parameter_vector_head` and read in the right-hand sides by
:func:`contact_forces`, so that the Hertz/Kalker constants are packed and unpacked in one place.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError
from polywear_ros.physics.dynamics.wheel_rail import ContactSetup, contact_setup, wheel_contact

__all__ = [
    "CONTACT_SPECS",
    "GRAVITY_SPECS",
    "N_HEAD",
    "P_ACCEL",
    "P_AD",
    "P_B0",
    "P_BD",
    "P_C11",
    "P_C22",
    "P_C23",
    "P_CH",
    "P_DELTA0",
    "P_G",
    "P_GAMMA",
    "P_IRR_DX",
    "P_IRR_X0",
    "P_MU",
    "P_N0",
    "P_R0",
    "P_TORQUE",
    "P_V",
    "P_X0",
    "OptionSpec",
    "ParameterSpec",
    "contact_forces",
    "contact_from_parameters",
    "flatten_parameters",
    "parameter_vector_head",
    "run_position",
    "run_speed",
    "validate_parameters",
]

# Head of every model's parameter vector: the run (speed, torque, track table grid, start
# position, acceleration) and the wheel-rail contact (radius, half spacing, static load and
# penetration, the Hertz/Kalker constants of ContactSetup, friction, conicity). Model slots
# follow from N_HEAD.
(
    P_V,
    P_R0,
    P_B0,
    P_N0,
    P_DELTA0,
    P_CH,
    P_AD,
    P_BD,
    P_C11,
    P_C22,
    P_C23,
    P_G,
    P_MU,
    P_GAMMA,
    P_TORQUE,
    P_IRR_X0,
    P_IRR_DX,
    P_X0,
    P_ACCEL,
) = range(19)
N_HEAD = 19
"""Length of the shared head. A run's speed is V(t) = p[P_V] + p[P_ACCEL] t and its contact
position x(t) = p[P_X0] + p[P_V] t + p[P_ACCEL] t^2 / 2 (constant acceleration over one
``run`` call, t from the call's start; docs/decisions.md D23)."""


@dataclass(frozen=True)
class ParameterSpec:
    """What one numeric model parameter accepts (every value must be a finite number).

    Attributes:
        unit: Unit or meaning, for the messages (``"N/m"``).
        low: Lower bound.
        inclusive: Whether the lower bound itself is accepted.
        below: Exclusive upper bound, or None.
        nonzero: Zero is rejected (a signed radius).
        integer: Only an int is accepted (the value is still kept as a float).
        infinite: +inf is accepted as well (a damper knee velocity: a linear damper).
        default: Value of an optional parameter when it is not given, or None (required).
    """

    unit: str
    low: float = 0.0
    inclusive: bool = True
    below: float | None = None
    nonzero: bool = False
    integer: bool = False
    infinite: bool = False
    default: float | None = None

    def accepts(self, raw: int | float) -> bool:
        """Whether a number (not a bool) is in range."""
        v = float(raw)
        finite = math.isfinite(v) or (self.infinite and v == math.inf)
        ok = finite and (v >= self.low if self.inclusive else v > self.low)
        if self.below is not None:
            ok = ok and v < self.below
        if self.nonzero:
            ok = ok and v != 0.0
        return ok and (isinstance(raw, int) or not self.integer)

    def expected(self) -> str:
        """The message of an out-of-range value."""
        rel = ">=" if self.inclusive else ">"
        what = "an integer" if self.integer else "a finite number"
        return f"{what} {rel} {self.low:g} ({self.unit})"


@dataclass(frozen=True)
class OptionSpec:
    """A non-numeric model option: its default and the values it accepts.

    Attributes:
        default: Value when the option is not given; a given value must have its type.
        choices: Accepted values.
        expected: The message of a rejected value (``"true/false"``).
    """

    default: Any
    choices: tuple[Any, ...]
    expected: str


GRAVITY_SPECS: dict[str, ParameterSpec] = {"gravity_mps2": ParameterSpec("m/s^2")}
CONTACT_SPECS: dict[str, ParameterSpec] = {
    "contact.youngs_modulus_pa": ParameterSpec("Pa", inclusive=False),
    "contact.poisson_ratio": ParameterSpec("-", below=0.5),
    "contact.rail_crown_radius_m": ParameterSpec("m", inclusive=False),
    "contact.wheel_transverse_radius_m": ParameterSpec(
        "m", -math.inf, inclusive=False, nonzero=True
    ),
    "contact.conicity": ParameterSpec("-"),
    "contact.friction": ParameterSpec("-"),
}
"""The wheel-rail contact parameters of every model (:func:`contact_from_parameters`)."""


def flatten_parameters(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """Nested section -> dotted names (``{"wheelset": {"mass_kg": 1}}`` -> ``wheelset.mass_kg``).

    Args:
        tree: The nested (or already dotted) mapping.
        prefix: Prefix of the names (used by the recursion).

    Returns:
        Dotted name -> leaf value.
    """
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(flatten_parameters(value, name + "."))
        else:
            out[name] = value
    return out


def validate_parameters(
    section: Mapping[str, Any],
    source: str,
    model: str,
    specs: Mapping[str, ParameterSpec],
    options: Mapping[str, OptionSpec] | None = None,
) -> tuple[dict[str, float], dict[str, Any]]:
    """Check a model's ``dynamics`` section: every spec'd number, the options, nothing else.

    Args:
        section: The section (nested or dotted keys; a ``model`` key is ignored).
        source: File name for the messages.
        model: Model name for the message of an unknown parameter.
        specs: Dotted key -> :class:`ParameterSpec`, checked in this order; each is required
            unless its spec has a default (then a missing key takes it).
        options: Dotted key -> :class:`OptionSpec`, each optional.

    Returns:
        (values, options): the numbers as floats by dotted key (in ``specs`` order) and every
        option's value (given or default).

    Raises:
        ConfigError: A missing, non-numeric or out-of-range number, a rejected option, or an
            unknown key (the first in sorted order).
    """
    flat = flatten_parameters(section)
    flat.pop("model", None)
    values: dict[str, float] = {}
    for key, spec in specs.items():
        param = f"dynamics.{key}"
        if key not in flat and spec.default is not None:
            values[key] = float(spec.default)
            continue
        if key not in flat:
            raise ConfigError(
                source, param, None, f"a number ({spec.unit}); the parameter is missing"
            )
        raw = flat.pop(key)
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise ConfigError(source, param, raw, f"a number ({spec.unit})")
        if not spec.accepts(raw):
            raise ConfigError(source, param, raw, spec.expected())
        values[key] = float(raw)
    chosen: dict[str, Any] = {}
    for key, option in (options or {}).items():
        value = flat.pop(key, option.default)
        if not (isinstance(value, type(option.default)) and value in option.choices):
            raise ConfigError(source, f"dynamics.{key}", value, option.expected)
        chosen[key] = value
    if flat:
        key = sorted(flat)[0]
        raise ConfigError(
            source, f"dynamics.{key}", flat[key], f"no such parameter of the {model} model"
        )
    return values, chosen


def contact_from_parameters(values: Mapping[str, float]) -> ContactSetup:
    """The Hertz/Kalker constants from validated parameters (``wheelset.radius_m``, contact.*).

    Args:
        values: Validated parameters by dotted key.

    Returns:
        :func:`polywear_ros.physics.dynamics.wheel_rail.contact_setup` of them.
    """
    return contact_setup(
        values["wheelset.radius_m"],
        values["contact.rail_crown_radius_m"],
        values["contact.wheel_transverse_radius_m"],
        values["contact.youngs_modulus_pa"],
        values["contact.poisson_ratio"],
    )


def parameter_vector_head(  # noqa: PLR0917 - the slots in layout order
    n_param: int,
    values: Mapping[str, float],
    contact: ContactSetup,
    static_normal_force_n: float,
    speed_mps: float,
    traction_torque_nm: float,
    irr_x0_m: float,
    irr_dx_m: float,
    start_distance_m: float,
    accel_mps2: float = 0.0,
) -> npt.NDArray[np.float64]:
    """A model's parameter vector with its head filled (the model's own slots zero).

    Args:
        n_param: Length of the model's vector (>= N_HEAD).
        values: Validated parameters (``wheelset.radius_m``,
            ``wheelset.contact_half_spacing_m``, ``contact.friction``, ``contact.conicity``).
        contact: The model's Hertz/Kalker constants.
        static_normal_force_n: N0 of every wheel (N); the static penetration
            delta_0 = (N0 / C_H)^(2/3) is packed with it.
        speed_mps: V (m/s).
        traction_torque_nm: Traction torque per axle (N m).
        irr_x0_m: First grid position of the track table (m).
        irr_dx_m: Track table spacing (m).
        start_distance_m: Contact position along the track at t = 0 (m).
        accel_mps2: Constant acceleration a of the run (m/s^2): V(t) = V + a t (0: constant
            speed).

    Returns:
        Array of shape (n_param,).
    """
    p = np.zeros(n_param)
    p[P_V] = speed_mps
    p[P_R0] = values["wheelset.radius_m"]
    p[P_B0] = values["wheelset.contact_half_spacing_m"]
    p[P_N0] = static_normal_force_n
    p[P_DELTA0] = contact.static_penetration(static_normal_force_n)
    p[P_CH] = contact.hertz_constant
    p[P_AD] = contact.a_per_sqrt_delta
    p[P_BD] = contact.b_per_sqrt_delta
    p[P_C11] = contact.c11
    p[P_C22] = contact.c22
    p[P_C23] = contact.c23
    p[P_G] = contact.shear_modulus_pa
    p[P_MU] = values["contact.friction"]
    p[P_GAMMA] = values["contact.conicity"]
    p[P_TORQUE] = traction_torque_nm
    p[P_IRR_X0] = irr_x0_m
    p[P_IRR_DX] = irr_dx_m
    p[P_X0] = start_distance_m
    p[P_ACCEL] = accel_mps2
    return p


@numba.njit(cache=True, inline="always")
def contact_forces(
    p: npt.NDArray[np.float64], delta: float, xi_x: float, xi_y: float, spin: float
) -> tuple[float, float, float, float, float]:
    """:func:`~polywear_ros.physics.dynamics.wheel_rail.wheel_contact` with the head's constants.

    Args:
        p: A model's parameter vector.
        delta: Penetration (m).
        xi_x: Longitudinal creepage (-).
        xi_y: Lateral creepage (-).
        spin: Spin creepage (1/m).

    Returns:
        (N, a, b, Fx, Fy) in N, m, m, N, N.
    """
    return wheel_contact(
        delta,
        xi_x,
        xi_y,
        spin,
        p[P_CH],
        p[P_AD],
        p[P_BD],
        p[P_MU],
        p[P_G],
        p[P_C11],
        p[P_C22],
        p[P_C23],
    )


@numba.njit(cache=True, inline="always")
def run_speed(p: npt.NDArray[np.float64], t: float) -> float:
    """Speed of the run at time t of a ``run`` call, V(t) = V + a t (m/s; numba, inlined).

    Args:
        p: A model's parameter vector (``P_V``, ``P_ACCEL``).
        t: Time from the start of the ``run`` call (s).

    Returns:
        V(t) (m/s); exactly p[P_V] when the acceleration is 0.
    """
    return p[P_V] + p[P_ACCEL] * t


@numba.njit(cache=True, inline="always")
def run_position(p: npt.NDArray[np.float64], t: float) -> float:
    """Contact position of the run at time t, x(t) = x0 + V t + a t^2 / 2 (m; numba, inlined).

    Args:
        p: A model's parameter vector (``P_X0``, ``P_V``, ``P_ACCEL``).
        t: Time from the start of the ``run`` call (s).

    Returns:
        x(t) (m); exactly p[P_X0] + p[P_V] t when the acceleration is 0.
    """
    return p[P_X0] + p[P_V] * t + 0.5 * p[P_ACCEL] * t * t
