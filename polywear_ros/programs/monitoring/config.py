"""Settings of the monitoring pipeline: :class:`MonitorConfig`, defaults from the MONITOR schema.

The ``monitor`` node's parameter schema (:data:`polywear_ros.io.schemas.MONITOR`) is the one
source of the defaults: every field of :class:`MonitorConfig` except ``source`` is a parameter
of the same name and takes its default (a list default as a tuple), and the constraints between
them are checked when it is made (:data:`polywear_ros.io.schemas.CROSS_CHECKS`, as a node's start
does). The schema's other entries,
:data:`NODE_ONLY_PARAMETERS`, set up the node around the pipeline (publishing, the external
OOR topic) and have no field.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from polywear_ros.core.errors import ConfigError, InputError
from polywear_ros.io.config import check_cross_parameters
from polywear_ros.io.schemas import MONITOR
from polywear_ros.programs.monitoring.limits import RunoutLimits, load_order_speed_limits

__all__ = ["NODE_ONLY_PARAMETERS", "MonitorConfig", "resolve_path"]

NODE_ONLY_PARAMETERS = (
    "estimate_in_monitor",
    "alert_period_s",
    "oor_topic_timeout_s",
    "frame_id",
    "vehicle_id",
    # the condition store (docs/decisions.md D34): the node's LiveStore
    "store_url",
    "odometer_start_km",
    # the comparison's reference (docs/decisions.md D41): read by the node
    "comparison_reference",
    "reference_track_spectrum",
    "reference_roughness_offset_db",
    "reference_roughness_range_db",
    "reference_parameter_spread",
    "reference_healthy_runout_m",
    "reference_seeds",
    "reference_duration_s",
    "reference_noise_rms_mps2",
    "reference_k_sigma",
    "reference_speed_bin_width",
    "reference_warm_speeds_kmh",
    "reference_warm_sample_rate_hz",
    # who may publish on the suite's topics (docs/decisions.md D50): the node's graph checks
    "trusted_oor_publishers",
    "expected_publishers",
    "graph_check_period_s",
)
"""MONITOR parameters read by the node only (no :class:`MonitorConfig` field)."""

# parameter name -> default; lists as tuples (the config is frozen and hashable)
_DEFAULTS: dict[str, Any] = {
    p.name: tuple(p.default) if isinstance(p.default, list) else p.default
    for p in MONITOR
    if p.name not in NODE_ONLY_PARAMETERS
}


@dataclass(frozen=True)
class MonitorConfig:
    """The pipeline's settings (the node's parameters, :data:`polywear_ros.io.schemas.MONITOR`).

    Every attribute but ``source`` is the parameter of the same name, with that parameter's
    default (module docstring; config/monitor.yaml describes each). ``source`` is the source
    text of the alerts the pipeline's own estimates raise (the oor_estimator's and the
    monitor's differ).
    """

    channel_map: tuple[str, ...] = _DEFAULTS["channel_map"]
    nominal_radius_m: float = _DEFAULTS["nominal_radius_m"]
    window_revolutions: int = _DEFAULTS["window_revolutions"]
    hop_revolutions: int = _DEFAULTS["hop_revolutions"]
    gap_tolerance: float = _DEFAULTS["gap_tolerance"]
    max_order: int = _DEFAULTS["max_order"]
    samples_per_revolution: int = _DEFAULTS["samples_per_revolution"]
    min_snr_db: float = _DEFAULTS["min_snr_db"]
    rotation_source: str = _DEFAULTS["rotation_source"]
    rotation_prior_tolerance: float = _DEFAULTS["rotation_prior_tolerance"]
    speed_signal_tolerance: float = _DEFAULTS["speed_signal_tolerance"]
    speed_steady_change: float = _DEFAULTS["speed_steady_change"]
    response_group_delay_s: float = _DEFAULTS["response_group_delay_s"]
    rotation_full_search_every: int = _DEFAULTS["rotation_full_search_every"]
    rotation_min_lock_db: float = _DEFAULTS["rotation_min_lock_db"]
    sleeper_spacing_m: float = _DEFAULTS["sleeper_spacing_m"]
    encoder_joint_map: tuple[str, ...] = _DEFAULTS["encoder_joint_map"]
    encoder_max_gap_s: float = _DEFAULTS["encoder_max_gap_s"]
    frf_kind: str = _DEFAULTS["frf_kind"]
    model_config: str = _DEFAULTS["model_config"]
    frf_excitation: str = _DEFAULTS["frf_excitation"]
    model_wheels: tuple[str, ...] = _DEFAULTS["model_wheels"]
    frf_speed_bin_mps: float = _DEFAULTS["frf_speed_bin_mps"]
    frf_df_hz: float = _DEFAULTS["frf_df_hz"]
    frf_f0_hz: float = _DEFAULTS["frf_f0_hz"]
    frf_zeta: float = _DEFAULTS["frf_zeta"]
    depot_runout_limit_m: float = _DEFAULTS["depot_runout_limit_m"]
    warn_fraction: float = _DEFAULTS["warn_fraction"]
    hysteresis: float = _DEFAULTS["hysteresis"]
    limits_file: str = _DEFAULTS["limits_file"]
    limits_interpolation: str = _DEFAULTS["limits_interpolation"]
    online_calibration: bool = _DEFAULTS["online_calibration"]
    online_calibration_first_s: float = _DEFAULTS["online_calibration_first_s"]
    online_calibration_interval_s: float = _DEFAULTS["online_calibration_interval_s"]
    intervals: bool = _DEFAULTS["intervals"]
    interval_confidence: float = _DEFAULTS["interval_confidence"]
    interval_samples: int = _DEFAULTS["interval_samples"]
    interval_prior_range: float = _DEFAULTS["interval_prior_range"]
    alert_policy: str = _DEFAULTS["alert_policy"]
    fault_detection: bool = _DEFAULTS["fault_detection"]
    sensor_range_mps2: float = _DEFAULTS["sensor_range_mps2"]
    stale_timeout_s: float = _DEFAULTS["stale_timeout_s"]
    alert_log: str = _DEFAULTS["alert_log"]
    log_changes_only: bool = _DEFAULTS["log_changes_only"]
    alert_log_max_bytes: int = _DEFAULTS["alert_log_max_bytes"]
    alert_log_max_age_s: float = _DEFAULTS["alert_log_max_age_s"]
    alert_log_keep: int = _DEFAULTS["alert_log_keep"]
    alert_log_backlog_lines: int = _DEFAULTS["alert_log_backlog_lines"]
    history_max_points: int = _DEFAULTS["history_max_points"]
    forecast_model: str = _DEFAULTS["forecast_model"]
    forecast_min_points: int = _DEFAULTS["forecast_min_points"]
    forecast_window_m: float = _DEFAULTS["forecast_window_m"]
    reprofile_drop_fraction: float = _DEFAULTS["reprofile_drop_fraction"]
    comparison_window_s: float = _DEFAULTS["comparison_window_s"]
    comparison_speed_tolerance: float = _DEFAULTS["comparison_speed_tolerance"]
    comparison_f_min_hz: float = _DEFAULTS["comparison_f_min_hz"]
    source: str = "estimated"

    def __post_init__(self) -> None:
        """The constraints between the settings, as at a node's start (docs/decisions.md D49).

        Raises:
            ConfigError: A violated constraint of :data:`polywear_ros.io.schemas.CROSS_CHECKS`
                (e.g. ``max_order`` above ``samples_per_revolution / 4``, an odd
                ``samples_per_revolution``, a hop longer than the window).
        """
        fields = {name: getattr(self, name) for name in self.__dataclass_fields__}
        check_cross_parameters(fields, "<monitor parameters>")

    @classmethod
    def from_params(cls, params: Mapping[str, Any]) -> MonitorConfig:
        """Build from validated parameters (unknown names ignored, missing ones default).

        Args:
            params: Parameter name -> value (e.g. ``PolywearNode.params``).

        Returns:
            The config.
        """
        names = set(cls.__dataclass_fields__)
        values: dict[str, Any] = {}
        for k, v in params.items():
            if k in names:
                values[k] = tuple(v) if isinstance(v, list) else v
        return cls(**values)

    def limits(self, base_dir: str | Path | None = None) -> RunoutLimits:
        """The limits: depot run-out, WARN fraction and the order/speed limits file if set.

        Args:
            base_dir: Folder a relative ``limits_file`` is resolved against (else the working
                directory).

        Returns:
            :class:`~polywear_ros.programs.monitoring.limits.RunoutLimits`.

        Raises:
            ConfigError: A bad limits file or limit values.
        """
        table = None
        if self.limits_file:
            path = resolve_path(self.limits_file, base_dir)
            table = load_order_speed_limits(
                path, "nearest" if self.limits_interpolation == "nearest" else "linear"
            )
        try:
            return RunoutLimits(self.depot_runout_limit_m, self.warn_fraction, table)
        except InputError as exc:
            raise ConfigError(
                "<monitor parameters>", exc.input_name, exc.value, exc.expected
            ) from exc


def resolve_path(path: str | Path, base_dir: str | Path | None = None) -> Path:
    """A configured path: absolute, or relative to the working directory, else to ``base_dir``.

    Args:
        path: The configured path.
        base_dir: Second folder to look in (e.g. the package share folder).

    Returns:
        The first existing candidate, else the path as given.
    """
    p = Path(path).expanduser()
    if p.is_absolute() or p.exists() or base_dir is None:
        return p
    q = Path(base_dir) / p
    return q if q.exists() else p
