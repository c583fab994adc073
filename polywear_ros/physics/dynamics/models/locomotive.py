"""Model ``locomotive``: the seed's 4-axle electric locomotive on co-running sleepers (seed 5.4.1).

Rigid bodies (config/locomotive.yaml): a carbody, two bogie frames, four wheelsets (wheels
"1L", "1R" .. "4L", "4R", wheelset 1 leading), four axle-hung (nose-suspended) traction motors
and a co-running sleeper under every wheelset on the track of seed 5.4.2, whose vertical support
stiffness varies with the sleeper passing (seed 5.4.1: "the sleeper passing frequency is defined
in the ballast force element"), k(x) = k0 (1 + eps cos(2 pi x / a + phase)) with x the position
of the wheelset along the track (:func:`polywear_ros.physics.excitation.sleeper_stiffness_factor`).

Freedoms (small displacements from the static position on a perfect track; frames of
docs/conventions.md 3, x forward, y left, z up; roll about +x, pitch about +y, yaw about +z):

* carbody and bogie frames: lateral, vertical, roll, pitch, yaw (the longitudinal motion is the
  prescribed run at the speed V(t): the traction is balanced at the couplers);
* wheelsets: longitudinal, lateral, vertical, roll, yaw and the rolling angle phi (spin rate
  omega = V / r0 in pure rolling; the axle boxes and bearings do not turn with it);
* motors: all six; each hangs on its axle by two suspension bearings (stiff bushings at the
  axle centre line, so the motor pivots about the axle) and on its bogie frame by a vertical
  nose link; the traction torque acts on the axle and its reaction on the motor;
* sleepers: lateral, vertical, roll on the track springs and dampers.

Every suspension element is a zero-length bushing between two body points (or a body and the
ground) with stiffness and damping along x, y, z; the secondary dampers are bilinear (damping c
up to a knee velocity, ratio * c above it: the non-linear dampers of seed 5.4.1). Its force on
body a is F_static - k (u_a - u_b) - c(v_a - v_b), with u the point displacement
u = (x + theta r_z - psi r_y, y + psi r_x - phi r_z, z + phi r_y - theta r_x) and F_static the
static load the element carries (gravity acts on every body), computed from the load path of the
symmetric vehicle so that the zero state is the static equilibrium: each wheel then carries
N0 = M g / 8. The wheel-rail contact is that of
:mod:`polywear_ros.physics.dynamics.models.wheelset_cosleeper`
(the same kinematics, Hertz and creep forces of :mod:`polywear_ros.physics.dynamics.wheel_rail`),
with
the track irregularity read under each wheelset at its own position (wheelset i is L_i behind
wheelset 1, whose contact position is the result's ``distance_m``).

Curves (docs/architecture.md 4.6: steady-state terms): a steady :class:`Curve` or a
:class:`CurveTrack` with linear transitions. Every body is described in its own track frame (on the
centreline at its position along the track, along the local tangent, rolled by the local cant angle
asin(cant / 2 b0)); each vehicle body gets the fictitious centrifugal force -m V^2 / R and the
gravity of the canted frame (the sleepers only the gravity: they do not travel); a suspension
element between bodies at different track positions sees the offset of their frames
(kappa (rx_b^2 - rx_a^2) / 2 laterally, the relative yaw kappa (x_a - x_b) and in transitions the
relative roll, i.e. the track twist); the creepages use the absolute yaw rate (psi' + V / R), so
the rolling-radius difference of a lateral shift balances the curve's longitudinal creepage.
Not modelled: the rates of change of curvature and cant in transitions.

Flange contact (config ``flange``, docs/decisions.md): when a wheel's lateral displacement
relative to its rail exceeds the flange clearance, a second contact on the flange flank
(:func:`polywear_ros.physics.dynamics.wheel_rail.flange_contact`): a stiff linear lateral
spring-damper
for the rail's lateral flexibility gives the lateral component of the flange normal force, the
flange angle its vertical component (which unloads the tread), and regularized Coulomb friction
on the flank opposes the flange's sliding (longitudinal, from the larger flange radius, and
lateral, from the angle of attack). It acts at the contact point s b0 across and r0 + dr +
``radius_increase_m`` below the axle, its reaction on the sleeper. It is inactive (the forces
bit for bit those of the tread-only model) while every |y_rel| stays below the clearance, as on
straight track with small lateral motion. The flange's forces are in the wheel's ``D_FY_TOTAL``
(lateral) and in the model's flange columns (``flange_diag_base``, ``FLANGE_DIAG`` per wheel),
which :func:`polywear_ros.physics.dynamics.simulate` adds to the vertical wheel-rail force.

Simplifications (docs/decisions.md): no gyroscopic terms; no gear or rotor torsion (the rotor
inertia is reflected onto the axle spin); principal inertia axes at the centres of gravity.

Varying speed (docs/decisions.md D23): within one ``run`` call the vehicle may accelerate at a
constant a = p[P_ACCEL]: V(t) = V0 + a t replaces V in the creepages, the yaw rates
psi' + V kappa, the flange sliding, the curve's centrifugal force m V(t)^2 kappa, and every
wheelset's and body's track position is x(t) - L_i with x(t) = x0 + V0 t + a t^2 / 2 (the
irregularity, the sleeper passing and the curve layout under it). The coordinates are relative
to the frame moving with the vehicle at V(t), so Newton's second law there adds the d'Alembert
force -m a to the longitudinal equation of every body with a longitudinal freedom (the wheelsets
and the motors):

    m_i (d^2x_i/dt^2) = sum F_x,i - m_i a,        Iyy_i (domega_i/dt) = T - sum r_c Fx

The carbody and the bogie frames have no longitudinal freedom: they are the prescribed frame
moving at V(t), and their inertia -m a is carried by the primary springs' longitudinal
deflection (no pitching load transfer from the carbody's inertia at its height). The spin needs
no extra term: omega follows V(t) / r0 through the creep force, which the drive torque supplies
(:func:`polywear_ros.physics.dynamics.simulate`: T_a = r0 M a + I a / r0 per axle, M the
vehicle mass per axle). The longitudinal accelerations of the axle boxes and body points are the
inertial ones (a added), as an accelerometer reads them.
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
from polywear_ros.physics.dynamics.integrator import rk4_loop
from polywear_ros.physics.dynamics.parameters import (
    CONTACT_SPECS,
    GRAVITY_SPECS,
    N_HEAD,
    P_ACCEL,
    P_B0,
    P_DELTA0,
    P_GAMMA,
    P_IRR_DX,
    P_IRR_X0,
    P_R0,
    P_TORQUE,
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
    FL_FX,
    FL_FY,
    FL_FZ,
    FL_N,
    FL_PENETRATION,
    FLANGE_DIAG,
    WHEEL_DIAG,
    ContactSetup,
    flange_contact,
    write_wheel_diag,
)

__all__ = ["BODY_NAMES", "NAME", "PARAMETER_SPECS", "CurveTrack", "Locomotive", "build"]

NAME = "locomotive"
N_AXLES = 4
WHEEL_IDS = ("1L", "1R", "2L", "2R", "3L", "3R", "4L", "4R")
POINT_IDS = (
    "bogie_frame_1",
    "bogie_frame_2",
    "cab_front",
    "cab_rear",
    "motor_1",
    "motor_2",
    "motor_3",
    "motor_4",
)

# Bodies and their active freedoms (0 x, 1 y, 2 z, 3 roll, 4 pitch, 5 yaw).
CARBODY = 0
FRAME0 = 1  # frames 1, 2 (front, rear)
WS0 = 3  # wheelsets 3..6
MOTOR0 = 7  # motors 7..10
SLEEPER0 = 11  # sleepers 11..14
NB = 15
BODY_NAMES = (
    "carbody",
    "bogie_frame_1",
    "bogie_frame_2",
    "wheelset_1",
    "wheelset_2",
    "wheelset_3",
    "wheelset_4",
    "motor_1",
    "motor_2",
    "motor_3",
    "motor_4",
    "sleeper_1",
    "sleeper_2",
    "sleeper_3",
    "sleeper_4",
)
DOF_NAMES = ("x", "y", "z", "roll", "pitch", "yaw")
_ACTIVE = [(1, 2, 3, 4, 5)] * 3 + [(0, 1, 2, 3, 4, 5)] * 8 + [(1, 2, 3)] * 4


def _dof_map() -> npt.NDArray[np.int64]:
    dof = np.full((NB, 6), -1, dtype=np.int64)
    j = 0
    for b, active in enumerate(_ACTIVE):
        for k in active:
            dof[b, k] = j
            j += 1
    return dof


DOF = _dof_map()
NQ = int(DOF.max()) + 1
N_STATE = 2 * NQ
PHI_INDEX = np.array([DOF[WS0 + i, 4] for i in range(N_AXLES)], dtype=np.int64)
STATE_NAMES = tuple(
    [f"{BODY_NAMES[b]}.{DOF_NAMES[k]}" for b in range(NB) for k in range(6) if DOF[b, k] >= 0]
    + [
        f"{BODY_NAMES[b]}.{DOF_NAMES[k]}_rate"
        for b in range(NB)
        for k in range(6)
        if DOF[b, k] >= 0
    ]
)

# Connections: primary (8), secondary (4), motor bearings (8), nose links (4), track (8).
N_CONN = 32
CS = 21  # floats per connection in p: r_a(3), r_b(3), k(3), c(3), F_static(3), knee(3), ratio(3)


def _topology() -> tuple[npt.NDArray[np.int64], npt.NDArray[np.int64], npt.NDArray[np.int64]]:
    a, b, axle = [], [], []
    for i in range(N_AXLES):  # primary: frame above, wheelset below
        for _ in range(2):
            a.append(FRAME0 + i // 2)
            b.append(WS0 + i)
            axle.append(-1)
    for j in range(2):  # secondary: carbody above, frame below
        for _ in range(2):
            a.append(CARBODY)
            b.append(FRAME0 + j)
            axle.append(-1)
    for i in range(N_AXLES):  # suspension bearings: motor on its axle
        for _ in range(2):
            a.append(MOTOR0 + i)
            b.append(WS0 + i)
            axle.append(-1)
    for i in range(N_AXLES):  # nose link: motor on its frame
        a.append(MOTOR0 + i)
        b.append(FRAME0 + i // 2)
        axle.append(-1)
    for i in range(N_AXLES):  # track under the sleeper: sleeper on the ground
        for _ in range(2):
            a.append(SLEEPER0 + i)
            b.append(-1)
            axle.append(i)
    return (
        np.array(a, dtype=np.int64),
        np.array(b, dtype=np.int64),
        np.array(axle, dtype=np.int64),
    )


CONN_A, CONN_B, CONN_AXLE = _topology()
POINT_BODY = np.array(
    [FRAME0, FRAME0 + 1, CARBODY, CARBODY, MOTOR0, MOTOR0 + 1, MOTOR0 + 2, MOTOR0 + 3],
    dtype=np.int64,
)
N_POINTS = POINT_BODY.size
N_BOXES = 2 * N_AXLES
FLANGE_BASE = len(WHEEL_IDS) * WHEEL_DIAG + N_BOXES * BOX_DIAG + N_POINTS * BOX_DIAG
N_DIAG = FLANGE_BASE + len(WHEEL_IDS) * FLANGE_DIAG

# Parameter vector: the shared head (parameters.py), the sleeper passing, per-axle rail-input
# multipliers and track offsets, then tables.
(P_EPS, P_SLEEPER_A, P_SLEEPER_PHASE) = range(N_HEAD, N_HEAD + 3)
P_RAIL_MASK = N_HEAD + 3
P_OFFSET = P_RAIL_MASK + N_AXLES
P_BODY = P_OFFSET + N_AXLES
BS = 5  # 1/m, 1/Ixx, 1/Iyy (spin inertia for wheelsets), 1/Izz, weight m g
P_CONN = P_BODY + NB * BS
P_BOX = P_CONN + N_CONN * CS
P_POINT = P_BOX + N_BOXES * 3
# Curve (steady-state terms): curvature and signed sin(cant angle) of the full curve, the layout
# (mode 0 straight, 1 steady curve everywhere, 2 transition-curve-transition), gravity, and the
# distance of every body's centre of gravity behind wheelset 1 along the track.
P_CURVE = P_POINT + N_POINTS * 3
(P_KAPPA, P_SIN_CANT, P_CURVE_MODE, P_CURVE_S1, P_CURVE_LT, P_CURVE_LC, P_GRAVITY) = range(
    P_CURVE, P_CURVE + 7
)
P_BODY_OFFSET = P_CURVE + 7
# Flange contact: clearance, sin and cos of the flange angle, lateral stiffness and damping,
# friction, flange radius increase over r0, friction regularization velocity.
P_FLANGE = P_BODY_OFFSET + NB
(P_FL_CLEAR, P_FL_SIN, P_FL_COS, P_FL_K, P_FL_C, P_FL_MU, P_FL_DR, P_FL_VREG) = range(
    P_FLANGE, P_FLANGE + 8
)
N_PARAM = P_FLANGE + 8

_INERTIA = ParameterSpec("kg m^2", inclusive=False)
PARAMETER_SPECS: dict[str, ParameterSpec] = {
    **GRAVITY_SPECS,
    **{
        f"{body}.{key}": (ParameterSpec("kg", inclusive=False) if key == "mass_kg" else _INERTIA)
        for body in ("carbody", "bogie", "wheelset", "motor")
        for key in ("mass_kg", "ixx_kgm2", "iyy_kgm2", "izz_kgm2")
    },
    "carbody.cg_height_m": ParameterSpec("m", inclusive=False),
    "carbody.cab_x_m": ParameterSpec("m"),
    "carbody.cab_height_m": ParameterSpec("m"),
    "bogie.cg_height_m": ParameterSpec("m", inclusive=False),
    "bogie.half_distance_m": ParameterSpec("m", inclusive=False),
    "wheelset.radius_m": ParameterSpec("m", inclusive=False),
    "wheelset.contact_half_spacing_m": ParameterSpec("m", inclusive=False),
    "wheelset.half_wheelbase_m": ParameterSpec("m", inclusive=False),
    "motor.cg_offset_m": ParameterSpec("m"),
    "motor.nose_offset_m": ParameterSpec("m", inclusive=False),
    "motor.bearing_half_spacing_m": ParameterSpec("m", inclusive=False),
    "motor.bearing_kx_npm": ParameterSpec("N/m", inclusive=False),
    "motor.bearing_ky_npm": ParameterSpec("N/m", inclusive=False),
    "motor.bearing_kz_npm": ParameterSpec("N/m", inclusive=False),
    "motor.bearing_c_nspm": ParameterSpec("N s/m"),
    "motor.nose_kz_npm": ParameterSpec("N/m", inclusive=False),
    "motor.nose_cz_nspm": ParameterSpec("N s/m"),
    "motor.rotor_inertia_on_axle_kgm2": ParameterSpec("kg m^2"),
    "primary.half_spacing_m": ParameterSpec("m", inclusive=False),
    **{f"primary.{k}_npm": ParameterSpec("N/m") for k in ("kx", "ky", "kz")},
    **{f"primary.{c}_nspm": ParameterSpec("N s/m") for c in ("cx", "cy", "cz")},
    "secondary.half_spacing_m": ParameterSpec("m", inclusive=False),
    "secondary.height_m": ParameterSpec("m", inclusive=False),
    **{f"secondary.{k}_npm": ParameterSpec("N/m") for k in ("kx", "ky", "kz")},
    **{f"secondary.{c}_nspm": ParameterSpec("N s/m") for c in ("cx", "cy", "cz")},
    **{
        f"secondary.{c}_knee_mps": ParameterSpec(
            "m/s, .inf for a linear damper", inclusive=False, infinite=True
        )
        for c in ("cx", "cy", "cz")
    },
    **{f"secondary.{c}_ratio": ParameterSpec("-") for c in ("cx", "cy", "cz")},
    "sleeper.mass_kg": ParameterSpec("kg", inclusive=False),
    "sleeper.ixx_kgm2": ParameterSpec("kg m^2", inclusive=False),
    "track.kz_npm": ParameterSpec("N/m", inclusive=False),
    "track.cz_nspm": ParameterSpec("N s/m"),
    "track.ky_npm": ParameterSpec("N/m"),
    "track.cy_nspm": ParameterSpec("N s/m"),
    "track.support_half_spacing_m": ParameterSpec("m", inclusive=False),
    "track.sleeper_spacing_m": ParameterSpec("m", inclusive=False),
    "track.sleeper_passing_eps": ParameterSpec("-", below=1.0),
    "track.sleeper_passing_phase_rad": ParameterSpec("rad", -math.inf, inclusive=False),
    **CONTACT_SPECS,
    "flange.clearance_m": ParameterSpec("m", inclusive=False),
    "flange.angle_deg": ParameterSpec("deg, below 90", inclusive=False, below=90.0),
    "flange.lateral_stiffness_npm": ParameterSpec("N/m", inclusive=False),
    "flange.lateral_damping_nspm": ParameterSpec("N s/m"),
    "flange.friction": ParameterSpec("-"),
    "flange.radius_increase_m": ParameterSpec("m"),
    "flange.slide_regularization_mps": ParameterSpec("m/s", inclusive=False),
}


@numba.njit(cache=True, inline="always")
def _damper(c: float, v: float, knee: float, ratio: float) -> float:
    """Bilinear damper force c v up to |v| = knee, slope ratio * c above (numba)."""
    av = abs(v)
    if av <= knee:
        return c * v
    f = c * knee + ratio * c * (av - knee)
    return f if v > 0.0 else -f


@numba.njit(cache=True, inline="always")
def _curve_fraction(s: float, mode: float, s1: float, lt: float, lc: float) -> float:
    """Fraction of the full curvature and cant at track position s (numba).

    Mode 0: straight (0); 1: the steady curve everywhere (1); 2: straight until s1, a linear
    ramp over the transition lt, the circular part lc, a linear ramp down over lt, straight.
    """
    if mode < 0.5:
        return 0.0
    if mode < 1.5:
        return 1.0
    u = s - s1
    if u <= 0.0:
        return 0.0
    if u < lt:
        return u / lt
    u -= lt
    if u <= lc:
        return 1.0
    u -= lc
    if u < lt:
        return 1.0 - u / lt
    return 0.0


@numba.njit(cache=True, inline="always")
def _apply_contact(  # noqa: PLR0917 - numba helper with positional arguments
    f: npt.NDArray[np.float64],
    wheelset: int,
    sleeper: int,
    across: float,
    lateral_arm: float,
    longitudinal_arm: float,
    fx: float,
    fy: float,
    fz: float,
) -> None:
    """Add a contact force on a wheelset and its reaction on the sleeper (numba).

    The force (fx, fy, fz) on the wheel acts ``across`` (s b0) from the centre line and below
    the axle: ``lateral_arm`` for the roll moment of fy, ``longitudinal_arm`` for the spin
    moment of fx (r0 and r_c for the tread contact, the flange radius for the flange).
    """
    f[wheelset, 0] += fx
    f[wheelset, 1] += fy
    f[wheelset, 2] += fz
    f[wheelset, 3] += across * fz + lateral_arm * fy
    f[wheelset, 4] -= longitudinal_arm * fx
    f[wheelset, 5] -= across * fx
    f[sleeper, 1] -= fy
    f[sleeper, 2] -= fz
    f[sleeper, 3] -= across * fz


@numba.njit(cache=True)
def rhs(  # noqa: PLR0917 - the integrator's signature
    t: float,
    y: npt.NDArray[np.float64],
    p: npt.NDArray[np.float64],
    irr: npt.NDArray[np.float64],
    oor: npt.NDArray[np.float64],
    dydt: npt.NDArray[np.float64],
    diag: npt.NDArray[np.float64],
) -> None:
    """Right-hand side of the locomotive on co-running sleepers (numba njit).

    Args:
        t: Time (s).
        y: State (N_STATE,): the active positions (layout DOF of this module), then their rates.
        p: Parameter vector (layout P_* of this module).
        irr: Track table (4, M) (:mod:`polywear_ros.physics.dynamics.tables`).
        oor: OOR table (8, N), rows in WHEEL_IDS order.
        dydt: Output, the state derivative (N_STATE,).
        diag: Output (N_DIAG,): WHEEL_DIAG columns per wheel, BOX_DIAG per axle end (1L .. 4R),
            then BOX_DIAG (x, y, z acceleration) per output point (POINT_IDS).
    """
    q = np.zeros((NB, 6))
    v = np.zeros((NB, 6))
    f = np.zeros((NB, 6))
    for b in range(NB):
        for k in range(6):
            j = DOF[b, k]
            if j >= 0:
                q[b, k] = y[j]
                v[b, k] = y[NQ + j]
        f[b, 2] = -p[P_BODY + b * BS + 4]
    for i in range(N_AXLES):  # the axle boxes do not turn with the wheel
        q[WS0 + i, 4] = 0.0
        v[WS0 + i, 4] = 0.0
    V = run_speed(p, t)
    x_run = run_position(p, t)  # contact position of wheelset 1
    two_pi = 2.0 * math.pi
    # Curve: every body in its own track frame (on the centreline at its position, along the
    # local tangent, rolled by the local cant); the fictitious centrifugal force and gravity in
    # that frame act on the vehicle bodies (the sleepers do not travel: gravity only).
    kappa_b = np.zeros(NB)
    sin_b = np.zeros(NB)
    curved = p[P_CURVE_MODE] > 0.5
    if curved:
        g = p[P_GRAVITY]
        for b in range(NB):
            frac = _curve_fraction(
                x_run - p[P_BODY_OFFSET + b],
                p[P_CURVE_MODE],
                p[P_CURVE_S1],
                p[P_CURVE_LT],
                p[P_CURVE_LC],
            )
            kappa_b[b] = frac * p[P_KAPPA]
            sin_b[b] = frac * p[P_SIN_CANT]
            cos_c = math.sqrt(1.0 - sin_b[b] * sin_b[b])
            m = 1.0 / p[P_BODY + b * BS]
            ac = V * V * kappa_b[b] if b < SLEEPER0 else 0.0
            f[b, 1] += -m * (ac * cos_c - g * sin_b[b])
            f[b, 2] += -m * (ac * sin_b[b] + g * cos_c) + m * g
    # Suspension and track elements.
    for c in range(N_CONN):
        a = CONN_A[c]
        bb = CONN_B[c]
        o = P_CONN + c * CS
        rax = p[o]
        ray = p[o + 1]
        raz = p[o + 2]
        dx = q[a, 0] + q[a, 4] * raz - q[a, 5] * ray
        dy = q[a, 1] + q[a, 5] * rax - q[a, 3] * raz
        dz = q[a, 2] + q[a, 3] * ray - q[a, 4] * rax
        dvx = v[a, 0] + v[a, 4] * raz - v[a, 5] * ray
        dvy = v[a, 1] + v[a, 5] * rax - v[a, 3] * raz
        dvz = v[a, 2] + v[a, 3] * ray - v[a, 4] * rax
        rbx = p[o + 3]
        rby = p[o + 4]
        rbz = p[o + 5]
        if bb >= 0:
            dx -= q[bb, 0] + q[bb, 4] * rbz - q[bb, 5] * rby
            dy -= q[bb, 1] + q[bb, 5] * rbx - q[bb, 3] * rbz
            dz -= q[bb, 2] + q[bb, 3] * rby - q[bb, 4] * rbx
            dvx -= v[bb, 0] + v[bb, 4] * rbz - v[bb, 5] * rby
            dvy -= v[bb, 1] + v[bb, 5] * rbx - v[bb, 3] * rbz
            dvz -= v[bb, 2] + v[bb, 3] * rby - v[bb, 4] * rbx
            if curved:  # the frames of a and b differ: offset, yaw and roll of the track
                kc = 0.5 * (kappa_b[a] + kappa_b[bb])
                d_roll = math.asin(sin_b[bb]) - math.asin(sin_b[a])  # roll of a's frame in b's
                dx -= kc * (rbx - rax) * ray
                dy += 0.5 * kc * (rbx * rbx - rax * rax) - d_roll * raz
                dz += d_roll * ray
        factor = 1.0
        ax_i = CONN_AXLE[c]
        if ax_i >= 0:
            xs = x_run - p[P_OFFSET + ax_i]
            factor = 1.0 + p[P_EPS] * math.cos(two_pi * xs / p[P_SLEEPER_A] + p[P_SLEEPER_PHASE])
        fx = p[o + 12] - p[o + 6] * dx - _damper(p[o + 9], dvx, p[o + 15], p[o + 18])
        fy = p[o + 13] - p[o + 7] * dy - _damper(p[o + 10], dvy, p[o + 16], p[o + 19])
        fz = factor * (p[o + 14] - p[o + 8] * dz) - _damper(p[o + 11], dvz, p[o + 17], p[o + 20])
        f[a, 0] += fx
        f[a, 1] += fy
        f[a, 2] += fz
        f[a, 3] += ray * fz - raz * fy
        f[a, 4] += raz * fx - rax * fz
        f[a, 5] += rax * fy - ray * fx
        if bb >= 0:
            f[bb, 0] -= fx
            f[bb, 1] -= fy
            f[bb, 2] -= fz
            f[bb, 3] -= rby * fz - rbz * fy
            f[bb, 4] -= rbz * fx - rbx * fz
            f[bb, 5] -= rbx * fy - rby * fx
    # Wheel-rail contacts (as wheelset_cosleeper, per wheelset on its own sleeper).
    r0 = p[P_R0]
    b0 = p[P_B0]
    gamma = p[P_GAMMA]
    sin_g = math.sin(gamma)
    for i in range(N_AXLES):
        w_b = WS0 + i
        s_b = SLEEPER0 + i
        f[w_b, 4] = p[P_TORQUE]  # the bearings carry no moment about the axle
        f[MOTOR0 + i, 4] -= p[P_TORQUE]  # reaction of the traction torque on the motor
        xc = x_run - p[P_OFFSET + i]
        mask = p[P_RAIL_MASK + i]
        phi = y[PHI_INDEX[i]]
        omega = y[NQ + PHI_INDEX[i]]
        yaw_rate = v[w_b, 5] + V * kappa_b[w_b]  # absolute: the track frame turns at V / R
        for w in range(2):
            s = 1.0 if w == 0 else -1.0
            z_irr, _ = track_interp(irr, w, xc, p[P_IRR_X0], p[P_IRR_DX])
            y_irr, y_slope = track_interp(irr, 2 + w, xc, p[P_IRR_X0], p[P_IRR_DX])
            z_irr *= mask
            y_irr *= mask
            y_slope *= mask
            dr = periodic_interp(oor, 2 * i + w, phi)
            y_rel = q[w_b, 1] + r0 * q[w_b, 3] - q[s_b, 1] - y_irr
            dr_c = dr + s * gamma * y_rel
            r_c = r0 + dr_c
            delta = (
                q[s_b, 2]
                + s * b0 * q[s_b, 3]
                + z_irr
                - q[w_b, 2]
                - s * b0 * q[w_b, 3]
                + dr_c
                + p[P_DELTA0]
            )
            xi_x = (V + v[w_b, 0] - s * b0 * yaw_rate - omega * r_c) / V
            xi_y = (v[w_b, 1] + r0 * v[w_b, 3] - v[s_b, 1]) / V - q[w_b, 5]
            spin = -s * sin_g / r_c + yaw_rate / V
            n, sa, sb, cfx, cfy = contact_forces(p, delta, xi_x, xi_y, spin)
            f_lat = cfy - s * gamma * n
            _apply_contact(f, w_b, s_b, s * b0, r0, r_c, cfx, f_lat, n)
            k = (2 * i + w) * WHEEL_DIAG
            write_wheel_diag(diag, k, n, xi_x, xi_y, spin, sa, sb, cfx, cfy, f_lat, r_c)
            # Flange contact (inactive, nothing added, while |y_rel| < clearance).
            vy_rel = v[w_b, 1] + r0 * v[w_b, 3] - v[s_b, 1] - V * y_slope
            r_f = r0 + dr + p[P_FL_DR]
            slide_x = V + v[w_b, 0] - s * b0 * yaw_rate - omega * r_f
            slide_y = vy_rel + (r_f - r0) * v[w_b, 3] - V * q[w_b, 5]
            nf, ffx, ffy, ffz, pen = flange_contact(
                s,
                y_rel,
                vy_rel,
                slide_x,
                slide_y,
                p[P_FL_CLEAR],
                p[P_FL_SIN],
                p[P_FL_COS],
                p[P_FL_K],
                p[P_FL_C],
                p[P_FL_MU],
                p[P_FL_VREG],
            )
            if nf > 0.0:
                _apply_contact(f, w_b, s_b, s * b0, r_f, r_f, ffx, ffy, ffz)
                diag[k + 8] = f_lat + ffy
            kf = FLANGE_BASE + (2 * i + w) * FLANGE_DIAG
            diag[kf + FL_N] = nf
            diag[kf + FL_FX] = ffx
            diag[kf + FL_FY] = ffy
            diag[kf + FL_FZ] = ffz
            diag[kf + FL_PENETRATION] = pen
    # Accelerations (principal axes at the centres of gravity, small angles).
    acc = np.zeros((NB, 6))
    for b in range(NB):
        o = P_BODY + b * BS
        for k in range(6):
            j = DOF[b, k]
            if j >= 0:
                inv = p[o] if k < 3 else p[o + k - 2]
                acc[b, k] = f[b, k] * inv
                if k == 0:  # d'Alembert -m a of the frame moving at V(t)
                    acc[b, k] -= p[P_ACCEL]
                dydt[j] = y[NQ + j]
                dydt[NQ + j] = acc[b, k]
    base = len(WHEEL_IDS) * WHEEL_DIAG
    for e in range(N_BOXES + N_POINTS):
        if e < N_BOXES:
            b = WS0 + e // 2
            o = P_BOX + 3 * e
            alpha_y = 0.0  # the axle box does not spin
        else:
            b = POINT_BODY[e - N_BOXES]
            o = P_POINT + 3 * (e - N_BOXES)
            alpha_y = acc[b, 4]
        rx = p[o]
        ry = p[o + 1]
        rz = p[o + 2]
        k = base + e * BOX_DIAG
        diag[k + 0] = acc[b, 0] + alpha_y * rz - acc[b, 5] * ry + p[P_ACCEL]  # inertial
        diag[k + 1] = acc[b, 1] + acc[b, 5] * rx - acc[b, 3] * rz
        diag[k + 2] = acc[b, 2] + acc[b, 3] * ry - alpha_y * rx


@numba.njit(cache=True)
def run(y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag):  # noqa: PLR0917 - as rk4_loop
    """This model's cached RK4 entry point (:mod:`~polywear_ros.physics.dynamics.integrator`)."""
    return rk4_loop(rhs, y0, p, irr, oor, t0, dt, n_sub, n_out, n_diag)


