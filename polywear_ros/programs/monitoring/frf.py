"""FRF providers of the monitoring pipeline: axle-box acceleration per OOR of a channel's wheel.

A provider (:data:`FrfProvider`) gives, for a channel, the FRF callable
:func:`~polywear_ros.programs.monitoring.estimate.estimate_oor` inverts. Two are built in
(:func:`build_frf_provider` picks one by ``frf_kind``):

- :class:`ModelFrf` (the default, ``frf_kind: model``): the dynamics model's linearized FRF of
  axle-box acceleration per OOR,
  ``frequency_response(model, V_bin, f_grid, "oor", ["axlebox_acceleration"])`` (or
  ``"oor_<wheel>"``, one wheel excited, with ``frf_excitation: per_wheel``). It is computed once
  per speed bin (``frf_speed_bin_mps`` wide; evaluated at the bin centre) on a uniform frequency
  grid (``frf_df_hz`` steps from 0 to just above the highest order's frequency at the bin's top
  speed) and cached; the value of order O at speed V is the grid FRF interpolated linearly (real
  and imaginary parts) at f = V O / (2 pi r) (Eq. 5-4). The frequency dependence (resonances) is
  thus exact to the grid step, while the dependence on speed other than through f (the
  equilibrium creepages) is taken at the bin centre. A wheel id the model does not have is
  mapped to the model wheel on the same side of axle ``((N - 1) mod n_axles) + 1`` (e.g. the
  single wheelset's 1L for 2L), or as given in ``model_wheels`` (``"2L=1L"``).
  :meth:`ModelFrf.for_wheels` gives the coupled FRF matrix ``H[i, j]`` of axle box i per OOR of
  wheel j alone (``"oor_<wheel>"`` excitations) that the pipeline's coupled inversion uses
  (:mod:`polywear_ros.programs.monitoring.pipeline`).
- :class:`AnalyticSdofFrf` (``frf_kind: analytic_sdof``): a test and diagnostic FRF, NOT a
  vehicle model: the acceleration of a mass on a spring-damper whose base follows the radius
  deviation, ``H = -(2 pi f)^2 (1 + 2 i zeta f/f0) / (1 - (f/f0)^2 + 2 i zeta f/f0)``. It lets a
  synthetic bag be built and inverted exactly (tests), or a bag be screened without a model.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import ConfigError
from polywear_ros.core.validation import positive_float
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.programs.monitoring.channels import ChannelSpec, parse_wheel_id
from polywear_ros.programs.monitoring.config import MonitorConfig, resolve_path
from polywear_ros.programs.monitoring.estimate import FrfFunction

__all__ = ["AnalyticSdofFrf", "FrfProvider", "ModelFrf", "build_frf_provider"]

FloatArray = npt.NDArray[np.float64]
ComplexArray = npt.NDArray[np.complex128]

_TWO_PI = 2.0 * math.pi

FrfProvider = Callable[[ChannelSpec], FrfFunction]
"""``provider(channel_spec) -> frf``; ``frf(orders, speed_mps)`` is the complex axle-box
acceleration per radius deviation (m/s^2 per m) of that wheel at each order (the
:data:`~polywear_ros.programs.monitoring.estimate.FrfFunction` of :func:`estimate_oor`)."""


@dataclass(frozen=True)
class AnalyticSdofFrf:
    """Test/diagnostic FRF: a single-degree-of-freedom base-excited oscillator (module docstring).

    Not a vehicle model; never the default.

    Attributes:
        radius_m: Rolling radius (f = V O / (2 pi r)), m.
        f0_hz: Natural frequency, Hz.
        zeta: Damping ratio.
    """

    radius_m: float
    f0_hz: float = 80.0
    zeta: float = 0.2

    def __call__(self, orders: FloatArray, speed_mps: float) -> ComplexArray:
        """H at the orders for the speed (m/s^2 per m)."""
        f = np.asarray(orders, dtype=np.float64) * float(speed_mps) / (_TWO_PI * self.radius_m)
        r = f / self.f0_hz
        t = (1.0 + 2j * self.zeta * r) / (1.0 - r * r + 2j * self.zeta * r)
        return np.asarray(-((_TWO_PI * f) ** 2) * t, dtype=np.complex128)


class ModelFrf:
    """The dynamics model's axle-box acceleration FRF, cached per speed bin (module docstring).

    Args:
        model: A model from :func:`polywear_ros.physics.dynamics.load_model`.
        excitation: ``"oor"`` (every wheel, in phase) or ``"per_wheel"`` (``"oor_<wheel>"``).
        speed_bin_mps: Width of a speed bin, m/s.
        df_hz: Frequency grid step, Hz.
        model_wheels: Overrides ``"wheel=model_wheel"``.

    Raises:
        ConfigError: A bad override or a model wheel the model does not have.
    """

    def __init__(
        self,
        model: DynamicsModel,
        excitation: str = "oor",
        speed_bin_mps: float = 0.5,
        df_hz: float = 0.25,
        model_wheels: Sequence[str] = (),
    ) -> None:
        self.model = model
        self.excitation = excitation
        self.speed_bin_mps = positive_float("frf_speed_bin_mps", speed_bin_mps)
        self.df_hz = positive_float("frf_df_hz", df_hz)
        self.wheel_ids: tuple[str, ...] = tuple(model.wheel_ids)
        self.axle_ends: tuple[str, ...] = tuple(model.axle_end_ids())
        self._override: dict[str, str] = {}
        for item in model_wheels:
            w, sep, mw = str(item).partition("=")
            if not sep or mw.strip() not in self.wheel_ids:
                raise ConfigError(
                    "<monitor parameters>",
                    "model_wheels",
                    item,
                    "entries 'wheel=model_wheel' with a model wheel among "
                    + ", ".join(self.wheel_ids),
                )
            self._override[w.strip()] = mw.strip()
        # (speed bin, excitation) -> (frequency grid, H of every axle end (ends, nf))
        self._cache: dict[tuple[int, str], tuple[FloatArray, ComplexArray]] = {}
        self._variants: dict[tuple[tuple[str, float], ...], ModelFrf] = {}

    def with_parameters(self, **changes: float) -> ModelFrf:
        """This FRF with model parameters changed (``track__kz_npm=1.1e8``), cached.

        The same changes give the same object, so its FRF tables are computed once per speed
        bin however many pipelines use it (the intervals' +1-sigma models, D44); at most 8
        are kept.

        Args:
            **changes: ``DynamicsModel.with_parameters`` keywords.

        Returns:
            The FRF of the changed model (same excitation, bins, grid and wheel map).
        """
        key = tuple(sorted((k, float(v)) for k, v in changes.items()))
        hit = self._variants.get(key)
        if hit is None:
            if len(self._variants) >= 8:
                self._variants.pop(next(iter(self._variants)))
            hit = ModelFrf(
                self.model.with_parameters(**changes),
                self.excitation,
                self.speed_bin_mps,
                self.df_hz,
                tuple(f"{w}={mw}" for w, mw in self._override.items()),
            )
            self._variants[key] = hit
        return hit

    def model_wheel(self, wheel_id: str) -> str:
        """The model wheel whose FRF stands for ``wheel_id`` (module docstring)."""
        if wheel_id in self._override:
            return self._override[wheel_id]
        if wheel_id in self.wheel_ids:
            return wheel_id
        parsed = parse_wheel_id(wheel_id)
        axles = sorted({a[0] for a in map(parse_wheel_id, self.wheel_ids) if a is not None})
        if parsed is not None and axles:
            axle = axles[(parsed[0] - 1) % len(axles)]
            candidate = f"{axle}{parsed[1]}"
            if candidate in self.wheel_ids:
                return candidate
        return self.wheel_ids[0]

    def _table(
        self, speed_mps: float, f_needed_hz: float, excitation: str
    ) -> tuple[FloatArray, ComplexArray]:
        from polywear_ros.physics.dynamics import frequency_response  # noqa: PLC0415 - numba, lazily

        k = math.floor(speed_mps / self.speed_bin_mps)
        entry = self._cache.get((k, excitation))
        if entry is None or entry[0][-1] < f_needed_hz:
            # up to the highest order's frequency at the bin's top speed, 5 % margin
            v_top = (k + 1) * self.speed_bin_mps
            f_top = 1.05 * f_needed_hz * v_top / max(speed_mps, 1e-9)
            grid = np.arange(math.ceil(f_top / self.df_hz) + 1, dtype=np.float64)
            grid *= self.df_hz
            h = frequency_response(
                self.model,
                (k + 0.5) * self.speed_bin_mps,
                grid,
                excitation,
                ["axlebox_acceleration"],
            )["axlebox_acceleration"]
            entry = (grid, np.asarray(h, dtype=np.complex128))
            self._cache[(k, excitation)] = entry
        return entry

    def for_channel(self, spec: ChannelSpec) -> FrfFunction:
        """The FRF function of one channel's wheel (an :data:`FrfProvider`)."""
        mw = self.model_wheel(spec.wheel_id)
        row = self.axle_ends.index(mw) if mw in self.axle_ends else self.wheel_ids.index(mw)
        excitation = "oor" if self.excitation == "oor" else f"oor_{mw}"
        radius = spec.radius_m

        def frf(orders: FloatArray, speed_mps: float) -> ComplexArray:
            o = np.asarray(orders, dtype=np.float64)
            f = o * float(speed_mps) / (_TWO_PI * radius)
            grid, h = self._table(float(speed_mps), float(f.max()), excitation)
            hr = h[row]
            return np.asarray(
                np.interp(f, grid, hr.real) + 1j * np.interp(f, grid, hr.imag), dtype=np.complex128
            )

        return frf

    __call__ = for_channel

    def for_wheels(self, specs: Sequence[ChannelSpec]) -> FrfFunction | None:
        """The coupled FRF of several wheels (an axle, the vehicle; module docstring).

        ``frf(orders, speed) -> (m, k, k)``: element ``[O - 1, i, j]`` is the acceleration of
        the axle box of ``specs[i]``'s model wheel per OOR of ``specs[j]``'s model wheel alone
        (``frequency_response(..., "oor_<wheel>", ["axlebox_acceleration"])``), at the
        frequency V O / (2 pi r) of the first spec's radius (a rigid axle: one rolling angle).

        Args:
            specs: The channels of the wheels.

        Returns:
            The FRF, or None when two specs stand for the same model wheel or a model wheel
            has no axle box.
        """
        mws = [self.model_wheel(s.wheel_id) for s in specs]
        if len(set(mws)) != len(mws) or any(mw not in self.axle_ends for mw in mws):
            return None
        rows = [self.axle_ends.index(mw) for mw in mws]
        excitations = [f"oor_{mw}" for mw in mws]
        radius = specs[0].radius_m

        def frf(orders: FloatArray, speed_mps: float) -> ComplexArray:
            o = np.asarray(orders, dtype=np.float64)
            f = o * float(speed_mps) / (_TWO_PI * radius)
            out = np.empty((o.size, len(rows), len(rows)), dtype=np.complex128)
            for j, exc in enumerate(excitations):
                grid, h = self._table(float(speed_mps), float(f.max()), exc)
                # np.interp of every row at once (the grid is uniform from 0 and covers f)
                pos = np.clip(f / (grid[1] - grid[0]), 0.0, grid.size - 1.0)
                lo = np.minimum(pos.astype(np.int64), grid.size - 2)
                w = pos - lo
                hr = h[rows]  # (k, nf)
                out[:, :, j] = (hr[:, lo] * (1.0 - w) + hr[:, lo + 1] * w).T
            return out

        return frf


def build_frf_provider(config: MonitorConfig, base_dir: str | Path | None = None) -> FrfProvider:
    """The FRF provider the config names (``frf_kind``).

    Args:
        config: The pipeline config.
        base_dir: Folder a relative ``model_config`` is also looked up in.

    Returns:
        ``provider(channel_spec) -> frf(orders, speed_mps)``.

    Raises:
        ConfigError: An unknown kind or a bad model config.
    """
    if config.frf_kind == "analytic_sdof":
        f0, zeta = float(config.frf_f0_hz), float(config.frf_zeta)
        return lambda spec: AnalyticSdofFrf(spec.radius_m, f0, zeta)
    if config.frf_kind == "model":
        from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba, lazily

        model = load_model(resolve_path(config.model_config, base_dir))
        return ModelFrf(
            model,
            config.frf_excitation,
            config.frf_speed_bin_mps,
            config.frf_df_hz,
            config.model_wheels,
        ).for_channel
    raise ConfigError(
        "<monitor parameters>", "frf_kind", config.frf_kind, "'model' or 'analytic_sdof'"
    )
