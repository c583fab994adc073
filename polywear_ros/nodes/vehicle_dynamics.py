"""Node ``vehicle_dynamics``: the dynamics model run block by block on the track from the topics.

A thin adapter over :func:`polywear_ros.physics.dynamics.simulate`. The model comes from
``model_config`` (:func:`polywear_ros.physics.dynamics.load_model`). The run is cut into blocks of
``block_s`` simulated seconds; each block is one ``simulate`` call that starts from the previous
block's final state (``initial_state``) at the previous block's final contact position
(``start_distance_m``), so the blocks join into one continuous run (the first block starts from
the static equilibrium at distance 0). Per block the node publishes, per wheel, a
``polywear_msgs/ContactState`` on ``/polywear/contact`` (the nine contact parameters and the
unwrapped rolling angle, continuous across blocks) and one ``polywear_msgs/AxleBoxAcceleration``
on ``/polywear/axlebox/simulated`` (channels ``axle1_left_z``, ``axle1_left_y``,
``axle1_left_x``, ... in the model's axle-end order, channel-major float32).

Samples: a block of n samples covers [t_k, t_k + n / rate); its last output (the state at the
block end) is the first sample of the next block, so it is not published twice. The final block
of a finite run (``length_m > 0``) also carries that end sample, so a run of duration T gives
T * rate + 1 samples, exactly what one ``simulate`` call over the whole distance returns.
Header stamps are the simulated time of the first sample, from the node's clock at the first
block (``stamp_origin: ros_time``) or from zero (``zero``).

Inputs:

* ``/polywear/track/irregularity`` (``polywear_msgs/TrackIrregularity``, with
  ``use_irregularity_topic``): consecutive blocks are buffered by distance (one uniform grid; a
  gap, an overlap, another spacing or NaN is rejected with an ERROR status). A block is simulated
  only when the buffered track covers its contact positions plus ``irregularity_margin_m``
  ahead (and behind, where the track exists); the covered part is stitched into one
  :class:`polywear_ros.physics.excitation.track.TrackIrregularity` for the call.
* ``/polywear/oor`` (``polywear_msgs/OorProfile``, reliable + transient local, so a profile
  published before the start arrives latched): the newest profile of a wheel takes effect at the
  wheel's next iteration boundary, i.e. the first sample at which its rolling angle reaches the
  next multiple of ``2 pi revolutions_per_iteration`` (profiles there at the first block apply
  from the start; ``revolutions_per_iteration: 0`` applies them at the next block). A block that
  crosses a boundary where a profile is waiting is cut there and the run goes on from the state at
  that sample with the new profile. ``radius_deviation_m`` is passed to the dynamics unchanged:
  N points, value k for the cell [2 pi k/N, 2 pi (k+1)/N) (the grid of
  :func:`polywear_ros.physics.oor.profile.theta_grid` that the oor_estimator publishes).

Iteration mode (``iteration_mode: true``, what ``polywear predict --over-ros`` runs): the
prediction loop of :func:`polywear_ros.programs.prediction.predict.run_prediction` on topics,
sample for sample.
Every iteration is a new run from the static equilibrium at distance 0 on a perfect track with
the latest OorProfile of every wheel; the run's length and lead-in are those of the in-process
loop (:func:`~polywear_ros.programs.prediction.predict.iteration_distance_m`,
:func:`~polywear_ros.programs.prediction.predict.run_periods`, ``settling_s``). The lead-in samples
are
simulated and not published; from the first sample after it, each wheel's ContactState samples
are published through the first sample whose rolling angle reaches the start angle plus
``2 pi revolutions_per_iteration`` (exactly the samples the in-process accumulator uses; the
rest of the run is not simulated). The next run starts when every wheel has an OorProfile of
the same, higher ``iteration`` (the oor_estimator's update, ``reset_after_iteration: true``);
profiles are never applied mid-run. With ``iterations`` > 0 the node finishes once that
iteration has come back for every wheel. Stamps keep increasing over the runs.

Health on ``/diagnostics``: ``polywear/vehicle_dynamics/simulation`` OK with the simulated
distance and the achieved real-time factor, WARN while the last block lost contact (naming the
wheels), ERROR for a rejected input or a failed integration; ``polywear/vehicle_dynamics/<wheel>``
per wheel with its contact-loss count. With ``exit_when_done`` the node exits (0) once
``length_m`` is simulated and every block is acknowledged; SIGINT stops it cleanly (0).
"""

