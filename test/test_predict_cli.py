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
