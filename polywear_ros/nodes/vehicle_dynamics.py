"""Node ``vehicle_dynamics``: the dynamics model run block by block on the track from the topics.

A thin adapter over :class:`polywear_ros.physics.dynamics.streaming.BlockSimulator` (blocks of
:func:`polywear_ros.physics.dynamics.simulate` calls joined into one continuous run; the block
and sample rules are in that module). The model comes from ``model_config``
(:func:`polywear_ros.physics.dynamics.load_model`); the run is cut into blocks of ``block_s``
simulated seconds. Per block the node publishes, per wheel, a ``polywear_msgs/ContactState`` on
``/polywear/contact`` (the nine contact parameters and the unwrapped rolling angle, continuous
across blocks) and one ``polywear_msgs/AxleBoxAcceleration`` on ``/polywear/axlebox/simulated``
(channels ``axle1_left_z``, ``axle1_left_y``, ``axle1_left_x``, ... in the model's axle-end
order, channel-major float32). A block's end sample is the next block's first, so it is not
published twice; the final block of a finite run (``length_m > 0``) carries it, so a run of
duration T gives T * rate + 1 samples, exactly what one ``simulate`` call over the whole
distance returns. Header stamps are the simulated time of the first sample, from the node's
clock at the first block (``stamp_origin: ros_time``) or from zero (``zero``).

Inputs:

* ``/polywear/track/irregularity`` (``polywear_msgs/TrackIrregularity``, with
  ``use_irregularity_topic``): consecutive blocks are buffered by distance in a
  :class:`~polywear_ros.physics.dynamics.streaming.TrackBuffer` (one uniform grid; a gap, an
  overlap, another spacing or NaN is rejected with an ERROR status). A block is simulated only
  when the buffered track covers its contact positions plus ``irregularity_margin_m`` ahead
  (and behind, where the track exists); the covered part is stitched into one
  :class:`polywear_ros.physics.excitation.track.TrackIrregularity` for the call.
* ``/polywear/oor`` (``polywear_msgs/OorProfile``, reliable + volatile, which matches volatile
  and transient-local publishers; a profile published before the start arrives with the
  oor_estimator's next periodic republication, ``profile_period_s``, and a republished profile
  equal to the last one received (wheel, source, iteration, stamp) is ignored; D30): the newest
  profile of a wheel takes effect at the wheel's next iteration boundary, i.e. the first sample
  at which its rolling angle reaches the next multiple of ``2 pi revolutions_per_iteration``
  (profiles there at the first block apply from the start; ``revolutions_per_iteration: 0``
  applies them at the next block); a block that
  crosses a boundary where a profile is waiting is cut there. ``radius_deviation_m`` is passed
  to the dynamics unchanged: N points, value k for the cell [2 pi k/N, 2 pi (k+1)/N) (the grid of
  :func:`polywear_ros.physics.oor.profile.theta_grid` that the oor_estimator publishes).

Speed: the constant ``speed_mps``, or a speed profile V(t) (``speed_profile_time_s``,
``speed_profile_mps``: knots from the run's start, linear between them, the last speed held;
docs/decisions.md D23): every block runs the profile's piece within it, the blocks' positions are
the profile's exact distance, and each message's ``speed_mps`` is the block's mean speed. A
profile is not used with ``iteration_mode``.

Iteration mode (``iteration_mode: true``, what ``polywear predict --over-ros`` runs): the
prediction loop of :func:`polywear_ros.programs.prediction.predict.run_prediction` on topics,
sample for sample. Every iteration is a new run from the static equilibrium at distance 0 on a
perfect track with the latest OorProfile of every wheel; the run's length and lead-in are those
of the in-process loop (:func:`~polywear_ros.programs.prediction.wear_run.iteration_distance_m`,
:func:`~polywear_ros.programs.prediction.wear_run.run_periods`, ``settling_s``). The lead-in
samples are simulated and not published; from the first sample after it, each wheel's
ContactState samples are published through the first sample whose rolling angle reaches the
start angle plus ``2 pi revolutions_per_iteration`` (exactly the samples the in-process
accumulator uses; the rest of the run is not simulated). The next run starts when every wheel
has an OorProfile of the same, higher ``iteration`` (the oor_estimator's update,
``reset_after_iteration: true``); profiles are never applied mid-run. With ``iterations`` > 0
the node finishes once that iteration has come back for every wheel. Stamps keep increasing
over the runs.

Health on ``/diagnostics`` (``<node>: <task>``, D32): ``simulation`` OK with the simulated
distance and the achieved real-time factor, WARN while the last block lost contact (naming the
wheels), ERROR for a rejected input or a failed integration; ``wheel <id>`` per wheel with its
contact-loss count; ``track``, ``oor`` for the inputs. Topic names are relative to the node's
namespace. Under ``use_sim_time`` the run starts after the first /clock (its stamps come
from the clock with ``stamp_origin: ros_time``). With ``exit_when_done`` the node exits (0) once
``length_m`` is simulated and every block is acknowledged; SIGINT stops it cleanly (0).
"""

