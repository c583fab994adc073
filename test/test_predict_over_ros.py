"""``polywear predict --over-ros`` gives the in-process prediction loop's profiles (issue 5).

A short scenario of config/predict_table3_1.yaml (Table 3-1 wheelset, the synthetic measured
initial OOR data/measured_oor_example.csv, 70 km/h, no track irregularity): 2 iterations of
2 revolutions, run in process (:func:`polywear_ros.programs.prediction.predict.predict`) and
through the nodes
vehicle_dynamics (iteration_mode) -> contact_wear -> oor_estimator (reset_after_iteration) ->
/polywear/oor as a separate ``polywear`` process. The profiles must agree within 1e-6 relative;
the measured difference is 0 (bit-identical: the same library calls on the same float64 samples,
docs/decisions.md). Unsupported scenarios are rejected before anything starts.
"""

from __future__ import annotations

import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from conftest import ROOT, polywear

from polywear_ros.core.errors import InputError

CONFIG = ROOT / "config" / "predict_table3_1.yaml"
ITERATIONS = 2
REVOLUTIONS = 2
SPEED_KMH = 70.0


def test_over_ros_equals_in_process(ros_env: dict[str, str], tmp_path: Path) -> None:
    from polywear_ros.programs.prediction.predict import predict

    out = tmp_path / "ros"
    proc = polywear(
        [
            "predict",
            "--config",
            str(CONFIG),
            "--iterations",
            str(ITERATIONS),
            "--revolutions",
            str(REVOLUTIONS),
            "--speed-kmh",
            str(SPEED_KMH),
            "--out",
            str(out),
            "--over-ros",
        ],
        env=ros_env,
        timeout=140.0,
        cwd=ROOT,
    )
    log = out / "ros" / "nodes.log"
    assert proc.returncode == 0, (proc.stderr, log.read_text() if log.exists() else "")
    expected = predict(
        CONFIG,
        iterations=ITERATIONS,
        revolutions_per_iteration=REVOLUTIONS,
        speed_mps=SPEED_KMH / 3.6,
        progress=False,
    )
    with np.load(out / "prediction.npz") as data:
        got = np.array(data["profiles_m"])
        wheels = [str(w) for w in data["wheel_ids"]]
        distance = np.array(data["distance_m"])
    assert wheels == list(expected.wheel_ids)
    assert got.shape == expected.profiles_m.shape == (ITERATIONS + 1, 2, 4096)
    scale = float(np.max(np.abs(expected.profiles_m)))
    change = float(np.max(np.abs(expected.profiles_m[-1] - expected.profiles_m[0])))
    assert change > 0.01 * scale  # the wear really changed the profiles (about 3.5 um of 37 um)
    diff = float(np.max(np.abs(got - expected.profiles_m)))
    print(
        f"over-ros vs in-process: max |difference| {diff:.3e} m of max |profile| "
        f"{scale:.3e} m (relative {diff / scale:.3e}); profile change {change:.3e} m"
    )
    np.testing.assert_allclose(got, expected.profiles_m, rtol=1e-6, atol=1e-6 * scale)
    np.testing.assert_allclose(distance, expected.distance_m, rtol=1e-12)
    summary = json.loads((out / "summary.json").read_text())
    assert summary["run"] == "over-ros"
    assert summary["contact_lost"] == [False] * ITERATIONS
    for name in ("index.html", "order_levels_db.csv", "runout.csv", "radius_deviation.png"):
        assert (out / name).is_file(), name
    text = log.read_text()
    assert "[ERROR]" not in text, text
    assert f"simulated {ITERATIONS} iteration(s)" in text


def test_unsupported_scenarios_are_rejected(tmp_path: Path) -> None:
    from polywear_ros.cli.predict_ros import node_parameters
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.prediction.config import load_predict_config
    from polywear_ros.programs.prediction.plans import TrackSpec

    cfg = replace(load_predict_config(CONFIG), iterations=2)
    model = load_model(cfg.model_config)
    params = node_parameters(cfg, model, tmp_path / "state.npz")
    assert params["vehicle_dynamics"]["iteration_mode"] is True
    assert params["oor_estimator"]["reset_after_iteration"] is True
    assert params["contact_wear"]["friction"] == float(model.parameters["contact.friction"])
    harmonic = replace(cfg, track=TrackSpec(kind="harmonic", wavelength_m=0.5))
    with pytest.raises(InputError, match="no track irregularity"):
        node_parameters(harmonic, model, tmp_path / "state.npz")
    with pytest.raises(InputError, match="one value for every iteration"):
        node_parameters(replace(cfg, speed_mps=(19.0, 20.0)), model, tmp_path / "state.npz")


def test_resume_is_rejected_with_over_ros(tmp_path: Path) -> None:
    proc = polywear(["predict", "--over-ros", "--resume", "--out", str(tmp_path)])
    assert proc.returncode == 2
    assert "--resume" in proc.stderr
