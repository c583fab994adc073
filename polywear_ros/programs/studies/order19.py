"""Which mechanisms make the field's order 19 grow at 70 km/h? (issue 16 item 5, D59).

The field (seed 5.3, Table 5-1, ``data/table5_1_history.yaml``): order 19 of the locomotive's
wheels grows from about 12 to 18.96 dB in 27,400 km and to 22.74 dB at 49,800 km (0.254 then
0.169 dB per 1000 km), at a service speed "around 70 km/h" (seed 5.3, text under Figure 5-12).
The model's linearized tendency says it diminishes (the reproduce page's Table 5-1 row).

The quantity is the reproduce row's: the growth rate of one order in dB per 1000 km,

    g = 20 log10 |1 - H_19| x 1e6 m / C,

with H_19 the linearized local-wear FRF of wheel 1L per passage at f_19 = 19 V / C
(:func:`polywear_ros.programs.prediction.studies.local_wear_frf`: the dynamics' FRFs of N and
the creepages to the OOR of every wheel times the wear gradient at the equilibrium) and
C = 2 pi r. The study sweeps one or two parameters of the locomotive around its nominal
(config/locomotive.yaml) and reports g and where it turns positive:

- track vertical stiffness and damping (per co-running sleeper), one at a time and as a grid;
- the normal-contact (Hertz) stiffness x1 .. x100 in the dynamics only (D55);
- the wheelset and axle-hung motor masses;
- the speed 50-120 km/h (order 19 moves through 67-161 Hz) and a speed distribution;
- a traction / electric-braking torque (the equilibrium's longitudinal creepage);
- the six wear models of seed Tables 4-3/4-4.

What a linearized tendency cannot contain (stated on the page, not swept): the rail roughness
level (a forcing: it adds wear at the rail's wavelengths but does not change 1 - H, the
eigenvalue of an existing order), the sleeper spacing (the sleeper passing is a parametric
stiffness variation; the linearization is about the mean stiffness), and the mechanisms the
model lacks (the seed's 116 Hz bogie-frame mode, the flexible wheelset and gear mesh, the rail
bending between wheelsets: one co-running sleeper per wheelset, no rail pad).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics.registry import DynamicsModel

__all__ = [
    "ORDER",
    "Grid",
    "Order19Study",
    "Sweep",
    "flexible_track_sweeps",
    "order19_growth_db_per_1000km",
    "order19_study",
    "order19_wear_frf",
    "plot_order19_study",
    "write_order19_study",
    "zero_crossings",
]

FloatArray = npt.NDArray[np.float64]

#: The field's dominant order (seed 5.3).
ORDER = 19
#: The service speed of the tracking tests (seed 5.3: "around 70 km/h"), m/s.
SERVICE_SPEED_MPS = 70.0 / 3.6
#: Full-power torque per axle at 70 km/h (N m): 4 x 1.2 MW (config/locomotive.yaml motor
#: assumption) / 19.44 m/s / 4 axles x r 0.625 m = 38.6 kN m (31 kN per wheel, 0.25 of
#: N0 = 122 kN: within mu = 0.3).
FULL_POWER_TORQUE_NM = 4 * 1.2e6 / SERVICE_SPEED_MPS / 4 * 0.625
_WHEEL = "1L"


def _circumference(model: DynamicsModel) -> float:
    return 2.0 * math.pi * float(model.parameters["wheelset.radius_m"])


def _growth(h: complex, circumference_m: float) -> float:
    from polywear_ros.programs.reproduce.compute import order_growth_db_per_1000km  # noqa: PLC0415

    return order_growth_db_per_1000km(h, circumference_m)


def order19_wear_frf(
    model: DynamicsModel,
    speed_mps: float,
    *,
    order: int = ORDER,
    traction_torque_nm: float = 0.0,
    wear_model: str = "kth",
    dynamics_model: DynamicsModel | None = None,
    wheel: str = "1L",
    regimes: bool = True,
) -> complex:
    """Linearized local-wear FRF of one wheel per passage at f = V O / C (m of wear per m OOR).

    The computation of :func:`polywear_ros.programs.prediction.studies.local_wear_frf` with the
    equilibrium and the FRFs taken at a traction torque: H = sum_q (dw/dq) H_q, q in (N, xi_x,
    xi_y, spin), the gradient at the equilibrium of ``model`` (its patch, its G) and the FRFs
    H_q of ``dynamics_model`` (default ``model``): a contact stiffer in the dynamics only.

    Args:
        model: The model whose equilibrium and contact give the wear gradient.
        speed_mps: V (m/s), > 0.
        order: OOR order.
        traction_torque_nm: Torque on each axle (N m, > 0 tractive, < 0 braking).
        wear_model: Local wear model (``kth``, ``usfd``, ``zobory``).
        dynamics_model: The model of the FRFs (None: ``model``).
        wheel: Wheel id (seed chapter 5: the locomotive's 1L).
        regimes: Apply the wear regimes of seed Table 4-1 (off: the mild coefficients). The
            regime map is discontinuous: where the equilibrium's sliding lies next to a regime
            boundary the central difference is not a derivative (the speed x torque grid).

    Returns:
        H_O, complex.

    Raises:
        InputError: A non-positive speed or order, a non-finite torque or an unknown wheel.
    """
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415 - numba
    from polywear_ros.physics.dynamics.linearize import evaluate, static_equilibrium  # noqa: PLC0415
    from polywear_ros.programs.prediction.studies import _wear_gradient  # noqa: PLC0415
    from polywear_ros.programs.prediction.wear_run import WearSettings  # noqa: PLC0415

    if not (math.isfinite(speed_mps) and speed_mps > 0):
        raise InputError("speed_mps", speed_mps, "a speed > 0 (m/s)")
    if order < 1:
        raise InputError("order", order, "an order >= 1")
    if not math.isfinite(traction_torque_nm):
        raise InputError("traction_torque_nm", traction_torque_nm, "a finite torque (N m)")
    if wheel not in model.wheel_ids:
        raise InputError("wheel", wheel, "a wheel of the model: " + ", ".join(model.wheel_ids))
    dyn = model if dynamics_model is None else dynamics_model
    w = tuple(model.wheel_ids).index(wheel)
    p = model.linearization_vector(model.parameter_vector(speed_mps, traction_torque_nm, None))
    _, diag = evaluate(model, p, static_equilibrium(model, p), None, None)
    grad = _wear_gradient(
        model, speed_mps, diag, w, WearSettings(model=wear_model, regimes=regimes)
    )
    names = ["normal_force", "creepage_longitudinal", "creepage_lateral", "spin"]
    f = np.array([speed_mps * order / _circumference(model)])
    r = frequency_response(dyn, speed_mps, f, "oor", names, traction_torque_nm=traction_torque_nm)
    return complex(sum(grad[i] * r[n][w][0] for i, n in enumerate(names)))


def order19_growth_db_per_1000km(
    model: DynamicsModel,
    speed_mps: float = SERVICE_SPEED_MPS,
    **options: Any,
) -> float:
    """Growth rate of the order (default 19) in dB per 1000 km: 20 log10|1 - H| x 1e6 / C.

    Args:
        model: The locomotive (or any model with wheel 1L).
        speed_mps: V (m/s).
        **options: Keyword options of :func:`order19_wear_frf`.

    Returns:
        dB per 1000 km (> 0: grows).
    """
    return _growth(order19_wear_frf(model, speed_mps, **options), _circumference(model))


def zero_crossings(values: npt.ArrayLike, rates: npt.ArrayLike) -> FloatArray:
    """Parameter values where a sampled rate changes sign (linear interpolation).

    Args:
        values: Parameter values, increasing.
        rates: Rates at them.

    Returns:
        The crossings (empty if the sign never changes).
    """
    x = np.asarray(values, dtype=np.float64)
    g = np.asarray(rates, dtype=np.float64)
    out = []
    for i in range(x.size - 1):
        if g[i] == 0.0:
            out.append(x[i])
        elif g[i] * g[i + 1] < 0.0:
            out.append(x[i] - g[i] * (x[i + 1] - x[i]) / (g[i + 1] - g[i]))
    if g.size and g[-1] == 0.0:
        out.append(x[-1])
    return np.asarray(out, dtype=np.float64)


@dataclass(frozen=True)
class Sweep:
    """One parameter swept, the others nominal.

    Attributes:
        key: Short name (``track.cz_nspm``, ``speed``, ``torque``, ...).
        label: What it is.
        unit: Unit of ``values``.
        values: The swept values.
        nominal: The nominal value.
        rates_db_per_1000km: Growth rate of order 19 at each value.
        frequencies_hz: Order 19's frequency at each value.
        source: Why this range.
    """

    key: str
    label: str
    unit: str
    values: FloatArray
    nominal: float
    rates_db_per_1000km: FloatArray
    frequencies_hz: FloatArray
    source: str

    @property
    def crossings(self) -> FloatArray:
        """Values where the rate changes sign."""
        return zero_crossings(self.values, self.rates_db_per_1000km)

    @property
    def max_rate(self) -> float:
        """Largest rate in the range (dB per 1000 km)."""
        return float(np.max(self.rates_db_per_1000km))


@dataclass(frozen=True)
class Grid:
    """Two parameters swept together, the others nominal.

    Attributes:
        label: What the grid is.
        x_label: The first parameter and its unit.
        y_label: The second parameter and its unit.
        x: Values of the first parameter, shape (n_x,).
        y: Values of the second, shape (n_y,).
        rates_db_per_1000km: Growth rate of order 19, shape (n_x, n_y).
        source: Why these ranges.
    """

    label: str
    x_label: str
    y_label: str
    x: FloatArray
    y: FloatArray
    rates_db_per_1000km: FloatArray
    source: str


@dataclass(frozen=True)
class Order19Study:
    """Result of :func:`order19_study`.

    Attributes:
        speed_mps: The nominal speed.
        frequency_hz: Order 19's frequency there.
        nominal_rate_db_per_1000km: The rate at the nominal (the reproduce row's).
        field_rates_db_per_1000km: The field's two rates (seed Table 5-1).
        sweeps: The one-parameter sweeps.
        wear_models: (model, method, rate) of the six wear models (seed Table 4-4).
        grids: The two-parameter sweeps (track kz x cz, speed x torque).
        speed_distribution_rate_db_per_1000km: The distance-weighted mean rate over the speed
            distribution (normal, mean 70 km/h, sd 10 km/h, cut at 50 and 120 km/h).
        full: Whether the fine sweep ran.
        notes: What the linearized rate cannot contain, and the frequencies (text).
    """

    speed_mps: float
    frequency_hz: float
    nominal_rate_db_per_1000km: float
    field_rates_db_per_1000km: tuple[float, float]
    sweeps: tuple[Sweep, ...]
    wear_models: tuple[tuple[str, str, float], ...]
    grids: tuple[Grid, ...]
    speed_distribution_rate_db_per_1000km: float
    full: bool = False
    notes: tuple[str, ...] = field(default=())

    def summary_rows(self) -> list[tuple[str, str, str, str, str]]:
        """(parameter, range, rate range dB/1000 km, turns positive at, note) per sweep."""
        rows = []
        for s in self.sweeps:
            cross = s.crossings
            rows.append(
                (
                    s.label,
                    f"{s.values[0]:.4g} .. {s.values[-1]:.4g} {s.unit}",
                    f"{np.min(s.rates_db_per_1000km):+.3f} .. {s.max_rate:+.3f}",
                    ", ".join(f"{c:.4g} {s.unit}" for c in cross) if cross.size else "never",
                    s.source,
                )
            )
        if not any(s.key.startswith("flexible.") for s in self.sweeps):
            rows.append(
                (
                    "rail pad stiffness, sleeper spacing",
                    "--full only",
                    "not run",
                    "-",
                    (
                        "the flexible-track model (config/wheelset_flexible_track.yaml) takes "
                        "about 4 s a point; --full runs them (D59)"
                    ),
                )
            )
        g = [r for _, _, r in self.wear_models]
        rows.append(
            (
                "wear model (seed Tables 4-3/4-4)",
                ", ".join(f"{m} {k}" for m, k, _ in self.wear_models),
                f"{min(g):+.3f} .. {max(g):+.3f}",
                "none"
                if max(g) <= 0
                else ", ".join(f"{m} {k}" for m, k, r in self.wear_models if r > 0),
                "the six models of seed Table 4-3 (linearized, FASTSIM 50 x 50, regimes on)",
            )
        )
        for grid in self.grids:
            gr = grid.rates_db_per_1000km
            rows.append(
                (
                    grid.label,
                    (
                        f"{grid.x[0]:.3g}..{grid.x[-1]:.3g} {grid.x_label}; "
                        f"{grid.y[0]:.3g}..{grid.y[-1]:.3g} {grid.y_label}"
                    ),
                    f"{gr.min():+.3f} .. {gr.max():+.3f}",
                    f"{int((gr > 0).sum())} of {gr.size} points",
                    grid.source,
                )
            )
        rows.append(
            (
                "speed distribution",
                "normal 70 +- 10 km/h in 50-120 km/h",
                f"{self.speed_distribution_rate_db_per_1000km:+.3f}",
                "grows" if self.speed_distribution_rate_db_per_1000km > 0 else "diminishes",
                "distance-weighted mean of the speed sweep (service 'around 70 km/h', max 120)",
            )
        )
        return rows


def _field_rates() -> tuple[float, float]:
    from polywear_ros.programs.fleet.example import read_example  # noqa: PLC0415

    doc = read_example()
    start = float(doc["reprofilings"][0]["level_db"])
    origin = float(doc["reprofilings"][0]["odometer_km"])
    meas = [(m["odometer_km"] - origin, float(m["level_db"])) for m in doc["measurements"][1:]]
    first = (meas[0][1] - start) / meas[0][0] * 1000.0
    second = (meas[1][1] - meas[0][1]) / (meas[1][0] - meas[0][0]) * 1000.0
    return first, second


def _factor_sweep(  # noqa: PLR0917 - private, the sweep in order
    model: DynamicsModel,
    key: str,
    label: str,
    factors: FloatArray,
    source: str,
    speed: float,
    *,
    dynamics_only: bool = False,
    exponent: float = 1.0,
) -> Sweep:
    base = float(model.parameters[key])
    rates = np.empty(factors.size)
    for i, fac in enumerate(factors):
        changed = model.with_parameters(**{key.replace(".", "__"): base * fac**exponent})
        if dynamics_only:
            rates[i] = order19_growth_db_per_1000km(model, speed, dynamics_model=changed)
        else:
            rates[i] = order19_growth_db_per_1000km(changed, speed)
    f = np.full(factors.size, speed * ORDER / _circumference(model))
    return Sweep(key, label, "x nominal", factors, 1.0, rates, f, source)


def order19_study(
    model: DynamicsModel | None = None,
    *,
    full: bool = False,
    speed_mps: float = SERVICE_SPEED_MPS,
    progress: Callable[[str], None] | None = None,
    flexible_track: bool | None = None,
) -> Order19Study:
    """The sweeps of the module docstring.

    Args:
        model: The locomotive (None: config/locomotive.yaml without the sleeper passing, which
            the linearization does not see anyway).
        full: Fine sweeps (a benchmark, about 10x the points) instead of the coarse CI ones.
        speed_mps: The nominal speed (m/s).
        progress: Called with the name of each sweep as it starts (None: silent).
        flexible_track: Add the rail pad stiffness and sleeper spacing sweeps of the Table 6-1
            wheelset on the Table 7-1 flexible track (:func:`flexible_track_sweeps`, about 4 s
            a point; None: with ``full`` only).

    Returns:
        The :class:`Order19Study`.

    Raises:
        InputError: The model has no wheel 1L.
    """
    from polywear_ros.programs.reproduce.compute import dynamic_wear  # noqa: PLC0415
    from polywear_ros.programs.studies.effects import locomotive_model  # noqa: PLC0415

    m = locomotive_model() if model is None else model
    if _WHEEL not in m.wheel_ids:
        raise InputError("model", type(m).__name__, f"a model with wheel {_WHEEL}")
    say = progress or (lambda _name: None)
    n = 21 if full else 5
    circ = _circumference(m)
    f19 = speed_mps * ORDER / circ
    nominal = order19_growth_db_per_1000km(m, speed_mps)
    sweeps: list[Sweep] = []
    one = [
        (
            "track.kz_npm",
            "track vertical stiffness",
            np.linspace(0.5, 1.5, n),
            (
                "+-50 % of seed 5.4.2's 3.0e8 N/m per co-running sleeper (ballast and subgrade "
                "stiffness vary about this much along a line; D53's x0.8 is inside)"
            ),
        ),
        (
            "track.cz_nspm",
            "track vertical damping",
            np.linspace(0.25, 2.0, n + 2),
            "x0.25 .. x2 of seed 5.4.2's 1.5e5 N s/m (D53's range: zeta of P2 0.05 .. 0.15)",
        ),
        (
            "wheelset.mass_kg",
            "wheelset (unsprung) mass",
            np.linspace(0.8, 1.2, n),
            (
                "+-20 % of seed Figure 5-14's 3114 kg (with the big gear): wheelsets without gear "
                "to a heavier hollow-shaft drive"
            ),
        ),
        (
            "motor.mass_kg",
            "axle-hung motor mass",
            np.linspace(0.5, 1.5, n),
            "+-50 % of the assumed 2600 kg (config/locomotive.yaml: no seed value)",
        ),
        (
            "sleeper.mass_kg",
            "co-running sleeper (track) mass",
            np.linspace(0.5, 1.5, n),
            (
                "+-50 % of seed Table 3-1's 308 kg (the track mass moving with the wheel is not "
                "one sleeper's mass: a model choice)"
            ),
        ),
    ]
    for key, label, factors, source in one:
        say(key)
        sweeps.append(_factor_sweep(m, key, label, factors, source, speed_mps))
    say("contact stiffness")
    hertz = np.geomspace(1.0, 100.0, 9 if full else 4)
    # the linearized Hertz stiffness goes as C_H^(2/3) and C_H as E: Hertz x k needs E x k^1.5
    contact = _factor_sweep(
        m,
        "contact.youngs_modulus_pa",
        "normal-contact (Hertz) stiffness, dynamics only",
        hertz,
        "x1 .. x100 of the Hertz stiffness (D55: the seed's 59 Hz P2 needs >= x5); E x k^1.5 in "
        "the FRFs, the patch and wear gradient at the nominal E",
        speed_mps,
        dynamics_only=True,
        exponent=1.5,
    )
    sweeps.append(contact)
    say("speed")
    speeds_kmh = np.linspace(50.0, 120.0, 36 if full else 8)
    v = speeds_kmh / 3.6
    rates_v = np.array([order19_growth_db_per_1000km(m, float(s)) for s in v])
    sweeps.append(
        Sweep(
            "speed",
            "speed",
            "km/h",
            speeds_kmh,
            speed_mps * 3.6,
            rates_v,
            v * ORDER / circ,
            "50 .. 120 km/h: the seed's locomotive runs 'around 70 km/h', maximum 120 km/h "
            "(seed 5.2)",
        )
    )
    say("torque")
    torques = np.linspace(-FULL_POWER_TORQUE_NM, FULL_POWER_TORQUE_NM, 33 if full else 9)
    rates_t = np.array(
        [order19_growth_db_per_1000km(m, speed_mps, traction_torque_nm=float(t)) for t in torques]
    )
    sweeps.append(
        Sweep(
            "torque",
            "traction (+) / electric braking (-) torque per axle",
            "kN m",
            torques / 1e3,
            0.0,
            rates_t,
            np.full(torques.size, f19),
            "+-38.6 kN m: full power 4 x 1.2 MW (config/locomotive.yaml motor) at 70 km/h, "
            "31 kN per wheel: 0.84 of mu N0 (mu 0.3, N0 122 kN), 0.98 on the unloaded wheel; "
            "the running resistance of the locomotive alone is 0.8 kN m (operating.py, Davis)",
        )
    )
    say("wear models")
    wear = dynamic_wear(m, speed_mps, [f19], "oor", wheel=_WHEEL)
    wear_models = tuple(
        (d.combination[0], d.combination[1], _growth(complex(d.frf[0]), circ)) for d in wear
    )
    say("torque, eight wheels")
    rates_t8 = np.array(
        [
            np.mean(
                [
                    order19_growth_db_per_1000km(m, speed_mps, traction_torque_nm=float(t), wheel=w)
                    for w in m.wheel_ids
                ]
            )
            for t in torques
        ]
    )
    sweeps.append(
        Sweep(
            "torque_mean",
            "torque per axle, mean rate of the eight wheels",
            "kN m",
            torques / 1e3,
            0.0,
            rates_t8,
            np.full(torques.size, f19),
            "as the torque sweep; the torque reaction moves load between the axles of a bogie "
            "(wheel 1L unloaded in traction), so the wheels differ",
        )
    )
    if full if flexible_track is None else flexible_track:
        say("flexible track")
        sweeps.extend(flexible_track_sweeps(speed_mps, points=5 if full else 2))
    say("kz x cz grid")
    kz_f = np.linspace(0.5, 1.5, 7 if full else 3)
    cz_f = np.geomspace(0.25, 2.0, 7 if full else 3)
    kz0 = float(m.parameters["track.kz_npm"])
    cz0 = float(m.parameters["track.cz_nspm"])
    track = np.array(
        [
            [
                order19_growth_db_per_1000km(
                    m.with_parameters(track__kz_npm=kz0 * a, track__cz_nspm=cz0 * b), speed_mps
                )
                for b in cz_f
            ]
            for a in kz_f
        ]
    )
    say("speed x torque grid")
    grid_v = np.linspace(50.0, 120.0, 15 if full else 4)
    grid_t = np.linspace(-FULL_POWER_TORQUE_NM, FULL_POWER_TORQUE_NM, 17 if full else 5)
    vt = np.array(
        [
            [
                order19_growth_db_per_1000km(
                    m, float(v_kmh) / 3.6, traction_torque_nm=float(t), regimes=False
                )
                for t in grid_t
            ]
            for v_kmh in grid_v
        ]
    )
    grids = (
        Grid(
            "track kz x cz",
            "x kz",
            "x cz",
            kz_f,
            cz_f,
            track,
            "the two track parameters together (D53: the seed's P2 is sharper than ours)",
        ),
        Grid(
            "speed x torque (1L, regimes off)",
            "km/h",
            "kN m",
            grid_v,
            grid_t / 1e3,
            vt,
            "the speed and torque ranges above together; KTH with the mild coefficients (regimes "
            "off): with them on, points above 100 km/h whose sliding lies on a regime boundary "
            "of seed Table 4-1 give central differences of +-20-50 dB/1000 km (at 70 km/h the "
            "two agree to the last digit)",
        ),
    )
    weights = np.exp(-0.5 * ((speeds_kmh - 70.0) / 10.0) ** 2)
    dist_rate = float(np.sum(weights * rates_v) / np.sum(weights))
    return Order19Study(
        speed_mps=speed_mps,
        frequency_hz=f19,
        nominal_rate_db_per_1000km=nominal,
        field_rates_db_per_1000km=_field_rates(),
        sweeps=tuple(sweeps),
        wear_models=wear_models,
        grids=grids,
        speed_distribution_rate_db_per_1000km=dist_rate,
        full=full,
        notes=_notes(m, speed_mps),
    )


def _normal_force_peaks(model: DynamicsModel, speed_mps: float) -> tuple[FloatArray, float, float]:
    """Local maxima of |N / OOR| of wheel 1L over 20-400 Hz; |H_N| (N/m) and phase at f_19."""
    from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415 - numba

    f = np.arange(20.0, 400.0, 0.5)
    w = tuple(model.wheel_ids).index(_WHEEL)
    h = frequency_response(model, speed_mps, f, "oor", ["normal_force"])["normal_force"][w]
    a = np.abs(h)
    peaks = f[1:-1][(a[1:-1] > a[:-2]) & (a[1:-1] >= a[2:])]
    f19 = np.array([speed_mps * ORDER / _circumference(model)])
    h19 = frequency_response(model, speed_mps, f19, "oor", ["normal_force"])["normal_force"][w][0]
    return peaks, float(abs(h19)), float(np.degrees(np.angle(h19)))


#: The model with rail pads and discrete sleepers (one wheelset, seed Tables 6-1 and 7-1).
FLEXIBLE_TRACK_CONFIG = "wheelset_flexible_track.yaml"


def flexible_track_sweeps(speed_mps: float = SERVICE_SPEED_MPS, *, points: int = 5) -> list[Sweep]:
    """Rail pad stiffness and sleeper spacing: the Table 6-1 wheelset on the flexible track.

    The locomotive's track is one co-running sleeper per wheelset (no pad, no discrete
    supports), so these two run on ``config/wheelset_flexible_track.yaml`` (seed Table 7-1: rail
    beams on pads, sleepers every 0.6 m, ballast; one wheelset), a different vehicle (its own
    nominal rate). The FRF is linearized at the contact's start position; the sleeper spacings
    are 6 m / n (n = 8 .. 12: 0.75 .. 0.5 m) so that the contact stays over a sleeper (the
    section starts 6 m behind it) and only the spacing changes, not the position in the bay.

    Args:
        speed_mps: V (m/s).
        points: Points per sweep (>= 2).

    Returns:
        Two :class:`Sweep` (keys ``flexible.pad.kz_npm``, ``flexible.sleeper.spacing_m``).

    Raises:
        InputError: ``points`` < 2.
    """
    from polywear_ros.programs.reproduce.compute import config_model  # noqa: PLC0415

    if points < 2:
        raise InputError("points", points, "at least 2 points per sweep")
    m = config_model(FLEXIBLE_TRACK_CONFIG)
    f19 = speed_mps * ORDER / _circumference(m)
    pad0 = float(m.parameters["pad.kz_npm"])
    pad = np.geomspace(0.5, 2.0, points)
    pad_rates = np.array(
        [
            order19_growth_db_per_1000km(m.with_parameters(pad__kz_npm=pad0 * x), speed_mps)
            for x in pad
        ]
    )
    n = np.unique(np.rint(np.linspace(12, 8, points))).astype(int)[::-1]
    spacing = 6.0 / n
    spacing_rates = np.array(
        [
            order19_growth_db_per_1000km(m.with_parameters(sleeper__spacing_m=float(x)), speed_mps)
            for x in spacing
        ]
    )
    return [
        Sweep(
            "flexible.pad.kz_npm",
            "rail pad stiffness (Table 6-1 wheelset, flexible track)",
            "x nominal",
            pad,
            1.0,
            pad_rates,
            np.full(pad.size, f19),
            "x0.5 .. x2 of seed Table 7-1's 1.2e8 N/m (soft to stiff pads); config/"
            "wheelset_flexible_track.yaml, one wheelset",
        ),
        Sweep(
            "flexible.sleeper.spacing_m",
            "sleeper spacing (Table 6-1 wheelset, flexible track)",
            "m",
            spacing[np.argsort(spacing)],
            0.6,
            spacing_rates[np.argsort(spacing)],
            np.full(spacing.size, f19),
            "0.5 .. 0.75 m around seed Table 7-1's 0.6 m; contact over a sleeper (6 m / n)",
        ),
    ]


def _notes(model: DynamicsModel, speed_mps: float) -> tuple[str, ...]:
    circ = _circumference(model)
    f19 = speed_mps * ORDER / circ
    peaks, h19, phase19 = _normal_force_peaks(model, speed_mps)
    spacing = float(model.parameters["track.sleeper_spacing_m"])
    v116 = 116.0 * circ / ORDER * 3.6
    return (
        (
            f"Order 19 at {speed_mps * 3.6:.0f} km/h: {f19:.1f} Hz, wavelength C/19 = "
            f"{circ / ORDER * 1000:.1f} mm (C = {circ:.3f} m). It lies above the model's P2 "
            "(39.99 Hz, D55) and below the tendency's upper boundary at 70 km/h (211.6 Hz, D58), "
            "where the linearized tendency is negative (the boundary moves down with the speed: "
            "the speed sweep). The seed's measured axle-box, bogie and cab vibration has its "
            "main energy in 60-100 Hz (seed 5.3); the seed's "
            "116 Hz bogie-frame mode (seed 5.4.4) would be excited by order 19 at "
            f"{v116:.0f} km/h, its flexible wheelset's first bending mode (71 Hz, seed 6) at "
            f"{71.0 * circ / ORDER * 3.6:.0f} km/h. The model has neither (issue 16 item 3): "
            "its |N / OOR| (1L, 20-400 Hz) peaks at "
            + ", ".join(f"{x:.1f}" for x in peaks)
            + f" Hz only; at order 19 it is {h19 / 1e6:.0f} kN/mm with phase {phase19:.0f} deg "
            "(no resonance there)."
        ),
        (
            "Rail roughness (physics/excitation/roughness.py) does not enter the rate: the "
            "linearized update is c_19 -> (1 - H_19) c_19 + H_rail r_rail, so the roughness adds a "
            "forced term at the rail's wavelengths, which on a random rail has a random phase from "
            "one revolution to the next (a random walk of the order's level, not a tendency); the "
            "rate 20 log10|1 - H_19| does not depend on the roughness level."
        ),
        (
            f"Sleeper spacing ({spacing:.1f} m): the sleeper passing "
            f"({speed_mps / spacing:.1f} Hz at {speed_mps * 3.6:.0f} km/h, its third harmonic "
            f"{3 * speed_mps / spacing:.1f} Hz at "
            f"{spacing / 3 * 1000:.0f} mm) is a parametric stiffness variation fixed to the track; "
            "the linearization is about the mean stiffness, so it has no place in this rate (it "
            "enters the time-domain loop: reproduce entry figure3_15_16). Its 200 mm harmonic is "
            f"near order 19's {circ / ORDER * 1000:.0f} mm but not equal, so it drifts in "
            "phase against the wheel. There is no rail pad in the locomotive's track (one "
            "co-running sleeper per wheelset on kz, cz): the track stiffness sweep stands for it."
        ),
        (
            "Not in the model (so not swept): the 116 Hz bogie-frame mode, the flexible wheelset "
            "with the gear mesh, wheelset imbalance, the rail bending between adjacent wheelsets "
            "(one wheelset per co-running sleeper), a lateral/longitudinal torsional mode of the "
            "drive (the wheelset's torsion against the motor rotor)."
        ),
    )


def plot_order19_study(study: Order19Study, path: str | Path) -> Path:
    """Figure: the rate of order 19 against each parameter, with the zero line.

    Args:
        study: From :func:`order19_study`.
        path: PNG to write.

    Returns:
        The path.
    """
    import matplotlib.pyplot as plt  # noqa: PLC0415 - optional, only for figures

    fig = _figure(study)
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)
    return out


def _figure(study: Order19Study) -> Any:
    import matplotlib  # noqa: PLC0415 - optional, only for figures

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    panels = len(study.sweeps) + 1 + len(study.grids)
    ncol = 4
    nrow = math.ceil(panels / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(4.0 * ncol, 3.0 * nrow), squeeze=False)
    field_rate = study.field_rates_db_per_1000km[0]
    for ax, s in zip(axes.flat, study.sweeps, strict=False):
        ax.plot(s.values, s.rates_db_per_1000km, "o-", ms=3)
        ax.axhline(0.0, color="k", lw=0.8)
        ax.axvline(s.nominal, color="grey", ls=":", lw=0.8)
        if s.key == "contact.youngs_modulus_pa":
            ax.set_xscale("log")
        ax.set_title(s.label, fontsize=8)
        ax.set_xlabel(s.unit)
        ax.set_ylabel("order 19, dB / 1000 km")
        ax.grid(alpha=0.3)
    ax = axes.flat[len(study.sweeps)]
    names = [f"{m} {k}" for m, k, _ in study.wear_models]
    ax.barh(range(len(names)), [r for _, _, r in study.wear_models])
    ax.axvline(0.0, color="k", lw=0.8)
    ax.set_yticks(range(len(names)), names, fontsize=7)
    ax.set_title("wear model (seed Table 4-4)", fontsize=8)
    ax.set_xlabel("order 19, dB / 1000 km")
    for k, grid in enumerate(study.grids):
        ax = axes.flat[len(study.sweeps) + 1 + k]
        # colour scale clipped at +-1 dB / 1000 km (4x the field's rate): near the adhesion
        # limit the linearized rate runs to tens of dB and would wash out the rest
        lim = min(float(np.abs(grid.rates_db_per_1000km).max()) or 1.0, 1.0)
        im = ax.pcolormesh(
            grid.y,
            grid.x,
            grid.rates_db_per_1000km,
            shading="nearest",
            cmap="RdBu_r",
            vmin=-lim,
            vmax=lim,
        )
        ax.set_xlabel(grid.y_label)
        ax.set_ylabel(grid.x_label)
        ax.set_title(grid.label + " (red: grows)", fontsize=8)
        fig.colorbar(im, ax=ax, label="dB / 1000 km", extend="both")
    for extra in list(axes.flat)[panels:]:
        extra.set_visible(False)
    fig.suptitle(
        f"Growth rate of order 19 at {study.speed_mps * 3.6:.0f} km/h "
        f"({study.frequency_hz:.1f} Hz), locomotive 1L, linearized (nominal "
        f"{study.nominal_rate_db_per_1000km:+.3f}; field {field_rate:+.3f} dB / 1000 km)",
        fontsize=10,
    )
    fig.tight_layout()
    return fig


def _records(study: Order19Study) -> list[dict[str, Any]]:
    rows: list[dict[str, Any]] = []
    for s in study.sweeps:
        for x, g, f in zip(s.values, s.rates_db_per_1000km, s.frequencies_hz, strict=True):
            rows.append(
                {
                    "sweep": s.key,
                    "value": float(x),
                    "unit": s.unit,
                    "order19_hz": float(f),
                    "rate_db_per_1000km": float(g),
                }
            )
    for name, method, g in study.wear_models:
        rows.append(
            {
                "sweep": "wear_model",
                "value": f"{name} {method}",
                "unit": "",
                "order19_hz": study.frequency_hz,
                "rate_db_per_1000km": g,
            }
        )
    for grid in study.grids:
        for i, a in enumerate(grid.x):
            for j, b in enumerate(grid.y):
                rows.append(
                    {
                        "sweep": grid.label,
                        "value": f"{a:.4g} {grid.x_label}, {b:.4g} {grid.y_label}",
                        "unit": "",
                        "order19_hz": study.frequency_hz,
                        "rate_db_per_1000km": float(grid.rates_db_per_1000km[i, j]),
                    }
                )
    return rows


def write_order19_study(study: Order19Study, folder: str | Path) -> dict[str, Path]:
    """Write ``order19_sweep.csv``, ``order19.json``, ``order19.png`` and ``index.html``.

    Args:
        study: From :func:`order19_study`.
        folder: Output folder (created).

    Returns:
        The paths by kind (``csv``, ``json``, ``png``, ``html``).
    """
    from polywear_ros.programs.report import HtmlReport  # noqa: PLC0415

    out = Path(folder)
    out.mkdir(parents=True, exist_ok=True)
    records = _records(study)
    csv_path = out / "order19_sweep.csv"
    with csv_path.open("w", newline="", encoding="utf-8") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(records[0]))
        writer.writeheader()
        writer.writerows(records)
    json_path = out / "order19.json"
    summary = study.summary_rows()
    json_path.write_text(
        json.dumps(
            {
                "speed_kmh": study.speed_mps * 3.6,
                "order19_hz": study.frequency_hz,
                "nominal_rate_db_per_1000km": study.nominal_rate_db_per_1000km,
                "field_rates_db_per_1000km": list(study.field_rates_db_per_1000km),
                "full": study.full,
                "summary": [
                    dict(
                        zip(("parameter", "range", "rate", "positive_at", "source"), r, strict=True)
                    )
                    for r in summary
                ],
                "sweep": records,
                "notes": list(study.notes),
            },
            indent=1,
        ),
        encoding="utf-8",
    )
    report = HtmlReport(
        out,
        "Order 19 of the field at 70 km/h: which mechanisms make it grow?",
        "polywear study order19" + (" --full" if study.full else "") + " (docs/decisions.md D59)",
    )
    report.section("Question and result")
    f1, f2 = study.field_rates_db_per_1000km
    report.text(
        f"Field (seed Table 5-1): order 19 grows {f1:+.3f} then {f2:+.3f} dB per 1000 km. Model "
        f"(locomotive 1L, linearized KTH wear FRF at {study.frequency_hz:.1f} Hz, "
        f"{study.speed_mps * 3.6:.0f} km/h): {study.nominal_rate_db_per_1000km:+.3f} dB per "
        "1000 km, the reproduce page's Table 5-1 row."
    )
    report.table(
        ("parameter", "range", "order-19 rate, dB/1000 km", "positive at", "range source"),
        summary,
        caption="One- and two-parameter sweeps around the nominal (others nominal)",
    )
    report.section("Figure")
    import matplotlib.pyplot as plt  # noqa: PLC0415 - optional, only for figures

    fig = _figure(study)
    png = report.figure(
        fig,
        "order19",
        "Growth rate of order 19 against each parameter (zero line black, nominal dotted)",
    )
    plt.close(fig)
    report.section("What the linearized rate cannot contain")
    for note in study.notes:
        report.text(note)
    report.links([csv_path, json_path, png])
    html = report.write()
    return {"csv": csv_path, "json": json_path, "png": png, "html": html}
