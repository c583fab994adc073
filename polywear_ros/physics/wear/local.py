"""Local wear: wear depth of one contact passage, h(x, y) = K# tau xi (seed Eq. 4-2, Table 4-2).

The depth comes from the FASTSIM element stresses tau(x, y) and local slips xi(x, y).

Local wear index of an element (seed 4.4.3):

- Method 1 (default, Eq. 4-36): tau xi = |tau| |xi| (frictional work is a scalar).
- Method 2 (Eq. 4-37): tau xi = tau_x xi_x + tau_y xi_y, taken as a magnitude (the seed notes the
  absolute value is redundant because tau and xi share their direction; taking it makes the result
  independent of the traction sign convention).

Element wear depth (Eq. 4-14, 4-19, 4-29) with the element's longitudinal length dx:

- KTH: h = K_KTH(p_z, s) dx tau xi / (mu H), s = V |xi| the element's sliding velocity;
- USFD: h = W_USFD(tau xi) dx / rho, the regime chosen by tau xi [N/m^2] (Eq. 4-17);
- Zobory: h = K_Zobory(E_dot) tau xi dx / rho, E_dot = V tau xi [W/m^2] (Eq. 4-27).

In the mild regime this is h = K# tau xi with K# of Table 4-2 when dx = 2a/m. FASTSIM's grid has
m = nx elements in every strip, so a strip at lateral position y has dx = 2 a(y) / m with
a(y) = a sqrt(1 - y^2/b^2); ``element_length="strip"`` (default) uses that length, which is what
Eq. 4-19 says; ``element_length="nominal"`` uses dx = 2a/m for every strip, Eq. 4-20 literally.
Wear only occurs in sliding elements (seed 4.2.1).

Handling of the wear distribution (seed 4.2.3 and 4.4.2): ``"average"`` accumulates the element
depths along each strip (the wear a material point collects crossing the patch) and averages the
strips laterally (equal strip widths over 2b); ``"maximum"`` takes the largest strip sum.

:func:`local_wear_depth_batch` is the hot path: one numba ``prange`` loop over contact samples
that runs FASTSIM (:func:`polywear_ros.physics.contact.fastsim.fastsim_kernel`) and the wear sum per
sample into preallocated per-thread work arrays and returns one depth per sample.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import choice, positive_float, summarize
from polywear_ros.physics.contact import kalker
from polywear_ros.physics.contact.fastsim import fastsim_kernel
from polywear_ros.physics.wear.models import (
    MODEL_KTH,
    MODEL_USFD,
    MODEL_ZOBORY,
    MODELS,
    check_model,
    kth_coefficient_kernel,
    usfd_rate_kernel,
    zobory_coefficient_kernel,
)
from polywear_ros.physics.wear.parameters import (
    DEFAULT_DENSITY_KGPM3,
    DEFAULT_HARDNESS_PA,
    WearParameters,
)

__all__ = [
    "HANDLINGS",
    "LocalWearDistribution",
    "local_wear_depth",
    "local_wear_depth_batch",
    "local_wear_depth_batch_kernel",
    "local_wear_distribution",
]

#: Handlings of the wear distribution (seed 4.4.2).
HANDLINGS = ("average", "maximum")
_ELEMENT_LENGTHS = ("strip", "nominal")
_BOUNDS = ("parabolic", "elliptic")


@dataclass(frozen=True)
class LocalWearDistribution:
    """Wear distribution of one contact passage (plain numpy, for analysis and reference).

    Attributes:
        element_m: Element wear depth h(x, y), shape (ny, nx) [m].
        strip_m: Wear accumulated along every strip, shape (ny,) [m].
        average_m: Mean of ``strip_m`` ("average" handling) [m].
        maximum_m: Largest of ``strip_m`` ("maximum" handling) [m].
        wear_index_pa: Local wear index tau xi per element, shape (ny, nx) [N/m^2].
    """

    element_m: npt.NDArray[np.float64]
    strip_m: npt.NDArray[np.float64]
    average_m: float
    maximum_m: float
    wear_index_pa: npt.NDArray[np.float64]


# --------------------------------------------------------------------------------- kernels


@numba.njit(cache=True)
def _element_depth(  # noqa: PLR0917
    model: int,
    p: np.ndarray,
    regimes: bool,
    index: float,
    pressure: float,
    slip: float,
    length: float,
    speed: float,
    friction: float,
    hardness: float,
    density: float,
) -> float:
    """Wear depth [m] of one element with local wear index ``index`` [N/m^2]."""
    if model == MODEL_USFD:
        return usfd_rate_kernel(index, p, regimes) * length / density
    if model == MODEL_ZOBORY:
        return zobory_coefficient_kernel(speed * index, p, regimes) * index * length / density
    if model == MODEL_KTH:
        k = kth_coefficient_kernel(pressure, speed * slip, hardness, p, regimes)
        return k * length * index / (friction * hardness)
    return 0.0


@numba.njit(cache=True)
def _local_depth(  # noqa: PLR0917
    model: int,
    p: np.ndarray,
    regimes: bool,
    a: float,
    pressure: np.ndarray,
    tau_x: np.ndarray,
    tau_y: np.ndarray,
    slip_x: np.ndarray,
    slip_y: np.ndarray,
    sliding: np.ndarray,
    dx: np.ndarray,
    speed: float,
    friction: float,
    hardness: float,
    density: float,
    method: int,
    maximum: bool,
    nominal_length: bool,
) -> float:
    """Depth [m] of one passage from FASTSIM arrays (Eq. 4-2/4-36/4-37, average or maximum)."""
    ny, nx = pressure.shape
    nominal = 2.0 * a / nx
    total = 0.0
    largest = 0.0
    for j in range(ny):
        length = nominal if nominal_length else dx[j]
        strip = 0.0
        for i in range(nx):
            if not sliding[j, i]:
                continue
            tx = tau_x[j, i]
            ty = tau_y[j, i]
            sx = slip_x[j, i]
            sy = slip_y[j, i]
            slip = math.sqrt(sx * sx + sy * sy)
            # Method 1 (Eq. 4-36) or Method 2 (Eq. 4-37)
            index = math.sqrt(tx * tx + ty * ty) * slip if method == 1 else abs(tx * sx + ty * sy)
            if index > 0.0:
                strip += _element_depth(
                    model,
                    p,
                    regimes,
                    index,
                    pressure[j, i],
                    slip,
                    length,
                    speed,
                    friction,
                    hardness,
                    density,
                )
        total += strip
        largest = max(largest, strip)
    if maximum:
        return largest
    return float(total / ny)


@numba.njit(cache=True, parallel=True)
def local_wear_depth_batch_kernel(  # noqa: PLR0917
    a_m: np.ndarray,
    b_m: np.ndarray,
    normal_force_n: np.ndarray,
    creepage_x: np.ndarray,
    creepage_y: np.ndarray,
    spin_1pm: np.ndarray,
    c11: np.ndarray,
    c22: np.ndarray,
    c23: np.ndarray,
    speed_mps: np.ndarray,
    friction: np.ndarray,
    shear_modulus_pa: float,
    nx: int,
    ny: int,
    elliptic_bound: bool,
    model: int,
    params: np.ndarray,
    regimes: bool,
    density_kgpm3: float,
    hardness_pa: float,
    method: int,
    maximum: bool,
    nominal_length: bool,
    chunks: int,
    out: np.ndarray,
) -> None:
    """Fused FASTSIM + local wear over n contact samples (numba, parallel over samples).

    No validation: use :func:`local_wear_depth_batch`. Arrays are float64 of length n, ``out``
    receives the depth [m] per sample; samples with N <= 0 get 0 without running FASTSIM.
    ``model`` is 1 KTH, 2 USFD, 3 Zobory; ``method`` 1 or 2; ``params`` from
    :meth:`WearParameters.to_array`. The samples are cut into ``chunks`` contiguous blocks (a few
    per thread), each with its own FASTSIM work arrays; ``chunks`` is an argument because
    ``numba.get_num_threads()`` inside the kernel would stop numba from caching it.
    """
    n = a_m.shape[0]
    chunks = max(1, min(n, chunks))
    if n == 0:
        return
    for c in numba.prange(chunks):
        start = c * n // chunks
        stop = (c + 1) * n // chunks
        x = np.empty((ny, nx))
        y = np.empty((ny, nx))
        dx = np.empty(ny)
        pressure = np.empty((ny, nx))
        tau_x = np.empty((ny, nx))
        tau_y = np.empty((ny, nx))
        slip_x = np.empty((ny, nx))
        slip_y = np.empty((ny, nx))
        sliding = np.empty((ny, nx), dtype=np.bool_)
        for k in range(start, stop):
            if normal_force_n[k] <= 0.0:
                out[k] = 0.0
                continue
            fastsim_kernel(
                a_m[k],
                b_m[k],
                normal_force_n[k],
                creepage_x[k],
                creepage_y[k],
                spin_1pm[k],
                friction[k],
                shear_modulus_pa,
                c11[k],
                c22[k],
                c23[k],
                nx,
                ny,
                elliptic_bound,
                x,
                y,
                dx,
                pressure,
                tau_x,
                tau_y,
                slip_x,
                slip_y,
                sliding,
            )
            out[k] = _local_depth(
                model,
                params,
                regimes,
                a_m[k],
                pressure,
                tau_x,
                tau_y,
                slip_x,
                slip_y,
                sliding,
                dx,
                speed_mps[k],
                friction[k],
                hardness_pa,
                density_kgpm3,
                method,
                maximum,
                nominal_length,
            )


# ----------------------------------------------------------------------------- validation


def _options(
    model: str, method: int, handling: str, element_length: str
) -> tuple[int, int, bool, bool]:
    name = check_model(model, "local")
    meth = choice("method", method, (1, 2))
    hand = choice("handling", handling, HANDLINGS)
    length = choice("element_length", element_length, _ELEMENT_LENGTHS)
    return MODELS.index(name), int(meth), hand == "maximum", length == "nominal"


# --------------------------------------------------------------------------- public API


def local_wear_depth(
    fastsim_result: Any,
    model: str,
    speed_mps: float,
    density_kgpm3: float = DEFAULT_DENSITY_KGPM3,
    hardness_pa: float = DEFAULT_HARDNESS_PA,
    *,
    method: int = 1,
    handling: str = "average",
    element_length: str = "strip",
    parameters: WearParameters | None = None,
    regimes: bool = True,
) -> float:
    """Instantaneous wear depth of one contact passage by a local method (seed Table 4-2).

    Args:
        fastsim_result: A :class:`polywear_ros.physics.contact.fastsim.FastsimResult` (its element
            pressure, stresses tau_x/tau_y [Pa], slips slip_x/slip_y [-], sliding map, strip
            element lengths dx_m [m], semi-axis a_m [m] and friction are used).
        model: ``"kth"``, ``"usfd"`` or ``"zobory"``.
        speed_mps: Rolling speed V [m/s], > 0 (KTH sliding velocity and Zobory E_dot regimes).
        density_kgpm3: Wheel material density rho [kg/m^3], > 0 (USFD, Zobory).
        hardness_pa: Material hardness H [Pa], > 0 (KTH).
        method: 1 (Eq. 4-36, default) or 2 (Eq. 4-37) for the local wear index.
        handling: ``"average"`` (accumulate longitudinally, average laterally) or ``"maximum"``.
        element_length: ``"strip"`` (each strip's own dx, Eq. 4-19) or ``"nominal"`` (2a/m,
            Eq. 4-20).
        parameters: Model constants (defaults: seed Table 4-1 with the unit notes).
        regimes: Apply the regimes of Table 4-1 per element (False: mild coefficient).

    Returns:
        Wear depth [m], >= 0; 0 for a contact without normal force.

    Raises:
        InputError: For an unknown model, method, handling or element length (BRR is global
            only), or a bad number.
    """
    code, meth, maximum, nominal = _options(model, method, handling, element_length)
    speed = positive_float("speed_mps", speed_mps)
    rho = positive_float("density_kgpm3", density_kgpm3)
    hardness = positive_float("hardness_pa", hardness_pa)
    r = fastsim_result
    if float(r.normal_force_n) <= 0.0:
        return 0.0
    friction = positive_float("fastsim_result.friction", r.friction)
    p = (parameters or WearParameters()).to_array()
    return float(
        _local_depth(
            code,
            p,
            regimes,
            float(r.a_m),
            np.ascontiguousarray(r.pressure_pa, dtype=np.float64),
            np.ascontiguousarray(r.tau_x_pa, dtype=np.float64),
            np.ascontiguousarray(r.tau_y_pa, dtype=np.float64),
            np.ascontiguousarray(r.slip_x, dtype=np.float64),
            np.ascontiguousarray(r.slip_y, dtype=np.float64),
            np.ascontiguousarray(r.sliding, dtype=np.bool_),
            np.ascontiguousarray(r.dx_m, dtype=np.float64),
            speed,
            friction,
            hardness,
            rho,
            meth,
            maximum,
            nominal,
        )
    )


def local_wear_distribution(
    fastsim_result: Any,
    model: str,
    speed_mps: float,
    density_kgpm3: float = DEFAULT_DENSITY_KGPM3,
    hardness_pa: float = DEFAULT_HARDNESS_PA,
    *,
    method: int = 1,
    element_length: str = "strip",
    parameters: WearParameters | None = None,
    regimes: bool = True,
) -> LocalWearDistribution:
    """The wear distribution h(x, y) of one passage, in plain numpy.

    Same physics as :func:`local_wear_depth`, which returns its ``average_m`` or ``maximum_m``.

    Args:
        fastsim_result: A FASTSIM result (see :func:`local_wear_depth`).
        model: ``"kth"``, ``"usfd"`` or ``"zobory"``.
        speed_mps: Rolling speed V [m/s], > 0.
        density_kgpm3: Wheel material density [kg/m^3], > 0.
        hardness_pa: Material hardness [Pa], > 0.
        method: 1 (Eq. 4-36) or 2 (Eq. 4-37).
        element_length: ``"strip"`` or ``"nominal"``.
        parameters: Model constants.
        regimes: Apply the regimes of Table 4-1 per element.

    Returns:
        The element, strip, average and maximum wear depths [m] and the wear index [N/m^2].

    Raises:
        InputError: As :func:`local_wear_depth`.
    """
    code, meth, _, nominal = _options(model, method, "average", element_length)
    speed = positive_float("speed_mps", speed_mps)
    rho = positive_float("density_kgpm3", density_kgpm3)
    hardness = positive_float("hardness_pa", hardness_pa)
    pm = parameters or WearParameters()
    r = fastsim_result
    tx, ty = np.asarray(r.tau_x_pa, float), np.asarray(r.tau_y_pa, float)
    sx, sy = np.asarray(r.slip_x, float), np.asarray(r.slip_y, float)
    ny, nx = tx.shape
    sliding = np.asarray(r.sliding, bool) & (float(r.normal_force_n) > 0.0)
    slip = np.hypot(sx, sy)
    index = np.hypot(tx, ty) * slip if meth == 1 else np.abs(tx * sx + ty * sy)
    index = np.where(sliding, index, 0.0)
    if nominal:
        length = np.full((ny, 1), 2.0 * float(r.a_m) / nx)
    else:
        length = np.asarray(r.dx_m, float).reshape(ny, 1)
    if code == MODEL_USFD:
        if regimes:
            rate = np.where(
                index < pm.usfd_i1_pa,
                pm.usfd_k_mild_kgpnm * index,
                np.where(
                    index <= pm.usfd_i2_pa,
                    pm.usfd_severe_rate,
                    np.maximum(
                        0.0,
                        pm.usfd_catastrophic_slope_kgpnm * index + pm.usfd_catastrophic_offset,
                    ),
                ),
            )
        else:
            rate = pm.usfd_k_mild_kgpnm * index
        element = rate * length / rho
    elif code == MODEL_ZOBORY:
        k = np.where(
            regimes & (speed * index >= pm.zobory_e_boundary_wpm2),
            pm.zobory_k_severe_kgpnm,
            pm.zobory_k_mild_kgpnm,
        )
        element = k * index * length / rho
    else:
        s = speed * slip
        pz = np.asarray(r.pressure_pa, float)
        band = (s >= pm.kth_sliding_low_mps) & (s <= pm.kth_sliding_high_mps)
        k = np.where(band, pm.kth_k_severe, pm.kth_k_mild)
        k = np.where(pz >= pm.kth_pressure_ratio * hardness, pm.kth_k_catastrophic, k)
        if not regimes:
            k = np.full_like(index, pm.kth_k_mild)
        friction = positive_float("fastsim_result.friction", r.friction)
        element = k * length * index / (friction * hardness)
    element = np.where(sliding & (index > 0.0), element, 0.0)
    strip = element.sum(axis=1)
    return LocalWearDistribution(
        element_m=element,
        strip_m=strip,
        average_m=float(strip.mean()),
        maximum_m=float(strip.max()),
        wear_index_pa=index,
    )


def _sample_array(name: str, value: npt.ArrayLike, n: int | None) -> np.ndarray:
    arr = np.asarray(value, dtype=np.float64)
    if arr.ndim > 1:
        raise InputError(name, summarize(arr), "a scalar or a 1-D array")
    if n is not None and arr.ndim == 1 and arr.shape[0] != n:
        raise InputError(name, summarize(arr), f"a scalar or an array of length {n}")
    if arr.size and not np.all(np.isfinite(arr)):
        raise InputError(name, summarize(arr), "finite numbers (no NaN or inf)")
    return arr


def _kalker_arrays(  # noqa: PLR0917
    n: int,
    loaded: npt.NDArray[np.bool_],
    a: npt.NDArray[np.float64],
    b: npt.NDArray[np.float64],
    c11: npt.ArrayLike | None,
    c22: npt.ArrayLike | None,
    c23: npt.ArrayLike | None,
    poisson_ratio: float | None,
) -> list[npt.NDArray[np.float64]]:
    """Kalker's C11, C22, C23 per sample: given, or from the Poisson ratio (kalker module)."""
    given = {"c11": c11, "c22": c22, "c23": c23}
    present = [v is not None for v in given.values()]
    if all(present):
        coeffs: list[npt.NDArray[np.float64]] = []
        for k, v in given.items():
            assert v is not None
            arr = np.ascontiguousarray(np.broadcast_to(_sample_array(k, v, n), (n,)))
            if np.any(arr[loaded] <= 0):
                raise InputError(k, summarize(arr), "values > 0 where the normal force is > 0")
            coeffs.append(arr)
        return coeffs
    if any(present):
        raise InputError("c11/c22/c23", present, "all three Kalker coefficients or none")
    if poisson_ratio is None:
        raise InputError("poisson_ratio", None, "a Poisson ratio when c11/c22/c23 are not given")
    coeffs = [np.ones(n) for _ in range(3)]
    if np.any(loaded):
        values = kalker.creepage_coefficients(a[loaded], b[loaded], poisson_ratio)
        for target, value in zip(coeffs, values, strict=True):
            target[loaded] = value
    return coeffs


