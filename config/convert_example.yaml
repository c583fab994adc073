# Example config of `polywear bag convert` / polywear_ros.io.convert.convert_csv for
# data/axlebox_measured_example.csv (schema: docstring of polywear_ros/io/convert.py).
# Axle-box accelerations recorded in g, speed in km/h, 2000 Hz, 0.1 s blocks; a pulse counter
# on axle 1 and a pulse-frequency tacho on axle 2 (90 pulses per revolution each).
channels:
  a1l_z_g: {name: axle1_left_z, scale: 9.80665}    # g -> m/s^2
  a1r_z_g: {name: axle1_right_z, scale: 9.80665}
  a2l_z_g: {name: axle2_left_z, scale: 9.80665}
  a2r_z_g: {name: axle2_right_z, scale: 9.80665}
time_column: time_s                  # s, relative to start_time_s
speed_column: speed_kmh
speed_scale: 0.2777777777777778      # km/h -> m/s
block_s: 0.1                         # or block_samples: 200 (not both)
sample_rate_hz: 2000.0               # optional; checked against the time column
rate_tolerance: 0.01                 # max relative deviation of a time step from the median
start_time_s: 1700000000.0           # stamps = start_time_s + time_s (s since the epoch)
start_distance_m: 0.0
keep_partial_block: true
delimiter: ","
frame_id: axlebox
topic: /polywear/axlebox/measured
speed_topic: /polywear/vehicle/speed
# Axle encoders -> sensor_msgs/JointState on encoder_topic, one joint per entry (optional).
# The key is the joint name: axle<N> is axle N for the monitor's default encoder_joint_map.
# Per joint exactly one of angle_column (unit rad or pulses: an unwrapped angle or a pulse
# count) and rate_column (unit rad/s, rev/s or hz: a tacho's rotation rate or pulse frequency,
# integrated to the angle with the cumulative trapezoid from the first row); units pulses and
# hz need pulses_per_revolution (60-120 are usual for pulse wheels).
encoders:
  axle1: {angle_column: enc1_pulses, unit: pulses, pulses_per_revolution: 90}
  axle2: {rate_column: tacho2_hz, unit: hz, pulses_per_revolution: 90}
encoder_rate_hz: 100.0               # JointState rate, Hz (every 20th row here; <= the sample rate)
encoder_topic: /polywear/vehicle/joint_states
encoder_frame_id: axles
