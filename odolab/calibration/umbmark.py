"""UMBmark (Borenstein & Feng, 1996): the classic calibration of a differential drive.

The robot drives a square of side L (4 m) clockwise and counter-clockwise,
starting at a corner, heading along the first side (+x); ε = (x, y)_true − (x, y)_odometry
are its final position errors.  With the centres of gravity of the CW and CCW
error clusters (x_cw, y_cw), (x_ccw, y_ccw), the published formulas are

* α = (x_cw + x_ccw) / (−4L)             turn error of each corner (rad), wheel base
* β = (x_cw − x_ccw) / (−4L)             heading error of each side (rad), diameters
* R = (L/2) / sin(β/2)                   radius of the curved sides
* E_d = D_R / D_L = (R + b/2) / (R − b/2)
* E_b = 90° / (90° − α)                  b_true = E_b · b_nominal
* D_R = 2 / (1/E_d + 1) · D_a,  D_L = 2 / (E_d + 1) · D_a

keeping the mean diameter D_a: a square cannot see the common scale of both wheels.
(If the nominal diameters already differ, E_d multiplies their ratio.)
The formulas are first order in α and β (the kit's tests measure how close).
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from odolab._validate import check_range
from odolab.calibration.result import Calibration
from odolab.kinematics.geometry import DiffDriveGeometry


@dataclass(frozen=True)
class Squares:
    """What UMBmark fits: the end errors (true − odometry, (n, 2) in m, each in its run's start
    frame) of the CW and of the CCW squares, their side (m) and the geometry the odometry used.
    """

    cw_errors: np.ndarray
    ccw_errors: np.ndarray
    side: float
    nominal: DiffDriveGeometry


def _centre(errors, name):
    e = np.asarray(errors, dtype=float)
    if e.ndim != 2 or e.shape[1] != 2 or len(e) < 1 or not np.all(np.isfinite(e)):
        raise ValueError(f"{name} must be finite (x, y) errors of at least one run, shape (n, 2); "
                         f"got shape {e.shape}")
    return e.mean(axis=0)


def umbmark(cw_errors, ccw_errors, side, nominal: DiffDriveGeometry):
    """UMBmark's correction (Borenstein & Feng) from the final position errors of squares.

    Parameters
    ----------
    cw_errors, ccw_errors : array (n, 2)
        True − odometric final positions (m) of the CW and of the CCW squares, each in its
        run's start frame.
    side : float
        The squares' side L (m).
    nominal : DiffDriveGeometry
        The geometry the odometry used.

    Returns
    -------
    Calibration
        ``"umbmark"``'s: E_d = D_R/D_L and E_b (wheel base found / nominal), the corrected
        geometry, α and β (rad), and the curved sides' radius R (m) in ``details``.
    """
    check_range("side", side, 0.0, 100.0, low_open=True, unit="m")
    x_cw, _ = _centre(cw_errors, "cw_errors")
    x_ccw, _ = _centre(ccw_errors, "ccw_errors")
    alpha = (x_cw + x_ccw) / (-4 * side)
    beta = (x_cw - x_ccw) / (-4 * side)
    b = nominal.wheel_base
    radius = np.inf if beta == 0 else (side / 2) / np.sin(beta / 2)
    e_d = 1.0 if beta == 0 else (radius + b / 2) / (radius - b / 2)
    e_b = (np.pi / 2) / (np.pi / 2 - alpha)
    d_a = nominal.mean_wheel_diameter
    ratio = e_d * nominal.right_wheel_diameter / nominal.left_wheel_diameter
    geometry = DiffDriveGeometry(
        right_wheel_diameter=2 / (1 / ratio + 1) * d_a,
        left_wheel_diameter=2 / (ratio + 1) * d_a,
        wheel_base=e_b * b,
    )
    return Calibration("umbmark", float(e_b), float(e_d), geometry, float(alpha), float(beta),
                       details={"radius": float(radius), "nominal": nominal})


def fit_umbmark(squares):
    """UMBmark (:func:`umbmark`) on simulated or measured squares (a :class:`Squares`): the Calibration."""
    if not isinstance(squares, Squares):
        raise ValueError(f"squares must be a Squares (the CW and CCW end errors, side, nominal), got {squares!r}")
    return umbmark(squares.cw_errors, squares.ccw_errors, squares.side, squares.nominal)
