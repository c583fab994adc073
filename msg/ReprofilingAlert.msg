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
