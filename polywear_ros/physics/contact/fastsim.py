"""FASTSIM: Kalker's simplified theory of rolling contact on an elliptic Hertz patch.

Kalker, A fast algorithm for the simplified theory of rolling contact, Vehicle System Dynamics
11 (1982) 1-13; seed chapter 4 (Hertz & FASTSIM contact model; Figure 4-3: >= 50 elements per
direction). Conventions of docs/conventions.md 8: creepages are the rigid slip velocity of the wheel
relative to the rail over V; forces are those ON THE WHEEL, with Kalker's sign: in the linear regime
Fx = -G a b C11 xi_x, Fy = -G a b (C22 xi_y + sqrt(a b) C23 phi).

Discretisation. The ellipse x^2/a^2 + y^2/b^2 <= 1 is cut into ``ny`` strips of width
dy = 2 b / ny with centres y_j; strip j has half-length a_j = a sqrt(1 - (y_j/b)^2) and ``nx``
elements of length dx_j = 2 a_j / nx with centres x_i = a_j - (i + 1/2) dx_j, index i = 0 at the
leading edge x = a_j, where material enters the patch traction-free. Along the strip the
traction on the wheel is integrated from the leading edge to each element centre with
Kalker's three flexibilities L1 = 8a/(3 C11 G), L2 = 8a/(3 C22 G),
L3 = pi a sqrt(a/b)/(4 C23 G):

    p_trial(x - h) = p(x) - h (xi_x/L1 - phi y/L3,  xi_y/L2 + phi x_mid/L3)

(h = dx_j/2 for the first element, dx_j after; x_mid the midpoint of the step), then limited by
the traction bound mu p(x, y): where |p_trial| > mu p the element slides and
p = mu p p_trial/|p_trial|. The pressure p(x, y) at the element centres is the parabolic form
2N/(pi a b) (1 - x^2/a^2 - y^2/b^2) (``bound="parabolic"``, FASTSIM's default) or the Hertz
form 3N/(2 pi a b) sqrt(1 - x^2/a^2 - y^2/b^2) (``bound="elliptic"``), scaled by the (small)
factor that makes its discrete sum over the elements equal N exactly, so that |F| <= mu N.

Local slip (dimensionless slip velocity of the wheel relative to the rail over V) in a sliding
element is s = L_e (p - p_trial)/h with the element's effective flexibility
L_e = |w| / |g|, w = (xi_x - phi y, xi_y + phi x) the rigid slip and
g = (xi_x/L1 - phi y/L3, xi_y/L2 + phi x/L3) the traction gradient of the element (L_e = L1 for
pure longitudinal creepage, etc.), zero in adhesion; in full sliding it tends to the rigid slip
w, and the frictional work sum(tau |s| dA) equals T gamma also for combined creepage and spin
(a patch-wide weighted L over-estimated it by 40 % at the seed's Table 4-3 inputs). The
traction opposes it: p = -mu p s/|s|.

The numba kernel :func:`fastsim_kernel` has a stable signature so that other numba kernels (the
wear module) can call it inside their own parallel loops with per-thread buffers.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import finite_array, finite_float
from polywear_ros.physics.contact.kalker import creepage_coefficients

__all__ = [
    "BOUNDS",
    "FastsimBatchResult",
    "FastsimResult",
    "fastsim_batch_kernel",
    "fastsim_kernel",
    "solve",
    "solve_batch",
]

BOUNDS = ("parabolic", "elliptic")
"""Accepted values of the ``bound`` argument."""

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class FastsimResult:
    """FASTSIM solution of one contact patch. Grid arrays have shape (ny, nx), row j a strip.

    Attributes:
        fx_n: Longitudinal force on the wheel (N).
        fy_n: Lateral force on the wheel (N).
        mz_nm: Spin moment on the wheel about the patch centre, sum of (x tau_y - y tau_x) dA
            (N m).
        x_m: Element centres along x (m), shape (ny, nx).
        y_m: Element centres along y (m), shape (ny, nx).
        pressure_pa: Normal pressure at the element centres (Pa), the traction bound over mu.
        tau_x_pa: Tangential traction on the wheel along x (Pa).
        tau_y_pa: Tangential traction on the wheel along y (Pa).
        slip_x: Local slip (creepage) along x, slip velocity over V (-); zero in adhesion.
        slip_y: Local slip (creepage) along y (-).
        sliding: True where the element slides.
        dx_m: Element length along x in each strip (m), shape (ny,).
        dy_m: Strip width (m).
        a_m: Semi-axis along x (m), echoed.
        b_m: Semi-axis along y (m), echoed.
        normal_force_n: Normal force (N), echoed.
        friction: Friction coefficient mu, echoed.
    """

    fx_n: float
    fy_n: float
    mz_nm: float
    x_m: FloatArray
    y_m: FloatArray
    pressure_pa: FloatArray
    tau_x_pa: FloatArray
    tau_y_pa: FloatArray
    slip_x: FloatArray
    slip_y: FloatArray
    sliding: npt.NDArray[np.bool_]
    dx_m: FloatArray
    dy_m: float
    a_m: float
    b_m: float
    normal_force_n: float
    friction: float


@dataclass(frozen=True)
class FastsimBatchResult:
    """Total forces of a batch of patches, each array of shape (n,).

    Attributes:
        fx_n: Longitudinal forces on the wheel (N).
        fy_n: Lateral forces on the wheel (N).
        mz_nm: Spin moments on the wheel (N m).
    """

    fx_n: FloatArray
    fy_n: FloatArray
    mz_nm: FloatArray


@numba.njit(cache=True, fastmath=False, nogil=True)
def fastsim_kernel(  # noqa: PLR0917 - stable positional signature called from numba code
    a_m: float,
    b_m: float,
    normal_force_n: float,
    creepage_x: float,
    creepage_y: float,
    spin_1pm: float,
    friction: float,
    shear_modulus_pa: float,
    c11: float,
    c22: float,
    c23: float,
    nx: int,
    ny: int,
    elliptic_bound: bool,
    x: FloatArray,
    y: FloatArray,
    dx: FloatArray,
    pressure: FloatArray,
    tau_x: FloatArray,
    tau_y: FloatArray,
    slip_x: FloatArray,
    slip_y: FloatArray,
    sliding: npt.NDArray[np.bool_],
) -> tuple[float, float, float]:
    """FASTSIM core (numba ``njit(cache=True)``); fills preallocated arrays, returns the totals.

    STABLE SIGNATURE: called from other numba kernels (e.g. the wear module inside its own
    ``prange`` loop, with per-thread buffers). No validation is done here; the caller passes
    valid values (a, b > 0, G > 0, C's > 0, nx, ny >= 1). Algorithm and sign conventions: module
    docstring. N <= 0 or a, b <= 0 gives zero traction, slip and forces (wheel lifted); the
    geometry arrays are still filled when a, b > 0.

    Args:
        a_m: Semi-axis along x, the rolling direction (m).
        b_m: Semi-axis along y (m).
        normal_force_n: Normal force N (N).
        creepage_x: Longitudinal creepage xi_x (-).
        creepage_y: Lateral creepage xi_y (-).
        spin_1pm: Spin creepage phi (1/m).
        friction: Friction coefficient mu (-), >= 0.
        shear_modulus_pa: Shear modulus G (Pa).
        c11: Kalker coefficient C11 (-).
        c22: Kalker coefficient C22 (-).
        c23: Kalker coefficient C23 (-).
        nx: Elements per strip along x.
        ny: Number of strips along y.
        elliptic_bound: False for the parabolic traction bound, True for the Hertz one.
        x: Output, element centres along x (m), float64 (ny, nx).
        y: Output, element centres along y (m), float64 (ny, nx).
        dx: Output, element length of each strip (m), float64 (ny,).
        pressure: Output, normal pressure (Pa), float64 (ny, nx).
        tau_x: Output, traction on the wheel along x (Pa), float64 (ny, nx).
        tau_y: Output, traction on the wheel along y (Pa), float64 (ny, nx).
        slip_x: Output, local slip along x (-), float64 (ny, nx).
        slip_y: Output, local slip along y (-), float64 (ny, nx).
        sliding: Output, True where sliding, bool (ny, nx).

    Returns:
        (fx, fy, mz): forces on the wheel (N) and spin moment (N m).
    """
    geometry = a_m > 0.0 and b_m > 0.0
    loaded = geometry and normal_force_n > 0.0
    dy = 2.0 * b_m / ny if geometry else 0.0
    # Geometry and unscaled pressure shape; its discrete integral for the normalisation.
    shape_sum = 0.0
    for j in range(ny):
        yj = -b_m + (j + 0.5) * dy
        if geometry:
            ry = yj / b_m
            aj = a_m * math.sqrt(max(1.0 - ry * ry, 0.0))
        else:
            ry = 0.0
            aj = 0.0
        hx = 2.0 * aj / nx
        dx[j] = hx
        row_sum = 0.0
        for i in range(nx):
            xi = aj - (i + 0.5) * hx
            x[j, i] = xi
            y[j, i] = yj
            if geometry:
                rx = xi / a_m
                q = max(1.0 - rx * rx - ry * ry, 0.0)
                if elliptic_bound:
                    q = math.sqrt(q)
            else:
                q = 0.0
            pressure[j, i] = q
            row_sum += q
        shape_sum += row_sum * hx * dy
    if not loaded or shape_sum <= 0.0:
        for j in range(ny):
            for i in range(nx):
                pressure[j, i] = 0.0
                tau_x[j, i] = 0.0
                tau_y[j, i] = 0.0
                slip_x[j, i] = 0.0
                slip_y[j, i] = 0.0
                sliding[j, i] = False
        return 0.0, 0.0, 0.0
    p_scale = normal_force_n / shape_sum
    g = shear_modulus_pa
    L1 = 8.0 * a_m / (3.0 * c11 * g)
    L2 = 8.0 * a_m / (3.0 * c22 * g)
    L3 = math.pi * a_m * math.sqrt(a_m / b_m) / (4.0 * c23 * g)
    kx = creepage_x / L1  # traction gradients (Pa/m)
    ky = creepage_y / L2
    kphi = spin_1pm / L3
    fx = 0.0
    fy = 0.0
    mz = 0.0
    for j in range(ny):
        hx = dx[j]
        yj = y[j, 0]
        gx = kx - kphi * yj  # d(p_x)/dx is constant along the strip
        px = 0.0
        py = 0.0
        x_prev = x[j, 0] + 0.5 * hx  # leading edge
        sx_row = 0.0
        sy_row = 0.0
        m_row = 0.0
        for i in range(nx):
            xi = x[j, i]
            h = x_prev - xi
            x_mid = 0.5 * (x_prev + xi)
            tx = px - h * gx
            ty = py - h * (ky + kphi * x_mid)
            p = pressure[j, i] * p_scale
            pressure[j, i] = p
            bound = friction * p
            t2 = tx * tx + ty * ty
            if t2 > bound * bound:
                tmag = math.sqrt(t2)
                f = bound / tmag
                px = tx * f
                py = ty * f
                # Local effective flexibility of this element: |rigid slip| over |traction
                # gradient|, so that the slip tends to the rigid slip in full sliding and the
                # frictional work sum(tau |s| dA) equals T gamma for combined creepage too.
                wx = creepage_x - spin_1pm * yj
                wy = creepage_y + spin_1pm * x_mid
                gy = ky + kphi * x_mid
                grad = math.sqrt(gx * gx + gy * gy)
                c = (math.sqrt(wx * wx + wy * wy) / grad if grad > 0.0 else L1) / h
                slip_x[j, i] = c * (px - tx)
                slip_y[j, i] = c * (py - ty)
                sliding[j, i] = True
            else:
                px = tx
                py = ty
                slip_x[j, i] = 0.0
                slip_y[j, i] = 0.0
                sliding[j, i] = False
            tau_x[j, i] = px
            tau_y[j, i] = py
            sx_row += px
            sy_row += py
            m_row += xi * py - yj * px
            x_prev = xi
        area = hx * dy
        fx += sx_row * area
        fy += sy_row * area
        mz += m_row * area
    return fx, fy, mz


@numba.njit(cache=True, parallel=True)
def fastsim_batch_kernel(  # noqa: PLR0917 - positional numba kernel
    a_m: FloatArray,
    b_m: FloatArray,
    normal_force_n: FloatArray,
    creepage_x: FloatArray,
    creepage_y: FloatArray,
    spin_1pm: FloatArray,
    friction: float,
    shear_modulus_pa: float,
    c11: FloatArray,
    c22: FloatArray,
    c23: FloatArray,
    nx: int,
    ny: int,
    elliptic_bound: bool,
    n_chunks: int,
    fx: FloatArray,
    fy: FloatArray,
    mz: FloatArray,
) -> None:
    """Batched FASTSIM (numba ``njit(parallel=True, cache=True)``): patches split over threads.

    Every argument from ``a_m`` to ``spin_1pm`` and ``c11``..``c23`` is a float64 array of shape
    (n,); ``fx``, ``fy``, ``mz`` are (n,) outputs. The patches are split into ``n_chunks``
    contiguous chunks (1 <= n_chunks <= n, a few per thread); each chunk allocates its own grid
    buffers once and calls :func:`fastsim_kernel` for its patches.
    """
    n = a_m.shape[0]
    for c in numba.prange(n_chunks):
        start = (c * n) // n_chunks
        stop = ((c + 1) * n) // n_chunks
        x = np.empty((ny, nx))
        y = np.empty((ny, nx))
        dx = np.empty(ny)
        pr = np.empty((ny, nx))
        tx = np.empty((ny, nx))
        ty = np.empty((ny, nx))
        sx = np.empty((ny, nx))
        sy = np.empty((ny, nx))
        sl = np.empty((ny, nx), dtype=np.bool_)
        for k in range(start, stop):
            f1, f2, f3 = fastsim_kernel(
                a_m[k], b_m[k], normal_force_n[k], creepage_x[k], creepage_y[k], spin_1pm[k],
                friction, shear_modulus_pa, c11[k], c22[k], c23[k], nx, ny, elliptic_bound,
                x, y, dx, pr, tx, ty, sx, sy, sl,
            )  # fmt: skip
            fx[k] = f1
            fy[k] = f2
            mz[k] = f3


def _check_common(  # noqa: PLR0917
    friction: float,
    shear_modulus_pa: float,
    poisson_ratio: float,
    nx: int,
    ny: int,
    bound: str,
) -> tuple[float, float, float, bool]:
    mu = finite_float("friction", friction, "a finite friction coefficient >= 0")
    if mu < 0.0:
        raise InputError("friction", friction, "a finite friction coefficient >= 0")
    G = finite_float("shear_modulus_pa", shear_modulus_pa, "a finite shear modulus > 0 (Pa)")
    if G <= 0.0:
        raise InputError("shear_modulus_pa", shear_modulus_pa, "a finite shear modulus > 0 (Pa)")
    nu = finite_float("poisson_ratio", poisson_ratio, "a number in [0, 0.5]")
    if not 0.0 <= nu <= 0.5:
        raise InputError("poisson_ratio", poisson_ratio, "a number in [0, 0.5]")
    for name, n in (("nx", nx), ("ny", ny)):
        if isinstance(n, bool) or not isinstance(n, int | np.integer) or n < 1:
            raise InputError(name, n, "an integer >= 1 (elements)")
    if bound not in BOUNDS:
        raise InputError("bound", bound, f"one of {BOUNDS}")
    return mu, G, nu, bound == "elliptic"


def solve(  # noqa: PLR0917 - the documented positional signature
    a_m: float,
    b_m: float,
    normal_force_n: float,
    creepage_x: float,
    creepage_y: float,
    spin_1pm: float,
    friction: float,
    shear_modulus_pa: float,
    poisson_ratio: float,
    nx: int = 50,
    ny: int = 50,
    bound: str = "parabolic",
) -> FastsimResult:
    """Solve the tangential contact of one patch with FASTSIM (module docstring; Kalker 1982).

    C11, C22, C23 come from :func:`polywear_ros.physics.contact.kalker.creepage_coefficients`.

    Args:
        a_m: Semi-axis along x, the rolling direction (m), >= 0 (> 0 when N > 0).
        b_m: Semi-axis along y (m), >= 0 (> 0 when N > 0).
        normal_force_n: Normal force N (N). N <= 0 (wheel lifted) gives zero traction and forces.
        creepage_x: Longitudinal creepage xi_x (-), braking > 0.
        creepage_y: Lateral creepage xi_y (-).
        spin_1pm: Spin creepage phi (1/m).
        friction: Friction coefficient mu (-), >= 0.
        shear_modulus_pa: Shear modulus G of wheel and rail (Pa), > 0.
        poisson_ratio: Poisson ratio nu in [0, 0.5] (for the Kalker coefficients).
        nx: Elements per strip along x (default 50; seed Figure 4-3 asks >= 50).
        ny: Strips along y (default 50).
        bound: ``"parabolic"`` (default) or ``"elliptic"`` (Hertz pressure) traction bound.

    Returns:
        FastsimResult with the totals and the (ny, nx) grids.

    Raises:
        InputError: A non-finite input, a negative semi-axis (or a zero one under load), negative
            friction, G not > 0, nu outside [0, 0.5], nx or ny not an integer >= 1, unknown
            bound.
    """
    mu, G, nu, elliptic = _check_common(friction, shear_modulus_pa, poisson_ratio, nx, ny, bound)
    a = finite_float("a_m", a_m, "a finite semi-axis >= 0 (m)")
    b = finite_float("b_m", b_m, "a finite semi-axis >= 0 (m)")
    N = finite_float("normal_force_n", normal_force_n, "a finite normal force (N)")
    cx = finite_float("creepage_x", creepage_x, "a finite creepage (-)")
    cy = finite_float("creepage_y", creepage_y, "a finite creepage (-)")
    phi = finite_float("spin_1pm", spin_1pm, "a finite spin creepage (1/m)")
    for name, v in (("a_m", a), ("b_m", b)):
        if v < 0.0 or (v == 0.0 and N > 0.0):
            raise InputError(name, v, "a semi-axis > 0 (m) under load, >= 0 when N <= 0")
    if a > 0.0 and b > 0.0:
        c11, c22, c23 = creepage_coefficients(a, b, nu)
    else:
        c11 = c22 = c23 = 1.0
    nx = int(nx)
    ny = int(ny)
    x = np.empty((ny, nx))
    y = np.empty((ny, nx))
    dx = np.empty(ny)
    pressure = np.empty((ny, nx))
    tau_x = np.empty((ny, nx))
    tau_y = np.empty((ny, nx))
    slip_x = np.empty((ny, nx))
    slip_y = np.empty((ny, nx))
    sliding = np.empty((ny, nx), dtype=np.bool_)
    fx, fy, mz = fastsim_kernel(
        a, b, N, cx, cy, phi, mu, G, float(c11), float(c22), float(c23), nx, ny, elliptic,
        x, y, dx, pressure, tau_x, tau_y, slip_x, slip_y, sliding,
    )  # fmt: skip
    return FastsimResult(
        fx_n=float(fx),
        fy_n=float(fy),
        mz_nm=float(mz),
        x_m=x,
        y_m=y,
        pressure_pa=pressure,
        tau_x_pa=tau_x,
        tau_y_pa=tau_y,
        slip_x=slip_x,
        slip_y=slip_y,
        sliding=sliding,
        dx_m=dx,
        dy_m=2.0 * b / ny,
        a_m=a,
        b_m=b,
        normal_force_n=N,
        friction=mu,
    )


def solve_batch(  # noqa: PLR0917 - the documented positional signature
    a_m: npt.ArrayLike,
    b_m: npt.ArrayLike,
    normal_force_n: npt.ArrayLike,
    creepage_x: npt.ArrayLike,
    creepage_y: npt.ArrayLike,
    spin_1pm: npt.ArrayLike,
    friction: float,
    shear_modulus_pa: float,
    poisson_ratio: float,
    nx: int = 50,
    ny: int = 50,
    bound: str = "parabolic",
    *,
    c11: npt.ArrayLike | None = None,
    c22: npt.ArrayLike | None = None,
    c23: npt.ArrayLike | None = None,
) -> FastsimBatchResult:
    """FASTSIM totals for a batch of patches, in parallel over the numba threads.

    The same algorithm as :func:`solve` (each patch gives exactly the totals of ``solve``), run by
    :func:`fastsim_batch_kernel` with ``numba.prange``; the grids are not returned. Kalker's
    coefficients come from the Poisson ratio, unless all three are given (e.g. the coefficients
    a dynamics model computed for the same patches).

    Args:
        a_m: Semi-axes along x (m), shape (n,), >= 0 (> 0 where N > 0).
        b_m: Semi-axes along y (m), shape (n,).
        normal_force_n: Normal forces (N), shape (n,); <= 0 gives zero forces.
        creepage_x: Longitudinal creepages (-), shape (n,).
        creepage_y: Lateral creepages (-), shape (n,).
        spin_1pm: Spin creepages (1/m), shape (n,).
        friction: Friction coefficient mu (-), >= 0, shared by the batch.
        shear_modulus_pa: Shear modulus G (Pa), > 0.
        poisson_ratio: Poisson ratio nu in [0, 0.5].
        nx: Elements per strip along x.
        ny: Strips along y.
        bound: ``"parabolic"`` or ``"elliptic"`` traction bound.
        c11: Kalker coefficients C11 (-), shape (n,), > 0 where N > 0; with ``c22`` and
            ``c23``, instead of those of ``poisson_ratio``.
        c22: Kalker coefficients C22 (-), shape (n,).
        c23: Kalker coefficients C23 (-), shape (n,).

    Returns:
        FastsimBatchResult with fx_n, fy_n, mz_nm of shape (n,).

    Raises:
        InputError: As :func:`solve`, plus arrays that are not 1-D of one common length, only
            some of c11, c22, c23, or a Kalker coefficient not > 0 under load.
    """
    mu, G, nu, elliptic = _check_common(friction, shear_modulus_pa, poisson_ratio, nx, ny, bound)
    a = finite_array("a_m", a_m, "finite semi-axes >= 0 (m)", ndim=1, contiguous=True)
    n = a.shape[0]
    b, N, cx, cy, phi = (
        finite_array(name, value, expected, ndim=1, length=n, contiguous=True)
        for name, value, expected in (
            ("b_m", b_m, "finite semi-axes >= 0 (m)"),
            ("normal_force_n", normal_force_n, "finite normal forces (N)"),
            ("creepage_x", creepage_x, "finite creepages (-)"),
            ("creepage_y", creepage_y, "finite creepages (-)"),
            ("spin_1pm", spin_1pm, "finite spin creepages (1/m)"),
        )
    )
    for name, v in (("a_m", a), ("b_m", b)):
        bad = (v < 0.0) | ((v == 0.0) & (N > 0.0))
        if np.any(bad):
            k = int(np.argmax(bad))
            raise InputError(
                f"{name}[{k}]", float(v[k]), "a semi-axis > 0 (m) under load, >= 0 when N <= 0"
            )
    k11, k22, k23 = _batch_coefficients(a, b, N, nu, {"c11": c11, "c22": c22, "c23": c23})
    fx = np.zeros(n)
    fy = np.zeros(n)
    mz = np.zeros(n)
    if n > 0:
        fastsim_batch_kernel(
            a, b, N, cx, cy, phi, mu, G, k11, k22, k23, int(nx), int(ny), elliptic,
            min(n, 4 * numba.get_num_threads()), fx, fy, mz,
        )  # fmt: skip
    return FastsimBatchResult(fx_n=fx, fy_n=fy, mz_nm=mz)


def _batch_coefficients(
    a: FloatArray,
    b: FloatArray,
    normal_force_n: FloatArray,
    poisson_ratio: float,
    given: dict[str, npt.ArrayLike | None],
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """C11, C22, C23 per patch: the three given, else Kalker's of the Poisson ratio (1 unloaded)."""
    n = a.shape[0]
    present = [value is not None for value in given.values()]
    if all(present):
        out = []
        for name, value in given.items():
            assert value is not None  # all(present) above
            arr = finite_array(
                name, value, "finite Kalker coefficients (-)", ndim=1, length=n, contiguous=True
            )
            bad = (normal_force_n > 0.0) & (arr <= 0.0)
            if np.any(bad):
                k = int(np.argmax(bad))
                raise InputError(f"{name}[{k}]", float(arr[k]), "a coefficient > 0 under load")
            out.append(arr)
        return out[0], out[1], out[2]
    if any(present):
        raise InputError("c11/c22/c23", present, "all three Kalker coefficients or none")
    c11 = np.ones(n)
    c22 = np.ones(n)
    c23 = np.ones(n)
    ok = (a > 0.0) & (b > 0.0)
    if np.any(ok):
        k11, k22, k23 = creepage_coefficients(a[ok], b[ok], poisson_ratio)
        c11[ok] = k11
        c22[ok] = k22
        c23[ok] = k23
    return c11, c22, c23
