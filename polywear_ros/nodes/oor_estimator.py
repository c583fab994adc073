"""Node ``oor_estimator``: OOR profiles from wear (simulation) or axle-box acceleration (measured).

One executable, two node classes sharing :class:`OorEstimatorNode` (the parameters of
:data:`polywear_ros.io.schemas.OOR_ESTIMATOR` and the wheel statuses): the ``mode`` parameter
picks :class:`SimulationOorEstimatorNode` or :class:`MeasuredOorEstimatorNode`
(:func:`create_node`).

Simulation mode: the prediction loop of seed 3.2 (Figures 3-1, 3-12) on topics. The node
subscribes ``polywear_msgs/WearIncrement`` blocks on ``/polywear/wear`` and, per wheel, hands
them to :class:`polywear_ros.programs.prediction.loop.PredictionLoop`: the wear is accumulated
on the grid (:mod:`polywear_ros.programs.prediction.accumulate`, piecewise-linear weighting, cut
at exactly ``revolutions_per_iteration`` revolutions), averaged per revolution, and the profile
updated with :func:`polywear_ros.programs.prediction.evolution.update_profile` (OOR - k W, mean
removed, modified Fourier filter). After every iteration the state (profile, iteration, distance
per wheel) is saved to ``state_file`` and a ``polywear_msgs/OorProfile`` (source ``simulated``)
is published on ``/polywear/oor``. At start-up a present state file is reloaded (resume) and the
current profile of every known wheel is published (iteration 0, or the resumed iteration). With
``reset_after_iteration`` the rest of a block that completes a wheel's iteration is dropped (the
wheel's accumulator reset), as :func:`polywear_ros.programs.prediction.predict.run_prediction`
does: with ``vehicle_dynamics`` in ``iteration_mode`` every iteration is its own run (``polywear
predict --over-ros``, docs/decisions.md). A bad block (NaN/inf, a negative or implausibly large
depth, lengths that differ, a decreasing angle inside the block) is rejected: nothing of it is
accumulated, the wheel's status ``<node>: wheel <wheel_id>`` on /diagnostics turns
ERROR naming the array and the first bad sample, the log says the same, and the next good block
is processed again.

QoS: WearIncrement is subscribed with SAMPLE_QOS (reliable, deep, no block lost); OorProfile is
published RELIABLE + TRANSIENT_LOCAL (KEEP_LAST 100) and republished every ``profile_period_s``
(same stamp and iteration), so that a vehicle_dynamics that starts (or restarts) later receives
the latest profile of every wheel on a transient-local and on a volatile subscription (D30).
A profile is stamped with the WearIncrement block that completed its iteration (at start, and
for a resumed state, the node's clock after the first /clock under sim time). Topic names are
relative to the node's namespace; /diagnostics statuses are ``<node>: wheel <id>``,
``<node>: input``, ``<node>: state``.

Measured mode (``mode: measured``): the node subscribes ``polywear_msgs/AxleBoxAcceleration`` on
``/polywear/axlebox/measured`` (and ``geometry_msgs/TwistStamped`` on ``/polywear/vehicle/speed``,
whose ``twist.linear.x`` is the speed of a block whose ``speed_mps`` is NaN, and the axle
encoders' ``sensor_msgs/JointState`` on ``/polywear/vehicle/joint_states``, handed to the
pipeline's ``process_encoder``; a malformed one is an ERROR on ``<node>: input``),
maps the channels to wheels (``channel_map``, else ``axle<N>_<left|right>_z`` ->
``<N>L``/``<N>R``) and runs the
per-wheel chain of :class:`polywear_ros.programs.monitoring.pipeline.MonitorPipeline` (the same
code as the monitor and ``polywear analyze``: sliding window of ``window_revolutions``
revolutions split at gaps and rate changes, an estimate every ``hop_revolutions``, synchronous
averaging in the angle domain, inversion through the FRF of ``frf_kind``/``model_config``).
Every estimate is published as an ``OorProfile`` (source ``estimated``) on
``/polywear/oor/estimated``: the reconstructed profile (4096 points, resolved orders only),
``order_level_db`` (orders 1..max_order, NaN where the FRF is below its floor), run-out, dominant
order, ``iteration`` = the wheel's estimate count, ``distance_m`` = the running distance at the
window centre, stamp = the end of the last block. A rejected block (NaN/inf, no speed, a bad
shape) turns ``<node>: wheel <id>`` (or ``<node>: input``) ERROR on /diagnostics and
empties the windows it touches; the node goes on.
"""

