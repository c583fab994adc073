"""Programs built on the physics: prediction, monitoring, studies, reports (no ROS)."""
