"""The ``polywear curving`` command: seed 5.4.3 curve negotiation as CSV, figures and a page.

Runs :func:`polywear_ros.programs.studies.curving.curve_negotiation` on the seed's Table 5-2 curve
(R = 300 m
right-hand, 80 m transitions, 200 m circular part, 125 mm cant, 70 km/h, FRA 5) with round
wheels and with the harmonic OOR of :class:`polywear_ros.programs.studies.curving.CurveCase` (order
8, 0.2 mm
run-out, all wheels), and writes:

* ``summary.csv``: the extremes over the circular part, raw and after the 2 m sliding mean,
  per run, with the reference limits the seed uses (UIC 518: sum of guiding forces
  10 + P0/3 kN with P0 the static axle load, Y/Q 0.8, Q 200 kN; EN 14363: dQ/Q 0.6);
* ``samples_<run>.csv``: per sample the distance, Y sum per wheelset, Y/Q, dQ/Q and Q per wheel,
  the flange normal force per wheel, the front cab accelerations;
* figures like seed Figures 5-17 to 5-21 (wheelset 1, outer wheel 1L, inner wheel 1R), raw and
  2 m mean, with and without OOR, and ``index.html``
  (:class:`polywear_ros.programs.report.HtmlReport`).
"""

from __future__ import annotations

import shlex
import time
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from polywear_ros.programs.studies.curving import CurveCase, CurvingIndices, curve_negotiation

if TYPE_CHECKING:
    from polywear_ros.programs.report import HtmlReport

__all__ = ["LIMITS", "run_curving", "write_curving_report"]

# Reference limits the seed draws (5.4.3): UIC 518:2009 and EN 14363:2016.
LIMITS = {"y_over_q": 0.8, "load_reduction": 0.6, "vertical_force_n": 200e3}
_LABELS = {False: "without OOR", True: "with OOR"}


def _guiding_force_limit_n(static_force_n: float) -> float:
    """UIC 518 limit of the sum of guiding forces, 10 kN + P0 / 3 (P0 static axle load)."""
    return 10e3 + 2.0 * static_force_n / 3.0


def _write_samples(path: Path, idx: CurvingIndices) -> Path:
    cols: list[tuple[str, np.ndarray]] = [("distance_m", idx.distance_m)]
    cols += [(f"y_sum_{a + 1}_n", idx.y_sum_n[a]) for a in range(idx.y_sum_n.shape[0])]
    for name, data in (
        ("y_over_q", idx.y_over_q),
        ("load_reduction", idx.load_reduction),
        ("vertical_force_n", idx.vertical_force_n),
        ("flange_normal_force_n", idx.flange_normal_force_n),
    ):
        if data is None:
            continue
        cols += [
            (f"{name.removesuffix('_n')}_{w}" + ("_n" if name.endswith("_n") else ""), data[k])
            for k, w in enumerate(idx.wheel_ids)
        ]
    cols += [
        ("cab_lateral_mps2", idx.cab_lateral_mps2),
        ("cab_vertical_mps2", idx.cab_vertical_mps2),
    ]
    table = np.column_stack([c for _, c in cols])
    np.savetxt(
        path, table, delimiter=",", header=",".join(n for n, _ in cols), comments="", fmt="%.6g"
    )
    return path


def _plot(
    report: HtmlReport,
    runs: dict[bool, CurvingIndices],
    spec: tuple[str, int | None],
    labels: tuple[str, str, str],
    *,
    scale: float = 1.0,
    limit: float | None = None,
) -> None:
    """One figure: raw (top) and 2 m mean (bottom) of an index, with and without OOR.

    Args:
        report: The page.
        runs: The runs by "with OOR".
        spec: (CurvingIndices attribute, row of a per-wheel/per-wheelset array or None).
        labels: (PNG name, y label, caption).
        scale: Factor on the values (1e-3 for kN).
        limit: Reference limit drawn in blue (unscaled), or None.
    """
    from polywear_ros.programs.report import new_figure  # noqa: PLC0415

    getter, row = spec
    name, ylabel, caption = labels
    fig = new_figure(9.0, 5.0)
    axes = fig.subplots(2, 1, sharex=True)
    colours = {False: "black", True: "red"}  # the seed's colours
    for oor, idx in sorted(runs.items(), reverse=True):  # round wheels drawn over the OOR run
        raw = np.asarray(getattr(idx, getter), dtype=np.float64)
        smooth = idx.smoothed(getter)
        if row is not None:
            raw, smooth = raw[row], smooth[row]
        axes[0].plot(idx.distance_m, raw * scale, color=colours[oor], lw=0.6, label=_LABELS[oor])
        axes[1].plot(idx.distance_m, smooth * scale, color=colours[oor], lw=0.9, label=_LABELS[oor])
    for ax, title in zip(axes, ("raw", "2 m sliding mean"), strict=True):
        if limit is not None:
            ax.axhline(limit * scale, color="blue", lw=0.8, label="limit")
            if getter == "y_sum_n":
                ax.axhline(-limit * scale, color="blue", lw=0.8)
        ax.set_ylabel(ylabel)
        ax.set_title(title, fontsize=9)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8, loc="best")
    axes[1].set_xlabel("track position of wheelset 1 (m)")
    report.figure(fig, name, caption)


