"""Four-channel track irregularity (left/right vertical and lateral) on one distance grid.

This is what the track_excitation node publishes (polywear_msgs/TrackIrregularity) and what the
dynamics reads under each wheel. Signs follow docs/conventions.md 3: z > 0 lifts a rail top, y > 0
moves a rail to the left (+y of the track frame).

Combination of the channels (FRA and German spectra, which define the track-centre channels):

* z_left = z_v + c / 2, z_right = z_v - c / 2 with z_v the vertical profile and c the cross-level
  (c = z_left - z_right > 0: the left rail is higher);
* y_left = y_a + g / 2, y_right = y_a - g / 2 with y_a the alignment and g the gauge deviation
  (g = y_left - y_right > 0: the gauge is wider than nominal).

The four channels are drawn independently (as the FRA and ORE definitions treat them), each with
its own seed ``derive_seed(seed, channel)``, so ``track.vertical_m`` equals
``irregularity(spectrum, "vertical", ..., seed=derive_seed(seed, "vertical")).value_m``.

The Chinese trunk-line spectrum defines one spectrum per rail (vertical_left, vertical_right,
alignment_left, alignment_right) plus the cross-level. Its vertical rails are drawn as a coherent
pair whose cross-spectrum is chosen so that all three given spectra hold:
Re S_LR = (S_L + S_R - S_c) / 2 (from S_c = S_L + S_R - 2 Re S_LR), realised per line as
z_R = A_R (rho e^{i phi_L} + sqrt(1 - rho^2) e^{i phi_R}) with rho = Re S_LR / sqrt(S_L S_R)
clipped to [-1, 1] (the published values give 0.5 < rho < 0.97 over 1-50 m, so no clipping
there). The left rail's power is exact, the right rail's and the cross-level's hold in
expectation. The alignment rails are drawn independently (the spectrum gives no gauge, so the
gauge is the difference of the two independent rails).
"""

from __future__ import annotations

from collections.abc import Iterable
from dataclasses import dataclass
from typing import Final

import numpy as np
import numpy.typing as npt

from polywear_ros.core.arrays import readonly_array
from polywear_ros.core.errors import InputError
from polywear_ros.physics.excitation.samples import (
    DEFAULT_WAVELENGTH_BAND_M,
    Seed,
    check_band,
    check_seed,
    derive_seed,
    irregularity,
    line_powers,
    random_phases,
    sample_grid,
    synthesize,
)
from polywear_ros.physics.excitation.spectra import SPECTRA, psd_si

__all__ = [
    "RAILS",
    "TRACK_CHANNELS",
    "TrackIrregularity",
    "track_from_profiles",
    "track_irregularity",
]

FloatArray = npt.NDArray[np.float64]

TRACK_CHANNELS: Final = ("vertical", "cross_level", "alignment", "gauge")
#: The four rail profiles of a :class:`TrackIrregularity` (attribute names, m), in the order the
#: TrackIrregularity message and the streaming track buffer carry them.
RAILS: Final = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
"""Channel names accepted by ``include`` of :func:`track_irregularity`."""


@dataclass(frozen=True, eq=False)
class TrackIrregularity:
    """Rail irregularities of both rails on one uniform distance grid, in m.

    Attributes:
        distance_m: Grid positions start_distance_m + m * spacing_m, read-only.
        vertical_left_m: z of the left rail (> 0 lifts it), read-only.
        vertical_right_m: z of the right rail, read-only.
        lateral_left_m: y of the left rail (> 0 moves it left), read-only.
        lateral_right_m: y of the right rail, read-only.
        spacing_m: Grid spacing in m.
        start_distance_m: Distance of the first point in m.
        spectrum: Source spectrum name, or a free description (e.g. ``"measured"``).
        seed: Base seed, or None for non-random sources.
        wavelength_band_m: (shortest, longest) wavelength in m, or None.
        include: The channels that were generated.
    """

    distance_m: FloatArray
    vertical_left_m: FloatArray
    vertical_right_m: FloatArray
    lateral_left_m: FloatArray
    lateral_right_m: FloatArray
    spacing_m: float
    start_distance_m: float = 0.0
    spectrum: str = ""
    seed: Seed | None = None
    wavelength_band_m: tuple[float, float] | None = None
    include: tuple[str, ...] = TRACK_CHANNELS

    @property
    def vertical_m(self) -> FloatArray:
        """Vertical profile z_v = (z_left + z_right) / 2 in m."""
        return 0.5 * (self.vertical_left_m + self.vertical_right_m)

    @property
    def cross_level_m(self) -> FloatArray:
        """Cross-level c = z_left - z_right in m."""
        return self.vertical_left_m - self.vertical_right_m

    @property
    def alignment_m(self) -> FloatArray:
        """Alignment y_a = (y_left + y_right) / 2 in m."""
        return 0.5 * (self.lateral_left_m + self.lateral_right_m)

    @property
    def gauge_m(self) -> FloatArray:
        """Gauge deviation g = y_left - y_right in m (> 0: wider)."""
        return self.lateral_left_m - self.lateral_right_m

    def at(
        self, distance_m: npt.ArrayLike
    ) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """Linear interpolation of the four channels at arbitrary positions.

        Args:
            distance_m: Positions in m, any shape, within the grid (outside: the end values).

        Returns:
            (vertical_left, vertical_right, lateral_left, lateral_right) in m.
        """
        x = np.asarray(distance_m, dtype=np.float64)
        return (
            np.interp(x, self.distance_m, self.vertical_left_m),
            np.interp(x, self.distance_m, self.vertical_right_m),
            np.interp(x, self.distance_m, self.lateral_left_m),
            np.interp(x, self.distance_m, self.lateral_right_m),
        )