from __future__ import annotations

import math
import re
import threading
import time
import warnings
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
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
from polywear_ros.nodes.base import ALERT_QOS, SAMPLE_QOS, PolywearNode, run_node
from polywear_ros.nodes.contact_wear import as_float64, to_array_d
from polywear_ros.nodes.track_excitation import to_array_f
from polywear_ros.physics.dynamics import ContactLossWarning, SimulationResult, load_model, simulate
from polywear_ros.physics.excitation.track import TrackIrregularity as Track
from polywear_ros.physics.excitation.track import track_from_profiles
from polywear_ros.programs.prediction.wear_run import iteration_distance_m, run_periods

__all__ = [
    "BlockSimulator",
    "SimulatedBlock",
    "TrackBuffer",
    "VehicleDynamicsNode",
    "axlebox_channels",
    "main",
    "resolve_config",
]

NODE_NAME = "vehicle_dynamics"
TRACK_TOPIC = "/polywear/track/irregularity"
OOR_TOPIC = "/polywear/oor"
CONTACT_TOPIC = "/polywear/contact"
AXLEBOX_TOPIC = "/polywear/axlebox/simulated"
#: Flow control: wait for every reliable subscriber's acknowledgement after this many blocks
#: (the sample QoS keeps 1000 messages; a block is one message per wheel and one axle-box one).
MAX_UNACKED_BLOCKS = 50
_PARAMS = "<ros parameters>"
#: After the run, keep the node up this long so that the final /diagnostics is delivered, s.
_LINGER_S = 0.3
_STATUS = f"polywear/{NODE_NAME}/simulation"
_CHANNELS = ("vertical_left_m", "vertical_right_m", "lateral_left_m", "lateral_right_m")
_TWO_PI = 2.0 * math.pi

FloatArray = npt.NDArray[np.float64]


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


def axlebox_channels(axle_end_ids: Sequence[str]) -> list[str]:
    """Channel names of the axle-box message: ``axle<n>_<left|right>_<z|y|x>`` per axle end.

    Args:
        axle_end_ids: The model's axle-end ids, named after their wheel (``1L``, ``1R``, ...).

    Returns:
        Three names per axle end (z, y, x), in the given order; an id that is not
        ``<number><L|R>`` keeps its own name (``<id>_z`` ...).
    """
    names: list[str] = []
    for end in axle_end_ids:
        match = re.fullmatch(r"(\d+)([LR])", end)
        base = (
            f"axle{match.group(1)}_{'left' if match.group(2) == 'L' else 'right'}" if match else end
        )
        names.extend(f"{base}_{axis}" for axis in ("z", "y", "x"))
    return names


