"""Kinematics: every robot's geometry, the odometry update rules and their shared helpers, the legs, and a
car's count logs re-integrated with any geometry (:mod:`~odolab.kinematics.reintegration`).
"""