from __future__ import annotations

import math
import time
from pathlib import Path
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from polywear_msgs.msg import AxleBoxAcceleration, OorProfile, WearIncrement
from sensor_msgs.msg import JointState

from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.schemas import OOR_ESTIMATOR
from polywear_ros.io.typestore import ENCODER_TOPIC
from polywear_ros.nodes.base import OOR_QOS, SAMPLE_QOS, SENSOR_QOS, PolywearNode, run_node
from polywear_ros.nodes.block_loss import BlockLossReporter
from polywear_ros.nodes.latched import LatchedPerKeyPublisher
from polywear_ros.nodes.messages import (
    as_float64,
    axlebox_samples,
    joint_state_positions,
    oor_profile_message,
    stamp_from_s,
    stamp_s,
)
from polywear_ros.physics.oor.profile import load_oor_csv, runout
from polywear_ros.physics.oor.spectrum import dominant_order, order_levels_db
from polywear_ros.programs.monitoring.channels import wheel_id_problem
from polywear_ros.programs.monitoring.config import MonitorConfig
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline, WheelUpdate
from polywear_ros.programs.monitoring.window import BlockRejectedError
from polywear_ros.programs.prediction.accumulate import accumulate_wear
from polywear_ros.programs.prediction.loop import PredictionLoop

NODE_NAME = "oor_estimator"
#: Relative to the node's namespace (D32).
WEAR_TOPIC = "polywear/wear"
OOR_TOPIC = "polywear/oor"
SOURCE = "simulated"
MEASURED_TOPIC = "polywear/axlebox/measured"
SPEED_TOPIC = "polywear/vehicle/speed"
JOINT_STATES_TOPIC = ENCODER_TOPIC.lstrip("/")
ESTIMATED_TOPIC = "polywear/oor/estimated"
ESTIMATED_SOURCE = "estimated"

_PARAMS = "<ros parameters>"


def parse_initial_profiles(entries: list[str]) -> dict[str, str]:
    """``wheel_id=path`` entries of the ``initial_profiles`` parameter as a dict.

    Raises:
        ConfigError: An entry without ``=``, an empty wheel id or path, or a repeated wheel.
    """
    out: dict[str, str] = {}
    for entry in entries:
        wheel, sep, path = entry.partition("=")
        wheel, path = wheel.strip(), path.strip()
        if not sep or not wheel or not path:
            raise ConfigError(_PARAMS, "initial_profiles", entry, "entries 'wheel_id=path.csv'")
        if wheel in out:
            raise ConfigError(
                _PARAMS, "initial_profiles", entry, f"one entry per wheel ({wheel} is given twice)"
            )
        out[wheel] = path
    return out


def build_loop(params: dict[str, Any]) -> PredictionLoop:
    """The prediction loop of the node's parameters, initial profiles loaded from CSV.

    Raises:
        ConfigError: A bad parameter combination or an initial profile CSV that cannot be read.
    """
    n_grid, max_order = params["grid_size"], params["max_order"]
    if 2 * max_order >= n_grid:
        raise ConfigError(
            _PARAMS, "max_order", max_order, f"less than grid_size / 2 = {n_grid / 2:g}"
        )
    circumference = 2.0 * np.pi * params["nominal_radius_m"]

    def load(path: str, parameter: str) -> np.ndarray:
        try:
            return load_oor_csv(
                path,
                angle_unit=params["csv_angle_unit"],
                value_unit=params["csv_value_unit"],
                angle_direction=params["csv_angle_direction"],
                circumference_m=circumference,
                n=n_grid,
            )
        except InputError as exc:
            raise ConfigError(_PARAMS, parameter, path, f"a readable OOR CSV ({exc})") from exc

    per_wheel = {
        wheel: load(path, "initial_profiles")
        for wheel, path in parse_initial_profiles(params["initial_profiles"]).items()
    }
    shared = (
        load(params["initial_profile_csv"], "initial_profile_csv")
        if params["initial_profile_csv"]
        else None
    )
    return PredictionLoop(
        params["revolutions_per_iteration"],
        params["amplification"],
        max_order,
        params["nominal_radius_m"],
        n_grid=n_grid,
        initial_profiles=per_wheel,
        default_initial_profile=shared,
    )