def _check_include(spectrum: str, include: Iterable[str] | None) -> tuple[str, ...]:
    if spectrum not in SPECTRA:
        raise InputError("spectrum", spectrum, f"one of {', '.join(SPECTRA)}")
    china_allowed = ("vertical", "cross_level", "alignment")
    if include is None:
        return china_allowed if spectrum == "china_trunk" else TRACK_CHANNELS
    chosen = tuple(dict.fromkeys(include))
    allowed = china_allowed if spectrum == "china_trunk" else TRACK_CHANNELS
    for name in chosen:
        if name not in allowed:
            why = " (china_trunk defines no gauge spectrum)" if name == "gauge" else ""
            raise InputError("include", name, f"names among {', '.join(allowed)}{why}")
    return chosen


def _china_vertical_pair(
    n: int, dx: float, band: tuple[float, float], seed: Seed, with_cross: bool
) -> tuple[FloatArray, FloatArray]:
    rng_l = np.random.default_rng(derive_seed(seed, "vertical_left"))
    rng_r = np.random.default_rng(derive_seed(seed, "vertical_right"))
    ph_l, ph_r = random_phases(rng_l, n), random_phases(rng_r, n)

    def spec(channel: str) -> tuple[npt.NDArray[np.intp], FloatArray]:
        return line_powers(lambda f: psd_si("china_trunk", channel, f), n, dx, band)

    ks, p_l = spec("vertical_left")
    _, p_r = spec("vertical_right")
    rho = np.zeros_like(p_l)
    if with_cross:
        _, p_c = spec("cross_level")
        rho = np.clip(0.5 * (p_l + p_r - p_c) / np.sqrt(p_l * p_r), -1.0, 1.0)
    e_l, e_r = np.exp(1j * ph_l[ks - 1]), np.exp(1j * ph_r[ks - 1])
    z_l = synthesize(n, ks, np.sqrt(2.0 * p_l) * e_l)
    z_r = synthesize(n, ks, np.sqrt(2.0 * p_r) * (rho * e_l + np.sqrt(1.0 - rho**2) * e_r))
    return z_l, z_r


