# Measured against simulated acceleration of one channel at the same speed.
std_msgs/Header header
string channel
float64 speed_mps
float64 measured_rms_mps2
float64 simulated_rms_mps2
# One-third octave band centres, Hz, and band levels, dB re 1 m/s^2.
float64[] band_center_hz
float64[] measured_band_db
float64[] simulated_band_db
float64 correlation
# Against the reference spread (docs/decisions.md D41); empty with the simulated-topic reference.
# Per band: kind ("third_octave" / "order"), label, the reference's mean and spread (dB),
# z = (measured - mean) / spread, the excess over the spread's upper edge mean + k spread (dB),
# the cross-channel z (a diagnostic), and whether the band is above (z > k).
string reference_source
float64 reference_speed_mps
float64 k_sigma
string[] band_kind
string[] band_label
float64[] reference_spread_db
float64[] band_z
float64[] band_excess_db
float64[] band_z_relative
bool[] band_above
