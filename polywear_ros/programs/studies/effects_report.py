"""``polywear effects``: the OOR effects map with data files, figures, limits file and one page.

Writes into the output folder: ``effects_map.npz`` / ``effects_map.csv`` (the map,
:func:`polywear_ros.programs.studies.effects.save_effects_map`), ``thresholds.csv`` (run-out
threshold per speed
and order for each force limit), ``limits.yaml`` (the monitor's order/speed limits file,
:func:`polywear_ros.programs.studies.effects.write_limits_file`), figures in the manner of seed
Figures 5-22 to
5-24 (force maps with the 200 kN / 49 kN contours, acceleration maps, thresholds per order) and
``index.html``.
"""

from __future__ import annotations

import math
import shlex
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from polywear_ros.core.errors import InputError
from polywear_ros.programs.monitoring.limits import DEFAULT_DEPOT_RUNOUT_M
from polywear_ros.programs.studies.effects import (
    EffectsMap,
    EffectsSettings,
    RunoutThresholds,
    effects_map,
    excitation_frequency_hz,
    explain_most_influential_order,
    model_modes,
    p2_mode,
    runout_thresholds,
    save_effects_map,
    write_limits_file,
)

__all__ = ["parse_orders", "parse_range_mm", "run_effects", "write_effects_report"]

_ACC = (
    ("max_acc_axlebox_mps2", "axle box"),
    ("max_acc_frame_mps2", "bogie frame"),
    ("max_acc_cab_mps2", "driver cab"),
    ("max_acc_motor_mps2", "motor"),
)


def parse_orders(text: str) -> list[int]:
    """Orders from ``"1-40"``, ``"5,8,23"`` or ``"1-10,23"``.

    Raises:
        InputError: Not integers >= 1, or an empty/reversed range.
    """
    out: list[int] = []
    for part in str(text).split(","):
        item = part.strip()
        try:
            if "-" in item:
                lo, hi = (int(x) for x in item.split("-", 1))
                if lo > hi:
                    raise ValueError
                out.extend(range(lo, hi + 1))
            else:
                out.append(int(item))
        except ValueError:
            raise InputError(
                "--orders", text, "orders like 1-40 or 5,8,23 (integers >= 1)"
            ) from None
    if not out or min(out) < 1 or len(set(out)) != len(out):
        raise InputError("--orders", text, "distinct orders >= 1, e.g. 1-40")
    return out


def parse_range_mm(text: str) -> list[float]:
    """Run-outs in m from ``"start:stop:step"`` in mm (stop included) or ``"0,0.1,0.2"`` (mm).

    Raises:
        InputError: Not numbers, a step <= 0 or a negative run-out.
    """
    s = str(text).strip()
    try:
        if ":" in s:
            start, stop, step = (float(x) for x in s.split(":"))
            if not (math.isfinite(start) and math.isfinite(stop) and step > 0 and stop >= start):
                raise ValueError
            n = math.floor((stop - start) / step + 1e-9) + 1
            values = [round(start + k * step, 12) for k in range(n)]
        else:
            values = [float(x) for x in s.split(",")]
    except ValueError:
        raise InputError(
            "--runouts-mm",
            text,
            "start:stop:step in mm (e.g. 0:0.6:0.05) or a comma list of run-outs in mm",
        ) from None
    if not values or min(values) < 0 or not all(math.isfinite(v) for v in values):
        raise InputError("--runouts-mm", text, "run-outs >= 0 mm")
    return [v * 1e-3 for v in values]