@dataclass(frozen=True)
class CurveTrack(Curve):
    """A curve with linear transitions (seed Table 5-2): straight, ramp, circular arc, ramp.

    Curvature and cant both rise linearly from 0 over the entry transition, stay at 1 / radius
    and the cant over the circular part and fall linearly over the exit transition (steady-state
    terms: the rates of change of curvature and cant along the track are not modelled).

    Attributes:
        radius_m: Radius of the circular part (m), > 0 left-hand, < 0 right-hand curve.
        cant_m: Cant of the circular part (m), >= 0, raising the outer rail.
        transition_m: Length of each transition (m), >= 0.
        circular_m: Length of the circular part (m), >= 0.
        start_m: Track position where the entry transition begins (m), in the coordinate of the
            contact position of wheelset 1 (``start_distance_m + V t``).
    """

    transition_m: float = 0.0
    circular_m: float = 0.0
    start_m: float = 0.0

    def __post_init__(self) -> None:
        super().__post_init__()
        for name in ("transition_m", "circular_m"):
            value = getattr(self, name)
            if not math.isfinite(value) or value < 0.0:
                raise InputError(f"curve.{name}", value, "a finite length >= 0 (m)")
        if not math.isfinite(self.start_m):
            raise InputError("curve.start_m", self.start_m, "a finite position (m)")

    @property
    def end_m(self) -> float:
        """Track position where the exit transition ends (m)."""
        return self.start_m + 2.0 * self.transition_m + self.circular_m


