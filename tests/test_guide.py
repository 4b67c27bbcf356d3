"""The teacher's guide (notebooks/README.md) gives the predictions' answers: its figures are the kit's."""
from pathlib import Path

import numpy as np

from odolab import tracks
from odolab.course import DriveApp
from odolab.experiments import drive_once
from odolab.physics.world import FloorPatch

GUIDE = Path(__file__).parent.parent / "notebooks" / "README.md"


def _row(notebook, prompt_start):
    (row,) = [line for line in GUIDE.read_text(encoding="utf-8").splitlines()
              if line.startswith(f"| {notebook} | {prompt_start}")]
    return row


def _end_error_mm(right, left):
    app = DriveApp(backend="image", errors={"right_wheel_diameter": right, "left_wheel_diameter": left})
    log = app.run()
    return np.hypot(*(log.pose[-1, :2] - log.pose[0, :2] - log.odometry[-1, :2])) * 1000


def test_notebook_00s_answer_is_what_the_drive_app_shows():
    row = _row("00", "on the app's circle")
    opposite, doubled, same = _end_error_mm(0.4, -0.4), _end_error_mm(0.8, -0.8), _end_error_mm(0.4, 0.4)
    assert f"({opposite:.0f} → {doubled:.0f} mm)" in row and f"({same:.0f} mm)" in row
    assert abs(doubled / opposite - 2) < 0.1 and same < opposite             # "doubles", "shrinks"


def test_notebook_01s_slip_answer_is_what_the_robot_does():
    row = _row("01", "slow on grip, fast on ice")
    icy = [FloorPatch(-1.0, -1.0, 3.0, 1.0, mu=0.05)]
    gaps = []
    for program, patches in ((tracks.line(1.0, 0.05), ()), (tracks.line(1.0, 1.5), icy)):
        log = drive_once(program, patches=patches)
        gaps.append((np.hypot(*log.odometry[-1, :2]) - np.hypot(*(log.pose[-1, :2] - log.pose[0, :2]))) * 1000)
    assert f"slow: {gaps[0]:.1f} mm apart" in row and f"0.05: {round(gaps[1], -1):.0f} mm" in row