def write_curving_report(
    out: str | Path,
    runs: dict[bool, CurvingIndices],
    case: CurveCase,
    subtitle: str = "",
    elapsed_s: float | None = None,
) -> Path:
    """Write the CSV files, figures and ``index.html`` of the curving study.

    Args:
        out: Output folder (created).
        runs: ``{False: indices without OOR, True: with OOR}`` (either may be missing).
        case: The curve case that was run.
        subtitle: Line under the title (the command).
        elapsed_s: Wall time of the runs (s), reported if given.

    Returns:
        Path of ``index.html``.
    """
    from polywear_ros.programs.report import HtmlReport  # noqa: PLC0415

    folder = Path(out)
    folder.mkdir(parents=True, exist_ok=True)
    summaries = {oor: idx.summary() for oor, idx in runs.items()}
    q0 = next(iter(runs.values())).static_force_n
    y_limit = _guiding_force_limit_n(q0)
    limits = {
        "y_sum_max_n": y_limit,
        "y_over_q_outer_max": LIMITS["y_over_q"],
        "load_reduction_inner_max": LIMITS["load_reduction"],
        "vertical_force_outer_max_n": LIMITS["vertical_force_n"],
    }
    keys = list(next(iter(summaries.values())))
    lines = ["index," + ",".join(_LABELS[o].replace(" ", "_") for o in summaries) + ",limit"]
    rows = []
    for key in keys:
        lim = limits.get(key.removesuffix("_2m"))
        vals = [summaries[o][key] for o in summaries]
        lines.append(
            f"{key},"
            + ",".join(f"{v:.6g}" for v in vals)
            + f",{'' if lim is None else f'{lim:.6g}'}"
        )
        rows.append([key, *(float(v) for v in vals), "-" if lim is None else float(lim)])
    summary_csv = folder / "summary.csv"
    summary_csv.write_text("\n".join(lines) + "\n", encoding="utf-8")
    files = [summary_csv] + [
        _write_samples(folder / f"samples_{_LABELS[o].replace(' ', '_')}.csv", idx)
        for o, idx in runs.items()
    ]

    report = HtmlReport(
        folder, "Curve negotiation with and without wheel OOR (seed 5.4.3)", subtitle
    )
    report.section("Summary")
    lost = {o: idx.contact_lost for o, idx in runs.items()}
    flange = {
        o: (
            float(np.max(idx.flange_penetration_m))
            if idx.flange_penetration_m is not None
            else float("nan")
        )
        for o, idx in runs.items()
    }
    report.text(
        f"Seed Table 5-2: R = {abs(case.radius_m):g} m "
        f"({'right' if case.radius_m < 0 else 'left'}-hand, outer wheels "
        f"{'left' if case.radius_m < 0 else 'right'}), {case.transition_m:g} m transitions, "
        f"{case.circular_m:g} m circular part, {case.cant_m * 1e3:g} mm cant, "
        f"{case.speed_mps * 3.6:g} km/h, irregularity {case.spectrum} "
        f"({'vertical channels only' if case.vertical_only else 'vertical and lateral'}, seed "
        f"{case.irregularity_seed}); OOR: harmonic order {case.oor_order}, "
        f"{case.oor_runout_m * 1e3:g} mm run-out on all wheels. Static wheel load Q0 = "
        f"{q0 / 1e3:.1f} kN. Extremes over the circular part (all wheelsets on it). Contact "
        "lost: "
        + ", ".join(f"{_LABELS[o]} {'yes' if v else 'no'}" for o, v in lost.items())
        + "; largest flange penetration (lateral rail deflection at the flange): "
        + ", ".join(f"{_LABELS[o]} {v * 1e3:.2f} mm" for o, v in flange.items())
        + "."
        + (f" Wall time {elapsed_s:.1f} s." if elapsed_s is not None else "")
    )
    report.table(
        ["index", *(_LABELS[o] for o in summaries), "limit"],
        rows,
        "Extremes on the circular part (N, -, m/s^2); _2m: after the 2 m sliding mean "
        "(UIC 518 / EN 14363). Limits: sum of guiding forces 10 kN + P0/3, Y/Q 0.8, "
        "Q 200 kN (UIC 518), dQ/Q 0.6 (EN 14363)",
    )
    report.section("Safety indices (seed Figures 5-17 to 5-19)")
    _plot(
        report,
        runs,
        ("y_sum_n", 0),
        (
            "y_sum",
            "Y sum (kN)",
            "Sum of guiding forces of wheelset 1 (kN), raw and 2 m mean (seed Figure 5-17)",
        ),
        scale=1e-3,
        limit=y_limit,
    )
    outer = 0 if case.radius_m < 0 else 1
    inner = 1 - outer
    wid = next(iter(runs.values())).wheel_ids
    _plot(
        report,
        runs,
        ("y_over_q", outer),
        (
            "y_over_q",
            f"Y/Q {wid[outer]}",
            f"Derailment coefficient of the outer wheel {wid[outer]} (seed Figure 5-18)",
        ),
        limit=LIMITS["y_over_q"],
    )
    _plot(
        report,
        runs,
        ("load_reduction", inner),
        (
            "load_reduction",
            f"dQ/Q {wid[inner]}",
            f"Load reduction of the inner wheel {wid[inner]} (seed Figure 5-19)",
        ),
        limit=LIMITS["load_reduction"],
    )
    report.section("Running behaviour and track loading (seed Figures 5-20, 5-21)")
    _plot(
        report,
        runs,
        ("cab_lateral_mps2", None),
        (
            "cab_lateral",
            "a_y (m/s^2)",
            "Lateral acceleration of the front cab (m/s^2) (seed Figure 5-20 a)",
        ),
    )
    _plot(
        report,
        runs,
        ("cab_vertical_mps2", None),
        (
            "cab_vertical",
            "a_z (m/s^2)",
            "Vertical acceleration of the front cab (m/s^2) (seed Figure 5-20 b)",
        ),
    )
    _plot(
        report,
        runs,
        ("vertical_force_n", outer),
        (
            "vertical_force",
            f"Q {wid[outer]} (kN)",
            f"Vertical force of the outer wheel {wid[outer]} (kN) (seed Figure 5-21)",
        ),
        scale=1e-3,
        limit=LIMITS["vertical_force_n"],
    )
    report.section("Data")
    report.links(files)
    return report.write()