def _validate(section: Mapping[str, Any], source: str) -> dict[str, float]:
    values, _ = validate_parameters(section, source, NAME, PARAMETER_SPECS)
    if values["motor.cg_offset_m"] >= values["motor.nose_offset_m"]:
        raise ConfigError(
            source,
            "dynamics.motor.cg_offset_m",
            values["motor.cg_offset_m"],
            "a centre of gravity between the axle and the nose (< nose_offset_m)",
        )
    return values


@dataclass(frozen=True)
class Layout:
    """Nominal geometry and the static loads of the load path (SI, x from the carbody centre).

    Attributes:
        axle_x_m: x of the wheelset centres (m), wheelset 1 first (leading).
        frame_x_m: x of the bogie centres (m).
        motor_dir: Direction from each axle to its motor's nose (+1 forward, -1 backward).
        track_offset_m: Distance of each wheelset behind wheelset 1 along the track (m).
        wheel_load_n: Static normal force of every wheel N0 (N).
        primary_load_n: Static load of one primary spring (N).
        bearing_load_n: Static load of one motor suspension bearing (N).
        nose_load_n: Static load of one nose link (N).
        secondary_load_n: Static load of one secondary spring group (N).
        total_mass_kg: Mass of the vehicle (without the sleepers) (kg).
    """

    axle_x_m: tuple[float, ...]
    frame_x_m: tuple[float, float]
    motor_dir: tuple[float, ...]
    track_offset_m: tuple[float, ...]
    wheel_load_n: float
    primary_load_n: float
    bearing_load_n: float
    nose_load_n: float
    secondary_load_n: float
    total_mass_kg: float


