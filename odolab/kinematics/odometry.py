"""Dead reckoning of a two-wheeled robot from wheel displacements.

Everything here sees only what the robot's computer sees: encoder increments
and the *nominal* kinematic parameters (scale factor in m per increment, wheel
base B in m).  The equation numbers are those of the TwinCAT paper
(``003_b2c613f3fa987374.txt``):

* Eq. (5)  δx = (δR + δL) / 2          linear displacement of one cycle
* Eq. (6)  δθ = (δR − δL) / B          angular displacement of one cycle
* Eq. (9)  d = 2 (δx/δθ) sin(δθ/2)     chord of the arc (Eq. 10: d = δx when δθ = 0)
* Eqs. (11)–(13)  θ += δθ, x += δx cos θ̄, y += δx sin θ̄ with θ̄ the mean of the
  headings before and after the cycle.

Three update rules are offered, so their difference can be measured:

``"midpoint"``  the paper's Eqs. (11)–(13): the arc length δx along the mean heading;
``"euler"``     δx along the heading at the start of the cycle;
``"arc"``       the exact update for a cycle of constant curvature: the chord d of
                Eq. (9) along the mean heading (the chord's true direction).
"""
from __future__ import annotations

import numpy as np

from odolab._validate import check_range

METHODS = ("midpoint", "euler", "arc")


def _check_method(method):
    if method not in METHODS:
        raise ValueError(f"method must be one of {METHODS}, got {method!r}")


def increments(delta_right, delta_left, wheel_base):
    """Eqs. (5)–(6): linear δx (m) and angular δθ (rad) displacement per cycle.

    ``delta_right``/``delta_left`` are wheel displacements (m), ``wheel_base`` B (m).
    """
    delta_right = np.asarray(delta_right, dtype=float)
    delta_left = np.asarray(delta_left, dtype=float)
    return (delta_right + delta_left) / 2.0, (delta_right - delta_left) / wheel_base


def chord(dx, dtheta):
    """Eqs. (9)–(10): the straight distance d (m) between the ends of an arc.

    ``dx`` is the arc length (m), ``dtheta`` the turn (rad); d = δx·sin(δθ/2)/(δθ/2),
    written with ``numpy.sinc`` so that δθ = 0 gives d = δx without a special case.
    """
    return np.asarray(dx, dtype=float) * np.sinc(np.asarray(dtheta, dtype=float) / (2 * np.pi))


def _travel(dx, dtheta, method):
    """Distance moved in a cycle and the heading offset (from θ_k) it is moved along."""
    if method == "euler":
        return dx, np.zeros_like(dtheta)
    if method == "midpoint":
        return dx, dtheta / 2.0
    return chord(dx, dtheta), dtheta / 2.0


def step(pose, delta_right, delta_left, wheel_base, method="midpoint"):
    """One odometry cycle: return the new pose (x, y, θ) from ``pose``.

    ``pose`` is an array (..., 3) in m and rad; the displacements (m) broadcast
    against ``pose[..., 0]``, so many robots are updated at once.
    """
    return advance(pose, *increments(delta_right, delta_left, wheel_base), method)


def advance(pose, dx, dtheta, method="midpoint"):
    """:func:`step` from the cycle's increments δx (m) and δθ (rad) of Eqs. (5)–(6) instead of
    the wheels' displacements (a computer that also needs the increments computes them once).
    """
    _check_method(method)
    pose = np.asarray(pose, dtype=float)
    dist, offset = _travel(dx, dtheta, method)
    heading = pose[..., 2] + offset
    return np.stack([pose[..., 0] + dist * np.cos(heading),
                     pose[..., 1] + dist * np.sin(heading),
                     pose[..., 2] + dtheta], axis=-1)


def integrate(delta_right, delta_left, wheel_base, method="midpoint", start=(0.0, 0.0, 0.0)):
    """Dead-reckon a whole run at once; return the poses (n + 1, 3) from ``start``.

    ``delta_right``/``delta_left`` are the n per-cycle wheel displacements (m).
    Vectorised with cumulative sums; it gives the same poses as repeated :func:`step`.
    """
    _check_method(method)
    dx, dth = increments(delta_right, delta_left, wheel_base)
    theta = start[2] + np.concatenate([[0.0], np.cumsum(dth)])
    dist, offset = _travel(dx, dth, method)
    heading = theta[:-1] + offset
    x = start[0] + np.concatenate([[0.0], np.cumsum(dist * np.cos(heading))])
    y = start[1] + np.concatenate([[0.0], np.cumsum(dist * np.sin(heading))])
    return np.column_stack([x, y, theta])


def final_pose(delta_right, delta_left, wheel_base, method="midpoint", start=(0.0, 0.0, 0.0)):
    """The last pose of :func:`integrate` (..., 3), for many runs (..., n) at once.

    ``start`` broadcasts as (..., 3); cycles with zero displacement (a shorter
    run padded to the longest) change nothing.
    """
    _check_method(method)
    dx, dth = increments(delta_right, delta_left, np.asarray(wheel_base, dtype=float)[..., None])
    start = np.asarray(start, dtype=float)
    dist, offset = _travel(dx, dth, method)
    heading = start[..., 2:3] + np.cumsum(dth, axis=-1) - dth + offset
    return np.stack([start[..., 0] + (dist * np.cos(heading)).sum(axis=-1),
                     start[..., 1] + (dist * np.sin(heading)).sum(axis=-1),
                     start[..., 2] + dth.sum(axis=-1)], axis=-1)