from __future__ import annotations

import math
import threading
import time
import warnings
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import numpy.typing as npt
import rclpy
from polywear_msgs.msg import AxleBoxAcceleration, ContactState, OorProfile, TrackIrregularity
from rclpy.duration import Duration
from rclpy.time import Time

from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.paths import resolve_share_file
from polywear_ros.io.schemas import VEHICLE_DYNAMICS
from polywear_ros.nodes.base import LATCHED_INPUT_QOS, SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.nodes.messages import (
    as_float64,
    axlebox_channels,
    axlebox_message,
    contact_state_message,
    track_rails,
)
from polywear_ros.physics.dynamics import ContactLossWarning, SpeedProfile, load_model, simulate
from polywear_ros.physics.dynamics.streaming import (
    BlockSimulator,
    RevolutionWindow,
    SimulatedBlock,
    TrackBuffer,
)
from polywear_ros.physics.excitation.track import TrackIrregularity as Track
from polywear_ros.programs.prediction.wear_run import iteration_distance_m, run_periods

__all__ = ["VehicleDynamicsNode", "main", "resolve_config", "speed_profile"]

NODE_NAME = "vehicle_dynamics"
#: Relative to the node's namespace (D32).
TRACK_TOPIC = "polywear/track/irregularity"
OOR_TOPIC = "polywear/oor"
CONTACT_TOPIC = "polywear/contact"
AXLEBOX_TOPIC = "polywear/axlebox/simulated"
#: Flow control: wait for every reliable subscriber's acknowledgement after this many blocks
#: (the sample QoS keeps 1000 messages; a block is one message per wheel and one axle-box one).
MAX_UNACKED_BLOCKS = 50
_PARAMS = "<ros parameters>"
#: After the run, keep the node up this long so that the final /diagnostics is delivered, s.
_LINGER_S = 0.3
_STATUS = "simulation"
_TWO_PI = 2.0 * math.pi

FloatArray = npt.NDArray[np.float64]


def speed_profile(params: Mapping[str, Any]) -> SpeedProfile | None:
    """The speed profile of the node's parameters, or None for the constant ``speed_mps``.

    Args:
        params: The validated parameters (``speed_profile_time_s``, ``speed_profile_mps``).

    Returns:
        The profile, or None when both lists are empty.

    Raises:
        ConfigError: Only one list given, lists of different lengths, or times that are not
            strictly increasing from 0 (the library's check, named after the parameter).
    """
    times, speeds = params["speed_profile_time_s"], params["speed_profile_mps"]
    if not times and not speeds:
        return None
    try:
        return SpeedProfile.samples(times, speeds)
    except InputError as exc:
        name = {"speed_profile.time_s": "speed_profile_time_s"}.get(
            exc.input_name, "speed_profile_mps"
        )
        raise ConfigError(_PARAMS, name, exc.value, exc.expected) from exc


