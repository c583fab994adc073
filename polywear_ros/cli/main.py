"""The ``polywear`` command (docs/architecture.md section 8).

Subcommands: ``run`` (what ``ros2 run`` does), ``launch`` (what ``ros2 launch`` does with a
YAML launch file, docs/decisions.md D28), ``bag info``, ``bag play``, ``bag record``,
``bag reindex``, ``bag convert``, ``analyze``, ``calibrate``, ``compare`` and ``demo``; the
condition store's ``ingest``, ``reprofile`` and ``fleet report`` (cli/fleet.py). Bad input
gives one line on stderr and exit code 2, never a traceback.
"""

from __future__ import annotations

import argparse
import os
import sys
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from polywear_ros.core.errors import InputError, PolywearError

__all__ = ["main"]


def _cmd_run(args: argparse.Namespace) -> int:
    from polywear_ros.cli.launcher import executable_path, node_environment

    path = executable_path(args.executable)
    sys.stdout.flush()
    os.execve(str(path), [str(path), *args.node_args], node_environment())
    return 0  # pragma: no cover - execv does not return


def _cmd_launch(args: argparse.Namespace) -> int:
    from polywear_ros.cli.launch_file import (
        declared_arguments,
        find_launch_file,
        load_launch_file,
        parse_launch_arguments,
    )
    from polywear_ros.cli.launcher import Suite

    # As ros2 launch: <file> or <package> <file name>, then name:=value arguments.
    targets = [item for item in args.target if ":=" not in item]
    values = parse_launch_arguments([item for item in args.target if ":=" in item])
    if len(targets) == 1:
        path = Path(targets[0])
        if not path.is_file():
            raise InputError("launch file", targets[0], "an existing *.launch.yaml file")
    elif len(targets) == 2:
        path = find_launch_file(targets[0], targets[1])
    else:
        raise InputError("launch", " ".join(targets), "<file> or <package> <file name>")
    if args.show_args:
        for argument in declared_arguments(path):
            default = "required" if argument.default is None else f"default {argument.default!r}"
            print(f"{argument.name} ({default}): {argument.description}")
        return 0
    return Suite(load_launch_file(path, values).nodes).run()


def _cmd_bag_info(args: argparse.Namespace) -> int:
    from polywear_ros.io.bags import bag_info, format_info

    print(format_info(bag_info(args.bag)))
    return 0


def _run_node(executable: str, parameters: dict[str, Any], extra: Sequence[str] = ()) -> int:
    from polywear_ros.cli.launcher import node_command

    command = node_command(executable, None, parameters, extra)
    sys.stdout.flush()
    os.execv(command[0], command)
    return 0  # pragma: no cover


def _cmd_bag_play(args: argparse.Namespace) -> int:
    from polywear_ros.io.bags import check_types

    check_types(args.bag, args.topics or None)  # fail here with one line, before ROS starts
    parameters: dict[str, Any] = {
        "bag_path": str(Path(args.bag).resolve()),
        "rate": args.rate,
        "loop": args.loop,
        "start_offset_s": args.start_offset,
        "wait_for_subscribers": args.wait_for_subscribers,
        "wait_timeout_s": args.wait_timeout,
    }
    if args.topics:
        parameters["topics"] = list(args.topics)
    if args.remap:
        parameters["remap"] = list(args.remap)
    if args.clock is not None:
        parameters["publish_clock"] = True
        parameters["clock_rate_hz"] = args.clock
    return _run_node("bag_replay", parameters)


def _cmd_bag_record(args: argparse.Namespace) -> int:
    if not args.topics and not args.all:
        print("polywear: error: topics: got none, expected topic names or --all", file=sys.stderr)
        return 2
    parameters: dict[str, Any] = {
        "output": str(Path(args.output).resolve()),
        "storage": args.storage,
    }
    if args.topics:
        parameters["topics"] = list(args.topics)
    if args.max_duration:
        parameters["max_duration_s"] = args.max_duration
    if args.max_messages:
        parameters["max_messages"] = args.max_messages
    if args.flush_period is not None:
        parameters["flush_period_s"] = args.flush_period
    return _run_node("bag_record", parameters)


def _cmd_bag_convert(args: argparse.Namespace) -> int:
    from polywear_ros.io.bags import bag_info, format_info
    from polywear_ros.io.convert import convert_csv

    convert_csv(args.csv, args.config, args.output, storage=args.storage)
    print(format_info(bag_info(args.output)))
    return 0


