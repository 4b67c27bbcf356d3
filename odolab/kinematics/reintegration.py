"""A car's logged rear-wheel counts dead-reckoned again, with any geometry (paper ``001``).

The car's odometry is differential-drive odometry on the rear axle (tread b, rear wheel
diameters); the calibration methods and the track's evaluation re-integrate the same count
logs with each method's geometry.
"""
from __future__ import annotations

import numpy as np

from odolab.kinematics import odometry
from odolab.kinematics.geometry import scale_factor


def rear_scale_factors(geometry, increments_per_rev):
    """Eq. (14) for the rear wheels (right, left): m per increment."""
    return scale_factor([geometry.right_wheel_diameter, geometry.left_wheel_diameter], increments_per_rev)


def odometry_path(counts, start, geometry, increments_per_rev, method="midpoint"):
    """Poses (m, 3) of one run dead-reckoned with ``geometry`` from its count log (m, 2)."""
    delta = np.diff(np.asarray(counts), axis=0) * rear_scale_factors(geometry, increments_per_rev)
    return odometry.integrate(delta[:, 0], delta[:, 1], geometry.tread, method, start=tuple(start))


def reintegrate(counts, starts, geometry, increments_per_rev, method="midpoint"):
    """Final poses (n, 3) of runs re-integrated with ``geometry`` from their logged counts.

    ``counts`` is a list of (m_i, 2) count logs, ``starts`` their start poses (n, 3).
    All runs are integrated at once.
    """
    return final_poses(count_steps(counts), starts, geometry, increments_per_rev, method)


def final_poses(steps, starts, geometry, increments_per_rev, method="midpoint"):
    """Final poses (n, 3) of runs from their per-cycle count increments ``steps`` (:func:`count_steps`)."""
    delta = steps * rear_scale_factors(geometry, increments_per_rev)
    return odometry.final_pose(delta[..., 0], delta[..., 1], geometry.tread, method, np.asarray(starts, float))


def count_steps(counts):
    """Per-cycle count increments (n, m − 1, 2) of count logs (m_i, 2), a shorter run padded with zeros."""
    longest = max(len(c) for c in counts)
    steps = np.zeros((len(counts), longest - 1, 2))
    for i, c in enumerate(counts):
        steps[i, :len(c) - 1] = np.diff(np.asarray(c, dtype=float), axis=0)
    return steps
