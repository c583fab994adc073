"""Studies of seed 3.3: instantaneous-wear FRF, tendency, convergence, linearity, track effect.

Pure numpy/numba, no ROS. All wear is the local KTH wear of every contact sample
(:func:`polywear_ros.programs.prediction.wear_run.contact_wear`, seed 3.2.3).

- :func:`wear_frf_sweep`: the seed's instantaneous-wear FRF by speed sweep (3.3.3, Figure 3-6):
  a fixed-wavelength excitation (OOR of order C/L, or a vertical rail irregularity of wavelength
  L on both rails; L = C/5, 10 um), the speed V = f L for every frequency f, whole revolutions
  simulated after a lead-in, and the complex ratio of the wear's Fourier coefficient at f to the
  excitation's (docs/conventions.md 10: for dr = A sin(psi) and w = B sin(psi + p) the ratio is
  (B/A) e^{ip}, psi the excitation's own phase: O phi for the OOR, 2 pi x / L for the rail).
- :func:`local_wear_frf`: the same FRF from the linearization (the dynamics' FRFs of N and the
  creepages times the gradient of the local wear at the equilibrium). It is the small-amplitude
  limit of the sweep (tested against a 1 um sweep) and costs milliseconds; it feeds the fast
  frequency-domain predictor at the running speed.
- :func:`tendency`: Eq. 3-5 from the sweep, boundary frequencies and orders and the most
  dominant growing order at chosen speeds (Figure 3-7).
- :func:`convergence_study`: the standard deviation of the averaged wear against the number of
  revolutions averaged (3.3.4, Figures 3-9 and 3-10).
- :func:`linearity_check`: wear with OOR and irregularity together against the sum of each alone
  (3.3.5, Figure 3-11).
- :func:`predictor_with_track`: the frequency-domain predictor with a track contribution
  W_EOT that is the same every iteration (Figure 3-12): per order
  c^(i+1) = (1 - k H_O) c^i - k E_O. Where the seed's linearity holds (small fluctuations of N
  about the static load; 3.3.5) it replaces the time-domain loop; the loop stays the reference
  (it keeps the wear's non-linearity in N, e.g. sum and difference orders of large OOR orders).
"""

from __future__ import annotations

import math
import sys
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import choice, finite_float, finite_vector, positive_float
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.physics.oor.profile import GRID_SIZE, theta_grid
from polywear_ros.physics.oor.spectrum import order_coefficients
from polywear_ros.programs.prediction.evolution import (
    OrdersAtSpeed,
    TendencyCurve,
    revolutions_for_repetition,
    synthesize_orders,
    tendency_curve,
)
from polywear_ros.programs.prediction.plans import TrackSpec, build_track
from polywear_ros.programs.prediction.wear_run import WearSettings, simulate_wear

__all__ = [
    "ConvergenceCurve",
    "ConvergenceStudy",
    "LinearityResult",
    "TendencyStudy",
    "TrackPrediction",
    "WearFrf",
    "convergence_study",
    "default_sweep_frequencies",
    "harmonic_coefficient",
    "linearity_check",
    "local_wear_frf",
    "predictor_with_track",
    "tendency",
    "wear_frf_sweep",
]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]
_TWO_PI = 2.0 * math.pi
EXCITATIONS = ("oor", "rail_vertical")


def _circumference(model: DynamicsModel) -> float:
    return _TWO_PI * float(model.parameters["wheelset.radius_m"])


def _bar(total: int, progress: bool | None, desc: str, unit: str) -> Any:
    from tqdm import tqdm  # noqa: PLC0415

    disable = (not sys.stderr.isatty()) if progress is None else not progress
    return tqdm(total=total, desc=desc, unit=unit, disable=disable, leave=False)


def harmonic_coefficient(phase_rad: npt.ArrayLike, signal: npt.ArrayLike) -> complex:
    """Complex coefficient c of ``signal ~ mean + Im(c exp(i psi))`` by least squares.

    ``A sin(psi + p)`` gives ``c = A e^{ip}`` (the convention of docs/conventions.md section 6 and
    :mod:`polywear_ros.physics.oor.spectrum`).

    Args:
        phase_rad: The excitation phase psi of every sample (rad).
        signal: The samples.

    Returns:
        c (complex, the unit of the signal).
    """
    psi = np.asarray(phase_rad, dtype=np.float64)
    y = np.asarray(signal, dtype=np.float64)
    a = np.column_stack([np.ones_like(psi), np.sin(psi), np.cos(psi)])
    sol = np.linalg.lstsq(a, y, rcond=None)[0]
    return complex(sol[1], sol[2])