def _force_figure(report: Any, effects: EffectsMap, i: int, n_fig: str) -> None:
    from polywear_ros.programs.report import new_figure  # noqa: PLC0415

    kmh = effects.speeds_mps[i] * 3.6
    fig = new_figure(11.0, 4.2)
    x, y = effects.orders, effects.runouts_m * 1e3
    for k, (name, limit, label) in enumerate(
        (("max_force_n", 200.0, "maximum"), ("min_force_n", 49.0, "minimum"))
    ):
        ax = fig.add_subplot(1, 2, k + 1)
        data = effects.field(name)[i].T / 1e3
        mesh = ax.pcolormesh(
            x, y, data, shading="nearest", cmap="viridis" if k == 0 else "viridis_r"
        )
        fig.colorbar(mesh, ax=ax, label=f"{label} vertical force (kN)")
        if data.min() <= limit <= data.max():
            cs = ax.contour(x, y, data, levels=[limit], colors="magenta", linewidths=1.5)
            ax.clabel(cs, fmt=f"{limit:g} kN")
        ax.set_xlabel("OOR order")
        ax.set_ylabel("radius run-out (mm)")
        ax.set_title(f"{label} vertical wheel-rail force, {kmh:.0f} km/h")
    report.figure(
        fig,
        f"force_map_{kmh:.0f}kmh",
        f"{n_fig}: maximum and minimum vertical wheel-rail force over the eight wheels "
        f"against OOR order and radius run-out at {kmh:.0f} km/h; magenta: the UIC 518 "
        "200 kN and EN 14363 49 kN limits (seed Figures 5-22, 5-24).",
    )


def _acc_figure(report: Any, effects: EffectsMap, i: int) -> None:
    from polywear_ros.programs.report import new_figure  # noqa: PLC0415

    kmh = effects.speeds_mps[i] * 3.6
    fig = new_figure(11.0, 7.5)
    for k, (name, label) in enumerate(_ACC):
        ax = fig.add_subplot(2, 2, k + 1)
        mesh = ax.pcolormesh(
            effects.orders,
            effects.runouts_m * 1e3,
            effects.field(name)[i].T,
            shading="nearest",
            cmap="magma",
        )
        fig.colorbar(mesh, ax=ax, label="max |a_z| (m/s^2)")
        ax.set_xlabel("OOR order")
        ax.set_ylabel("radius run-out (mm)")
        ax.set_title(f"({'abcd'[k]}) {label}")
    report.figure(
        fig,
        f"acceleration_map_{kmh:.0f}kmh",
        f"Maximum vertical acceleration of (a) axle box, (b) bogie frame, (c) driver "
        f"cab, (d) motor against OOR order and run-out at {kmh:.0f} km/h "
        "(seed Figure 5-23).",
    )


def _threshold_figure(report: Any, th: RunoutThresholds) -> None:
    from polywear_ros.programs.report import new_figure  # noqa: PLC0415

    fig = new_figure(9.0, 4.5)
    ax = fig.add_subplot(1, 1, 1)
    for i, v in enumerate(th.speeds_mps):
        kmh = v * 3.6
        ax.plot(th.orders, th.max_force_m[i] * 1e3, "o-", label=f"{kmh:.0f} km/h, 200 kN")
        ax.plot(th.orders, th.min_force_m[i] * 1e3, "s--", label=f"{kmh:.0f} km/h, 49 kN")
    ax.axhline(DEFAULT_DEPOT_RUNOUT_M * 1e3, color="grey", lw=1, label="depot limit 0.2 mm")
    ax.set_ylim(0.0, th.max_runout_m * 1e3 * 1.05)
    ax.set_xlabel("OOR order")
    ax.set_ylabel("run-out threshold (mm)")
    ax.legend(fontsize=8)
    report.figure(
        fig,
        "thresholds",
        "Run-out threshold per order: the smallest run-out at which the maximum "
        "vertical force reaches 200 kN or the minimum 49 kN (interpolated in the "
        "grid; orders without a point do not reach a limit up to "
        f"{th.max_runout_m * 1e3:g} mm). Seed 5.4.4: 8th order at 70 km/h, 0.24 mm and "
        "0.16 mm.",
    )