def track_irregularity(
    spectrum: str,
    length_m: float,
    spacing_m: float,
    seed: Seed,
    wavelength_band_m: tuple[float, float] = DEFAULT_WAVELENGTH_BAND_M,
    *,
    include: Iterable[str] | None = None,
) -> TrackIrregularity:
    """Random four-channel track irregularity from a spectrum (module docstring for the rules).

    Seed 3.3.7 runs "only vertical FRA 5" and "full FRA 5" (vertical, lateral, rolling i.e.
    cross-level, and gauge): ``include=("vertical",)`` and the default give those two cases.

    Args:
        spectrum: One of ``fra1``..``fra6``, ``german_low``, ``german_high``, ``china_trunk``.
        length_m: Length in m, > 0.
        spacing_m: Grid spacing in m, <= half the shortest wavelength.
        seed: Base seed; every channel uses ``derive_seed(seed, <channel>)``. For a new,
            uncorrelated track per iteration pass ``iteration_seed(seed, i)``.
        wavelength_band_m: (shortest, longest) wavelength in m (default 1-50 m).
        include: Channels to generate, among ``vertical``, ``cross_level``, ``alignment``,
            ``gauge`` (default: all the spectrum defines). The others are zero. For china_trunk
            ``vertical`` means both vertical rails, ``cross_level`` their coherence (alone: the
            rails are +-c/2), ``alignment`` both lateral rails; ``gauge`` is not accepted.

    Returns:
        The track irregularity, starting at distance 0.

    Raises:
        InputError: Unknown spectrum or channel name in ``include``, or a bad grid, band or seed.
    """
    chosen = _check_include(spectrum, include)
    check_seed(seed)
    n, x = sample_grid(length_m, spacing_m)
    dx = float(spacing_m)
    band = check_band(wavelength_band_m, dx)
    zero = np.zeros(n)

    def chan(channel: str) -> FloatArray:
        if channel not in chosen:
            return zero
        s = irregularity(spectrum, channel, length_m, spacing_m, derive_seed(seed, channel), band)
        return np.asarray(s.value_m)

    if spectrum == "china_trunk":
        if "vertical" in chosen:
            z_l, z_r = _china_vertical_pair(n, dx, band, seed, "cross_level" in chosen)
        elif "cross_level" in chosen:
            c = chan("cross_level")
            z_l, z_r = 0.5 * c, -0.5 * c
        else:
            z_l, z_r = zero, zero
        if "alignment" in chosen:
            y_l = _rail("alignment_left", length_m, spacing_m, seed, band)
            y_r = _rail("alignment_right", length_m, spacing_m, seed, band)
        else:
            y_l, y_r = zero, zero
    else:
        v, c, a, g = chan("vertical"), chan("cross_level"), chan("alignment"), chan("gauge")
        z_l, z_r = v + 0.5 * c, v - 0.5 * c
        y_l, y_r = a + 0.5 * g, a - 0.5 * g
    return TrackIrregularity(
        distance_m=readonly_array(x),
        vertical_left_m=readonly_array(z_l),
        vertical_right_m=readonly_array(z_r),
        lateral_left_m=readonly_array(y_l),
        lateral_right_m=readonly_array(y_r),
        spacing_m=dx,
        start_distance_m=0.0,
        spectrum=spectrum,
        seed=seed,
        wavelength_band_m=band,
        include=chosen,
    )


def _rail(
    channel: str, length_m: float, spacing_m: float, seed: Seed, band: tuple[float, float]
) -> FloatArray:
    s = irregularity("china_trunk", channel, length_m, spacing_m, derive_seed(seed, channel), band)
    return np.asarray(s.value_m)


def track_from_profiles(
    distance_m: npt.ArrayLike,
    *,
    vertical_left_m: npt.ArrayLike | None = None,
    vertical_right_m: npt.ArrayLike | None = None,
    lateral_left_m: npt.ArrayLike | None = None,
    lateral_right_m: npt.ArrayLike | None = None,
    source: str = "measured",
) -> TrackIrregularity:
    """A TrackIrregularity from given rail profiles on a uniform grid (e.g. a measured CSV).

    Args:
        distance_m: Uniform, increasing grid in m (at least 2 points).
        vertical_left_m: z of the left rail in m, or None for zero.
        vertical_right_m: z of the right rail in m, or None for zero.
        lateral_left_m: y of the left rail in m, or None for zero.
        lateral_right_m: y of the right rail in m, or None for zero.
        source: Description stored in ``spectrum``.

    Returns:
        The track irregularity.

    Raises:
        InputError: A non-uniform or non-increasing grid, or a profile of another length or with
            non-finite values.
    """
    x = np.asarray(distance_m, dtype=np.float64)
    if x.ndim != 1 or x.size < 2 or not np.all(np.isfinite(x)):
        raise InputError(
            "distance_m", f"array of shape {x.shape}", "a finite 1-D grid, >= 2 points"
        )
    d = np.diff(x)
    if not (np.all(d > 0) and np.allclose(d, d[0], rtol=1e-6, atol=0.0)):
        raise InputError("distance_m", "non-uniform grid", "a uniform, increasing grid")
    out = []
    for name, arr in (
        ("vertical_left_m", vertical_left_m),
        ("vertical_right_m", vertical_right_m),
        ("lateral_left_m", lateral_left_m),
        ("lateral_right_m", lateral_right_m),
    ):
        if arr is None:
            out.append(np.zeros(x.size))
            continue
        v = np.asarray(arr, dtype=np.float64)
        if v.shape != x.shape or not np.all(np.isfinite(v)):
            raise InputError(name, f"array of shape {v.shape}", f"finite values, shape {x.shape}")
        out.append(v)
    spacing = float(d[0])
    return TrackIrregularity(
        distance_m=readonly_array(x),
        vertical_left_m=readonly_array(out[0]),
        vertical_right_m=readonly_array(out[1]),
        lateral_left_m=readonly_array(out[2]),
        lateral_right_m=readonly_array(out[3]),
        spacing_m=spacing,
        start_distance_m=float(x[0]),
        spectrum=source,
    )
