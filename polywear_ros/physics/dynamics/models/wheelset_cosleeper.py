"""Model ``wheelset_cosleeper``: one rigid wheelset on a co-running sleeper (seed 3.3, 6.2).

Seed Tables 3-1 and 6-1 (config/wheelset_table3_1.yaml, config/wheelset_table6_1.yaml). A rigid
wheelset (longitudinal x, lateral y, vertical z, roll, yaw, rolling angle) is guided by primary
springs and dampers at the axle ends (half spacing d) to a frame held at its static place with
the preload applied; it runs at the speed V on a sleeper (lateral, vertical, roll) that follows
it on ballast springs and dampers. Wheel ids "1L" (y = +b0) and "1R" (y = -b0).

Coordinates are displacements from the static position on a perfect track (frames of
docs/conventions.md 3: x forward, y left, z up; roll about +x lifts the left side; yaw about +z; the
wheel spins about +y with omega = V / r0 in pure rolling). At that position the primary springs
carry the preload P, each contact N0 = m g / 2 + P and the ballast N_L + N_R + m_s g, so only the
changes appear in the equations. The sleeper lies below the contact: its weight goes to the ballast
and does not add to N.

Contact of wheel s (s = +1 left, -1 right; docs/conventions.md 7), with y_rel = y_w + r0 roll_w -
y_s - y_irr the lateral wheel-rail displacement, gamma the conicity and dr the OOR at theta = phi
mod 2 pi:

    r_c   = r0 + dr + s gamma y_rel
    delta = (z_s + s b0 roll_s + z_irr) - (z_w + s b0 roll_w) + (r_c - r0) + delta_0
    xi_x  = (V + dx_w/dt - s b0 (dpsi/dt + V kappa) - omega r_c) / V
    xi_y  = (dy_w/dt + r0 droll_w/dt - dy_s/dt) / V - psi
    spin  = sin(-s gamma) / r_c + (dpsi/dt + V kappa) / V

(the spin about the upward contact normal, contact angle -s gamma in the z-up frame), with
the normal force N vertical and its lateral component -s gamma N on the wheel (first order in
gamma; this, with the gamma y_rel term of delta, makes the normal contact conservative). The
creep forces Fx, Fy act at the contact point r_c below the axle (torque -r_c Fx about y,
r0 Fy about x). kappa = 1/R is the track curvature (> 0 for a left-hand curve); a curve adds the
unbalanced lateral force -m (V^2 kappa - sign(kappa) g cant / (2 b0)) on the wheelset, a
steady-state term: the cant raises the outer rail (the right one in a left-hand curve, the left
one in a right-hand curve), so gravity in the canted track frame pulls towards the curve centre,
+y in a left-hand and -y in a right-hand curve (frames of docs/conventions.md 3), against the
centrifugal force -m V^2 kappa. A left- and a right-hand curve of the same radius and cant mirror
each other. No flange contact in this model (the locomotive's is in
:func:`polywear_ros.physics.dynamics.wheel_rail.flange_contact`).
A traction torque acts on the axle, whose inertia includes the motor's (reflected to the axle).

Varying speed (docs/decisions.md D23): within one ``run`` call the vehicle may accelerate at a
constant a = p[P_ACCEL], V(t) = V0 + a t, and the contacts are at x_c(t) = x0 + V0 t + a t^2 / 2;
V(t) replaces V in every creepage, in the yaw rate dpsi/dt + V kappa and in the curve's
centrifugal term m V(t)^2 kappa. The coordinates are relative to the frame that moves with the
vehicle at V(t) (the primary suspension's frame stands for the vehicle), so Newton's second law
in that non-inertial frame adds the d'Alembert force -m a to the wheelset's longitudinal
equation:

    m (d^2x_w/dt^2) = sum Fx + F_primary,x - m a          (only with the longitudinal freedom)
    Iyy (domega/dt) = T - sum r_c Fx

(the sleeper co-runs without a longitudinal freedom). The spin needs no extra term: omega follows
V(t) / r0 through the creep force, which the drive torque T supplies
(:func:`polywear_ros.physics.dynamics.simulate` adds T_a = r0 M a + Iyy a / r0 per axle, M the
vehicle mass per axle 2 N0 / g that the preload stands for). The longitudinal axle-box
acceleration in the diagnostics is the inertial one, a + d^2x/dt^2 (an accelerometer's).

Wheelset imbalance (optional, docs/decisions.md D60; ``wheelset.imbalance_kg_m`` U = m_u e and
``wheelset.imbalance_phase_rad``, both 0 by default): a mass offset turning with the wheelset
adds its centrifugal force to the wheelset's vertical and longitudinal force balances,

    m (d^2z_w/dt^2) = sum (N - N0) + F_primary,z + U omega^2 sin(phi + phase)
    m (d^2x_w/dt^2) = sum Fx + F_primary,x - m a - U omega^2 cos(phi + phase)

(z up; :func:`imbalance_force`): an order-1 forcing in the rolling angle phi. It has no lateral
component (the offset lies in the wheel plane) and no moment (at the wheelset's centre). With
U = 0 the term is skipped, so every result without imbalance is unchanged bit for bit. The
flexible models that share the rigid wheelset (``wheelset_flexible``,
``wheelset_flexible_track``) take the same parameters.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.physics.dynamics.integrator import rk4_loop
from polywear_ros.physics.dynamics.parameters import (
    CONTACT_SPECS,
    GRAVITY_SPECS,
    N_HEAD,
    P_ACCEL,
    P_B0,
    P_CH,
    P_DELTA0,
    P_GAMMA,
    P_IRR_DX,
    P_IRR_X0,
    P_N0,
    P_R0,
    P_TORQUE,
    P_V,
    OptionSpec,
    ParameterSpec,
    contact_forces,
    contact_from_parameters,
    run_position,
    run_speed,
    validate_parameters,
)
from polywear_ros.physics.dynamics.registry import (
    Curve,
    DynamicsModel,
    register_model,
)
from polywear_ros.physics.dynamics.tables import periodic_interp, track_interp
from polywear_ros.physics.dynamics.wheel_rail import (
    BOX_ACC_X,
    BOX_ACC_Y,
    BOX_ACC_Z,
    BOX_DIAG,
    WHEEL_DIAG,
    ContactSetup,
    write_wheel_diag,
)

__all__ = [
    "BALLAST_SPECS",
    "DRIVE_SPECS",
    "LONGITUDINAL_OPTION",
    "NAME",
    "PARAMETER_SPECS",
    "SLEEPER_SPECS",
    "WHEELSET_SPECS",
    "WheelsetCosleeper",
    "add_wheel_forces",
    "build",
    "curve_force",
    "imbalance_force",
    "mechanical_energy",
    "pack_rigid_wheelset",
    "rigid_spin_inertia_kgm2",
    "rigid_vehicle_mass_per_axle_kg",
    "rigid_wheelset_motion",
    "static_wheel_load_n",
]

NAME = "wheelset_cosleeper"
WHEEL_IDS = ("1L", "1R")

# State layout: positions then velocities.
X_W, Y_W, Z_W, ROLL_W, YAW_W, Y_S, Z_S, ROLL_S, PHI = range(9)
NQ = 9
N_STATE = 2 * NQ
OMEGA = NQ + PHI  # spin rate (rad/s), the velocity of the rolling angle
N_DIAG = 2 * WHEEL_DIAG + 2 * BOX_DIAG

# Parameter vector layout: the shared head (parameters.py), the rigid wheelset's slots (shared
# with the flexible models), then the co-running sleeper's.
(
    P_D,
    P_MW,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_KX,
    P_KY,
    P_KZ,
    P_CX,
    P_CY,
    P_CZ,
    P_KAPPA,
    P_FY_CURVE,
    P_LONG,
    P_IMBALANCE,
    P_IMBALANCE_PHASE,
) = range(N_HEAD, N_HEAD + 16)
N_WHEELSET_PARAM = N_HEAD + 16
(P_MS, P_ISXX, P_KBY, P_KBZ, P_KBR, P_CBY, P_CBZ, P_CBR) = range(
    N_WHEELSET_PARAM, N_WHEELSET_PARAM + 8
)
N_PARAM = N_WHEELSET_PARAM + 8

# The rigid wheelset on its primary suspension (also the flexible models' wheelset).
WHEELSET_SPECS: dict[str, ParameterSpec] = {
    **GRAVITY_SPECS,
    "wheelset.mass_kg": ParameterSpec("kg", inclusive=False),
    "wheelset.radius_m": ParameterSpec("m", inclusive=False),
    "wheelset.ixx_kgm2": ParameterSpec("kg m^2", inclusive=False),
    "wheelset.iyy_kgm2": ParameterSpec("kg m^2", inclusive=False),
    "wheelset.izz_kgm2": ParameterSpec("kg m^2", inclusive=False),
    "wheelset.contact_half_spacing_m": ParameterSpec("m", inclusive=False),
    "primary.preload_n": ParameterSpec("N"),
    "primary.half_spacing_m": ParameterSpec("m", inclusive=False),
    "primary.kx_npm": ParameterSpec("N/m"),
    "primary.ky_npm": ParameterSpec("N/m"),
    "primary.kz_npm": ParameterSpec("N/m"),
    "primary.cx_nspm": ParameterSpec("N s/m"),
    "primary.cy_nspm": ParameterSpec("N s/m"),
    "primary.cz_nspm": ParameterSpec("N s/m"),
    # optional (docs/decisions.md D60): 0 is the balanced wheelset of every existing result
    "wheelset.imbalance_kg_m": ParameterSpec("kg m", default=0.0),
    "wheelset.imbalance_phase_rad": ParameterSpec("rad", -math.inf, inclusive=False, default=0.0),
}
SLEEPER_SPECS: dict[str, ParameterSpec] = {
    "sleeper.mass_kg": ParameterSpec("kg", inclusive=False),
    "sleeper.ixx_kgm2": ParameterSpec("kg m^2", inclusive=False),
}
BALLAST_SPECS: dict[str, ParameterSpec] = {
    "ballast.ky_npm": ParameterSpec("N/m"),
    "ballast.kz_npm": ParameterSpec("N/m", inclusive=False),
    "ballast.kroll_nmprad": ParameterSpec("N m/rad"),
    "ballast.cy_nspm": ParameterSpec("N s/m"),
    "ballast.cz_nspm": ParameterSpec("N s/m"),
    "ballast.croll_nmsprad": ParameterSpec("N m s/rad"),
}
DRIVE_SPECS: dict[str, ParameterSpec] = {"drive.motor_inertia_kgm2": ParameterSpec("kg m^2")}
PARAMETER_SPECS: dict[str, ParameterSpec] = {
    **WHEELSET_SPECS,
    **SLEEPER_SPECS,
    **BALLAST_SPECS,
    **CONTACT_SPECS,
    **DRIVE_SPECS,
}
LONGITUDINAL_OPTION = {"options.longitudinal_dof": OptionSpec(True, (True, False), "true/false")}


@numba.njit(cache=True, inline="always")
def curve_force(p: npt.NDArray[np.float64], speed: float) -> float:
    """Unbalanced lateral curve force on the rigid wheelset at the speed V(t) (N; numba).

    -m (V(t)^2 kappa - sign(kappa) g cant / (2 b0)): the packed value at p[P_V] corrected by
    -m (V(t)^2 - V^2) kappa (exactly the packed value at constant speed).

    Args:
        p: Parameter vector (head and rigid-wheelset slots).
        speed: V(t) (m/s).

    Returns:
        The lateral force (N).
    """
    return p[P_FY_CURVE] - p[P_MW] * (speed * speed - p[P_V] * p[P_V]) * p[P_KAPPA]


@numba.njit(cache=True, inline="always")
def imbalance_force(p: npt.NDArray[np.float64], phi: float, omega: float) -> tuple[float, float]:
    """Rotating centrifugal force of the wheelset imbalance (N; numba; docs/decisions.md D60).

    A mass m_u at the eccentricity e from the axle (imbalance U = m_u e, kg m, slot
    P_IMBALANCE) turns with the wheelset about +y; its angular position, measured from the
    rearward horizontal (-x) towards up (+z), is phi + phase (phi the rolling angle, phase the
    slot P_IMBALANCE_PHASE), so the centrifugal force U omega^2 along it acts on the axle with

        Fz = U omega^2 sin(phi + phase),    Fx = -U omega^2 cos(phi + phase)

    (the force turns with the wheel: forward rolling, omega > 0 about +y, moves a point at the
    front of the wheel down). omega is the spin rate of the state (V / r0 in pure rolling,
    within the creepage, about 1e-4). The force acts at the wheelset's centre (a static
    imbalance: no roll or yaw moment) and is an order-1 forcing in the rolling angle. The
    offset mass's weight torque m_u g e about the axle and its tangential term U domega/dt are
    neglected: the weight torque is U g about the axle (a spin-rate fluctuation of
    U g / (Iyy omega) rad/s, 1e-4 of omega's creepage-level ripple for U = 0.1 kg m), and the
    offset mass itself is part of ``wheelset.mass_kg``.

    Args:
        p: Parameter vector (rigid-wheelset slots).
        phi: Rolling angle (rad).
        omega: Spin rate (rad/s).

    Returns:
        (Fx, Fz) on the wheelset (N); exactly (0, 0) without imbalance.
    """
    u = p[P_IMBALANCE]
    if u == 0.0:
        return 0.0, 0.0
    f_c = u * omega * omega
    angle = phi + p[P_IMBALANCE_PHASE]
    return -f_c * math.cos(angle), f_c * math.sin(angle)


@numba.njit(cache=True, inline="always")
def add_wheel_forces(  # noqa: PLR0917 - numba helper with positional arguments
    forces: tuple[float, float, float, float, float, float],
    s: float,
    n: float,
    fx: float,
    f_lateral: float,
    r_c: float,
    p: npt.NDArray[np.float64],
) -> tuple[float, float, float, float, float, float]:
    """The rigid wheelset's force sums plus one wheel's contact forces (numba njit).

    The normal force counts from its static value N0 (carried by the reference state); it acts
    at s b0 across, the creep forces at r_c below the axle (module docstring).

    Args:
        forces: (Fx, Fy, Fz, Mx, My, Mz) on the wheelset so far (N, N m).
        s: +1 left wheel, -1 right wheel.
        n: Normal force (N).
        fx: Longitudinal creep force (N).
        f_lateral: Lateral wheel-rail force (N).
        r_c: Rolling radius at the contact (m).
        p: Parameter vector (head slots).

    Returns:
        The new sums.
    """
    fx_w, fy_w, fz_w, mx_w, my_w, mz_w = forces
    b0 = p[P_B0]
    return (
        fx_w + fx,
        fy_w + f_lateral,
        fz_w + (n - p[P_N0]),
        mx_w + (s * b0 * n + p[P_R0] * f_lateral),
        my_w - r_c * fx,
        mz_w - s * b0 * fx,
    )


@numba.njit(cache=True, inline="always")
def rigid_wheelset_motion(  # noqa: PLR0917 - numba helper with positional arguments
    forces: tuple[float, float, float, float, float, float],
    y: npt.NDArray[np.float64],
    nq: int,
    phi: int,
    p: npt.NDArray[np.float64],
    dydt: npt.NDArray[np.float64],
    diag: npt.NDArray[np.float64],
) -> None:
    """Primary suspension, accelerations and axle-box diagnostics of the rigid wheelset (njit).

    The primary springs and dampers at the axle ends (half spacing d, frame held at its static
    place) and the imbalance's rotating force (:func:`imbalance_force`, nothing when the
    imbalance is 0) add to the contact force sums; the wheelset's accelerations (x only with the
    longitudinal freedom, with the d'Alembert force -m a of the frame moving at V(t)) and its
    spin acceleration My / Iyy go into dydt, the axle boxes' (inertial, a included) accelerations
    into their BOX_DIAG columns after the two wheels'.

    Args:
        forces: (Fx, Fy, Fz, Mx, My, Mz) on the wheelset from the contacts and the curve (N, N m).
        y: State; the wheelset's x, y, z, roll, yaw are positions 0..4, their rates at nq + 0..4.
        nq: Number of positions of the model.
        phi: Position index of the rolling angle (the spin rate is at nq + phi).
        p: Parameter vector (head and rigid-wheelset slots).
        dydt: Output, the state derivative.
        diag: Output, the diagnostics.
    """
    fx_w, fy_w, fz_w, mx_w, my_w, mz_w = forces
    vx = y[nq + X_W]
    vy = y[nq + Y_W]
    vz = y[nq + Z_W]
    vroll = y[nq + ROLL_W]
    vyaw = y[nq + YAW_W]
    d = p[P_D]
    kx = p[P_KX]
    cx = p[P_CX]
    kz = p[P_KZ]
    cz = p[P_CZ]
    fy_w -= 2.0 * (p[P_KY] * y[Y_W] + p[P_CY] * vy)
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        fbx = -kx * (y[X_W] - s * d * y[YAW_W]) - cx * (vx - s * d * vyaw)
        fbz = -kz * (y[Z_W] + s * d * y[ROLL_W]) - cz * (vz + s * d * vroll)
        fx_w += fbx
        fz_w += fbz
        mz_w -= s * d * fbx
        mx_w += s * d * fbz
    if p[P_IMBALANCE] != 0.0:  # skipped without imbalance: the sums stay bit for bit
        fx_u, fz_u = imbalance_force(p, y[phi], y[nq + phi])
        fx_w += fx_u
        fz_w += fz_u
    ax = (fx_w / p[P_MW] - p[P_ACCEL]) * p[P_LONG]  # d'Alembert -m a of the moving frame
    ay = fy_w / p[P_MW]
    az = fz_w / p[P_MW]
    aroll = mx_w / p[P_IXX]
    ayaw = mz_w / p[P_IZZ]
    dydt[nq + X_W] = ax
    dydt[nq + Y_W] = ay
    dydt[nq + Z_W] = az
    dydt[nq + ROLL_W] = aroll
    dydt[nq + YAW_W] = ayaw
    dydt[nq + phi] = my_w / p[P_IYY]
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        k = 2 * WHEEL_DIAG + w * BOX_DIAG
        diag[k + BOX_ACC_X] = ax - s * d * ayaw + p[P_ACCEL]  # inertial: the frame's a too
        diag[k + BOX_ACC_Y] = ay
        diag[k + BOX_ACC_Z] = az + s * d * aroll


@numba.njit(cache=True)
def rhs(  # noqa: PLR0917 - the integrator's stable signature
    t: float,
    y: npt.NDArray[np.float64],
    p: npt.NDArray[np.float64],
    irr: npt.NDArray[np.float64],
    oor: npt.NDArray[np.float64],
    dydt: npt.NDArray[np.float64],
    diag: npt.NDArray[np.float64],
) -> None:
    """Right-hand side of the wheelset on a co-running sleeper (numba njit).

    Args:
        t: Time (s).
        y: State (18,): x, y, z, roll, yaw of the wheelset, y, z, roll of the sleeper, the
            rolling angle phi, then their rates (the last is the spin rate omega).
        p: Parameter vector (layout P_* of this module).
        irr: Track table (4, M) (:mod:`polywear_ros.physics.dynamics.tables`).
        oor: OOR table (2, N), rows "1L", "1R".
        dydt: Output, the state derivative (18,).
        diag: Output (26,): WHEEL_DIAG columns per wheel, then BOX_DIAG per axle end (L, R).
    """
    V = run_speed(p, t)
    r0 = p[P_R0]
    b0 = p[P_B0]
    gamma = p[P_GAMMA]
    sin_g = math.sin(gamma)
    xc = run_position(p, t)
    vx = y[NQ + X_W]
    vy = y[NQ + Y_W]
    vroll = y[NQ + ROLL_W]
    vys = y[NQ + Y_S]
    omega = y[OMEGA]
    yaw_total = y[NQ + YAW_W] + V * p[P_KAPPA]
    # Wheelset (Fx, Fy, Fz, Mx, My, Mz) and sleeper force/moment sums.
    forces = (0.0, curve_force(p, V), 0.0, 0.0, p[P_TORQUE], 0.0)
    fy_s = 0.0
    fz_s = 0.0
    mx_s = 0.0
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        z_irr, _ = track_interp(irr, w, xc, p[P_IRR_X0], p[P_IRR_DX])
        y_irr, _ = track_interp(irr, 2 + w, xc, p[P_IRR_X0], p[P_IRR_DX])
        dr = periodic_interp(oor, w, y[PHI])
        y_rel = y[Y_W] + r0 * y[ROLL_W] - y[Y_S] - y_irr
        dr_c = dr + s * gamma * y_rel
        r_c = r0 + dr_c
        delta = (
            y[Z_S] + s * b0 * y[ROLL_S] + z_irr - y[Z_W] - s * b0 * y[ROLL_W] + dr_c + p[P_DELTA0]
        )
        xi_x = (V + vx - s * b0 * yaw_total - omega * r_c) / V
        xi_y = (vy + r0 * vroll - vys) / V - y[YAW_W]
        spin = -s * sin_g / r_c + yaw_total / V
        n, a, b, fx, fy = contact_forces(p, delta, xi_x, xi_y, spin)
        f_lat = fy - s * gamma * n
        forces = add_wheel_forces(forces, s, n, fx, f_lat, r_c, p)
        fy_s -= f_lat
        fz_s -= n - p[P_N0]
        mx_s -= s * b0 * n
        write_wheel_diag(diag, w * WHEEL_DIAG, n, xi_x, xi_y, spin, a, b, fx, fy, f_lat, r_c)
    # Ballast under the sleeper.
    fy_s -= p[P_KBY] * y[Y_S] + p[P_CBY] * vys
    fz_s -= p[P_KBZ] * y[Z_S] + p[P_CBZ] * y[NQ + Z_S]
    mx_s -= p[P_KBR] * y[ROLL_S] + p[P_CBR] * y[NQ + ROLL_S]
    for m in range(NQ):
        dydt[m] = y[NQ + m]
    rigid_wheelset_motion(forces, y, NQ, PHI, p, dydt, diag)
    dydt[NQ + Y_S] = fy_s / p[P_MS]
    dydt[NQ + Z_S] = fz_s / p[P_MS]
    dydt[NQ + ROLL_S] = mx_s / p[P_ISXX]


@numba.njit(cache=True)
def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):  # noqa: PLR0917 - as rk4_loop
    """This model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
    return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)