def run_curving(
    out: str | Path,
    *,
    with_oor: bool = True,
    vertical_only: bool = True,
    command: Sequence[str] = (),
) -> int:
    """Run the Table 5-2 curve without (and with) OOR and write the report.

    Args:
        out: Output folder.
        with_oor: Also run with the case's OOR (``--no-oor`` turns it off).
        vertical_only: FRA 5 on the vertical channels only (else also the lateral ones).
        command: The command line, for the page's subtitle.

    Returns:
        0; prints the page path and the main indices.
    """
    case = CurveCase(vertical_only=vertical_only)
    t0 = time.perf_counter()
    runs = {
        oor: curve_negotiation(case, with_oor=oor)
        for oor in ((False, True) if with_oor else (False,))
    }
    elapsed = time.perf_counter() - t0
    page = write_curving_report(out, runs, case, " ".join(shlex.quote(c) for c in command), elapsed)
    for oor, idx in runs.items():
        s = idx.summary()
        print(
            f"{_LABELS[oor]}: Y sum {s['y_sum_max_n'] / 1e3:.1f} kN "
            f"(2 m {s['y_sum_max_n_2m'] / 1e3:.1f}), Y/Q {s['y_over_q_outer_max']:.3f} "
            f"(2 m {s['y_over_q_outer_max_2m']:.3f}), dQ/Q {s['load_reduction_inner_max']:.3f}"
            f" (2 m {s['load_reduction_inner_max_2m']:.3f}), Q max "
            f"{s['vertical_force_outer_max_n'] / 1e3:.1f} kN, contact lost "
            f"{'yes' if idx.contact_lost else 'no'}"
        )
    print(page)
    return 0
