"""Condition monitoring of wheel OOR (pure numpy/scipy, no ROS; DESIGN.md section 6).

- :mod:`.estimate`: OOR from measured axle-box acceleration (rolling angle, angle-domain
  resampling, synchronous averaging, order spectrum, FRF inversion, per-order confidence).
- :mod:`.compare`: measured against simulated acceleration (RMS, one-third octave bands,
  correlation).
- :mod:`.limits`: depot run-out limit and order/speed limits from a limits file.
- :mod:`.alerts`: per-wheel alert state machine (hysteresis, STALE) and the persisted log.
- :mod:`.forecast`: running distance left until the limit from the run-out trend.
"""

from polywear_ros.programs.monitoring.alerts import (
    Alert,
    AlertLevel,
    AlertLog,
    AlertLogWarning,
    AlertStateMachine,
    AlertTracker,
)
from polywear_ros.programs.monitoring.compare import (
    AccelerationComparisonResult,
    compare_acceleration,
    third_octave_bands_hz,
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
from polywear_ros.programs.monitoring.forecast import Forecast, distance_to_limit
from polywear_ros.programs.monitoring.limits import (
    DEFAULT_DEPOT_RUNOUT_M,
    DEFAULT_WARN_FRACTION,
    LimitCheck,
    OrderSpeedLimits,
    RunoutLimits,
    evaluate,
    load_order_speed_limits,
)

__all__ = [
    "DEFAULT_DEPOT_RUNOUT_M",
    "DEFAULT_WARN_FRACTION",
    "AccelerationComparisonResult",
    "Alert",
    "AlertLevel",
    "AlertLog",
    "AlertLogWarning",
    "AlertStateMachine",
    "AlertTracker",
    "Forecast",
    "LimitCheck",
    "OorEstimate",
    "OrderSpeedLimits",
    "RunoutLimits",
    "SynchronousAverage",
    "angle_domain_resample",
    "compare_acceleration",
    "confidence_from_snr",
    "distance_to_limit",
    "estimate_oor",
    "estimate_oor_batch",
    "evaluate",
    "load_order_speed_limits",
    "order_spectrum",
    "profile_from_coefficients",
    "rolling_angle",
    "synchronous_average",
    "third_octave_bands_hz",
]
