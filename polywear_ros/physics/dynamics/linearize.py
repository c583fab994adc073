"""Static equilibrium, linearization and frequency responses of a dynamics model (any model).

The model's numba right-hand side f(t, y, p, irr, oor) is called from Python. The static
equilibrium solves f = 0 for the model's equilibrium unknowns (positions and spin rate) on a
perfect track with round wheels (Newton with a central-difference Jacobian, least-squares steps
so that a free spin rate, e.g. with zero friction, is left at its start value). The
linearization about it is

    dx/dt = A x + B u,    diag = C x + D u

by central differences, with x the model's linear state (all states but the rolling angles,
which enter only through dr(theta) and are the time base of the OOR input) and u the
excitation inputs: the vertical rail irregularity of each table row and the radius deviation
of each wheel, set as constants in the excitation tables, and, for a model with a wheelset
imbalance (``imbalance_slots()``, docs/decisions.md D60), the unit forces on the axle
``imbalance_vertical`` (up) and ``imbalance_longitudinal`` (forward), in N. The imbalance is a
forcing, not a parameter change: the linearization is about the balanced wheelset (its slot set
to 0), and the rotating force U omega^2 enters only through these two inputs. The frequency
response of a
harmonic input u = Re(U e^{i 2 pi f t}) is H(f) = C (i 2 pi f I - A)^-1 B + D
(docs/conventions.md 10: the complex ratio of the response's Fourier coefficient to the input's).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ModelError
from polywear_ros.physics.dynamics.parameters import P_R0
from polywear_ros.physics.dynamics.registry import DynamicsModel

__all__ = [
    "LinearSystem",
    "balanced_vector",
    "evaluate",
    "frf",
    "linearize",
    "static_equilibrium",
]

FloatArray = npt.NDArray[np.float64]

_POS_STEP = 1e-8  # m or rad
_VEL_STEP = 1e-6  # m/s or rad/s
_INPUT_STEP = 1e-8  # m
_FORCE_STEP = 1.0  # N (the imbalance force enters the right-hand side linearly)


def balanced_vector(model: DynamicsModel, p: FloatArray) -> FloatArray:
    """The parameter vector without the wheelset imbalance (docs/decisions.md D60).

    Args:
        model: A built model.
        p: Its parameter vector.

    Returns:
        ``p`` itself for a model without imbalance slots or with U = 0, else a copy with U = 0.
    """
    slots = model.imbalance_slots()
    if slots is None or p[slots[0]] == 0.0:
        return p
    q = p.copy()
    q[slots[0]] = 0.0
    return q


def _tables(model: DynamicsModel, n_irr_rows: int = 4) -> tuple[FloatArray, FloatArray]:
    return np.zeros((n_irr_rows, 2)), np.zeros((len(model.wheel_ids), 2))


def evaluate(  # noqa: PLR0917 - positional like the numba rhs
    model: DynamicsModel,
    p: FloatArray,
    y: FloatArray,
    irr: FloatArray | None = None,
    oor: FloatArray | None = None,
    t: float = 0.0,
) -> tuple[FloatArray, FloatArray]:
    """Right-hand side and diagnostics at one state (perfect track and round wheels by default).

    Args:
        model: A built model.
        p: Its parameter vector.
        y: State, shape (n_state,).
        irr: Track table (4, M) or None.
        oor: OOR table (wheels, N) or None.
        t: Time (s).

    Returns:
        (dydt, diag).
    """
    z_irr, z_oor = _tables(model)
    dydt = np.empty(model.n_state)
    diag = np.empty(model.n_diag)
    model.rhs(
        float(t),
        np.ascontiguousarray(y, dtype=np.float64),
        p,
        z_irr if irr is None else irr,
        z_oor if oor is None else oor,
        dydt,
        diag,
    )
    return dydt, diag


def static_equilibrium(
    model: DynamicsModel,
    p: FloatArray,
    max_iterations: int = 100,
    tolerance: float = 1e-10,
    *,
    irr: FloatArray | None = None,
    oor: FloatArray | None = None,
    include_imbalance: bool = False,
) -> FloatArray:
    """Static (steady rolling) equilibrium, by default on a perfect track with round wheels.

    Args:
        model: A built model.
        p: Its parameter vector (speed, traction torque, curve); p[0] is the speed (m/s).
        max_iterations: Newton iterations at most.
        tolerance: Convergence on the largest residual acceleration relative to g (-).
        irr: Track table to stand on (read at t = 0, the start position), or None (perfect).
        oor: OOR table (read at the rolling angle 0), or None (round wheels).
        include_imbalance: Hold a wheelset imbalance's force at the rolling angle 0 as well (a
            run's start, like the OOR under the start: the start transient is smaller); by
            default the balanced wheelset's equilibrium, the imbalance being a rotating forcing
            and not a static load (:func:`balanced_vector`, docs/decisions.md D60).

    Returns:
        The equilibrium state (velocities zero except the spin rates; rolling angle 0).

    Raises:
        ModelError: No convergence (e.g. a traction torque above the adhesion limit).
    """
    if not include_imbalance:
        p = balanced_vector(model, p)
    unknowns, residuals = model.equilibrium_unknowns()
    y = model.nominal_state(float(p[0]))
    u, r = _newton(
        model, p, y, unknowns, residuals, y[unknowns].copy(), irr, oor, max_iterations, tolerance
    )
    if not _converged(r, tolerance) and oor is not None:
        # A rolling radius far from r0 (an axle of worn wheels, the OOR a constant of several
        # mm) makes the start's pure rolling on r0 a saturated creepage: there the creep force
        # no longer depends on the spin rate, the Jacobian's spin column vanishes and the
        # least-squares steps run away. Start again from pure rolling on the contact radius.
        y = _rolling_start(model, p, y, oor)
        u, r = _newton(
            model,
            p,
            y,
            unknowns,
            residuals,
            y[unknowns].copy(),
            irr,
            oor,
            max_iterations,
            tolerance,
        )
    if not _converged(r, tolerance) and (irr is not None or oor is not None):
        # Continuation: from the perfect track, scale the irregularity and OOR up in steps, each
        # solution the start of the next (a multi-axle vehicle on a rough track can leave the
        # direct Newton in the saturated creep region).
        u, r = _newton(
            model,
            p,
            y,
            unknowns,
            residuals,
            y[unknowns].copy(),
            None,
            None,
            max_iterations,
            tolerance,
        )
        for frac in np.linspace(0.125, 1.0, 8):
            u, r = _newton(
                model,
                p,
                y,
                unknowns,
                residuals,
                u,
                None if irr is None else frac * irr,
                None if oor is None else frac * oor,
                max_iterations,
                tolerance,
            )
    if _converged(r, tolerance):
        y[unknowns] = u
        return y
    raise ModelError(
        f"{model.name}: no static equilibrium (largest residual acceleration "
        f"{np.max(np.abs(r)):.3g} m/s^2 or rad/s^2); e.g. traction torque above adhesion"
    )


_G = 9.81  # residual scale (m/s^2)


def _rolling_start(
    model: DynamicsModel, p: FloatArray, y: FloatArray, oor: FloatArray
) -> FloatArray:
    """The start state with every spin rate that of pure rolling on r0 + dr(0).

    dr(0) is the mean OOR of the wheelset's two wheels at the start angle theta = 0 (midway
    between the table's last and first points, value k at 2 pi (k + 1/2) / N). Only for models
    with two wheels per spin rate (wheel 2 i and 2 i + 1 on spin rate i); else ``y`` unchanged.
    """
    spins = np.asarray(model.spin_rate_indices, dtype=np.intp)
    if oor.ndim != 2 or oor.shape[0] != 2 * spins.size:
        return y
    r0 = float(p[P_R0])
    dr0 = 0.5 * (oor[:, 0] + oor[:, -1])
    radius = r0 + 0.5 * (dr0[0::2] + dr0[1::2])
    if not np.all(radius > 0.0):
        return y
    out = y.copy()
    out[spins] = y[spins] * r0 / radius
    return out


def _converged(r: FloatArray, tolerance: float) -> bool:
    return bool(np.all(np.isfinite(r)) and np.max(np.abs(r)) <= 1e3 * tolerance * _G)


def _newton(  # noqa: PLR0917 - internal helper
    model: DynamicsModel,
    p: FloatArray,
    y: FloatArray,
    unknowns: npt.NDArray[np.intp],
    residuals: npt.NDArray[np.intp],
    u: FloatArray,
    irr: FloatArray | None,
    oor: FloatArray | None,
    max_iterations: int,
    tolerance: float,
) -> tuple[FloatArray, FloatArray]:
    """Damped Newton from u; returns (unknowns, residual accelerations)."""
    spin_rates = model.spin_rate_indices
    steps = np.where(np.isin(unknowns, spin_rates), _VEL_STEP, _POS_STEP)

    def residual(v: FloatArray) -> FloatArray:
        yy = y.copy()
        yy[unknowns] = v
        return evaluate(model, p, yy, irr, oor)[0][residuals]

    r = residual(u)
    for _ in range(max_iterations):
        if np.max(np.abs(r)) <= tolerance * _G:
            break
        jac = np.empty((residuals.size, unknowns.size))
        for j, h in enumerate(steps):
            e = np.zeros_like(u)
            e[j] = h
            jac[:, j] = (residual(u + e) - residual(u - e)) / (2.0 * h)
        du = np.linalg.lstsq(jac, -r, rcond=1e-12)[0]
        # Damped step: keep the trial if it lowers the residual. If none of the halved steps
        # does (e.g. creep forces near saturation on an irregular track, where the full step
        # overshoots), take the shortest one and go on: the next Jacobian is a better guide.
        for _ls in range(30):
            trial = u + du
            r_trial = residual(trial)
            if np.all(np.isfinite(r_trial)) and np.linalg.norm(r_trial) < np.linalg.norm(r):
                u, r = trial, r_trial
                break
            du = 0.5 * du
        else:
            if not np.all(np.isfinite(r_trial)):
                break
            u, r = trial, r_trial
    return u, r


@dataclass(frozen=True, eq=False)
class LinearSystem:
    """Linearization dx/dt = A x + B u, diag = C x + D u about an equilibrium.

    Attributes:
        a: (n, n). b: (n, n_inputs). c: (n_diag, n). d: (n_diag, n_inputs).
        state_indices: Model state index of each linear state, (n,).
        input_names: ``rail_vertical_left``, ``rail_vertical_right``, then ``oor_<wheel id>``,
            then (a model with ``imbalance_slots()``) ``imbalance_vertical`` and
            ``imbalance_longitudinal`` (N on the axle).
        equilibrium: The equilibrium state (n_state,).
        p: The parameter vector.
    """

    a: FloatArray
    b: FloatArray
    c: FloatArray
    d: FloatArray
    state_indices: npt.NDArray[np.intp]
    input_names: tuple[str, ...]
    equilibrium: FloatArray
    p: FloatArray

    def eigenfrequencies_hz(self) -> npt.NDArray[np.complex128]:
        """Eigenvalues of A divided by 2 pi (Hz), sorted by |imaginary part|."""
        ev = np.asarray(np.linalg.eigvals(self.a), dtype=np.complex128) / (2.0 * np.pi)
        return np.asarray(ev[np.argsort(np.abs(ev.imag))], dtype=np.complex128)


def linearize(model: DynamicsModel, p: FloatArray, equilibrium: FloatArray) -> LinearSystem:
    """Central-difference linearization about an equilibrium.

    Args:
        model: A built model.
        p: Parameter vector; a wheelset imbalance in it is set to 0 (the balanced wheelset,
            whose equilibrium ``equilibrium`` should be), the imbalance being an input.
        equilibrium: Equilibrium state from :func:`static_equilibrium`.

    Returns:
        The :class:`LinearSystem`.
    """
    p = balanced_vector(model, p)
    idx = model.linear_state_indices()
    n = idx.size
    half = model.n_state // 2
    a = np.empty((n, n))
    c = np.empty((model.n_diag, n))
    for j, k in enumerate(idx):
        h = _POS_STEP if k < half else _VEL_STEP
        yp = equilibrium.copy()
        ym = equilibrium.copy()
        yp[k] += h
        ym[k] -= h
        fp, gp = evaluate(model, p, yp)
        fm, gm = evaluate(model, p, ym)
        a[:, j] = (fp[idx] - fm[idx]) / (2.0 * h)
        c[:, j] = (gp - gm) / (2.0 * h)
    # Rail inputs: one pair (left, right) for the whole model, or one pair per axle for a
    # model with several axles (``rail_inputs()``: (axle suffix, index of the axle's
    # irregularity multiplier in p, distance behind the reference contact in m) per axle).
    rail_inputs = model.rail_inputs()
    if rail_inputs:
        rail = [
            (f"rail_vertical_{side}_{suffix}", row, mask)
            for suffix, mask, _ in rail_inputs
            for row, side in enumerate(("left", "right"))
        ]
    else:
        rail = [("rail_vertical_left", 0, -1), ("rail_vertical_right", 1, -1)]
    names = [r[0] for r in rail] + [f"oor_{w}" for w in model.wheel_ids]
    n_rail = len(rail)
    n_table = len(names)
    slots = model.imbalance_slots()
    if slots is not None:
        names += ["imbalance_vertical", "imbalance_longitudinal"]
    b = np.empty((n, len(names)))
    d = np.empty((model.n_diag, len(names)))
    for j in range(n_table, len(names)):
        # the rotating force U omega^2 (sin, -cos)(phi + phase) at the equilibrium's phi = 0:
        # phase pi/2 is the vertical force, phase pi the forward one (the other component is
        # cos(pi/2) = 6e-17 of it); U = +-1 N / omega^2
        assert slots is not None
        omega = equilibrium[model.spin_rate_index]
        tabs = []
        for sign in (1.0, -1.0):
            pj = p.copy()
            pj[slots[0]] = sign * _FORCE_STEP / omega**2
            pj[slots[1]] = 0.5 * np.pi if j == n_table else np.pi
            tabs.append(evaluate(model, pj, equilibrium))
        b[:, j] = (tabs[0][0][idx] - tabs[1][0][idx]) / (2.0 * _FORCE_STEP)
        d[:, j] = (tabs[0][1] - tabs[1][1]) / (2.0 * _FORCE_STEP)
    for j in range(n_table):
        tabs = []
        pj = p
        if j < n_rail and rail[j][2] >= 0:
            pj = p.copy()
            for _, mask, _ in rail_inputs:
                pj[mask] = 0.0
            pj[rail[j][2]] = 1.0
        for sign in (1.0, -1.0):
            irr, oor = _tables(model)
            if j < n_rail:
                irr[rail[j][1], :] = sign * _INPUT_STEP
            else:
                oor[j - n_rail, :] = sign * _INPUT_STEP
            tabs.append(evaluate(model, pj, equilibrium, irr, oor))
        b[:, j] = (tabs[0][0][idx] - tabs[1][0][idx]) / (2.0 * _INPUT_STEP)
        d[:, j] = (tabs[0][1] - tabs[1][1]) / (2.0 * _INPUT_STEP)
    return LinearSystem(a, b, c, d, idx, tuple(names), equilibrium.copy(), p.copy())


def frf(
    system: LinearSystem,
    frequencies_hz: npt.ArrayLike,
    input_weights: Sequence[float] | npt.ArrayLike,
) -> npt.NDArray[np.complex128]:
    """Frequency response of all diagnostics to a weighted combination of the inputs.

    Args:
        system: The linear system.
        frequencies_hz: Frequencies (Hz), shape (nf,).
        input_weights: Weight of each input, shape (len(system.input_names),) real or complex,
            e.g. (1, 1, 0, 0) is the same vertical irregularity under both rails of a wheelset;
            or shape (len(system.input_names), nf) for weights that depend on the frequency
            (e.g. the time delay e^{-i 2 pi f tau} of a trailing axle on the same track).

    Returns:
        Complex array (n_diag, nf): response Fourier coefficient per unit input coefficient.
    """
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    w = np.asarray(input_weights, dtype=np.complex128)
    if w.ndim == 1:
        w = np.repeat(w[:, None], f.size, axis=1)
    bw = system.b @ w  # (n, nf)
    dw = system.d @ w
    modal = _modal_frf(system, f, bw)
    if modal is not None:
        return np.asarray(modal + dw, dtype=np.complex128)
    return np.asarray(_direct_frf(system, f, bw) + dw, dtype=np.complex128)


def _direct_frf(
    system: LinearSystem, f: npt.NDArray[np.float64], bw: npt.NDArray[np.complex128]
) -> npt.NDArray[np.complex128]:
    """C (i 2 pi f I - A)^-1 B w by one linear solve per frequency (the reference)."""
    n = system.a.shape[0]
    eye = np.eye(n)
    out = np.empty((system.c.shape[0], f.size), dtype=np.complex128)
    for i, fi in enumerate(f):
        out[:, i] = system.c @ np.linalg.solve(2j * np.pi * fi * eye - system.a, bw[:, i])
    return out


def _modal_frf(
    system: LinearSystem, f: npt.NDArray[np.float64], bw: npt.NDArray[np.complex128]
) -> npt.NDArray[np.complex128] | None:
    """The same through the eigendecomposition A = V diag(lambda) V^-1, for all f at once.

    (i w I - A)^-1 = V diag(1 / (i w - lambda)) V^-1, so one eigendecomposition replaces a solve
    per frequency (many FRFs of a vehicle model cost seconds by solves, milliseconds this way).
    A non-normal A can make V ill-conditioned: the result is checked against the direct solve
    at three frequencies and None is returned (use the solves) unless they agree to 1e-9.
    """
    if f.size < 8:
        return None
    try:
        lam, vec = np.linalg.eig(system.a)
        modal_b = np.linalg.solve(vec, bw)  # (n, nf)
    except np.linalg.LinAlgError:
        return None
    if not (np.all(np.isfinite(lam)) and np.all(np.isfinite(modal_b))):
        return None
    out = (system.c @ vec) @ (modal_b / (2j * np.pi * f[None, :] - lam[:, None]))
    check = np.unique(np.array([0, f.size // 2, f.size - 1]))
    reference = _direct_frf(system, f[check], bw[:, check])
    scale = np.max(np.abs(reference)) or 1.0
    if np.max(np.abs(out[:, check] - reference)) > 1e-9 * scale:
        return None
    return out
