"""Model ``wheelset_cosleeper``: one rigid wheelset on a co-running sleeper (seed 3.3, 6.2).

Seed Tables 3-1 and 6-1 (config/wheelset_table3_1.yaml, config/wheelset_table6_1.yaml). A rigid
wheelset (longitudinal x, lateral y, vertical z, roll, yaw, rolling angle) is guided by primary
springs and dampers at the axle ends (half spacing d) to a frame held at its static place with
the preload applied; it runs at the speed V on a sleeper (lateral, vertical, roll) that follows
it on ballast springs and dampers. Wheel ids "1L" (y = +b0) and "1R" (y = -b0).

Coordinates are displacements from the static position on a perfect track (MODELS.md frames: x
forward, y left, z up; roll about +x lifts the left side; yaw about +z; the wheel spins about +y
with omega = V / r0 in pure rolling). At that position the primary springs carry the preload P,
each contact N0 = m g / 2 + P and the ballast N_L + N_R + m_s g, so only the changes appear in
the equations. The sleeper lies below the contact: its weight goes to the ballast and does not
add to N.

Contact of wheel s (s = +1 left, -1 right; MODELS.md), with y_rel = y_w + r0 roll_w - y_s - y_irr
the lateral wheel-rail displacement, gamma the conicity and dr the OOR at theta = phi mod 2 pi:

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
+y in a left-hand and -y in a right-hand curve (MODELS.md frames), against the centrifugal
force -m V^2 kappa. A left- and a right-hand curve of the same radius and cant mirror each other.
No flange contact in this model (the locomotive's is in
:func:`polywear_ros.physics.dynamics.wheel_rail.flange_contact`).
A traction torque acts on the axle, whose inertia includes the motor's (reflected to the axle).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import Any

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError
from polywear_ros.physics.dynamics.integrator import rk4_loop
from polywear_ros.physics.dynamics.registry import Curve, nest_parameters, register_model
from polywear_ros.physics.dynamics.tables import periodic_interp, track_interp
from polywear_ros.physics.dynamics.wheel_rail import (
    BOX_DIAG,
    WHEEL_DIAG,
    ContactSetup,
    contact_setup,
    wheel_contact,
)

__all__ = ["NAME", "PARAMETER_SPECS", "WheelsetCosleeper", "build", "mechanical_energy"]

NAME = "wheelset_cosleeper"
WHEEL_IDS = ("1L", "1R")

# State layout: positions then velocities.
X_W, Y_W, Z_W, ROLL_W, YAW_W, Y_S, Z_S, ROLL_S, PHI = range(9)
NQ = 9
N_STATE = 2 * NQ
OMEGA = NQ + PHI  # spin rate (rad/s), the velocity of the rolling angle
N_DIAG = 2 * WHEEL_DIAG + 2 * BOX_DIAG

# Parameter vector layout.
(
    P_V,
    P_R0,
    P_B0,
    P_D,
    P_MW,
    P_IXX,
    P_IYY,
    P_IZZ,
    P_MS,
    P_ISXX,
    P_KX,
    P_KY,
    P_KZ,
    P_CX,
    P_CY,
    P_CZ,
    P_KBY,
    P_KBZ,
    P_KBR,
    P_CBY,
    P_CBZ,
    P_CBR,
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
    P_KAPPA,
    P_FY_CURVE,
    P_IRR_X0,
    P_IRR_DX,
    P_X0,
    P_LONG,
) = range(40)
N_PARAM = 40

# (dotted key, unit/meaning, lower bound, lower inclusive?) - every value must be finite.
PARAMETER_SPECS: dict[str, tuple[str, float, bool]] = {
    "gravity_mps2": ("m/s^2", 0.0, True),
    "wheelset.mass_kg": ("kg", 0.0, False),
    "wheelset.radius_m": ("m", 0.0, False),
    "wheelset.ixx_kgm2": ("kg m^2", 0.0, False),
    "wheelset.iyy_kgm2": ("kg m^2", 0.0, False),
    "wheelset.izz_kgm2": ("kg m^2", 0.0, False),
    "wheelset.contact_half_spacing_m": ("m", 0.0, False),
    "primary.preload_n": ("N", 0.0, True),
    "primary.half_spacing_m": ("m", 0.0, False),
    "primary.kx_npm": ("N/m", 0.0, True),
    "primary.ky_npm": ("N/m", 0.0, True),
    "primary.kz_npm": ("N/m", 0.0, True),
    "primary.cx_nspm": ("N s/m", 0.0, True),
    "primary.cy_nspm": ("N s/m", 0.0, True),
    "primary.cz_nspm": ("N s/m", 0.0, True),
    "sleeper.mass_kg": ("kg", 0.0, False),
    "sleeper.ixx_kgm2": ("kg m^2", 0.0, False),
    "ballast.ky_npm": ("N/m", 0.0, True),
    "ballast.kz_npm": ("N/m", 0.0, False),
    "ballast.kroll_nmprad": ("N m/rad", 0.0, True),
    "ballast.cy_nspm": ("N s/m", 0.0, True),
    "ballast.cz_nspm": ("N s/m", 0.0, True),
    "ballast.croll_nmsprad": ("N m s/rad", 0.0, True),
    "contact.youngs_modulus_pa": ("Pa", 0.0, False),
    "contact.poisson_ratio": ("-", 0.0, True),
    "contact.rail_crown_radius_m": ("m", 0.0, False),
    "contact.wheel_transverse_radius_m": ("m", -math.inf, False),
    "contact.conicity": ("-", 0.0, True),
    "contact.friction": ("-", 0.0, True),
    "drive.motor_inertia_kgm2": ("kg m^2", 0.0, True),
}
OPTION_SPECS = {"options.longitudinal_dof": bool}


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
    V = p[P_V]
    r0 = p[P_R0]
    b0 = p[P_B0]
    d = p[P_D]
    gamma = p[P_GAMMA]
    sin_g = math.sin(gamma)
    kappa = p[P_KAPPA]
    xc = p[P_X0] + V * t
    vx = y[NQ + X_W]
    vy = y[NQ + Y_W]
    vz = y[NQ + Z_W]
    vroll = y[NQ + ROLL_W]
    vyaw = y[NQ + YAW_W]
    vys = y[NQ + Y_S]
    vzs = y[NQ + Z_S]
    vrolls = y[NQ + ROLL_S]
    omega = y[OMEGA]
    yaw_total = vyaw + V * kappa
    # Wheelset and sleeper force/moment sums.
    fx_w = 0.0
    fy_w = p[P_FY_CURVE]
    fz_w = 0.0
    mx_w = 0.0
    my_w = p[P_TORQUE]
    mz_w = 0.0
    fy_s = 0.0
    fz_s = 0.0
    mx_s = 0.0
    n0 = p[P_N0]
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
        n, a, b, fx, fy = wheel_contact(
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
        f_lat = fy - s * gamma * n
        fx_w += fx
        fy_w += f_lat
        fz_w += n - n0
        mx_w += s * b0 * n + r0 * f_lat
        my_w -= r_c * fx
        mz_w -= s * b0 * fx
        fy_s -= f_lat
        fz_s -= n - n0
        mx_s -= s * b0 * n
        k = w * WHEEL_DIAG
        diag[k + 0] = n
        diag[k + 1] = xi_x
        diag[k + 2] = xi_y
        diag[k + 3] = spin
        diag[k + 4] = a
        diag[k + 5] = b
        diag[k + 6] = fx
        diag[k + 7] = fy
        diag[k + 8] = f_lat
        diag[k + 9] = r_c
    # Primary suspension at the axle ends (relative to the static, preloaded state).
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
    # Ballast under the sleeper.
    fy_s -= p[P_KBY] * y[Y_S] + p[P_CBY] * vys
    fz_s -= p[P_KBZ] * y[Z_S] + p[P_CBZ] * vzs
    mx_s -= p[P_KBR] * y[ROLL_S] + p[P_CBR] * vrolls
    for m in range(NQ):
        dydt[m] = y[NQ + m]
    ax = fx_w / p[P_MW] * p[P_LONG]
    ay = fy_w / p[P_MW]
    az = fz_w / p[P_MW]
    aroll = mx_w / p[P_IXX]
    ayaw = mz_w / p[P_IZZ]
    dydt[NQ + X_W] = ax
    dydt[NQ + Y_W] = ay
    dydt[NQ + Z_W] = az
    dydt[NQ + ROLL_W] = aroll
    dydt[NQ + YAW_W] = ayaw
    dydt[NQ + Y_S] = fy_s / p[P_MS]
    dydt[NQ + Z_S] = fz_s / p[P_MS]
    dydt[NQ + ROLL_S] = mx_s / p[P_ISXX]
    dydt[OMEGA] = my_w / p[P_IYY]
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        k = 2 * WHEEL_DIAG + w * BOX_DIAG
        diag[k + 0] = ax - s * d * ayaw
        diag[k + 1] = ay
        diag[k + 2] = az + s * d * aroll


@numba.njit(cache=True)
def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):  # noqa: PLR0917 - as rk4_loop
    """This model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
    return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)