def from_counts(counts, scale_factors, wheel_base, method="midpoint", every=1):
    """Dead-reckon from logged encoder counts (n, 2) (right, left); return poses (m, rad).

    ``scale_factors`` is SF (m per increment) of (right, left) or one for both;
    ``every`` keeps every k-th sample, as a computer with a k times longer cycle
    would see them.
    """
    counts = np.asarray(counts)[::every]
    delta = np.diff(counts, axis=0) * np.broadcast_to(np.asarray(scale_factors, dtype=float), (2,))
    return integrate(delta[:, 0], delta[:, 1], wheel_base, method)


def constant_motion_error(speed, yaw_rate, cycle_time, method="midpoint"):
    """Relative error of one cycle's displacement at constant speed and yaw rate.

    ``speed`` (m/s), ``yaw_rate`` (rad/s) and ``cycle_time`` (s) give the arc of
    one cycle; the result is |Δp_method − Δp_exact| / |Δp_exact| (dimensionless).
    The paper's figure: 10 ms, 0.3 m/s, 0.7 rad/s gives about 2·10⁻⁶ (0.0002 %)
    for the midpoint rule.
    """
    check_range("speed", speed, 0.0, 10.0, low_open=True, unit="m/s")
    check_range("yaw_rate", yaw_rate, -20.0, 20.0, unit="rad/s")
    check_range("cycle_time", cycle_time, 0.0, 1.0, low_open=True, unit="s")
    dx, dth = speed * cycle_time, yaw_rate * cycle_time
    exact = step(np.zeros(3), dx + dth * 0.5, dx - dth * 0.5, 1.0, method="arc")
    approx = step(np.zeros(3), dx + dth * 0.5, dx - dth * 0.5, 1.0, method=method)
    return float(np.hypot(*(approx[:2] - exact[:2])) / np.hypot(*exact[:2]))


def integrate_body(dx, dy, dtheta):
    """Dead reckoning from body-frame increments, for robots that can also move sideways.

    ``dx``, ``dy`` (m) are each cycle's displacement in the robot's frame and
    ``dtheta`` (rad) its turn, arrays (..., N).  The displacement is applied
    along the mean heading of the cycle (the midpoint rule of Eqs. 11–13).
    Returns poses (..., N + 1, 3) starting from (0, 0, 0).
    """
    dx, dy, dtheta = np.broadcast_arrays(*(np.asarray(a, dtype=float) for a in (dx, dy, dtheta)))
    move_x, move_y, _ = _body_moves(dx, dy, dtheta)
    steps = np.stack([move_x, move_y, dtheta], axis=-1)
    zero = np.zeros(steps.shape[:-2] + (1, 3))
    return np.concatenate([zero, np.cumsum(steps, axis=-2)], axis=-2)


def body_displacement(dx, dy, dtheta):
    """The last pose (..., 3) of :func:`integrate_body`, without the path on the way
    (and in the increments' precision: float32 stays float32, for a search).
    """
    move_x, move_y, heading = _body_moves(dx, dy, dtheta)
    return np.stack([move_x.sum(axis=-1), move_y.sum(axis=-1), heading[..., -1]], axis=-1)


def _body_moves(dx, dy, dtheta):
    """World-frame moves (..., N) of each cycle along its mean heading, and the headings after it."""
    heading = np.cumsum(dtheta, axis=-1)
    mean = heading - dtheta / 2
    c, s = np.cos(mean), np.sin(mean)
    return c * dx - s * dy, s * dx + c * dy, heading


# -- helpers every experiment and calibration shares ---------------------------------------

def wrap_angle(angle):
    """Angles (rad, any shape) wrapped into [−π, π).

    >>> float(wrap_angle(3 * np.pi / 2)), float(wrap_angle(-np.pi))
    (-1.5707963267948966, -3.141592653589793)
    """
    return (np.asarray(angle, dtype=float) + np.pi) % (2 * np.pi) - np.pi


def in_start_frame(points, start):
    """Points (..., 2) (m) seen from the pose ``start`` (x, y, θ): moved to its origin and
    turned into its frame (x along its heading).

    >>> in_start_frame([1.0, 2.0], (1.0, 0.0, np.pi / 2)).round(12)
    array([2., 0.])
    """
    d = np.asarray(points, dtype=float) - np.asarray(start[:2], dtype=float)
    c, s = np.cos(start[2]), np.sin(start[2])
    return np.stack([c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]], axis=-1)


def relative_poses(poses):
    """Poses (n, 3) relative to the first one, in its frame (m, m, rad)."""
    poses = np.asarray(poses, dtype=float)
    return np.column_stack([in_start_frame(poses[:, :2], poses[0]), poses[:, 2] - poses[0, 2]])


def position_rms(errors):
    """Root mean square length (m) of position errors (n, 2): √(mean(Δx² + Δy²)).

    >>> position_rms([[3.0, 4.0], [0.0, 0.0]])
    3.5355339059327378
    """
    errors = np.asarray(errors, dtype=float)
    return float(np.sqrt(np.mean(np.sum(errors**2, axis=-1))))
