"""FRF calibration from the measured axle-box acceleration (issue 12 item 2, docs D39/D40).

Output-only identification: the track-induced part of the axle-box response is the rail
roughness filtered by the vehicle-track FRF, so the measured power spectral density (PSD) of
each axle-box channel is fitted by the model's prediction

    S_i(f; theta) = g S_r(f / V) / V |C(f / V)|^2 sum_rho |sum_a H_{i,a rho} e^(-i 2 pi f x_a/V)|^2

- H_{i, a rho}: axle box i's vertical acceleration per radius deviation of wheel (a, rho)
  alone (``frequency_response(model, V, f, "oor_<aρ>", ["axlebox_acceleration"])``; a radius
  deviation and a rail height under that wheel enter the contact alike, and the sum with the
  axles' delays x_a / V is exactly the model's ``rail_vertical`` FRF for one rail);
- the two rails independent (as generated, D37), every axle on the same rail;
- S_r: the roughness wavenumber PSD of a one-third octave spectrum (flat in wavenumber within
  each band, the band's mean square; the ISO 3095 limit by default), C the contact filter
  2 J1(ka)/(ka) (D37), g = 10^(L_off / 10) the unknown roughness level over that spectrum;
- theta: the identified model parameters (log of their ratio to the nominal values) and L_off.

The fit minimises sum over channels and frequencies of ((10 log10 S_meas - 10 log10 S_i) /
sigma)^2 (scipy.optimize.least_squares), sigma = 4.34 / sqrt(K) dB the standard deviation of a
Welch estimate's level from K averaged segments (chi-square with 2K degrees of freedom); bins
where a periodic line (an OOR order, the sleeper passing) stands more than ``line_mask_db`` over
the running median are left out, so a polygonal wheel does not bias the fit. The covariance is
s^2 (J^T J)^-1 with s^2 the reduced chi-square (the model's misfit widens the interval, not only
the Welch variance). The level spectrum is thus fitted on its shape: the offset absorbs the
unknown roughness level. Method: a parametric-spectrum (Whittle-type) output-only model
updating; the use of axle-box acceleration to assess track stiffness follows Hoelzl et al.,
"Vold-Kalman filter order tracking of axle box accelerations for railway stiffness assessment"
(arXiv 2209.12899, J. Sound Vib.; only the abstract and introduction were read). D39.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt

from polywear_ros.core.errors import InputError
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.physics.excitation.roughness import RoughnessSpectrum, contact_filter_transfer
from polywear_ros.physics.oor.spectrum import third_octave_band_edges_per_m

__all__ = [
    "CALIBRATED_PARAMETERS",
    "CalibrationRequest",
    "CalibrationResult",
    "IdentifiedParameter",
    "OnlineCalibration",
    "axlebox_oor_frfs",
    "calibrate_frf",
    "calibrated_model",
    "measured_psd",
    "plot_calibration",
    "predicted_psd",
    "widened_covariance",
    "write_calibrated_model",
]

FloatArray = npt.NDArray[np.float64]
BoolArray = npt.NDArray[np.bool_]

#: Parameters identified by default (the sensitivity study, D39).
CALIBRATED_PARAMETERS: tuple[str, ...] = ("track.kz_npm", "track.cz_nspm")
_DB = 10.0 / math.log(10.0)


@dataclass(frozen=True)
class IdentifiedParameter:
    """One identified value with its 1-sigma.

    Attributes:
        name: Dotted key of the model file (``track.kz_npm``), or ``roughness_offset_db``.
        value: Identified value (SI unit of the name).
        std: 1-sigma of the value (same unit).
        nominal: The value of the model the fit started from.
    """

    name: str
    value: float
    std: float
    nominal: float


@dataclass(frozen=True)
class CalibrationResult:
    """Result of :func:`calibrate_frf`.

    Attributes:
        parameters: Identified model parameters (in the order fitted).
        roughness_offset: Roughness level over the assumed spectrum, dB (value, 1-sigma).
        covariance: Covariance of (log of each parameter's ratio..., offset in dB).
        speed_mps: Speed the PSD was taken at, m/s.
        band_hz: Fitted band (lowest, highest), Hz.
        channels: The wheel ids of the channels fitted.
        n_segments: Welch segments averaged.
        rms_misfit_db: RMS level misfit over the fitted bins, before and after (dB).
        frequencies_hz: The PSD's frequencies.
        psd_measured: Measured PSD, (m/s^2)^2/Hz, shape (channels, nf).
        psd_before: Nominal model's prediction (best offset), same shape.
        psd_after: Calibrated prediction, same shape.
        fitted: Bins used, same shape.
        seconds: Wall time of the fit, s.
        cpu_seconds: CPU time of the fit on its own thread (``time.thread_time``), s.
    """

    parameters: tuple[IdentifiedParameter, ...]
    roughness_offset: IdentifiedParameter
    covariance: FloatArray
    speed_mps: float
    band_hz: tuple[float, float]
    channels: tuple[str, ...]
    n_segments: int
    rms_misfit_db: tuple[float, float]
    frequencies_hz: FloatArray = field(repr=False)
    psd_measured: FloatArray = field(repr=False)
    psd_before: FloatArray = field(repr=False)
    psd_after: FloatArray = field(repr=False)
    fitted: BoolArray = field(repr=False)
    seconds: float = 0.0
    cpu_seconds: float = 0.0

    def value(self, name: str) -> float:
        """The identified value of a parameter (its dotted key)."""
        for p in self.parameters:
            if p.name == name:
                return p.value
        raise InputError("name", name, "one of " + ", ".join(p.name for p in self.parameters))

    @property
    def model_id(self) -> str:
        """A short text of the identified values (stored with the estimates)."""
        return "calibrated " + " ".join(
            f"{p.name}={p.value:.4g}+-{p.std:.2g}" for p in self.parameters
        )

    def summary(self) -> dict[str, Any]:
        """JSON-able record of the values, intervals and evidence."""
        wide, factor = widened_covariance(self)
        return {
            "parameters": {
                p.name: {"value": p.value, "std": p.std, "nominal": p.nominal}
                for p in self.parameters
            },
            "roughness_offset_db": {
                "value": self.roughness_offset.value,
                "std": self.roughness_offset.std,
            },
            "covariance_log_params_and_offset_db": self.covariance.tolist(),
            "covariance_widened_log_params_and_offset_db": wide.tolist(),
            "covariance_widening_factor": factor,
            "speed_mps": self.speed_mps,
            "band_hz": list(self.band_hz),
            "channels": list(self.channels),
            "welch_segments": self.n_segments,
            "rms_misfit_db_before_after": list(self.rms_misfit_db),
            "fitted_bins": int(self.fitted.sum()),
            "seconds": self.seconds,
            "cpu_seconds": self.cpu_seconds,
        }


def measured_psd(
    data: npt.ArrayLike, sample_rate_hz: float, *, segment_s: float = 0.5
) -> tuple[FloatArray, FloatArray, int]:
    """One-sided Welch PSD of each channel (Hann, 50 % overlap, linear detrend).

    Args:
        data: Acceleration, m/s^2, shape (channels, samples).
        sample_rate_hz: Sampling rate, Hz.
        segment_s: Segment length, s (resolution 1 / segment_s).

    Returns:
        (frequencies Hz, PSD (m/s^2)^2/Hz of shape (channels, nf), number of segments).

    Raises:
        InputError: Not 2-D, non-finite, or shorter than two segments.
    """
    from scipy.signal import welch  # noqa: PLC0415

    x = np.asarray(data, dtype=np.float64)
    nper = round(segment_s * sample_rate_hz)
    if x.ndim != 2 or not np.all(np.isfinite(x)):
        raise InputError("data", x.shape, "finite samples of shape (channels, samples)")
    if nper < 16 or x.shape[1] < 2 * nper:
        raise InputError(
            "data",
            f"{x.shape[1] / sample_rate_hz:.3g} s",
            f"at least two segments of {segment_s} s (2 x {nper} samples)",
        )
    f, p = welch(x, fs=sample_rate_hz, nperseg=nper, noverlap=nper // 2, detrend="linear")
    n_seg = 1 + (x.shape[1] - nper) // (nper // 2)
    return np.asarray(f), np.asarray(p), int(n_seg)


def _roughness_psd_per_hz(spectrum: RoughnessSpectrum, f: FloatArray, speed: float) -> FloatArray:
    """S_r(f / V) / V, m^2/Hz (zero outside the spectrum's bands)."""
    lo, hi = third_octave_band_edges_per_m(np.asarray(spectrum.band_index))
    density = spectrum.band_power_m2 / (hi - lo)  # m^2 per (1/m)
    kappa = f / speed
    out = np.zeros_like(f)
    for d, a, b in zip(density, lo, hi, strict=True):
        out[(kappa >= a) & (kappa < b)] = d
    return out / speed


def axlebox_oor_frfs(
    model: DynamicsModel, speed_mps: float, frequencies_hz: FloatArray, wheel_ids: Sequence[str]
) -> npt.NDArray[np.complex128]:
    """Axle-box vertical acceleration per radius deviation of each wheel, all wheels at once.

    The same FRFs as ``frequency_response(model, V, f, "oor_<w>", ["axlebox_acceleration"])``
    for every wheel w, from one static equilibrium, one linearization and one eigen-
    decomposition of A (``H = C_box V diag(1 / (i 2 pi f - lambda)) V^-1 B_oor + D``) instead
    of one decomposition per wheel, and only the axle-box rows of C. The modal result is
    checked against direct solves at three frequencies (as
    :func:`polywear_ros.physics.dynamics.linearize.frf` does) and replaced by the solves at
    every frequency if they differ by more than 1e-9 of the largest value. The linearization is
    not taken from the dynamics package's memo (each fit evaluation has new parameters, and
    the online fit runs in a worker thread beside the pipeline's own FRF calls).

    Args:
        model: The dynamics model.
        speed_mps: Speed, m/s.
        frequencies_hz: Frequencies, Hz, shape (nf,).
        wheel_ids: The axle boxes (model wheel ids) of the rows.

    Returns:
        Complex array (len(wheel_ids), len(model.wheel_ids), nf), m/s^2 per m: row = axle box,
        column = the wheel whose radius deviation excites it (model.wheel_ids order).
    """
    from polywear_ros.physics.dynamics import linearize, static_equilibrium  # noqa: PLC0415
    from polywear_ros.physics.dynamics.wheel_rail import (  # noqa: PLC0415
        BOX_ACC_Z,
        BOX_DIAG,
        WHEEL_DIAG,
    )

    f = np.asarray(frequencies_hz, dtype=np.float64)
    p = model.linearization_vector(model.parameter_vector(float(speed_mps), 0.0, None))
    system = linearize(model, p, static_equilibrium(model, p))
    ends = model.axle_end_ids()
    n_w = len(model.wheel_ids)
    diag = [n_w * WHEEL_DIAG + ends.index(w) * BOX_DIAG + BOX_ACC_Z for w in wheel_ids]
    cols = [system.input_names.index(f"oor_{w}") for w in model.wheel_ids]
    a, b = system.a, system.b[:, cols]
    c, d = system.c[diag], system.d[np.ix_(diag, cols)]
    s = 2j * np.pi * f
    check = np.unique(np.array([0, f.size // 2, f.size - 1]))

    def direct(idx: npt.NDArray[np.int64]) -> npt.NDArray[np.complex128]:
        eye = np.eye(a.shape[0])
        x = np.stack([np.linalg.solve(s[i] * eye - a, b) for i in idx], axis=-1)  # (n, w, k)
        return np.asarray(np.einsum("bn,nwk->bwk", c, x) + d[:, :, None])

    try:
        lam, vec = np.linalg.eig(a)
        modal_b = np.linalg.solve(vec, b)  # (n, w)
        cv = c @ vec  # (boxes, n)
        out = np.einsum("bn,nw,nk->bwk", cv, modal_b, 1.0 / (s[None, :] - lam[:, None]))
        out = out + d[:, :, None]
        ref = direct(check)
        scale = float(np.max(np.abs(ref))) or 1.0
        if np.all(np.isfinite(out)) and np.max(np.abs(out[:, :, check] - ref)) <= 1e-9 * scale:
            return np.asarray(out, dtype=np.complex128)
    except np.linalg.LinAlgError:
        pass
    return direct(np.arange(f.size))


def predicted_psd(
    model: DynamicsModel,
    speed_mps: float,
    frequencies_hz: FloatArray,
    wheel_ids: Sequence[str],
    spectrum: RoughnessSpectrum,
    *,
    contact_semi_length_m: float = 0.0086,
    offset_db: float = 0.0,
) -> FloatArray:
    """Model axle-box PSD under independent rough rails (module docstring), (m/s^2)^2/Hz.

    Args:
        model: The dynamics model.
        speed_mps: Speed, m/s.
        frequencies_hz: Frequencies, Hz (> 0).
        wheel_ids: The boxes (model wheel ids) to predict.
        spectrum: The roughness spectrum.
        contact_semi_length_m: Contact patch semi-length a of the filter, m.
        offset_db: Level over the spectrum, dB.

    Returns:
        PSD of shape (len(wheel_ids), nf).
    """
    f = np.asarray(frequencies_hz, dtype=np.float64)
    power = _rail_power(model, speed_mps, f, wheel_ids)
    return np.asarray(
        power * _excitation_psd(spectrum, f, speed_mps, contact_semi_length_m, offset_db)[None, :],
        dtype=np.float64,
    )


def _rail_power(
    model: DynamicsModel, speed_mps: float, f: FloatArray, wheel_ids: Sequence[str]
) -> FloatArray:
    """Sum over the rails of |sum over the axles H_{i,(a,rail)} e^(-i 2 pi f x_a / V)|^2."""
    delay = {f"{i + 1}": x / speed_mps for i, (_, _, x) in enumerate(model.rail_inputs())}
    h = axlebox_oor_frfs(model, speed_mps, f, wheel_ids)
    rails: dict[str, npt.NDArray[np.complex128]] = {}
    for j, w in enumerate(model.wheel_ids):
        hw = h[:, j] * np.exp(-2j * math.pi * f * delay.get(w[:-1], 0.0))
        side = w[-1]
        rails[side] = rails[side] + hw if side in rails else hw
    return np.asarray(sum(np.abs(v) ** 2 for v in rails.values()), dtype=np.float64)


def _excitation_psd(
    spectrum: RoughnessSpectrum,
    f: FloatArray,
    speed_mps: float,
    contact_semi_length_m: float,
    offset_db: float = 0.0,
) -> FloatArray:
    """Roughness PSD per Hz times the contact filter squared (independent of the model)."""
    wavelength = speed_mps / np.maximum(f, 1e-9)
    filt = contact_filter_transfer(wavelength, contact_semi_length_m) ** 2
    s_r = _roughness_psd_per_hz(spectrum, f, speed_mps) * 10.0 ** (offset_db / 10.0)
    return np.asarray(s_r * filt, dtype=np.float64)


def _line_keep(psd: FloatArray, f: FloatArray, width_hz: float, threshold_db: float) -> BoolArray:
    """Bins not on a periodic line: level <= running median (width_hz) + threshold."""
    from scipy.ndimage import median_filter  # noqa: PLC0415

    df = float(f[1] - f[0])
    size = max(3, round(width_hz / df) | 1)
    level = 10.0 * np.log10(np.maximum(psd, 1e-300))
    med = median_filter(level, size=(1, size), mode="nearest")
    keep = level <= med + threshold_db
    # a line's neighbours carry its Hann leakage
    bad = ~keep
    bad[:, 1:] |= ~keep[:, :-1]
    bad[:, :-1] |= ~keep[:, 1:]
    return np.asarray(~bad)


def calibrate_frf(
    data: npt.ArrayLike,
    sample_rate_hz: float,
    speed_mps: float,
    wheel_ids: Sequence[str],
    model: DynamicsModel,
    *,
    spectrum: RoughnessSpectrum,
    parameters: Sequence[str] = CALIBRATED_PARAMETERS,
    band_hz: tuple[float, float] | None = None,
    highest_hz: float = 300.0,
    segment_s: float = 0.5,
    line_mask_db: float = 3.0,
    line_mask_width_hz: float = 12.0,
    contact_semi_length_m: float = 0.0086,
) -> CalibrationResult:
    """Identify model parameters and the roughness level from axle-box PSDs (module docstring).

    Args:
        data: Axle-box vertical acceleration, m/s^2, shape (channels, samples), constant speed.
        sample_rate_hz: Sampling rate, Hz.
        speed_mps: The (mean) speed, m/s.
        wheel_ids: The model wheel of each channel (``1L`` ...).
        model: The nominal model (start of the fit).
        spectrum: Assumed roughness spectrum shape (e.g. ``iso3095_spectrum(0)``); its level
            is identified.
        parameters: Dotted keys to identify (positive values).
        band_hz: Fitted band; default from the spectrum's longest band edge at V (x 1.05)
            to ``highest_hz``.
        highest_hz: Top of the default band, Hz.
        segment_s: Welch segment, s.
        line_mask_db: Bins this far over the running median are left out, dB.
        line_mask_width_hz: Width of the running median, Hz.
        contact_semi_length_m: Contact patch semi-length, m.

    Returns:
        The identified values with their 1-sigma, and the evidence.

    Raises:
        InputError: Bad speed, wheel ids, parameters, band, or too short data.
    """
    from scipy.optimize import least_squares  # noqa: PLC0415

    t0, c0 = time.perf_counter(), time.thread_time()
    if not (math.isfinite(speed_mps) and speed_mps > 0.5):
        raise InputError("speed_mps", speed_mps, "a speed > 0.5 m/s")
    ends = model.axle_end_ids()
    for w in wheel_ids:
        if w not in ends:
            raise InputError("wheel_ids", w, "model wheels among " + ", ".join(ends))
    items = model.rebuild_items()
    nominal = []
    for key in parameters:
        if key not in items or not float(items[key]) > 0.0:
            raise InputError("parameters", key, "dotted keys of positive model parameters")
        nominal.append(float(items[key]))
    f, psd, n_seg = measured_psd(data, sample_rate_hz, segment_s=segment_s)
    if psd.shape[0] != len(wheel_ids):
        raise InputError("wheel_ids", list(wheel_ids), f"one per channel ({psd.shape[0]})")
    if band_hz is None:
        lo_k, _ = third_octave_band_edges_per_m(np.asarray(spectrum.band_index[:1]))
        band_hz = (1.05 * float(lo_k[0]) * speed_mps, float(highest_hz))
    if not (0.0 < band_hz[0] < band_hz[1] <= sample_rate_hz / 2):
        raise InputError("band_hz", band_hz, f"0 < low < high <= {sample_rate_hz / 2:g} Hz")
    in_band = (f >= band_hz[0]) & (f <= band_hz[1])
    if np.count_nonzero(in_band) < 4 * (len(parameters) + 1):
        raise InputError("band_hz", band_hz, "a band with enough PSD bins for the fit")
    keep = _line_keep(psd, f, line_mask_width_hz, line_mask_db) & in_band[None, :]
    fb = f[in_band]
    keep_b = keep[:, in_band]
    meas_db = 10.0 * np.log10(np.maximum(psd[:, in_band], 1e-300))
    sigma_db = _DB / math.sqrt(n_seg)

    def model_at(x: FloatArray) -> DynamicsModel:
        changes = {
            k.replace(".", "__"): v0 * math.exp(float(xi))
            for k, v0, xi in zip(parameters, nominal, x, strict=True)
        }
        return model.with_parameters(**changes) if changes else model

    # what does not depend on the fitted parameters is computed once: the roughness PSD and
    # contact filter; the model's shape is kept per parameter point (the Jacobian's base point
    # is the residual's last point; the offset enters linearly, its column is -1 / sigma)
    excitation = _excitation_psd(spectrum, fb, speed_mps, contact_semi_length_m)
    shapes: dict[bytes, FloatArray] = {}

    def shape_db(xp: FloatArray) -> FloatArray:
        key = np.asarray(xp, dtype=np.float64).tobytes()
        hit = shapes.get(key)
        if hit is None:
            power = _rail_power(model_at(xp), speed_mps, fb, wheel_ids)
            hit = 10.0 * np.log10(np.maximum(power * excitation[None, :], 1e-300))
            if len(shapes) > 8:
                shapes.clear()
            shapes[key] = hit
        return hit

    def residual(x: FloatArray) -> FloatArray:
        d = meas_db - shape_db(x[:-1]) - x[-1]
        return np.asarray(d[keep_b] / sigma_db)

    lower = np.r_[np.full(len(parameters), math.log(0.3)), -60.0]
    upper = np.r_[np.full(len(parameters), math.log(3.0)), 60.0]

    def jacobian(x: FloatArray) -> FloatArray:
        # forward differences in the parameters with scipy's "2-point" step for diff_step 1e-3
        # (h = 1e-3 sign(x) max(1, |x|), reversed at an upper bound), the offset exactly
        base_r = residual(x)
        jac = np.empty((base_r.size, x.size))
        for i in range(x.size - 1):
            h = 1e-3 * (1.0 if x[i] >= 0 else -1.0) * max(1.0, abs(float(x[i])))
            if x[i] + h > upper[i]:
                h = -h
            xh = x.copy()
            xh[i] += h
            jac[:, i] = (residual(xh) - base_r) / (xh[i] - x[i])
        jac[:, -1] = -1.0 / sigma_db
        return jac

    base = shape_db(np.zeros(len(parameters)))
    off0 = float(np.mean((meas_db - base)[keep_b]))
    x0 = np.zeros(len(parameters) + 1)
    x0[-1] = off0
    sol = least_squares(
        residual,
        x0,
        jac=jacobian,
        bounds=(lower, upper),
        x_scale=np.r_[np.full(len(parameters), 0.1), 1.0],
    )
    n_res = sol.fun.size
    dof = max(n_res - sol.x.size, 1)
    s2 = float(sol.fun @ sol.fun) / dof
    jtj = sol.jac.T @ sol.jac
    try:
        cov = np.linalg.inv(jtj) * s2
    except np.linalg.LinAlgError:
        cov = np.full((sol.x.size, sol.x.size), np.nan)
    ident = tuple(
        IdentifiedParameter(
            k, v0 * math.exp(sol.x[i]), v0 * math.exp(sol.x[i]) * math.sqrt(max(cov[i, i], 0.0)), v0
        )
        for i, (k, v0) in enumerate(zip(parameters, nominal, strict=True))
    )
    offset = IdentifiedParameter(
        "roughness_offset_db", float(sol.x[-1]), math.sqrt(max(cov[-1, -1], 0.0)), 0.0
    )
    after_db = shape_db(sol.x[:-1]) + sol.x[-1]
    before_db = base + off0

    def full(level_db: FloatArray) -> FloatArray:
        out = np.full(psd.shape, np.nan)
        out[:, in_band] = 10.0 ** (level_db / 10.0)
        return out

    rms_before = float(np.sqrt(np.mean(((meas_db - before_db)[keep_b]) ** 2)))
    rms_after = float(np.sqrt(np.mean(((meas_db - after_db)[keep_b]) ** 2)))
    return CalibrationResult(
        parameters=ident,
        roughness_offset=offset,
        covariance=np.asarray(cov),
        speed_mps=float(speed_mps),
        band_hz=(float(band_hz[0]), float(band_hz[1])),
        channels=tuple(wheel_ids),
        n_segments=n_seg,
        rms_misfit_db=(rms_before, rms_after),
        frequencies_hz=f,
        psd_measured=psd,
        psd_before=full(before_db),
        psd_after=full(after_db),
        fitted=keep,
        seconds=time.perf_counter() - t0,
        cpu_seconds=time.thread_time() - c0,
    )


def _lag_correlations(r: FloatArray, ok: BoolArray, max_lag: int) -> FloatArray:
    """rho(k), k = 1..max_lag, of the residual rows along frequency over pairs both fitted."""
    out = np.zeros(max_lag)
    dev = np.where(ok, r - np.sum(np.where(ok, r, 0.0)) / max(int(ok.sum()), 1), 0.0)
    var = float(np.sum(dev**2)) / max(int(ok.sum()), 1)
    if var <= 0.0:
        return out
    for k in range(1, max_lag + 1):
        both = ok[:, k:] & ok[:, :-k]
        cnt = int(both.sum())
        if cnt < 10:
            break
        out[k - 1] = float(np.sum((dev[:, k:] * dev[:, :-k])[both])) / cnt / var
    return out


def widened_covariance(result: CalibrationResult) -> tuple[FloatArray, float]:
    """The fit's covariance times the design effect of its correlated residuals (D44).

    ``s^2 (J^T J)^-1`` treats the fitted bins as independent. They are not: Hann segments
    with 50 % overlap correlate neighbouring bins, and the misfit is mostly systematic (what
    the linear model lacks: the primary suspension's spread, the nonlinear contact, sleeper
    passing), smooth in frequency and alike in the channels of one rail. For residuals
    correlated along frequency (rho_f(k)) and between channels (a mean correlation rho_c),
    separable, the variance of a weighted mean of N residuals grows by the design effect
    ``tau_f (1 + (n_ch - 1) rho_c)``, with ``tau_f = 1 + 2 sum_k rho_f(k)`` the integrated
    autocorrelation (summed while rho_f(k) > 0: Geyer's initial positive sequence) and the
    channel term Kish's design effect of clustered samples; the parameters' variances, whose
    Jacobian columns are smooth in frequency, grow by about the same (N / N_eff). The
    residuals are those of :attr:`CalibrationResult.psd_after` on the fitted bins.

    Args:
        result: A calibration.

    Returns:
        (the widened covariance, the factor applied to the variances, >= 1).
    """
    in_band = np.isfinite(result.psd_after[0])
    meas = 10.0 * np.log10(np.maximum(result.psd_measured[:, in_band], 1e-300))
    fit = 10.0 * np.log10(np.maximum(result.psd_after[:, in_band], 1e-300))
    ok = np.asarray(result.fitted[:, in_band], dtype=bool)
    r = meas - fit
    if ok.sum() < 20:
        return np.asarray(result.covariance), 1.0
    rho = _lag_correlations(r, ok, min(200, r.shape[1] // 2))
    positive = np.flatnonzero(rho <= 0.0)
    stop = int(positive[0]) if positive.size else rho.size
    tau_f = 1.0 + 2.0 * float(np.sum(rho[:stop]))
    n_ch = r.shape[0]
    rho_c = 0.0
    if n_ch > 1:
        dev = np.where(ok, r - np.nanmean(np.where(ok, r, np.nan), axis=1, keepdims=True), 0.0)
        pairs = []
        for i in range(n_ch):
            for j in range(i + 1, n_ch):
                both = ok[i] & ok[j]
                if both.sum() >= 10:
                    a, b = dev[i, both], dev[j, both]
                    den = math.sqrt(float(a @ a) * float(b @ b))
                    if den > 0.0:
                        pairs.append(float(a @ b) / den)
        rho_c = max(0.0, float(np.mean(pairs))) if pairs else 0.0
    factor = max(1.0, tau_f * (1.0 + (n_ch - 1) * rho_c))
    return np.asarray(result.covariance) * factor, factor


def calibrated_model(model: DynamicsModel, result: CalibrationResult) -> DynamicsModel:
    """The model with the identified values."""
    return model.with_parameters(**{p.name.replace(".", "__"): p.value for p in result.parameters})


def write_calibrated_model(
    path: str | Path,
    base_document: Mapping[str, Any],
    result: CalibrationResult,
    *,
    source: str = "",
) -> Path:
    """Write a calibrated model file (the format of config/locomotive.yaml) and its evidence.

    The document is ``base_document`` (the loaded YAML of the nominal model) with the identified
    values set; a comment header lists them with their 1-sigma, the roughness level, the band and
    the misfit; ``<path>.calibration.json`` holds :meth:`CalibrationResult.summary`.

    Args:
        path: YAML to write.
        base_document: The nominal model file's content (``/**: ros__parameters: dynamics``).
        result: The calibration.
        source: The nominal model's path (named in the header).

    Returns:
        The path written.

    Raises:
        InputError: The document has no ``dynamics`` section with the parameters.
    """
    import copy  # noqa: PLC0415
    import json  # noqa: PLC0415

    import yaml  # noqa: PLC0415

    doc = copy.deepcopy(dict(base_document))
    try:
        section = next(iter(doc.values()))["ros__parameters"]["dynamics"]
    except (StopIteration, KeyError, TypeError) as exc:
        raise InputError(
            "model", source, "a parameter file /**: ros__parameters: dynamics"
        ) from exc
    for p in result.parameters:
        group, key = p.name.split(".", 1)
        if group not in section or key not in section[group]:
            raise InputError("model", source, f"a dynamics section with {p.name}")
        section[group][key] = float(p.value)
    r = result
    lines = [
        f"# Calibrated model: {source or 'nominal model'} with values identified from measured",
        "# axle-box acceleration (polywear calibrate, docs/decisions.md D39/D40).",
        (
            f"# Speed {r.speed_mps * 3.6:.1f} km/h, band {r.band_hz[0]:.1f}-{r.band_hz[1]:.1f} "
            f"Hz, {r.n_segments} Welch segments, channels {' '.join(r.channels)}."
        ),
    ]
    lines.extend(
        f"# {p.name}: {p.value:.5g} +- {p.std:.3g} (1-sigma; nominal {p.nominal:.5g})"
        for p in r.parameters
    )
    lines.append(
        f"# rail roughness over the assumed spectrum: {r.roughness_offset.value:+.2f} +- "
        f"{r.roughness_offset.std:.2f} dB"
    )
    lines.append(
        f"# RMS level misfit {r.rms_misfit_db[0]:.2f} dB before, {r.rms_misfit_db[1]:.2f} dB after"
    )
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(lines) + "\n" + yaml.safe_dump(doc, sort_keys=False), encoding="utf-8")
    side = {"model": str(source), "calibrated_model": str(out), **result.summary()}
    Path(f"{out}.calibration.json").write_text(json.dumps(side, indent=1) + "\n", encoding="utf-8")
    return out


def plot_calibration(result: CalibrationResult, path: str | Path) -> Path:
    """Fit figure: measured PSD and the model before/after, per channel (PNG).

    Args:
        result: From :func:`calibrate_frf`.
        path: PNG to write.

    Returns:
        The path.
    """
    import matplotlib  # noqa: PLC0415 - optional, only for figures

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt  # noqa: PLC0415

    n = len(result.channels)
    ncol = min(n, 4)
    nrow = math.ceil(n / ncol)
    fig, axes = plt.subplots(nrow, ncol, figsize=(3.6 * ncol, 2.8 * nrow), squeeze=False)
    f = result.frequencies_hz
    band = (f >= result.band_hz[0] / 1.5) & (f <= result.band_hz[1] * 1.2)
    for i, wheel in enumerate(result.channels):
        ax = axes.flat[i]
        ax.semilogy(f[band], result.psd_measured[i, band], color="0.5", lw=0.8, label="measured")
        masked = np.where(result.fitted[i], result.psd_measured[i], np.nan)
        ax.semilogy(f[band], masked[band], color="k", lw=0.8, label="fitted bins")
        ax.semilogy(f[band], result.psd_before[i, band], "C0--", lw=1.0, label="nominal model")
        ax.semilogy(f[band], result.psd_after[i, band], "C3-", lw=1.0, label="calibrated")
        ax.set_title(f"axle box {wheel}", fontsize=9)
        ax.set_xlabel("frequency, Hz")
        ax.set_ylabel("PSD, (m/s^2)^2/Hz")
        ax.grid(alpha=0.3)
    axes.flat[0].legend(fontsize=6)
    for extra in list(axes.flat)[n:]:
        extra.set_visible(False)
    vals = ", ".join(
        f"{p.name} {p.value:.3g} +- {p.std:.2g} ({p.value / p.nominal - 1:+.0%})"
        for p in result.parameters
    )
    fig.suptitle(
        f"FRF calibration at {result.speed_mps * 3.6:.1f} km/h: {vals}; roughness "
        f"{result.roughness_offset.value:+.1f} dB; misfit {result.rms_misfit_db[0]:.2f} -> "
        f"{result.rms_misfit_db[1]:.2f} dB",
        fontsize=8,
    )
    fig.tight_layout()
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


@dataclass(frozen=True)
class CalibrationRequest:
    """The data of one online fit: a snapshot of the buffer (the worker's input).

    Attributes:
        number: The fit's number (1: the first of the run).
        block: The :attr:`OnlineCalibration.blocks` count of the block that made it due.
        data: Axle-box rows, m/s^2, shape (len(wheel_ids), n) (a copy of the buffer).
        sample_rate_hz: Hz.
        speed_mps: Mean speed of the buffered blocks, m/s.
        wheel_ids: Model wheel of each row.
    """

    number: int
    block: int
    data: FloatArray = field(repr=False)
    sample_rate_hz: float
    speed_mps: float
    wheel_ids: tuple[str, ...]


#: What a fit gives: the accepted result, or None and the reason it was not accepted.
FitOutcome = tuple[CalibrationResult | None, str]


class OnlineCalibration:
    """Re-calibration from the monitor's own blocks (the pipeline's ``online_calibration``).

    Blocks at a steady speed (each block's speed within ``speed_tolerance`` of the buffer's
    first) are buffered per model axle box, the latest ``first_s`` seconds of them; after
    ``first_s`` seconds, and then every ``interval_s`` seconds of data, :func:`calibrate_frf`
    is run on the buffer (the orders of
    polygonal wheels are left out of the fit as lines, so every window serves) starting from
    the nominal model. A level-only fit of the nominal model comes first (a few FRF
    evaluations); when it misses by more than ``max_prefit_misfit_db`` there is no
    roughness-excited response to fit and nothing more is done. A fit is accepted only when it
    is informative and consistent: every identified parameter's 1-sigma under
    ``max_relative_std`` of its value, the values off the bounds (0.35..2.9 x nominal) and the
    RMS level misfit under ``max_misfit_db``; otherwise the model stays as it was and the
    reason goes on ``rejected``.

    **Where the fit runs** (docs/decisions.md D46). Synchronous (``background=False``, the
    default, what ``polywear analyze`` and the tests use): inside the :meth:`add` call that
    makes it due, whose return value is then the new model, so results do not depend on
    timing. In the background (the monitor node): :meth:`add` only snapshots the buffer into a
    :class:`CalibrationRequest` and hands it to a single worker thread; the first :meth:`add`
    after the fit has finished adopts it (returns the model) and records the block in
    :attr:`adopted` (fit number, block of the request, block of the adoption). A fit that falls
    due while the previous one still runs is skipped (counted in :attr:`skipped`; the next one
    is an interval later).

    Args:
        model: The nominal model.
        spectrum: Assumed roughness spectrum shape (its level is identified).
        parameters: Dotted keys to identify.
        first_s: Data before the first fit, s.
        interval_s: Data between fits, s.
        speed_tolerance: Relative speed change that restarts the buffer.
        max_relative_std: Largest accepted relative 1-sigma.
        max_misfit_db: Largest accepted RMS level misfit, dB.
        max_prefit_misfit_db: Largest RMS misfit of the nominal model (level only) for a fit
            to be tried at all, dB: a smooth track's axle-box PSD (sensor noise and lines)
            misses the roughness-shaped prediction by 8-9 dB, a rough one by 2-3.5 dB (D40).
        background: Run the fits in a worker thread (above).
        fit: The fit of one request (default :meth:`fit`: pre-fit, fit, acceptance checks);
            a test passes a hook here.
    """

    def __init__(
        self,
        model: DynamicsModel,
        spectrum: RoughnessSpectrum,
        *,
        parameters: Sequence[str] = CALIBRATED_PARAMETERS,
        first_s: float = 10.0,
        interval_s: float = 600.0,
        speed_tolerance: float = 0.02,
        max_relative_std: float = 0.05,
        max_misfit_db: float = 3.0,
        max_prefit_misfit_db: float = 6.0,
        background: bool = False,
        fit: Callable[[CalibrationRequest], FitOutcome] | None = None,
    ) -> None:
        self.model = model
        self.spectrum = spectrum
        self.parameters = tuple(parameters)
        self.first_s = float(first_s)
        self.interval_s = float(interval_s)
        self.speed_tolerance = float(speed_tolerance)
        self.max_relative_std = float(max_relative_std)
        self.max_misfit_db = float(max_misfit_db)
        self.max_prefit_misfit_db = float(max_prefit_misfit_db)
        self.background = bool(background)
        self._fit = fit or self.fit
        self.result: CalibrationResult | None = None
        self.rejected: list[str] = []
        self.adopted: list[tuple[int, int, int]] = []
        self.skipped = 0
        self.blocks = 0
        self._buffer: list[FloatArray] = []
        self._key: tuple[tuple[str, ...], float] | None = None
        self._speeds: list[float] = []
        self._samples = 0
        self._since_fit_s = 0.0
        self._fits = 0
        self._executor: Any = None
        self._pending: tuple[CalibrationRequest, Any] | None = None

    @property
    def running(self) -> bool:
        """True while a background fit is submitted and not yet adopted."""
        return self._pending is not None

    def add(
        self, wheel_ids: Sequence[str], data: FloatArray, sample_rate_hz: float, speed_mps: float
    ) -> DynamicsModel | None:
        """Buffer a block of axle-box rows; the calibrated model when a fit was accepted.

        Args:
            wheel_ids: Model wheel of each row (rows of wheels the model has no box for, or
                repeated ones, must be left out by the caller).
            data: Rows, m/s^2, shape (len(wheel_ids), n).
            sample_rate_hz: Hz.
            speed_mps: Block speed, m/s.

        Returns:
            The new model (synchronous: of a fit this block made due; background: of a fit that
            finished before this block), or None.
        """
        self.blocks += 1
        adopted = self._collect()
        request = self._buffer_block(wheel_ids, data, sample_rate_hz, speed_mps)
        if request is None:
            return adopted
        if not self.background:
            return self._adopt(request, *self._fit(request)) or adopted
        if self._pending is not None:
            self.skipped += 1
            return adopted
        if self._executor is None:
            from concurrent.futures import ThreadPoolExecutor  # noqa: PLC0415

            self._executor = ThreadPoolExecutor(
                max_workers=1, thread_name_prefix="polywear-calibration"
            )
        self._pending = (request, self._executor.submit(self._fit, request))
        return adopted

    def wait(self, timeout_s: float | None = None) -> bool:
        """Wait for the background fit (if any) to finish; True when none is left running.

        The result is adopted by the next :meth:`add` (or :meth:`collect`), not here.
        """
        if self._pending is None:
            return True
        from concurrent.futures import wait  # noqa: PLC0415

        done, _ = wait([self._pending[1]], timeout=timeout_s)
        return bool(done)

    def collect(self) -> DynamicsModel | None:
        """Adopt a finished background fit now (the calibrated model, or None)."""
        return self._collect()

    def close(self) -> None:
        """Stop the worker (a running fit finishes; its result is dropped)."""
        if self._executor is not None:
            self._executor.shutdown(wait=False, cancel_futures=True)
            self._executor = None
        self._pending = None

    def _collect(self) -> DynamicsModel | None:
        if self._pending is None or not self._pending[1].done():
            return None
        request, future = self._pending
        self._pending = None
        try:
            outcome = future.result()
        except Exception as exc:  # a fit that raised is a rejected fit; the monitor goes on
            outcome = (None, f"fit {request.number} failed: {type(exc).__name__}: {exc}")
        return self._adopt(request, *outcome)

    def _adopt(
        self, request: CalibrationRequest, result: CalibrationResult | None, reason: str
    ) -> DynamicsModel | None:
        if result is None:
            self.rejected.append(reason)
            return None
        self.result = result
        self.adopted.append((request.number, request.block, self.blocks))
        return calibrated_model(self.model, result)

    def _buffer_block(
        self, wheel_ids: Sequence[str], data: FloatArray, sample_rate_hz: float, speed_mps: float
    ) -> CalibrationRequest | None:
        """Buffer the block; the request of a fit it makes due (the buffer's snapshot)."""
        key = (tuple(wheel_ids), float(sample_rate_hz))
        n = data.shape[1]
        self._since_fit_s += n / sample_rate_hz
        steady = bool(self._speeds) and abs(speed_mps / self._speeds[0] - 1.0) <= (
            self.speed_tolerance
        )
        if key != self._key or not steady or not np.all(np.isfinite(data)):
            self._buffer, self._speeds, self._samples, self._key = [], [], 0, key
            if not np.all(np.isfinite(data)):
                return None
        self._buffer.append(np.array(data, dtype=np.float64))
        self._speeds.append(float(speed_mps))
        self._samples += n
        # each fit uses the latest first_s seconds: the buffer holds no more (it held every
        # block of an interval, 600 s x 8 channels at 5 kHz = 190 MB, for a fit of all of it)
        need = self.first_s * sample_rate_hz
        while len(self._buffer) > 1 and self._samples - self._buffer[0].shape[1] >= need:
            self._samples -= self._buffer.pop(0).shape[1]
            self._speeds.pop(0)
        due = self.first_s if self._fits == 0 else self.interval_s
        if self._samples / sample_rate_hz < self.first_s or self._since_fit_s < due:
            return None
        block = np.concatenate(self._buffer, axis=1)
        speed = float(np.mean(self._speeds))
        self._buffer, self._speeds, self._samples = [], [], 0
        self._since_fit_s = 0.0
        self._fits += 1
        return CalibrationRequest(
            self._fits, self.blocks, block, float(sample_rate_hz), speed, tuple(wheel_ids)
        )

    def fit(self, request: CalibrationRequest) -> FitOutcome:
        """Pre-fit, fit and acceptance checks of one request (a pure function of it).

        Args:
            request: The buffer's snapshot.

        Returns:
            (the accepted result, "") or (None, the reason it was not accepted).
        """
        block, fs, speed = request.data, request.sample_rate_hz, request.speed_mps
        wheels = list(request.wheel_ids)
        try:
            pre = calibrate_frf(
                block, fs, speed, wheels, self.model, spectrum=self.spectrum, parameters=()
            )
            if pre.rms_misfit_db[1] > self.max_prefit_misfit_db:
                return None, (
                    f"no track-induced broadband response: RMS misfit "
                    f"{pre.rms_misfit_db[1]:.1f} dB with the nominal model (smooth track or "
                    "sensor noise)"
                )
            res = calibrate_frf(
                block, fs, speed, wheels, self.model,
                spectrum=self.spectrum, parameters=self.parameters,
            )  # fmt: skip
        except InputError as exc:
            return None, str(exc)
        reason = self._implausible(res)
        return (None, reason) if reason else (res, "")

    def _implausible(self, res: CalibrationResult) -> str:
        for p in res.parameters:
            ratio = p.value / p.nominal
            if not (math.isfinite(p.std) and p.std <= self.max_relative_std * p.value):
                return f"{p.name}: 1-sigma {p.std:.3g} over {self.max_relative_std:.0%}"
            if not 0.35 <= ratio <= 2.9:
                return f"{p.name}: {ratio:.2f} x nominal, at the bound of the fit"
        if res.rms_misfit_db[1] > self.max_misfit_db:
            return f"RMS misfit {res.rms_misfit_db[1]:.2f} dB over {self.max_misfit_db} dB"
        return ""
