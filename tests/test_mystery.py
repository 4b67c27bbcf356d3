"""The capstone's mystery robot and its grader."""
import json
import re
from pathlib import Path

import numpy as np
import pytest

from odolab.course import mystery
from odolab.course.mystery import FEEDBACK_ATTEMPTS, TOLERANCES, MysteryRobot, _answers, grade

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "06_mystery_robot.ipynb"


@pytest.fixture(autouse=True)
def fresh_attempts(monkeypatch):
    """Every test starts a new session's attempt count."""
    monkeypatch.setattr(mystery, "_ATTEMPTS", mystery.Counter())


@pytest.mark.parametrize("kind", ["diffdrive", "carlike"])
@pytest.mark.parametrize("seed", [0, 7, 2026])
def test_grader_accepts_the_truth_and_rejects_a_wrong_answer(kind, seed):
    robot = MysteryRobot(seed, kind)
    truth = _answers(seed, kind)
    assert grade(robot, **truth).ok
    for name, tol in TOLERANCES[kind].items():
        mystery._ATTEMPTS.clear()
        wrong = dict(truth, **{name: truth[name] * (1 + 2 * tol)})
        verdict = grade(robot, **wrong)
        assert not verdict.ok and name in verdict.message and "attempt 1 " in verdict.message


def test_per_estimate_verdicts_end_after_the_attempt_budget():
    """Unlimited per-estimate verdicts are a bisection oracle: after the budget only pass/fail."""
    robot = MysteryRobot(11)
    truth = _answers(11, "diffdrive")
    wrong = dict(truth, wheel_base=truth["wheel_base"] * 1.01)
    assert not grade(robot, wheel_base=0.5).ok                      # not an attempt: estimates missing
    for attempt in range(1, FEEDBACK_ATTEMPTS + 1):
        verdict = grade(robot, **wrong)
        assert f"attempt {attempt} " in verdict.message and "wheel_base is off" in verdict.message
    late = grade(MysteryRobot(11), **wrong)                         # a new object of the same robot counts on
    assert f"attempt {FEEDBACK_ATTEMPTS + 1} " in late.message and "wheel_base" not in late.message
    assert grade(robot, **truth).ok
    assert grade(MysteryRobot(12), **_answers(12, "diffdrive")).message.startswith("attempt 1 ")


def test_repeated_experiments_differ_and_the_robots_seed_fixes_them():
    a, b = MysteryRobot(3), MysteryRobot(3)
    first, second = a.run_tests([("line", 1.0, 0.1)])[0], a.run_tests([("line", 1.0, 0.1)])[0]
    assert first.mean_percent_error != second.mean_percent_error
    assert b.run_tests([("line", 1.0, 0.1)])[0].mean_percent_error == first.mean_percent_error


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


def _worked_solution(kind):
    """The capstone's worked solution for ``kind``, from its collapsed markdown cell."""
    nb = json.loads(NOTEBOOK.read_text(encoding="utf-8"))
    writes = {"diffdrive": "worked_estimates = ", "carlike": "worked_car_estimates = "}[kind]
    for cell in nb["cells"]:
        text = "".join(cell["source"])
        if cell["cell_type"] == "markdown" and "solution" in cell["metadata"].get("tags", []) and writes in text:
            return re.search(r"```python\n(.*?)```", text, re.S).group(1)
    raise AssertionError(f"no worked solution for {kind} in {NOTEBOOK.name}")


@pytest.mark.parametrize("kind, name", [("diffdrive", "robot"), ("carlike", "car")])
@pytest.mark.parametrize("seed", [2026, 5])
def test_the_worked_solution_passes(kind, seed, name):
    """The capstone's worked solution (not run on Run-All) finds the hidden robot, for more than one seed."""
    namespace = {name: MysteryRobot(seed, kind)}
    exec(_worked_solution(kind), namespace)
    verdict = grade(namespace[name], **namespace["worked_estimates" if kind == "diffdrive" else "worked_car_estimates"])
    assert verdict.ok, verdict.message