def _order_figure(report: Any, effects: EffectsMap, p2_hz: float) -> None:
    from polywear_ros.programs.report import new_figure  # noqa: PLC0415

    fig = new_figure(11.0, 4.2)
    k = len(effects.runouts_m) - 1
    for i, v in enumerate(effects.speeds_mps):
        ax = fig.add_subplot(1, len(effects.speeds_mps), i + 1)
        ax.plot(effects.orders, effects.field("max_force_n")[i, :, k] / 1e3, "o-", label="max")
        ax.plot(effects.orders, effects.field("min_force_n")[i, :, k] / 1e3, "s-", label="min")
        ax.axhline(200, color="magenta", lw=1)
        ax.axhline(49, color="magenta", lw=1, ls="--")
        o2 = p2_hz * 2 * math.pi * 0.625 / v
        ax.axvline(o2, color="grey", lw=1, ls=":", label=f"P2 {p2_hz:.1f} Hz")
        ax.set_title(f"{v * 3.6:.0f} km/h, run-out {effects.runouts_m[k] * 1e3:g} mm")
        ax.set_xlabel("OOR order")
        ax.set_ylabel("vertical force (kN)")
        ax.legend(fontsize=8)
    report.figure(
        fig,
        "force_vs_order",
        "Extreme vertical forces against order at the largest run-out; dotted: the "
        "order whose frequency V O / C equals the model's P2 mode.",
    )


def write_effects_report(
    out: str | Path, effects: EffectsMap, *, subtitle: str = "", elapsed_s: float | None = None
) -> Path:
    """Write data, limits file, figures and ``index.html`` of a map into ``out``.

    Args:
        out: Output folder.
        effects: The map.
        subtitle: Line under the title (the command).
        elapsed_s: Wall time of the sweep, reported if given.

    Returns:
        Path of ``index.html``.
    """
    from polywear_ros.programs.report import HtmlReport  # noqa: PLC0415

    folder = Path(out)
    npz, csv = save_effects_map(folder, effects)
    th = runout_thresholds(effects)
    lines = [
        (
            "speed_kmh,order,frequency_hz,threshold_max_force_mm,threshold_min_force_mm,"
            "runout_limit_mm,criterion"
        )
    ]
    for i, v in enumerate(th.speeds_mps):
        for j, o in enumerate(th.orders):
            f = float(excitation_frequency_hz(int(o), float(v)))
            cells = [
                f"{x * 1e3:.6g}" if math.isfinite(x) else ""
                for x in (th.max_force_m[i, j], th.min_force_m[i, j], th.runout_limit_m[i, j])
            ]
            lines.append(f'{v * 3.6:.6g},{o},{f:.4g},{",".join(cells)},"{th.criterion[i, j]}"')
    th_csv = folder / "thresholds.csv"
    th_csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    files: list[Path] = [npz, csv, th_csv]
    limits_note = ""
    try:
        files.append(write_limits_file(folder / "limits.yaml", th))
    except InputError as exc:
        limits_note = f"No limits file written: {exc}"

    report = HtmlReport(folder, "Effects of wheel OOR on the locomotive (seed 5.4.4)", subtitle)
    report.section("Summary")
    s = effects.settings
    report.text(
        f"{len(effects.speeds_mps)} speeds x {len(effects.orders)} orders x "
        f"{len(effects.runouts_m)} run-outs = {effects.values[..., 0].size} simulations; harmonic "
        f"OOR on wheels '{s.wheels}', straight track without irregularity, sleeper passing "
        f"{'on' if s.sleeper_passing else 'off'}, {s.settle_s:g} s settling then extremes over "
        f"{s.measure_s:g} s; static wheel load {effects.static_force_n / 1e3:.1f} kN."
        + (f" Sweep wall time {elapsed_s:.1f} s." if elapsed_s is not None else "")
    )
    p2 = p2_mode(None, float(effects.speeds_mps[0]))
    rows = []
    for v in effects.speeds_mps:
        for band in (None, 100.0):
            try:
                ex = explain_most_influential_order(
                    effects, float(v), p2.frequency_hz, max_frequency_hz=band
                )
            except InputError:
                continue
            rows.append(
                [
                    f"{v * 3.6:.0f}",
                    "all" if band is None else f"<= {band:g} Hz",
                    ex.order,
                    f"{ex.frequency_hz:.1f}",
                    f"{ex.p2_hz:.2f}",
                    ex.p2_order,
                    "yes" if ex.matches_p2 else "no",
                ]
            )
    report.table(
        [
            "speed (km/h)",
            "orders",
            "most influential order",
            "its frequency (Hz)",
            "model P2 (Hz)",
            "order nearest P2",
            "matches",
        ],
        rows,
        "Most influential order (force range summed over run-outs) vs the P2 mode, "
        "over all orders and over the orders up to 100 Hz (seed: 8th at 70 km/h, 5th "
        "at 120 km/h)",
    )
    trows = []
    for i, v in enumerate(th.speeds_mps):
        for j, o in enumerate(th.orders):
            if math.isfinite(th.runout_limit_m[i, j]):
                trows.append(
                    [
                        f"{v * 3.6:.0f}",
                        int(o),
                        f"{th.max_force_m[i, j] * 1e3:.3f}"
                        if math.isfinite(th.max_force_m[i, j])
                        else "-",
                        f"{th.min_force_m[i, j] * 1e3:.3f}"
                        if math.isfinite(th.min_force_m[i, j])
                        else "-",
                        f"{th.runout_limit_m[i, j] * 1e3:.3f}",
                    ]
                )
    report.table(
        ["speed (km/h)", "order", "200 kN at (mm)", "49 kN at (mm)", "threshold (mm)"],
        trows or [["-", "-", "-", "-", "-"]],
        "Orders reaching a force limit within the grid (seed, 70 km/h, 8th order: "
        "0.24 mm / 0.16 mm)",
    )
    if limits_note:
        report.text(limits_note)
    near = [
        m
        for m in model_modes(None, float(effects.speeds_mps[0]))
        if 90.0 <= m.frequency_hz <= 140.0
    ]
    report.text(
        "The seed's 116 Hz vertical bogie-frame mode (excited by the 23rd order at 70 km/h) has "
        "no counterpart in this rigid-frame model; its modes between 90 and 140 Hz: "
        + (
            "; ".join(
                f"{m.frequency_hz:.1f} Hz ({m.dominant} {m.share[m.dominant]:.0%})" for m in near
            )
            or "none"
        )
        + "."
    )
    report.section("Vertical wheel-rail force")
    for i in range(len(effects.speeds_mps)):
        _force_figure(report, effects, i, f"Force map {i + 1}")
    _order_figure(report, effects, p2.frequency_hz)
    _threshold_figure(report, th)
    report.section("Accelerations")
    for i in range(len(effects.speeds_mps)):
        _acc_figure(report, effects, i)
    report.section("Data")
    report.links(files)
    return report.write()


