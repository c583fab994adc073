"""Plans of the prediction loop's iterations: speed, amplification k and track of each.

Speed, track and k may change per iteration (a scalar or one value per iteration,
:func:`iteration_plans`). The track of an iteration is none, a harmonic vertical irregularity on
both rails, or a random spectrum drawn with ``iteration_seed(seed, i)`` so that every iteration
sees a new, uncorrelated track (seed 3.3.7; :func:`build_track`).
"""

from __future__ import annotations

import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import asdict, dataclass
from typing import Any

import numpy as np

from polywear_ros.core.errors import InputError
from polywear_ros.core.validation import choice, finite_float, positive_float
from polywear_ros.physics.excitation.roughness import ROUGHNESS_SOURCES

__all__ = [
    "TRACK_KINDS",
    "IterationPlan",
    "TrackSpec",
    "build_track",
    "iteration_plans",
    "track_from_mapping",
]

TRACK_KINDS = ("none", "harmonic", "random")
_ROUGHNESS_FIELDS = (
    "rail_roughness",
    "rail_roughness_offset_db",
    "rail_roughness_csv",
    "rail_roughness_csv_units",
    "rail_roughness_band_m",
    "rail_roughness_spacing_m",
    "contact_semi_length_m",
)


@dataclass(frozen=True)
class TrackSpec:
    """The track of one iteration.

    Attributes:
        kind: ``"none"`` (perfect track), ``"harmonic"`` (vertical, the same on both rails,
            z = amplitude sin(2 pi x / wavelength + phase), seed 3.3.6) or ``"random"`` (a
            spectrum of :mod:`polywear_ros.physics.excitation.spectra`, a new sample per iteration).
        wavelength_m: Harmonic wavelength (m); C / n excites order n.
        amplitude_m: Harmonic amplitude (m) (seed Figure 3-13: 10 um).
        phase_rad: Harmonic phase at x = 0.
        spectrum: Spectrum name for ``"random"`` (seed 3.3.7: ``fra5``).
        include: Channels of the random track (``("vertical",)``: seed Figure 3-15).
        wavelength_band_m: Wavelength band of the random track (m).
        seed: Base seed; iteration i draws with ``iteration_seed(seed, i)``.
        spacing_m: Track grid spacing (m); None: wavelength / 32 (harmonic) or the shortest
            wavelength / 8 (random).
        rail_roughness: Short-wave rail roughness added to both vertical rails (independent,
            contact-filtered; docs/decisions.md D37, D38): ``"none"`` (default), ``"iso3095"``
            (the ISO 3095 limit + ``rail_roughness_offset_db``), ``"csv_bands"`` or
            ``"csv_profile"`` (``rail_roughness_csv``). Drawn with
            ``derive_seed(iteration_seed(seed, i), "rail_roughness")``: new rails every
            iteration, as the long-wave track.
        rail_roughness_offset_db: dB over the limit (or added to the CSV's levels).
        rail_roughness_csv: The CSV of the csv sources.
        rail_roughness_csv_units: Its column units (``("cm",)`` for band wavelengths in cm,
            ``("m", "mm")`` for a profile in m and mm; empty: m, and m with um).
        rail_roughness_band_m: (shortest, longest) band centre, m.
        rail_roughness_spacing_m: Grid of the rough track, m.
        contact_semi_length_m: a of the contact filter, m (0: none).
    """

    kind: str = "none"
    wavelength_m: float | None = None
    amplitude_m: float = 10e-6
    phase_rad: float = 0.0
    spectrum: str = "fra5"
    include: tuple[str, ...] = ("vertical",)
    wavelength_band_m: tuple[float, float] = (1.0, 50.0)
    seed: int = 0
    spacing_m: float | None = None
    rail_roughness: str = "none"
    rail_roughness_offset_db: float = 0.0
    rail_roughness_csv: str = ""
    rail_roughness_csv_units: tuple[str, ...] = ()
    rail_roughness_band_m: tuple[float, float] = (0.01, 0.4)
    rail_roughness_spacing_m: float = 0.001
    contact_semi_length_m: float = 0.0086

    def __post_init__(self) -> None:
        choice("track.kind", self.kind, TRACK_KINDS)
        choice("track.rail_roughness", self.rail_roughness, ROUGHNESS_SOURCES)
        finite_float(
            "track.rail_roughness_offset_db",
            self.rail_roughness_offset_db,
            "an offset in dB within -20..40",
            minimum=-20.0,
            maximum=40.0,
        )
        positive_float("track.rail_roughness_spacing_m", self.rail_roughness_spacing_m)
        finite_float(
            "track.contact_semi_length_m",
            self.contact_semi_length_m,
            "a semi-axis >= 0 in m",
            minimum=0.0,
        )
        if self.kind == "harmonic":
            if self.wavelength_m is None:
                raise InputError("track.wavelength_m", None, "a wavelength (m) for kind harmonic")
            positive_float("track.wavelength_m", self.wavelength_m)
            finite_float(
                "track.amplitude_m", self.amplitude_m, "a finite amplitude >= 0 (m)", minimum=0.0
            )
        if self.spacing_m is not None:
            positive_float("track.spacing_m", self.spacing_m)


