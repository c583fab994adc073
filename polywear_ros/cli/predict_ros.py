"""``polywear predict --over-ros``: the prediction loop through the ROS 2 nodes (issue 5).

The same scenario as the in-process
:func:`polywear_ros.programs.prediction.predict.run_prediction`, run as
``vehicle_dynamics`` (``iteration_mode``) -> ``contact_wear`` -> ``oor_estimator``
(``reset_after_iteration``) -> back to ``vehicle_dynamics`` over ``/polywear/oor``. The parameter
files of the three nodes are written into ``<out>/ros/`` from the scenario (the same model,
speed, step, output rate, lead-in, revolutions, k, filter order, grid and wear settings, floats
written exactly), and the initial profiles travel as an iteration-0 state file of the estimator
(float64, exact; a CSV would be detrended and resampled again). Every iteration is a new run
from the static equilibrium whose lead-in is not published, and each wheel publishes exactly the
samples the in-process accumulator uses, so the two paths compute the same numbers
(docs/decisions.md; test/test_predict_over_ros.py measures the difference).

The suite runs on a random ROS_DOMAIN_ID in 100..200 with ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
(a graph of its own); the nodes' output goes to ``<out>/ros/nodes.log``. The command collects
the OorProfile of every wheel and iteration from ``/polywear/oor`` and returns a
:class:`~polywear_ros.programs.prediction.predict.PredictResult` that ``polywear predict`` writes
as in-process.
What the topics do not carry: W^i is given as the profile change it made,
(OOR^(i-1) - OOR^i) / k (filtered, mean removed; NaN for k = 0), and ``contact_lost`` is
vehicle_dynamics' report (loss in the simulated part of a run).

Supported scenarios: one speed and one k for every iteration, no track irregularity (the
seed's Figure 3-8 case); of an operating profile (docs/decisions.md D52) a flat one, the
running resistance at constant speed and the constant extra torque (their torque is
vehicle_dynamics' ``traction_torque_nm``); others are rejected with a clear message (the
in-process loop runs them). ``--resume`` is not supported with ``--over-ros``.
"""

from __future__ import annotations

import json
import math
import os
import random
import time
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import asdict
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from polywear_ros.core.errors import InputError, PolywearError
from polywear_ros.physics.dynamics.registry import DynamicsModel

__all__ = ["node_parameters", "run_over_ros"]

FloatArray = np.ndarray
_STARTUP_TIMEOUT_S = 120.0
_EXIT_TIMEOUT_S = 30.0
_NODES = ("contact_wear", "oor_estimator", "vehicle_dynamics")


def _single(name: str, values: list[float]) -> float:
    if len(set(values)) != 1:
        raise InputError(
            name,
            values,
            "one value for every iteration with --over-ros (the "
            "in-process loop runs per-iteration values)",
        )
    return float(values[0])


def _operating_torque(cfg: Any, model: DynamicsModel, speed: float) -> float:
    """The constant drive torque an operating profile asks of the nodes (0.0 without one)."""
    from polywear_ros.programs.prediction.operating import resistance_torque_nm

    op = getattr(cfg, "operating", None)
    if op is None:
        return 0.0
    speeds = {float(v) for k in op.speed_profile for _, v in k}
    unsupported = [
        name
        for name, used in (
            ("speed_profile (a speed change)", len(speeds) > 1),
            ("route (a curve)", any(s.radius_m is not None for s in op.route)),
            ("hardness", op.hardness is not None),
            ("radius_reduction", op.radius_reduction),
        )
        if used
    ]
    if unsupported:
        raise InputError(
            "operating",
            ", ".join(unsupported),
            "a flat profile or the running resistance at constant speed with --over-ros (the "
            "nodes' iteration_mode runs neither speed profiles, curves, hardness variations "
            "nor the radius reduction; the in-process loop runs them)",
        )
    v = speeds.pop() if speeds else speed
    return float(op.traction_torque_nm) + resistance_torque_nm(model, op.resistance, v)