def resolve_config(value: str) -> Path:
    """The dynamics parameter file named by ``model_config``.

    Args:
        value: An absolute path, or a path relative to the working directory, else to the
            package share folder (``share/polywear_ros``, or the source tree when not installed).

    Returns:
        The existing file.

    Raises:
        ConfigError: No such file.
    """
    return resolve_share_file(
        value,
        section=_PARAMS,
        key="model_config",
        expected="an existing dynamics parameter file (absolute, relative to the working "
        "directory or to share/polywear_ros)",
    )


class VehicleDynamicsNode(PolywearNode):
    """Dynamics blocks on topics (see the module docstring)."""

    #: Read where used; the rest is read-only (D31).
    LIVE_PARAMETERS = frozenset({"frame_id"})

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, VEHICLE_DYNAMICS, **kwargs)
        p = self.params
        self.config_path = resolve_config(p["model_config"])
        self.model = load_model(self.config_path)
        self.profile = speed_profile(p)
        if self.profile is not None and p["iteration_mode"]:
            raise ConfigError(
                _PARAMS, "speed_profile_time_s", p["speed_profile_time_s"], "[] with iteration_mode"
            )
        self.speed0_mps = p["speed_mps"] if self.profile is None else self.profile.start_speed_mps
        self.simulator = BlockSimulator(
            self.model,
            self.speed0_mps,
            p["output_rate_hz"],
            p["dt_s"],
            traction_torque_nm=p["traction_torque_nm"],
            revolutions_per_iteration=p["revolutions_per_iteration"],
            speed_profile=self.profile,
        )
        self.block_samples = max(1, round(p["block_s"] * p["output_rate_hz"]))
        duration = (
            p["length_m"] / p["speed_mps"]
            if self.profile is None
            else self.profile.time_at_distance(p["length_m"])
        )
        self.total_samples = (
            max(1, round(duration * p["output_rate_hz"])) if p["length_m"] > 0.0 else 0
        )
        self.nominal_radius_m = float(
            self.model.parameters.get("wheelset.radius_m", 0.5 / self.model.contact.curvature_a_1pm)
        )
        self.channels = axlebox_channels(self.model.axle_end_ids())
        self.iteration_mode = bool(p["iteration_mode"])
        if self.iteration_mode and p["revolutions_per_iteration"] < 1:
            raise ConfigError(
                _PARAMS,
                "revolutions_per_iteration",
                p["revolutions_per_iteration"],
                ">= 1 with iteration_mode",
            )
        self.iteration = 0  # iteration_mode: the iteration being (or last) simulated
        self._latest: dict[str, tuple[int, FloatArray]] = {}  # wheel -> (iteration, profile)
        self._latest_lock = threading.Lock()
        self._lost_iterations: list[int] = []
        self._run_offset = 0  # samples of the earlier runs (iteration_mode), for the stamps
        self._warm_up()
        self.track = (
            TrackBuffer(source=self.resolve_topic_name(TRACK_TOPIC))
            if p["use_irregularity_topic"] and not self.iteration_mode
            else None
        )
        self.contact_publisher = self.create_publisher(ContactState, CONTACT_TOPIC, SAMPLE_QOS)
        self.axlebox_publisher = self.create_publisher(
            AxleBoxAcceleration, AXLEBOX_TOPIC, SAMPLE_QOS
        )
        if self.track is not None:
            self.create_subscription(TrackIrregularity, TRACK_TOPIC, self._on_track, SAMPLE_QOS)
        self.create_subscription(OorProfile, OOR_TOPIC, self._on_oor, LATCHED_INPUT_QOS)
        # wheel -> (source, iteration, stamp) of the last profile taken: republications skipped
        self._last_profile: dict[str, tuple[str, int, int, int]] = {}
        self.blocks = 0
        self.oor_received = 0
        self.finished = threading.Event()
        self.failure: BaseException | None = None
        self._stop = threading.Event()
        self._wall_start: float | None = None
        self._wall_last: float | None = None  # when the last block was published
        self._compute_s = 0.0
        self._stamp_origin_ns = 0
        self._state = "waiting for subscribers"
        extent = f"{p['length_m']:g} m" if self.total_samples else "until stopped"
        track = (
            f"the track of {self.resolve_topic_name(TRACK_TOPIC)}"
            if self.track is not None
            else "a perfect track"
        )
        pace = (
            f"paced at {p['realtime_factor']:g} x real time"
            if p["realtime_factor"] > 0
            else "as fast as possible"
        )
        if self.iteration_mode:
            extent = (
                f"iterations up to {p['iterations']}"
                if p["iterations"]
                else "iterations until stopped"
            )
            extent += (
                f" (iteration mode: {p['settling_s']:g} s lead-in not published, then "
                f"{p['revolutions_per_iteration']} revolutions per run)"
            )
        speed_text = (
            f"{p['speed_mps']:g} m/s"
            if self.profile is None
            else f"speed profile of {self.profile.time_s.size} knots from "
            f"{self.profile.start_speed_mps:g} m/s"
        )
        self.get_logger().info(
            f"model {self.model.name} ({self.config_path}), wheels "
            f"{', '.join(self.model.wheel_ids)}, {speed_text}, {extent} on {track}; "
            f"blocks of {self.block_samples} samples at {p['output_rate_hz']:g} Hz on "
            f"{self.contact_publisher.topic_name} and {self.axlebox_publisher.topic_name}, "
            f"{pace}; OOR from {self.resolve_topic_name(OOR_TOPIC)} every "
            f"{p['revolutions_per_iteration']} revolution(s)"
        )
        self._thread = threading.Thread(target=self._run, name=NODE_NAME, daemon=True)
        self._thread.start()

    def _warm_up(self) -> None:
        """Compile the numba kernels and check the rate, step and speed with the library."""
        p = self.params
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", ContactLossWarning)
                simulate(
                    self.model,
                    self.speed0_mps,
                    2.0 * self.speed0_mps / p["output_rate_hz"],
                    traction_torque_nm=p["traction_torque_nm"],
                    dt_s=p["dt_s"],
                    output_rate_hz=p["output_rate_hz"],
                )
        except InputError as exc:
            raise ConfigError(_PARAMS, exc.input_name, exc.value, exc.expected) from exc

    # --- inputs (executor thread) ------------------------------------------------------------

    def _on_track(self, msg: Any) -> None:
        assert self.track is not None
        try:
            self.track.add(float(msg.start_distance_m), float(msg.spacing_m), track_rails(msg))
        except InputError as exc:
            self._reject(
                "track", f"track irregularity block at {msg.start_distance_m:g} m rejected: {exc}"
            )
            return
        extent = self.track.extent()
        self.health.update(
            "track",
            0,
            "track blocks accepted",
            track_to_m=f"{extent[1]:.6g}" if extent else "nan",
        )

    def _on_oor(self, msg: Any) -> None:
        wheel = str(msg.wheel_id)
        key = (str(msg.source), int(msg.iteration), msg.header.stamp.sec, msg.header.stamp.nanosec)
        if self._last_profile.get(wheel) == key:
            return  # a periodic republication of the profile already taken
        try:
            if self.iteration_mode:
                values = self.simulator.check_profile(wheel, as_float64(msg.radius_deviation_m))
                with self._latest_lock:
                    self._latest[wheel] = (int(msg.iteration), values)
            else:
                self.simulator.offer(wheel, as_float64(msg.radius_deviation_m))
        except InputError as exc:
            self._reject("oor", f"OorProfile of wheel {wheel or '<no wheel_id>'} rejected: {exc}")
            return
        self._last_profile[wheel] = key
        self.oor_received += 1
        self.health.update("oor", 0, "profiles accepted", profiles_received=self.oor_received)
        self.get_logger().info(
            f"wheel {wheel}: OorProfile (source {msg.source or '?'}, iteration {msg.iteration}, "
            f"{len(msg.radius_deviation_m)} points, run-out {msg.runout_m * 1e6:.3g} um) received; "
            + (
                "it is used from the next run"
                if self.iteration_mode
                else "it takes effect at the next iteration boundary"
            )
        )

    def _reject(self, kind: str, text: str) -> None:
        """A rejected input: an ERROR log line and status ``<node>: <kind>``."""
        self.get_logger().error(text)
        self.health.update(kind, 2, text)

    # --- the simulation (worker thread) ------------------------------------------------------

    def _run(self) -> None:
        try:
            if self._wait_for_start():
                self._loop()
        except PolywearError as exc:
            self.failure = exc
            text = f"simulation stopped at {self.simulator.distance_m():.6g} m: {exc}"
            self.get_logger().error(text)
            self._report(level=2, message=text)
        except Exception as exc:  # reported to the main thread, which re-raises it
            if not self._stop.is_set() and self.context.ok():
                self.failure = exc

    def _running(self) -> bool:
        return not self._stop.is_set() and self.context.ok()

    def _wait_for_start(self) -> bool:
        p = self.params
        needed = p["wait_for_subscribers"]
        if needed:
            self.get_logger().info(
                f"waiting for {needed} subscriber(s) on {self.resolve_topic_name(CONTACT_TOPIC)}"
            )
        while self._running() and self.contact_publisher.get_subscription_count() < needed:
            time.sleep(0.02)
        deadline = time.monotonic() + p["oor_wait_s"]
        while (
            self._running()
            and time.monotonic() < deadline
            and self.oor_received == 0
            and self.count_publishers(OOR_TOPIC) > 0
        ):
            time.sleep(0.02)
        if not self._running() or not self.wait_for_clock(self._running):
            return False
        self._wall_start = time.monotonic()
        self._stamp_origin_ns = (
            self.get_clock().now().nanoseconds if p["stamp_origin"] == "ros_time" else 0
        )
        self._state = "simulating"
        return True

    def _finish(self, what: str) -> None:
        self._wait_acked()
        self._state = "finished"
        self.get_logger().info(f"simulated {what} in {self.blocks} blocks")
        self._report()
        self.health.publish()  # the final state now, not at the next period
        self.finished.set()

    def _loop(self) -> None:
        p = self.params
        sim = self.simulator
        if self.iteration_mode:
            self._iterate()
            return
        unacked = 0
        while self._running():
            if self.total_samples and sim.sample >= self.total_samples:
                self._finish(f"{sim.time_s():.6g} s ({sim.distance_m():.6g} m)")
                return
            samples = self.block_samples
            if self.total_samples:
                samples = min(samples, self.total_samples - sim.sample)
            track = self._track_for(samples)
            if track is None and self.track is not None:
                return  # stopped while waiting
            started = time.monotonic()
            block = sim.run_block(samples, track, final=sim.sample + samples == self.total_samples)
            self._compute_s += time.monotonic() - started
            for wheel in block.applied:
                where = sim.distance_m(block.first_sample)
                angle = block.result.contact[wheel].rolling_angle_rad[0]
                self.get_logger().info(
                    f"wheel {wheel}: new OOR profile in effect from "
                    f"{where:.6g} m (rolling angle {angle:.6g} rad)"
                )
            self._pace(block.first_sample + block.count)
            self._publish(block)
            self._wall_last = time.monotonic()
            self.blocks += 1
            unacked += 1
            if unacked >= MAX_UNACKED_BLOCKS:
                self._wait_acked()
                unacked = 0
            if self.track is not None:
                self.track.trim(sim.distance_m() - p["irregularity_margin_m"])
            self._report(block)

    # --- iteration mode (worker thread) ------------------------------------------------------

    def _iterate(self) -> None:
        """One run per iteration, each started by the profiles of the previous (module doc)."""
        p = self.params
        n_rev = p["revolutions_per_iteration"]
        distance = iteration_distance_m(
            n_rev, _TWO_PI * self.nominal_radius_m, p["speed_mps"], p["output_rate_hz"]
        )
        lead, periods = run_periods(distance, p["speed_mps"], p["settling_s"], p["output_rate_hz"])
        used = -1
        while self._running():
            got = self._wait_profiles(used)
            if got is None:
                return
            used, profiles = got
            if p["iterations"] and used >= p["iterations"]:
                self._finish(f"{used} iteration(s)")
                return
            self._run_iteration(used + 1, profiles, lead, periods)

    def _wait_profiles(self, used: int) -> tuple[int, dict[str, FloatArray]] | None:
        """Wait for an OorProfile of one iteration > ``used`` for every wheel (None: stopped)."""
        wheels = self.model.wheel_ids
        waiting = False
        while self._running():
            with self._latest_lock:
                latest = {w: self._latest[w] for w in wheels if w in self._latest}
            iterations = {it for it, _ in latest.values()}
            if len(latest) == len(wheels) and len(iterations) == 1:
                iteration = iterations.pop()
                if iteration > used:
                    return iteration, {w: values for w, (_, values) in latest.items()}
            if not waiting:
                self._state = (
                    f"waiting for the OorProfile of iteration > {used} of every "
                    f"wheel on {self.resolve_topic_name(OOR_TOPIC)}"
                )
                self._report()
                waiting = True
            time.sleep(0.005)
        return None

    def _run_iteration(
        self, iteration: int, profiles: Mapping[str, FloatArray], lead: int, periods: int
    ) -> None:
        """Simulate one run and publish every wheel's samples of its revolutions."""
        p, sim = self.params, self.simulator
        n_rev = p["revolutions_per_iteration"]
        wheels = self.model.wheel_ids
        sim.restart(profiles)
        self.iteration = iteration
        self._state = f"iteration {iteration}: simulating"
        self.get_logger().info(
            f"iteration {iteration}: a new run from the static equilibrium "
            "with the latest profiles of " + ", ".join(wheels)
        )
        window = RevolutionWindow(wheels, lead, n_rev)
        lost = False
        unacked = 0
        while self._running() and not window.complete:
            if sim.sample >= periods:
                raise InputError(
                    "revolutions_per_iteration",
                    n_rev,
                    f"revolutions the run covers (wheel(s) {', '.join(window.missing())} did "
                    "not reach them; the rolling radius is far from nominal)",
                )
            samples = min(self.block_samples, periods - sim.sample)
            started = time.monotonic()
            block = sim.run_block(samples, None, final=sim.sample + samples == periods)
            self._compute_s += time.monotonic() - started
            lost |= any(block.lost.values())
            rows = window.rows(block)
            if rows:
                self._publish(block, rows)
                unacked += 1
                if unacked >= MAX_UNACKED_BLOCKS:
                    self._wait_acked()
                    unacked = 0
            self._wall_last = time.monotonic()
            self.blocks += 1
            self._report(block)
        if lost:
            self._lost_iterations.append(iteration)
        self._run_offset += sim.sample
        self._state = f"iteration {iteration}: published, waiting for its profiles"
        self._report()

    def _track_for(self, samples: int) -> Track | None:
        """Wait until the buffered track covers the next block and cut it out (None: stopped)."""
        if self.track is None:
            return None
        sim, margin = self.simulator, self.params["irregularity_margin_m"]
        x_start = sim.distance_m()
        x_end = sim.distance_m(sim.sample + samples) + margin
        waiting = False
        while self._running():
            if self.track.covers(x_start, x_end):
                return self.track.window(x_start - margin, x_end)
            if not waiting:
                extent = self.track.extent()
                have = "none" if extent is None else f"{extent[0]:g}..{extent[1]:g} m"
                self._state = f"waiting for track irregularity up to {x_end:.6g} m (have {have})"
                self._report()
                waiting = True
            time.sleep(0.005)
        return None

    def _pace(self, end_sample: int) -> None:
        factor = self.params["realtime_factor"]
        if factor <= 0.0 or self._wall_start is None:
            return
        due = self._wall_start + self.simulator.time_s(end_sample) / factor
        while self._running() and time.monotonic() < due:
            time.sleep(min(0.05, max(0.0, due - time.monotonic())))

    def _wait_acked(self) -> None:
        for publisher in (self.contact_publisher, self.axlebox_publisher):
            while self._running() and not publisher.wait_for_all_acked(Duration(seconds=1.0)):
                pass

    def _stamp(self, sample: int) -> Any:
        rate = self.params["output_rate_hz"]
        return Time(nanoseconds=self._stamp_origin_ns + round(sample * 1e9 / rate)).to_msg()

    def _publish(
        self, block: SimulatedBlock, rows: Mapping[str, tuple[int, int]] | None = None
    ) -> None:
        """Publish a block: every wheel's rows [lo, hi) (default: the block's ``count`` rows)."""
        p, r = self.params, block.result
        if rows is None:
            rows = dict.fromkeys(self.model.wheel_ids, (0, block.count))
        first = self._run_offset + block.first_sample
        for wheel, wheel_rows in rows.items():
            self.contact_publisher.publish(
                contact_state_message(
                    r.contact[wheel],
                    wheel_rows,
                    wheel_id=wheel,
                    stamp=self._stamp(first + wheel_rows[0]),
                    frame_id=p["frame_id"],
                    rate_hz=p["output_rate_hz"],
                    speed_mps=r.mean_speed_mps(*wheel_rows),
                    nominal_radius_m=self.nominal_radius_m,
                )
            )
        lo = min(a for a, _ in rows.values())
        hi = max(b for _, b in rows.values())
        self.axlebox_publisher.publish(
            axlebox_message(
                r,
                self.model.axle_end_ids(),
                (lo, hi),
                channels=self.channels,
                stamp=self._stamp(first + lo),
                frame_id=p["frame_id"],
                rate_hz=p["output_rate_hz"],
            )
        )

    # --- health ------------------------------------------------------------------------------

    def _report(
        self,
        block: SimulatedBlock | None = None,
        level: int | None = None,
        message: str | None = None,
    ) -> None:
        sim = self.simulator
        elapsed = (
            self._wall_last - self._wall_start
            if self._wall_start is not None and self._wall_last is not None
            else 0.0
        )
        values: dict[str, Any] = {
            "simulated_distance_m": f"{sim.distance_m():.6g}",
            "simulated_time_s": f"{sim.time_s():.6g}",
            "realtime_factor": f"{sim.time_s() / elapsed:.4g}" if elapsed > 0 else "nan",
            "compute_realtime_factor": (
                f"{sim.time_s() / self._compute_s:.4g}" if self._compute_s > 0 else "nan"
            ),
            "blocks": self.blocks,
            "oor_wheels": ",".join(sorted(sim.active)) or "none",
        }
        if self.iteration_mode:
            values["iteration"] = self.iteration
            values["contact_lost_iterations"] = ",".join(map(str, self._lost_iterations)) or "none"
        if block is not None:
            lost = {w: k for w, k in block.lost.items() if k}
            for wheel, count in block.lost.items():
                self.health.update(
                    f"wheel {wheel}",
                    1 if count else 0,
                    f"contact lost in {count} of {block.count} samples" if count else "in contact",
                    part=wheel,
                    contact_lost_samples=count,
                    block_samples=block.count,
                )
            if lost and level is None:
                level = 1
                message = "contact lost: " + ", ".join(
                    f"wheel {w} ({k} of {block.count} samples)" for w, k in lost.items()
                )
        if level is None:
            level, message = 0, self._state
        self.health.update(_STATUS, level, message or self._state, **values)

    def on_shutdown(self) -> None:
        """Stop the simulation thread before the node is destroyed."""
        self._stop.set()
        self._thread.join(timeout=10.0)
        if not self.finished.is_set():
            sim = self.simulator
            self.get_logger().info(
                f"stopped after {sim.time_s():.6g} s simulated "
                f"({sim.distance_m():.6g} m) in {self.blocks} blocks"
            )


def _spin(node: PolywearNode) -> None:
    assert isinstance(node, VehicleDynamicsNode)
    while rclpy.ok() and not (node.params["exit_when_done"] and node.finished.is_set()):
        if node.failure is not None:
            raise node.failure
        rclpy.spin_once(node, timeout_sec=0.05)
    linger = time.monotonic() + _LINGER_S
    while rclpy.ok() and time.monotonic() < linger:  # deliver the last /diagnostics
        rclpy.spin_once(node, timeout_sec=0.05)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros vehicle_dynamics``."""
    return run_node(VehicleDynamicsNode, NODE_NAME, VEHICLE_DYNAMICS, argv, spin=_spin)


if __name__ == "__main__":
    raise SystemExit(main())