def _flatten(tree: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    out: dict[str, Any] = {}
    for key, value in tree.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            out.update(_flatten(value, name + "."))
        else:
            out[name] = value
    return out


def _validate(section: Mapping[str, Any], source: str) -> tuple[dict[str, float], bool]:
    flat = _flatten(section)
    flat.pop("model", None)
    values: dict[str, float] = {}
    for key, (unit, low, inclusive) in PARAMETER_SPECS.items():
        param = f"dynamics.{key}"
        if key not in flat:
            raise ConfigError(source, param, None, f"a number ({unit}); the parameter is missing")
        raw = flat.pop(key)
        if isinstance(raw, bool) or not isinstance(raw, int | float):
            raise ConfigError(source, param, raw, f"a number ({unit})")
        v = float(raw)
        ok = math.isfinite(v) and (v >= low if inclusive else v > low)
        if key == "contact.wheel_transverse_radius_m":
            ok = math.isfinite(v) and v != 0.0
        if key == "contact.poisson_ratio":
            ok = ok and v < 0.5
        if not ok:
            rel = ">=" if inclusive else ">"
            raise ConfigError(source, param, raw, f"a finite number {rel} {low:g} ({unit})")
        values[key] = v
    longitudinal = flat.pop("options.longitudinal_dof", True)
    if not isinstance(longitudinal, bool):
        raise ConfigError(source, "dynamics.options.longitudinal_dof", longitudinal, "true/false")
    if flat:
        key = sorted(flat)[0]
        raise ConfigError(
            source,
            f"dynamics.{key}",
            flat[key],
            "no such parameter of the wheelset_cosleeper model",
        )
    return values, longitudinal


@dataclass(frozen=True, eq=False)
class WheelsetCosleeper:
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
    extra: Mapping[str, Any] = field(default_factory=dict)

    @property
    def run(self) -> Any:
        """The model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
        return run

    @property
    def rhs(self) -> Any:
        """The numba right-hand side (signature of :mod:`~.dynamics.integrator`)."""
        return rhs

    @property
    def static_normal_force_n(self) -> float:
        """Static normal force of each wheel N0 = m g / 2 + P (N)."""
        q = self.parameters
        return q["wheelset.mass_kg"] * q["gravity_mps2"] / 2.0 + q["primary.preload_n"]

    def with_parameters(self, **changes: float) -> WheelsetCosleeper:
        """A copy with some parameters changed (dotted keys with '.' written as '__').

        Args:
            **changes: e.g. ``primary__cz_nspm=0.0``.

        Returns:
            The new model (re-validated).
        """
        params = dict(self.parameters)
        tree: dict[str, Any] = {"options": {"longitudinal_dof": self.longitudinal_dof}}
        return build(nest_parameters(params, tree, changes), self.source)

    def parameter_vector(  # noqa: PLR0917 - the registry protocol
        self,
        speed_mps: float,
        traction_torque_nm: float = 0.0,
        curve: Curve | None = None,
        irr_x0_m: float = 0.0,
        irr_dx_m: float = 1.0,
        start_distance_m: float = 0.0,
    ) -> npt.NDArray[np.float64]:
        """The njit parameter vector for a run.

        Args:
            speed_mps: V (m/s), > 0.
            traction_torque_nm: Torque on the axle about +y (N m); > 0 accelerates the wheel.
            curve: Steady curve, or None for straight track.
            irr_x0_m: First grid position of the track table (m).
            irr_dx_m: Track table spacing (m).
            start_distance_m: Contact position along the track at t = 0 (m).

        Returns:
            Array of shape (N_PARAM,).
        """
        q = self.parameters
        c = self.contact
        p = np.zeros(N_PARAM)
        n0 = self.static_normal_force_n
        p[P_V] = speed_mps
        p[P_R0] = q["wheelset.radius_m"]
        p[P_B0] = q["wheelset.contact_half_spacing_m"]
        p[P_D] = q["primary.half_spacing_m"]
        p[P_MW] = q["wheelset.mass_kg"]
        p[P_IXX] = q["wheelset.ixx_kgm2"]
        p[P_IYY] = q["wheelset.iyy_kgm2"] + q["drive.motor_inertia_kgm2"]
        p[P_IZZ] = q["wheelset.izz_kgm2"]
        p[P_MS] = q["sleeper.mass_kg"]
        p[P_ISXX] = q["sleeper.ixx_kgm2"]
        p[P_KX] = q["primary.kx_npm"]
        p[P_KY] = q["primary.ky_npm"]
        p[P_KZ] = q["primary.kz_npm"]
        p[P_CX] = q["primary.cx_nspm"]
        p[P_CY] = q["primary.cy_nspm"]
        p[P_CZ] = q["primary.cz_nspm"]
        p[P_KBY] = q["ballast.ky_npm"]
        p[P_KBZ] = q["ballast.kz_npm"]
        p[P_KBR] = q["ballast.kroll_nmprad"]
        p[P_CBY] = q["ballast.cy_nspm"]
        p[P_CBZ] = q["ballast.cz_nspm"]
        p[P_CBR] = q["ballast.croll_nmsprad"]
        p[P_N0] = n0
        p[P_DELTA0] = c.static_penetration(n0)
        p[P_CH] = c.hertz_constant
        p[P_AD] = c.a_per_sqrt_delta
        p[P_BD] = c.b_per_sqrt_delta
        p[P_C11] = c.c11
        p[P_C22] = c.c22
        p[P_C23] = c.c23
        p[P_G] = c.shear_modulus_pa
        p[P_MU] = q["contact.friction"]
        p[P_GAMMA] = q["contact.conicity"]
        p[P_TORQUE] = traction_torque_nm
        if curve is not None:
            kappa = 1.0 / curve.radius_m
            # the cant tilts gravity towards the curve centre: +y left-hand, -y right-hand
            cant_dir = math.copysign(curve.cant_m / (2.0 * p[P_B0]), kappa)
            a_unb = speed_mps**2 * kappa - q["gravity_mps2"] * cant_dir
            p[P_KAPPA] = kappa
            p[P_FY_CURVE] = -q["wheelset.mass_kg"] * a_unb
        p[P_IRR_X0] = irr_x0_m
        p[P_IRR_DX] = irr_dx_m
        p[P_X0] = start_distance_m
        p[P_LONG] = 1.0 if self.longitudinal_dof else 0.0
        return p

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


def build(section: Mapping[str, Any], source: str = "<dict>") -> WheelsetCosleeper:
    """Build the model from its ``dynamics`` parameter section.

    Args:
        section: The mapping under ``dynamics`` (nested or dotted keys, see the config files).
        source: File name for error messages.

    Returns:
        The model.

    Raises:
        ConfigError: A missing, unknown or out-of-range parameter.
    """
    values, longitudinal = _validate(section, source)
    contact = contact_setup(
        values["wheelset.radius_m"],
        values["contact.rail_crown_radius_m"],
        values["contact.wheel_transverse_radius_m"],
        values["contact.youngs_modulus_pa"],
        values["contact.poisson_ratio"],
    )
    return WheelsetCosleeper(
        parameters=values, longitudinal_dof=longitudinal, contact=contact, source=source
    )


register_model(NAME, build)
