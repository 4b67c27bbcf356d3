"""The course as an nbgrader course, end to end: build it, release it, and grade simulated students.

`odolab course nbgrader` writes the course; nbgrader's own commands then release every
assignment, autograde the submissions (each in a fresh kernel), write the feedback and
export the grades.  The students: one who hands in the full edition (every answer right),
one who hands in the release untouched, and on labs 01-03 the typical wrong answers:
a flipped sign, the wrong wheel, a first-order correction, small-angle where the exact method is
needed, and functions that call the kit's own solution; on the capstone, one who hands in the
truth without experiments and one whose notebook edits a reading of its robot's log.  The test
reports its own time; it runs on its own (``python -m pytest -m classroom -n 0 -rP``, README.md's
second test command), not among the others.
"""
import csv
import json
import shutil
import subprocess
import sys
import time
from pathlib import Path

import pytest

from odolab.course import classroom, editions

NOTEBOOKS = Path(__file__).resolve().parents[1] / "notebooks"


def _cells(nb, grade_id):
    return next(c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("grade_id") == grade_id)


@pytest.mark.parametrize("name", classroom.ASSIGNMENTS)
def test_every_exercise_becomes_an_answer_region_and_a_locked_test(name):
    source = editions.read(NOTEBOOKS / f"{name}.ipynb")
    nb = classroom.graded(source, name, secret=b"course secret")
    solutions = [c for c in source["cells"] if editions.is_solution(c) and c["cell_type"] == "code"]
    locked = [c for c in nb["cells"] if c["metadata"].get("nbgrader", {}).get("locked")]
    capstone = [c for c in locked if c["metadata"]["nbgrader"]["grade_id"].startswith(("test_diffdrive", "test_car"))]
    tests = [c for c in locked if not any(c is t for t in capstone)]
    assert len(tests) == len(solutions)
    assert len(capstone) == (6 if name == "06_mystery_robot" else 0)          # log, plan, estimates per robot
    assert not any(editions.is_solution(c) for c in nb["cells"])        # no worked solution left in the open
    for test in tests:
        grade_id = test["metadata"]["nbgrader"]["grade_id"].removeprefix("test_")
        learner = "".join(_cells(nb, grade_id)["source"])
        assert "### BEGIN SOLUTION" in learner and "### END SOLUTION" in learner
        function = "def " in learner
        assert test["metadata"]["nbgrader"]["points"] == classroom.POINTS["function" if function else "value"]
        assert ("### BEGIN HIDDEN TESTS" in "".join(test["source"])) == function
    ids = [c["metadata"]["nbgrader"]["grade_id"] for c in nb["cells"] if "nbgrader" in c["metadata"]]
    assert len(ids) == len(set(ids))


def test_hidden_cases_come_from_the_course_secret():
    a, b = (classroom.salt(s, "01_odometry_basics", "exercise_2") for s in (b"one", b"two"))
    assert a != b and a == classroom.salt(b"one", "01_odometry_basics", "exercise_2")
    nb = classroom.graded(editions.read(NOTEBOOKS / "01_odometry_basics.ipynb"), "01_odometry_basics", b"one")
    assert f"salt={a})" in "".join(_cells(nb, "test_exercise_2")["source"])


def test_the_course_folder_must_be_new(tmp_path):
    (tmp_path / "x").write_text("")
    with pytest.raises(ValueError, match="course_dir must be a new or empty folder"):
        classroom.write_course(tmp_path)


# -- end to end, with nbgrader -----------------------------------------------------------

WRONG = {   # (assignment, grade_id): learner cell source of a typical wrong answer
    "sign": {("01_odometry_basics", "exercise_2"): '''def pose_update(pose, counts_right, counts_left, sf, wheel_base):
    x, y, theta = pose
    d_r, d_l = counts_right * sf, counts_left * sf
    dx, dtheta = (d_r + d_l) / 2, (d_l - d_r) / wheel_base
    return x + dx * np.cos(theta + dtheta / 2), y + dx * np.sin(theta + dtheta / 2), theta + dtheta''',
             ("01_odometry_basics", "exercise_3"): 'answer = "left"',
             ("03_car_on_the_track", "exercise_4"): 'answer = "small_angle"    # small-angle for exact',
             ("02_line_and_spin", "exercise_3"): '''def corrections(sf, wheel_base, line_error, spin_error):
    return sf * (1 - line_error), wheel_base * (1 + spin_error)       # first order'''},
    "kit_call": {("01_odometry_basics", "exercise_2"): '''from odolab.kinematics import odometry
def pose_update(pose, counts_right, counts_left, metres_per_increment, wheel_base):
    return odometry.step(pose, counts_right * metres_per_increment, counts_left * metres_per_increment,
                         wheel_base, "arc")''',
                 ("02_line_and_spin", "exercise_3"): '''from odolab.calibration import twincat
def corrections(sf, wheel_base, line_error, spin_error):
    return twincat.corrected_scale_factor(sf, line_error), twincat.corrected_wheel_base(wheel_base, spin_error)'''},
}
"""Each wrong student's answers; every other answer of theirs is the right one (the full edition's)."""

