"""Model ``wheelset_flexible_track``: a wheelset on beam rails over discrete sleepers (seed 7.3).

The Table 6-1 rigid wheelset (longitudinal x, lateral y, vertical z, roll, yaw, rolling angle;
the primary suspension, contact and kinematics of
:mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`) runs at the speed V over a finite
section of
ballasted track with the seed Table 7-1 properties (config/wheelset_flexible_track.yaml):

* two rails, each an Euler-Bernoulli beam in vertical bending (I = 3.31e-5 m^4) and in lateral
  bending (I = 5.34e-6 m^4) of length L = n_bays a, pinned at both ends (the seed fixes the rail
  ends, 7.3.2), by modal synthesis with the modes sin(j pi xi / L), xi = x - x_beam, of modal mass
  rho A L / 2 and stiffness E I (j pi / L)^4 L / 2, all modes up to a cut-off frequency, each
  with a modal damping ratio;
* n_bays - 1 rigid sleepers at xi_i = i a (vertical and roll), each rail seat on a rail pad
  (vertical and lateral spring and damper, Table 7-1) and, below it, on a ballast spring and
  damper at the same lateral position (Table 7-1's ballast values taken per rail seat: the
  equivalent track stiffness then matches the Table 7-2 co-running sleeper, 2 x 157 vs
  350 MN/m);
* a moving load: the contact point of each wheel moves along its rail at x_c = x0 + V t (with
  an acceleration, x0 + V0 t + a t^2 / 2); the
  rail deflection under it, w(x_c) = sum_j q_j sin(j pi xi_c / L), enters the penetration (vertical)
  and the lateral wheel-rail displacement, the rail's material velocity under it,
  sum_j dq_j/dt sin(j pi xi_c / L), the lateral creepage, and the wheel-rail force enters every
  mode with the weight sin(j pi xi_c / L). Outside the beam the rail is rigid.

The discrete supports make the rail stiffness under the moving wheel vary with the period a:
the sleeper passing excitation at V / a (32.4 Hz at 70 km/h, seed 7.5) comes out of the
model itself. ``track.kind: rigid`` drops the rails and sleepers (a rigid track, for the
comparison of seed Table 7-3).

Per wheel s (s = +1 left rail, -1 right rail; signs of docs/conventions.md 7), with w_z, w_y the
vertical and lateral rail deflection under the contact and dw/dt their material rates:

    y_rel = y_w + r0 roll_w - y_irr - w_y,      r_c = r0 + dr + s gamma y_rel
    delta = (z_irr + w_z) - (z_w + s b0 roll_w) + (r_c - r0) + delta_0
    xi_y  = (dy_w/dt + r0 droll_w/dt - dw_y/dt) / V - psi

(xi_x and spin as in the rigid model). The wheel-rail force on the rail is the reaction of the
full normal force N and of the lateral force; the rails and sleepers carry their own weight in
the reference (zero) state, so the static equilibrium (found before every run) holds the rail
deflection basin under the wheels.

Simplifications (docs/decisions.md): no rail torsion, no shear deformation or rotary inertia
(Euler-Bernoulli: the Table 7-1 shear modulus and torsion constant are not used); the sleepers
do not move laterally (Table 7-1 gives no lateral ballast values; the lateral rail is held by
the lateral pads); the rail seats are at the contact half spacing b0; the linearization of
:func:`polywear_ros.physics.dynamics.frequency_response` is at the start position (the moving-load
system is periodically time-varying, seed 7.4).

Varying speed (docs/decisions.md D23): with a constant acceleration a over a ``run`` call the
moving load is at x_c(t) = x0 + V0 t + a t^2 / 2 and V(t) = V0 + a t replaces V in the creepages
(as in the rigid model); the wheelset's longitudinal equation has the d'Alembert force -m a of the
frame moving at V(t). The rails and sleepers are fixed to the ground and get none.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics.integrator import rk4_loop
from polywear_ros.physics.dynamics.models import wheelset_cosleeper as rws
from polywear_ros.physics.dynamics.models.wheelset_cosleeper import (
    N_WHEELSET_PARAM,
    P_KAPPA,
    add_wheel_forces,
    curve_force,
    pack_rigid_wheelset,
    rigid_wheelset_motion,
)
from polywear_ros.physics.dynamics.parameters import (
    CONTACT_SPECS,
    P_B0,
    P_DELTA0,
    P_GAMMA,
    P_IRR_DX,
    P_IRR_X0,
    P_R0,
    P_TORQUE,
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
    BOX_DIAG,
    WHEEL_DIAG,
    ContactSetup,
    write_wheel_diag,
)

__all__ = [
    "NAME",
    "PARAMETER_SPECS",
    "FlexibleTrack",
    "build",
    "rail_deflection",
    "winkler_static_deflection_m",
]

NAME = "wheelset_flexible_track"
WHEEL_IDS = ("1L", "1R")
X_W, Y_W, Z_W, ROLL_W, YAW_W, PHI = range(6)
NQ_WHEELSET = 6
N_DIAG = 2 * WHEEL_DIAG + 2 * BOX_DIAG

# Parameter vector: the head and the rigid wheelset's slots of wheelset_cosleeper, then the
# track's.
(
    P_NV,
    P_NL,
    P_NS,
    P_XB,
    P_LEN,
    P_SPACING,
    P_BR,
    P_MR,
    P_KV1,
    P_KL1,
    P_ZETA_R,
    P_KPZ,
    P_CPZ,
    P_KPY,
    P_CPY,
    P_MS,
    P_ISXX,
    P_KBZ,
    P_CBZ,
) = range(N_WHEELSET_PARAM, N_WHEELSET_PARAM + 19)
N_PARAM = N_WHEELSET_PARAM + 19

# The wheelset of wheelset_cosleeper (its wheelset, contact, drive, sleeper inertia and
# vertical ballast specs), the rails and pads, the sleeper spacing and the beam section.
PARAMETER_SPECS: dict[str, ParameterSpec] = {
    **rws.WHEELSET_SPECS,
    **CONTACT_SPECS,
    **rws.DRIVE_SPECS,
    "rail.density_kgpm3": ParameterSpec("kg/m^3", inclusive=False),
    "rail.youngs_modulus_pa": ParameterSpec("Pa", inclusive=False),
    "rail.area_m2": ParameterSpec("m^2", inclusive=False),
    "rail.i_vertical_m4": ParameterSpec("m^4", inclusive=False),
    "rail.i_lateral_m4": ParameterSpec("m^4", inclusive=False),
    "rail.damping_ratio": ParameterSpec("-"),
    "rail.max_mode_frequency_hz": ParameterSpec("Hz", inclusive=False),
    "pad.kz_npm": ParameterSpec("N/m", inclusive=False),
    "pad.cz_nspm": ParameterSpec("N s/m"),
    "pad.ky_npm": ParameterSpec("N/m", inclusive=False),
    "pad.cy_nspm": ParameterSpec("N s/m"),
    **rws.SLEEPER_SPECS,
    "sleeper.spacing_m": ParameterSpec("m", inclusive=False),
    **{key: rws.BALLAST_SPECS[key] for key in ("ballast.kz_npm", "ballast.cz_nspm")},
    "track.bays": ParameterSpec("-", 2.0, integer=True),
    "track.beam_start_m": ParameterSpec("m", -math.inf, inclusive=False),
}
TRACK_KINDS = ("flexible", "rigid")
OPTION_SPECS = {
    **rws.LONGITUDINAL_OPTION,
    "track.kind": OptionSpec("flexible", TRACK_KINDS, " or ".join(TRACK_KINDS)),
}


@numba.njit(cache=True, inline="always")
def _sines(theta: float, n: int, out: npt.NDArray[np.float64]) -> None:
    """out[j] = sin((j + 1) theta), j < n, by the Chebyshev recurrence."""
    if n <= 0:
        return
    c2 = 2.0 * math.cos(theta)
    s_prev = 0.0
    s = math.sin(theta)
    for j in range(n):
        out[j] = s
        s_next = c2 * s - s_prev
        s_prev = s
        s = s_next


@numba.njit(cache=True)
def rhs(  # noqa: PLR0917 - one flat numba kernel
    t: float,
    y: npt.NDArray[np.float64],
    p: npt.NDArray[np.float64],
    irr: npt.NDArray[np.float64],
    oor: npt.NDArray[np.float64],
    dydt: npt.NDArray[np.float64],
    diag: npt.NDArray[np.float64],
) -> None:
    """Right-hand side of the wheelset on beam rails over discrete sleepers (numba njit).

    Args:
        t: Time (s).
        y: State: positions (wheelset x, y, z, roll, yaw, phi; vertical rail modes left then
            right, n_v each; lateral rail modes left then right, n_l each; sleeper z, n_s;
            sleeper roll, n_s), then their rates.
        p: Parameter vector (layout P_* of this module).
        irr: Track table (4, M).
        oor: OOR table (2, N), rows "1L", "1R".
        dydt: Output, the state derivative.
        diag: Output (26,): WHEEL_DIAG columns per wheel, then BOX_DIAG per axle end.
    """
    nv = int(p[P_NV])
    nl = int(p[P_NL])
    ns = int(p[P_NS])
    nq = NQ_WHEELSET + 2 * nv + 2 * nl + 2 * ns
    iv = NQ_WHEELSET  # first vertical rail mode (left), right at iv + nv
    il = iv + 2 * nv  # first lateral rail mode (left), right at il + nl
    isz = il + 2 * nl  # first sleeper z
    isr = isz + ns  # first sleeper roll
    nmax = max(nv, nl)
    V = run_speed(p, t)
    r0 = p[P_R0]
    b0 = p[P_B0]
    br = p[P_BR]
    gamma = p[P_GAMMA]
    sin_g = math.sin(gamma)
    length = p[P_LEN]
    xc = run_position(p, t)
    vx = y[nq + X_W]
    vy = y[nq + Y_W]
    vroll = y[nq + ROLL_W]
    omega = y[nq + PHI]
    yaw_total = y[nq + YAW_W] + V * p[P_KAPPA]
    for m in range(nq):
        dydt[m] = y[nq + m]
        dydt[nq + m] = 0.0  # generalized forces are summed into the accelerations first
    sn = np.zeros(max(nmax, 1))
    # Contact point on the beams.
    xi_c = xc - p[P_XB]
    on_beam = 0.0 < xi_c < length and nmax > 0
    if on_beam:
        _sines(math.pi * xi_c / length, nmax, sn)
    forces = (0.0, curve_force(p, V), 0.0, 0.0, p[P_TORQUE], 0.0)
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        wz = 0.0
        wy = 0.0
        vwy = 0.0
        if on_beam:
            for j in range(nv):
                wz += y[iv + w * nv + j] * sn[j]
            for j in range(nl):
                wy += y[il + w * nl + j] * sn[j]
                vwy += y[nq + il + w * nl + j] * sn[j]
        z_irr, _ = track_interp(irr, w, xc, p[P_IRR_X0], p[P_IRR_DX])
        y_irr, _ = track_interp(irr, 2 + w, xc, p[P_IRR_X0], p[P_IRR_DX])
        dr = periodic_interp(oor, w, y[PHI])
        y_rel = y[Y_W] + r0 * y[ROLL_W] - y_irr - wy
        dr_c = dr + s * gamma * y_rel
        r_c = r0 + dr_c
        delta = z_irr + wz - y[Z_W] - s * b0 * y[ROLL_W] + dr_c + p[P_DELTA0]
        xi_x = (V + vx - s * b0 * yaw_total - omega * r_c) / V
        xi_y = (vy + r0 * vroll - vwy) / V - y[YAW_W]
        spin = -s * sin_g / r_c + yaw_total / V
        n, a, b, fx, fy = contact_forces(p, delta, xi_x, xi_y, spin)
        f_lat = fy - s * gamma * n
        forces = add_wheel_forces(forces, s, n, fx, f_lat, r_c, p)
        if on_beam:  # reactions on the rail: -N vertically, -F_lat laterally
            for j in range(nv):
                dydt[nq + iv + w * nv + j] -= n * sn[j]
            for j in range(nl):
                dydt[nq + il + w * nl + j] -= f_lat * sn[j]
        write_wheel_diag(diag, w * WHEEL_DIAG, n, xi_x, xi_y, spin, a, b, fx, fy, f_lat, r_c)
    # Sleepers: rail pads (rail seat at +-br) and ballast under each seat.
    kpz = p[P_KPZ]
    cpz = p[P_CPZ]
    kpy = p[P_KPY]
    cpy = p[P_CPY]
    kbz = p[P_KBZ]
    cbz = p[P_CBZ]
    n_bays = ns + 1
    for i in range(ns):
        _sines(math.pi * (i + 1) / n_bays, nmax, sn)
        zs = y[isz + i]
        rs = y[isr + i]
        vzs = y[nq + isz + i]
        vrs = y[nq + isr + i]
        fz_s = 0.0
        mx_s = 0.0
        for w in range(2):
            s = 1.0 if w == 0 else -1.0
            wz = 0.0
            vwz = 0.0
            for j in range(nv):
                wz += y[iv + w * nv + j] * sn[j]
                vwz += y[nq + iv + w * nv + j] * sn[j]
            wy = 0.0
            vwy = 0.0
            for j in range(nl):
                wy += y[il + w * nl + j] * sn[j]
                vwy += y[nq + il + w * nl + j] * sn[j]
            f_pad = -kpz * (wz - zs - s * br * rs) - cpz * (vwz - vzs - s * br * vrs)
            f_pad_y = -kpy * wy - cpy * vwy
            f_bal = -kbz * (zs + s * br * rs) - cbz * (vzs + s * br * vrs)
            for j in range(nv):
                dydt[nq + iv + w * nv + j] += f_pad * sn[j]
            for j in range(nl):
                dydt[nq + il + w * nl + j] += f_pad_y * sn[j]
            fz_s += f_bal - f_pad
            mx_s += s * br * (f_bal - f_pad)
        dydt[nq + isz + i] = fz_s / p[P_MS]
        dydt[nq + isr + i] = mx_s / p[P_ISXX]
    # Rail modal equations: m q'' + 2 zeta w m q' + k q = Q.
    mr = p[P_MR]
    zr = p[P_ZETA_R]
    for w in range(2):
        for j in range(nv):
            kj = p[P_KV1] * (j + 1) ** 4
            wj = math.sqrt(kj / mr)
            m = iv + w * nv + j
            dydt[nq + m] = (dydt[nq + m] - kj * y[m]) / mr - 2.0 * zr * wj * y[nq + m]
        for j in range(nl):
            kj = p[P_KL1] * (j + 1) ** 4
            wj = math.sqrt(kj / mr)
            m = il + w * nl + j
            dydt[nq + m] = (dydt[nq + m] - kj * y[m]) / mr - 2.0 * zr * wj * y[nq + m]
    rigid_wheelset_motion(forces, y, nq, PHI, p, dydt, diag)


@numba.njit(cache=True)
def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):  # noqa: PLR0917 - as rk4_loop
    """This model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
    return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)


