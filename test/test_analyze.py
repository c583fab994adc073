"""``polywear analyze``: a synthetic bag (analytic FRF applied to known OOR) comes back right.

The bag (test/monitor_synth.py) has a 19th-order polygon (orders 15-22) of 0.25 mm run-out on
wheels 2L and 2R and healthy wheels elsewhere, at 70 km/h; the analytic SDOF FRF is plugged in
through the test-only ``frf_kind: analytic_sdof`` parameter, so the inversion is exact but for the
noise. Also: the pipeline library alone (window splits, rejected blocks, external OOR), bad
input giving one line and exit code 2, and a bag of the locomotive model with worn axles and a
biased speed signal (test/worn_bag.py), with and without axle encoders: the effective rolling
radius per axle against the generator's truth, the rotation and distance sources, the speed
range, in the JSON, the table and the per-axle HTML table.
"""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import monitor_synth as ms
import numpy as np
import pytest
import worn_bag
from conftest import ROOT, polywear

from polywear_ros.programs.monitoring.channels import ChannelMap, diagnostic_name
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.frf import AnalyticSdofFrf
from polywear_ros.programs.monitoring.pipeline import BlockResult, MonitorPipeline
from polywear_ros.programs.monitoring.window import BlockRejectedError

KEYS = {
    "wheel_id",
    "runout_m",
    "dominant_order",
    "dominant_order_level_db",
    "level",
    "distance_to_limit_m",
    "effective_radius_m",
    "effective_radius_std_m",
    "rotation_source",
    "distance_source",
    "speed_mps",
    "speed_min_mps",
    "speed_max_mps",
    "rotation_reason",
    "model_id",
    "runout_lower_m",
    "runout_upper_m",
    "interval_confidence",
    "interval_source",
    "order_level_db",
    "level_lower_db",
    "level_upper_db",
}


@pytest.fixture(scope="module")
def bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return ms.write_bag(tmp_path_factory.mktemp("analyze") / "synthetic")


@pytest.fixture(scope="module")
def config(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return ms.monitor_config(tmp_path_factory.mktemp("cfg") / "monitor.yaml")


def test_analyze_json_finds_the_polygon(bag: Path, config: Path) -> None:
    done = polywear(["analyze", str(bag), "--json", "--config", str(config)], timeout=60)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)  # exactly one object on stdout
    assert set(doc) == {"wheels"}
    wheels = {w["wheel_id"]: w for w in doc["wheels"]}
    assert sorted(wheels) == sorted(ms.WHEELS)
    for wid, w in wheels.items():
        assert set(w) == KEYS
        if wid in ms.POLYGON_WHEELS:
            assert w["level"] == "ERROR"
            assert w["runout_m"] == pytest.approx(ms.POLYGON_RUNOUT_M, rel=0.05)
            assert w["dominant_order"] == 19
            assert w["dominant_order_level_db"] == pytest.approx(
                ms.expected_dominant_level_db(wid), abs=0.5
            )
            assert w["distance_to_limit_m"] == 0.0
        else:
            assert w["level"] == "OK"
            assert w["runout_m"] < 0.5 * 0.8 * 0.2e-3
            assert w["distance_to_limit_m"] is None or w["distance_to_limit_m"] >= 0.0