def _cmd_bag_reindex(args: argparse.Namespace) -> int:
    from polywear_ros.io.bag_reindex import format_reindex, reindex_bag

    print(format_reindex(reindex_bag(args.bag, backup=not args.no_backup)))
    return 0


def _cmd_demo(args: argparse.Namespace) -> int:
    from polywear_ros.cli.demo import run_demo

    return run_demo(out_dir=Path(args.out), rate=args.rate, regenerate=args.regenerate)


def _cmd_analyze(args: argparse.Namespace) -> int:
    from polywear_ros.cli.analyze import run

    return run(
        args.bag, as_json=args.json, config=args.config, limits=args.limits, model=args.model
    )


def _cmd_calibrate(args: argparse.Namespace) -> int:
    from polywear_ros.cli.calibrate import run

    return run(args.bag, model=args.model, output=args.output, figure=args.figure)


def _cmd_compare(args: argparse.Namespace) -> int:
    from polywear_ros.cli.compare import run

    return run(args.measured_bag, args.simulated_bag, as_json=args.json, out_dir=args.out)


def _cmd_effects(args: argparse.Namespace) -> int:
    from polywear_ros.programs.studies.effects import EffectsSettings
    from polywear_ros.programs.studies.effects_report import (
        parse_orders,
        parse_range_mm,
        run_effects,
    )

    settings = EffectsSettings(
        settle_s=args.settle,
        measure_s=args.measure,
        wheels=args.wheels,
        sleeper_passing=not args.no_sleeper_passing,
        config=args.config,
    )
    return run_effects(
        parse_orders(args.orders),
        parse_range_mm(args.runouts_mm),
        [v / 3.6 for v in args.speeds_kmh],
        args.out,
        scheduler=args.scheduler,
        n_workers=args.workers,
        serial=args.serial,
        settings=settings,
        command=[
            "polywear",
            "effects",
            "--orders",
            args.orders,
            "--runouts-mm",
            args.runouts_mm,
            "--speeds-kmh",
            *(f"{v:g}" for v in args.speeds_kmh),
        ],
    )


def _cmd_curving(args: argparse.Namespace) -> int:
    from polywear_ros.programs.studies.curving_report import run_curving

    command = ["polywear", "curving", "--out", args.out]
    command += ["--no-oor"] * args.no_oor + ["--lateral-irregularity"] * args.lateral_irregularity
    return run_curving(
        args.out,
        with_oor=not args.no_oor,
        vertical_only=not args.lateral_irregularity,
        command=command,
    )


def _cmd_predict(args: argparse.Namespace) -> int:
    from polywear_ros.cli.predict import predict_command

    return predict_command(
        args.config,
        args.out,
        iterations=args.iterations,
        speed_kmh=args.speed_kmh,
        revolutions=args.revolutions,
        amplification=args.amplification,
        resume=args.resume,
        over_ros=args.over_ros,
    )


def _cmd_tendency(args: argparse.Namespace) -> int:
    from polywear_ros.cli.predict import tendency_command

    return tendency_command(
        args.out,
        speeds_kmh=args.speeds_kmh,
        fmax_hz=args.fmax,
        model_config=args.model_config,
        with_rail=not args.no_rail,
    )


