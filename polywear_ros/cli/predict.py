"""``polywear predict``, ``polywear tendency``, ``polywear convergence`` (docs/architecture.md 8).

Each writes its data (NPZ and CSV), PNG figures and one ``index.html``
(:class:`polywear_ros.programs.report.HtmlReport`) into the output folder. km/h only here (the CLI
edge); the library is SI.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Sequence
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np

from polywear_ros.core.errors import InputError
from polywear_ros.core.paths import REPO_ROOT
from polywear_ros.physics.dynamics.registry import DynamicsModel
from polywear_ros.programs.report import HtmlReport, new_figure

__all__ = ["convergence_command", "predict_command", "tendency_command"]

ROOT = REPO_ROOT
DEFAULT_PREDICT_CONFIG = ROOT / "config" / "predict_table3_1.yaml"
DEFAULT_MODEL_CONFIG = ROOT / "config" / "wheelset_table3_1.yaml"
_KMH = 3.6


def _kmh(name: str, value: float) -> float:
    v = float(value)
    if not (math.isfinite(v) and 0.0 < v < 2000.0):
        raise InputError(name, value, "a speed in km/h, > 0 and < 2000")
    return v / _KMH


def _write_csv(path: Path, header: Sequence[str], rows: Any) -> Path:
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.writer(handle)
        writer.writerow(header)
        for row in rows:
            writer.writerow([f"{v:.9g}" if isinstance(v, float | np.floating) else v for v in row])
    return path


# --------------------------------------------------------------------------------------------
# predict
# --------------------------------------------------------------------------------------------


def predict_command(
    config: str | Path | None = None,
    out: str | Path = "out/predict",
    *,
    iterations: int | None = None,
    speed_kmh: float | None = None,
    revolutions: int | None = None,
    amplification: float | None = None,
    resume: bool = False,
    progress: bool | None = None,
    over_ros: bool = False,
) -> int:
    """Run the prediction loop and write its folder (data, figures, index.html).

    Args:
        config: Scenario YAML (default config/predict_table3_1.yaml, seed Figure 3-8).
        out: Output folder; the loop state ``state.npz`` is kept there for ``resume``.
        iterations: Override of the number of iterations.
        speed_kmh: Override of the speed (km/h).
        revolutions: Override of the revolutions per iteration.
        amplification: Override of k.
        resume: Continue from ``<out>/state.npz``.
        progress: tqdm bar (None: only on a terminal).
        over_ros: Run the loop through the ROS 2 nodes
            (:func:`polywear_ros.cli.predict_ros.run_over_ros`; the same result).

    Returns:
        0.
    """
    from polywear_ros.programs.prediction.config import load_predict_config
    from polywear_ros.programs.prediction.predict import predict

    path = Path(config) if config else DEFAULT_PREDICT_CONFIG
    cfg = load_predict_config(path)
    changes: dict[str, Any] = {}
    if iterations is not None:
        if iterations < 1:
            raise InputError("--iterations", iterations, "an integer >= 1")
        changes["iterations"] = int(iterations)
    if speed_kmh is not None:
        changes["speed_mps"] = _kmh("--speed-kmh", speed_kmh)
    if revolutions is not None:
        if revolutions < 1:
            raise InputError("--revolutions", revolutions, "an integer >= 1")
        changes["revolutions_per_iteration"] = int(revolutions)
    if amplification is not None:
        if not (math.isfinite(amplification) and amplification >= 0):
            raise InputError("--amplification", amplification, "a finite k >= 0")
        changes["amplification"] = float(amplification)
    cfg = replace(cfg, **changes)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    if over_ros:
        from polywear_ros.cli.predict_ros import run_over_ros

        if resume:
            raise InputError("--resume", True, "no --resume with --over-ros")
        result = run_over_ros(cfg, folder, progress=progress)
    else:
        result = predict(cfg, state_file=folder / "state.npz", resume=resume, progress=progress)
    _write_predict(folder, result, cfg, path, "over-ros" if over_ros else "in-process")
    return 0


def _write_predict(folder: Path, r: Any, cfg: Any, source: Path, run: str = "in-process") -> None:
    from polywear_ros.physics.oor.profile import theta_grid
    from polywear_ros.physics.oor.spectrum import iso3095_limit, third_octave_levels

    np.savez(
        folder / "prediction.npz",
        wheel_ids=np.array(r.wheel_ids),
        iteration=r.iteration,
        profiles_m=r.profiles_m,
        wear_per_revolution_m=r.wear_per_revolution_m,
        order_level_db=r.order_level_db,
        runout_m=r.runout_m,
        speed_mps=r.speed_mps,
        amplification=r.amplification,
        distance_m=r.distance_m,
        circumference_m=r.circumference_m,
        wheel_radius_m=r.wheel_radius_m,
        mean_radial_wear_m=r.mean_radial_wear_m,
    )
    w = 0  # figures for the first wheel (the wheels are symmetric without lateral excitation)
    wid = r.wheel_ids[w]
    orders = np.arange(1, r.max_order + 1)
    levels = r.order_level_db[:, w, :]
    files = [folder / "prediction.npz"]
    files.append(
        _write_csv(
            folder / "order_levels_db.csv",
            ["iteration", *[f"order_{o}" for o in orders]],
            ([i, *row] for i, row in zip(r.iteration, levels, strict=True)),
        )
    )
    files.append(
        _write_csv(
            folder / "runout.csv",
            ["iteration", "distance_m", *[f"runout_m_{x}" for x in r.wheel_ids]],
            ([i, d, *ro] for i, d, ro in zip(r.iteration, r.distance_m, r.runout_m, strict=True)),
        )
    )
    growth = levels[-1] - levels[0]
    grown = orders[growth > 0]
    dominant = int(orders[np.argmax(growth)])
    final_dominant = int(orders[np.argmax(levels[-1])])
    summary = {
        "wheel": wid,
        "iterations": int(r.iteration[-1]),
        "speed_kmh": list(r.speed_mps * _KMH),
        "amplification": list(r.amplification),
        "revolutions_per_iteration": r.revolutions_per_iteration,
        "settling_s": r.settling_s,
        "max_order": r.max_order,
        "grown_orders": [int(o) for o in grown],
        "fastest_growing_order": dominant,
        "growth_db": {int(o): float(g) for o, g in zip(orders, growth, strict=True)},
        "final_dominant_order": final_dominant,
        "runout_initial_m": float(r.runout_m[0, w]),
        "runout_final_m": float(r.runout_m[-1, w]),
        "contact_lost": [bool(b) for b in r.contact_lost],
        "resumed_from": r.resumed_from,
        "run": run,
        "wheel_radius_m": [float(x) for x in r.wheel_radius_m],
        "operating": None if getattr(cfg, "operating", None) is None else cfg.operating.key(),
    }
    (folder / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    files.append(folder / "summary.json")

    rep = HtmlReport(
        folder,
        "OOR prediction (seed Figures 3-1, 3-8)",
        f"config {source}; wheel {wid}; {r.iteration[-1]} iterations of "
        f"{r.revolutions_per_iteration} revolutions after a {r.settling_s:g} s "
        f"lead-in (discarded); local KTH wear; run {run}",
    )
    rep.section("Summary")
    rep.table(
        ["quantity", "value"],
        [
            ["speed (km/h)", ", ".join(f"{v:.4g}" for v in np.unique(r.speed_mps * _KMH))],
            ["amplification k", ", ".join(f"{k:.3g}" for k in np.unique(r.amplification))],
            ["orders that grew", " ".join(str(int(o)) for o in grown)],
            ["fastest growing order (dB gained)", f"{dominant} ({growth[dominant - 1]:.2f} dB)"],
            [
                "run-out initial / final (um)",
                f"{r.runout_m[0, w] * 1e6:.2f} / {r.runout_m[-1, w] * 1e6:.2f}",
            ],
            ["contact lost in an iteration", str(bool(np.any(r.contact_lost)))],
            [
                "wheel radius of the dynamics, first / after the last iteration (mm)",
                f"{r.wheel_radius_m[0] * 1e3:.4f} / {r.wheel_radius_m[-1] * 1e3:.4f}"
                + (" (radius reduction)" if r.wheel_radius_m[-1] != r.wheel_radius_m[0] else ""),
            ],
        ],
    )
    theta = np.degrees(theta_grid(r.profiles_m.shape[2]))
    rep.section("Evolution")
    fig = new_figure(9, 4.5)
    ax = fig.add_subplot(1, 1, 1)
    n = r.iteration.size
    for i in range(n):
        color = (i / max(n - 1, 1), 0.2, 1 - i / max(n - 1, 1))
        ax.plot(
            theta,
            r.profiles_m[i, w] * 1e6,
            color=color,
            lw=0.8,
            label=f"iteration {i}" if i in (0, n - 1) else None,
        )
    ax.set_xlabel("wheel angle theta (deg)")
    ax.set_ylabel("radius deviation (um)")
    ax.set_xlim(0, 360)
    ax.legend()
    ax.grid(alpha=0.3)
    rep.figure(
        fig,
        "radius_deviation",
        "Radius deviation per iteration (blue: initial, red: final), um against wheel angle",
    )

    fig = new_figure(10, 4.5)
    ax1 = fig.add_subplot(1, 2, 1)
    for i in range(n):
        color = (i / max(n - 1, 1), 0.2, 1 - i / max(n - 1, 1))
        ax1.plot(orders, levels[i], color=color, lw=0.9)
    ax1.set_xlabel("order")
    ax1.set_ylabel("level (dB re 1 um)")
    ax1.set_title("order spectrum per iteration (seed Fig. 3-8)")
    ax1.grid(alpha=0.3)
    ax2 = fig.add_subplot(1, 2, 2)
    mesh = ax2.pcolormesh(
        orders, r.iteration, np.maximum(levels, -60.0), shading="nearest", cmap="viridis"
    )
    fig.colorbar(mesh, ax=ax2, label="dB re 1 um")
    ax2.set_xlabel("order")
    ax2.set_ylabel("iteration")
    ax2.set_title("waterfall")
    rep.figure(
        fig,
        "order_waterfall",
        "Order spectrum (Eq. 5-3) of every iteration: lines "
        "(blue initial to red final) and waterfall",
    )

    fig = new_figure(10, 4.0)
    ax = fig.add_subplot(1, 2, 1)
    ax.bar(orders, growth, color=np.where(growth > 0, "tab:red", "tab:blue"))
    ax.axhline(0, color="k", lw=0.6)
    ax.set_xlabel("order")
    ax.set_ylabel("level change, final - initial (dB)")
    ax.grid(alpha=0.3)
    ax = fig.add_subplot(1, 2, 2)
    ax.plot(r.iteration, r.runout_m[:, w] * 1e6, "o-")
    ax.set_xlabel("iteration")
    ax.set_ylabel("run-out (um)")
    ax.grid(alpha=0.3)
    rep.figure(fig, "growth", "Growing (red) and diminishing (blue) orders; run-out per iteration")

    fig = new_figure(5.5, 5.5)
    ax = fig.add_subplot(1, 1, 1, projection="polar")
    scale = max(float(np.max(np.abs(r.profiles_m[:, w]))), 1e-12)
    th = np.radians(np.append(theta, theta[0]))
    for i, label in ((0, "initial"), (n - 1, "final")):
        rad = 1.0 + 0.3 * np.append(r.profiles_m[i, w], r.profiles_m[i, w, 0]) / scale
        ax.plot(th, rad, label=label)
    ax.set_yticks([])
    ax.legend(loc="lower right")
    rep.figure(
        fig,
        "polar",
        f"Polar plot, radius deviation exaggerated (0.3 of the radius = {scale * 1e6:.1f} um)",
    )

    fig = new_figure(8, 4.5)
    ax = fig.add_subplot(1, 1, 1)
    for i, label in ((0, "initial"), (n - 1, "final")):
        wl, lv = third_octave_levels(r.profiles_m[i, w], r.circumference_m, r.max_order)
        ax.semilogx(wl * 1e3, lv, "o-", label=label)
    wl_lim = 10.0 ** (-np.arange(4, 26) / 10.0)
    ax.semilogx(wl_lim * 1e3, iso3095_limit(wl_lim), "k--", label="ISO 3095 limit")
    ax.invert_xaxis()
    ax.set_xlabel("wavelength (mm)")
    ax.set_ylabel("one-third octave level (dB re 1 um)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    rep.figure(
        fig, "third_octave", "One-third octave band spectrum (Eq. 5-2) against the ISO 3095 limit"
    )
    rep.section("Data")
    rep.links(files)
    rep.write()


# --------------------------------------------------------------------------------------------
# tendency
# --------------------------------------------------------------------------------------------


def tendency_command(
    out: str | Path = "out/tendency",
    *,
    speeds_kmh: Sequence[float] = (70.0, 120.0),
    fmax_hz: float = 500.0,
    model_config: str | Path | None = None,
    with_rail: bool = True,
    progress: bool | None = None,
) -> int:
    """Instantaneous-wear FRF by speed sweep and the tendency curve (seed Figures 3-6, 3-7).

    Args:
        out: Output folder.
        speeds_kmh: Speeds for the growing/diminishing orders (km/h).
        fmax_hz: Highest sweep frequency (Hz).
        model_config: Dynamics parameter file (default Table 3-1).
        with_rail: Also sweep the vertical rail irregularity.
        progress: tqdm bar.

    Returns:
        0.
    """
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.prediction.studies import tendency

    speeds = [_kmh("--speeds-kmh", v) for v in speeds_kmh]
    if not (math.isfinite(fmax_hz) and 10.0 <= fmax_hz <= 2000.0):
        raise InputError("--fmax", fmax_hz, "a frequency in Hz between 10 and 2000")
    source = Path(model_config) if model_config else DEFAULT_MODEL_CONFIG
    model = load_model(source)
    st = tendency(model, speeds, fmax_hz, with_rail=with_rail, progress=progress)
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    _write_tendency(folder, st, source, model)
    return 0


def _write_tendency(folder: Path, st: Any, source: Path, model: DynamicsModel) -> None:
    h = st.frf
    f = h.frequencies_hz
    rail = st.rail_frf
    np.savez(
        folder / "tendency.npz",
        frequencies_hz=f,
        frf_oor=h.frf,
        speed_mps=h.speed_mps,
        mean_wear_m=h.mean_wear_m,
        tendency=st.curve.tendency,
        boundary_frequencies_hz=st.curve.boundary_frequencies_hz,
        frf_rail=rail.frf if rail is not None else np.zeros(0),
    )
    rows = []
    for j in range(f.size):
        row = [f[j], h.speed_mps[j], abs(h.frf[j]), h.phase_deg[j], st.curve.tendency[j]]
        if rail is not None:
            row += [abs(rail.frf[j]), rail.phase_deg[j]]
        rows.append(row)
    header = ["frequency_hz", "speed_mps", "oor_amplitude_mpm", "oor_phase_deg", "tendency"]
    if rail is not None:
        header += ["rail_amplitude_mpm", "rail_phase_deg"]
    files = [folder / "tendency.npz", _write_csv(folder / "wear_frf.csv", header, rows)]
    speeds: list[dict[str, Any]] = [
        {
            "speed_kmh": s.speed_mps * _KMH,
            "boundary_orders": [float(b) for b in s.boundary_orders],
            "growing_orders": [int(o) for o in s.growing_orders],
            "diminishing_orders": [int(o) for o in s.diminishing_orders],
            "dominant_growing_order": s.dominant_growing_order,
            "dominant_growing_order_below_p2": d,
        }
        for s, d in zip(st.speeds, st.dominant_below_p2, strict=True)
    ]
    summary = {
        "p2_peak_hz": st.p2_peak_hz,
        "p2_phase_90_deg_hz": st.p2_phase_crossing_hz,
        "boundary_frequencies_hz": [float(b) for b in st.curve.boundary_frequencies_hz],
        "growth_above_boundary": [bool(b) for b in st.curve.growth_above_boundary],
        "wavelength_m": h.wavelength_m,
        "amplitude_m": h.amplitude_m,
        "speeds": speeds,
    }
    (folder / "summary.json").write_text(json.dumps(summary, indent=2), encoding="utf-8")
    files.append(folder / "summary.json")

    rep = HtmlReport(
        folder,
        "Instantaneous-wear FRF and evolution tendency (seed 3.3.3)",
        f"model {source}; fixed wavelength {h.wavelength_m:.4g} m (C/5), "
        f"amplitude {h.amplitude_m * 1e6:g} um, speed swept; local KTH wear",
    )
    rep.section("Summary")
    rep.table(
        ["quantity", "ours", "seed"],
        [
            ["P2 peak of the wear FRF (Hz)", f"{st.p2_peak_hz:.1f}", "59"],
            ["phase 90 deg near P2 (Hz)", f"{st.p2_phase_crossing_hz:.1f}", "59"],
            [
                "boundary frequencies (Hz)",
                ", ".join(f"{b:.1f}" for b in st.curve.boundary_frequencies_hz),
                "6, 59, 223",
            ],
        ],
    )
    seed_orders = {70: "12, 45 (dominant 11)", 120: "7, 26 (dominant 6)"}
    rep.table(
        ["speed (km/h)", "boundary orders", "dominant growing order (all / below P2)", "seed"],
        [
            [
                f"{s['speed_kmh']:.0f}",
                ", ".join(f"{b:.1f}" for b in s["boundary_orders"]),
                f"{s['dominant_growing_order']} / {s['dominant_growing_order_below_p2']}",
                seed_orders.get(round(s["speed_kmh"]), ""),
            ]
            for s in speeds
        ],
    )
    rep.text(
        "Above about 240 Hz (V = f C/5 above 190 m/s) sliding elements of the patch cross "
        "the KTH severe band (0.2-0.7 m/s sliding) at random: the phase there is noisy "
        "and gives extra sign changes of the tendency."
    )
    rep.section("Figures")
    fig = new_figure(9, 6)
    ax1 = fig.add_subplot(2, 1, 1)
    ax1.semilogy(f, np.abs(h.frf), label="OOR")
    if rail is not None:
        ax1.semilogy(f, np.abs(rail.frf), label="vertical rail irregularity")
    ax1.set_ylabel("|H| (m wear / m excitation)")
    ax1.legend()
    ax1.grid(alpha=0.3, which="both")
    ax2 = fig.add_subplot(2, 1, 2, sharex=ax1)
    ax2.plot(f, h.phase_deg, ".-", ms=3, label="OOR")
    if rail is not None:
        ax2.plot(f, rail.phase_deg, ".-", ms=3, label="rail")
    ax2.axhspan(90, 270, color="tab:red", alpha=0.08, label="OOR grows (90-270 deg)")
    ax2.set_ylim(0, 360)
    ax2.set_yticks([0, 90, 180, 270, 360])
    ax2.set_xlabel("frequency (Hz)")
    ax2.set_ylabel("phase (deg)")
    ax2.legend(fontsize=8)
    ax2.grid(alpha=0.3)
    rep.figure(fig, "wear_frf", "Instantaneous-wear FRF by speed sweep (seed Figure 3-6)")

    fig = new_figure(9, 6)
    ax = fig.add_subplot(2, 1, 2)
    ax.plot(f, st.curve.tendency, "k-")
    ax.axhline(0, color="gray", lw=0.6)
    ax.fill_between(
        f,
        0,
        st.curve.tendency,
        where=st.curve.tendency > 0,
        color="tab:red",
        alpha=0.3,
        label="grows",
    )
    ax.fill_between(
        f,
        0,
        st.curve.tendency,
        where=st.curve.tendency < 0,
        color="tab:blue",
        alpha=0.3,
        label="diminishes",
    )
    last = -math.inf
    for b in st.curve.boundary_frequencies_hz:
        ax.axvline(b, color="tab:blue", ls=":", lw=0.8)
        if b - last > 25.0:  # label boundaries that do not crowd the previous label
            ax.annotate(f"{b:.0f} Hz", (b, 0.9), color="tab:blue", fontsize=8)
            last = b
    ax.set_xlabel("frequency (Hz)")
    ax.set_ylabel("evolution tendency (Eq. 3-5)")
    ax.set_ylim(-1.05, 1.05)
    ax.legend(fontsize=8)
    top = fig.add_subplot(2, 1, 1, sharex=ax)
    circ = 2 * math.pi * float(model.parameters["wheelset.radius_m"])
    for lane, s in enumerate(st.speeds):
        freq = s.frequencies_hz
        ok = freq <= f[-1]
        colors = np.where(s.tendency[ok] > 0, "tab:red", "tab:blue")
        top.scatter(freq[ok], np.full(ok.sum(), lane), c=colors, s=12)
        for o, fo in zip(s.orders[ok], freq[ok], strict=True):
            if o % 5 == 0 or o == s.dominant_growing_order:
                top.annotate(str(o), (fo, lane + 0.15), fontsize=7, ha="center")
        last = -math.inf
        for b in s.boundary_orders:
            fb = b * s.speed_mps / circ
            if fb <= f[-1] and fb - last > 25.0:
                last = fb
                top.annotate(f"{b:.1f}", (fb, lane - 0.35), color="m", fontsize=8, ha="center")
    top.set_yticks(range(len(st.speeds)))
    top.set_yticklabels([f"{s.speed_mps * _KMH:.0f} km/h" for s in st.speeds])
    top.set_ylim(-0.7, len(st.speeds) - 0.3)
    top.set_title("orders at each speed (red grows, blue diminishes; magenta: boundary orders)")
    rep.figure(
        fig,
        "tendency",
        "Evolution tendency curve and growing/diminishing orders at the "
        "chosen speeds (seed Figure 3-7)",
    )
    rep.section("Data")
    rep.links(files)
    rep.write()


# --------------------------------------------------------------------------------------------
# convergence
# --------------------------------------------------------------------------------------------


def convergence_command(
    out: str | Path = "out/convergence",
    *,
    speed_kmh: float = 70.0,
    random_revolutions: int = 1000,
    harmonic_revolutions: int = 60,
    model_config: str | Path | None = None,
    seed: int = 0,
    progress: bool | None = None,
) -> int:
    """Convergence of the averaged wear on the revolutions (seed 3.3.4, Figures 3-9, 3-10).

    Args:
        out: Output folder.
        speed_kmh: Speed (km/h).
        random_revolutions: Revolutions of the random FRA 5 case (0 skips it).
        harmonic_revolutions: Revolutions of the harmonic C/5.3 case.
        model_config: Dynamics parameter file.
        seed: Random seed.
        progress: tqdm bars.

    Returns:
        0.
    """
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.prediction.studies import convergence_study

    if random_revolutions < 0 or harmonic_revolutions < 1:
        raise InputError(
            "revolutions",
            (random_revolutions, harmonic_revolutions),
            "random >= 0 and harmonic >= 1",
        )
    source = Path(model_config) if model_config else DEFAULT_MODEL_CONFIG
    model = load_model(source)
    study = convergence_study(
        model,
        _kmh("--speed-kmh", speed_kmh),
        random_revolutions=random_revolutions,
        harmonic_revolutions=harmonic_revolutions,
        seed=seed,
        progress=progress,
    )
    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    files = []
    arrays: dict[str, Any] = {}
    rows_summary = []
    for c in study.curves:
        key = c.label.replace(" ", "_").replace("/", "_")
        arrays[f"{key}_revolutions"] = c.revolutions
        arrays[f"{key}_std_m"] = c.std_m
        files.append(
            _write_csv(
                folder / f"convergence_{key}.csv",
                ["revolutions", "std_m"],
                zip(c.revolutions, c.std_m, strict=True),
            )
        )
        best = c.revolutions[np.argsort(c.std_m)[:6]]
        last = c.std_m[-1]
        half = c.std_m[c.std_m.size // 2 - 1] if c.std_m.size > 1 else last
        rows_summary.append(
            [
                c.label,
                int(c.revolutions[-1]),
                f"{c.std_m[0]:.3e}",
                f"{last:.3e}",
                f"{last / half:.3f}",
                " ".join(str(int(b)) for b in sorted(best)),
                str(c.repetition or "-"),
            ]
        )
    np.savez(folder / "convergence.npz", **arrays)
    files.insert(0, folder / "convergence.npz")
    rep = HtmlReport(
        folder,
        "Convergence of the averaged wear on the revolutions (seed 3.3.4)",
        f"model {source}; {speed_kmh:g} km/h; round wheels; local KTH wear",
    )
    rep.table(
        [
            "case",
            "revolutions",
            "std after 1 (m)",
            "std after N (m)",
            "std(N) / std(N/2)",
            "n with the smallest std",
            "Eq. 3-6 n",
        ],
        rows_summary,
    )
    fig = new_figure(9, 4.5)
    ax = fig.add_subplot(1, 1, 1)
    for c in study.curves:
        ax.loglog(c.revolutions, c.std_m, ".-", ms=3, label=c.label)
    ax.set_xlabel("wheel revolutions averaged")
    ax.set_ylabel("std of the averaged wear (m per revolution)")
    ax.grid(alpha=0.3, which="both")
    ax.legend()
    rep.figure(
        fig,
        "convergence",
        "Standard deviation of the averaged instantaneous wear "
        "against the revolutions averaged (seed Figures 3-9 and 3-10)",
    )
    rep.links(files)
    rep.write()
    return 0
