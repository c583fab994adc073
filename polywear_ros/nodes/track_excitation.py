"""Node ``track_excitation``: rail irregularity blocks ahead of the vehicle.

The track is one random sample of :func:`polywear_ros.physics.excitation.track.track_irregularity`
(spectrum, channels, wavelength band, seed, spacing), generated at start-up over ``length_m``
and published cut into blocks of ``block_length_m`` as ``polywear_msgs/TrackIrregularity`` on
``/polywear/track/irregularity`` (float32 samples); the blocks concatenated are that sample,
so a run is reproducible from its seed. With ``rail_roughness`` (default ``none``) the
short-wave rail roughness of
:func:`~polywear_ros.physics.excitation.roughness.track_with_roughness` is added to both
vertical rails and the track is published on its finer grid (``rail_roughness_spacing_m``;
docs/decisions.md D38). With ``length_m = 0`` the node runs forever over a sample of
``repeat_length_m`` repeated periodically (the random-phase sample is periodic over its n
points, so the repetition has no seam; so is the rough track); the block positions keep
growing.

Blocks are published while the track covered so far ends less than ``lookahead_m`` ahead of the
vehicle position. The position advances with time at ``speed_mps`` (on the node's clock, so
``use_sim_time`` follows /clock), or, with ``follow_speed_topic``, by integrating the speed of
``/polywear/vehicle/speed`` (``geometry_msgs/TwistStamped``, ``twist.linear.x``) over the
messages' header stamps (trapezoid rule). Nothing is paced beyond that: a large look-ahead
publishes as fast as the subscribers acknowledge (the node waits for every reliable subscriber
to acknowledge after ``max_unacked_blocks`` blocks, so no block is dropped from the history).
The node waits for ``wait_for_subscribers`` subscribers before the first block and, with
``exit_when_done``, exits (0) once ``length_m`` is covered and acknowledged. Under
``use_sim_time`` nothing is published before the first /clock (the blocks are stamped with the
node's clock). Topic names are relative to the node's namespace; the speed input is best
effort (D30); the /diagnostics status is ``<node>: track`` (D32).
"""

from __future__ import annotations

import math
import threading
import time
from typing import Any

import numpy as np
import rclpy
from geometry_msgs.msg import TwistStamped
from polywear_msgs.msg import TrackIrregularity
from rclpy.duration import Duration

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.io.schemas import TRACK_EXCITATION
from polywear_ros.nodes.base import SAMPLE_QOS, SENSOR_QOS, PolywearNode, run_node
from polywear_ros.nodes.messages import track_irregularity_message
from polywear_ros.physics.excitation.roughness import track_with_roughness
from polywear_ros.physics.excitation.track import RAILS, track_irregularity

NODE_NAME = "track_excitation"
#: Relative to the node's namespace (D32).
TRACK_TOPIC = "polywear/track/irregularity"
SPEED_TOPIC = "polywear/vehicle/speed"
#: Speed input: best effort matches reliable and best-effort speed sources; a lost speed message
#: only lengthens one integration step.
SPEED_QOS = SENSOR_QOS
_STATUS = "track"


class SpeedIntegrator:
    """Running distance from speed samples, trapezoid rule over their time stamps.

    Args:
        initial_speed_mps: Speed assumed before the first sample, m/s.
    """

    def __init__(self, initial_speed_mps: float) -> None:
        self.position_m = 0.0
        self.speed_mps = initial_speed_mps
        self._last_stamp_s: float | None = None
        self._lock = threading.Lock()

    def add(self, stamp_s: float, speed_mps: float) -> str | None:
        """Add one speed sample.

        Args:
            stamp_s: Its time stamp, s.
            speed_mps: Its speed, m/s.

        Returns:
            None, or why the sample was not used (the caller warns).
        """
        if not (math.isfinite(speed_mps) and math.isfinite(stamp_s)):
            return f"speed sample {speed_mps!r} at {stamp_s!r} s is not finite; ignored"
        if speed_mps < 0.0:
            return f"negative speed {speed_mps:g} m/s; the position does not go back, ignored"
        with self._lock:
            last = self._last_stamp_s
            self._last_stamp_s = stamp_s
            previous = self.speed_mps
            self.speed_mps = speed_mps
            if last is None:
                return None
            if stamp_s < last:
                return f"speed stamp went back from {last:.6f} s to {stamp_s:.6f} s; restarted"
            self.position_m += 0.5 * (previous + speed_mps) * (stamp_s - last)
        return None

    def position(self) -> float:
        """The distance travelled so far, m."""
        with self._lock:
            return self.position_m