CAPSTONE = {
    "truth_only": {"worked_1": 'estimates = mystery._answers(SEED, "diffdrive")    # no experiment',
                   "worked_2": 'car_estimates = mystery._answers(SEED, "carlike")'},
    "edited_log": {"worked_1": None},           # the worked solution, then one reading of its log changed
}
"""The capstone's students, each the full edition with the worked solutions' cells changed."""
EDIT = "\nrobot.log[1].measured[0][0][0] += 0.002    # a square's end point, 2 mm better"


def _nbgrader(course, *args):
    run = subprocess.run([sys.executable, "-m", "nbgrader", *args], cwd=course, capture_output=True, text=True,
                         timeout=1800)
    assert run.returncode == 0, f"nbgrader {' '.join(args)}:\n{run.stdout[-2000:]}\n{run.stderr[-4000:]}"
    return run


def _hand_in(course, student, assignment, notebook):
    folder = course / "submitted" / student / assignment
    folder.mkdir(parents=True, exist_ok=True)
    editions.write(notebook, folder / f"{assignment}.ipynb")


def _scores(course, assignment, student):
    from nbgrader.api import Gradebook
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gb:
        sub = gb.find_submission_notebook(assignment, assignment, student)
        return {g.name: g.auto_score for g in sub.grades if g.auto_score is not None and g.name.startswith("test_")}


@pytest.mark.classroom
def test_a_class_is_released_autograded_fed_back_and_exported(tmp_path):
    pytest.importorskip("nbgrader")
    start = time.perf_counter()
    course = tmp_path / "course"
    run = subprocess.run([sys.executable, "-m", "odolab", "course", "nbgrader", str(course), "--json"],
                         capture_output=True, text=True, check=True)
    assert json.loads(run.stdout)["assignments"] == list(classroom.ASSIGNMENTS)
    secret = (course / classroom.SECRET_FILE).read_text().strip()
    for name in classroom.ASSIGNMENTS:
        _nbgrader(course, "generate_assignment", name, "--force")
        release = course / "release" / name
        assert [p.name for p in release.iterdir()] == [f"{name}.ipynb"]      # no guide, no secret, no data
        text = (release / f"{name}.ipynb").read_text()
        for leak in ("BEGIN SOLUTION", "HIDDEN TESTS", "salt=", secret):
            assert leak not in text, f"{name}'s release holds {leak!r}"
        released = json.loads(text)
        assert all(not c.get("outputs") for c in released["cells"] if c["cell_type"] == "code")
        source = editions.read(course / "source" / name / f"{name}.ipynb")
        _hand_in(course, "correct", name, source)
        _hand_in(course, "blank", name, released)
        for student, answers in WRONG.items():
            if any(a == name for a, _ in answers):
                nb = json.loads(json.dumps(source))
                for (a, grade_id), answer in answers.items():
                    if a == name:
                        _cells(nb, grade_id)["source"] = answer
                _hand_in(course, student, name, nb)
        if name == "06_mystery_robot":
            for student, answers in CAPSTONE.items():
                nb = json.loads(json.dumps(source))
                for grade_id, answer in answers.items():
                    cell = _cells(nb, grade_id)
                    cell["source"] = "from odolab.course import mystery\n" + answer if answer else \
                        "".join(cell["source"]) + EDIT
                _hand_in(course, student, name, nb)
    graded_at = time.perf_counter()
    for name in classroom.ASSIGNMENTS:                                 # every student of each assignment
        _nbgrader(course, "autograde", name, "--force")
    grading_s = time.perf_counter() - graded_at
    for name in classroom.ASSIGNMENTS:
        correct, blank = _scores(course, name, "correct"), _scores(course, name, "blank")
        points = {c["metadata"]["nbgrader"]["grade_id"]: c["metadata"]["nbgrader"]["points"]
                  for c in editions.read(course / "source" / name / f"{name}.ipynb")["cells"]
                  if c["metadata"].get("nbgrader", {}).get("locked")}
        assert correct == points, f"{name}: the full edition lost points: {correct} of {points}"
        assert set(blank.values()) <= {0.0}, f"{name}: the untouched release scored {blank}"
        print(f"{name}: correct {sum(correct.values()):g} / {sum(points.values()):g}, blank {sum(blank.values()):g}")
    for student, answers in WRONG.items():
        for (name, grade_id), _ in answers.items():
            scores = _scores(course, name, student)
            assert scores[f"test_{grade_id}"] == 0, f"{student} earned points on {name} {grade_id}"
            assert sum(scores.values()) > 0                                     # their other answers still count
            print(f"{student}, {name}: {scores}")
    for student in CAPSTONE:                  # the truth without experiments, a log that does not replay: nothing
        scores = _scores(course, "06_mystery_robot", student)
        print(f"{student}, 06_mystery_robot: {scores}")
        assert all(scores[f"test_diffdrive_{part}"] == 0 for part in ("log", "plan", "estimates")), scores
        assert scores["test_carlike_estimates"] == (0 if student == "truth_only" else 2), scores
    for name in classroom.ASSIGNMENTS:
        _nbgrader(course, "generate_feedback", name, "--force")
    feedback = (course / "feedback" / "kit_call" / "01_odometry_basics" / "01_odometry_basics.html").read_text()
    assert "calls the kit&#39;s own odometry.step" in feedback or "calls the kit's own odometry.step" in feedback
    _nbgrader(course, "export")
    rows = list(csv.DictReader((course / "grades.csv").open()))
    assert {r["student_id"] for r in rows} == {"correct", "blank", *WRONG, *CAPSTONE}
    assert all(float(r["score"]) == 0 for r in rows if r["student_id"] == "blank")
    total = time.perf_counter() - start
    print(f"the class: {len(rows)} graded submissions, autograde {grading_s:.0f} s, whole test {total:.0f} s")
    shutil.rmtree(course / "autograded", ignore_errors=True)


