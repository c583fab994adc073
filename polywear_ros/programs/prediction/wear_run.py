"""One run of the prediction loop: the MBS simulation and the local wear of every sample.

Steps 1 and 2 of an iteration (seed 3.2.2): :func:`simulate_wear` runs
:func:`polywear_ros.physics.dynamics.simulate` from the static equilibrium at x = 0, phi = 0 (as
the seed's Simpack runs) and computes the local KTH wear of every output sample of every wheel
(:func:`polywear_ros.physics.wear.local.local_wear_depth_batch`, FASTSIM 50 x 50 by default) from
the nine contact parameters of the run (:class:`WearSettings`). The seed's chapter 3 uses the
KTH local model; a global model (T gamma) gives no OOR-dependent wear on tangent track without
traction (docs/decisions.md). The first ``settling_s`` seconds (default 0.3 s, about 16 time
constants of the P2 mode of Table 3-1, damping ratio 0.05 at 56 Hz) are a lead-in that is
simulated and **discarded**: the start transient from the static equilibrium would otherwise
enter the wear. Long runs are simulated in chunks (the state carried over exactly).
:func:`iteration_distance_m` and :func:`run_periods` fix the samples of an iteration for the
in-process loop and the ``vehicle_dynamics`` node alike.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.validation import finite_float, positive_float
from polywear_ros.physics.dynamics.registry import DynamicsModel

__all__ = [
    "WearRun",
    "WearSettings",
    "contact_wear",
    "iteration_distance_m",
    "run_periods",
    "simulate_wear",
]

FloatArray = npt.NDArray[np.float64]


@dataclass(frozen=True)
class WearSettings:
    """Local wear of every contact sample (seed 3.2.3: KTH local, Eq. 4-2).

    Attributes:
        model: ``"kth"`` (the seed's chapter 3), ``"usfd"`` or ``"zobory"`` (local method).
        nx: FASTSIM elements along x (seed Figure 4-3: >= 50).
        ny: FASTSIM strips across.
        friction: Friction coefficient; None takes the dynamics model's ``contact.friction``.
        shear_modulus_pa: G; None takes the dynamics model's (E / 2(1 + nu)).
        density_kgpm3: Wheel steel density (seed Table 4-3).
        hardness_pa: Hardness (seed Table 4-3, 2.94 GPa).
        method: Local wear index 1 (Eq. 4-36) or 2 (Eq. 4-37).
        handling: ``"average"`` or ``"maximum"`` (seed 4.2.3).
        regimes: Apply the wear regimes of Table 4-1.
    """

    model: str = "kth"
    nx: int = 50
    ny: int = 50
    friction: float | None = None
    shear_modulus_pa: float | None = None
    density_kgpm3: float = 7850.0
    hardness_pa: float = 2.94e9
    method: int = 1
    handling: str = "average"
    regimes: bool = True

    def for_model(self, model: DynamicsModel) -> WearSettings:
        """The settings with the friction and shear modulus the model gives where None.

        Args:
            model: The dynamics model (``contact.friction``, ``model.contact.shear_modulus_pa``).

        Returns:
            A copy whose ``friction`` and ``shear_modulus_pa`` are numbers.
        """
        friction = (
            float(model.parameters["contact.friction"])
            if self.friction is None
            else float(self.friction)
        )
        g = (
            float(model.contact.shear_modulus_pa)
            if self.shear_modulus_pa is None
            else float(self.shear_modulus_pa)
        )
        return replace(self, friction=friction, shear_modulus_pa=g)

    def batch_options(self, model: DynamicsModel) -> dict[str, Any]:
        """Keyword options of :func:`~polywear_ros.physics.wear.local.local_wear_depth_batch`.

        Args:
            model: The dynamics model (friction and shear modulus where these settings have None).

        Returns:
            Option name -> value (all but the contact arrays, the wear model and the speed).
        """
        resolved = self.for_model(model)
        return {
            "friction": resolved.friction,
            "shear_modulus_pa": resolved.shear_modulus_pa,
            "density_kgpm3": self.density_kgpm3,
            "hardness_pa": self.hardness_pa,
            "nx": self.nx,
            "ny": self.ny,
            "method": self.method,
            "handling": self.handling,
            "regimes": self.regimes,
        }


def contact_wear(
    model: DynamicsModel,
    contact: Any,
    speed_mps: float | FloatArray,
    wear: WearSettings,
    select: slice | npt.NDArray[Any] | None = None,
) -> FloatArray:
    """Local wear depth per passage of every sample of one wheel's contact (seed Eq. 4-2).

    Args:
        model: The dynamics model (friction and shear modulus unless ``wear`` gives them).
        contact: A :class:`polywear_ros.physics.dynamics.WheelContact`.
        speed_mps: V (m/s): a number, or one per selected sample.
        wear: The wear settings.
        select: Samples to use (a slice, boolean mask or index array; all by default).

    Returns:
        Depth per sample (m), >= 0.
    """
    from polywear_ros.physics.wear.local import local_wear_depth_batch  # noqa: PLC0415

    s = slice(None) if select is None else select
    return local_wear_depth_batch(
        contact.semi_axis_a_m[s],
        contact.semi_axis_b_m[s],
        contact.normal_force_n[s],
        contact.creepage_longitudinal[s],
        contact.creepage_lateral[s],
        contact.spin_1pm[s],
        wear.model,
        speed_mps,
        c11=contact.c11[s],
        c22=contact.c22[s],
        c23=contact.c23[s],
        **wear.batch_options(model),
    )


def iteration_distance_m(
    revolutions: int, circumference_m: float, speed_mps: float, output_rate_hz: float
) -> float:
    """Distance simulated after the lead-in of one iteration (m).

    A little more than ``revolutions`` turns (0.2 % and four samples), so that every wheel
    covers them although its rolling radius differs slightly from r0; the wear after exactly
    ``revolutions`` turns is not used. Shared by :func:`run_prediction` and the
    ``vehicle_dynamics`` node's iteration mode, so that both simulate the same samples.
    """
    return revolutions * circumference_m * 1.002 + 4.0 * speed_mps / output_rate_hz


def run_periods(
    distance_m: float, speed_mps: float, settling_s: float, output_rate_hz: float
) -> tuple[int, int]:
    """Output samples of a run of :func:`simulate_wear`: (lead-in samples, output periods).

    The run has ``periods + 1`` samples (index 0 the static equilibrium); those with index
    < ``lead`` are the discarded lead-in. Shared with the ``vehicle_dynamics`` iteration mode.
    """
    lead = math.ceil(settling_s * output_rate_hz - 1e-9)
    periods = math.ceil((distance_m / speed_mps + settling_s) * output_rate_hz)
    return lead, periods


@dataclass(frozen=True, eq=False)
class WearRun:
    """Wear time series of one run after its lead-in (:func:`simulate_wear`).

    Attributes:
        time_s: Sample times from the start of the run (s), lead-in excluded.
        distance_m: Contact position (m).
        rolling_angle_rad: Wheel id -> unwrapped rolling angle (rad).
        wear_m: Wheel id -> wear depth per passage (m).
        normal_force_n: Wheel id -> normal force (N).
        contact_lost: True if a wheel lost contact at any sample (lead-in included).
        lead_in_samples: Number of output samples discarded.
        speed_mps: V at the samples (m/s), with an operating profile
            (:func:`polywear_ros.programs.prediction.operating.simulate_operating_wear`); None
            at constant speed.
        drive_torque_nm: Torque on each axle at the samples (N m), with an operating profile.
        creepage_longitudinal: Wheel id -> xi_x at the samples, with an operating profile.
        force_vertical_n: Wheel id -> vertical wheel-rail force Q (flange contact included) at
            the samples (N), with an operating profile.
        force_lateral_n: Wheel id -> lateral wheel-rail force Y on the wheel (N), with an
            operating profile.
    """

    time_s: FloatArray
    distance_m: FloatArray
    rolling_angle_rad: Mapping[str, FloatArray]
    wear_m: Mapping[str, FloatArray]
    normal_force_n: Mapping[str, FloatArray]
    contact_lost: bool
    lead_in_samples: int
    speed_mps: FloatArray | None = None
    drive_torque_nm: FloatArray | None = None
    creepage_longitudinal: Mapping[str, FloatArray] = field(default_factory=dict)
    force_vertical_n: Mapping[str, FloatArray] = field(default_factory=dict)
    force_lateral_n: Mapping[str, FloatArray] = field(default_factory=dict)


def simulate_wear(  # noqa: PLR0917 - the run's physical inputs
    model: DynamicsModel,
    speed_mps: float,
    distance_m: float,
    irregularity: Any,
    oor: Mapping[str, npt.ArrayLike] | None,
    wear: WearSettings,
    *,
    settling_s: float = 0.3,
    output_rate_hz: float = 5000.0,
    dt_s: float = 1e-4,
    wheels: Sequence[str] | None = None,
    chunk_s: float = 20.0,
    on_chunk: Callable[[float], None] | None = None,
) -> WearRun:
    """Simulate the lead-in plus ``distance_m`` and the local wear of every sample after it.

    The run is integrated in chunks of ``chunk_s`` seconds (the end state of a chunk is the
    start state of the next, its duplicate first sample dropped), so memory stays bounded for
    1000 revolutions; the wear is computed chunk by chunk.

    Args:
        model: Dynamics model.
        speed_mps: V (m/s).
        distance_m: Distance after the lead-in (m).
        irregularity: Track irregularity or None.
        oor: Wheel id -> profile (m) on the theta grid.
        wear: Wear settings.
        settling_s: Lead-in duration (s), discarded.
        output_rate_hz: Output rate (Hz).
        dt_s: Integration step (s).
        wheels: Wheels whose wear is computed (all by default).
        chunk_s: Simulated duration per chunk (s).
        on_chunk: Called with the distance (m) after the lead-in covered by each chunk.

    Returns:
        The :class:`WearRun`.
    """
    from polywear_ros.physics.dynamics import ContactLossWarning, simulate  # noqa: PLC0415

    v = positive_float("speed_mps", speed_mps)
    settle = finite_float("settling_s", settling_s, "a duration >= 0 (s)", minimum=0.0)
    rate = positive_float("output_rate_hz", output_rate_hz)
    lead, total_periods = run_periods(positive_float("distance_m", distance_m), v, settle, rate)
    chunk_periods = max(1, round(positive_float("chunk_s", chunk_s) * rate))
    ids = tuple(model.wheel_ids if wheels is None else wheels)
    parts: dict[str, list[list[FloatArray]]] = {w: [[], [], []] for w in ids}
    times: list[FloatArray] = []
    dists: list[FloatArray] = []
    state = None
    x = 0.0
    index = 0  # global index of the next new sample
    done_periods = 0
    lost = False
    while done_periods < total_periods:
        periods = min(chunk_periods, total_periods - done_periods)
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always", ContactLossWarning)
            res = simulate(
                model,
                v,
                periods * v / rate,
                irregularity,
                oor,
                dt_s=dt_s,
                output_rate_hz=rate,
                start_distance_m=x,
                initial_state=state,
            )
        lost |= res.contact_lost or any(issubclass(w.category, ContactLossWarning) for w in caught)
        first = 0 if state is None else 1
        n = res.time_s.size
        g = np.arange(index, index + n - first)
        keep = np.flatnonzero(g >= lead) + first
        if keep.size:
            times.append((index - first + keep) / rate)
            dists.append(res.distance_m[keep])
            for w in ids:
                c = res.contact[w]
                parts[w][0].append(c.rolling_angle_rad[keep])
                parts[w][1].append(contact_wear(model, c, v, wear, keep))
                parts[w][2].append(c.normal_force_n[keep])
        index += n - first
        done_periods += periods
        state = res.state[-1].copy()
        x = float(res.distance_m[-1])
        if on_chunk is not None:
            on_chunk(max(0.0, x - settle * v))
    if lost:
        warnings.warn(
            f"{model.name}: wheel-rail contact lost during the run at {v:.4g} m/s",
            ContactLossWarning,
            stacklevel=2,
        )

    def cat(arrs: list[FloatArray]) -> FloatArray:
        return np.concatenate(arrs) if arrs else np.zeros(0)

    return WearRun(
        time_s=cat(times),
        distance_m=cat(dists),
        rolling_angle_rad={w: cat(parts[w][0]) for w in ids},
        wear_m={w: cat(parts[w][1]) for w in ids},
        normal_force_n={w: cat(parts[w][2]) for w in ids},
        contact_lost=lost,
        lead_in_samples=lead,
    )