def _cmd_convergence(args: argparse.Namespace) -> int:
    from polywear_ros.cli.predict import convergence_command

    return convergence_command(
        args.out,
        speed_kmh=args.speed_kmh,
        random_revolutions=args.random_revolutions,
        harmonic_revolutions=args.harmonic_revolutions,
        model_config=args.model_config,
        seed=args.seed,
    )


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``polywear``."""
    parser = argparse.ArgumentParser(
        prog="polywear", description="Railway wheel polygonization: prediction and monitoring."
    )
    sub = parser.add_subparsers(dest="command", required=True)

    run = sub.add_parser("run", help="run a node executable (like ros2 run polywear_ros <node>)")
    run.add_argument("executable")
    run.add_argument("node_args", nargs=argparse.REMAINDER)
    run.set_defaults(func=_cmd_run)

    launch = sub.add_parser(
        "launch",
        help="run a ROS 2 launch file (YAML frontend), like ros2 launch",
        description="Run a launch file of the ROS 2 YAML frontend (the subset of "
        "docs/decisions.md D28): polywear launch <file> [name:=value ...] or "
        "polywear launch <package> <file name> [name:=value ...].",
    )
    launch.add_argument(
        "target", nargs="+", help="<file> or <package> <file name>, then name:=value arguments"
    )
    launch.add_argument(
        "-s", "--show-args", action="store_true", help="list the file's launch arguments"
    )
    launch.set_defaults(func=_cmd_launch)

    bag = sub.add_parser("bag", help="rosbag2 bags: info, play, record, reindex, convert")
    bag_sub = bag.add_subparsers(dest="bag_command", required=True)
    info = bag_sub.add_parser("info", help="summary of a bag (like ros2 bag info)")
    info.add_argument("bag")
    info.set_defaults(func=_cmd_bag_info)

    play = bag_sub.add_parser("play", help="replay a bag (like ros2 bag play)")
    play.add_argument("bag")
    play.add_argument("--rate", type=float, default=1.0, help="replay rate (default 1.0)")
    play.add_argument("--loop", action="store_true")
    play.add_argument("--start-offset", type=float, default=0.0, help="skip this many s")
    play.add_argument("--topics", nargs="+", default=[])
    play.add_argument("--remap", nargs="+", default=[], help="from:=to rules")
    play.add_argument(
        "--clock",
        type=float,
        nargs="?",
        const=100.0,
        default=None,
        help="publish /clock at this rate in Hz (default 100)",
    )
    play.add_argument("--wait-for-subscribers", type=int, default=1)
    play.add_argument("--wait-timeout", type=float, default=30.0)
    play.set_defaults(func=_cmd_bag_play)

    record = bag_sub.add_parser("record", help="record topics into a bag (like ros2 bag record)")
    record.add_argument("topics", nargs="*")
    record.add_argument("-a", "--all", action="store_true", help="record every topic")
    record.add_argument("-o", "--output", required=True, help="bag folder to write")
    record.add_argument("-s", "--storage", choices=("mcap", "sqlite3"), default="mcap")
    record.add_argument("--max-duration", type=float, default=0.0, help="stop after s")
    record.add_argument("--max-messages", type=int, default=0)
    record.add_argument(
        "--flush-period",
        type=float,
        default=None,
        help="put what was recorded on disk every s (default 1; a kill loses at most that)",
    )
    record.set_defaults(func=_cmd_bag_record)

    reindex = bag_sub.add_parser(
        "reindex",
        help="rebuild a bag a killed recorder left (like ros2 bag reindex): every whole chunk",
    )
    reindex.add_argument("bag", help="the bag folder")
    reindex.add_argument(
        "--no-backup", action="store_true", help="do not keep the original as <bag>.orig"
    )
    reindex.set_defaults(func=_cmd_bag_reindex)

    convert = bag_sub.add_parser("convert", help="CSV of axle-box acceleration -> bag")
    convert.add_argument("csv")
    convert.add_argument("--config", required=True, help="channel map and block length (YAML)")
    convert.add_argument("-o", "--output", required=True)
    convert.add_argument("-s", "--storage", choices=("mcap", "sqlite3"), default="mcap")
    convert.set_defaults(func=_cmd_bag_convert)

    analyze = sub.add_parser(
        "analyze",
        help="per-wheel OOR, alert level and distance to limit "
        "of a bag's axle-box acceleration (offline)",
    )
    analyze.add_argument("bag")
    analyze.add_argument("--json", action="store_true", help="one JSON object on stdout")
    analyze.add_argument(
        "--config",
        default=None,
        help="monitor parameter file (default: the defaults of config/monitor.yaml)",
    )
    analyze.add_argument("--limits", default=None, help="order/speed limits file (CSV/YAML)")
    analyze.add_argument(
        "--model",
        default=None,
        help="model file of the FRF (e.g. from polywear calibrate; overrides model_config)",
    )
    analyze.set_defaults(func=_cmd_analyze)

    calibrate = sub.add_parser(
        "calibrate",
        help="identify track stiffness/damping and the roughness level from a bag's "
        "axle-box PSD; write a calibrated model file",
    )
    calibrate.add_argument("bag")
    calibrate.add_argument("--model", default="config/locomotive.yaml", help="nominal model")
    calibrate.add_argument("-o", "--output", required=True, help="calibrated model YAML")
    calibrate.add_argument("--figure", default=None, help="fit figure PNG (default: output .png)")
    calibrate.set_defaults(func=_cmd_calibrate)

    compare = sub.add_parser(
        "compare",
        help="band levels of a measured bag against a recorded simulated bag's spread (offline)",
    )
    compare.add_argument("measured_bag")
    compare.add_argument("simulated_bag")
    compare.add_argument("--json", action="store_true", help="one JSON object on stdout")
    compare.add_argument("--out", default=None, help="folder for compare.json and index.html")
    compare.set_defaults(func=_cmd_compare)

    effects = sub.add_parser(
        "effects",
        help="effects of OOR on the locomotive: force and "
        "acceleration maps over order and run-out, limits file (seed 5.4.4)",
    )
    effects.add_argument("--orders", default="1-40", help="OOR orders, e.g. 1-40 or 5,8,23")
    effects.add_argument(
        "--runouts-mm",
        default="0:0.6:0.05",
        help="radius run-outs in mm, start:stop:step or a comma list",
    )
    effects.add_argument("--speeds-kmh", type=float, nargs="+", default=[70.0, 120.0])
    effects.add_argument(
        "--scheduler", default=None, help="existing Dask scheduler tcp://host:port"
    )
    effects.add_argument("--workers", type=int, default=2, help="local Dask workers (default 2)")
    effects.add_argument("--serial", action="store_true", help="run in this process, no Dask")
    effects.add_argument("--settle", type=float, default=1.0, help="settling time per run (s)")
    effects.add_argument("--measure", type=float, default=1.0, help="measuring time per run (s)")
    effects.add_argument(
        "--wheels",
        choices=("all", "axle1"),
        default="all",
        help="wheels with the OOR (default all eight)",
    )
    effects.add_argument(
        "--no-sleeper-passing",
        action="store_true",
        help="switch the sleeper passing stiffness variation off",
    )
    effects.add_argument("--config", default=None, help="locomotive parameter file")
    effects.add_argument("--out", default="out/effects", help="output folder")
    effects.set_defaults(func=_cmd_effects)

    curving = sub.add_parser(
        "curving",
        help="curve negotiation with and without OOR (seed "
        "5.4.3, Table 5-2): indices CSV, figures, index.html",
    )
    curving.add_argument("--out", default="out/curving", help="output folder")
    curving.add_argument("--no-oor", action="store_true", help="only the run with round wheels")
    curving.add_argument(
        "--lateral-irregularity",
        action="store_true",
        help="FRA 5 also on the lateral channels (default: vertical only)",
    )
    curving.set_defaults(func=_cmd_curving)

    demo = sub.add_parser("demo", help="the demo of make demo")
    demo.add_argument("--out", default="out/demo", help="output folder")
    demo.add_argument("--rate", type=float, default=5.0, help="replay rate")
    demo.add_argument("--regenerate", action="store_true", help="rebuild the sample bag")
    demo.set_defaults(func=_cmd_demo)

    pred = sub.add_parser("predict", help="OOR prediction loop in process (seed Figure 3-1)")
    pred.add_argument(
        "--config", default=None, help="scenario YAML (default config/predict_table3_1.yaml)"
    )
    pred.add_argument("--out", default="out/predict", help="output folder")
    pred.add_argument("--iterations", type=int, default=None)
    pred.add_argument("--speed-kmh", type=float, default=None)
    pred.add_argument("--revolutions", type=int, default=None, help="revolutions per iteration")
    pred.add_argument("--amplification", type=float, default=None, help="k")
    pred.add_argument("--resume", action="store_true", help="continue from <out>/state.npz")
    pred.add_argument(
        "--over-ros",
        action="store_true",
        help="run the loop through the ROS 2 nodes (vehicle_dynamics -> "
        "contact_wear -> oor_estimator) on an isolated domain; same result",
    )
    pred.set_defaults(func=_cmd_predict)

    tend = sub.add_parser("tendency", help="wear FRF by speed sweep and tendency curve")
    tend.add_argument("--out", default="out/tendency", help="output folder")
    tend.add_argument("--speeds-kmh", type=float, nargs="+", default=[70.0, 120.0])
    tend.add_argument("--fmax", type=float, default=500.0, help="highest frequency (Hz)")
    tend.add_argument("--model-config", default=None, help="dynamics parameter file")
    tend.add_argument("--no-rail", action="store_true", help="skip the rail irregularity sweep")
    tend.set_defaults(func=_cmd_tendency)

    conv = sub.add_parser("convergence", help="averaged wear against revolutions (seed 3.3.4)")
    conv.add_argument("--out", default="out/convergence", help="output folder")
    conv.add_argument("--speed-kmh", type=float, default=70.0)
    conv.add_argument("--random-revolutions", type=int, default=1000)
    conv.add_argument("--harmonic-revolutions", type=int, default=60)
    conv.add_argument("--model-config", default=None, help="dynamics parameter file")
    conv.add_argument("--seed", type=int, default=0)
    conv.set_defaults(func=_cmd_convergence)
    _add_store_commands(sub)
    from polywear_ros.cli.reproduce import add_parser as add_reproduce

    add_reproduce(sub)
    from polywear_ros.cli.study import add_parser as add_study

    add_study(sub)
    return parser


# -- the condition store (issue 13): ingest, reprofile, fleet report (cli/fleet.py) -----------


def _cmd_store(args: argparse.Namespace) -> int:
    from polywear_ros.cli import fleet

    if args.command == "fleet":
        runner = fleet.run_fleet_example if args.fleet_command == "example" else None
        return int((runner or fleet.run_fleet_report)(args))
    return int({"ingest": fleet.run_ingest, "reprofile": fleet.run_reprofile}[args.command](args))


def _add_store_commands(sub: Any) -> None:
    store_help = "store URL: sqlite:///file, a file path or postgresql://... (default "
    store_help += "sqlite:///polywear_store.sqlite)"
    ing = sub.add_parser("ingest", help="analyse bags on Dask into the condition store")
    ing.add_argument("bags", nargs="+", help="bags, storage files or folders of bags")
    ing.add_argument("--vehicle", required=True, help="vehicle id")
    ing.add_argument("--store", default=None, help=store_help)
    ing.add_argument("--scheduler", default=None, help="existing Dask scheduler tcp://host:port")
    ing.add_argument("--workers", type=int, default=2, help="local Dask workers (default 2)")
    ing.add_argument("--serial", action="store_true", help="run in this process, no Dask")
    ing.add_argument("--config", default=None, help="monitor parameter file")
    ing.add_argument("--limits", default=None, help="order/speed limits file (CSV/YAML)")
    ing.add_argument(
        "--odometer-start-km",
        type=float,
        default=None,
        help="odometer at the bag's distance 0, km (one bag; default: the bag's metadata "
        "custom_data polywear.odometer_start_km)",
    )
    ing.set_defaults(func=_cmd_store)
    rep = sub.add_parser("reprofile", help="record a re-profiling of a wheel in the store")
    rep.add_argument("--vehicle", required=True)
    rep.add_argument("--wheel", required=True, help="wheel id, e.g. 2L")
    rep.add_argument("--odometer-km", type=float, required=True, help="vehicle odometer, km")
    rep.add_argument("--measured-oor", default=None, help="CSV of the OOR after it (deg, um)")
    rep.add_argument("--date", default=None, help="ISO date/time (default now, UTC)")
    rep.add_argument("--store", default=None, help=store_help)
    rep.set_defaults(func=_cmd_store)
    fleet = sub.add_parser("fleet", help="fleet views of the condition store")
    fleet_sub = fleet.add_subparsers(dest="fleet_command", required=True)
    report = fleet_sub.add_parser("report", help="HTML + PNG: wheels ranked by distance to limit")
    report.add_argument("--store", default=None, help=store_help)
    report.add_argument("--out", required=True, help="output folder")
    report.add_argument("--config", default=None, help="monitor parameter file (the limit)")
    report.add_argument("--limits", default=None, help="order/speed limits file")
    report.add_argument(
        "--limit-mm", type=float, default=None, help="run-out limit, mm (default: the config's)"
    )
    report.add_argument(
        "--workers", type=int, default=1, help="processes drawing the figures (default 1)"
    )
    report.set_defaults(func=_cmd_store)
    example = fleet_sub.add_parser(
        "example", help="load the seed's Table 5-1 tracking test into the store; its forecast"
    )
    example.add_argument("--store", default=None, help=store_help)
    example.set_defaults(func=_cmd_store)


def main(argv: Sequence[str] | None = None) -> int:
    """Run ``polywear``; returns the exit code (2 for bad input)."""
    parser = build_parser()
    args = parser.parse_args(argv)
    try:
        return int(args.func(args))
    except PolywearError as exc:
        print(f"polywear: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    raise SystemExit(main())
