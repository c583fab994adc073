"""``polywear study order19 [--full] --out DIR``: the field's order 19 against the model (D59)."""

from __future__ import annotations

import argparse

__all__ = ["add_parser", "run_order19"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``study`` subcommand (with ``order19``) to the ``polywear`` parser."""
    study = sub.add_parser("study", help="studies of the seed's open questions (issue 16)")
    study_sub = study.add_subparsers(dest="study_command", required=True)
    o19 = study_sub.add_parser(
        "order19",
        help="which mechanisms make the field's order 19 grow at 70 km/h (docs/decisions.md D59)",
    )
    o19.add_argument(
        "--out", required=True, help="output folder (index.html, order19.png, CSV, JSON)"
    )
    o19.add_argument(
        "--full", action="store_true", help="fine sweeps (a benchmark, not a test: about 2 min)"
    )
    o19.set_defaults(func=run_order19)


def run_order19(args: argparse.Namespace) -> int:
    """Run ``polywear study order19``: the sweeps, the files and the summary table printed."""
    from polywear_ros.programs.studies.order19 import order19_study, write_order19_study

    study = order19_study(full=args.full)
    paths = write_order19_study(study, args.out)
    f1, f2 = study.field_rates_db_per_1000km
    print(
        f"order 19 at {study.speed_mps * 3.6:.0f} km/h ({study.frequency_hz:.1f} Hz), "
        f"locomotive 1L: model {study.nominal_rate_db_per_1000km:+.3f} dB/1000 km, "
        f"field {f1:+.3f} / {f2:+.3f} dB/1000 km"
    )
    header = ("parameter", "range", "rate dB/1000 km", "positive at")
    rows = [r[:4] for r in study.summary_rows()]
    widths = [max(len(str(x)) for x in col) for col in zip(header, *rows, strict=False)]
    for row in (header, *rows):
        print("  ".join(str(x).ljust(w) for x, w in zip(row, widths, strict=True)))
    print("wrote " + ", ".join(str(p) for p in paths.values()))
    return 0