@dataclass(frozen=True, eq=False)
class FlexibleTrack(DynamicsModel):
    """A built ``wheelset_flexible_track`` model.

    Attributes:
        parameters: Validated parameters by dotted key (SI).
        longitudinal_dof: Whether the wheelset's longitudinal freedom is active.
        track_kind: ``flexible`` (beam rails on sleepers) or ``rigid``.
        contact: Hertz/Kalker constants of the wheel-rail pair.
        source: Where the parameters came from.
        name: "wheelset_flexible_track".
        wheel_ids: ("1L", "1R").
    """

    parameters: Mapping[str, float]
    longitudinal_dof: bool
    track_kind: str
    contact: ContactSetup
    source: str = "<dict>"
    name: str = NAME
    wheel_ids: tuple[str, ...] = WHEEL_IDS

    # --- track layout -----------------------------------------------------------------------
    @property
    def beam_length_m(self) -> float:
        """L = bays x sleeper spacing (m)."""
        return self.parameters["track.bays"] * self.parameters["sleeper.spacing_m"]

    def _wave_speed(self, inertia: float) -> float:
        q = self.parameters
        return math.sqrt(
            q["rail.youngs_modulus_pa"] * inertia / (q["rail.density_kgpm3"] * q["rail.area_m2"])
        )

    def _mode_count(self, inertia: float) -> int:
        if self.track_kind == "rigid":
            return 0
        omega = 2.0 * math.pi * self.parameters["rail.max_mode_frequency_hz"]
        # omega_j = (j pi / L)^2 sqrt(E I / (rho A))
        return max(
            1, int(self.beam_length_m / math.pi * math.sqrt(omega / self._wave_speed(inertia)))
        )

    @property
    def n_vertical_modes(self) -> int:
        """Vertical bending modes per rail (all below rail.max_mode_frequency_hz)."""
        return self._mode_count(self.parameters["rail.i_vertical_m4"])

    @property
    def n_lateral_modes(self) -> int:
        """Lateral bending modes per rail."""
        return self._mode_count(self.parameters["rail.i_lateral_m4"])

    @property
    def n_sleepers(self) -> int:
        """Sleepers under the beam section (bays - 1; 0 on a rigid track)."""
        return 0 if self.track_kind == "rigid" else int(self.parameters["track.bays"]) - 1

    @property
    def sleeper_positions_m(self) -> npt.NDArray[np.float64]:
        """Track positions x of the sleepers (m)."""
        a = self.parameters["sleeper.spacing_m"]
        x0 = self.parameters["track.beam_start_m"]
        return np.asarray(x0 + a * np.arange(1, self.n_sleepers + 1), dtype=np.float64)

    @property
    def usable_range_m(self) -> tuple[float, float]:
        """The track positions of the beam's ends (m); keep the contact a few metres inside."""
        x0 = self.parameters["track.beam_start_m"]
        return x0, x0 + self.beam_length_m

    # --- registry protocol ------------------------------------------------------------------
    @property
    def nq(self) -> int:
        """Number of positions."""
        return (
            NQ_WHEELSET + 2 * self.n_vertical_modes + 2 * self.n_lateral_modes + 2 * self.n_sleepers
        )

    @property
    def n_state(self) -> int:
        """State size 2 nq."""
        return 2 * self.nq

    @property
    def spin_rate_index(self) -> int:
        """State index of the spin rate."""
        return self.nq + PHI

    n_diag: ClassVar[int] = N_DIAG
    rolling_angle_index: ClassVar[tuple[int, ...]] = (PHI, PHI)  # the rigid rolling angle
    # The module's kernels (numba dispatchers are descriptors: staticmethod keeps them unbound).
    rhs = staticmethod(rhs)
    run = staticmethod(run)

    @property
    def static_normal_force_n(self) -> float:
        """Static normal force of each wheel N0 = m g / 2 + P (N)."""
        return rws.static_wheel_load_n(self.parameters)

    @property
    def vehicle_mass_per_axle_kg(self) -> float:
        """The vehicle mass the wheelset carries, 2 N0 / g (kg), as in the rigid model."""
        return rws.rigid_vehicle_mass_per_axle_kg(self.parameters)

    @property
    def spin_inertia_kgm2(self) -> float:
        """Axle spin inertia with the reflected motor inertia (kg m^2)."""
        return rws.rigid_spin_inertia_kgm2(self.parameters)

    @property
    def n_param(self) -> int:
        """Length of the parameter vector."""
        return N_PARAM

    def rebuild_items(self) -> dict[str, Any]:
        """The parameters (``track.bays`` as the integer it must be) and the options."""
        return {
            **self.parameters,
            "track.bays": int(self.parameters["track.bays"]),
            "track.kind": self.track_kind,
            "options.longitudinal_dof": self.longitudinal_dof,
        }

    def pack_parameters(self, p: npt.NDArray[np.float64], curve: Curve | None) -> None:
        """The rigid wheelset's slots of wheelset_cosleeper, then the rails', pads', sleepers'.

        Args:
            p: The vector, head filled.
            curve: Must be None.

        Raises:
            InputError: A curve (the beam section is straight).
        """
        if curve is not None:
            raise InputError("curve", curve, f"None: the {NAME} track section is straight")
        q = self.parameters
        pack_rigid_wheelset(p, q, None, longitudinal_dof=self.longitudinal_dof)
        length = self.beam_length_m
        rho_a = q["rail.density_kgpm3"] * q["rail.area_m2"]
        e = q["rail.youngs_modulus_pa"]
        p[P_NV] = self.n_vertical_modes
        p[P_NL] = self.n_lateral_modes
        p[P_NS] = self.n_sleepers
        p[P_XB] = q["track.beam_start_m"]
        p[P_LEN] = length
        p[P_SPACING] = q["sleeper.spacing_m"]
        p[P_BR] = q["wheelset.contact_half_spacing_m"]
        p[P_MR] = rho_a * length / 2.0
        p[P_KV1] = e * q["rail.i_vertical_m4"] * (math.pi / length) ** 4 * length / 2.0
        p[P_KL1] = e * q["rail.i_lateral_m4"] * (math.pi / length) ** 4 * length / 2.0
        p[P_ZETA_R] = q["rail.damping_ratio"]
        p[P_KPZ] = q["pad.kz_npm"]
        p[P_CPZ] = q["pad.cz_nspm"]
        p[P_KPY] = q["pad.ky_npm"]
        p[P_CPY] = q["pad.cy_nspm"]
        p[P_MS] = q["sleeper.mass_kg"]
        p[P_ISXX] = q["sleeper.ixx_kgm2"]
        p[P_KBZ] = q["ballast.kz_npm"]
        p[P_CBZ] = q["ballast.cz_nspm"]

    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]:
        """Zero displacements with pure rolling (the equilibrium's start guess)."""
        y = np.zeros(self.n_state)
        y[self.nq + PHI] = speed_mps / self.parameters["wheelset.radius_m"]
        return y

    def equilibrium_unknowns(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """All positions but phi (x only with the longitudinal freedom) and the spin rate."""
        pos = [i for i in range(self.nq) if i != PHI]
        if not self.longitudinal_dof:
            pos.remove(X_W)
        unknowns = np.array([*pos, self.nq + PHI], dtype=np.intp)
        residuals = np.array([self.nq + i for i in pos] + [self.nq + PHI], dtype=np.intp)
        return unknowns, residuals

    def linear_state_indices(self) -> npt.NDArray[np.intp]:
        """All states but the rolling angle (and x without the longitudinal freedom)."""
        idx = [i for i in range(self.n_state) if i != PHI]
        if not self.longitudinal_dof:
            idx.remove(X_W)
            idx.remove(self.nq + X_W)
        return np.array(idx, dtype=np.intp)

    def imbalance_slots(self) -> tuple[int, int]:
        """The rigid wheelset's imbalance slots (P_IMBALANCE, P_IMBALANCE_PHASE)."""
        return (rws.P_IMBALANCE, rws.P_IMBALANCE_PHASE)

    def axle_end_ids(self) -> tuple[str, ...]:
        """Axle-end ids in diagnostic order, named after their wheel."""
        return WHEEL_IDS


def rail_deflection(
    model: FlexibleTrack, state: npt.ArrayLike, x_m: npt.ArrayLike, *, lateral: bool = False
) -> npt.NDArray[np.float64]:
    """Rail deflection at track positions from model states (m, z up or y left).

    Args:
        model: The flexible-track model.
        state: States, shape (n_state,) or (n, n_state).
        x_m: Track positions (m), shape () or (n,) (one per state row, e.g. the contact).
        lateral: Lateral instead of vertical bending.

    Returns:
        Deflection of (left, right) rail, shape (2,) or (n, 2); 0 outside the beam.
    """
    y = np.atleast_2d(np.asarray(state, dtype=np.float64))
    x = np.broadcast_to(np.asarray(x_m, dtype=np.float64), (y.shape[0],))
    nv, nl = model.n_vertical_modes, model.n_lateral_modes
    n = nl if lateral else nv
    first = NQ_WHEELSET + (2 * nv if lateral else 0)
    length = model.beam_length_m
    xi = x - model.parameters["track.beam_start_m"]
    j = np.arange(1, n + 1)
    shapes = np.sin(np.pi * np.outer(xi, j) / length)
    shapes[(xi <= 0) | (xi >= length)] = 0.0
    out = np.stack(
        [np.sum(y[:, first + w * n : first + (w + 1) * n] * shapes, axis=1) for w in range(2)],
        axis=1,
    )
    return out[0] if np.asarray(state).ndim == 1 else out


def winkler_static_deflection_m(model: FlexibleTrack, load_n: float) -> float:
    """Hand formula: rail on a continuous Winkler foundation of the discrete supports.

    The rail pad and the ballast under one rail seat in series, k_s = 1 / (1/k_pad +
    1/k_ballast), smeared over the sleeper spacing, k_f = k_s / a (N/m^2);
    beta = (k_f / (4 E I))^(1/4) and the deflection under a point load P is
    w0 = P beta / (2 k_f) (Winkler / Zimmermann).

    Args:
        model: The flexible-track model (vertical bending).
        load_n: The wheel load P (N).

    Returns:
        w0 (m), positive downwards.
    """
    q = model.parameters
    k_s = 1.0 / (1.0 / q["pad.kz_npm"] + 1.0 / q["ballast.kz_npm"])
    k_f = k_s / q["sleeper.spacing_m"]
    beta = (k_f / (4.0 * q["rail.youngs_modulus_pa"] * q["rail.i_vertical_m4"])) ** 0.25
    return float(load_n * beta / (2.0 * k_f))


def build(section: Mapping[str, Any], source: str = "<dict>") -> FlexibleTrack:
    """Build the model from its ``dynamics`` parameter section.

    Args:
        section: The mapping under ``dynamics`` (see config/wheelset_flexible_track.yaml).
        source: File name for error messages.

    Returns:
        The model.

    Raises:
        ConfigError: A missing, unknown or out-of-range parameter.
    """
    values, options = validate_parameters(section, source, NAME, PARAMETER_SPECS, OPTION_SPECS)
    return FlexibleTrack(
        parameters=values,
        longitudinal_dof=options["options.longitudinal_dof"],
        track_kind=options["track.kind"],
        contact=contact_from_parameters(values),
        source=source,
    )


register_model(NAME, build)
