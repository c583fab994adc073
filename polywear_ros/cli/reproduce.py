"""``polywear reproduce [--only NAME] [--full] --out DIR``: the seed's results against ours."""

from __future__ import annotations

import argparse

__all__ = ["add_parser", "run"]


def add_parser(sub: argparse._SubParsersAction) -> None:
    """Add the ``reproduce`` subcommand to the ``polywear`` parser."""
    rep = sub.add_parser(
        "reproduce",
        help="seed tables and figures against ours: one HTML page (docs/decisions.md D57)",
    )
    rep.add_argument("--out", required=True, help="output folder (index.html, PNGs, rows.json)")
    rep.add_argument("--only", default=None, metavar="NAME", help="run one entry")
    rep.add_argument(
        "--full", action="store_true", help="seed-scale versions (a benchmark: minutes to hours)"
    )
    rep.add_argument("--list", action="store_true", help="list the entries and exit")
    rep.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run the command."""
    from polywear_ros.programs.reproduce.entries import ENTRIES
    from polywear_ros.programs.reproduce.page import reproduce

    if args.list:
        for e in ENTRIES:
            print(f"{e.name}: {e.title}")
        return 0
    path, results = reproduce(args.out, only=args.only, full=args.full, entries=ENTRIES)
    rows = [row for r in results for row in r.rows]
    numbers = sum(row.ours is not None for row in rows)
    print(f"{path}: {len(results)} entries, {len(rows)} rows, {numbers} with a number")
    return 0