def node_parameters(cfg: Any, model: DynamicsModel, state_file: Path) -> dict[str, dict[str, Any]]:
    """The three nodes' parameters that reproduce a prediction scenario.

    Args:
        cfg: The :class:`~polywear_ros.programs.prediction.config.PredictConfig`.
        model: Its dynamics model (friction and shear modulus of the wear, wheels, radius).
        state_file: The estimator's state file (seeded with the initial profiles).

    Returns:
        Node name -> parameter values (validated against the node schemas).

    Raises:
        InputError: A scenario the nodes do not run (per-iteration speed or k, a track, an
            operating profile with a speed change, a curve, a hardness variation or the radius
            reduction).
    """
    from polywear_ros.io.config import validate_parameters
    from polywear_ros.io.schemas import SCHEMAS
    from polywear_ros.programs.prediction.plans import iteration_plans

    plans = iteration_plans(cfg.speed_mps, cfg.amplification, cfg.track, cfg.iterations)
    kinds = sorted({p.track.kind for p in plans})
    if kinds != ["none"]:
        raise InputError("track.kind", kinds, "'none' with --over-ros (no track irregularity)")
    speed = _single("speed_mps", [p.speed_mps for p in plans])
    torque = _operating_torque(cfg, model, speed)
    op = getattr(cfg, "operating", None)
    if op is not None and op.speed_profile:
        speed = op.start_speed_mps(0, speed)
    k = _single("amplification", [p.amplification for p in plans])
    wear = cfg.wear.for_model(model)
    n_grid = int(cfg.initial_profile().size)
    params: dict[str, dict[str, Any]] = {
        "vehicle_dynamics": {
            "model_config": str(Path(cfg.model_config).resolve()),
            "speed_mps": speed,
            "block_s": 0.1,
            "length_m": 0.0,
            "dt_s": float(cfg.dt_s),
            "output_rate_hz": float(cfg.output_rate_hz),
            "traction_torque_nm": torque,
            "use_irregularity_topic": False,
            "realtime_factor": 0.0,
            "revolutions_per_iteration": int(cfg.revolutions_per_iteration),
            "oor_wait_s": 0.0,
            "wait_for_subscribers": 1,
            "exit_when_done": True,
            "stamp_origin": "zero",
            "iteration_mode": True,
            "settling_s": float(cfg.settling_s),
            "iterations": int(cfg.iterations),
        },
        "contact_wear": {
            "model": wear.model,
            "method": "local",
            "local_method": int(wear.method),
            "handling": wear.handling,
            "element_length": "strip",
            "bound": "parabolic",
            "nx": int(wear.nx),
            "ny": int(wear.ny),
            "friction": float(wear.friction),
            "shear_modulus_pa": float(wear.shear_modulus_pa),
            "density_kgpm3": float(wear.density_kgpm3),
            "hardness_pa": float(wear.hardness_pa),
            "regimes": bool(wear.regimes),
            "wear_constants_file": "",
        },
        "oor_estimator": {
            "mode": "simulation",
            "revolutions_per_iteration": int(cfg.revolutions_per_iteration),
            "amplification": k,
            "max_order": int(cfg.max_order),
            "grid_size": n_grid,
            "nominal_radius_m": float(model.parameters["wheelset.radius_m"]),
            "wheels": list(model.wheel_ids),
            "state_file": str(state_file),
            "reset_after_iteration": True,
        },
    }
    for name, values in params.items():
        validate_parameters(SCHEMAS[name], values, f"--over-ros {name} parameters")
    return params


def _seed_state(path: Path, wheels: tuple[str, ...], initial: FloatArray) -> None:
    """Write the estimator's state at iteration 0 (the layout of PredictionLoop.save)."""
    from polywear_ros.programs.prediction.loop import STATE_FORMAT

    path.unlink(missing_ok=True)
    np.savez(
        path,
        format=np.int64(STATE_FORMAT),
        wheel_ids=np.array(wheels, dtype=np.str_),
        profiles_m=np.stack([initial for _ in wheels]),
        iterations=np.zeros(len(wheels), dtype=np.int64),
        distances_m=np.zeros(len(wheels)),
        n_grid=np.int64(initial.size),
    )


