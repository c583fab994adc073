"""Foundation layer: errors, input validation, package paths (no numpy-heavy or ROS imports)."""