def measured_pipeline(params: dict[str, Any]) -> MonitorPipeline:
    """The estimation pipeline of the measured mode (no limits file, no alert log).

    Args:
        params: The node's validated parameters.

    Returns:
        A :class:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline` whose estimates carry
        the
        source ``estimated``.

    Raises:
        ConfigError: A bad parameter combination, channel map or model config.
    """
    if 4 * params["max_order"] > params["samples_per_revolution"]:
        raise ConfigError(
            _PARAMS,
            "max_order",
            params["max_order"],
            "at most samples_per_revolution / 4 = "
            f"{params['samples_per_revolution'] // 4} in the measured mode",
        )
    values = {**params, "source": ESTIMATED_SOURCE, "alert_log": "", "limits_file": ""}
    try:
        # the online FRF calibration's fits run in a worker thread, as in the monitor (D46):
        # no block callback waits for a fit
        return MonitorPipeline(
            MonitorConfig.from_params(values),
            base_dir=share_dir(),
            calibration_in_background=True,
        )
    except InputError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError(_PARAMS, exc.input_name, exc.value, exc.expected) from exc


def requested_mode() -> str:
    """The ``mode`` parameter of the node about to start, read before the node is built.

    The mode decides the node's class, so it is read from the ROS arguments (parameter files
    and ``-p`` overrides, after ``rclpy.init``) through a short-lived parameter-only node of the
    same name, which sees exactly the overrides the real node will see. The value is checked
    against the schema by the node itself.

    Returns:
        The requested mode (the schema's default when none is given).
    """
    default = next(spec.default for spec in OOR_ESTIMATOR if spec.name == "mode")
    probe = rclpy.create_node(NODE_NAME, start_parameter_services=False, enable_rosout=False)
    try:
        return str(probe.declare_parameter("mode", default).value)
    finally:
        probe.destroy_node()


class OorEstimatorNode(PolywearNode):
    """The part both modes share: the parameters, the OorProfile QoS and the wheel statuses."""

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, OOR_ESTIMATOR, **kwargs)

    def _status(self, wheel: str) -> str:
        return f"wheel {wheel}"


