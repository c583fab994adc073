"""Condition monitoring of wheel OOR (pure numpy/scipy, no ROS; docs/architecture.md section 4.9).

- :mod:`.estimate`: OOR from measured axle-box acceleration (rolling angle, angle-domain
  resampling, synchronous averaging, order spectrum, FRF inversion, per-order confidence).
- :mod:`.compare`: measured against simulated acceleration (RMS, one-third octave bands,
  correlation).
- :mod:`.limits`: depot run-out limit and order/speed limits from a limits file.
- :mod:`.alerts`: per-wheel alert state machine (hysteresis, STALE) and the persisted log.
- :mod:`.forecast`: running distance left until the limit from the run-out trend.
- :mod:`.config`: the pipeline's settings, defaults from the ``monitor`` parameter schema.
- :mod:`.channels`: channel -> wheel and rolling radius; wheel ids.
- :mod:`.frf`: FRF providers (the dynamics model's, an analytic test oscillator).
- :mod:`.window`: sliding window of whole blocks of one wheel's channel.
- :mod:`.pipeline`: the per-wheel chain (window, estimate, limits, alert, forecast) of the
  ``monitor`` node and ``polywear analyze``.

The names below are imported on first use (PEP 562): importing one submodule, such as
:mod:`.alerts` in a node, does not import the others (scipy.signal, the dynamics models).
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

#: Public name -> the submodule that defines it.
_SOURCES = {
    "DEFAULT_DEPOT_RUNOUT_M": "limits",
    "DEFAULT_WARN_FRACTION": "limits",
    "NODE_ONLY_PARAMETERS": "config",
    "AccelerationComparisonResult": "compare",
    "Alert": "alerts",
    "AlertLevel": "alerts",
    "AlertLog": "alerts",
    "AlertLogWarning": "alerts",
    "AlertStateMachine": "alerts",
    "AlertTracker": "alerts",
    "AnalyticSdofFrf": "frf",
    "BlockRejectedError": "window",
    "BlockResult": "pipeline",
    "ChannelMap": "channels",
    "ChannelSpec": "channels",
    "ComparisonBuffer": "compare",
    "ExternalOor": "pipeline",
    "Forecast": "forecast",
    "FrfProvider": "frf",
    "LimitCheck": "limits",
    "ModelFrf": "frf",
    "MonitorConfig": "config",
    "MonitorPipeline": "pipeline",
    "OorEstimate": "estimate",
    "OrderSpeedLimits": "limits",
    "RunoutLimits": "limits",
    "SynchronousAverage": "estimate",
    "WheelUpdate": "pipeline",
    "WheelWindow": "window",
    "angle_domain_resample": "estimate",
    "axle_partner": "channels",
    "build_frf_provider": "frf",
    "compare_acceleration": "compare",
    "confidence_from_snr": "estimate",
    "default_wheel_of_channel": "channels",
    "diagnostic_name": "channels",
    "distance_to_limit": "forecast",
    "estimate_oor": "estimate",
    "estimate_oor_batch": "estimate",
    "evaluate": "limits",
    "load_order_speed_limits": "limits",
    "order_spectrum": "estimate",
    "parse_wheel_id": "channels",
    "profile_from_coefficients": "estimate",
    "resolve_path": "config",
    "rolling_angle": "estimate",
    "synchronous_average": "estimate",
    "third_octave_bands_hz": "compare",
}

__all__ = [
    "DEFAULT_DEPOT_RUNOUT_M",
    "DEFAULT_WARN_FRACTION",
    "NODE_ONLY_PARAMETERS",
    "AccelerationComparisonResult",
    "Alert",
    "AlertLevel",
    "AlertLog",
    "AlertLogWarning",
    "AlertStateMachine",
    "AlertTracker",
    "AnalyticSdofFrf",
    "BlockRejectedError",
    "BlockResult",
    "ChannelMap",
    "ChannelSpec",
    "ComparisonBuffer",
    "ExternalOor",
    "Forecast",
    "FrfProvider",
    "LimitCheck",
    "ModelFrf",
    "MonitorConfig",
    "MonitorPipeline",
    "OorEstimate",
    "OrderSpeedLimits",
    "RunoutLimits",
    "SynchronousAverage",
    "WheelUpdate",
    "WheelWindow",
    "angle_domain_resample",
    "axle_partner",
    "build_frf_provider",
    "compare_acceleration",
    "confidence_from_snr",
    "default_wheel_of_channel",
    "diagnostic_name",
    "distance_to_limit",
    "estimate_oor",
    "estimate_oor_batch",
    "evaluate",
    "load_order_speed_limits",
    "order_spectrum",
    "parse_wheel_id",
    "profile_from_coefficients",
    "resolve_path",
    "rolling_angle",
    "synchronous_average",
    "third_octave_bands_hz",
]


def __getattr__(name: str) -> Any:
    if name not in _SOURCES:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{_SOURCES[name]}"), name)
    globals()[name] = value  # the next access is a plain attribute
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_SOURCES))


if TYPE_CHECKING:  # the static view of the same names
    from polywear_ros.programs.monitoring.alerts import (
        Alert,
        AlertLevel,
        AlertLog,
        AlertLogWarning,
        AlertStateMachine,
        AlertTracker,
    )
    from polywear_ros.programs.monitoring.channels import (
        ChannelMap,
        ChannelSpec,
        axle_partner,
        default_wheel_of_channel,
        diagnostic_name,
        parse_wheel_id,
    )
    from polywear_ros.programs.monitoring.compare import (
        AccelerationComparisonResult,
        ComparisonBuffer,
        compare_acceleration,
        third_octave_bands_hz,
    )
    from polywear_ros.programs.monitoring.config import (
        NODE_ONLY_PARAMETERS,
        MonitorConfig,
        resolve_path,
    )
    from polywear_ros.programs.monitoring.estimate import (
        OorEstimate,
        SynchronousAverage,
        angle_domain_resample,
        confidence_from_snr,
        estimate_oor,
        estimate_oor_batch,
        order_spectrum,
        profile_from_coefficients,
        rolling_angle,
        synchronous_average,
    )
    from polywear_ros.programs.monitoring.forecast import (
        Forecast,
        distance_to_limit,
    )
    from polywear_ros.programs.monitoring.frf import (
        AnalyticSdofFrf,
        FrfProvider,
        ModelFrf,
        build_frf_provider,
    )
    from polywear_ros.programs.monitoring.limits import (
        DEFAULT_DEPOT_RUNOUT_M,
        DEFAULT_WARN_FRACTION,
        LimitCheck,
        OrderSpeedLimits,
        RunoutLimits,
        evaluate,
        load_order_speed_limits,
    )
    from polywear_ros.programs.monitoring.pipeline import (
        BlockResult,
        ExternalOor,
        MonitorPipeline,
        WheelUpdate,
    )
    from polywear_ros.programs.monitoring.window import (
        BlockRejectedError,
        WheelWindow,
    )