def local_wear_depth_batch(  # noqa: PLR0917
    a_m: npt.ArrayLike,
    b_m: npt.ArrayLike,
    normal_force_n: npt.ArrayLike,
    creepage_x: npt.ArrayLike,
    creepage_y: npt.ArrayLike,
    spin_1pm: npt.ArrayLike,
    model: str,
    speed_mps: npt.ArrayLike,
    *,
    friction: npt.ArrayLike,
    shear_modulus_pa: float,
    poisson_ratio: float | None = None,
    c11: npt.ArrayLike | None = None,
    c22: npt.ArrayLike | None = None,
    c23: npt.ArrayLike | None = None,
    density_kgpm3: float = DEFAULT_DENSITY_KGPM3,
    hardness_pa: float = DEFAULT_HARDNESS_PA,
    nx: int = 50,
    ny: int = 50,
    bound: str = "parabolic",
    method: int = 1,
    handling: str = "average",
    element_length: str = "strip",
    parameters: WearParameters | None = None,
    regimes: bool = True,
) -> npt.NDArray[np.float64]:
    """Local wear depth of n contact samples: FASTSIM and wear fused in one parallel kernel.

    Per sample this equals ``local_wear_depth(fastsim.solve(...), model, ...)``; only the depth
    is returned (no per-element arrays).

    Args:
        a_m: Longitudinal semi-axes [m], length n (> 0 where N > 0).
        b_m: Lateral semi-axes [m], length n (> 0 where N > 0).
        normal_force_n: Normal forces N [N], >= 0; N = 0 (contact lost) gives depth 0.
        creepage_x: Longitudinal creepages [-].
        creepage_y: Lateral creepages [-].
        spin_1pm: Spin creepages [1/m].
        model: ``"kth"``, ``"usfd"`` or ``"zobory"``.
        speed_mps: Rolling speed [m/s], scalar or length n, > 0 where N > 0.
        friction: Friction coefficient [-], scalar or length n, > 0.
        shear_modulus_pa: Combined shear modulus G [Pa], > 0.
        poisson_ratio: Poisson ratio; Kalker's c11, c22, c23 are computed from it when they are
            not given.
        c11: Kalker creepage coefficient C11 [-], scalar or length n (with c22, c23).
        c22: Kalker C22 [-].
        c23: Kalker C23 [-].
        density_kgpm3: Wheel material density [kg/m^3], > 0.
        hardness_pa: Material hardness [Pa], > 0.
        nx: FASTSIM elements along x per strip (the seed's m), >= 1.
        ny: FASTSIM strips across the patch, >= 1.
        bound: ``"parabolic"`` (default) or ``"elliptic"`` traction bound.
        method: 1 (Eq. 4-36) or 2 (Eq. 4-37).
        handling: ``"average"`` or ``"maximum"``.
        element_length: ``"strip"`` or ``"nominal"``.
        parameters: Model constants.
        regimes: Apply the regimes of Table 4-1 per element.

    Returns:
        Wear depth per sample [m], shape (n,), >= 0.

    Raises:
        InputError: For bad options, array lengths or values (named, with the allowed range).
    """
    code, meth, maximum, nominal = _options(model, method, handling, element_length)
    elliptic = choice("bound", bound, _BOUNDS) == "elliptic"
    for name, value in (("nx", nx), ("ny", ny)):
        if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < 1:
            raise InputError(name, value, "an integer >= 1")
    g = positive_float("shear_modulus_pa", shear_modulus_pa)
    rho = positive_float("density_kgpm3", density_kgpm3)
    hardness = positive_float("hardness_pa", hardness_pa)
    force = _sample_array("normal_force_n", normal_force_n, None)
    if force.ndim != 1:
        raise InputError("normal_force_n", force, "a 1-D array of normal forces")
    n = force.shape[0]
    names = ("a_m", "b_m", "creepage_x", "creepage_y", "spin_1pm", "speed_mps", "friction")
    raw = (a_m, b_m, creepage_x, creepage_y, spin_1pm, speed_mps, friction)
    arrays = {
        k: np.broadcast_to(_sample_array(k, v, n), (n,)) for k, v in zip(names, raw, strict=True)
    }
    if np.any(force < 0):
        raise InputError("normal_force_n", summarize(force), "normal forces >= 0 N")
    loaded = force > 0
    for k in ("a_m", "b_m", "speed_mps", "friction"):
        if np.any(arrays[k][loaded] <= 0):
            raise InputError(k, summarize(arrays[k]), "values > 0 where the normal force is > 0")
    a = np.ascontiguousarray(arrays["a_m"])
    b = np.ascontiguousarray(arrays["b_m"])
    coeffs = _kalker_arrays(n, loaded, a, b, c11, c22, c23, poisson_ratio)
    out = np.zeros(n)
    local_wear_depth_batch_kernel(
        a,
        b,
        np.ascontiguousarray(force),
        np.ascontiguousarray(arrays["creepage_x"]),
        np.ascontiguousarray(arrays["creepage_y"]),
        np.ascontiguousarray(arrays["spin_1pm"]),
        coeffs[0],
        coeffs[1],
        coeffs[2],
        np.ascontiguousarray(arrays["speed_mps"]),
        np.ascontiguousarray(arrays["friction"]),
        g,
        int(nx),
        int(ny),
        elliptic,
        code,
        (parameters or WearParameters()).to_array(),
        bool(regimes),
        rho,
        hardness,
        meth,
        maximum,
        nominal,
        4 * numba.get_num_threads(),
        out,
    )
    return out