class MeasuredOorEstimatorNode(OorEstimatorNode):
    """Measured mode: AxleBoxAcceleration (+ speed, encoders) -> estimated OorProfile.

    Module docstring.

    Args:
        **kwargs: Passed to :class:`rclpy.node.Node` (e.g. ``context``,
            ``parameter_overrides`` in tests).
    """

    #: The window's length (the windows restart) and the frame; the rest is read-only (D31).
    LIVE_PARAMETERS = frozenset({"window_revolutions", "hop_revolutions", "frame_id"})

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        p = self.params
        self.pipeline = measured_pipeline(p)
        self.speed_mps = math.nan
        self.estimates: dict[str, int] = {}
        # every wheel's latest profile stays in the latched history (D50)
        self.publisher = LatchedPerKeyPublisher(
            self.create_publisher(OorProfile, ESTIMATED_TOPIC, OOR_QOS)
        )
        self.block_loss = BlockLossReporter(self)  # gaps in the blocks' time line (D48)
        self._measured_topic = self.resolve_topic_name(MEASURED_TOPIC)
        measured = self.create_subscription(
            AxleBoxAcceleration, MEASURED_TOPIC, self._on_measured, SENSOR_QOS
        )
        speed = self.create_subscription(TwistStamped, SPEED_TOPIC, self._on_speed, SENSOR_QOS)
        encoder = self.create_subscription(
            JointState, JOINT_STATES_TOPIC, self._on_encoder, SENSOR_QOS
        )
        self.get_logger().info(
            f"mode measured: FRF {p['frf_kind']}"
            + (
                f" ({p['model_config']}, excitation {p['frf_excitation']})"
                if p["frf_kind"] == "model"
                else ""
            )
            + f", window {p['window_revolutions']} revolutions, hop {p['hop_revolutions']}, "
            f"max order {p['max_order']}; subscribed to {measured.topic_name}, "
            f"{speed.topic_name}, {encoder.topic_name}, "
            f"publishing {self.publisher.topic_name}"
        )

    def apply_live(self, params: dict[str, Any], changed: frozenset[str]) -> None:
        """A new window length: the windows restart with it (D31)."""
        pipeline = self.pipeline
        pipeline.config = MonitorConfig.from_params(
            {**params, "source": ESTIMATED_SOURCE, "alert_log": "", "limits_file": ""}
        )
        if changed & {"window_revolutions", "hop_revolutions"}:
            # (the pipeline has no public accessor of its windows; its file is not ours to edit)
            for window in pipeline._windows.values():
                window.window_revolutions = params["window_revolutions"]
                window.hop_revolutions = params["hop_revolutions"]
                window.reset("window length changed")

    def _on_speed(self, msg: Any) -> None:
        self.speed_mps = float(msg.twist.linear.x)

    def _input_error(self, name: str, text: str, part: str = "") -> None:
        self.get_logger().error(text)
        self.health.update(name, 2, text, part=part)

    def _on_encoder(self, msg: Any) -> None:
        try:
            self.pipeline.process_encoder(*joint_state_positions(msg))
        except InputError as exc:
            self._input_error(
                "input",
                f"JointState on {self.resolve_topic_name(JOINT_STATES_TOPIC)} rejected: {exc}",
            )

    def _on_measured(self, msg: Any) -> None:
        self.block_loss.observe(self._measured_topic, msg)
        try:
            data = axlebox_samples(msg)
        except InputError as exc:
            self._input_error("input", f"block rejected: {exc}")
            return
        v = float(msg.speed_mps)
        speed = v if math.isfinite(v) else self.speed_mps
        t0 = stamp_s(msg)
        fs = float(msg.sample_rate_hz)
        try:
            result = self.pipeline.process_block(
                list(msg.channels), data, fs, t0, speed, float(msg.distance_m)
            )
        except BlockRejectedError as exc:
            self._input_error("input", f"block rejected: {exc}")
            return
        self.health.update("input", 0, "receiving")
        for channel, reason in result.rejected:
            spec = self.pipeline.channel_map.spec(channel)
            wheel = spec.wheel_id if spec is not None else channel
            self._input_error(
                self._status(wheel), f"channel {channel} rejected: {reason}", part=wheel
            )
        for channel, reason in result.splits:
            self.get_logger().info(f"channel {channel}: window restarted ({reason})")
        end_s = t0 + data.shape[1] / fs if fs > 0 else t0
        for upd in result.updates:
            self._publish_estimate(upd, end_s)

    def _publish_estimate(self, upd: WheelUpdate, stamp_end_s: float) -> None:
        est = upd.estimate
        if est is None:
            return
        wheel = upd.wheel_id
        count = self.estimates[wheel] = self.estimates.get(wheel, 0) + 1
        self.publisher.publish(
            wheel,
            oor_profile_message(
                stamp=stamp_from_s(stamp_end_s),
                frame_id=self.params["frame_id"],
                wheel_id=wheel,
                source=ESTIMATED_SOURCE,
                iteration=count,
                distance_m=upd.distance_m,
                nominal_radius_m=est.radius_m,
                radius_deviation_m=est.radius_deviation_m,
                order_level_db=est.order_level_db,
                runout_m=est.runout_m,
                dominant_order=est.dominant_order,
                interval=upd.interval,
            ),
        )
        self.health.update(
            self._status(wheel),
            0,
            "estimating",
            part=wheel,
            channel=upd.channel,
            estimates=count,
            runout_m=f"{est.runout_m:.6g}",
            dominant_order=est.dominant_order,
            revolutions=est.revolutions,
            speed_mps=f"{est.speed_mps:.6g}",
        )
        self.get_logger().info(
            f"wheel {wheel}: estimate {count}: run-out {est.runout_m * 1e3:.4f} mm, dominant "
            f"order {est.dominant_order} ({est.dominant_order_level_db:.1f} dB re 1 um), "
            f"{est.revolutions} revolutions at {est.speed_mps:.3f} m/s"
        )

    def on_shutdown(self) -> None:
        """Close the estimation pipeline."""
        self.pipeline.close()


