"""The notebooks' assertions hold for any robot a learner may choose, not only the default.

Notebook 02 invites the learner to change the robot's errors (up to ±2 %) and rerun it; these
tests run its steps at the corners of that range, with the notebook's own seeds and bounds.
"""
import numpy as np
import pytest

from odolab.calibration import twincat
from odolab.errors import DiffDriveErrors
from odolab.experiments import line_spin_protocol, run_tests, scatter
from odolab.kinematics.geometry import DiffDriveGeometry

CORNERS = [DiffDriveErrors(0.0, 0.0, 0.0), DiffDriveErrors(0.02, 0.02, -0.02),
           DiffDriveErrors(-0.02, -0.02, 0.02), DiffDriveErrors(0.02, -0.02, 0.02)]


@pytest.mark.parametrize("errors", CORNERS, ids=str)
def test_notebook_02_checks_hold_at_the_corners(errors):
    nominal = DiffDriveGeometry()
    robot = errors.apply(nominal)
    (line,) = run_tests([("line", 1.0, 0.025)], nominal, robot, seed=1)
    factor = twincat.corrected_scale_factor(1.0, line.mean_percent_error / 100)             # Eq. (15)
    after_line = DiffDriveGeometry(nominal.right_wheel_diameter * factor, nominal.left_wheel_diameter * factor,
                                   nominal.wheel_base)
    line2, spin360, spin1080 = run_tests([("line", 1.0, 0.025), ("spin", 2 * np.pi, 0.182),
                                          ("spin", 6 * np.pi, 0.182)], after_line, robot, seed=2)
    study = scatter.stored()
    session = study.of_mean(3)                                         # s.d. of a session's mean of three runs
    e360, e1080 = (np.degrees(np.mean([t.error for t in s.trials])) for s in (spin360, spin1080))
    assert abs(e1080 - 3 * e360) < 4 * np.hypot(session["spin1080"], 3 * session["spin360"])
    base = twincat.corrected_wheel_base(0.55, spin1080.mean_percent_error / 100)              # Eq. (16)
    calibrated = DiffDriveGeometry(after_line.right_wheel_diameter, after_line.left_wheel_diameter, base)
    (spin_after,) = run_tests([("spin", 6 * np.pi, 0.182)], calibrated, robot, seed=3)
    assert abs(line2.mean_percent_error) < 4 * np.sqrt(2) * session["line"] / 10
    assert abs(spin_after.mean_percent_error) < 4 * np.sqrt(2) * session["spin1080"] / 10.8
    result = line_spin_protocol(robot, seed=4)
    rel_d = session["line"] / 1000
    rel_b = np.hypot(rel_d, session["spin1080"] / 1080)
    found = result.calibrated
    assert abs(found.mean_wheel_diameter - robot.mean_wheel_diameter) < 4 * rel_d * robot.mean_wheel_diameter
    assert abs(found.wheel_base - robot.wheel_base) < 4 * rel_b * robot.wheel_base
