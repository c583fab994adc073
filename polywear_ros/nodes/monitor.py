"""Node ``monitor``: re-profiling alerts, diagnostics and measured/simulated comparison.

Topic names are relative to the node's namespace (``__ns:=/train1`` places the whole suite
under ``/train1/polywear/...``); the defaults below are those without a namespace. Sensor
inputs (measured blocks, speed, encoders) are subscribed best effort, so SensorDataQoS drivers
and reliable publishers both connect; every endpoint offers the ``qos_overrides.*`` parameters
(docs/decisions.md D30).

Subscribes:

- ``/polywear/axlebox/measured`` (AxleBoxAcceleration): with ``estimate_in_monitor`` every
  monitored channel's OOR is estimated through :class:`~polywear_ros.programs.monitoring.pipeline.
  MonitorPipeline` (speed from the block, else the latest ``/polywear/vehicle/speed``);
  the blocks are also the measured side of the comparison.
- ``/polywear/oor/estimated`` (OorProfile, oor_estimator's measured mode): used for a wheel
  instead of the monitor's own estimate while the wheel's last profile is younger than
  ``oor_topic_timeout_s`` (``stale_timeout_s`` when 0).
- ``/polywear/axlebox/simulated`` (AxleBoxAcceleration, vehicle_dynamics): the simulated side.
- ``/polywear/vehicle/speed`` (TwistStamped, optional).
- ``/polywear/vehicle/joint_states`` (sensor_msgs/JointState, optional): the axle encoders,
  one joint per axle (``encoder_joint_map``), handed to
  :meth:`~polywear_ros.programs.monitoring.pipeline.MonitorPipeline.process_encoder` (stamps on
  the blocks' clock); a message whose names and positions differ in length is an ERROR on
  ``<node>: input``.

Publishes ``/polywear/alerts`` (ReprofilingAlert, reliable + transient local: a late subscriber
gets every wheel's latest alert; one per wheel on every update and every ``alert_period_s``),
``/polywear/comparison`` (AccelerationComparison per channel) and ``/diagnostics`` (status
names ``<node>: <task>`` with the fully qualified node name, hardware_id
``<vehicle_id>/<wheel or channel>``; ``wheel <id>``: OK/WARN/ERROR/STALE with runout_m,
dominant_order, distance_to_limit_m, effective_radius_m, effective_radius_std_m, rotation_source,
distance_source, speed_min_mps, speed_max_mps of the wheel's alert, built by
:func:`~polywear_ros.programs.monitoring.summary.wheel_status_values`;
``input``: ERROR naming the channel or field of a rejected block or channel
(NaN/inf samples, a speed not > 0, a sample-rate change of a channel, a channel
outside an explicit ``channel_map``); the other channels of the block go on;
``channel <channel>``: the sensor faults of every monitored channel in its last block,
OK / WARN (spikes, clipping, dropout: handled) / ERROR (frozen, dead, gain, polarity), the
fault and the action in the message, the details as values; the action is logged with its
reason when a channel's faults change; a frozen or dead channel's wheel is published STALE at
once). Stamps are the data's: an alert or comparison carries the end of the last block that
produced it (a STALE alert, made by the absence of data, the node's clock); under
``use_sim_time`` nothing is published before the first /clock. Parameters that change live
(``LIVE_PARAMETERS``: limits, hysteresis, window length, ...) are applied at once; the rest are
read-only (D31). Every alert goes to ``alert_log`` (JSONL, fsync per line); at
start the last state of every wheel is reloaded and published at once; bad lines are
quarantined with a WARN on ``log``, a path that is not an alert log stops the start (exit 2);
a failed write (full disk) is ERROR on ``log`` with the backlog and the lost lines, retried
every ``alert_period_s`` and on every alert, and never stops the alerts (D42).
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from geometry_msgs.msg import TwistStamped
from polywear_msgs.msg import (
    AccelerationComparison,
    AxleBoxAcceleration,
    OorProfile,
    ReprofilingAlert,
)
from sensor_msgs.msg import JointState

from polywear_ros.core.bounds import MAX_VALUE_CHARS, quote
from polywear_ros.core.errors import ConfigError, InputError, PolywearError
from polywear_ros.core.paths import share_dir
from polywear_ros.io.schemas import MONITOR
from polywear_ros.io.typestore import ENCODER_TOPIC
from polywear_ros.nodes.base import (
    ALERT_QOS,
    LATCHED_INPUT_QOS,
    SAMPLE_QOS,
    SENSOR_QOS,
    PolywearNode,
    run_node,
)
from polywear_ros.nodes.block_loss import BlockLossReporter
from polywear_ros.nodes.latched import LatchedPerKeyPublisher
from polywear_ros.nodes.messages import (
    acceleration_comparison_message,
    axlebox_samples,
    joint_state_positions,
    oor_profile_interval,
    reference_comparison_message,
    reprofiling_alert_message,
    stamp_from_s,
    stamp_s,
)
from polywear_ros.programs.fleet.live import LiveStore
from polywear_ros.programs.monitoring.alerts import Alert, AlertLevel
from polywear_ros.programs.monitoring.compare import AccelerationComparisonResult, ComparisonBuffer
from polywear_ros.programs.monitoring.config import MonitorConfig, resolve_path
from polywear_ros.programs.monitoring.faults import channel_status
from polywear_ros.programs.monitoring.pipeline import MonitorPipeline
from polywear_ros.programs.monitoring.reference import (
    ReferenceCache,
    ReferenceComparator,
    ReferenceComparison,
    track_class_from_params,
)
from polywear_ros.programs.monitoring.summary import wheel_status_values
from polywear_ros.programs.monitoring.trust import untrusted_publishers
from polywear_ros.programs.monitoring.warmup import warm_up_kernels
from polywear_ros.programs.monitoring.window import BlockRejectedError

NODE_NAME = "monitor"
#: Relative to the node's namespace (D32).
MEASURED_TOPIC = "polywear/axlebox/measured"
SIMULATED_TOPIC = "polywear/axlebox/simulated"
ESTIMATED_TOPIC = "polywear/oor/estimated"
SPEED_TOPIC = "polywear/vehicle/speed"
JOINT_STATES_TOPIC = ENCODER_TOPIC.lstrip("/")
ALERTS_TOPIC = "polywear/alerts"
COMPARISON_TOPIC = "polywear/comparison"
#: Limits, hysteresis, the window's length and the forecast: set live through the parameter
#: services (a window length restarts the windows); everything else is read-only (D31).
LIVE_PARAMETERS = frozenset(
    {
        "depot_runout_limit_m",
        "warn_fraction",
        "hysteresis",
        "limits_file",
        "limits_interpolation",
        "window_revolutions",
        "hop_revolutions",
        "forecast_model",
        "forecast_min_points",
        "reprofile_drop_fraction",
        "oor_topic_timeout_s",
        "frame_id",
    }
)


#: Longest /diagnostics and log text of a rejected input, characters (D43: a value is quoted
#: with at most 200 characters; the text names the topic, the field and the bound as well).
_MAX_TEXT_CHARS = 400
#: Most once-only report keys (channel names) remembered.
_MAX_REPORTED = 1024
#: The topics whose publishers the graph check looks at (D50): the monitor's inputs and outputs.
_WATCHED_TOPICS = (
    MEASURED_TOPIC,
    SIMULATED_TOPIC,
    ESTIMATED_TOPIC,
    SPEED_TOPIC,
    JOINT_STATES_TOPIC,
    ALERTS_TOPIC,
    COMPARISON_TOPIC,
)
#: Most unexpected publishers named in the WARN.
_MAX_LISTED = 10


class MonitorNode(PolywearNode):
    """Alerts, diagnostics and comparison (module docstring).

    Args:
        **kwargs: Passed to :class:`rclpy.node.Node` (e.g. ``context``,
            ``parameter_overrides`` in tests).
    """

    LIVE_PARAMETERS = LIVE_PARAMETERS

    def __init__(self, **kwargs: Any) -> None:
        super().__init__(NODE_NAME, MONITOR, **kwargs)
        p = self.params
        self.config = MonitorConfig.from_params(p)
        # the online FRF calibration's fits run in a worker thread: no callback waits for one
        self.pipeline = MonitorPipeline(
            self.config, base_dir=share_dir(), calibration_in_background=True
        )
        warm_up_kernels()  # numba compiles or loads here, not on the first block
        self.comparison = ComparisonBuffer(
            p["comparison_window_s"], p["comparison_speed_tolerance"], p["comparison_f_min_hz"]
        )
        self.reference: ReferenceComparator | None = None
        if p["comparison_reference"] == "track_class":
            from polywear_ros.physics.dynamics import load_model  # noqa: PLC0415 - numba

            try:
                tc = track_class_from_params(p, max_order=self.config.max_order)
            except InputError as exc:
                raise ConfigError(NODE_NAME, exc.input_name, exc.value, exc.expected) from exc
            path = resolve_path(p["model_config"], share_dir())
            # the model is loaded by the reference's worker thread on the first window
            self.reference = ReferenceComparator(
                ReferenceCache(lambda: load_model(path), tc), radius_m=self.config.nominal_radius_m
            )
            self.reference.warm(
                [v / 3.6 for v in p["reference_warm_speeds_kmh"]],
                p["reference_warm_sample_rate_hz"],
            )
        self._reference_error = ""
        self.oor_timeout_s = p["oor_topic_timeout_s"] or p["stale_timeout_s"]
        self.speed_mps = math.nan
        self.external_time: dict[str, float] = {}
        self._reported: set[str] = set()
        #: messages and channels rejected by the input checks (D43)
        self.rejected_input = 0
        self._channel_faults: dict[str, tuple[str, ...]] = {}
        # wheel -> the stamp of the data its last alert came from, s
        self._data_stamp: dict[str, float] = {}
        # every wheel's latest alert stays in the latched history (D50)
        self.alert_pub = LatchedPerKeyPublisher(
            self.create_publisher(ReprofilingAlert, ALERTS_TOPIC, ALERT_QOS)
        )
        #: untrusted OorProfiles ignored because they would lower a level (D50)
        self.untrusted_ignored = 0
        self._unexpected: tuple[str, ...] = ()
        self.comparison_pub = self.create_publisher(
            AccelerationComparison, COMPARISON_TOPIC, SAMPLE_QOS
        )
        self.live_store = self._open_store()
        self._log_ok: bool | None = None
        if self.pipeline.log is not None:
            for text in self.pipeline.log.restore_warnings:  # quarantined lines (D42)
                self.get_logger().warning(text)
            if self.pipeline.log.restore_warnings:
                self.health.update(
                    "log",
                    1,
                    f"{len(self.pipeline.log.restore_warnings)} restore warning(s): "
                    f"{self.pipeline.log.restore_warnings[-1]}",
                )
        restored = self.pipeline.states()
        # a restored alert keeps the time it was raised at
        self._data_stamp.update({w: a.time_s for w, a in restored.items()})
        self.after_clock(self._republish)
        self.block_loss = BlockLossReporter(self)  # gaps in the blocks' time line (D48)
        self._block_topics = {
            t: self.resolve_topic_name(t) for t in (MEASURED_TOPIC, SIMULATED_TOPIC)
        }
        measured = self.create_subscription(
            AxleBoxAcceleration, MEASURED_TOPIC, self._on_measured, SENSOR_QOS
        )
        self.create_subscription(
            AxleBoxAcceleration, SIMULATED_TOPIC, self._on_simulated, SAMPLE_QOS
        )
        estimated = self.create_subscription(
            OorProfile, ESTIMATED_TOPIC, self._on_estimated, LATCHED_INPUT_QOS
        )
        self.create_subscription(TwistStamped, SPEED_TOPIC, self._on_speed, SENSOR_QOS)
        encoder = self.create_subscription(
            JointState, JOINT_STATES_TOPIC, self._on_encoder, SENSOR_QOS
        )
        self.create_timer(p["alert_period_s"], self._republish)
        if p["graph_check_period_s"] > 0:
            self.create_timer(p["graph_check_period_s"], self._check_publishers)
        if self.reference is not None:
            self.create_timer(0.5, self._flush_reference)
        # STALE is published at most 0.25 s after the timeout (the acceptance allows 1 s)
        self.create_timer(min(0.25, p["stale_timeout_s"] / 4.0), self._check_stale)
        self.get_logger().info(
            f"FRF {p['frf_kind']}"
            + (f" ({p['model_config']})" if p["frf_kind"] == "model" else "")
            + f", depot limit {p['depot_runout_limit_m'] * 1e3:g} mm, "
            f"{len(restored)} wheel state(s) restored from "
            f"{p['alert_log'] or '<no alert log>'}; subscribed to {measured.topic_name}, "
            f"{estimated.topic_name}, {self.resolve_topic_name(SIMULATED_TOPIC)}, "
            f"{encoder.topic_name}; publishing {self.alert_pub.topic_name}"
        )

    def apply_live(self, params: dict[str, Any], changed: frozenset[str]) -> None:
        """Limits, hysteresis, forecast and window length from the new parameters (D31).

        Raises:
            ConfigError: A limits file that cannot be read, or a bad combination.
        """
        config = MonitorConfig.from_params(params)
        limits = config.limits(share_dir())  # reads a new limits file; raises before a change
        pipeline = self.pipeline
        pipeline.config = config
        pipeline.limits = limits
        tracker = pipeline.tracker
        tracker.hysteresis = config.hysteresis
        for wheel in tracker.states():
            tracker.machine(wheel).hysteresis = config.hysteresis
        if changed & {"window_revolutions", "hop_revolutions"}:
            # the windows restart with the new length (new windows take it from the config)
            # (the pipeline has no public accessor of its windows; its file is not ours to edit)
            for window in pipeline._windows.values():
                window.window_revolutions = config.window_revolutions
                window.hop_revolutions = config.hop_revolutions
                window.reset("window length changed")
        self.oor_timeout_s = params["oor_topic_timeout_s"] or params["stale_timeout_s"]

    def _open_store(self) -> LiveStore | None:
        """The condition store of ``store_url`` (None when empty), the history seeded (D34)."""
        p = self.params
        if not p["store_url"]:
            return None
        live = LiveStore(
            p["store_url"], p["vehicle_id"], p["odometer_start_km"], f"live:{self.get_name()}"
        )
        seeded = live.seed(self.pipeline)
        self.get_logger().info(
            f"condition store {live.store.url.split('@')[-1]}: vehicle {p['vehicle_id']}, "
            f"{sum(seeded.values())} estimate(s) of {len(seeded)} wheel(s) since their last "
            "re-profiling"
        )
        return live

    def _store_updates(self, updates: Any) -> None:
        if self.live_store is None or not updates:
            return
        try:
            self.live_store.record(updates)
        except PolywearError as exc:  # the store failing must not stop the monitoring
            self._input_error(f"condition store: {exc}", once_key="store")

    def _now(self) -> float:
        return self.get_clock().now().nanoseconds * 1e-9

    # -- inputs ------------------------------------------------------------------------------

    def _on_speed(self, msg: Any) -> None:
        self.speed_mps = float(msg.twist.linear.x)

    def _on_encoder(self, msg: Any) -> None:
        try:
            self.pipeline.process_encoder(*joint_state_positions(msg))
        except InputError as exc:
            self._input_error(
                f"JointState on {self.resolve_topic_name(JOINT_STATES_TOPIC)} rejected: {exc}"
            )

    def _block_speed(self, msg: Any) -> float:
        v = float(msg.speed_mps)
        return v if math.isfinite(v) else self.speed_mps

    def _on_measured(self, msg: Any) -> None:
        self.block_loss.observe(self._block_topics[MEASURED_TOPIC], msg)
        try:
            data = axlebox_samples(msg)
        except InputError as exc:
            self._input_error(f"measured block rejected: {exc}")
            return
        speed = self._block_speed(msg)
        fs = float(msg.sample_rate_hz)
        # the stamp of the outputs this block produces: the end of the block, s
        end_s = stamp_s(msg) + (data.shape[1] / fs if fs > 0 else 0.0)
        if self.reference is not None:
            # the reference simulates wheels: only channels of configured wheels reach its
            # per-channel state (D43), so made-up names cannot grow it
            rows = self.pipeline.monitored_rows(list(msg.channels))
            names = [str(msg.channels[i]) for i in rows]
            refs = (
                self.reference.add(names, data[rows], fs, speed, end_time_s=end_s) if rows else []
            )
            for ref in refs:
                self._publish_reference_comparison(ref)
            if self.reference.error and self.reference.error != self._reference_error:
                self._reference_error = self.reference.error
                self.get_logger().error(f"comparison reference: {self.reference.error}")
        else:
            for res in self.comparison.add("measured", list(msg.channels), data, fs, speed):
                self._publish_comparison(res, end_s)
        if not self.params["estimate_in_monitor"]:
            return
        # the node's clock for the STALE bookkeeping; before the first /clock (sim time) the
        # block's own end
        now = self._now() if self.clock_ready() else end_s
        try:
            result = self.pipeline.process_block(
                list(msg.channels),
                data,
                float(msg.sample_rate_hz),
                stamp_s(msg),
                speed,
                float(msg.distance_m),
                now_s=now,
            )
        except BlockRejectedError as exc:
            self._input_error(f"measured block of {', '.join(msg.channels)} rejected: {exc}")
            return
        for channel, reason in result.rejected:
            self._input_error(f"channel {channel} rejected: {reason}")
        rejected = {c for c, _ in result.rejected}
        self._channel_health(
            [c for c in msg.channels if c not in result.ignored and c not in rejected], result
        )
        for alert in result.stale:
            self.get_logger().warning(f"wheel {alert.wheel_id}: STALE ({alert.reason})")
            self._publish(alert)
        for channel, reason in result.splits:
            if reason.startswith("sample rate changed"):
                # one rate per channel is expected: a change is an input fault, not a gap
                self._input_error(f"channel {channel}: {reason} (window restarted)")
            else:
                self.get_logger().info(f"channel {channel}: window restarted ({reason})")
        if self.pipeline.channel_map.entries:
            # an explicit channel_map: a channel outside it is data nobody monitors
            for channel in result.ignored:
                self._input_error(
                    f"channel {channel} is not in channel_map (not monitored)", once_key=channel
                )
        self._store_updates(result.updates)
        for upd in result.updates:
            t_ext = self.external_time.get(upd.wheel_id)
            if t_ext is not None and now - t_ext < self.oor_timeout_s:
                continue  # the oor_estimator's profile decides for this wheel
            self._data_stamp[upd.wheel_id] = end_s
            self._publish(upd.alert)

    def _oor_untrusted(self) -> list[str]:
        """The publishers on ``oor/estimated`` not on ``trusted_oor_publishers`` (D50).

        rclpy gives a message no publisher identity, so a profile counts as trusted only when
        every publisher on the topic is on the allow-list (and at least one is known).
        """
        topic = self.resolve_topic_name(ESTIMATED_TOPIC)
        pubs = [(i.node_name, i.node_namespace) for i in self.get_publishers_info_by_topic(topic)]
        if not pubs:
            return ["<no publisher in the graph>"]
        return untrusted_publishers(
            pubs, self.params["trusted_oor_publishers"], self.get_namespace()
        )

    def _check_publishers(self) -> None:
        """WARN on ``publishers`` for any node on the monitor's topics not expected (D50)."""
        allowed = [
            *self.params["expected_publishers"],
            *self.params["trusted_oor_publishers"],
            self.get_fully_qualified_name(),
        ]
        found: list[str] = []
        for topic in _WATCHED_TOPICS:
            name = self.resolve_topic_name(topic)
            pubs = [
                (i.node_name, i.node_namespace) for i in self.get_publishers_info_by_topic(name)
            ]
            found += [
                f"{n} on {name}" for n in untrusted_publishers(pubs, allowed, self.get_namespace())
            ]
        unexpected = tuple(found[:_MAX_LISTED])
        if unexpected != self._unexpected and unexpected:
            self.get_logger().warning(f"unexpected publisher(s): {', '.join(unexpected)}")
        self._unexpected = unexpected
        self.health.update(
            "publishers",
            1 if unexpected else 0,
            f"unexpected publisher(s): {', '.join(unexpected)}"
            if unexpected
            else "only expected publishers on the monitor's topics",
            unexpected=len(found),
        )

    def _on_estimated(self, msg: Any) -> None:
        wheel = str(msg.wheel_id)
        now = self._now() if self.clock_ready() else stamp_s(msg)
        untrusted = self._oor_untrusted()
        try:
            if untrusted:
                decision = self.pipeline.oor_trust_decision(
                    wheel,
                    float(msg.runout_m),
                    np.asarray(msg.order_level_db, dtype=np.float64),
                    int(msg.dominant_order),
                    self.speed_mps,
                )
                if not decision.accepted:
                    self.untrusted_ignored += 1
                    text = f"{decision.reason} (publishers not trusted: {', '.join(untrusted)})"
                    self.get_logger().warning(text, throttle_duration_sec=5.0)
                    self.health.update(
                        "oor trust", 1, text[:_MAX_TEXT_CHARS], ignored=self.untrusted_ignored
                    )
                    return
            upd = self.pipeline.process_oor(
                wheel,
                float(msg.runout_m),
                np.asarray(msg.order_level_db, dtype=np.float64),
                int(msg.dominant_order),
                now,
                self.speed_mps,
                float(msg.distance_m),
                str(msg.source) or "measured",
                trusted=not untrusted,
                interval=oor_profile_interval(msg),
            )
        except InputError as exc:
            self._input_error(f"OorProfile of {quote(wheel[:MAX_VALUE_CHARS])} rejected: {exc}")
            return
        wheel = upd.alert.wheel_id  # a configured wheel (ChannelMap.check_wheel)
        if not untrusted:  # an untrusted profile does not replace the monitor's own estimate
            self.external_time[wheel] = now
        self._data_stamp[wheel] = stamp_s(msg)
        self._publish(upd.alert)

    def _on_simulated(self, msg: Any) -> None:
        self.block_loss.observe(self._block_topics[SIMULATED_TOPIC], msg)
        if self.reference is not None:
            return  # the monitor's own track-class reference is used
        try:
            data = axlebox_samples(msg)
        except InputError as exc:
            self._input_error(f"simulated block rejected: {exc}")
            return
        fs = float(msg.sample_rate_hz)
        end_s = stamp_s(msg) + (data.shape[1] / fs if fs > 0 else 0.0)
        for res in self.comparison.add(
            "simulated", list(msg.channels), data, fs, self._block_speed(msg)
        ):
            self._publish_comparison(res, end_s)

    def _channel_health(self, channels: list[str], result: Any) -> None:
        """``channel <channel>`` per checked channel; log the actions on a change."""
        for channel in channels:
            level, message, values = channel_status(channel, result.faults)
            self.health.update(f"channel {channel}", level, message, part=channel, **values)
            own = [f for f in result.faults if f.channel == channel]
            kinds = tuple(f.kind for f in own)
            if kinds != self._channel_faults.get(channel, ()):
                self._channel_faults[channel] = kinds
                for f in own:
                    log = self.get_logger().error if f.level >= 2 else self.get_logger().warning
                    log(f"channel {channel}: {f.kind} ({f.detail}): {f.action}")
                if not own:
                    self.get_logger().info(f"channel {channel}: no sensor fault any more")

    def _input_error(self, text: str, once_key: str | None = None) -> None:
        """ERROR on ``input`` (logged once per ``once_key`` when given), counted (D43).

        The text is cut to a few hundred characters (a message's fields can be megabytes), and
        at most ``_MAX_REPORTED`` keys are remembered (a rogue publisher's channel names must
        not grow the node's memory).
        """
        if len(text) > _MAX_TEXT_CHARS:
            text = f"{text[:_MAX_TEXT_CHARS]}... ({len(text)} characters)"
        self.rejected_input += 1
        if once_key is None or once_key not in self._reported:
            self.get_logger().error(text)
            if once_key is not None and len(self._reported) < _MAX_REPORTED:
                self._reported.add(once_key)
        self.health.update("input", 2, text, rejected=self.rejected_input)

    # -- outputs -----------------------------------------------------------------------------

    def _log_health(self) -> None:
        """``log``: ERROR while alert-log writes fail (the alerts go on being published, D42)."""
        log = self.pipeline.log
        if log is None:
            return
        status = log.status
        if status.ok and self._log_ok is None:
            return  # no write error yet (a restore WARN stays: the quarantine needs a look)
        if status.ok != self._log_ok and status.ok:
            self.get_logger().info(status.message)
        elif status.ok != self._log_ok:
            self.get_logger().error(status.message)
        self._log_ok = status.ok
        self.health.update(
            "log",
            0 if status.ok else 2,
            status.message,
            backlog_lines=status.backlog_lines,
            lost_lines=status.lost_lines,
            write_errors=status.write_errors,
        )

    def _publish(self, alert: Alert) -> None:
        """Publish an alert stamped with its data (a STALE one with the node's clock)."""
        data_stamp = self._data_stamp.get(alert.wheel_id)
        if alert.level == AlertLevel.STALE or data_stamp is None:
            stamp = self.get_clock().now().to_msg()
        else:
            stamp = stamp_from_s(data_stamp)
        self.alert_pub.publish(
            alert.wheel_id,
            reprofiling_alert_message(alert, stamp=stamp, frame_id=self.params["frame_id"]),
        )
        self.health.update(
            f"wheel {alert.wheel_id}",
            int(alert.level),
            f"{AlertLevel(alert.level).name}: {alert.reason}",
            part=alert.wheel_id,
            **wheel_status_values(alert),
        )
        self._log_health()

    def _publish_comparison(self, res: AccelerationComparisonResult, stamp_end_s: float) -> None:
        self.comparison_pub.publish(
            acceleration_comparison_message(res, stamp=stamp_from_s(stamp_end_s))
        )

    def _flush_reference(self) -> None:
        assert self.reference is not None
        while self.reference.ready:
            self.get_logger().info(f"comparison {self.reference.ready.pop(0)}")
        for ref in self.reference.flush():
            self._publish_reference_comparison(ref)
        if self.reference.error and self.reference.error != self._reference_error:
            self._reference_error = self.reference.error
            self.get_logger().error(f"comparison reference: {self.reference.error}")

    def _publish_reference_comparison(self, res: ReferenceComparison) -> None:
        self.comparison_pub.publish(
            reference_comparison_message(
                res,
                stamp=(
                    stamp_from_s(res.end_time_s)
                    if math.isfinite(res.end_time_s)
                    else self.get_clock().now().to_msg()
                ),
            )
        )

    def _republish(self) -> None:
        if self.pipeline.log is not None:
            self.pipeline.log.retry()  # a full disk: the backlog is written when space returns
        if not self.clock_ready():
            return
        for alert in self.pipeline.states().values():
            self._publish(alert)

    def _check_stale(self) -> None:
        if not self.clock_ready():
            return
        for alert in self.pipeline.check_stale(self._now()):
            self.get_logger().warning(f"wheel {alert.wheel_id}: STALE ({alert.reason})")
            self._publish(alert)

    def on_shutdown(self) -> None:
        """Close the alert log; wait for a reference bin still simulating (no new ones)."""
        if self.reference is not None:
            self.reference.close(timeout_s=10.0)
        self.pipeline.close()
        if self.live_store is not None:
            self.live_store.close()


def _factory() -> MonitorNode:
    try:
        return MonitorNode()
    except InputError as exc:
        if isinstance(exc, ConfigError):
            raise
        raise ConfigError("<ros parameters>", exc.input_name, exc.value, exc.expected) from exc


def main(argv: list[str] | None = None) -> int:
    """Entry point of ``ros2 run polywear_ros monitor``."""
    return run_node(_factory, NODE_NAME, MONITOR, argv)


if __name__ == "__main__":
    raise SystemExit(main())