def run_effects(
    orders: Sequence[int],
    runouts_m: Sequence[float],
    speeds_mps: Sequence[float],
    out: str | Path,
    *,
    scheduler: str | None = None,
    n_workers: int = 2,
    serial: bool = False,
    settings: EffectsSettings | None = None,
    command: Sequence[str] = (),
) -> int:
    """Run the map and write its report (the ``polywear effects`` command).

    Returns:
        0; prints the page path, the most influential orders and the thresholds found.
    """
    t0 = time.perf_counter()
    effects = effects_map(
        orders,
        runouts_m,
        speeds_mps,
        scheduler=scheduler,
        n_workers=n_workers,
        serial=serial,
        settings=settings,
    )
    elapsed = time.perf_counter() - t0
    page = write_effects_report(
        out, effects, subtitle=" ".join(shlex.quote(c) for c in command), elapsed_s=elapsed
    )
    th = runout_thresholds(effects)
    print(f"{effects.values[..., 0].size} simulations in {elapsed:.1f} s")
    p2 = p2_mode(None, float(effects.speeds_mps[0])).frequency_hz
    for i, v in enumerate(effects.speeds_mps):
        ex = explain_most_influential_order(effects, float(v), p2)
        low = (
            explain_most_influential_order(effects, float(v), p2, max_frequency_hz=100.0)
            if excitation_frequency_hz(int(effects.orders.min()), float(v)) <= 100.0
            else ex
        )
        found = [
            f"{o}: {th.runout_limit_m[i, j] * 1e3:.3f} mm"
            for j, o in enumerate(th.orders)
            if math.isfinite(th.runout_limit_m[i, j])
        ]
        print(
            f"{v * 3.6:.0f} km/h: most influential order {ex.order} ({ex.frequency_hz:.1f} Hz;"
            f" up to 100 Hz: {low.order}; P2 {ex.p2_hz:.1f} Hz -> order {ex.p2_order});"
            " thresholds " + (", ".join(found) or "none in the grid")
        )
    print(f"report: {page}")
    return 0
