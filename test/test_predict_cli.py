"""``polywear predict``, ``polywear tendency``, ``polywear convergence``: files, figures, page."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from polywear_ros.cli.main import main

ROOT = Path(__file__).resolve().parents[1]


def _short_config(tmp_path: Path) -> Path:
    text = (ROOT / "config" / "predict_table3_1.yaml").read_text(encoding="utf-8")
    text = text.replace("settling_s: 0.3 ", "settling_s: 0.1 ").replace(
        "output_rate_hz: 5000.0", "output_rate_hz: 2000.0"
    )
    path = tmp_path / "short.yaml"
    path.write_text(
        text.replace(
            "config/wheelset_table3_1.yaml", str(ROOT / "config" / "wheelset_table3_1.yaml")
        ).replace("data/measured_oor_example.csv", str(ROOT / "data" / "measured_oor_example.csv")),
        encoding="utf-8",
    )
    return path


def test_predict_writes_data_figures_and_page_and_resumes(tmp_path) -> None:
    out = tmp_path / "pred"
    cfg = _short_config(tmp_path)
    args = [
        "predict",
        "--config",
        str(cfg),
        "--out",
        str(out),
        "--revolutions",
        "1",
        "--speed-kmh",
        "70",
        "--amplification",
        "1e6",
    ]
    assert main([*args, "--iterations", "2"]) == 0
    for name in (
        "index.html",
        "prediction.npz",
        "order_levels_db.csv",
        "runout.csv",
        "summary.json",
        "state.npz",
        "radius_deviation.png",
        "order_waterfall.png",
        "polar.png",
        "third_octave.png",
        "growth.png",
    ):
        assert (out / name).is_file(), name
    page = (out / "index.html").read_text(encoding="utf-8")
    assert "order_waterfall.png" in page
    assert "third_octave.png" in page
    first = np.load(out / "prediction.npz")["profiles_m"]
    assert first.shape[0] == 3
    assert main([*args, "--iterations", "3", "--resume"]) == 0
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert summary["resumed_from"] == 2
    assert summary["iterations"] == 3
    again = np.load(out / "prediction.npz")["profiles_m"]
    assert np.array_equal(again[:3], first)


def test_predict_bad_arguments_exit_2(tmp_path, capsys) -> None:
    assert main(["predict", "--out", str(tmp_path), "--speed-kmh", "-5"]) == 2
    assert "speed" in capsys.readouterr().err
    assert main(["predict", "--config", str(tmp_path / "none.yaml"), "--out", str(tmp_path)]) == 2


@pytest.mark.filterwarnings("ignore::UserWarning")
def test_tendency_and_convergence_commands(tmp_path) -> None:
    out = tmp_path / "tend"
    assert (
        main(
            [
                "tendency",
                "--out",
                str(out),
                "--fmax",
                "70",
                "--no-rail",
                "--speeds-kmh",
                "70",
                "120",
            ]
        )
        == 0
    )
    summary = json.loads((out / "summary.json").read_text(encoding="utf-8"))
    assert 52.0 < summary["p2_peak_hz"] < 62.0
    assert summary["speeds"][0]["dominant_growing_order_below_p2"] in (10, 11)
    for name in ("index.html", "wear_frf.csv", "tendency.npz", "wear_frf.png", "tendency.png"):
        assert (out / name).is_file(), name
    conv = tmp_path / "conv"
    assert (
        main(
            [
                "convergence",
                "--out",
                str(conv),
                "--random-revolutions",
                "8",
                "--harmonic-revolutions",
                "21",
            ]
        )
        == 0
    )
    data = np.load(conv / "convergence.npz")
    std = data["harmonic_C_5.3_std_m"]
    assert std.size == 21
    assert std[9] < 0.2 * std[4]  # Eq. 3-6: 10 revolutions repeat the C/5.3 wear (Fig. 3-9)
    assert std[19] < 0.2 * std[14]
    assert (conv / "index.html").is_file()
    assert (conv / "convergence.png").is_file()


def test_convergence_over_the_block_bound_is_fed_in_blocks(tmp_path, monkeypatch) -> None:
    """The convergence study feeds a run longer than D43's block bound in bridged blocks.

    The CLI default (1000 revolutions of FRA 5 at 5 kHz, 70 km/h) has more samples than the
    1e6 bound per block (it raised before). Here the bound is lowered to 500 samples: the
    3-revolution curve (about 2000 samples at 5 kHz) equals the one-block curve to round-off,
    and ``polywear convergence`` with its default rate runs over the lowered bound.
    """
    import polywear_ros.programs.prediction.accumulate as accumulate_module
    from polywear_ros.core.bounds import MAX_SAMPLES_PER_BLOCK
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.prediction.plans import TrackSpec
    from polywear_ros.programs.prediction.studies import convergence_curve
    from polywear_ros.programs.prediction.wear_run import WearSettings

    model = load_model(ROOT / "config" / "wheelset_table3_1.yaml")
    radius = float(model.parameters["wheelset.radius_m"])
    v = 70.0 / 3.6
    # the default run's samples per wheel: 1000 revolutions (+0.2 %) at 5 kHz
    assert 1000 * 2 * np.pi * radius * 1.002 / v * 5000.0 > MAX_SAMPLES_PER_BLOCK
    track = TrackSpec(kind="random", spectrum="fra5", include=("vertical",), seed=0)
    kw = {"wear": WearSettings(nx=12, ny=12), "settling_s": 0.05, "progress": False}
    one = convergence_curve(model, track, v, 3, **kw)
    monkeypatch.setattr(accumulate_module, "MAX_SAMPLES_PER_BLOCK", 500)
    split = convergence_curve(model, track, v, 3, **kw)
    np.testing.assert_allclose(split.std_m, one.std_m, rtol=1e-9)
    assert split.std_m[0] > 0.0
    conv = tmp_path / "conv"
    args = ["convergence", "--out", str(conv), "--random-revolutions", "2"]
    assert main([*args, "--harmonic-revolutions", "2"]) == 0
    assert np.load(conv / "convergence.npz")["random_vertical_fra5_std_m"].size == 2