class TrackExcitationNode(PolywearNode):
    """Publishes a seeded track irregularity in blocks (see the module docstring)."""

    #: Read where used; the rest is read-only (D31).
    LIVE_PARAMETERS = frozenset({"frame_id", "lookahead_m"})

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, TRACK_EXCITATION, **kwargs)
        p = self.params
        band = p["band_m"]
        if len(band) != 2:
            raise ConfigError(
                "<ros parameters>", "band_m", band, "[shortest, longest] wavelength in m"
            )
        rough_band = p["rail_roughness_band_m"]
        if len(rough_band) != 2:
            raise ConfigError(
                "<ros parameters>",
                "rail_roughness_band_m",
                rough_band,
                "[shortest, longest] band centre wavelength in m",
            )
        self.finite = p["length_m"] > 0.0
        length = p["length_m"] if self.finite else p["repeat_length_m"]
        try:
            self.track = track_irregularity(
                p["spectrum"],
                length,
                p["spacing_m"],
                p["seed"],
                (band[0], band[1]),
                include=p["include"] or None,
            )
        except InputError as exc:
            name = {"wavelength_band_m": "band_m"}.get(exc.input_name, exc.input_name)
            raise ConfigError("<ros parameters>", name, exc.value, exc.expected) from exc
        try:
            self.track, self.roughness = track_with_roughness(
                self.track,
                p["rail_roughness"],
                seed=p["seed"],
                offset_db=p["rail_roughness_offset_db"],
                csv_path=p["rail_roughness_csv"],
                csv_units=p["rail_roughness_csv_units"],
                wavelength_band_m=(rough_band[0], rough_band[1]),
                spacing_m=p["rail_roughness_spacing_m"],
                contact_semi_length_m=p["contact_semi_length_m"],
                periodic=not self.finite,
            )
        except InputError as exc:
            name = {
                "wavelength_band_m": "rail_roughness_band_m",
                "offset_db": "rail_roughness_offset_db",
                "spacing_m": "rail_roughness_spacing_m",
            }.get(exc.input_name, exc.input_name)
            raise ConfigError("<ros parameters>", name, exc.value, exc.expected) from exc
        self.spacing_m: float = self.track.spacing_m
        self.samples = {
            name: np.asarray(getattr(self.track, name), dtype=np.float32) for name in RAILS
        }
        self.n = int(self.track.distance_m.shape[0])
        self.block_points = max(1, round(p["block_length_m"] / self.spacing_m))
        self.publisher = self.create_publisher(TrackIrregularity, TRACK_TOPIC, SAMPLE_QOS)
        self.integrator: SpeedIntegrator | None = None
        if p["follow_speed_topic"]:
            self.integrator = SpeedIntegrator(p["speed_mps"])
            self.create_subscription(TwistStamped, SPEED_TOPIC, self._on_speed, SPEED_QOS)
        self.next_index = 0
        self.blocks = 0
        self.finished = threading.Event()
        self._start_ns: int | None = None
        self._warning: str | None = None
        self._state = "waiting for subscribers"
        source = (
            f"the speed on {self.resolve_topic_name(SPEED_TOPIC)}"
            if self.integrator is not None
            else f"{p['speed_mps']:g} m/s"
        )
        extent = (
            f"{p['length_m']:g} m" if self.finite else f"forever (a {length:g} m sample repeated)"
        )
        self.get_logger().info(
            f"track {p['spectrum']} channels {', '.join(self.track.include)} seed {p['seed']}, "
            f"{self.n} points at {self.spacing_m:g} m, {extent}; blocks of {self.block_points} "
            f"points on {self.publisher.topic_name}, {p['lookahead_m']:g} m ahead, "
            f"position from {source}"
            + (
                ""
                if self.roughness is None
                else f"; rail roughness {self.roughness.source}, contact filter a = "
                f"{p['contact_semi_length_m']:g} m"
            )
        )
        self._thread = threading.Thread(target=self._run, name=NODE_NAME, daemon=True)
        self._thread.start()

    def _on_speed(self, msg: Any) -> None:
        assert self.integrator is not None
        stamp = msg.header.stamp.sec + 1e-9 * msg.header.stamp.nanosec
        problem = self.integrator.add(stamp, float(msg.twist.linear.x))
        if problem is not None and problem != self._warning:
            self.get_logger().warning(problem)
        self._warning = problem
        self._report()

    def position_m(self) -> float:
        """The vehicle position along the track, m."""
        if self.integrator is not None:
            return self.integrator.position()
        if self._start_ns is None:
            return 0.0
        elapsed = max(0, self.get_clock().now().nanoseconds - self._start_ns) * 1e-9
        return self.params["speed_mps"] * elapsed

    def block(self, first: int) -> Any:
        """The message of the block that starts at sample ``first``."""
        stop = first + self.block_points
        if self.finite:
            stop = min(stop, self.n)
        index = np.arange(first, stop) % self.n
        return track_irregularity_message(
            [self.samples[name][index] for name in RAILS],
            start_distance_m=first * self.spacing_m,
            spacing_m=self.spacing_m,
            stamp=self.get_clock().now().to_msg(),
            frame_id=self.params["frame_id"],
        )

    def _wait_for_subscribers(self) -> bool:
        needed = self.params["wait_for_subscribers"]
        logged = False
        while self.context.ok():
            if self.publisher.get_subscription_count() >= needed:
                return True
            if not logged:
                self.get_logger().info(
                    f"waiting for {needed} subscriber(s) on {self.resolve_topic_name(TRACK_TOPIC)}"
                )
                logged = True
            time.sleep(0.02)
        return False

    def _wait_acked(self) -> None:
        while self.context.ok() and not self.publisher.wait_for_all_acked(Duration(seconds=1.0)):
            pass

    def _run(self) -> None:
        p = self.params
        if not self._wait_for_subscribers() or not self.wait_for_clock(self.context.ok):
            return
        self._start_ns = self.get_clock().now().nanoseconds
        self._state = "publishing"
        unacked = 0
        while self.context.ok():
            limit = self.position_m() + p["lookahead_m"]
            while (
                self.context.ok()
                and (not self.finite or self.next_index < self.n)
                and (self.next_index * self.spacing_m <= limit)
            ):
                msg = self.block(self.next_index)
                self.publisher.publish(msg)
                self.next_index += len(msg.vertical_left_m)
                self.blocks += 1
                unacked += 1
                if unacked >= p["max_unacked_blocks"]:
                    self._wait_acked()
                    unacked = 0
            covered = self.next_index * self.spacing_m
            if self.finite and self.next_index >= self.n:
                self._wait_acked()
                self.get_logger().info(
                    f"published {self.blocks} blocks, {self.n} points ({covered:g} m)"
                )
                self._state = "finished"
                self._report()
                self.finished.set()
                return
            self._report()
            time.sleep(0.01)

    def _report(self) -> None:
        """Set the track status: WARN while the last speed sample was unusable, else OK."""
        warning = self._warning
        self.health.update(
            _STATUS,
            0 if warning is None else 1,
            warning or self._state,
            blocks=self.blocks,
            covered_m=f"{self.next_index * self.spacing_m:g}",
            position_m=f"{self.position_m():g}",
        )


def _spin(node: PolywearNode) -> None:
    assert isinstance(node, TrackExcitationNode)
    while rclpy.ok() and not (node.params["exit_when_done"] and node.finished.is_set()):
        rclpy.spin_once(node, timeout_sec=0.05)


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros track_excitation``."""
    return run_node(TrackExcitationNode, NODE_NAME, TRACK_EXCITATION, argv, spin=_spin)


if __name__ == "__main__":
    raise SystemExit(main())