@dataclass(frozen=True)
class IterationPlan:
    """Parameters of one iteration (they may change between iterations, docs/architecture.md 4.8).

    Attributes:
        speed_mps: V (m/s).
        amplification: k of the OOR update.
        track: The iteration's track.
    """

    speed_mps: float
    amplification: float
    track: TrackSpec

    def key(self) -> str:
        """A canonical JSON text of the plan (compared on resume).

        Without rail roughness the roughness fields are left out, so a history written before
        they existed still resumes.
        """
        d = asdict(self)
        if self.track.rail_roughness == "none":
            for name in _ROUGHNESS_FIELDS:
                d["track"].pop(name)
        return json.dumps(d, sort_keys=True)


def _per_iteration(name: str, value: Any, iterations: int) -> list[Any]:
    if isinstance(value, str | bytes | TrackSpec | Mapping) or not isinstance(value, Sequence):
        return [value] * iterations
    items = list(value)
    if len(items) == 1:
        return items * iterations
    if len(items) < iterations:
        raise InputError(
            name,
            f"{len(items)} values",
            f"a scalar or at least one value per iteration ({iterations})",
        )
    return items[:iterations]


def iteration_plans(
    speed: Any, amplification: Any, track: Any, iterations: int
) -> list[IterationPlan]:
    """The plan of every iteration from scalar or per-iteration values.

    A scalar (or a single-item sequence) applies to every iteration; a longer sequence gives one
    value per iteration (extra values are ignored).

    Args:
        speed: V (m/s), > 0.
        amplification: k, >= 0.
        track: A :class:`TrackSpec`, a mapping of its fields, or None (a perfect track).
        iterations: Number of iterations.

    Returns:
        One :class:`IterationPlan` per iteration.

    Raises:
        InputError: Too few values, a bad speed, k or track.
    """
    speeds = _per_iteration("speed_mps", speed, iterations)
    ks = _per_iteration("amplification", amplification, iterations)
    tracks = _per_iteration("track", track, iterations)
    plans = []
    for i in range(iterations):
        t = tracks[i]
        if t is None:
            t = TrackSpec()
        elif isinstance(t, Mapping):
            t = track_from_mapping(t, f"track[{i}]")
        elif not isinstance(t, TrackSpec):
            raise InputError(f"track[{i}]", t, "a TrackSpec, a mapping or None")
        plans.append(
            IterationPlan(
                speed_mps=positive_float(f"speed_mps[{i}]", speeds[i], "a finite speed > 0 (m/s)"),
                amplification=finite_float(
                    f"amplification[{i}]", ks[i], "a finite k >= 0", minimum=0.0
                ),
                track=t,
            )
        )
    return plans