@dataclass(frozen=True, eq=False)
class WheelsetCosleeper(DynamicsModel):
    """A built ``wheelset_cosleeper`` model (parameters validated, contact constants computed).

    Attributes:
        parameters: Validated parameters by dotted key (SI, see config/wheelset_table3_1.yaml).
        longitudinal_dof: Whether the longitudinal wheelset freedom is active.
        contact: Hertz/Kalker constants of the wheel-rail pair.
        source: Where the parameters came from (a file name or "<dict>").
        name: "wheelset_cosleeper".
        wheel_ids: ("1L", "1R").
    """

    parameters: Mapping[str, float]
    longitudinal_dof: bool
    contact: ContactSetup
    source: str = "<dict>"
    name: str = NAME
    wheel_ids: tuple[str, ...] = WHEEL_IDS
    n_state: int = N_STATE
    n_diag: int = N_DIAG
    rolling_angle_index: tuple[int, ...] = (PHI, PHI)
    spin_rate_index: int = OMEGA
    n_param: ClassVar[int] = N_PARAM

    # The module's kernels (numba dispatchers are descriptors: staticmethod keeps them unbound).
    rhs = staticmethod(rhs)
    run = staticmethod(run)

    @property
    def static_normal_force_n(self) -> float:
        """Static normal force of each wheel N0 = m g / 2 + P (N)."""
        return static_wheel_load_n(self.parameters)

    @property
    def vehicle_mass_per_axle_kg(self) -> float:
        """The vehicle mass the wheelset carries, 2 N0 / g (kg): the preload stands for it."""
        return rigid_vehicle_mass_per_axle_kg(self.parameters)

    @property
    def spin_inertia_kgm2(self) -> float:
        """Axle spin inertia Iyy plus the reflected motor inertia (kg m^2)."""
        return rigid_spin_inertia_kgm2(self.parameters)

    def rebuild_items(self) -> dict[str, Any]:
        """The parameters and the longitudinal option as dotted keys."""
        return {**self.parameters, "options.longitudinal_dof": self.longitudinal_dof}

    def pack_parameters(self, p: npt.NDArray[np.float64], curve: Curve | None) -> None:
        """The rigid wheelset's slots (:func:`pack_rigid_wheelset`), then the sleeper's.

        Args:
            p: The vector, head filled.
            curve: Steady curve, or None for straight track.
        """
        q = self.parameters
        pack_rigid_wheelset(p, q, curve, longitudinal_dof=self.longitudinal_dof)
        p[P_MS] = q["sleeper.mass_kg"]
        p[P_ISXX] = q["sleeper.ixx_kgm2"]
        p[P_KBY] = q["ballast.ky_npm"]
        p[P_KBZ] = q["ballast.kz_npm"]
        p[P_KBR] = q["ballast.kroll_nmprad"]
        p[P_CBY] = q["ballast.cy_nspm"]
        p[P_CBZ] = q["ballast.cz_nspm"]
        p[P_CBR] = q["ballast.croll_nmsprad"]

    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]:
        """Static position with pure rolling (omega = V / r0), the equilibrium's start guess."""
        y = np.zeros(N_STATE)
        y[OMEGA] = speed_mps / self.parameters["wheelset.radius_m"]
        return y

    def equilibrium_unknowns(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """State indices solved for at equilibrium and the derivative indices set to zero.

        Returns:
            (unknowns, residuals): the positions (not the rolling angle) and omega; the
            accelerations and the spin acceleration (x omitted without the longitudinal DOF).
        """
        pos = [X_W, Y_W, Z_W, ROLL_W, YAW_W, Y_S, Z_S, ROLL_S]
        if not self.longitudinal_dof:
            pos.remove(X_W)
        unknowns = np.array([*pos, OMEGA], dtype=np.intp)
        residuals = np.array([NQ + i for i in pos] + [OMEGA], dtype=np.intp)
        return unknowns, residuals

    def linear_state_indices(self) -> npt.NDArray[np.intp]:
        """State indices of the linearization: all but the rolling angle.

        The rolling angle enters only through dr(theta) and is the time base of the OOR input.
        """
        idx = [i for i in range(N_STATE) if i != PHI]
        if not self.longitudinal_dof:
            idx.remove(X_W)
            idx.remove(NQ + X_W)
        return np.array(idx, dtype=np.intp)

    def axle_end_ids(self) -> tuple[str, ...]:
        """Axle-end (axle box) ids in diagnostic order, named after their wheel."""
        return WHEEL_IDS

    def imbalance_slots(self) -> tuple[int, int]:
        """The rigid wheelset's imbalance slots (P_IMBALANCE, P_IMBALANCE_PHASE)."""
        return (P_IMBALANCE, P_IMBALANCE_PHASE)


def static_wheel_load_n(q: Mapping[str, float]) -> float:
    """Static normal force of each wheel of the rigid wheelset N0 = m g / 2 + P (N).

    Args:
        q: Validated parameters (WHEELSET_SPECS).

    Returns:
        N0 (N).
    """
    return q["wheelset.mass_kg"] * q["gravity_mps2"] / 2.0 + q["primary.preload_n"]


def rigid_vehicle_mass_per_axle_kg(q: Mapping[str, float]) -> float:
    """Vehicle mass per axle of the rigid wheelset's models, M = 2 N0 / g (kg).

    The static wheel loads N0 = m g / 2 + P stand for the vehicle (the preload P is the weight
    of the vehicle above the primary suspension), so the vehicle's mass per axle is 2 N0 / g.

    Args:
        q: Validated parameters (WHEELSET_SPECS).

    Returns:
        M (kg).
    """
    return 2.0 * static_wheel_load_n(q) / q["gravity_mps2"]


def rigid_spin_inertia_kgm2(q: Mapping[str, float]) -> float:
    """Spin inertia of the rigid wheelset with the reflected motor inertia (kg m^2).

    Args:
        q: Validated parameters (``wheelset.iyy_kgm2``, ``drive.motor_inertia_kgm2``).

    Returns:
        Iyy + I_motor (kg m^2), the P_IYY slot.
    """
    return q["wheelset.iyy_kgm2"] + q["drive.motor_inertia_kgm2"]


def pack_rigid_wheelset(
    p: npt.NDArray[np.float64],
    q: Mapping[str, float],
    curve: Curve | None,
    *,
    longitudinal_dof: bool,
) -> None:
    """Fill the rigid wheelset's slots (P_D .. P_LONG) of a parameter vector in place.

    A curve of curvature kappa = 1 / R adds the unbalanced lateral force
    -m (V^2 kappa - sign(kappa) g cant / (2 b0)) (module docstring).

    Args:
        p: The vector, head filled (the speed and b0 are read from it).
        q: Validated parameters (WHEELSET_SPECS and ``drive.motor_inertia_kgm2``).
        curve: Steady curve, or None for straight track.
        longitudinal_dof: Whether the longitudinal freedom is active.
    """
    p[P_D] = q["primary.half_spacing_m"]
    p[P_MW] = q["wheelset.mass_kg"]
    p[P_IXX] = q["wheelset.ixx_kgm2"]
    p[P_IYY] = rigid_spin_inertia_kgm2(q)
    p[P_IZZ] = q["wheelset.izz_kgm2"]
    p[P_KX] = q["primary.kx_npm"]
    p[P_KY] = q["primary.ky_npm"]
    p[P_KZ] = q["primary.kz_npm"]
    p[P_CX] = q["primary.cx_nspm"]
    p[P_CY] = q["primary.cy_nspm"]
    p[P_CZ] = q["primary.cz_nspm"]
    if curve is not None:
        speed = p[P_V]
        kappa = 1.0 / curve.radius_m
        # the cant tilts gravity towards the curve centre: +y left-hand, -y right-hand
        cant_dir = math.copysign(curve.cant_m / (2.0 * p[P_B0]), kappa)
        a_unb = speed**2 * kappa - q["gravity_mps2"] * cant_dir
        p[P_KAPPA] = kappa
        p[P_FY_CURVE] = -q["wheelset.mass_kg"] * a_unb
    p[P_LONG] = 1.0 if longitudinal_dof else 0.0
    p[P_IMBALANCE] = q["wheelset.imbalance_kg_m"]
    p[P_IMBALANCE_PHASE] = q["wheelset.imbalance_phase_rad"]


def mechanical_energy(
    model: WheelsetCosleeper, state: npt.ArrayLike, p: npt.NDArray[np.float64]
) -> npt.NDArray[np.float64]:
    """Mechanical energy of the vibration about the static state (J), for the energy test.

    Kinetic energy (translations, roll, yaw, the spin about its static rate omega0 = V / r0 as
    (1/2) Iyy (omega^2 - omega0^2)), spring energy of the primary suspension and ballast, the
    Hertz potential 0.4 C_H delta^2.5 per wheel minus its static part, and the potential of the
    constant forces held in the static state (N0 per wheel on the wheelset and its reaction on the
    sleeper). Valid for a perfect track, round wheels and no curve; conserved when all damping and
    the friction are zero.

    Args:
        model: The model.
        state: States, shape (..., 18).
        p: The parameter vector of the run.

    Returns:
        Energy (J), shape of ``state`` without its last axis.
    """
    y = np.asarray(state, dtype=np.float64)
    q = y[..., :NQ]
    v = y[..., NQ:]
    ke = 0.5 * p[P_MW] * (v[..., X_W] ** 2 * p[P_LONG] + v[..., Y_W] ** 2 + v[..., Z_W] ** 2)
    ke += 0.5 * p[P_IXX] * v[..., ROLL_W] ** 2 + 0.5 * p[P_IZZ] * v[..., YAW_W] ** 2
    omega0 = p[P_V] / p[P_R0]
    ke += 0.5 * p[P_IYY] * (v[..., PHI] ** 2 - omega0**2)
    ke += 0.5 * p[P_MS] * (v[..., Y_S] ** 2 + v[..., Z_S] ** 2)
    ke += 0.5 * p[P_ISXX] * v[..., ROLL_S] ** 2
    d = p[P_D]
    pe = 0.0 * ke
    for s in (1.0, -1.0):
        pe = pe + 0.5 * p[P_KX] * (q[..., X_W] - s * d * q[..., YAW_W]) ** 2
        pe = pe + 0.5 * p[P_KZ] * (q[..., Z_W] + s * d * q[..., ROLL_W]) ** 2
        pe = pe + 0.5 * p[P_KY] * q[..., Y_W] ** 2
        y_rel = q[..., Y_W] + p[P_R0] * q[..., ROLL_W] - q[..., Y_S]
        delta = (
            q[..., Z_S]
            + s * p[P_B0] * q[..., ROLL_S]
            - q[..., Z_W]
            - s * p[P_B0] * q[..., ROLL_W]
            + s * p[P_GAMMA] * y_rel
            + p[P_DELTA0]
        )
        dpos = np.maximum(delta, 0.0)
        pe = pe + 0.4 * p[P_CH] * (dpos**2.5 - p[P_DELTA0] ** 2.5)
    pe = pe + 0.5 * p[P_KBY] * q[..., Y_S] ** 2 + 0.5 * p[P_KBZ] * q[..., Z_S] ** 2
    pe = pe + 0.5 * p[P_KBR] * q[..., ROLL_S] ** 2
    # Constant forces: -2 N0 on the wheelset (weight + preload), +2 N0 on the sleeper.
    pe = pe + 2.0 * p[P_N0] * (q[..., Z_W] - q[..., Z_S])
    return np.asarray(ke + pe)


def build(
    section: Mapping[str, Any], source: str = "<dict>", *, model: str = NAME
) -> WheelsetCosleeper:
    """Build the model from its ``dynamics`` parameter section.

    Args:
        section: The mapping under ``dynamics`` (nested or dotted keys, see the config files).
        source: File name for error messages.
        model: Model name for error messages (a model built on this one names itself).

    Returns:
        The model.

    Raises:
        ConfigError: A missing, unknown or out-of-range parameter.
    """
    values, options = validate_parameters(
        section, source, model, PARAMETER_SPECS, LONGITUDINAL_OPTION
    )
    return WheelsetCosleeper(
        parameters=values,
        longitudinal_dof=options["options.longitudinal_dof"],
        contact=contact_from_parameters(values),
        source=source,
    )


register_model(NAME, build)