class TrackBuffer:
    """Consecutive TrackIrregularity blocks on one uniform grid, cut out again by distance.

    Thread-safe: blocks are added from the subscription callback and read by the simulation.
    """

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._spacing: float | None = None
        self._first = 0  # grid index of the first buffered point
        self._rows: list[FloatArray] = [np.zeros(0) for _ in _CHANNELS]

    @property
    def spacing_m(self) -> float | None:
        """The grid spacing, m (None before the first block)."""
        return self._spacing

    def add(self, start_m: float, spacing_m: float, channels: Sequence[FloatArray]) -> None:
        """Append one block.

        Args:
            start_m: Position of its first sample, m.
            spacing_m: Its grid spacing, m.
            channels: The four rails (vertical left/right, lateral left/right), m, one length.

        Raises:
            InputError: Another spacing, a gap or an overlap with the buffered track, arrays of
                different lengths, an empty block or NaN/inf.
        """
        if not (math.isfinite(spacing_m) and spacing_m > 0.0):
            raise InputError("spacing_m", spacing_m, "a finite spacing > 0 (m)")
        if not math.isfinite(start_m):
            raise InputError("start_distance_m", start_m, "a finite position (m)")
        n = channels[0].shape[0]
        for name, row in zip(_CHANNELS, channels, strict=True):
            if row.shape != (n,):
                raise InputError(
                    name, f"{row.shape[0]} samples", f"{n} samples, as vertical_left_m"
                )
            if not np.all(np.isfinite(row)):
                raise InputError(
                    name,
                    f"non-finite sample {int(np.argmin(np.isfinite(row)))}",
                    "finite rail positions (m)",
                )
        if n == 0:
            raise InputError("vertical_left_m", "0 samples", "at least one sample")
        with self._lock:
            if self._spacing is None:
                self._spacing = spacing_m
                self._first = round(start_m / spacing_m)
                if abs(self._first * spacing_m - start_m) > 1e-6 * spacing_m:
                    raise InputError(
                        "start_distance_m", start_m, f"a multiple of spacing_m = {spacing_m:g} m"
                    )
            elif abs(spacing_m - self._spacing) > 1e-9 * self._spacing:
                raise InputError(
                    "spacing_m", spacing_m, f"the buffered spacing {self._spacing:g} m"
                )
            expected = (self._first + self._rows[0].shape[0]) * self._spacing
            if self._rows[0].shape[0] and abs(start_m - expected) > 1e-6 * self._spacing:
                what = "a gap" if start_m > expected else "an overlap"
                raise InputError(
                    "start_distance_m",
                    start_m,
                    f"{expected:.9g} m, the end of the buffered track ({what})",
                )
            self._rows = [
                np.concatenate([old, np.asarray(new, dtype=np.float64)])
                for old, new in zip(self._rows, channels, strict=True)
            ]

    def extent(self) -> tuple[float, float] | None:
        """(first, last) buffered grid position, m, or None when empty."""
        with self._lock:
            if self._spacing is None or self._rows[0].shape[0] == 0:
                return None
            return (
                self._first * self._spacing,
                (self._first + self._rows[0].shape[0] - 1) * self._spacing,
            )

    def covers(self, x_from_m: float, x_to_m: float) -> bool:
        """Whether the buffer holds the track from x_from_m (inclusive) to x_to_m."""
        extent = self.extent()
        if extent is None:
            return False
        tol = 1e-9 * max(1.0, abs(x_to_m))
        return extent[0] <= x_from_m + tol and extent[1] >= x_to_m - tol

    def window(self, x_from_m: float, x_to_m: float) -> Track:
        """The buffered grid points that bracket [x_from_m, x_to_m] as one TrackIrregularity.

        Args:
            x_from_m: First position needed, m (clipped to the buffered start).
            x_to_m: Last position needed, m (clipped to the buffered end).

        Returns:
            The stitched track on the grid positions index * spacing.
        """
        with self._lock:
            assert self._spacing is not None
            dx, n = self._spacing, self._rows[0].shape[0]
            i0 = min(max(0, math.floor(x_from_m / dx - self._first + 1e-9)), n - 2)
            i1 = max(min(n - 1, math.ceil(x_to_m / dx - self._first - 1e-9)), i0 + 1)
            index = self._first + np.arange(i0, i1 + 1)
            rows = [row[i0 : i1 + 1] for row in self._rows]
        return track_from_profiles(
            index * dx,
            vertical_left_m=rows[0],
            vertical_right_m=rows[1],
            lateral_left_m=rows[2],
            lateral_right_m=rows[3],
            source=TRACK_TOPIC,
        )

    def trim(self, x_before_m: float) -> None:
        """Drop the grid points before x_before_m (keeping the one that brackets it)."""
        with self._lock:
            if self._spacing is None:
                return
            drop = math.floor(x_before_m / self._spacing + 1e-9) - self._first - 1
            drop = min(drop, self._rows[0].shape[0] - 2)
            if drop > 0:
                self._rows = [row[drop:] for row in self._rows]
                self._first += drop


@dataclass(frozen=True)
class SimulatedBlock:
    """One simulated block, ready to publish.

    Attributes:
        first_sample: Index of its first sample in the whole run (time = index / rate).
        count: Samples to publish (the first ``count`` rows of ``result``).
        result: The library's result of the block's ``simulate`` call.
        applied: Wheels whose new OOR profile took effect at the block's first sample.
        lost: Wheel id -> samples without contact among the published ones.
    """

    first_sample: int
    count: int
    result: SimulationResult
    applied: tuple[str, ...]
    lost: Mapping[str, int]


