"""Wear depth of a block of contact samples of one wheel, the samples checked first (no ROS).

A block is what a dynamics run gives per wheel over a stretch of time: per sample the normal
force, the three creepages, the contact semi-axes and, optionally, Kalker's coefficients, at one
rolling speed. :func:`check_contact_block` turns the raw arrays into a :class:`ContactBlock` or
refuses them naming the array and the first bad sample (:class:`BadBlockError`);
:func:`block_wear_depth` gives one wear depth per sample with the library's validated
functions:

- local method: :func:`polywear_ros.physics.wear.local.local_wear_depth_batch` (FASTSIM and the
  local wear model fused in one parallel kernel over the block);
- global method: the block's creep forces from
  :func:`polywear_ros.physics.contact.fastsim.solve_batch`, then
  :func:`polywear_ros.physics.wear.global_.global_wear_depth` for every loaded sample.

Kalker's C11, C22, C23 are the block's own when it has them, else those of the Poisson ratio
(:func:`polywear_ros.physics.contact.kalker.creepage_coefficients`) where the wheel is loaded.
A sample with N = 0 (wheel lifted) has zero wear.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import PolywearError
from polywear_ros.core.validation import choice
from polywear_ros.physics.contact.fastsim import solve_batch
from polywear_ros.physics.contact.kalker import creepage_coefficients
from polywear_ros.physics.wear.global_ import global_wear_depth
from polywear_ros.physics.wear.local import local_wear_depth_batch
from polywear_ros.physics.wear.models import METHODS, check_model
from polywear_ros.physics.wear.parameters import (
    DEFAULT_DENSITY_KGPM3,
    DEFAULT_HARDNESS_PA,
    WearParameters,
)

__all__ = [
    "KALKER_FIELDS",
    "SAMPLE_FIELDS",
    "BadBlockError",
    "BlockWearOptions",
    "ContactBlock",
    "block_kalker_coefficients",
    "block_wear_depth",
    "check_contact_block",
]

FloatArray = npt.NDArray[np.float64]

#: The per-sample arrays of a block, by name (the fields of ``polywear_msgs/ContactState``).
SAMPLE_FIELDS = (
    "rolling_angle_rad",
    "normal_force_n",
    "creepage_longitudinal",
    "creepage_lateral",
    "spin_1pm",
    "semi_axis_a_m",
    "semi_axis_b_m",
    "kalker_c11",
    "kalker_c22",
    "kalker_c23",
)
#: Kalker's coefficients of a block: all three of the block's length, or all three empty.
KALKER_FIELDS = ("kalker_c11", "kalker_c22", "kalker_c23")
#: Arrays that must be > 0 where the normal force is > 0.
_POSITIVE_UNDER_LOAD = ("semi_axis_a_m", "semi_axis_b_m", *KALKER_FIELDS)


class BadBlockError(PolywearError):
    """A block of contact samples that cannot be processed.

    Args:
        field: The offending array (one of :data:`SAMPLE_FIELDS`) or ``speed_mps``.
        index: The first bad sample (None for the speed).
        reason: What is wrong, in words.
    """

    def __init__(self, field: str, index: int | None, reason: str) -> None:
        self.field = field
        self.index = index
        self.reason = reason
        where = f"{field}[{index}]" if index is not None else field
        super().__init__(f"{where}: {reason}")


@dataclass(frozen=True)
class ContactBlock:
    """The checked arrays of one block of contact samples, all of one length n.

    Attributes:
        speed_mps: Rolling speed V, m/s (> 0 when a sample is loaded).
        rolling_angle_rad: Rolling angle of the wheel per sample, rad.
        normal_force_n: Normal force N, N, >= 0 (0: wheel lifted).
        creepage_longitudinal: Longitudinal creepage xi_x, -.
        creepage_lateral: Lateral creepage xi_y, -.
        spin_1pm: Spin creepage phi, 1/m.
        semi_axis_a_m: Contact semi-axis a along the rolling direction, m (> 0 under load).
        semi_axis_b_m: Lateral contact semi-axis b, m (> 0 under load).
        kalker: Kalker's C11, C22, C23 per sample, - (> 0 under load), or None (not given).
    """

    speed_mps: float
    rolling_angle_rad: FloatArray
    normal_force_n: FloatArray
    creepage_longitudinal: FloatArray
    creepage_lateral: FloatArray
    spin_1pm: FloatArray
    semi_axis_a_m: FloatArray
    semi_axis_b_m: FloatArray
    kalker: tuple[FloatArray, FloatArray, FloatArray] | None = None

    @property
    def size(self) -> int:
        """Number of samples n."""
        return int(self.rolling_angle_rad.shape[0])


def _first(mask: npt.NDArray[np.bool_]) -> int | None:
    return int(np.argmax(mask)) if mask.any() else None


def check_contact_block(speed_mps: float, arrays: Mapping[str, npt.ArrayLike]) -> ContactBlock:
    """Check the raw arrays of a block and refuse what the wear computation cannot take.

    Args:
        speed_mps: Rolling speed V, m/s.
        arrays: Every name of :data:`SAMPLE_FIELDS` -> its samples in the units of
            :class:`ContactBlock`; the three ``kalker_c*`` may all be empty.

    Returns:
        The checked block (float64 arrays).

    Raises:
        BadBlockError: Naming the array and the first bad sample: arrays of different lengths,
            NaN/inf, a negative normal force, a semi-axis or Kalker coefficient <= 0 or a speed
            <= 0 under load (the earliest bad sample of the block where several are bad).
    """
    values = {
        name: np.asarray(arrays[name], dtype=np.float64).reshape(-1) for name in SAMPLE_FIELDS
    }
    n = values["rolling_angle_rad"].shape[0]
    no_kalker = all(values[k].shape[0] == 0 for k in KALKER_FIELDS)
    for name in SAMPLE_FIELDS:
        size = values[name].shape[0]
        if size != n and not (no_kalker and name in KALKER_FIELDS):
            raise BadBlockError(name, min(size, n), f"{size} samples, rolling_angle_rad has {n}")
    bad: list[tuple[int, str]] = []
    for name in SAMPLE_FIELDS:
        k = _first(~np.isfinite(values[name]))
        if k is not None:
            bad.append((k, name))
    if bad:
        k, name = min(bad, key=lambda item: item[0])
        raise BadBlockError(name, k, f"{values[name][k]!r} is not a finite number")
    speed = float(speed_mps)
    if not np.isfinite(speed):
        raise BadBlockError("speed_mps", None, f"{speed!r} is not a finite number")
    force = values["normal_force_n"]
    k = _first(force < 0.0)
    if k is not None:
        raise BadBlockError("normal_force_n", k, f"{force[k]!r} N is negative (expected >= 0 N)")
    loaded = force > 0.0
    if loaded.any() and speed <= 0.0:
        raise BadBlockError("speed_mps", None, f"{speed!r} m/s (expected > 0 under load)")
    bad = []
    for name in _POSITIVE_UNDER_LOAD:
        if values[name].shape[0] == 0:
            continue
        k = _first(loaded & (values[name] <= 0.0))
        if k is not None:
            bad.append((k, name))
    if bad:
        k, name = min(bad, key=lambda item: item[0])
        raise BadBlockError(name, k, f"{values[name][k]!r} (expected > 0 where normal_force_n > 0)")
    contiguous = {name: np.ascontiguousarray(values[name]) for name in SAMPLE_FIELDS}
    return ContactBlock(
        speed_mps=speed,
        rolling_angle_rad=contiguous["rolling_angle_rad"],
        normal_force_n=contiguous["normal_force_n"],
        creepage_longitudinal=contiguous["creepage_longitudinal"],
        creepage_lateral=contiguous["creepage_lateral"],
        spin_1pm=contiguous["spin_1pm"],
        semi_axis_a_m=contiguous["semi_axis_a_m"],
        semi_axis_b_m=contiguous["semi_axis_b_m"],
        kalker=None
        if no_kalker
        else (contiguous["kalker_c11"], contiguous["kalker_c22"], contiguous["kalker_c23"]),
    )


@dataclass(frozen=True)
class BlockWearOptions:
    """The wear model and the contact and material constants of :func:`block_wear_depth`.

    Attributes:
        model: ``"brr"`` (global only), ``"kth"`` (local only), ``"usfd"`` or ``"zobory"``.
        method: ``"global"`` (H = K* T gamma, Eq. 4-1) or ``"local"`` (h = K# tau xi, Eq. 4-2).
        friction: Friction coefficient mu, -, > 0.
        shear_modulus_pa: Combined shear modulus G, Pa, > 0.
        poisson_ratio: Poisson ratio nu, - (Kalker's coefficients of blocks without them).
        density_kgpm3: Wheel material density, kg/m^3, > 0.
        hardness_pa: Material hardness, Pa, > 0 (KTH).
        nx: FASTSIM elements along x per strip, >= 1.
        ny: FASTSIM strips across the patch, >= 1.
        bound: ``"parabolic"`` or ``"elliptic"`` traction bound.
        local_method: Local wear index, 1 (Eq. 4-36) or 2 (Eq. 4-37).
        handling: ``"average"`` or ``"maximum"`` (local method).
        element_length: ``"strip"`` or ``"nominal"`` (local method).
        parameters: The wear models' constants.
        regimes: Apply the regimes of Table 4-1 (False: the mild coefficient).

    Raises:
        InputError: A model/method pair the seed does not define (BRR local, KTH global).
    """

    model: str
    method: str
    friction: float
    shear_modulus_pa: float
    poisson_ratio: float
    density_kgpm3: float = DEFAULT_DENSITY_KGPM3
    hardness_pa: float = DEFAULT_HARDNESS_PA
    nx: int = 50
    ny: int = 50
    bound: str = "parabolic"
    local_method: int = 1
    handling: str = "average"
    element_length: str = "strip"
    parameters: WearParameters = field(default_factory=WearParameters)
    regimes: bool = True

    def __post_init__(self) -> None:
        method = choice("method", self.method, METHODS)
        object.__setattr__(self, "model", check_model(self.model, method))
        object.__setattr__(self, "method", method)

    @property
    def label(self) -> str:
        """``model/method``, e.g. ``kth/local``."""
        return f"{self.model}/{self.method}"


def block_kalker_coefficients(
    block: ContactBlock, poisson_ratio: float
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """Kalker's C11, C22, C23 of a block: its own, else those of the Poisson ratio where loaded.

    Args:
        block: The checked block.
        poisson_ratio: Poisson ratio nu, -, in [0, 0.5].

    Returns:
        Three arrays of the block's length, - (1 where the wheel is lifted).

    Raises:
        InputError: A Poisson ratio outside [0, 0.5].
    """
    if block.kalker is not None:
        return block.kalker
    coeffs = (np.ones(block.size), np.ones(block.size), np.ones(block.size))
    loaded = block.normal_force_n > 0.0
    if loaded.any():
        values = creepage_coefficients(
            block.semi_axis_a_m[loaded], block.semi_axis_b_m[loaded], poisson_ratio
        )
        for target, value in zip(coeffs, values, strict=True):
            target[loaded] = value
    return coeffs


def block_wear_depth(block: ContactBlock, options: BlockWearOptions) -> FloatArray:
    """Wear depth of every sample of a checked block (see the module docstring).

    Args:
        block: The checked block.
        options: The wear model and constants.

    Returns:
        Wear depth per sample, m, shape (n,), >= 0 (0 where the wheel is lifted).

    Raises:
        InputError: The library refused an option or a value (named, with the allowed range).
    """
    if block.size == 0:
        return np.zeros(0)
    c11, c22, c23 = block_kalker_coefficients(block, options.poisson_ratio)
    if options.method == "local":
        return local_wear_depth_batch(
            block.semi_axis_a_m,
            block.semi_axis_b_m,
            block.normal_force_n,
            block.creepage_longitudinal,
            block.creepage_lateral,
            block.spin_1pm,
            options.model,
            block.speed_mps,
            friction=options.friction,
            shear_modulus_pa=options.shear_modulus_pa,
            c11=c11,
            c22=c22,
            c23=c23,
            density_kgpm3=options.density_kgpm3,
            hardness_pa=options.hardness_pa,
            nx=options.nx,
            ny=options.ny,
            bound=options.bound,
            method=options.local_method,
            handling=options.handling,
            element_length=options.element_length,
            parameters=options.parameters,
            regimes=options.regimes,
        )
    forces = solve_batch(
        block.semi_axis_a_m,
        block.semi_axis_b_m,
        block.normal_force_n,
        block.creepage_longitudinal,
        block.creepage_lateral,
        block.spin_1pm,
        options.friction,
        options.shear_modulus_pa,
        options.poisson_ratio,
        options.nx,
        options.ny,
        options.bound,
        c11=c11,
        c22=c22,
        c23=c23,
    )
    depth = np.zeros(block.size)
    for k in np.flatnonzero(block.normal_force_n > 0.0):
        depth[k] = global_wear_depth(
            options.model,
            forces.fx_n[k],
            forces.fy_n[k],
            forces.mz_nm[k],
            block.creepage_longitudinal[k],
            block.creepage_lateral[k],
            block.spin_1pm[k],
            block.semi_axis_a_m[k],
            block.semi_axis_b_m[k],
            block.speed_mps,
            options.density_kgpm3,
            parameters=options.parameters,
            regimes=options.regimes,
        )
    return depth
