"""Wheel-rail contact shared by the dynamics models: Hertz constants and the njit evaluation.

Per wheel (docs/conventions.md sections 7 and 8): the penetration delta gives the
non-linear Hertz force N = C_H delta^1.5 (0 for delta <= 0, contact lost), the Hertz semi-axes
a = a_d sqrt(delta), b = b_d sqrt(delta) (a, b proportional to N^(1/3), the same Hertz solution as
C_H, so patch and stiffness agree), and the creep forces of
:func:`polywear_ros.physics.contact.creep.creep_force_kernel` (Shen-Hedrick-Elkins on Kalker's
linear
theory). Kalker's C11, C22, C23 depend on a/b only, which does not depend on the load for fixed
curvatures, so they are evaluated once (:func:`contact_setup`).

Diagnostic layout (the same for every model so that :func:`polywear_ros.physics.dynamics.simulate`
can read any of them): ``WHEEL_DIAG`` columns per wheel, wheels first, then ``BOX_DIAG``
columns per axle end, then model-specific columns (:func:`write_wheel_diag` writes a wheel's).
A model with flange contact (:func:`flange_contact`) writes ``FLANGE_DIAG`` columns per wheel
from its attribute ``flange_diag_base`` on (None for the models without, see
:class:`polywear_ros.physics.dynamics.registry.DynamicsModel`), and adds the flange's lateral
force to ``D_FY_TOTAL``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.physics.contact.creep import creep_force_kernel
from polywear_ros.physics.contact.hertz import contact_patch, hertz_constant
from polywear_ros.physics.contact.kalker import creepage_coefficients

__all__ = [
    "BOX_ACC_X",
    "BOX_ACC_Y",
    "BOX_ACC_Z",
    "BOX_DIAG",
    "D_A",
    "D_B",
    "D_FX",
    "D_FY",
    "D_FY_TOTAL",
    "D_N",
    "D_RC",
    "D_SPIN",
    "D_XI_X",
    "D_XI_Y",
    "FLANGE_DIAG",
    "FL_FX",
    "FL_FY",
    "FL_FZ",
    "FL_N",
    "FL_PENETRATION",
    "WHEEL_DIAG",
    "ContactSetup",
    "contact_setup",
    "flange_contact",
    "wheel_contact",
    "write_wheel_diag",
]

# Per-wheel diagnostic columns.
D_N = 0  # normal force (N)
D_XI_X = 1  # longitudinal creepage (-)
D_XI_Y = 2  # lateral creepage (-)
D_SPIN = 3  # spin creepage (1/m)
D_A = 4  # semi-axis a along x (m)
D_B = 5  # semi-axis b (m)
D_FX = 6  # longitudinal creep force on the wheel (N)
D_FY = 7  # lateral creep force on the wheel (N)
D_FY_TOTAL = 8  # lateral wheel-rail force on the wheel: creep + normal-force component (N)
D_RC = 9  # rolling radius at the contact (m)
WHEEL_DIAG = 10
# Per-axle-end columns (acceleration of the axle box, m/s^2).
BOX_ACC_X = 0
BOX_ACC_Y = 1
BOX_ACC_Z = 2
BOX_DIAG = 3
# Per-wheel flange-contact columns (models with flange contact, from their flange_diag_base).
FL_N = 0  # flange normal force (N), >= 0
FL_FX = 1  # longitudinal force of the flange contact on the wheel (friction, N)
FL_FY = 2  # lateral force of the flange contact on the wheel (normal + friction, N)
FL_FZ = 3  # vertical force of the flange contact on the wheel (N, + up)
FL_PENETRATION = 4  # lateral penetration s y_rel - clearance (m); < 0: the clearance left
FLANGE_DIAG = 5


@dataclass(frozen=True)
class ContactSetup:
    """Constants of one wheel-rail pair (both steel).

    Attributes:
        curvature_a_1pm: Gap curvature A = 1/(2 r0) along x (1/m).
        curvature_b_1pm: Gap curvature B = (1/R_rail + 1/R_wheel)/2 across (1/m).
        hertz_constant: C_H of N = C_H delta^1.5 (N/m^1.5).
        a_per_sqrt_delta: a / sqrt(delta) (m^0.5).
        b_per_sqrt_delta: b / sqrt(delta) (m^0.5).
        c11: Kalker C11 (-). c22: Kalker C22 (-). c23: Kalker C23 (-).
        shear_modulus_pa: G = E / (2 (1 + nu)) (Pa).
        youngs_modulus_pa: E (Pa).
        poisson_ratio: nu (-).
    """

    curvature_a_1pm: float
    curvature_b_1pm: float
    hertz_constant: float
    a_per_sqrt_delta: float
    b_per_sqrt_delta: float
    c11: float
    c22: float
    c23: float
    shear_modulus_pa: float
    youngs_modulus_pa: float
    poisson_ratio: float

    def static_penetration(self, normal_force_n: float) -> float:
        """Penetration delta_0 = (N / C_H)^(2/3) (m) at a normal force (N)."""
        return float((normal_force_n / self.hertz_constant) ** (2.0 / 3.0))

    def patch(self, normal_force_n: float) -> tuple[float, float]:
        """Semi-axes (a, b) in m at a normal force (N), from the same Hertz solution."""
        s = math.sqrt(self.static_penetration(normal_force_n))
        return self.a_per_sqrt_delta * s, self.b_per_sqrt_delta * s


def contact_setup(
    wheel_radius_m: float,
    rail_crown_radius_m: float,
    wheel_transverse_radius_m: float,
    youngs_modulus_pa: float,
    poisson_ratio: float,
) -> ContactSetup:
    """Hertz and Kalker constants of the contact (seed Eq. 6-1).

    See docs/conventions.md section 7.

    A = 1/(2 r0) (the rail is straight along x), B = (1/R_rail + 1/R_wheel)/2 (R_wheel < 0 for a
    concave worn tread). C_H from :func:`polywear_ros.physics.contact.hertz.hertz_constant`; a, b at
    1 N from :func:`polywear_ros.physics.contact.hertz.contact_patch`, scaled as
    N^(1/3) = (C_H delta^1.5)^(1/3);
    C11, C22, C23 from :func:`polywear_ros.physics.contact.kalker.creepage_coefficients` at the 1 N
    patch (a/b does not depend on the load).

    Args:
        wheel_radius_m: Nominal rolling radius r0 (m).
        rail_crown_radius_m: Transverse radius of the rail head (m), > 0.
        wheel_transverse_radius_m: Transverse radius of the tread (m), < 0 concave.
        youngs_modulus_pa: E (Pa).
        poisson_ratio: nu (-).

    Returns:
        The :class:`ContactSetup`.

    Raises:
        InputError: (from the contact functions) B <= 0 or bad material constants.
    """
    A = 1.0 / (2.0 * wheel_radius_m)
    B = 0.5 * (1.0 / rail_crown_radius_m + 1.0 / wheel_transverse_radius_m)
    c_h = float(hertz_constant(A, B, youngs_modulus_pa, poisson_ratio))
    unit = contact_patch(1.0, A, B, youngs_modulus_pa, poisson_ratio)
    scale = c_h ** (1.0 / 3.0)  # N^(1/3) = C_H^(1/3) sqrt(delta)
    c11, c22, c23 = creepage_coefficients(float(unit.a_m), float(unit.b_m), poisson_ratio)
    return ContactSetup(
        curvature_a_1pm=A,
        curvature_b_1pm=B,
        hertz_constant=c_h,
        a_per_sqrt_delta=float(unit.a_m) * scale,
        b_per_sqrt_delta=float(unit.b_m) * scale,
        c11=float(c11),
        c22=float(c22),
        c23=float(c23),
        shear_modulus_pa=youngs_modulus_pa / (2.0 * (1.0 + poisson_ratio)),
        youngs_modulus_pa=youngs_modulus_pa,
        poisson_ratio=poisson_ratio,
    )


@numba.njit(cache=True, inline="always")
def wheel_contact(  # noqa: PLR0917 - numba helper with positional arguments
    delta: float,
    xi_x: float,
    xi_y: float,
    spin: float,
    c_h: float,
    a_d: float,
    b_d: float,
    friction: float,
    shear_modulus: float,
    c11: float,
    c22: float,
    c23: float,
) -> tuple[float, float, float, float, float]:
    """Normal force, patch and creep forces of one wheel at a penetration (numba njit).

    Args:
        delta: Penetration (m); <= 0 means contact lost.
        xi_x: Longitudinal creepage (-).
        xi_y: Lateral creepage (-).
        spin: Spin creepage (1/m).
        c_h: Hertz constant (N/m^1.5).
        a_d: a / sqrt(delta) (m^0.5).
        b_d: b / sqrt(delta) (m^0.5).
        friction: Friction coefficient (-).
        shear_modulus: G (Pa).
        c11: Kalker C11.
        c22: Kalker C22.
        c23: Kalker C23.

    Returns:
        (N, a, b, Fx, Fy): N >= 0 (N), semi-axes (m), creep forces on the wheel (N, Kalker sign).
    """
    if not delta > 0.0:  # also NaN -> no contact
        return 0.0, 0.0, 0.0, 0.0, 0.0
    sd = math.sqrt(delta)
    n = c_h * delta * sd
    a = a_d * sd
    b = b_d * sd
    fx, fy = creep_force_kernel(a, b, n, xi_x, xi_y, spin, friction, shear_modulus, c11, c22, c23)
    return n, a, b, fx, fy


@numba.njit(cache=True, inline="always")
def write_wheel_diag(  # noqa: PLR0917 - numba helper with positional arguments
    diag: npt.NDArray[np.float64],
    k: int,
    n: float,
    xi_x: float,
    xi_y: float,
    spin: float,
    a: float,
    b: float,
    fx: float,
    fy: float,
    f_lateral: float,
    r_c: float,
) -> None:
    """Write one wheel's ``WHEEL_DIAG`` columns from column k (numba njit).

    Args:
        diag: The model's diagnostics.
        k: First column of the wheel (wheel index times WHEEL_DIAG).
        n: Normal force (N).
        xi_x: Longitudinal creepage (-).
        xi_y: Lateral creepage (-).
        spin: Spin creepage (1/m).
        a: Semi-axis along x (m).
        b: Lateral semi-axis (m).
        fx: Longitudinal creep force (N).
        fy: Lateral creep force (N).
        f_lateral: Lateral wheel-rail force, creep + normal-force component (N).
        r_c: Rolling radius at the contact (m).
    """
    diag[k + D_N] = n
    diag[k + D_XI_X] = xi_x
    diag[k + D_XI_Y] = xi_y
    diag[k + D_SPIN] = spin
    diag[k + D_A] = a
    diag[k + D_B] = b
    diag[k + D_FX] = fx
    diag[k + D_FY] = fy
    diag[k + D_FY_TOTAL] = f_lateral
    diag[k + D_RC] = r_c


@numba.njit(cache=True, inline="always")
def flange_contact(  # noqa: PLR0917 - numba helper with positional arguments
    s: float,
    y_rel: float,
    vy_rel: float,
    slide_x: float,
    slide_y: float,
    clearance: float,
    sin_angle: float,
    cos_angle: float,
    stiffness: float,
    damping: float,
    friction: float,
    slide_reg: float,
) -> tuple[float, float, float, float, float]:
    """Flange contact of one wheel: a second, stiff contact on the flange flank (numba njit).

    The flange of the left wheel (s = +1) touches the gauge face of the left rail when the
    wheel's lateral displacement relative to the rail y_rel exceeds the clearance (the flange
    of the right wheel, s = -1, when -y_rel does). The lateral penetration
    u = s y_rel - clearance is taken up by a linear spring-damper for the rail's lateral
    flexibility (the flange's Hertz stiffness is much higher and in series), whose force
    F = k u + c s dy_rel/dt >= 0 is the lateral component of the flange normal force
    N_f = F / sin(beta) with beta the flange angle; on the wheel (frames of docs/conventions.md 3, y
    left, z up) the normal force is N_f (-s sin beta, cos beta) in (y, z): towards the track centre
    and upwards, so that it unloads the tread. The normal force depends on the lateral
    penetration only (the vertical compliance of the flange contact is neglected).

    Friction (Coulomb, regularized): the force -mu N_f v / sqrt(|v|^2 + v_reg^2) opposes the
    wheel's sliding velocity v over the rail at the flange point, in the flank's tangent
    plane: the longitudinal slide (V + x' - s b0 psi' - omega r_f with the flange radius
    r_f > r0, mostly the rolling-radius difference) and the lateral slide along the flank
    (the lateral slide y' - V psi times cos beta; the vertical slide is that of the tread
    contact, nearly zero, and neglected). With the angle of attack of a leading outer wheel
    the lateral friction pushes the flange up the rail: at pure lateral sliding
    Y/Q = (tan beta - mu) / (1 + mu tan beta) (Nadal's limit).

    Args:
        s: +1 left wheel, -1 right wheel.
        y_rel: Lateral displacement of the wheel relative to the rail (m, + left).
        vy_rel: Its rate (m/s).
        slide_x: Longitudinal sliding velocity of the wheel over the rail at the flange (m/s).
        slide_y: Lateral sliding velocity in the wheelset's frame (m/s): y' - V psi + ...
        clearance: Flange clearance (m), > 0.
        sin_angle: sin(beta) of the flange angle beta (-).
        cos_angle: cos(beta) (-).
        stiffness: Lateral contact stiffness k (N/m).
        damping: Lateral contact damping c (N s/m).
        friction: Friction coefficient mu of the flange contact (-).
        slide_reg: Regularization velocity v_reg of the friction (m/s), > 0.

    Returns:
        (N_f, Fx, Fy, Fz, u): normal force (N, >= 0), the flange contact's force on the wheel
        (x, y, z in N) and the lateral penetration u (m; < 0 without contact).
    """
    pen = s * y_rel - clearance
    if not pen > 0.0:  # also NaN -> no flange contact
        return 0.0, 0.0, 0.0, 0.0, pen
    f_lat = stiffness * pen + damping * s * vy_rel
    if not f_lat > 0.0:  # the flange is leaving the rail faster than the spring relaxes
        return 0.0, 0.0, 0.0, 0.0, pen
    n = f_lat / sin_angle
    fy = -s * f_lat
    fz = n * cos_angle
    v_t = slide_y * cos_angle  # along the flank tangent (0, cos beta, s sin beta)
    mag = math.sqrt(slide_x * slide_x + v_t * v_t + slide_reg * slide_reg)
    fx = -friction * n * slide_x / mag
    f_t = -friction * n * v_t / mag
    fy += f_t * cos_angle
    fz += f_t * s * sin_angle
    return n, fx, fy, fz, pen