class BlockSimulator:
    """Runs a dynamics model block after block with ``simulate`` (no ROS; see the module doc).

    Args:
        model: A model from :func:`polywear_ros.physics.dynamics.load_model`.
        speed_mps: V, m/s.
        output_rate_hz: Output rate, Hz.
        dt_s: Largest integration step, s.
        traction_torque_nm: Traction torque per axle, N m.
        revolutions_per_iteration: Revolutions per OOR iteration (0: profiles apply at the next
            block).
    """

    def __init__(
        self,
        model: Any,
        speed_mps: float,
        output_rate_hz: float,
        dt_s: float,
        *,
        traction_torque_nm: float = 0.0,
        revolutions_per_iteration: int = 0,
    ) -> None:
        self.model = model
        self.speed_mps = float(speed_mps)
        self.rate_hz = float(output_rate_hz)
        self.dt_s = float(dt_s)
        self.torque_nm = float(traction_torque_nm)
        self.revolutions = int(revolutions_per_iteration)
        self.sample = 0
        self.state: FloatArray | None = None
        self.active: dict[str, FloatArray] = {}
        self.pending: dict[str, FloatArray] = {}
        self._incoming: dict[str, FloatArray] = {}
        self._due: dict[str, float] = {}
        self._lock = threading.Lock()
        self._angle_index = dict(zip(model.wheel_ids, model.rolling_angle_index, strict=True))

    def offer(self, wheel_id: str, profile: npt.ArrayLike) -> None:
        """A new OOR profile of a wheel (thread-safe); it waits for the wheel's next boundary.

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        values = self.check_profile(wheel_id, profile)
        with self._lock:
            self._incoming[wheel_id] = values

    def restart(self, profiles: Mapping[str, npt.ArrayLike]) -> None:
        """Start a new run from the static equilibrium at sample 0 with these profiles.

        Profiles offered before are dropped (the iteration mode: the run's profiles are given
        here, never applied mid-run).

        Args:
            profiles: Wheel id -> OOR profile (m), checked as :meth:`offer` does.

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        active = {w: self.check_profile(w, p) for w, p in profiles.items()}
        with self._lock:
            self._incoming.clear()
        self.pending.clear()
        self._due.clear()
        self.active = active
        self.state = None
        self.sample = 0

    def check_profile(self, wheel_id: str, profile: npt.ArrayLike) -> FloatArray:
        """A profile of a wheel of the model as a float64 array.

        Raises:
            InputError: Unknown wheel id, fewer than 2 points or NaN/inf.
        """
        if wheel_id not in self._angle_index:
            raise InputError(
                "wheel_id", wheel_id, f"a wheel of the model: {', '.join(self.model.wheel_ids)}"
            )
        values = np.array(profile, dtype=np.float64).reshape(-1)
        if values.size < 2 or not np.all(np.isfinite(values)):
            raise InputError(
                "radius_deviation_m",
                f"{values.size} points, finite: {bool(np.all(np.isfinite(values)))}",
                ">= 2 finite values (m)",
            )
        return values

    def time_s(self, sample: int | None = None) -> float:
        """Simulated time of a sample (default: the next block's first), s."""
        return (self.sample if sample is None else sample) / self.rate_hz

    def distance_m(self, sample: int | None = None) -> float:
        """Contact position of a sample (default: the next block's first), m."""
        return self.speed_mps * self.time_s(sample)

    def angle(self, wheel_id: str) -> float:
        """Rolling angle of a wheel at the next block's first sample, rad."""
        return 0.0 if self.state is None else float(self.state[self._angle_index[wheel_id]])

    def due_angle(self, wheel_id: str) -> float:
        """Rolling angle at which a profile waiting now takes effect, rad."""
        if self.sample == 0 or self.revolutions == 0:
            return self.angle(wheel_id)
        period = _TWO_PI * self.revolutions
        return period * (math.floor(self.angle(wheel_id) / period) + 1)

    def _apply_due(self) -> tuple[str, ...]:
        with self._lock:
            self.pending.update(self._incoming)
            self._incoming.clear()
        applied = []
        for wheel in list(self.pending):
            if (
                self.sample == 0
                or self.revolutions == 0
                or (self.angle(wheel) >= self._due.get(wheel, math.inf))
            ):
                self.active[wheel] = self.pending.pop(wheel)
                self._due.pop(wheel, None)
                applied.append(wheel)
            else:
                self._due.setdefault(wheel, self.due_angle(wheel))
        return tuple(applied)

    def run_block(
        self, samples: int, irregularity: Track | None = None, *, final: bool = False
    ) -> SimulatedBlock:
        """Simulate the next ``samples`` output periods (fewer if an OOR boundary cuts them).

        Args:
            samples: Output periods to simulate, >= 1.
            irregularity: Track covering the block's contact positions, or None (perfect).
            final: The run ends with this block: publish its end sample too.

        Returns:
            The block.

        Raises:
            InputError: The library refused an input.
            ModelError: No static equilibrium, or the integration became non-finite.
        """
        applied = self._apply_due()
        first = self.sample
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", ContactLossWarning)
            result = simulate(
                self.model,
                self.speed_mps,
                self.speed_mps * samples / self.rate_hz,
                irregularity=irregularity,
                oor=dict(self.active) or None,
                traction_torque_nm=self.torque_nm,
                dt_s=self.dt_s,
                output_rate_hz=self.rate_hz,
                start_distance_m=self.distance_m(first),
                initial_state=self.state,
            )
        rows = result.time_s.shape[0]
        if rows != samples + 1:  # the library's output plan must end on the block end
            raise InputError(
                "block_s",
                samples / self.rate_hz,
                f"a whole number of output periods ({rows - 1} simulated, {samples} asked)",
            )
        cut = samples
        for wheel, due in self._due.items():
            phi = result.contact[wheel].rolling_angle_rad
            crossed = np.flatnonzero(phi[1:] >= due)
            if crossed.size:
                cut = min(cut, int(crossed[0]) + 1)
        count = cut + 1 if final and cut == samples else cut
        self.state = np.array(result.state[cut])
        self.sample = first + cut
        lost = {
            wid: int(np.count_nonzero(c.contact_lost[:count])) for wid, c in result.contact.items()
        }
        return SimulatedBlock(
            first_sample=first, count=count, result=result, applied=applied, lost=lost
        )


