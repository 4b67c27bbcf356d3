"""Kinematics: every robot's geometry, the odometry update rules and their shared helpers, the legs."""