def track_from_mapping(m: Mapping[str, Any], name: str) -> TrackSpec:
    """A :class:`TrackSpec` from a mapping of its fields (a scenario file's ``track``).

    Args:
        m: Field name -> value (``include`` and ``wavelength_band_m`` as lists allowed).
        name: Input name used in errors (``track``, ``track[2]``).

    Returns:
        The track specification.

    Raises:
        InputError: An unknown field or a bad value.
    """
    allowed = set(TrackSpec.__dataclass_fields__)
    unknown = sorted(set(m) - allowed)
    if unknown:
        raise InputError(
            f"{name}.{unknown[0]}", m[unknown[0]], f"one of the track fields {sorted(allowed)}"
        )
    values = dict(m)
    for listed in ("include", "rail_roughness_csv_units"):
        if listed in values:
            values[listed] = tuple(values[listed])
    for band in ("wavelength_band_m", "rail_roughness_band_m"):
        if band in values:
            values[band] = tuple(float(v) for v in values[band])
    try:
        return TrackSpec(**values)
    except TypeError as exc:
        raise InputError(name, m, f"track fields ({exc})") from exc


def build_track(
    spec: TrackSpec,
    length_m: float,
    iteration: int,
    *,
    speed_mps: float | None = None,
    dt_s: float | None = None,
) -> Any:
    """The track irregularity of one iteration (None for a perfect track without roughness).

    With ``rail_roughness`` the roughness is added on its own grid
    (:func:`polywear_ros.physics.excitation.roughness.track_with_roughness`); the long-wave
    grid is then rounded to a multiple of ``rail_roughness_spacing_m`` (a perfect long-wave
    track, ``kind: none``, is zero on a 0.01 m grid). With ``speed_mps`` and ``dt_s`` the
    roughness bands are limited to 4 integration steps per period (docs/decisions.md D37).

    Args:
        spec: The track specification.
        length_m: Track length needed (m), from x = 0.
        iteration: Iteration number (the random seed is ``iteration_seed(spec.seed, i)``).
        speed_mps: The iteration's speed, m/s (for the roughness band limit).
        dt_s: The integration step, s (for the roughness band limit).

    Returns:
        A :class:`polywear_ros.physics.excitation.TrackIrregularity` or None.

    Raises:
        InputError: A bad roughness source, file or band.
    """
    from polywear_ros.physics.excitation import iteration_seed  # noqa: PLC0415
    from polywear_ros.physics.excitation.roughness import track_with_roughness  # noqa: PLC0415
    from polywear_ros.physics.excitation.samples import harmonic  # noqa: PLC0415
    from polywear_ros.physics.excitation.track import (  # noqa: PLC0415
        track_from_profiles,
        track_irregularity,
    )

    rough = spec.rail_roughness != "none"
    if spec.kind == "none" and not rough:
        return None
    length = positive_float("length_m", length_m) + 1.0

    def grid(spacing: float) -> float:
        if not rough:
            return spacing
        fine = spec.rail_roughness_spacing_m
        return max(1, math.floor(spacing / fine + 1e-9)) * fine

    if spec.kind == "none":
        x = np.arange(math.floor(length / 0.01) + 1) * 0.01
        track = track_from_profiles(x, source="perfect")
    elif spec.kind == "harmonic":
        assert spec.wavelength_m is not None
        spacing = grid(spec.spacing_m or spec.wavelength_m / 32.0)
        h = harmonic(length, spacing, spec.wavelength_m, spec.amplitude_m, spec.phase_rad)
        z = np.asarray(h.value_m)
        track = track_from_profiles(
            h.distance_m,
            vertical_left_m=z,
            vertical_right_m=z,
            source=f"harmonic {spec.wavelength_m:g} m",
        )
    else:
        spacing = grid(spec.spacing_m or spec.wavelength_band_m[0] / 8.0)
        track = track_irregularity(
            spec.spectrum,
            length,
            spacing,
            iteration_seed(spec.seed, iteration),
            spec.wavelength_band_m,
            include=spec.include,
        )
    if not rough:
        return track
    band = spec.rail_roughness_band_m
    out, _ = track_with_roughness(
        track,
        spec.rail_roughness,
        seed=iteration_seed(spec.seed, iteration),
        offset_db=spec.rail_roughness_offset_db,
        csv_path=spec.rail_roughness_csv,
        csv_units=spec.rail_roughness_csv_units,
        wavelength_band_m=(band[0], band[1]),
        spacing_m=spec.rail_roughness_spacing_m,
        contact_semi_length_m=spec.contact_semi_length_m,
        max_speed_mps=speed_mps,
        dt_s=dt_s,
    )
    return out