def layout(q: Mapping[str, float]) -> Layout:
    """Geometry and static load path of the symmetric locomotive (both noses inboard).

    Args:
        q: Validated parameters.

    Returns:
        The :class:`Layout`.
    """
    g = q["gravity_mps2"]
    lb = q["bogie.half_distance_m"]
    aw = q["wheelset.half_wheelbase_m"]
    frame_x = (lb, -lb)
    axle_x = (lb + aw, lb - aw, -lb + aw, -lb - aw)
    motor_dir = (-1.0, 1.0, -1.0, 1.0)  # towards the bogie centre
    m_c, m_b = q["carbody.mass_kg"], q["bogie.mass_kg"]
    m_w, m_m = q["wheelset.mass_kg"], q["motor.mass_kg"]
    e, ln = q["motor.cg_offset_m"], q["motor.nose_offset_m"]
    nose = m_m * g * e / ln
    bearing = 0.5 * (m_m * g - nose)
    secondary = 0.25 * m_c * g
    primary = 0.25 * (m_b * g + 2.0 * secondary + 2.0 * nose)
    wheel = 0.5 * (m_w * g + 2.0 * primary + 2.0 * bearing)
    return Layout(
        axle_x_m=axle_x,
        frame_x_m=frame_x,
        motor_dir=motor_dir,
        track_offset_m=tuple(axle_x[0] - x for x in axle_x),
        wheel_load_n=wheel,
        primary_load_n=primary,
        bearing_load_n=bearing,
        nose_load_n=nose,
        secondary_load_n=secondary,
        total_mass_kg=m_c + 2 * m_b + 4 * (m_w + m_m),
    )