def _float32_field(values: Any) -> FloatArray:
    """A received float32[] field as float64 (``array.array('f')`` or a list)."""
    if hasattr(values, "typecode") and values.typecode == "f":
        return np.frombuffer(values, dtype=np.float32).astype(np.float64)
    return np.asarray(values, dtype=np.float32).astype(np.float64).reshape(-1)


class VehicleDynamicsNode(PolywearNode):
    """Dynamics blocks on topics (see the module docstring)."""

    def __init__(self) -> None:
        super().__init__(NODE_NAME, VEHICLE_DYNAMICS)
        p = self.params
        self.config_path = resolve_config(p["model_config"])
        self.model = load_model(self.config_path)
        self.simulator = BlockSimulator(
            self.model,
            p["speed_mps"],
            p["output_rate_hz"],
            p["dt_s"],
            traction_torque_nm=p["traction_torque_nm"],
            revolutions_per_iteration=p["revolutions_per_iteration"],
        )
        self.block_samples = max(1, round(p["block_s"] * p["output_rate_hz"]))
        self.total_samples = (
            max(1, round(p["length_m"] / p["speed_mps"] * p["output_rate_hz"]))
            if p["length_m"] > 0.0
            else 0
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
            TrackBuffer() if p["use_irregularity_topic"] and not self.iteration_mode else None
        )
        self.contact_publisher = self.create_publisher(ContactState, CONTACT_TOPIC, SAMPLE_QOS)
        self.axlebox_publisher = self.create_publisher(
            AxleBoxAcceleration, AXLEBOX_TOPIC, SAMPLE_QOS
        )
        if self.track is not None:
            self.create_subscription(TrackIrregularity, TRACK_TOPIC, self._on_track, SAMPLE_QOS)
        self.create_subscription(OorProfile, OOR_TOPIC, self._on_oor, ALERT_QOS)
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
        track = f"the track of {TRACK_TOPIC}" if self.track is not None else "a perfect track"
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
        self.get_logger().info(
            f"model {self.model.name} ({self.config_path}), wheels "
            f"{', '.join(self.model.wheel_ids)}, {p['speed_mps']:g} m/s, {extent} on {track}; "
            f"blocks of {self.block_samples} samples at {p['output_rate_hz']:g} Hz on "
            f"{CONTACT_TOPIC} and {AXLEBOX_TOPIC}, {pace}; OOR from {OOR_TOPIC} every "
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
                    p["speed_mps"],
                    2.0 * p["speed_mps"] / p["output_rate_hz"],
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
            self.track.add(
                float(msg.start_distance_m),
                float(msg.spacing_m),
                [_float32_field(getattr(msg, name)) for name in _CHANNELS],
            )
        except InputError as exc:
            self._reject(
                "track", f"track irregularity block at {msg.start_distance_m:g} m rejected: {exc}"
            )
            return
        extent = self.track.extent()
        self.health.update(
            f"polywear/{NODE_NAME}/track",
            0,
            "track blocks accepted",
            track_to_m=f"{extent[1]:.6g}" if extent else "nan",
        )

    def _on_oor(self, msg: Any) -> None:
        wheel = str(msg.wheel_id)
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
        self.oor_received += 1
        self.health.update(
            f"polywear/{NODE_NAME}/oor", 0, "profiles accepted", profiles_received=self.oor_received
        )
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
        """A rejected input: an ERROR log line and status ``polywear/vehicle_dynamics/<kind>``."""
        self.get_logger().error(text)
        self.health.update(f"polywear/{NODE_NAME}/{kind}", 2, text)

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
            if not self._stop.is_set() and rclpy.ok():
                self.failure = exc

    def _running(self) -> bool:
        return not self._stop.is_set() and rclpy.ok()

    def _wait_for_start(self) -> bool:
        p = self.params
        needed = p["wait_for_subscribers"]
        if needed:
            self.get_logger().info(f"waiting for {needed} subscriber(s) on {CONTACT_TOPIC}")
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
        if not self._running():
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
                    f"wheel on {OOR_TOPIC}"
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
        ends: dict[str, float] = {}  # wheel -> rolling angle at which its revolutions end
        done: set[str] = set()
        lost = False
        unacked = 0
        while self._running() and len(done) < len(wheels):
            if sim.sample >= periods:
                short = ", ".join(w for w in wheels if w not in done)
                raise InputError(
                    "revolutions_per_iteration",
                    n_rev,
                    f"revolutions the run covers (wheel(s) {short} did not reach "
                    "them; the rolling radius is far from nominal)",
                )
            samples = min(self.block_samples, periods - sim.sample)
            started = time.monotonic()
            block = sim.run_block(samples, None, final=sim.sample + samples == periods)
            self._compute_s += time.monotonic() - started
            lost |= any(block.lost.values())
            lo = max(0, lead - block.first_sample)
            rows: dict[str, tuple[int, int]] = {}
            for wheel in wheels:
                if wheel in done or lo >= block.count:
                    continue
                phi = block.result.contact[wheel].rolling_angle_rad[: block.count]
                end = ends.setdefault(wheel, float(phi[lo]) + _TWO_PI * n_rev)
                hit = np.flatnonzero(phi[lo:] >= end)
                rows[wheel] = (lo, lo + int(hit[0]) + 1 if hit.size else block.count)
                if hit.size:
                    done.add(wheel)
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
        for wheel, (lo, hi) in rows.items():
            c = r.contact[wheel]
            msg = ContactState()
            msg.header.stamp = self._stamp(first + lo)
            msg.header.frame_id = p["frame_id"]
            msg.wheel_id = wheel
            msg.sample_rate_hz = p["output_rate_hz"]
            msg.speed_mps = r.speed_mps
            msg.nominal_radius_m = self.nominal_radius_m
            for field, values in (
                ("rolling_angle_rad", c.rolling_angle_rad),
                ("normal_force_n", c.normal_force_n),
                ("creepage_longitudinal", c.creepage_longitudinal),
                ("creepage_lateral", c.creepage_lateral),
                ("spin_1pm", c.spin_1pm),
                ("semi_axis_a_m", c.semi_axis_a_m),
                ("semi_axis_b_m", c.semi_axis_b_m),
                ("kalker_c11", c.c11),
                ("kalker_c22", c.c22),
                ("kalker_c23", c.c23),
            ):
                setattr(msg, field, to_array_d(values[lo:hi]))
            self.contact_publisher.publish(msg)
        lo = min(a for a, _ in rows.values())
        n = max(b for _, b in rows.values())
        acc = AxleBoxAcceleration()
        acc.header.stamp = self._stamp(first + lo)
        acc.header.frame_id = p["frame_id"]
        acc.channels = self.channels
        acc.sample_rate_hz = p["output_rate_hz"]
        acc.samples_per_channel = n - lo
        acc.data = to_array_f(
            np.concatenate(
                [
                    axis[lo:n]
                    for end in self.model.axle_end_ids()
                    for axis in (
                        r.axlebox[end].vertical_mps2,
                        r.axlebox[end].lateral_mps2,
                        r.axlebox[end].longitudinal_mps2,
                    )
                ]
            )
        )
        acc.speed_mps = r.speed_mps
        acc.distance_m = float(r.distance_m[lo])
        self.axlebox_publisher.publish(acc)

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
        values = {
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
                    f"polywear/{NODE_NAME}/{wheel}",
                    1 if count else 0,
                    f"contact lost in {count} of {block.count} samples" if count else "in contact",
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
