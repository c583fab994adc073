"""Physics and signal processing: contact, wear, excitation, dynamics, OOR (no ROS)."""