@contextmanager
def _isolated_graph() -> Iterator[str]:
    """A random ROS_DOMAIN_ID in 100..200, localhost discovery only (restored afterwards)."""
    keys = ("ROS_DOMAIN_ID", "ROS_AUTOMATIC_DISCOVERY_RANGE")
    before = {k: os.environ.get(k) for k in keys}
    domain = str(random.SystemRandom().randint(100, 200))
    os.environ["ROS_DOMAIN_ID"] = domain
    os.environ["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    try:
        yield domain
    finally:
        for k, v in before.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


class _Tap:
    """The command's side of the graph: /polywear/oor and vehicle_dynamics' /diagnostics."""

    def __init__(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from polywear_msgs.msg import OorProfile
        from rclpy.executors import SingleThreadedExecutor

        from polywear_ros.nodes.base import ALERT_QOS, STATUS_QOS

        self.context = rclpy.Context()
        rclpy.init(context=self.context)
        self.node = rclpy.create_node("polywear_predict_over_ros", context=self.context)
        self.executor = SingleThreadedExecutor(context=self.context)
        self.executor.add_node(self.node)
        self.profiles: dict[tuple[str, int], FloatArray] = {}
        self.vd_values: dict[str, str] = {}
        self.node.create_subscription(OorProfile, "/polywear/oor", self._on_oor, ALERT_QOS)
        self.node.create_subscription(DiagnosticArray, "/diagnostics", self._on_status, STATUS_QOS)

    def _on_oor(self, msg: Any) -> None:
        values = np.frombuffer(msg.radius_deviation_m, dtype=np.float64).copy()
        self.profiles[(str(msg.wheel_id), int(msg.iteration))] = values

    def _on_status(self, msg: Any) -> None:
        for status in msg.status:
            if status.name.endswith("vehicle_dynamics: simulation"):
                self.vd_values = {kv.key: kv.value for kv in status.values}

    def complete(self, wheels: tuple[str, ...]) -> int:
        """Iterations whose profile has come back for every wheel (consecutive from 0)."""
        i = 0
        while all((w, i) in self.profiles for w in wheels):
            i += 1
        return i - 1

    def spin(self, seconds: float = 0.05) -> None:
        self.executor.spin_once(timeout_sec=seconds)

    def close(self) -> None:
        self.node.destroy_node()
        self.context.try_shutdown()


def _check_alive(suites: Mapping[str, Any], log: Path, allow_done: tuple[str, ...] = ()) -> None:
    for suite in suites.values():
        for name, process in suite.processes.items():
            code = process.poll()
            if code is not None and not (name in allow_done and code == 0):
                tail = log.read_text(errors="replace")[-3000:] if log.exists() else ""
                raise PolywearError(
                    f"--over-ros: node {name} exited with code {code} (log {log}):\n{tail}"
                )


def run_over_ros(cfg: Any, folder: Path, progress: bool | None = None) -> Any:
    """Run a prediction scenario through the nodes and collect its result (module docstring).

    Args:
        cfg: The :class:`~polywear_ros.programs.prediction.config.PredictConfig` (overrides
        applied).
        folder: Output folder; ``ros/`` inside it gets the parameter files, the state file and
            the nodes' log.
        progress: tqdm bar over the iterations (None: only on a terminal).

    Returns:
        The :class:`~polywear_ros.programs.prediction.predict.PredictResult`, as the in-process run
        gives it.

    Raises:
        InputError: A scenario the nodes do not run.
        PolywearError: A node failed or the suite did not start.
    """
    from polywear_ros.cli.launcher import NodeSpec, Suite
    from polywear_ros.physics.dynamics import load_model
    from polywear_ros.programs.prediction.plans import iteration_plans
    from polywear_ros.programs.prediction.predict import prediction_result
    from polywear_ros.programs.progress import progress_bar

    model = load_model(cfg.model_config)
    wheels = tuple(model.wheel_ids)
    initial = np.asarray(cfg.initial_profile(), dtype=np.float64)
    ros = folder / "ros"
    ros.mkdir(parents=True, exist_ok=True)
    state = ros / "state.npz"
    params = node_parameters(cfg, model, state)
    _seed_state(state, wheels, initial)
    files = {}
    for name, values in params.items():
        files[name] = ros / f"{name}.yaml"
        files[name].write_text(
            yaml.safe_dump({name: {"ros__parameters": values}}), encoding="utf-8"
        )
    log = ros / "nodes.log"
    log.unlink(missing_ok=True)
    n_iter = int(cfg.iterations)
    with _isolated_graph():
        tap = _Tap()
        workers = Suite([NodeSpec(n, n, params_file=files[n]) for n in _NODES[:2]], output=log)
        driver = Suite([NodeSpec(_NODES[2], _NODES[2], params_file=files[_NODES[2]])], output=log)
        suites = {"workers": workers, "driver": driver}
        bar = progress_bar(
            n_iter, enabled=progress, desc="polywear predict --over-ros", unit="iteration"
        )
        try:
            workers.start()
            deadline = time.monotonic() + _STARTUP_TIMEOUT_S
            while not (
                tap.complete(wheels) >= 0
                and tap.node.count_subscribers("/polywear/wear") >= 1
                and tap.node.count_subscribers("/polywear/contact") >= 1
                and tap.node.count_publishers("/polywear/wear") >= 1
            ):
                _check_alive(suites, log)
                if time.monotonic() > deadline:
                    raise PolywearError(
                        f"--over-ros: contact_wear and oor_estimator not up "
                        f"after {_STARTUP_TIMEOUT_S:g} s (log {log})"
                    )
                tap.spin()
            driver.start()
            shown = 0
            vd = driver.processes[_NODES[2]]
            ended: float | None = None  # when vehicle_dynamics exited 0
            while tap.complete(wheels) < n_iter:
                _check_alive(suites, log, allow_done=(_NODES[2],))
                if vd.poll() is not None:
                    ended = ended or time.monotonic()
                    if time.monotonic() - ended > _EXIT_TIMEOUT_S:
                        raise PolywearError(
                            f"--over-ros: vehicle_dynamics finished but the "
                            f"profiles of iteration {n_iter} did not come back "
                            f"(log {log})"
                        )
                tap.spin()
                done = tap.complete(wheels)
                if done > shown:
                    bar.update(done - shown)
                    shown = done
            deadline = time.monotonic() + _EXIT_TIMEOUT_S
            while vd.poll() is None and time.monotonic() < deadline:
                tap.spin()
            _check_alive(suites, log, allow_done=(_NODES[2],))
        finally:
            bar.close()
            driver.stop()
            workers.stop()
            tap.close()
    lost_text = tap.vd_values.get("contact_lost_iterations", "none")
    lost_set = {int(x) for x in lost_text.split(",") if x.strip().isdigit()}
    profiles = [np.stack([tap.profiles[(w, i)] for w in wheels]) for i in range(n_iter + 1)]
    speeds = cfg.speed_mps
    op = getattr(cfg, "operating", None)
    if op is not None and op.speed_profile:  # a constant profile (others are refused)
        speeds = [op.start_speed_mps(i, float(np.max(cfg.speed_mps))) for i in range(n_iter)]
    plans = iteration_plans(speeds, cfg.amplification, cfg.track, n_iter)
    wears = []
    for i, plan in enumerate(plans):
        k = plan.amplification
        wears.append(
            (profiles[i] - profiles[i + 1]) / k if k > 0 else np.full_like(profiles[i], math.nan)
        )
    lost = [i + 1 in lost_set for i in range(n_iter)]
    r0 = float(model.parameters["wheelset.radius_m"])
    result = prediction_result(
        wheels,
        profiles,
        wears,
        lost,
        plans,
        circumference_m=2.0 * math.pi * r0,
        max_order=int(cfg.max_order),
        revolutions_per_iteration=int(cfg.revolutions_per_iteration),
        settling_s=float(cfg.settling_s),
    )
    (ros / "run.json").write_text(
        json.dumps(
            {
                "wear": asdict(cfg.wear),
                "iterations": n_iter,
                "contact_lost_iterations": lost_text,
                "parameter_files": {n: str(f) for n, f in files.items()},
                "log": str(log),
            },
            indent=2,
        ),
        encoding="utf-8",
    )
    return result
