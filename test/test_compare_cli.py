"""``polywear compare <measured bag> <simulated bag>``: the offline comparison (D41).

Bags from the demo generator: a measured one with a 19th-order polygon (0.25 mm) on 2L and 2R,
and a simulated reference with round wheels on another random track of the same class (FRA 5 +
ISO 3095 + 5 dB roughness), both at 70 km/h. The polygon channel's order-19 band must be above
the reference's spread, and clearly higher than a healthy channel's; bad or incompatible bags
give one line on stderr and exit 2.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from polywear_ros.cli.main import main
from polywear_ros.programs.studies.demo_data import DemoBagConfig, write_demo_bag

ROOT = Path(__file__).resolve().parents[1]


def _bag(folder: Path, name: str, **params: object) -> Path:
    base: dict[str, object] = {
        "duration_s": 4.0,
        "speed_kmh": 70.0,
        "track_length_m": 170.0,
        "rail_roughness": "iso3095",
        "rail_roughness_offset_db": 5.0,
    }
    cfg = DemoBagConfig.from_params({**base, **params})
    path = folder / name
    write_demo_bag(path, cfg, base_dir=ROOT, progress=False)
    return path


@pytest.fixture(scope="module")
def bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, Path]:
    folder = tmp_path_factory.mktemp("compare_bags")
    return {
        "measured": _bag(folder, "measured", track_seed=11, seed=11),
        "simulated": _bag(
            folder,
            "simulated",
            track_seed=12,
            seed=12,
            duration_s=6.0,
            polygon_wheels=[],
            healthy_runout_m=0.0,
        ),
        "fast": _bag(folder, "fast", track_seed=13, seed=13, speed_kmh=100.0, track_length_m=170.0),
    }


def test_compare_json_flags_the_polygon_channel(
    bags: dict[str, Path], capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    out = tmp_path / "report"
    code = main(
        ["compare", str(bags["measured"]), str(bags["simulated"]), "--json", "--out", str(out)]
    )
    assert code == 0
    doc = json.loads(capsys.readouterr().out)
    by = {c["channel"]: {b["label"]: b for b in c["bands"]} for c in doc["channels"]}
    poly, healthy = by["axle2_left_z"]["order 19"], by["axle4_left_z"]["order 19"]
    assert poly["above"], poly
    assert poly["excess_db"] > 0.0
    assert not healthy["above"], healthy
    # the D46 rule decided, on the cross-channel z (8 axle boxes shared)
    axle = [c for c in doc["channels"] if c["channel"].startswith("axle")]
    assert {c["rule"] for c in axle} == {"cross-channel"}
    assert poly["z_relative"] > axle[0]["k_relative"]
    assert healthy["z_relative"] < axle[0]["k_relative"]
    # 0.25 mm polygon against a 0.02 mm healthy wheel on rough rail: well over 10 dB apart
    assert poly["measured_db"] - healthy["measured_db"] > 10.0
    assert doc["measured_speed_mps"] == pytest.approx(70 / 3.6, rel=1e-3)
    assert (out / "index.html").is_file()
    assert (out / "compare_bands.png").is_file()
    assert json.loads((out / "compare.json").read_text())["channels"]


def test_compare_table(bags: dict[str, Path], capsys: pytest.CaptureFixture[str]) -> None:
    assert main(["compare", str(bags["measured"]), str(bags["simulated"])]) == 0
    text = capsys.readouterr().out
    assert "axle2_left_z" in text
    assert "order 19" in text


@pytest.mark.parametrize(
    ("which", "needle"),
    [("missing", "an existing bag"), ("fast", "within 5 % of the measured bag")],
)
def test_compare_errors_are_one_line(
    which: str,
    needle: str,
    bags: dict[str, Path],
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
) -> None:
    sim = tmp_path / "no_such_bag" if which == "missing" else bags[which]
    assert main(["compare", str(bags["measured"]), str(sim)]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1
    assert needle in err
