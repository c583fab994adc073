# A wheel's out-of-roundness over one turn.
std_msgs/Header header
string wheel_id
# simulated, measured or estimated.
string source
uint32 iteration
float64 distance_m
float64 nominal_radius_m
# Radius deviation at N points uniform over one turn, m; > 0 is a bump. Point k is the centre
# of cell k: theta_k = 2 pi (k + 0.5) / N (docs/conventions.md 5,
# polywear_ros.physics.oor.profile.theta_grid).
float64[] radius_deviation_m
# Orders 1..len, dB re 1 um (seed Eq. 5-3).
float64[] order_level_db
float64 runout_m
uint32 dominant_order
# --- appended fields (docs/decisions.md D44); a record without them reads as no interval.
# Interval of the run-out, m, two-sided at interval_confidence (NaN, or a confidence outside
# (0, 1) such as the default 0: no interval), and of each
# order's level, dB re 1 um (empty: no interval; NaN: order not observable).
float64 runout_lower_m
float64 runout_upper_m
float64[] level_lower_db
float64[] level_upper_db
float64 interval_confidence