def test_analyze_table_and_limits_option(bag: Path, config: Path, tmp_path: Path) -> None:
    limits = tmp_path / "limits.csv"
    # order 11 alone may have 10 um of run-out at 70 km/h: the healthy wheels' order 11 exceeds
    limits.write_text("speed_kmh,order,runout_limit_m,criterion\n70,11,1.0e-5,test threshold\n")
    done = polywear(
        ["analyze", str(bag), "--config", str(config), "--limits", str(limits)], timeout=60
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[:3] == ["wheel", "run-out", "mm"]
    rows = {line.split()[0]: line.split() for line in lines[2:] if line[:1].isdigit()}
    assert rows["2L"][4] == "ERROR"
    assert rows["2R"][4] == "ERROR"
    assert rows["1L"][4] in ("WARN", "ERROR")  # order 11 against its 10 um threshold


def test_analyze_is_deterministic(bag: Path, config: Path) -> None:
    a = polywear(["analyze", str(bag), "--json", "--config", str(config)], timeout=60)
    b = polywear(["analyze", str(bag), "--json", "--config", str(config)], timeout=60)
    assert a.returncode == b.returncode == 0
    assert a.stdout == b.stdout


@pytest.mark.parametrize("make", ["missing", "not_a_bag", "truncated", "no_topic", "bad_config"])
def test_bad_input_is_one_line_and_exit_2(
    make: str, bag: Path, config: Path, tmp_path: Path
) -> None:
    target, cfg = tmp_path / "bag", config
    if make == "not_a_bag":
        target.mkdir()
        (target / "notes.txt").write_text("hello")
    elif make == "truncated":
        target.mkdir()
        src = next(bag.glob("*.mcap"))
        (target / src.name).write_bytes(src.read_bytes()[: src.stat().st_size // 3])
        (target / "metadata.yaml").write_bytes((bag / "metadata.yaml").read_bytes())
    elif make == "no_topic":
        from polywear_ros.io.bags import open_writer
        from polywear_ros.io.typestore import TWIST_STAMPED_TYPE, make_twist_stamped, serialize

        with open_writer(target) as w:
            w.add_topic("/polywear/vehicle/speed", TWIST_STAMPED_TYPE)
            w.write(
                "/polywear/vehicle/speed",
                ms.START_NS,
                serialize(make_twist_stamped(ms.START_NS, 19.4)),
            )
    elif make == "bad_config":
        target = bag
        cfg = tmp_path / "bad.yaml"
        cfg.write_text("monitor:\n  ros__parameters:\n    warn_fraction: 1.5\n")
    done = polywear(["analyze", str(target), "--json", "--config", str(cfg)], timeout=60)
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert done.stdout == ""
    err = done.stderr.strip().splitlines()
    assert len(err) == 1, done.stderr
    assert err[0].startswith("polywear: error:"), done.stderr
    if make == "bad_config":
        assert "warn_fraction" in err[0]
        assert "1.5" in err[0]


def _pipeline(**kw: object) -> MonitorPipeline:
    cfg = MonitorConfig(frf_kind="analytic_sdof", frf_f0_hz=ms.F0_HZ, frf_zeta=ms.ZETA, **kw)  # type: ignore[arg-type]
    return MonitorPipeline(cfg)


def _feed(
    p: MonitorPipeline,
    data: np.ndarray,
    t0: float = 0.0,
    per: int = 200,
    skip: tuple[int, ...] = (),
) -> list[BlockResult]:
    out = []
    for k in range(data.shape[1] // per):
        if k in skip:
            continue
        out.append(
            p.process_block(
                ms.CHANNELS,
                data[:, k * per : (k + 1) * per],
                ms.RATE_HZ,
                t0 + k * per / ms.RATE_HZ,
                ms.SPEED_MPS,
            )
        )
    return out


def test_gap_splits_the_window_and_nan_is_rejected() -> None:
    data = ms.acceleration(6.0)
    p = _pipeline()
    res = _feed(p, data, skip=(10,))  # a missing block = a 0.1 s gap
    assert any(r.splits for r in res)
    assert "gap" in res[10].splits[0][1]
    bad = data[:, :200].copy()
    bad[3, 17] = np.nan
    r = p.process_block(ms.CHANNELS, bad, ms.RATE_HZ, 100.0, ms.SPEED_MPS)
    assert r.rejected == ((ms.CHANNELS[3], "sample 17 is nan (finite values expected)"),)
    with pytest.raises(BlockRejectedError, match="speed_mps"):
        p.process_block(ms.CHANNELS, data[:, :200], ms.RATE_HZ, 101.0, 0.0)
    # a sample-rate change splits too
    p2 = _pipeline()
    _feed(p2, data[:, :400])
    r2 = p2.process_block(ms.CHANNELS, data[:, 400:600], 2 * ms.RATE_HZ, 0.2, ms.SPEED_MPS)
    assert r2.splits
    assert "sample rate" in r2.splits[0][1]


def test_external_oor_and_hysteresis_and_stale() -> None:
    p = _pipeline(stale_timeout_s=5.0)
    levels = np.full(40, np.nan)
    u = p.process_oor("3L", 0.21e-3, levels, 0, time_s=0.0, distance_m=0.0)
    assert u.alert.level == 2
    assert u.distance_to_limit_m == 0.0
    u = p.process_oor("3L", 0.195e-3, levels, 0, time_s=1.0, distance_m=10.0)
    assert u.alert.level == 2  # held: clears only below 0.19 mm
    u = p.process_oor("3L", 0.18e-3, levels, 0, time_s=2.0, distance_m=20.0)
    assert u.alert.level == 1
    assert [a.wheel_id for a in p.check_stale(8.0)] == ["3L"]
    assert p.states()["3L"].level == 3


def test_forecast_of_a_growing_wheel() -> None:
    p = _pipeline()
    for i, d in enumerate(np.linspace(0.0, 40e3, 6)):
        u = p.process_oor(
            "1L",
            0.05e-3 * math.exp(d / 20e3),
            np.full(40, np.nan),
            0,
            time_s=float(i),
            distance_m=float(d),
        )
    # 0.05 mm e^(d / 20 km) reaches 0.2 mm at 20 km ln 4 = 27.7 km; last point at 40 km is past
    assert u.alert.level == 2
    assert u.distance_to_limit_m == 0.0
    p = _pipeline()
    for i, d in enumerate(np.linspace(0.0, 20e3, 6)):
        u = p.process_oor(
            "1L",
            0.05e-3 * math.exp(d / 20e3),
            np.full(40, np.nan),
            0,
            time_s=float(i),
            distance_m=float(d),
        )
    assert u.distance_to_limit_m == pytest.approx(20e3 * math.log(4.0) - 20e3, rel=1e-6)


def test_channel_map_and_names() -> None:
    m = ChannelMap.parse(["acc7=2L:0.6", "acc8=2R"], 0.625)
    assert m.spec("acc7").radius_m == 0.6  # type: ignore[union-attr]
    assert m.spec("acc8").wheel_id == "2R"  # type: ignore[union-attr]
    assert m.spec("axle1_left_z") is None
    auto = ChannelMap((), 0.625)
    assert auto.spec("axle3_right_z").wheel_id == "3R"  # type: ignore[union-attr]
    assert diagnostic_name("2L") == "polywear/axle2/left/oor"
    # far below f0 the base moves the mass rigidly: H = -(2 pi f)^2 = -(V / r)^2 at order 1
    h = AnalyticSdofFrf(0.625, 80.0, 0.2)(np.array([1.0]), 1e-3)
    assert h[0] == pytest.approx(-((1e-3 / 0.625) ** 2), rel=1e-6)


def test_model_frf_is_cached_per_speed_bin() -> None:
    from polywear_ros.physics.dynamics import frequency_response, load_model
    from polywear_ros.programs.monitoring.channels import ChannelSpec
    from polywear_ros.programs.monitoring.frf import ModelFrf

    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    provider = ModelFrf(model, speed_bin_mps=0.5, df_hz=0.05)
    frf = provider(ChannelSpec("axle2_left_z", "2L", 0.625))
    assert provider.model_wheel("2L") == "1L"
    assert provider.model_wheel("3R") == "1R"
    orders = np.arange(1.0, 41.0)
    v = 19.25  # the centre of the bin [19.0, 19.5)
    got = frf(orders, v)
    exact = frequency_response(
        model, v, orders * v / (2 * np.pi * 0.625), "oor", ["axlebox_acceleration"]
    )["axlebox_acceleration"][0]
    np.testing.assert_allclose(np.asarray(got), np.asarray(exact), rtol=2e-3)
    assert len(provider._cache) == 1
    frf(orders, 19.4)
    assert len(provider._cache) == 1


def test_pipeline_inverts_the_two_wheels_of_an_axle_together() -> None:
    """Model FRF, both wheels mapped: the 2 x 2 inversion per order; one wheel alone: 1 x 1."""
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.monitoring.channels import ChannelSpec
    from polywear_ros.programs.monitoring.config import MonitorConfig
    from polywear_ros.programs.monitoring.frf import ModelFrf
    from polywear_ros.programs.monitoring.pipeline import MonitorPipeline

    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    provider = ModelFrf(model, excitation="per_wheel", speed_bin_mps=0.5, df_hz=0.25)
    specs = [ChannelSpec("axle1_left_z", "1L", 0.625), ChannelSpec("axle1_right_z", "1R", 0.625)]
    h_of = provider.for_wheels(specs)
    assert h_of is not None
    v, fs = 19.25, 5000.0
    orders = np.arange(1.0, 41.0)
    h = np.asarray(h_of(orders, v))
    assert np.all(np.abs(h[14:25, 0, 1]) > 0.05 * np.abs(h[14:25, 0, 0]))  # the rigid axle
    dr = np.zeros((2, 40), dtype=np.complex128)
    dr[0, 17] = 30e-6
    dr[1, 11] = 10e-6 * np.exp(1j)
    coef = np.einsum("oij,jo->io", h, dr)
    t = np.arange(round(4.0 * fs)) / fs
    phi = v / 0.625 * t
    acc = np.imag(coef[:, :, None] * np.exp(1j * orders[None, :, None] * phi)).sum(axis=1)
    acc += np.random.default_rng(3).normal(0.0, 0.02, acc.shape)

    def run(channels: list[str]) -> dict[str, object]:
        pipe = MonitorPipeline(MonitorConfig(), frf_provider=provider.for_channel)
        rows = [["axle1_left_z", "axle1_right_z"].index(c) for c in channels]
        per = 500
        for k in range(acc.shape[1] // per):
            pipe.process_block(channels, acc[rows, k * per : (k + 1) * per], fs, k * per / fs, v)
        return {w: u.estimate for w, u in pipe.latest.items()}

    both = run(["axle1_left_z", "axle1_right_z"])
    for j, w in enumerate(("1L", "1R")):
        est = both[w]
        assert est.frf_cross is not None  # type: ignore[attr-defined]
        o = 18 if j == 0 else 12
        got = abs(est.order_coefficients_m[o - 1])  # type: ignore[attr-defined]
        assert got == pytest.approx(abs(dr[j, o - 1]), rel=0.03)
    alone = run(["axle1_left_z"])
    assert alone["1L"].frf_cross is None  # type: ignore[attr-defined]


def test_analyze_feeds_the_encoder_joint_states_in_receive_order(
    tmp_path_factory: pytest.TempPathFactory,
) -> None:
    """A generated bag with axle encoders: every JointState reaches process_encoder in order."""
    from dataclasses import replace

    from polywear_ros.cli.analyze import analyze_bag
    from polywear_ros.io.bags import iter_messages
    from polywear_ros.io.typestore import ENCODER_TOPIC, decode_axlebox, decode_joint_state
    from polywear_ros.programs.studies.demo_data import load_demo_bag_config, write_demo_bag

    cfg = replace(
        load_demo_bag_config(ROOT / "config" / "demo.yaml"),
        duration_s=2.5,
        encoder_pulses_per_revolution=100,
        encoder_rate_hz=50.0,
    )
    path = tmp_path_factory.mktemp("encoder") / "bag"
    info = write_demo_bag(path, cfg, base_dir=ROOT, progress=False)
    calls: list[tuple[str, float, object]] = []

    class Spy(MonitorPipeline):
        def process_encoder(self, names: Any, stamp_s: float, position_rad: Any) -> tuple[int, ...]:
            calls.append(("encoder", stamp_s, (tuple(names), np.array(position_rad))))
            return super().process_encoder(names, stamp_s, position_rad)

        def process_block(self, *args: Any, **kwargs: Any) -> BlockResult:
            calls.append(("block", args[3], None))  # (channels, data, rate, t0, ...)
            return super().process_block(*args, **kwargs)

    config = MonitorConfig(frf_kind="analytic_sdof", window_revolutions=6, hop_revolutions=3)
    pipe = Spy(config)
    result = analyze_bag(path, config, pipe)
    assert result.encoder_messages == info.n_encoder == 126
    assert result.blocks == info.n_blocks == 25
    # the bag's order, stamps in s on the blocks' clock
    expected = []
    for m in iter_messages(path, [ENCODER_TOPIC, "/polywear/axlebox/measured"]):
        if m.topic == ENCODER_TOPIC:
            stamp, names, pos, _ = decode_joint_state(m.data)
            expected.append(("encoder", stamp / 1e9, (names, pos)))
        else:
            expected.append(("block", decode_axlebox(m.data).stamp_ns / 1e9, None))
    assert [(k, t) for k, t, _ in calls] == [(k, t) for k, t, _ in expected]
    for (kind, _, got), (_, _, want) in zip(calls, expected, strict=True):
        if kind == "encoder":
            assert got[0] == want[0] == ("axle1", "axle2", "axle3", "axle4")  # type: ignore[index]
            np.testing.assert_array_equal(got[1], want[1])  # type: ignore[index]
    assert calls[0][0] == "encoder"  # the first read (t = 0) comes before the first block
    assert pipe.encoders.axles() == (1, 2, 3, 4)


# --- worn axles, a biased speed signal, with and without encoders (issue 11) -------------------

RADIUS_TOL = 5e-4  # 0.05 %


@pytest.fixture(scope="module")
def worn_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Path, Any]]:
    """The two bags of test/worn_bag.py, generated once: ``search`` (no encoder), ``encoder``."""
    folder = tmp_path_factory.mktemp("worn")
    out = {}
    for name, pulses in (("search", 0), ("encoder", 100)):
        info = worn_bag.write_worn_bag(folder / name, encoder_pulses=pulses)
        assert not info.contact_lost
        out[name] = (info.path, info)
    return out


def _analyze_json(bag: Path) -> dict[str, dict[str, Any]]:
    done = polywear(["analyze", str(bag), "--json"], timeout=300)
    assert done.returncode == 0, done.stderr
    doc = json.loads(done.stdout)
    assert set(doc) == {"wheels"}
    return {w["wheel_id"]: w for w in doc["wheels"]}


@pytest.fixture(scope="module")
def worn_results(
    worn_bags: dict[str, tuple[Path, Any]],
) -> dict[str, dict[str, dict[str, Any]]]:
    return {name: _analyze_json(path) for name, (path, _) in worn_bags.items()}


@pytest.mark.parametrize(("name", "source"), [("search", "search"), ("encoder", "encoder")])
def test_analyze_json_effective_radius_of_worn_axles(
    name: str,
    source: str,
    worn_bags: dict[str, tuple[Path, Any]],
    worn_results: dict[str, dict[str, dict[str, Any]]],
) -> None:
    """Radii within 0.05 % of the truth (truth.json), the sources, the speed range, the levels."""
    path, info = worn_bags[name]
    wheels = worn_results[name]
    truth = json.loads((path / "truth.json").read_text())["axles"]
    true_v = float(np.mean(info.true_block_speed_mps))
    for wid, w in sorted(wheels.items()):
        assert set(w) == KEYS
        axle = int(wid[:-1])
        true_r = truth[str(axle)]["effective_radius_m"]
        assert true_r == pytest.approx(info.effective_radius_m[axle])
        err = w["effective_radius_m"] / true_r - 1.0
        print(
            f"\n[{name}] {wid}: r_eff {w['effective_radius_m'] * 1e3:.3f} mm +- "
            f"{w['effective_radius_std_m'] * 1e3:.3f} (true {true_r * 1e3:.3f}, "
            f"{err * 100:+.4f} %), rotation {w['rotation_source']}, distance "
            f"{w['distance_source']}, speed {w['speed_min_mps']:.3f}-{w['speed_max_mps']:.3f} "
            f"m/s (true mean {true_v:.3f}), {w['level']}"
        )
        assert abs(err) <= RADIUS_TOL
        assert 0.0 < w["effective_radius_std_m"] < 1e-3 * true_r
        assert w["rotation_source"] == source
        assert w["rotation_reason"] is None
        assert w["distance_source"].startswith("sleeper passing")
        # the window's speed: the signal's 2 % bias corrected by the sleeper-passing line
        assert w["speed_min_mps"] <= w["speed_mps"] <= w["speed_max_mps"]
        assert w["speed_mps"] == pytest.approx(true_v, rel=2e-3)
        assert w["level"] == ("ERROR" if wid in worn_bag.POLYGON_WHEELS else "OK")


def test_analyze_encoder_and_search_agree(
    worn_results: dict[str, dict[str, dict[str, Any]]],
) -> None:
    """The same levels, dominant orders and run-outs (within 15 %) with and without encoders."""
    search, encoder = worn_results["search"], worn_results["encoder"]
    assert sorted(search) == sorted(encoder)
    for wid in search:
        a, b = search[wid], encoder[wid]
        assert a["level"] == b["level"]
        assert a["dominant_order"] == b["dominant_order"]
        assert abs(a["runout_m"] - b["runout_m"]) <= 0.15 * max(a["runout_m"], b["runout_m"])


def test_analyze_table_and_html_of_worn_axles(
    worn_bags: dict[str, tuple[Path, Any]],
    worn_results: dict[str, dict[str, dict[str, Any]]],
    tmp_path: Path,
) -> None:
    """The table's new columns, and the per-axle HTML table built from the JSON records."""
    from polywear_ros.programs.report import HtmlReport

    path, info = worn_bags["encoder"]
    done = polywear(["analyze", str(path)], timeout=300)
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].split()[10:] == ["r_eff", "mm", "1-sigma", "mm", "rotation", "speed", "km/h",
                                    "run-out", "interval", "distance"]  # fmt: skip
    wheels = worn_results["encoder"]
    rows = {line.split()[0]: line.split() for line in lines[2:] if line.split()[0] in wheels}
    assert sorted(rows) == sorted(wheels)
    for wid, row in rows.items():
        assert float(row[6]) == pytest.approx(wheels[wid]["effective_radius_m"] * 1e3, abs=0.006)
        assert row[8] == "encoder"
        lo, hi = (float(x) for x in row[9].split("-"))
        assert lo == pytest.approx(wheels[wid]["speed_min_mps"] * 3.6, abs=0.06)
        assert hi == pytest.approx(wheels[wid]["speed_max_mps"] * 3.6, abs=0.06)
        r_lo, r_hi = (float(x) for x in row[10].split("-"))  # the run-out interval, mm
        assert r_lo <= float(row[1]) <= r_hi
        assert r_lo == pytest.approx(wheels[wid]["runout_lower_m"] * 1e3, abs=6e-4)
        assert " ".join(row[11:]) == wheels[wid]["distance_source"]
    report = HtmlReport(tmp_path / "html", "worn axles")
    report.axle_rotation_table(list(wheels.values()), dict(info.effective_radius_m))
    page = report.write().read_text(encoding="utf-8")
    for axle in (1, 2, 3, 4):
        w = wheels[f"{axle}L"]
        r, sd = w["effective_radius_m"] * 1e3, w["effective_radius_std_m"] * 1e3
        assert f"<td>{axle}</td><td>{axle}L {axle}R</td><td>{r:.3f} \u00b1 {sd:.3f}</td>" in page
        assert f"<td>{info.effective_radius_m[axle] * 1e3:.3f}</td>" in page
    assert page.count("<td>encoder</td>") == 4
