"""UMBmark: its formulas recover injected errors to first order, in kinematics and physics."""
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from odolab.calibration.umbmark import umbmark
from odolab.experiments import umbmark_experiment
from odolab.kinematics import odometry
from odolab.kinematics.geometry import DiffDriveGeometry


def _kinematic_square(direction, true, nominal, side):
    """Final true position of a square driven by nominal wheel commands (exact kinematics)."""
    n = 400
    turn = (-1 if direction == "cw" else 1) * np.pi / 2 * nominal.wheel_base / 2
    leg = np.r_[np.full(n, side / n), np.full(n, turn / n)]
    right = np.tile(leg, 4)
    left = np.tile(np.r_[np.full(n, side / n), np.full(n, -turn / n)], 4)
    kr = true.right_wheel_diameter / nominal.right_wheel_diameter
    kl = true.left_wheel_diameter / nominal.left_wheel_diameter
    return odometry.integrate(right * kr, left * kl, true.wheel_base, "arc")[-1, :2]


@settings(max_examples=25, deadline=None)
@given(st.floats(-0.004, 0.004), st.floats(-0.02, 0.02))
def test_umbmark_recovers_small_errors_in_exact_kinematics(d_ratio_err, b_err):
    nominal = DiffDriveGeometry()
    true = DiffDriveGeometry(0.1 * (1 + d_ratio_err / 2), 0.1 * (1 - d_ratio_err / 2),
                             0.55 * (1 + b_err))
    cw = _kinematic_square("cw", true, nominal, 4.0)[None]
    ccw = _kinematic_square("ccw", true, nominal, 4.0)[None]
    est = umbmark(cw, ccw, 4.0, nominal).geometry
    true_ratio = true.right_wheel_diameter / true.left_wheel_diameter
    est_ratio = est.right_wheel_diameter / est.left_wheel_diameter
    # a first-order method: what it leaves is of second order in the injected errors
    beta = 4.0 * d_ratio_err / 0.55                  # heading error of one side (rad)
    alpha = np.pi / 2 * b_err                        # turn error of one corner (rad)
    second_order = 2 * (alpha**2 + beta**2) + 1e-6
    assert abs(est_ratio - true_ratio) <= 0.05 * abs(true_ratio - 1) + second_order
    assert abs(est.wheel_base - true.wheel_base) / 0.55 <= 0.05 * abs(b_err) + second_order


def test_umbmark_in_simulation_shrinks_the_final_errors():
    true = DiffDriveGeometry(0.1004, 0.0996, 0.56)
    run = umbmark_experiment(true, side=2.0, runs=2, seed=0)
    assert run.final_pos_rms_after < run.final_pos_rms_before / 5
    e_d = true.right_wheel_diameter / true.left_wheel_diameter
    assert run.estimate.E_d == pytest.approx(e_d, abs=0.15 * (e_d - 1))   # first order
    assert run.estimate.geometry.wheel_base == pytest.approx(0.56, abs=1e-3)


def test_umbmark_rejects_bad_input():
    with pytest.raises(ValueError, match="cw_errors"):
        umbmark(np.array([[np.nan, 0.0]]), np.zeros((1, 2)), 4.0, DiffDriveGeometry())
    with pytest.raises(ValueError, match="side"):
        umbmark(np.zeros((1, 2)), np.zeros((1, 2)), -4.0, DiffDriveGeometry())
