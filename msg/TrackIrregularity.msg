# A block of rail irregularity samples along the track (docs/conventions.md 3: z > 0 lifts the rail
# top, y > 0 moves the rail to the left).
std_msgs/Header header
# Track position of the first sample, m.
float64 start_distance_m
# Distance between samples, m.
float64 spacing_m
float32[] vertical_left_m
float32[] vertical_right_m
float32[] lateral_left_m
float32[] lateral_right_m
