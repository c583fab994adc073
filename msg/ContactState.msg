# The nine contact parameters of seed 3.2.2 for one wheel over a block of samples.
std_msgs/Header header
# Wheel id, e.g. 1L (axle number, L/R).
string wheel_id
float64 sample_rate_hz
float64 speed_mps
float64 nominal_radius_m
# Unwrapped rolling angle, rad (docs/conventions.md section 5: phi(0) = 0).
float64[] rolling_angle_rad
float64[] normal_force_n
# Kalker creepages (dimensionless) and spin (1/m).
float64[] creepage_longitudinal
float64[] creepage_lateral
float64[] spin_1pm
# Hertz semi-axes, a along the rolling direction, m.
float64[] semi_axis_a_m
float64[] semi_axis_b_m
float64[] kalker_c11
float64[] kalker_c22
float64[] kalker_c23