# --------------------------------------------------------------------------------------------
# instantaneous-wear FRF
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class WearFrf:
    """An instantaneous-wear FRF (m of wear per passage per m of excitation amplitude).

    Attributes:
        frequencies_hz: Frequencies (Hz), increasing.
        frf: Complex H(f) of the wear to the excitation (phase convention of
            docs/conventions.md 10).
        excitation: ``"oor"`` or ``"rail_vertical"``.
        method: ``"sweep"`` (time domain, speed sweep) or ``"linearized"``.
        speed_mps: The speed of every frequency (the sweep: f L; linearized: the fixed speed).
        wavelength_m: Excitation wavelength (sweep) or NaN.
        amplitude_m: Excitation amplitude (sweep) or NaN (linearized).
        mean_wear_m: Mean wear per passage at every frequency (m) (sweep; NaN linearized).
        normal_force_frf: Complex FRF of the normal force (N/m), same frequencies.
        revolutions: Revolutions averaged per frequency (sweep; 0 linearized).
        wheel_id: The wheel.
    """

    frequencies_hz: FloatArray
    frf: ComplexArray
    excitation: str
    method: str
    speed_mps: FloatArray
    wavelength_m: float
    amplitude_m: float
    mean_wear_m: FloatArray
    normal_force_frf: ComplexArray
    revolutions: npt.NDArray[np.int64]
    wheel_id: str

    @property
    def amplitude(self) -> FloatArray:
        """|H| (m/m)."""
        return np.abs(self.frf)

    @property
    def phase_deg(self) -> FloatArray:
        """Phase of H in [0, 360) degrees (grows for 90..270, Eq. 3-2/3-3)."""
        return np.degrees(np.angle(self.frf)) % 360.0

    def peak_hz(self, fmin: float = 0.0, fmax: float = math.inf) -> float:
        """Frequency of the largest |H| within [fmin, fmax] (parabolic refinement)."""
        f = self.frequencies_hz
        sel = np.flatnonzero((f >= fmin) & (f <= fmax))
        if sel.size == 0:
            raise InputError("fmin/fmax", (fmin, fmax), "a range that holds FRF points")
        amp = self.amplitude
        j = int(sel[np.argmax(amp[sel])])
        if 0 < j < f.size - 1 and sel[0] < j < sel[-1]:
            y0, y1, y2 = amp[j - 1], amp[j], amp[j + 1]
            x0, x1, x2 = f[j - 1], f[j], f[j + 1]
            den = (x0 - x1) * (x0 - x2) * (x1 - x2)
            a = (x2 * (y1 - y0) + x1 * (y0 - y2) + x0 * (y2 - y1)) / den
            b = (x2**2 * (y0 - y1) + x1**2 * (y2 - y0) + x0**2 * (y1 - y2)) / den
            if a < 0:
                return float(np.clip(-b / (2 * a), x0, x2))
        return float(f[j])

    def phase_crossing_hz(
        self, phase_deg: float = 90.0, fmin: float = 0.0, fmax: float = math.inf
    ) -> FloatArray:
        """Frequencies where the phase passes ``phase_deg`` (90 or 270): cos(phase) = 0.

        Linear interpolation of cos(phase) between the bracketing points; only crossings
        with sin(phase) of the sign of sin(phase_deg) on both sides count.
        """
        if phase_deg not in (90.0, 270.0):
            raise InputError("phase_deg", phase_deg, "90 or 270")
        f = self.frequencies_hz
        ang = np.angle(self.frf)
        c, s = np.cos(ang), np.sin(ang)
        want = 1.0 if phase_deg == 90.0 else -1.0
        out = [
            f[i] + (f[i + 1] - f[i]) * c[i] / (c[i] - c[i + 1])
            for i in range(f.size - 1)
            if fmin <= f[i] <= fmax
            and c[i] * c[i + 1] < 0
            and s[i] * want > 0
            and s[i + 1] * want > 0
        ]
        return np.array(out)


def default_sweep_frequencies(fmax_hz: float = 500.0, fmin_hz: float = 2.0) -> FloatArray:
    """Sweep frequencies: 1 Hz steps up to 100 Hz (the P2 region), 5 Hz steps above."""
    lo = np.arange(fmin_hz, min(100.0, fmax_hz) + 1e-9, 1.0)
    hi = np.arange(105.0, fmax_hz + 1e-9, 5.0)
    return np.unique(np.concatenate([lo, hi]))


def _check_frequencies(frequencies_hz: npt.ArrayLike) -> FloatArray:
    f = np.atleast_1d(np.asarray(frequencies_hz, dtype=np.float64))
    if f.ndim != 1 or f.size == 0 or not np.all(np.isfinite(f)) or np.any(f <= 0):
        raise InputError("frequencies_hz", frequencies_hz, "a 1-D array of frequencies > 0 Hz")
    if np.any(np.diff(f) <= 0):
        raise InputError("frequencies_hz", frequencies_hz, "strictly increasing frequencies")
    return f