@dataclass(frozen=True, eq=False)
class Locomotive(DynamicsModel):
    """A built ``locomotive`` model (parameters validated, contact constants computed).

    Attributes:
        parameters: Validated parameters by dotted key (SI, see config/locomotive.yaml).
        contact: Hertz/Kalker constants of the wheel-rail pair.
        layout: Geometry and static loads (:class:`Layout`).
        source: Where the parameters came from (a file name or "<dict>").
        name: "locomotive".
        wheel_ids: ("1L", "1R", ..., "4L", "4R").
        state_names: Name of every state ("wheelset_2.z", "motor_1.z_rate", ...).
        flange_diag_base: First diagnostic column of the flange contacts (FLANGE_DIAG columns
            per wheel, :mod:`polywear_ros.physics.dynamics.wheel_rail`).
    """

    parameters: Mapping[str, float]
    contact: ContactSetup
    layout: Layout
    source: str = "<dict>"
    name: str = NAME
    wheel_ids: tuple[str, ...] = WHEEL_IDS
    n_state: int = N_STATE
    n_diag: int = N_DIAG
    rolling_angle_index: tuple[int, ...] = tuple(int(PHI_INDEX[i // 2]) for i in range(8))
    spin_rate_index: int = NQ + int(PHI_INDEX[0])
    spin_rate_indices: tuple[int, ...] = tuple(NQ + int(j) for j in PHI_INDEX)
    state_names: tuple[str, ...] = STATE_NAMES
    flange_diag_base: int = FLANGE_BASE
    n_param: ClassVar[int] = N_PARAM

    # The module's kernels (numba dispatchers are descriptors: staticmethod keeps them unbound).
    rhs = staticmethod(rhs)
    run = staticmethod(run)

    @property
    def static_normal_force_n(self) -> float:
        """Static normal force of each wheel N0 = M g / 8 (N), from the load path."""
        return self.layout.wheel_load_n

    @property
    def vehicle_mass_per_axle_kg(self) -> float:
        """The vehicle mass per axle, (carbody + 2 frames + 4 (wheelset + motor)) / 4 (kg)."""
        return self.layout.total_mass_kg / N_AXLES

    @property
    def spin_inertia_kgm2(self) -> float:
        """Axle spin inertia with the motor rotor's reflected to the axle (kg m^2)."""
        q = self.parameters
        return q["wheelset.iyy_kgm2"] + q["motor.rotor_inertia_on_axle_kgm2"]

    def state_index(self, name: str) -> int:
        """Index of a state by name, e.g. ``"bogie_frame_1.z"``.

        Raises:
            InputError: Unknown name.
        """
        if name not in self.state_names:
            raise InputError("name", name, "a state name of the locomotive (state_names)")
        return self.state_names.index(name)

    def pack_parameters(self, p: npt.NDArray[np.float64], curve: Curve | None) -> None:
        """The sleeper passing, rail inputs, bodies, connections, outputs, curve and flange.

        Args:
            p: The vector, head filled.
            curve: None (straight track), a steady :class:`Curve` (the curve everywhere) or a
                :class:`CurveTrack` (straight, transition, circular curve, transition).

        Raises:
            InputError: A cant of the rail spacing or more.
        """
        q = self.parameters
        lay = self.layout
        g = q["gravity_mps2"]
        n0 = lay.wheel_load_n
        r0 = q["wheelset.radius_m"]
        p[P_EPS] = q["track.sleeper_passing_eps"]
        p[P_SLEEPER_A] = q["track.sleeper_spacing_m"]
        p[P_SLEEPER_PHASE] = q["track.sleeper_passing_phase_rad"]
        p[P_RAIL_MASK : P_RAIL_MASK + N_AXLES] = 1.0
        p[P_OFFSET : P_OFFSET + N_AXLES] = lay.track_offset_m
        p[P_GRAVITY] = g
        beta = math.radians(q["flange.angle_deg"])
        p[P_FL_CLEAR] = q["flange.clearance_m"]
        p[P_FL_SIN] = math.sin(beta)
        p[P_FL_COS] = math.cos(beta)
        p[P_FL_K] = q["flange.lateral_stiffness_npm"]
        p[P_FL_C] = q["flange.lateral_damping_nspm"]
        p[P_FL_MU] = q["flange.friction"]
        p[P_FL_DR] = q["flange.radius_increase_m"]
        p[P_FL_VREG] = q["flange.slide_regularization_mps"]
        if curve is not None:
            spacing = 2.0 * p[P_B0]
            if not curve.cant_m < spacing:
                raise InputError(
                    "curve.cant_m",
                    curve.cant_m,
                    f"a cant below the rail spacing 2 b0 = {spacing:g} m",
                )
            kappa = 1.0 / curve.radius_m
            p[P_KAPPA] = kappa
            p[P_SIN_CANT] = math.copysign(curve.cant_m / spacing, kappa)
            if isinstance(curve, CurveTrack):
                p[P_CURVE_MODE] = 2.0
                p[P_CURVE_S1] = curve.start_m
                p[P_CURVE_LT] = curve.transition_m
                p[P_CURVE_LC] = curve.circular_m
            else:
                p[P_CURVE_MODE] = 1.0
        # Bodies: nominal centres of gravity (x, y, z) and inertias.
        cg = np.zeros((NB, 3))
        inertia = np.zeros((NB, 4))
        cg[CARBODY] = (0.0, 0.0, q["carbody.cg_height_m"])
        inertia[CARBODY] = [
            q[f"carbody.{k}"] for k in ("mass_kg", "ixx_kgm2", "iyy_kgm2", "izz_kgm2")
        ]
        for j in range(2):
            cg[FRAME0 + j] = (lay.frame_x_m[j], 0.0, q["bogie.cg_height_m"])
            inertia[FRAME0 + j] = [
                q[f"bogie.{k}"] for k in ("mass_kg", "ixx_kgm2", "iyy_kgm2", "izz_kgm2")
            ]
        e = q["motor.cg_offset_m"]
        for i in range(N_AXLES):
            x = lay.axle_x_m[i]
            cg[WS0 + i] = (x, 0.0, r0)
            inertia[WS0 + i] = [
                q["wheelset.mass_kg"],
                q["wheelset.ixx_kgm2"],
                q["wheelset.iyy_kgm2"] + q["motor.rotor_inertia_on_axle_kgm2"],
                q["wheelset.izz_kgm2"],
            ]
            cg[MOTOR0 + i] = (x + lay.motor_dir[i] * e, 0.0, r0)
            inertia[MOTOR0 + i] = [
                q[f"motor.{k}"] for k in ("mass_kg", "ixx_kgm2", "iyy_kgm2", "izz_kgm2")
            ]
            cg[SLEEPER0 + i] = (x, 0.0, 0.0)
            inertia[SLEEPER0 + i] = [q["sleeper.mass_kg"], q["sleeper.ixx_kgm2"], 1.0, 1.0]
        for b in range(NB):
            o = P_BODY + b * BS
            p[o : o + 4] = 1.0 / inertia[b]
            p[o + 4] = inertia[b, 0] * g
            p[P_BODY_OFFSET + b] = lay.axle_x_m[0] - cg[b, 0]
        # Connections (zero-length bushings at a global point).
        rows: list[tuple[Any, ...]] = []
        inf = math.inf
        lin = (inf, inf, inf, 1.0, 1.0, 1.0)
        dp = q["primary.half_spacing_m"]
        kp = (q["primary.kx_npm"], q["primary.ky_npm"], q["primary.kz_npm"])
        cp = (q["primary.cx_nspm"], q["primary.cy_nspm"], q["primary.cz_nspm"])
        rows.extend(
            ((lay.axle_x_m[i], s * dp, r0), kp, cp, (0.0, 0.0, lay.primary_load_n), lin)
            for i in range(N_AXLES)
            for s in (1.0, -1.0)
        )
        ds = q["secondary.half_spacing_m"]
        ks = (q["secondary.kx_npm"], q["secondary.ky_npm"], q["secondary.kz_npm"])
        csd = (q["secondary.cx_nspm"], q["secondary.cy_nspm"], q["secondary.cz_nspm"])
        nonlin = tuple(q[f"secondary.{a}_knee_mps"] for a in ("cx", "cy", "cz")) + tuple(
            q[f"secondary.{a}_ratio"] for a in ("cx", "cy", "cz")
        )
        rows.extend(
            (
                (lay.frame_x_m[j], s * ds, q["secondary.height_m"]),
                ks,
                csd,
                (0.0, 0.0, lay.secondary_load_n),
                nonlin,
            )
            for j in range(2)
            for s in (1.0, -1.0)
        )
        db = q["motor.bearing_half_spacing_m"]
        kb = (q["motor.bearing_kx_npm"], q["motor.bearing_ky_npm"], q["motor.bearing_kz_npm"])
        cb = (q["motor.bearing_c_nspm"],) * 3
        rows.extend(
            ((lay.axle_x_m[i], s * db, r0), kb, cb, (0.0, 0.0, lay.bearing_load_n), lin)
            for i in range(N_AXLES)
            for s in (1.0, -1.0)
        )
        for i in range(N_AXLES):
            xn = lay.axle_x_m[i] + lay.motor_dir[i] * q["motor.nose_offset_m"]
            rows.append(
                (
                    (xn, 0.0, r0),
                    (0.0, 0.0, q["motor.nose_kz_npm"]),
                    (0.0, 0.0, q["motor.nose_cz_nspm"]),
                    (0.0, 0.0, lay.nose_load_n),
                    lin,
                )
            )
        bt = q["track.support_half_spacing_m"]
        kt = (0.0, 0.5 * q["track.ky_npm"], 0.5 * q["track.kz_npm"])
        ct = (0.0, 0.5 * q["track.cy_nspm"], 0.5 * q["track.cz_nspm"])
        ballast = 0.5 * (2.0 * n0 + q["sleeper.mass_kg"] * g)
        rows.extend(
            ((lay.axle_x_m[i], s * bt, 0.0), kt, ct, (0.0, 0.0, ballast), lin)
            for i in range(N_AXLES)
            for s in (1.0, -1.0)
        )
        for c_i, (point, k3, c3, f3, nl) in enumerate(rows):
            o = P_CONN + c_i * CS
            a, b = CONN_A[c_i], CONN_B[c_i]
            p[o : o + 3] = np.subtract(point, cg[a])
            p[o + 3 : o + 6] = np.subtract(point, cg[b]) if b >= 0 else 0.0
            p[o + 6 : o + 9] = k3
            p[o + 9 : o + 12] = c3
            p[o + 12 : o + 15] = f3
            p[o + 15 : o + 21] = nl
        for k in range(N_BOXES):
            i, s = k // 2, (1.0 if k % 2 == 0 else -1.0)
            p[P_BOX + 3 * k : P_BOX + 3 * k + 3] = (0.0, s * dp, 0.0)
        cab = q["carbody.cab_x_m"]
        points = [
            (FRAME0, cg[FRAME0]),
            (FRAME0 + 1, cg[FRAME0 + 1]),
            (CARBODY, (cab, 0.0, q["carbody.cab_height_m"])),
            (CARBODY, (-cab, 0.0, q["carbody.cab_height_m"])),
        ] + [(MOTOR0 + i, cg[MOTOR0 + i]) for i in range(N_AXLES)]
        for k, (b, point) in enumerate(points):
            p[P_POINT + 3 * k : P_POINT + 3 * k + 3] = np.subtract(point, cg[b])

    def position_inertias(self) -> npt.NDArray[np.float64]:
        """Mass (kg) or moment of inertia (kg m^2) of every position state, shape (NQ,).

        For modal analysis: the kinetic energy of a mode is sum(inertia * |rate|^2) / 2.
        """
        p = self.parameter_vector(1.0)
        out = np.empty(NQ)
        for b in range(NB):
            o = P_BODY + b * BS
            for k in range(6):
                j = DOF[b, k]
                if j >= 0:
                    out[j] = 1.0 / (p[o] if k < 3 else p[o + k - 2])
        return out

    def linearization_vector(self, p: npt.NDArray[np.float64]) -> npt.NDArray[np.float64]:
        """The parameter vector of the linearization: the mean track (no sleeper passing).

        The sleeper passing makes the system periodically time-varying; the frequency
        responses are those of the mean support stiffness k0.
        """
        out = p.copy()
        out[P_EPS] = 0.0
        return out

    def nominal_state(self, speed_mps: float) -> npt.NDArray[np.float64]:
        """Static position with pure rolling (omega = V / r0), the equilibrium's start guess."""
        y = np.zeros(N_STATE)
        y[NQ + PHI_INDEX] = speed_mps / self.parameters["wheelset.radius_m"]
        return y

    def equilibrium_unknowns(self) -> tuple[npt.NDArray[np.intp], npt.NDArray[np.intp]]:
        """State indices solved for at equilibrium and the derivative indices set to zero.

        Returns:
            (unknowns, residuals): all positions but the rolling angles, and the four spin
            rates; their accelerations.
        """
        pos = [j for j in range(NQ) if j not in set(PHI_INDEX.tolist())]
        spins = [NQ + int(j) for j in PHI_INDEX]
        unknowns = np.array(pos + spins, dtype=np.intp)
        residuals = np.array([NQ + j for j in pos] + spins, dtype=np.intp)
        return unknowns, residuals

    def linear_state_indices(self) -> npt.NDArray[np.intp]:
        """State indices of the linearization: all but the rolling angles."""
        phi = set(PHI_INDEX.tolist())
        return np.array([i for i in range(N_STATE) if i not in phi], dtype=np.intp)

    def axle_end_ids(self) -> tuple[str, ...]:
        """Axle-end (axle box) ids in diagnostic order, named after their wheel."""
        return WHEEL_IDS

    def body_point_ids(self) -> tuple[str, ...]:
        """Output points of the vehicle bodies in diagnostic order (after the axle boxes)."""
        return POINT_IDS

    def rail_inputs(self) -> tuple[tuple[str, int, float], ...]:
        """Per-axle rail inputs of the linearization.

        Returns:
            Per axle: (suffix "1".."4", index of its irregularity multiplier in p, distance
            behind wheelset 1 along the track in m).
        """
        return tuple(
            (str(i + 1), P_RAIL_MASK + i, self.layout.track_offset_m[i]) for i in range(N_AXLES)
        )


def build(section: Mapping[str, Any], source: str = "<dict>") -> Locomotive:
    """Build the model from its ``dynamics`` parameter section.

    Args:
        section: The mapping under ``dynamics`` (nested or dotted keys, see the config file).
        source: File name for error messages.

    Returns:
        The model.

    Raises:
        ConfigError: A missing, unknown or out-of-range parameter.
    """
    values = _validate(section, source)
    return Locomotive(
        parameters=values,
        contact=contact_from_parameters(values),
        layout=layout(values),
        source=source,
    )


register_model(NAME, build)
