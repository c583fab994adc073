# Re-profiling state of one wheel.
uint8 OK=0
uint8 WARN=1
uint8 ERROR=2
uint8 STALE=3
std_msgs/Header header
string wheel_id
uint8 level
string reason
float64 runout_m
float64 runout_limit_m
uint32 dominant_order
float64 dominant_order_level_db
# Mean, lowest and highest speed of the estimate's window, m/s.
float64 speed_mps
float64 speed_min_mps
float64 speed_max_mps
# Running distance left until the limit, m (NaN if unknown).
float64 distance_to_limit_m
string source
# Effective rolling radius of the wheel's axle (distance / angle) and its 1-sigma, m
# (NaN if unknown: no encoder and no wheel-locked rotation found).
float64 effective_radius_m
float64 effective_radius_std_m
# --- appended fields (docs/decisions.md D44/D45); a record without them reads as no interval.
# Interval of the run-out, m, and of the dominant order's level, dB re 1 um, two-sided at
# interval_confidence (NaN: no interval). With the interval alert policy ERROR means the lower
# bound reached the limit, WARN that the upper bound reached the WARN fraction of it.
float64 runout_lower_m
float64 runout_upper_m
float64 dominant_order_level_lower_db
float64 dominant_order_level_upper_db
float64 interval_confidence
# The FRF model's identified values when it was calibrated online ("": the configured model).
string model_id