def _wheel(model: DynamicsModel, wheel: str | None) -> str:
    ids = tuple(model.wheel_ids)
    if wheel is None:
        return ids[0]
    if wheel not in ids:
        raise InputError("wheel", wheel, f"one of {list(ids)}")
    return wheel


def wear_frf_sweep(
    model: DynamicsModel,
    excitation: str = "oor",
    frequencies_hz: npt.ArrayLike | None = None,
    *,
    wavelength_m: float | None = None,
    amplitude_m: float = 10e-6,
    settling_s: float = 0.3,
    min_measure_s: float = 0.2,
    wear: WearSettings | None = None,
    wheel: str | None = None,
    output_rate_hz: float | None = None,
    progress: bool | None = None,
) -> WearFrf:
    """Instantaneous-wear FRF by speed sweep with a fixed-wavelength excitation (seed 3.3.3).

    For every frequency f the speed is V = f L; the excitation is an OOR of order O = C/L on
    every wheel (``"oor"``; L must divide C) or a vertical irregularity of wavelength L on both
    rails (``"rail_vertical"``), amplitude A. After a lead-in of ``settling_s`` (discarded),
    whole revolutions are simulated: n = n_rep ceil(min_measure_s / (n_rep C / V)) with n_rep
    the repetition count of Eq. 3-6 (1 for L = C/5), so the wear is periodic in the window. The
    wear coefficient at f is the least-squares fit of mean + Im(c e^{i psi}) to the local KTH
    wear of every sample (psi = O phi for the OOR, 2 pi x / L for the rail); the excitation's
    coefficient is fitted the same way to the excitation the dynamics reads, and H = c_w / c_e.

    Args:
        model: Dynamics model.
        excitation: ``"oor"`` or ``"rail_vertical"``.
        frequencies_hz: Frequencies (Hz), increasing (default
            :func:`default_sweep_frequencies` up to 500 Hz, the seed's range).
        wavelength_m: L (default C/5, the seed's).
        amplitude_m: A (default 10 um, the seed's).
        settling_s: Lead-in per frequency (s), discarded.
        min_measure_s: Shortest measured window (s), whole revolutions.
        wear: Wear settings (local KTH 50 x 50).
        wheel: Wheel whose wear is used (the first by default; symmetric input).
        output_rate_hz: Output rate; default max(5000, 20 f) up to 10 kHz (>= 10 samples per
            period of f with the 1e-4 s step).
        progress: tqdm bar (None: only on a terminal).

    Returns:
        The :class:`WearFrf` (method ``"sweep"``).
    """
    from polywear_ros.physics.excitation.samples import harmonic  # noqa: PLC0415
    from polywear_ros.physics.excitation.track import track_from_profiles  # noqa: PLC0415

    exc = choice("excitation", excitation, EXCITATIONS)
    circ = _circumference(model)
    lam = circ / 5.0 if wavelength_m is None else positive_float("wavelength_m", wavelength_m)
    amp = positive_float("amplitude_m", amplitude_m)
    f = (
        default_sweep_frequencies()
        if frequencies_hz is None
        else _check_frequencies(frequencies_hz)
    )
    wear = wear or WearSettings()
    wid = _wheel(model, wheel)
    n_rep = revolutions_for_repetition(lam, circ, rtol=1e-6, max_revolutions=1000)
    order = circ / lam
    theta = theta_grid(GRID_SIZE)
    if exc == "oor":
        if abs(order - round(order)) > 1e-6 * order:
            raise InputError("wavelength_m", lam, f"C / n for an OOR excitation (C = {circ:g} m)")
        order = float(round(order))
        profile = amp * np.sin(order * theta)
    h = np.empty(f.size, dtype=np.complex128)
    hn = np.empty(f.size, dtype=np.complex128)
    mean = np.empty(f.size)
    revs = np.empty(f.size, dtype=np.int64)
    bar = _bar(f.size, progress, f"wear FRF ({exc})", "f")
    try:
        for j, fj in enumerate(f):
            v = float(fj * lam)
            rate = output_rate_hz or min(10000.0, max(5000.0, 20.0 * fj))
            n = n_rep * max(1, math.ceil(min_measure_s * v / (n_rep * circ)))
            distance = n * circ * 1.002 + 4.0 * v / rate
            irr: Any = None
            oor: Any = None
            if exc == "oor":
                oor = dict.fromkeys(model.wheel_ids, profile)
            else:
                hp = harmonic(distance + settling_s * v + 1.0, lam / 32.0, lam, amp)
                z = np.asarray(hp.value_m)
                irr = track_from_profiles(hp.distance_m, vertical_left_m=z, vertical_right_m=z)
            run = simulate_wear(
                model,
                v,
                distance,
                irr,
                oor,
                wear,
                settling_s=settling_s,
                output_rate_hz=rate,
                wheels=(wid,),
            )
            phi = run.rolling_angle_rad[wid]
            sel = phi <= phi[0] + n * _TWO_PI
            if exc == "oor":
                psi = order * phi[sel]
                e = np.interp(phi[sel] % _TWO_PI, theta, profile, period=_TWO_PI)
            else:
                x = run.distance_m[sel]
                psi = _TWO_PI * x / lam
                e = np.interp(x, irr.distance_m, irr.vertical_left_m)
            w = run.wear_m[wid][sel]
            ce = harmonic_coefficient(psi, e)
            h[j] = harmonic_coefficient(psi, w) / ce
            hn[j] = harmonic_coefficient(psi, run.normal_force_n[wid][sel]) / ce
            mean[j] = float(np.mean(w))
            revs[j] = n
            bar.update(1)
    finally:
        bar.close()
    return WearFrf(
        frequencies_hz=readonly_array(f),
        frf=readonly_array(h, np.complex128),
        excitation=exc,
        method="sweep",
        speed_mps=readonly_array(f * lam),
        wavelength_m=lam,
        amplitude_m=amp,
        mean_wear_m=readonly_array(mean),
        normal_force_frf=readonly_array(hn, np.complex128),
        revolutions=readonly_array(revs, np.int64),
        wheel_id=wid,
    )


