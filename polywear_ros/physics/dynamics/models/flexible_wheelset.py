"""Model ``wheelset_flexible``: the Table 6-1 wheelset with modal flexibility (seed 6.2, Table 6-2).

The rigid wheelset on its co-running sleeper of
:mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`
(the same parameters, kinematics, contact and primary suspension; config/wheelset_flexible.yaml)
plus modal coordinates q_k of free-free wheelset modes (a modal synthesis like the seed's
Craig-Bampton superelement, reduced to the modes of Table 6-2). Mode k has a natural frequency
f_k, a damping ratio zeta_k, a modal mass m_k (for the normalization of its shape) and a shape
at the contact point of each wheel: five participation factors

    (u_x, u_y, u_z, r_y, r_z)

the longitudinal, lateral and vertical displacement of the wheel's material point at the contact
(m per unit q_k), its rotation about the axle (r_y, spin direction: it changes the wheel's rolling
angle and spin rate) and the wheel's rotation about the vertical (r_z: it turns the wheel's
rolling direction like a yaw). The config ships six coordinates for the four Table 6-2 modes:
torsional (r_y = +1 / -1 at the two wheels, 50.05 Hz), first and second bending each in the
vertical and the horizontal plane (the two orthogonal shapes of a rotationally symmetric body,
seed 6.2), and the umbrella mode (rims moving axially). Shapes and modal masses are assumptions
(written in the config with their reason).

Per wheel s (s = +1 left, -1 right), with the modal sums u_j = sum_k S_kj(s) q_k and their
rates, the contact of the rigid model becomes (signs of docs/conventions.md section 7)

    y_rel = y_w + r0 roll_w - y_s - y_irr + u_y
    delta = (rigid) - u_z
    xi_x  = (V + dx_w/dt + du_x/dt - s b0 (dpsi/dt + V kappa) - (omega + dr_y/dt) r_c) / V
    xi_y  = (rigid) + (du_y/dt) / V - r_z
    spin  = (rigid) + (dr_z/dt) / V
    theta = phi + r_y              (the OOR is read at the wheel's own material angle)

so the torsional mode enters the longitudinal creepage with opposite signs at the two wheels.
The generalized force on q_k is the virtual work of the wheel-rail forces on the shape,
Q_k = sum_s [S_x (F_x) + S_y F_lat + S_z (N - N0) - S_ry r_c F_x] (the static wheel load N0 is
carried by the reference, statically deflected, shape), and

    m_k (q_k'' + 2 zeta_k w_k q_k' + w_k^2 q_k) = Q_k.

Simplifications (docs/decisions.md): the modes are those of the free wheelset (mean-axis
frame, orthogonal to the rigid motion, so the rigid equations are unchanged); the primary
suspension acts on the rigid body only (its axle-box stiffness, 2.9 MN/m, is two orders below
the modal stiffnesses); no gyroscopic or rotating (whirl) terms (the seed, Figure 6-5, finds them
negligible below 120 km/h); the traction motor inertia is on the rigid spin (the drive is at a
node of the torsional mode). The reported ``rolling_angle_rad`` is the rigid angle phi (the
torsional angle is below 1e-3 rad).

Varying speed (docs/decisions.md D23): as in the rigid model, V(t) = V0 + a t replaces V in the
creepages, the yaw rate and the curve term, the contacts are at x0 + V0 t + a t^2 / 2, and the
rigid longitudinal equation has the d'Alembert force -m a of the frame moving at V(t). The
modal equations get none: the d'Alembert load of a uniform acceleration, -a rho dV along x, does
no work on a free-free mode orthogonal to the rigid translation (mean-axis frame), so its
generalized force is zero.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar

import numba
import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.core.validation import finite_array
from polywear_ros.physics.dynamics.integrator import rk4_loop
from polywear_ros.physics.dynamics.models import wheelset_cosleeper as rws
from polywear_ros.physics.dynamics.models.wheelset_cosleeper import (
    P_CBR,
    P_CBY,
    P_CBZ,
    P_ISXX,
    P_KAPPA,
    P_KBR,
    P_KBY,
    P_KBZ,
    P_MS,
    add_wheel_forces,
    curve_force,
    rigid_wheelset_motion,
)
from polywear_ros.physics.dynamics.parameters import (
    P_B0,
    P_DELTA0,
    P_GAMMA,
    P_IRR_DX,
    P_IRR_X0,
    P_N0,
    P_R0,
    P_TORQUE,
    contact_forces,
    run_position,
    run_speed,
)
from polywear_ros.physics.dynamics.registry import Curve, DynamicsModel, register_model
from polywear_ros.physics.dynamics.tables import periodic_interp, track_interp
from polywear_ros.physics.dynamics.wheel_rail import (
    BOX_DIAG,
    WHEEL_DIAG,
    ContactSetup,
    write_wheel_diag,
)

__all__ = [
    "NAME",
    "SHAPE_COMPONENTS",
    "FlexibleWheelset",
    "ModeSpec",
    "build",
    "free_modal_frf",
    "free_modal_system",
]

NAME = "wheelset_flexible"
SHAPE_COMPONENTS = ("u_x", "u_y", "u_z", "r_y", "r_z")
N_SHAPE = len(SHAPE_COMPONENTS)
NQ_RIGID = rws.NQ  # x, y, z, roll, yaw of the wheelset, y, z, roll of the sleeper, phi
X_W, Y_W, Z_W, ROLL_W, YAW_W, Y_S, Z_S, ROLL_S, PHI = range(NQ_RIGID)
P_NMODES = rws.N_PARAM  # number of modes, then per mode: omega, zeta, mass, shape L, shape R
MODE_BLOCK = 3 + 2 * N_SHAPE
N_DIAG = 2 * WHEEL_DIAG + 2 * BOX_DIAG


@numba.njit(cache=True)
def rhs(  # noqa: PLR0917 - one flat numba kernel, the integrator's signature
    t: float,
    y: npt.NDArray[np.float64],
    p: npt.NDArray[np.float64],
    irr: npt.NDArray[np.float64],
    oor: npt.NDArray[np.float64],
    dydt: npt.NDArray[np.float64],
    diag: npt.NDArray[np.float64],
) -> None:
    """Right-hand side of the modal flexible wheelset on a co-running sleeper (numba njit).

    Args:
        t: Time (s).
        y: State (2 (9 + n_modes),): the rigid positions of
            :mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`, the modal coordinates,
            then all
            their rates.
        p: Parameter vector: the rigid model's, then n_modes and the mode blocks.
        irr: Track table (4, M).
        oor: OOR table (2, N), rows "1L", "1R".
        dydt: Output, the state derivative.
        diag: Output (26,): WHEEL_DIAG columns per wheel, then BOX_DIAG per axle end.
    """
    nm = int(p[P_NMODES])
    nq = NQ_RIGID + nm
    V = run_speed(p, t)
    r0 = p[P_R0]
    b0 = p[P_B0]
    gamma = p[P_GAMMA]
    sin_g = math.sin(gamma)
    xc = run_position(p, t)
    vx = y[nq + X_W]
    vy = y[nq + Y_W]
    vroll = y[nq + ROLL_W]
    vys = y[nq + Y_S]
    omega = y[nq + PHI]
    yaw_total = y[nq + YAW_W] + V * p[P_KAPPA]
    forces = (0.0, curve_force(p, V), 0.0, 0.0, p[P_TORQUE], 0.0)
    fy_s = 0.0
    fz_s = 0.0
    mx_s = 0.0
    n0 = p[P_N0]
    for k in range(nm):
        dydt[nq + NQ_RIGID + k] = 0.0  # generalized forces are summed here first
    for w in range(2):
        s = 1.0 if w == 0 else -1.0
        # Modal displacement and velocity of the contact point of this wheel.
        u = np.zeros(N_SHAPE)
        v = np.zeros(N_SHAPE)
        for k in range(nm):
            base = P_NMODES + 1 + k * MODE_BLOCK + 3 + w * N_SHAPE
            qk = y[NQ_RIGID + k]
            vk = y[nq + NQ_RIGID + k]
            for j in range(N_SHAPE):
                u[j] += p[base + j] * qk
                v[j] += p[base + j] * vk
        z_irr, _ = track_interp(irr, w, xc, p[P_IRR_X0], p[P_IRR_DX])
        y_irr, _ = track_interp(irr, 2 + w, xc, p[P_IRR_X0], p[P_IRR_DX])
        dr = periodic_interp(oor, w, y[PHI] + u[3])
        y_rel = y[Y_W] + r0 * y[ROLL_W] - y[Y_S] - y_irr + u[1]
        dr_c = dr + s * gamma * y_rel
        r_c = r0 + dr_c
        delta = (
            y[Z_S]
            + s * b0 * y[ROLL_S]
            + z_irr
            - y[Z_W]
            - s * b0 * y[ROLL_W]
            - u[2]
            + dr_c
            + p[P_DELTA0]
        )
        xi_x = (V + vx + v[0] - s * b0 * yaw_total - (omega + v[3]) * r_c) / V
        xi_y = (vy + r0 * vroll + v[1] - vys) / V - y[YAW_W] - u[4]
        spin = -s * sin_g / r_c + (yaw_total + v[4]) / V
        n, a, b, fx, fy = contact_forces(p, delta, xi_x, xi_y, spin)
        f_lat = fy - s * gamma * n
        forces = add_wheel_forces(forces, s, n, fx, f_lat, r_c, p)
        fy_s -= f_lat
        fz_s -= n - n0
        mx_s -= s * b0 * n
        for k in range(nm):
            base = P_NMODES + 1 + k * MODE_BLOCK + 3 + w * N_SHAPE
            dydt[nq + NQ_RIGID + k] += (
                p[base] * fx + p[base + 1] * f_lat + p[base + 2] * (n - n0) - p[base + 3] * r_c * fx
            )
        write_wheel_diag(diag, w * WHEEL_DIAG, n, xi_x, xi_y, spin, a, b, fx, fy, f_lat, r_c)
    fy_s -= p[P_KBY] * y[Y_S] + p[P_CBY] * vys
    fz_s -= p[P_KBZ] * y[Z_S] + p[P_CBZ] * y[nq + Z_S]
    mx_s -= p[P_KBR] * y[ROLL_S] + p[P_CBR] * y[nq + ROLL_S]
    for m in range(nq):
        dydt[m] = y[nq + m]
    rigid_wheelset_motion(forces, y, nq, PHI, p, dydt, diag)
    dydt[nq + Y_S] = fy_s / p[P_MS]
    dydt[nq + Z_S] = fz_s / p[P_MS]
    dydt[nq + ROLL_S] = mx_s / p[P_ISXX]
    for k in range(nm):
        base = P_NMODES + 1 + k * MODE_BLOCK
        wk = p[base]
        zk = p[base + 1]
        mk = p[base + 2]
        i = NQ_RIGID + k
        dydt[nq + i] = dydt[nq + i] / mk - 2.0 * zk * wk * y[nq + i] - wk * wk * y[i]


@numba.njit(cache=True)
def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):  # noqa: PLR0917 - as rk4_loop
    """This model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
    return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)


@dataclass(frozen=True)
class ModeSpec:
    """One modal coordinate of the flexible wheelset.

    Attributes:
        name: Mode name (e.g. ``torsional``, ``bending_1_vertical``).
        frequency_hz: Natural frequency of the free wheelset (Hz), seed Table 6-2.
        damping_ratio: Modal damping ratio zeta (-), an assumption.
        modal_mass: Generalized mass of the shape as normalized (kg, or kg m^2 for a shape
            normalized to a rotation).
        shape_left: (u_x, u_y, u_z, r_y, r_z) at the left wheel's contact point (m or rad per
            unit modal coordinate).
        shape_right: The same at the right wheel.
    """

    name: str
    frequency_hz: float
    damping_ratio: float
    modal_mass: float
    shape_left: tuple[float, ...]
    shape_right: tuple[float, ...]

    @property
    def omega_radps(self) -> float:
        """Natural angular frequency 2 pi f (rad/s)."""
        return 2.0 * math.pi * self.frequency_hz

    @property
    def stiffness(self) -> float:
        """Modal stiffness m (2 pi f)^2 (N/m, or N m/rad)."""
        return self.modal_mass * self.omega_radps**2


def _number(source: str, param: str, raw: Any, unit: str, low: float, *, strict: bool) -> float:
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise ConfigError(source, param, raw, f"a number ({unit})")
    v = float(raw)
    if not math.isfinite(v) or (v <= low if strict else v < low):
        raise ConfigError(
            source, param, raw, f"a finite number {'>' if strict else '>='} {low:g} ({unit})"
        )
    return v


def _shape(source: str, param: str, raw: Any) -> tuple[float, ...]:
    if not isinstance(raw, list | tuple) or len(raw) != N_SHAPE:
        raise ConfigError(
            source, param, raw, f"a list of {N_SHAPE} numbers ({', '.join(SHAPE_COMPONENTS)})"
        )
    out = []
    for j, value in enumerate(raw):
        if (
            isinstance(value, bool)
            or not isinstance(value, int | float)
            or not math.isfinite(float(value))
        ):
            raise ConfigError(source, f"{param}[{j}]", value, "a finite number")
        out.append(float(value))
    return tuple(out)


def _modes(section: Any, source: str) -> tuple[ModeSpec, ...]:
    if not isinstance(section, Mapping) or not section:
        raise ConfigError(
            source,
            "dynamics.flexible.modes",
            section,
            "a mapping mode name -> {frequency_hz, damping_ratio, modal_mass, "
            "shape_left, shape_right}",
        )
    modes = []
    for name, spec in section.items():
        prefix = f"dynamics.flexible.modes.{name}"
        if not isinstance(spec, Mapping):
            raise ConfigError(source, prefix, spec, "a mapping of the mode's parameters")
        keys = {"frequency_hz", "damping_ratio", "modal_mass", "shape_left", "shape_right"}
        for key in sorted(keys - set(spec)):
            raise ConfigError(source, f"{prefix}.{key}", None, "a value; the parameter is missing")
        for key in sorted(set(spec) - keys):
            raise ConfigError(source, f"{prefix}.{key}", spec[key], "no such mode parameter")
        modes.append(
            ModeSpec(
                name=str(name),
                frequency_hz=_number(
                    source, f"{prefix}.frequency_hz", spec["frequency_hz"], "Hz", 0.0, strict=True
                ),
                damping_ratio=_number(
                    source, f"{prefix}.damping_ratio", spec["damping_ratio"], "-", 0.0, strict=False
                ),
                modal_mass=_number(
                    source,
                    f"{prefix}.modal_mass",
                    spec["modal_mass"],
                    "kg or kg m^2",
                    0.0,
                    strict=True,
                ),
                shape_left=_shape(source, f"{prefix}.shape_left", spec["shape_left"]),
                shape_right=_shape(source, f"{prefix}.shape_right", spec["shape_right"]),
            )
        )
    return tuple(modes)


@dataclass(frozen=True, eq=False)
class FlexibleWheelset(DynamicsModel):
    """A built ``wheelset_flexible`` model: the rigid model plus its modes.

    Attributes:
        rigid: The rigid
        :class:`~polywear_ros.physics.dynamics.models.wheelset_cosleeper.WheelsetCosleeper`
            with the same parameters (wheelset, primary, sleeper, ballast, contact).
        modes: The modal coordinates, in state order.
        source: Where the parameters came from.
        name: "wheelset_flexible".
        wheel_ids: ("1L", "1R").
    """

    rigid: rws.WheelsetCosleeper
    modes: tuple[ModeSpec, ...]
    source: str = "<dict>"
    name: str = NAME
    wheel_ids: tuple[str, ...] = rws.WHEEL_IDS

    @property
    def n_modes(self) -> int:
        """Number of modal coordinates."""
        return len(self.modes)

    @property
    def nq(self) -> int:
        """Number of positions (rigid 9 + modal)."""
        return NQ_RIGID + self.n_modes

    @property
    def n_state(self) -> int:
        """State size 2 nq."""
        return 2 * self.nq

    @property
    def spin_rate_index(self) -> int:
        """State index of the rigid spin rate omega."""
        return self.nq + PHI

    @property
    def parameters(self) -> Mapping[str, float]:
        """The rigid parameters by dotted key (``contact.friction`` etc.)."""
        return self.rigid.parameters

    @property
    def contact(self) -> ContactSetup:
        """Hertz/Kalker constants of the wheel-rail pair."""
        return self.rigid.contact

    n_diag: ClassVar[int] = N_DIAG
    rolling_angle_index: ClassVar[tuple[int, ...]] = (PHI, PHI)  # the rigid rolling angle
    # The module's kernels (numba dispatchers are descriptors: staticmethod keeps them unbound).
    rhs = staticmethod(rhs)
    run = staticmethod(run)

    @property
    def static_normal_force_n(self) -> float:
        """Static normal force of each wheel (N)."""
        return self.rigid.static_normal_force_n

    @property
    def vehicle_mass_per_axle_kg(self) -> float:
        """The rigid model's vehicle mass per axle, 2 N0 / g (kg)."""
        return self.rigid.vehicle_mass_per_axle_kg

    @property
    def spin_inertia_kgm2(self) -> float:
        """The rigid spin inertia with the reflected motor inertia (kg m^2)."""
        return self.rigid.spin_inertia_kgm2

    def modal_index(self, name: str) -> int:
        """State index of a modal coordinate by mode name.

        Raises:
            InputError: Unknown mode name.
        """
        for k, mode in enumerate(self.modes):
            if mode.name == name:
                return NQ_RIGID + k
        raise InputError("mode", name, f"one of {', '.join(m.name for m in self.modes)}")

    @property
    def n_param(self) -> int:
        """Length of the parameter vector: the rigid model's, n_modes, the mode blocks."""
        return P_NMODES + 1 + self.n_modes * MODE_BLOCK

    def rebuild_items(self) -> dict[str, Any]:
        """The rigid model's items and the modes (``flexible.modes``)."""
        modes = {
            m.name: {
                "frequency_hz": m.frequency_hz,
                "damping_ratio": m.damping_ratio,
                "modal_mass": m.modal_mass,
                "shape_left": list(m.shape_left),
                "shape_right": list(m.shape_right),
            }
            for m in self.modes
        }
        return {**self.rigid.rebuild_items(), "flexible.modes": modes}

    def pack_parameters(self, p: npt.NDArray[np.float64], curve: Curve | None) -> None:
        """The rigid model's slots, then n_modes and per mode omega, zeta, mass and shapes.

        Args:
            p: The vector, head filled.
            curve: Steady curve, or None for straight track.
        """
        self.rigid.pack_parameters(p, curve)
        block = [float(self.n_modes)]
        for m in self.modes:
            block += [m.omega_radps, m.damping_ratio, m.modal_mass, *m.shape_left, *m.shape_right]
        p[P_NMODES:] = block

    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]:
        """Static position with pure rolling, modes at rest."""
        y = np.zeros(self.n_state)
        y[self.nq + PHI] = speed_mps / self.parameters["wheelset.radius_m"]
        return y

    def equilibrium_unknowns(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """The rigid unknowns (positions, omega) plus the static modal coordinates."""
        pos = [X_W, Y_W, Z_W, ROLL_W, YAW_W, Y_S, Z_S, ROLL_S]
        if not self.rigid.longitudinal_dof:
            pos.remove(X_W)
        pos += list(range(NQ_RIGID, self.nq))
        unknowns = np.array([*pos, self.nq + PHI], dtype=np.intp)
        residuals = np.array([self.nq + i for i in pos] + [self.nq + PHI], dtype=np.intp)
        return unknowns, residuals

    def linear_state_indices(self) -> npt.NDArray[np.intp]:
        """All states but the rolling angle (and x without the longitudinal freedom)."""
        idx = [i for i in range(self.n_state) if i != PHI]
        if not self.rigid.longitudinal_dof:
            idx.remove(X_W)
            idx.remove(self.nq + X_W)
        return np.array(idx, dtype=np.intp)

    def imbalance_slots(self) -> tuple[int, int]:
        """The rigid wheelset's imbalance slots (P_IMBALANCE, P_IMBALANCE_PHASE)."""
        return (rws.P_IMBALANCE, rws.P_IMBALANCE_PHASE)

    def axle_end_ids(self) -> tuple[str, ...]:
        """Axle-end ids in diagnostic order, named after their wheel."""
        return rws.WHEEL_IDS


def free_modal_system(model: FlexibleWheelset) -> npt.NDArray[np.float64]:
    """State matrix of the free modal subsystem (no contact, no rigid motion).

    x = (q, dq/dt), dx/dt = A x with A = [[0, I], [-diag(w^2), -diag(2 zeta w)]]: the modal
    equations of the free wheelset (seed 6.3.1 without the dummy-ground spring).

    Args:
        model: The flexible wheelset.

    Returns:
        A, shape (2 n_modes, 2 n_modes); its eigenvalues are -zeta w +- i w sqrt(1 - zeta^2), so
        |lambda| / (2 pi) is each mode's natural frequency.
    """
    n = model.n_modes
    w = np.array([m.omega_radps for m in model.modes])
    z = np.array([m.damping_ratio for m in model.modes])
    a = np.zeros((2 * n, 2 * n))
    a[:n, n:] = np.eye(n)
    a[n:, :n] = -np.diag(w**2)
    a[n:, n:] = -np.diag(2.0 * z * w)
    return a


def free_modal_frf(
    model: FlexibleWheelset, frequencies_hz: npt.ArrayLike
) -> dict[str, npt.NDArray[np.complex128]]:
    """Receptance of each mode at the left wheel's contact point, free wheelset (seed 6.3.1).

    For a force F = Re(F e^{i 2 pi f t}) at the contact along the mode's largest translation
    component j at the left wheel, the contact point's displacement along j from that mode is
    H_k(f) = S_kj^2 / (m_k (w_k^2 - (2 pi f)^2 + 2 i zeta_k w_k 2 pi f)) (m/N); a torsional
    shape (rotation only) is reported per unit longitudinal force at the rolling radius
    (S = r0 r_y).

    Args:
        model: The flexible wheelset.
        frequencies_hz: Frequencies (Hz), finite, >= 0.

    Returns:
        Mode name -> complex receptance (m/N), shape (nf,).

    Raises:
        InputError: Bad frequencies.
    """
    f = finite_array("frequencies_hz", frequencies_hz, "finite frequencies >= 0 (Hz)")
    if f.ndim != 1 or np.any(f < 0):
        raise InputError("frequencies_hz", frequencies_hz, "a 1-D array of frequencies >= 0")
    r0 = model.parameters["wheelset.radius_m"]
    w = 2.0 * np.pi * f
    out: dict[str, npt.NDArray[np.complex128]] = {}
    for m in model.modes:
        shape = np.asarray(m.shape_left[:3], dtype=np.float64)
        if np.max(np.abs(shape)) > 0.0:
            s = float(shape[np.argmax(np.abs(shape))])
        else:
            s = r0 * m.shape_left[3]
        wk = m.omega_radps
        out[m.name] = np.asarray(
            s * s / (m.modal_mass * (wk**2 - w**2 + 2j * m.damping_ratio * wk * w)),
            dtype=np.complex128,
        )
    return out


def build(section: Mapping[str, Any], source: str = "<dict>") -> FlexibleWheelset:
    """Build the model from its ``dynamics`` section: the rigid parameters plus ``flexible``.

    Args:
        section: The mapping under ``dynamics``; ``flexible.modes`` maps a mode name to
            frequency_hz, damping_ratio, modal_mass, shape_left, shape_right.
        source: File name for error messages.

    Returns:
        The model.

    Raises:
        ConfigError: A missing, unknown or out-of-range parameter.
    """
    rest = {k: v for k, v in section.items() if k not in {"flexible", "model"}}
    flexible = section.get("flexible")
    if not isinstance(flexible, Mapping):
        raise ConfigError(source, "dynamics.flexible", flexible, "a mapping with 'modes'")
    for key in flexible:
        if key != "modes":
            raise ConfigError(
                source,
                f"dynamics.flexible.{key}",
                flexible[key],
                "no such parameter (only 'modes')",
            )
    modes = _modes(flexible.get("modes"), source)
    rigid = rws.build(rest, source, model=NAME)
    return FlexibleWheelset(rigid=rigid, modes=modes, source=source)


register_model(NAME, build)