# -- the capstone graded from the log -------------------------------------------------------

def _calibrated(seed):
    """A robot calibrated as the worked solution does; its estimates."""
    import numpy as np

    from odolab.calibration import twincat
    from odolab.calibration.umbmark import umbmark
    from odolab.course.mystery import MysteryRobot
    robot = MysteryRobot(seed, "diffdrive")
    g = robot.nominal
    for _ in range(2):
        cw, ccw = robot.umbmark(side=2.0, runs=3, nominal=g)
        g = umbmark(cw, ccw, 2.0, g).geometry
    (line,) = robot.run_tests([("line", 1.0, 0.1)], nominal=g)
    g = twincat.rescaled(g, line.mean_percent_error / 100)
    (spin,) = robot.run_tests([("spin", 6 * np.pi, 1.0)], nominal=g)
    return robot, {"right_wheel_diameter": g.right_wheel_diameter, "left_wheel_diameter": g.left_wheel_diameter,
                   "wheel_base": twincat.corrected_wheel_base(g.wheel_base, spin.mean_percent_error / 100)}


def test_the_capstone_is_graded_from_the_robots_log():
    from odolab.course import assessment, mystery
    robot, estimates = _calibrated(5)
    result = assessment.assess(robot, estimates)
    assert result.points == {"log": 1, "plan": 1, "estimates": 3}, result       # no check run with them yet
    for name, value in result.fitted.items():                                     # the fit from the readings alone
        assert abs(value / mystery._answers(5, "diffdrive")[name] - 1) < 1e-3
    assert assessment.assess(robot, estimates, seed=robot.seed + 1).points["estimates"] == 0    # not their robot
    truth = mystery._answers(5, "diffdrive")
    squares_only = mystery.MysteryRobot(5)
    squares_only.umbmark(2.0, 3)
    result = assessment.assess(squares_only, truth)       # the truth, with a square that cannot see the scale
    assert result.points["plan"] == 0 and result.points["estimates"] == 0, result
    robot.log[0].measured[0][0][0] += 0.002                                       # an edited reading
    result = assessment.assess(robot, estimates)
    assert sum(result.points.values()) == 0 and "does not replay" in repr(result)


def test_experiments_return_the_instruments_readings_not_the_truth():
    from odolab.course.mystery import MysteryRobot
    robot = MysteryRobot(3)
    (line,) = robot.run_tests([("line", 0.5, 0.2)], runs=1)
    assert line.logs == () and len(line.trials) == 1
    assert [e.call for e in robot.log] == ["run_tests"] and robot.log[0].n == 1