class SimulationOorEstimatorNode(OorEstimatorNode):
    """Simulation mode: WearIncrement -> the prediction loop -> OorProfile (module docstring)."""

    #: Read where used: the frame, dropping the rest of a completing block (D31).
    LIVE_PARAMETERS = frozenset({"frame_id", "reset_after_iteration"})

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(**kwargs)
        p = self.params
        self.loop = build_loop(p)
        self.state_file = Path(p["state_file"]) if p["state_file"] else None
        resumed: list[str] = []
        if self.state_file is not None and self.state_file.exists():
            try:
                resumed = self.loop.load(self.state_file)
            except InputError as exc:
                raise ConfigError(
                    _PARAMS, "state_file", str(self.state_file), exc.expected
                ) from exc
            self.get_logger().info(
                f"resumed {len(resumed)} wheel(s) from {self.state_file}: "
                + ", ".join(f"{w} at iteration {self.loop.iteration(w)}" for w in resumed)
            )
        accumulate_wear(np.array([0.0, 1e-3]), np.zeros(2), 16)  # numba (cache) before ready
        self.blocks: dict[str, int] = {}
        self.rejected: dict[str, int] = {}
        #: messages rejected before reaching a wheel (an unknown wheel id; D43)
        self.rejected_input = 0
        # every wheel's latest profile stays in the latched history (D50)
        self.publisher = LatchedPerKeyPublisher(
            self.create_publisher(OorProfile, OOR_TOPIC, OOR_QOS)
        )
        # wheel -> the stamp of its latest profile (republished unchanged), builtin Time
        self._profile_stamp: dict[str, Any] = {}
        self.after_clock(self._publish_initial)
        if p["profile_period_s"] > 0:
            self.create_timer(p["profile_period_s"], self._republish)
        self.subscription = self.create_subscription(
            WearIncrement, WEAR_TOPIC, self._on_wear, SAMPLE_QOS
        )
        self.get_logger().info(
            f"mode {p['mode']}: {p['revolutions_per_iteration']} revolutions per iteration, "
            f"k = {p['amplification']:g}, max order {p['max_order']}, grid {p['grid_size']}, "
            f"state file {self.state_file or '<none>'}; subscribed to "
            f"{self.subscription.topic_name}, publishing {self.publisher.topic_name}"
        )

    def _publish_initial(self) -> None:
        stamp = self.get_clock().now().to_msg()
        for wheel in sorted(set(self.loop.wheels) | set(self.params["wheels"])):
            self._profile_stamp.setdefault(wheel, stamp)
            self._publish(wheel)

    def _republish(self) -> None:
        if not self.clock_ready():
            return
        for wheel in sorted(self._profile_stamp):
            self._publish(wheel)

    def _values(self, wheel: str) -> dict[str, Any]:
        return {
            "iteration": self.loop.iteration(wheel),
            "revolutions_accumulated": f"{self.loop.accumulator.revolutions(wheel):.6g}",
            "revolutions_per_iteration": f"{self.loop.revolutions_per_iteration:g}",
            "blocks_processed": self.blocks.get(wheel, 0),
            "blocks_rejected": self.rejected.get(wheel, 0),
        }

    def _publish(self, wheel: str) -> None:
        """Publish a wheel's current profile with the stamp of the data that made it."""
        profile = self.loop.profile(wheel)
        m = self.loop.max_order
        self.publisher.publish(
            wheel,
            oor_profile_message(
                stamp=self._profile_stamp[wheel],
                frame_id=self.params["frame_id"],
                wheel_id=wheel,
                source=SOURCE,
                iteration=self.loop.iteration(wheel),
                distance_m=self.loop.distance_m(wheel),
                nominal_radius_m=self.loop.nominal_radius_m,
                radius_deviation_m=profile,
                order_level_db=order_levels_db(profile, m),
                runout_m=runout(profile),
                dominant_order=dominant_order(profile, m),
            ),
        )

    def _known_wheels(self) -> set[str]:
        """The configured wheels: ``wheels``, ``initial_profiles`` and the resumed state."""
        p = self.params
        return (
            set(p["wheels"])
            | set(parse_initial_profiles(p["initial_profiles"]))
            | set(self.loop.wheels)
        )

    def _on_wear(self, msg: Any) -> None:
        wheel = str(msg.wheel_id)
        if wheel not in self._known_wheels():
            problem = wheel_id_problem(wheel)
            if problem is not None:
                # an unknown id creates no state (D43): counted and reported on ``input``
                self.rejected_input += 1
                self._input_rejected(f"WearIncrement rejected: {problem}")
                return
        try:
            done = self.loop.add_wear(
                wheel, as_float64(msg.rolling_angle_rad), as_float64(msg.wear_depth_m)
            )
        except InputError as exc:
            self._reject(wheel, exc)
            return
        self.blocks[wheel] = self.blocks.get(wheel, 0) + 1
        if done and self.params["reset_after_iteration"]:
            self.loop.accumulator.reset(wheel)  # the rest of the run is not the next iteration
        for result in done:
            if self.state_file is not None:
                self._save_state()
            self._profile_stamp[wheel] = msg.header.stamp  # the block that completed it
            self._publish(wheel)
            self.get_logger().info(
                f"wheel {wheel}: iteration {result.iteration}: run-out "
                f"{runout(result.profile_m):.4g} m, dominant order "
                f"{dominant_order(result.profile_m, self.loop.max_order)}, distance "
                f"{result.distance_m:.4g} m"
            )
        self.health.update(
            self._status(wheel), 0, "accumulating", part=wheel, **self._values(wheel)
        )

    def _save_state(self) -> None:
        assert self.state_file is not None
        started = time.monotonic()
        try:
            self.loop.save(self.state_file)
        except PolywearError as exc:
            self.get_logger().error(f"state not saved: {exc}")
            self.health.update("state", 2, f"not saved: {exc}")
        else:
            self.health.update(
                "state",
                0,
                "saved",
                file=self.state_file,
                seconds=f"{time.monotonic() - started:.3f}",
            )

    def _input_rejected(self, text: str) -> None:
        self.get_logger().error(text)
        self.health.update("input", 2, text, rejected=self.rejected_input)

    def _reject(self, wheel: str, exc: InputError) -> None:
        self.rejected[wheel] = self.rejected.get(wheel, 0) + 1
        text = f"block rejected: {exc.input_name}: {exc.value}, expected {exc.expected}"
        self.get_logger().error(f"wheel {wheel}: {text}")
        self.health.update(self._status(wheel), 2, text, part=wheel, **self._values(wheel))


def create_node(**kwargs: Any) -> OorEstimatorNode:
    """The node class of the requested ``mode`` (:func:`requested_mode`), built.

    Args:
        **kwargs: Passed to the node (tests: ``context``, ``parameter_overrides``, ...); the
            mode is then read from ``parameter_overrides``.
    """
    overrides = {p.name: p.value for p in kwargs.get("parameter_overrides", [])}
    mode = str(overrides["mode"]) if "mode" in overrides else requested_mode()
    if mode == "measured":
        return MeasuredOorEstimatorNode(**kwargs)
    return SimulationOorEstimatorNode(**kwargs)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros oor_estimator``."""
    return run_node(create_node, NODE_NAME, OOR_ESTIMATOR, argv)


if __name__ == "__main__":
    raise SystemExit(main())
