"""The store's commands with bad input, and the Table 5-1 example (issue 13).

Bad input gives one line on stderr and exit code 2, and nothing already stored is lost: a
non-bag file among the bags (the others are stored), an unknown vehicle in ``reprofile``, a store
URL that cannot be reached, an odometer going backwards. The example's numbers are checked
against the seed's (Table 5-1 and the text under Figure 5-9) and the analytic two-point growth.
"""

from __future__ import annotations

import math
from pathlib import Path

import fleet_synth as fs
import monitor_synth as ms
import pytest

from polywear_ros.cli.main import main
from polywear_ros.io.store import open_store
from polywear_ros.programs.fleet.example import load_example, read_example

SPEC = fs.FleetSpec(vehicles=(0,), runs=3, axles=1)


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    root = tmp_path_factory.mktemp("bags")
    paths = fs.write_fleet(root, SPEC)["V01"]
    config = ms.monitor_config(root / "monitor.yaml", rotation_source="speed")
    junk = root / "V01" / "notes.txt"
    junk.write_text("not a bag\n")
    return {"root": root / "V01", "config": config, "junk": junk, "run0": paths[0]}


def _err_lines(capsys: pytest.CaptureFixture[str]) -> list[str]:
    return [line for line in capsys.readouterr().err.splitlines() if line.strip()]


def test_non_bag_among_bags(
    bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    url = f"sqlite:///{tmp_path / 's.sqlite'}"
    runs = sorted(p for p in bags["root"].iterdir() if p.is_dir())
    args = ["ingest", *map(str, runs[:2]), str(bags["junk"]), str(runs[2])]
    args += ["--vehicle", "V01", "--store", url, "--serial", "--config", str(bags["config"])]
    assert main(args) == 2
    err = _err_lines(capsys)
    assert len(err) == 1
    assert err[0].startswith(f"polywear: error: {bags['junk']}: ")
    assert err[0].endswith("(skipped)")
    with open_store(url) as store:
        assert set(store.sources()) == {"bag:run00", "bag:run01", "bag:run02"}


def test_unknown_vehicle_in_reprofile(
    bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    url = f"sqlite:///{tmp_path / 's.sqlite'}"
    assert main(["ingest", str(bags["run0"]), "--vehicle", "V01", "--store", url, "--serial",
                 "--config", str(bags["config"])]) == 0  # fmt: skip
    capsys.readouterr()
    with open_store(url) as store:
        before = store.counts()
    code = main(["reprofile", "--vehicle", "V99", "--wheel", "1L", "--odometer-km", "5",
                 "--store", url])  # fmt: skip
    assert code == 2
    assert _err_lines(capsys) == [
        "polywear: error: --vehicle: got 'V99', expected a vehicle of the store (V01)"
    ]
    code = main(["reprofile", "--vehicle", "V01", "--wheel", "9X", "--odometer-km", "5",
                 "--store", url])  # fmt: skip
    assert code == 2
    assert len(_err_lines(capsys)) == 1
    with open_store(url) as store:
        assert store.counts() == before
    # a recorded re-profiling, then one before it: refused
    assert main(["reprofile", "--vehicle", "V01", "--wheel", "1L", "--odometer-km",
                 "100001", "--store", url]) == 0  # fmt: skip
    assert main(["reprofile", "--vehicle", "V01", "--wheel", "1L", "--odometer-km",
                 "100000.5", "--store", url]) == 2  # fmt: skip
    assert "odometer goes backwards" in _err_lines(capsys)[-1]


def test_unreachable_store(bags: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    for args in (
        ["ingest", str(bags["run0"]), "--vehicle", "V01", "--serial"],
        ["reprofile", "--vehicle", "V01", "--wheel", "1L", "--odometer-km", "1"],
        ["fleet", "report", "--out", "unused"],
    ):
        assert main([*args, "--store", "postgresql://nobody@127.0.0.1:1/none"]) == 2
        err = _err_lines(capsys)
        assert len(err) == 1
        assert "127.0.0.1:1/none: cannot be opened" in err[0]


def test_odometer_going_backwards(
    bags: dict[str, Path], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    url = f"sqlite:///{tmp_path / 's.sqlite'}"
    runs = sorted(p for p in bags["root"].iterdir() if p.is_dir())
    common = ["--vehicle", "V01", "--store", url, "--serial", "--config", str(bags["config"])]
    assert main(["ingest", str(runs[0]), str(runs[1]), *common]) == 0
    capsys.readouterr()
    with open_store(url) as store:
        before = store.estimates()
    # run 2 (a day later) claiming an odometer below run 1's
    assert main(["ingest", str(runs[2]), "--odometer-start-km", "100001", *common]) == 2
    err = _err_lines(capsys)
    assert len(err) == 1
    assert "odometer goes backwards" in err[0]
    with open_store(url) as store:
        assert store.estimates() == before


def test_table5_1_example(tmp_path: Path) -> None:
    url = f"sqlite:///{tmp_path / 'ex.sqlite'}"
    doc = read_example()
    with open_store(url) as store:
        assert load_example(store) == 4
        assert load_example(store) == 0  # idempotent
        est = store.estimates(doc["vehicle"], doc["wheel"])
        events = store.events(doc["vehicle"], doc["wheel"])
    # the seed's numbers (Table 5-1; the text under Figure 5-9)
    assert [(r.odometer_km, r.dominant_order_level_db) for r in est] == [
        (104_800.0, 21.51),
        (104_800.0, 12.0),
        (132_200.0, 18.96),
        (154_600.0, 22.74),
    ]
    assert [(e.kind, e.odometer_km) for e in events] == [("reprofile", 104_800.0)]
    # level -> run-out of a pure harmonic: 2 x 10^(L/20) um
    assert est[2].runout_m == pytest.approx(2 * 10 ** (18.96 / 20) * 1e-6, rel=1e-12)


def test_table5_1_example_command(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["fleet", "example", "--store", str(tmp_path / "ex.sqlite")]) == 0
    out = capsys.readouterr().out
    # two points: (18.96 - 12) dB over 27.4 (1000 km): 0.254 dB per 1000 km; the 21.51 dB limit
    # at (21.51 - 12) / 0.254 = 37,400 km; at 49,800 km 12 + 0.254 x 49.8 = 24.65 dB
    slope = (18.96 - 12.0) / 27.4
    assert f"growth {slope:.3f} dB per 1000 km" in out
    limit_km = (21.51 - 12.0) / slope * 1000
    assert f"limit at {limit_km:,.0f} km after it" in out
    assert f"predicts {12.0 + slope * 49.8:.2f} dB at 49,800 km, measured 22.74 dB" in out
    assert not math.isnan(slope)