def _wear_gradient(
    model: DynamicsModel, speed: float, diag: FloatArray, w: int, wear: WearSettings
) -> FloatArray:
    """d(local wear)/d(N, xi_x, xi_y, spin) at the equilibrium values (central differences)."""
    from polywear_ros.physics.dynamics.wheel_rail import (  # noqa: PLC0415
        D_N,
        D_SPIN,
        D_XI_X,
        D_XI_Y,
        WHEEL_DIAG,
    )
    from polywear_ros.physics.wear.local import local_wear_depth_batch  # noqa: PLC0415

    k = w * WHEEL_DIAG
    x0 = np.array([diag[k + D_N], diag[k + D_XI_X], diag[k + D_XI_Y], diag[k + D_SPIN]])
    steps = np.array([1e-3 * max(x0[0], 1.0), 1e-6, 1e-6, 1e-4])
    pts = np.repeat(x0[None, :], 8, axis=0)
    for i in range(4):
        pts[2 * i, i] += steps[i]
        pts[2 * i + 1, i] -= steps[i]
    c = model.contact
    a = np.empty(8)
    b = np.empty(8)
    for i in range(8):
        a[i], b[i] = c.patch(float(pts[i, 0]))
    d = local_wear_depth_batch(
        a,
        b,
        pts[:, 0],
        pts[:, 1],
        pts[:, 2],
        pts[:, 3],
        wear.model,
        speed,
        c11=c.c11,
        c22=c.c22,
        c23=c.c23,
        **wear.batch_options(model),
    )
    return (d[0::2] - d[1::2]) / (2.0 * steps)


