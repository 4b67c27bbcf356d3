"""The capstone's mystery robot and its grader."""
import numpy as np
import pytest

from odolab.course.mystery import TOLERANCES, MysteryRobot, _answers, grade


@pytest.mark.parametrize("kind", ["diffdrive", "carlike"])
@pytest.mark.parametrize("seed", [0, 7, 2026])
def test_grader_accepts_the_truth_and_rejects_a_wrong_answer(kind, seed):
    robot = MysteryRobot(seed, kind)
    truth = _answers(seed, kind)
    assert grade(robot, **truth).ok
    for name, tol in TOLERANCES[kind].items():
        wrong = dict(truth, **{name: truth[name] * (1 + 2 * tol)})
        verdict = grade(robot, **wrong)
        assert not verdict.ok and name in verdict.message


def test_different_seeds_hide_different_robots():
    answers = [tuple(_answers(s, "diffdrive").values()) for s in range(5)]
    assert len(set(answers)) == 5


def _leaves(obj, depth=0):
    """Every number reachable from an object's attributes (dataclasses, dicts, tuples)."""
    if depth > 4:
        return
    if isinstance(obj, (int, float, np.floating)):
        yield float(obj)
        return
    values = obj.values() if isinstance(obj, dict) else obj if isinstance(obj, (tuple, list)) else (
        vars(obj).values() if hasattr(obj, "__dict__") else ())
    for v in values:
        yield from _leaves(v, depth + 1)


@pytest.mark.parametrize("kind", ["diffdrive", "carlike"])
def test_the_answer_is_not_an_attribute_of_the_robot(kind):
    robot = MysteryRobot(5, kind)
    truth = _answers(5, kind).values()
    leaves = list(_leaves(robot))
    assert leaves, "the walk over the robot's attributes found nothing"
    for value in truth:
        assert all(abs(v - value) > 1e-9 * abs(value) for v in leaves)
    assert "0." not in repr(robot)


def test_grader_says_what_is_missing_and_rejects_bad_input():
    robot = MysteryRobot(1)
    verdict = grade(robot, wheel_base=0.55)
    assert not verdict.ok and "missing" in verdict.message
    with pytest.raises(ValueError, match="right_wheel_diameter"):
        grade(robot, right_wheel_diameter=float("nan"), left_wheel_diameter=0.1, wheel_base=0.55)
    with pytest.raises(ValueError, match="MysteryRobot"):
        grade("robot", E_b=1.0, E_d=1.0)


@pytest.mark.parametrize("seed, kind, match", [(-1, "diffdrive", "seed"), (1.5, "diffdrive", "seed"),
                                               (1, "tank", "kind")])
def test_bad_mystery_robot(seed, kind, match):
    with pytest.raises(ValueError, match=match):
        MysteryRobot(seed, kind)


def test_experiments_need_the_right_kind():
    with pytest.raises(ValueError, match="carlike robot"):
        MysteryRobot(1).track()
    with pytest.raises(ValueError, match="diffdrive robot"):
        MysteryRobot(1, "carlike").umbmark()


def test_a_careful_experimenter_passes():
    """UMBmark twice, the 1 m line (Eq. 15) and the 1080° spin (Eq. 16) find the hidden robot."""
    from odolab.calibration import twincat
    from odolab.calibration.umbmark import umbmark
    from odolab.kinematics.geometry import DiffDriveGeometry
    robot = MysteryRobot(2026)
    g = robot.nominal
    for _ in range(2):
        cw, ccw = robot.umbmark(side=2.0, runs=3, nominal=g)
        g = umbmark(cw, ccw, 2.0, g).geometry
    (line,) = robot.run_tests([("line", 1.0, 0.1)], nominal=g)
    f = twincat.corrected_scale_factor(1.0, line.mean_percent_error / 100)
    g = DiffDriveGeometry(g.right_wheel_diameter * f, g.left_wheel_diameter * f, g.wheel_base * f)
    (spin,) = robot.run_tests([("spin", 6 * np.pi, 1.0)], nominal=g)
    b = twincat.corrected_wheel_base(g.wheel_base, spin.mean_percent_error / 100)
    assert grade(robot, right_wheel_diameter=g.right_wheel_diameter, left_wheel_diameter=g.left_wheel_diameter,
                 wheel_base=b).ok