def local_wear_frf(
    model: DynamicsModel,
    speed_mps: float,
    frequencies_hz: npt.ArrayLike,
    excitation: str = "oor",
    *,
    wear: WearSettings | None = None,
    wheel: str | None = None,
) -> WearFrf:
    """Linearized instantaneous local-wear FRF at a fixed speed (small-amplitude limit).

    H_w(f) = sum_q (d w / d q) H_q(f), q in (N, xi_x, xi_y, spin), with H_q the dynamics' FRFs
    (:func:`polywear_ros.physics.dynamics.frequency_response`, excitation ``"oor"`` on every wheel
    or
    ``"rail_vertical"``) and the gradient of the local wear (FASTSIM + KTH, the settings of
    ``wear``) at the static equilibrium's contact values by central differences (N +- 0.1 %,
    creepages +- 1e-6, spin +- 1e-4 1/m). On tangent track the equilibrium has only the spin
    of the contact angle; w is even in xi_x there (mirror symmetry of the patch), so N and the
    spin carry the linear response. Agrees with :func:`wear_frf_sweep` at small amplitude
    (tested at 1 um); at 10 um near P2 the KTH wear's convexity in N makes the sweep larger.

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        frequencies_hz: Frequencies (Hz).
        excitation: ``"oor"`` or ``"rail_vertical"``.
        wear: Wear settings.
        wheel: Wheel (the first by default).

    Returns:
        The :class:`WearFrf` (method ``"linearized"``).
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415
    from polywear_ros.physics.dynamics.linearize import evaluate, static_equilibrium  # noqa: PLC0415

    exc = choice("excitation", excitation, EXCITATIONS)
    v = positive_float("speed_mps", speed_mps)
    f = _check_frequencies(frequencies_hz)
    wear = wear or WearSettings()
    wid = _wheel(model, wheel)
    w = tuple(model.wheel_ids).index(wid)
    p = model.linearization_vector(model.parameter_vector(v, 0.0, None))
    eq = static_equilibrium(model, p)
    _, diag = evaluate(model, p, eq, None, None)
    grad = _wear_gradient(model, v, diag, w, wear)
    names = ["normal_force", "creepage_longitudinal", "creepage_lateral", "spin"]
    r = frequency_response(model, v, f, exc, names)
    h = sum(grad[i] * r[n][w] for i, n in enumerate(names))
    return WearFrf(
        frequencies_hz=readonly_array(f),
        frf=readonly_array(h, np.complex128),
        excitation=exc,
        method="linearized",
        speed_mps=readonly_array(np.full(f.size, v)),
        wavelength_m=math.nan,
        amplitude_m=math.nan,
        mean_wear_m=readonly_array(np.full(f.size, math.nan)),
        normal_force_frf=readonly_array(r["normal_force"][w], np.complex128),
        revolutions=readonly_array(np.zeros(f.size), np.int64),
        wheel_id=wid,
    )


def order_frf(
    model: DynamicsModel,
    speed_mps: float,
    max_order: int,
    excitation: str = "oor",
    *,
    wear: WearSettings | None = None,
    wheel: str | None = None,
) -> ComplexArray:
    """Linearized wear FRF per order 1..max_order at a speed (f = V O / C), for the predictor.

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        max_order: Highest order.
        excitation: ``"oor"`` or ``"rail_vertical"`` (the rail at wavelength C/O).
        wear: Wear settings.
        wheel: Wheel.

    Returns:
        H_O, complex, shape ``(max_order,)``.
    """
    circ = _circumference(model)
    orders = np.arange(1, int(max_order) + 1)
    r = local_wear_frf(
        model, speed_mps, speed_mps * orders / circ, excitation, wear=wear, wheel=wheel
    )
    return np.array(r.frf)


# --------------------------------------------------------------------------------------------
# tendency
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TendencyStudy:
    """Seed 3.3.3 / Figure 3-7 from the wear FRF.

    Attributes:
        frf: The OOR wear FRF (sweep).
        rail_frf: The rail wear FRF (sweep) or None.
        curve: The tendency curve (Eq. 3-5).
        p2_peak_hz: Frequency of the largest |H| between 20 and 120 Hz (the P2 peak).
        p2_phase_crossing_hz: Where the phase passes 90 degrees near the peak (NaN if none).
        speeds: One :class:`OrdersAtSpeed` per chosen speed.
        dominant_below_p2: Per speed, the growing order with the largest tendency among the
            orders below the P2 boundary (the seed's "most dominant" 11 at 70 km/h and 6 at
            120 km/h lie there); None if none grows there.
    """

    frf: WearFrf
    rail_frf: WearFrf | None
    curve: TendencyCurve
    p2_peak_hz: float
    p2_phase_crossing_hz: float
    speeds: tuple[OrdersAtSpeed, ...]
    dominant_below_p2: tuple[int | None, ...] = ()


def tendency(
    model: DynamicsModel,
    speeds_mps: Sequence[float] = (70.0 / 3.6, 120.0 / 3.6),
    fmax_hz: float = 500.0,
    *,
    frequencies_hz: npt.ArrayLike | None = None,
    max_order: int = 60,
    with_rail: bool = True,
    frf: WearFrf | None = None,
    progress: bool | None = None,
    **sweep: Any,
) -> TendencyStudy:
    """Tendency curve, boundary frequencies/orders and dominant growing orders (Figure 3-7).

    Args:
        model: Dynamics model.
        speeds_mps: Speeds for the orders (seed: 70 and 120 km/h).
        fmax_hz: Highest sweep frequency (seed: 500 Hz).
        frequencies_hz: Sweep frequencies (default :func:`default_sweep_frequencies`).
        max_order: Orders considered at each speed.
        with_rail: Also sweep the vertical rail irregularity (Figure 3-6 compares them).
        frf: A ready OOR sweep (skips it).
        progress: tqdm bar.
        **sweep: Passed to :func:`wear_frf_sweep` (wavelength_m, amplitude_m, ...).

    Returns:
        The :class:`TendencyStudy`.
    """
    f = (
        default_sweep_frequencies(positive_float("fmax_hz", fmax_hz))
        if frequencies_hz is None
        else frequencies_hz
    )
    h = frf or wear_frf_sweep(model, "oor", f, progress=progress, **sweep)
    rail = (
        wear_frf_sweep(model, "rail_vertical", h.frequencies_hz, progress=progress, **sweep)
        if with_rail
        else None
    )
    curve = tendency_curve(h.frequencies_hz, h.frf)
    peak = h.peak_hz(20.0, 120.0)
    cross = h.phase_crossing_hz(90.0, 0.5 * peak, 1.5 * peak)
    crossing = float(cross[np.argmin(np.abs(cross - peak))]) if cross.size else math.nan
    circ = _circumference(model)
    speeds = tuple(
        curve.orders_at_speed(positive_float("speed", v), circ, max_order) for v in speeds_mps
    )
    bound = curve.boundary_frequencies_hz
    down = bound[(~curve.growth_above_boundary) & (bound > 0.5 * peak)]
    f_p2 = float(down[0]) if down.size else peak
    below = []
    for s in speeds:
        ok = (s.frequencies_hz < f_p2) & (s.tendency > 0)
        below.append(int(s.orders[ok][np.argmax(s.tendency[ok])]) if ok.any() else None)
    return TendencyStudy(
        frf=h,
        rail_frf=rail,
        curve=curve,
        p2_peak_hz=peak,
        p2_phase_crossing_hz=crossing,
        speeds=speeds,
        dominant_below_p2=tuple(below),
    )


# --------------------------------------------------------------------------------------------
# convergence (3.3.4)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class ConvergenceCurve:
    """Standard deviation (over theta) of the wear averaged over the first n revolutions.

    Attributes:
        label: Case name.
        revolutions: n = 1..N.
        std_m: std over the grid of W_n(theta), m per revolution.
        mean_m: Mean wear per passage (m).
        repetition: Eq. 3-6 revolutions for a harmonic case (0 for random).
    """

    label: str
    revolutions: npt.NDArray[np.int64]
    std_m: FloatArray
    mean_m: float
    repetition: int


@dataclass(frozen=True, eq=False)
class ConvergenceStudy:
    """Curves of :func:`convergence_study`.

    Attributes:
        curves: One per case.
        speed_mps: V (m/s).
    """

    curves: tuple[ConvergenceCurve, ...]
    speed_mps: float


def _per_revolution_wear(phi: FloatArray, w: FloatArray, n_rev: int, n_grid: int) -> FloatArray:
    from polywear_ros.programs.prediction.accumulate import (  # noqa: PLC0415
        WearAccumulator,
        feed_in_blocks,
    )

    acc = WearAccumulator(n_grid, 1)
    rows = feed_in_blocks(acc.add, "w", phi, w)
    if len(rows) < n_rev:
        raise InputError("revolutions", n_rev, f"at most the {len(rows)} revolutions simulated")
    return np.stack(rows[:n_rev])


def convergence_curve(
    model: DynamicsModel,
    track: TrackSpec,
    speed_mps: float,
    revolutions: int,
    *,
    label: str = "",
    wear: WearSettings | None = None,
    settling_s: float = 0.3,
    output_rate_hz: float = 5000.0,
    n_grid: int = GRID_SIZE,
    progress: bool | None = None,
) -> ConvergenceCurve:
    """One convergence curve: round wheels, the given track, n = 1..revolutions (seed 3.3.4).

    Args:
        model: Dynamics model.
        track: The excitation (harmonic or random; iteration 0 of its seed).
        speed_mps: V (m/s).
        revolutions: Largest n.
        label: Name.
        wear: Wear settings.
        settling_s: Lead-in (s), discarded.
        output_rate_hz: Output rate (Hz).
        n_grid: Grid points.
        progress: tqdm bar.

    Returns:
        The :class:`ConvergenceCurve`.
    """
    v = positive_float("speed_mps", speed_mps)
    n = int(revolutions)
    if n < 1:
        raise InputError("revolutions", revolutions, "an integer >= 1")
    circ = _circumference(model)
    wheel = model.wheel_ids[0]
    distance = n * circ * 1.002 + 4.0 * v / output_rate_hz
    irr = build_track(track, distance + settling_s * v, 0)
    bar = _bar(n, progress, f"convergence {label}", "rev")
    done = [0.0]

    def tick(x: float) -> None:
        r = min(x / circ, float(n))
        bar.update(r - done[0])
        done[0] = r

    try:
        run = simulate_wear(
            model,
            v,
            distance,
            irr,
            None,
            wear or WearSettings(),
            settling_s=settling_s,
            output_rate_hz=output_rate_hz,
            wheels=(wheel,),
            on_chunk=tick,
        )
    finally:
        bar.close()
    rows = _per_revolution_wear(run.rolling_angle_rad[wheel], run.wear_m[wheel], n, n_grid)
    counts = np.arange(1, n + 1)
    averaged = np.cumsum(rows, axis=0) / counts[:, None]
    rep = 0
    if track.kind == "harmonic" and track.wavelength_m is not None:
        rep = revolutions_for_repetition(track.wavelength_m, circ, rtol=1e-6)
    return ConvergenceCurve(
        label=label or track.kind,
        revolutions=readonly_array(counts, np.int64),
        std_m=readonly_array(np.std(averaged, axis=1)),
        mean_m=float(np.mean(run.wear_m[wheel])),
        repetition=rep,
    )


def convergence_study(
    model: DynamicsModel,
    speed_mps: float = 70.0 / 3.6,
    *,
    random_revolutions: int = 1000,
    harmonic_revolutions: int = 60,
    harmonic_orders: Sequence[float] = (5.3,),
    harmonic_amplitude_m: float = 10e-6,
    spectrum: str = "fra5",
    wavelength_band_m: tuple[float, float] = (1.0, 50.0),
    seed: int = 0,
    wear: WearSettings | None = None,
    progress: bool | None = None,
) -> ConvergenceStudy:
    """Convergence of the averaged wear on the number of revolutions (seed 3.3.4).

    Harmonic vertical irregularities of wavelength C / q (seed Figure 3-9: q = 5.3, minimal
    std at multiples of n = 10 revolutions by Eq. 3-6) and the random vertical FRA 5 track
    (Figure 3-10, convergent after about 1000 revolutions), round wheels.

    Args:
        model: Dynamics model.
        speed_mps: V (m/s) (seed: 70 km/h).
        random_revolutions: n range of the random case (0 skips it).
        harmonic_revolutions: n range of the harmonic cases.
        harmonic_orders: q of each harmonic case (wavelength C/q).
        harmonic_amplitude_m: Harmonic amplitude (m).
        spectrum: Random spectrum.
        wavelength_band_m: Random band (m).
        seed: Random seed.
        wear: Wear settings.
        progress: tqdm bars.

    Returns:
        The :class:`ConvergenceStudy`.
    """
    circ = _circumference(model)
    curves = []
    for q in harmonic_orders:
        t = TrackSpec(
            kind="harmonic", wavelength_m=circ / float(q), amplitude_m=harmonic_amplitude_m
        )
        curves.append(
            convergence_curve(
                model,
                t,
                speed_mps,
                harmonic_revolutions,
                label=f"harmonic C/{q:g}",
                wear=wear,
                progress=progress,
            )
        )
    if random_revolutions:
        t = TrackSpec(
            kind="random",
            spectrum=spectrum,
            include=("vertical",),
            wavelength_band_m=wavelength_band_m,
            seed=seed,
        )
        curves.append(
            convergence_curve(
                model,
                t,
                speed_mps,
                random_revolutions,
                label=f"random vertical {spectrum}",
                wear=wear,
                progress=progress,
            )
        )
    return ConvergenceStudy(curves=tuple(curves), speed_mps=float(speed_mps))


# --------------------------------------------------------------------------------------------
# linearity (3.3.5)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class LinearityResult:
    """Seed Figure 3-11: wear fluctuation with OOR and irregularity together vs the sum.

    Attributes:
        time_s: Sample times after the lead-in (s).
        oor_only_m: Wear fluctuation (mean removed) with the OOR alone (m).
        track_only_m: With the irregularity alone (m).
        both_m: With both (m).
        sum_m: oor_only + track_only (m).
        rms_relative_difference: rms(both - sum) / rms(both).
    """

    time_s: FloatArray
    oor_only_m: FloatArray
    track_only_m: FloatArray
    both_m: FloatArray
    sum_m: FloatArray
    rms_relative_difference: float


def linearity_check(
    model: DynamicsModel,
    oor_profile_m: npt.ArrayLike,
    irregularity: Any,
    speed_mps: float = 70.0 / 3.6,
    revolutions: int = 5,
    *,
    wear: WearSettings | None = None,
    settling_s: float = 0.3,
    output_rate_hz: float = 5000.0,
) -> LinearityResult:
    """Linearity of the instantaneous wear in the excitations (seed 3.3.5, Figure 3-11).

    Three runs over the same distance after the same lead-in: OOR alone (every wheel), the
    irregularity alone, both. The fluctuation of each is its wear minus its mean; the check is
    rms(both - (oor + track)) / rms(both) over the samples of the first wheel.

    Args:
        model: Dynamics model.
        oor_profile_m: OOR (m) on the theta grid (seed: a measured one).
        irregularity: A TrackIrregularity (seed: vertical white noise).
        speed_mps: V (m/s).
        revolutions: Revolutions compared.
        wear: Wear settings.
        settling_s: Lead-in (s).
        output_rate_hz: Output rate (Hz).

    Returns:
        The :class:`LinearityResult`.
    """
    prof = finite_vector("oor_profile_m", oor_profile_m, min_size=4)
    v = positive_float("speed_mps", speed_mps)
    circ = _circumference(model)
    wheel = model.wheel_ids[0]
    distance = int(revolutions) * circ
    oor = dict.fromkeys(model.wheel_ids, prof)
    runs = [
        simulate_wear(
            model,
            v,
            distance,
            irr,
            o,
            wear or WearSettings(),
            settling_s=settling_s,
            output_rate_hz=output_rate_hz,
            wheels=(wheel,),
        )
        for irr, o in ((None, oor), (irregularity, None), (irregularity, oor))
    ]
    n = min(r.time_s.size for r in runs)
    fl = [r.wear_m[wheel][:n] - np.mean(r.wear_m[wheel][:n]) for r in runs]
    total = fl[0] + fl[1]
    rel = float(np.sqrt(np.mean((fl[2] - total) ** 2)) / np.sqrt(np.mean(fl[2] ** 2)))
    return LinearityResult(
        time_s=readonly_array(runs[0].time_s[:n]),
        oor_only_m=readonly_array(fl[0]),
        track_only_m=readonly_array(fl[1]),
        both_m=readonly_array(fl[2]),
        sum_m=readonly_array(total),
        rms_relative_difference=rel,
    )


# --------------------------------------------------------------------------------------------
# predictor with a persistent track contribution (3.3.6, Figure 3-12)
# --------------------------------------------------------------------------------------------


@dataclass(frozen=True, eq=False)
class TrackPrediction:
    """Frequency-domain OOR evolution with track excitation (:func:`predictor_with_track`).

    Attributes:
        coefficients: c_O^i, ``(I + 1, M)``.
        order_level_db: 20 log10 |c| / 1 um, ``(I + 1, M)``.
        track_only_level_db: Levels with the track alone and no OOR feedback
            (c^0 - i k E_O; the seed's "imaginary final OOR", Figure 3-13 dashed), ``(I+1, M)``.
        profiles_m: OOR^i on the grid, ``(I + 1, N)``.
    """

    coefficients: ComplexArray
    order_level_db: FloatArray
    track_only_level_db: FloatArray
    profiles_m: FloatArray


def predictor_with_track(
    initial_profile_m: npt.ArrayLike,
    wear_frf_per_order: npt.ArrayLike,
    track_wear_coefficients: npt.ArrayLike,
    amplification: float,
    iterations: int,
) -> TrackPrediction:
    """OOR evolution per order with the OOR feedback and a fixed track wear (Figure 3-12).

    With W^i = W_OOR^i + W_EOT (linearity, 3.3.5) and the same track every iteration,
    per order c^(i+1) = (1 - k H_O) c^i - k E_O, E_O the order coefficient of the wear per
    revolution the track alone makes (for a harmonic rail z = A sin(O x / r0): E_O = H_rail A).
    For a diminishing order (|1 - k H| < 1) c tends to -E_O / H_O: the OOR stops growing at the
    level where its own wear cancels the track's (seed Figure 3-13, about the irregularity's
    level when H_rail ~ H_OOR).

    Args:
        initial_profile_m: OOR^0 (m) on the grid.
        wear_frf_per_order: H_O (orders 1..M).
        track_wear_coefficients: E_O (m per revolution), orders 1..M.
        amplification: k.
        iterations: I.

    Returns:
        The :class:`TrackPrediction`.
    """
    r = finite_vector("initial_profile_m", initial_profile_m, min_size=4)
    h = np.asarray(wear_frf_per_order, dtype=np.complex128)
    e = np.asarray(track_wear_coefficients, dtype=np.complex128)
    if h.ndim != 1 or e.shape != h.shape or not (np.all(np.isfinite(h)) and np.all(np.isfinite(e))):
        raise InputError(
            "track_wear_coefficients", e.shape, f"finite coefficients of the FRF's shape {h.shape}"
        )
    k = finite_float("amplification", amplification, "a finite k >= 0", minimum=0.0)
    n = int(iterations)
    c = np.empty((n + 1, h.size), dtype=np.complex128)
    c[0] = order_coefficients(r, h.size)
    for i in range(n):
        c[i + 1] = (1.0 - k * h) * c[i] - k * e
    track_only = c[0][None, :] - k * np.arange(n + 1)[:, None] * e[None, :]
    with np.errstate(divide="ignore"):
        lv = 20.0 * np.log10(np.abs(c) / 1e-6)
        lt = 20.0 * np.log10(np.abs(track_only) / 1e-6)
    return TrackPrediction(
        coefficients=readonly_array(c, np.complex128),
        order_level_db=readonly_array(lv),
        track_only_level_db=readonly_array(lt),
        profiles_m=readonly_array(synthesize_orders(c, r.size)),
    )
