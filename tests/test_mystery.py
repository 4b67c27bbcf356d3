"""The capstone's mystery robot and its grader."""
import json
import re
from pathlib import Path

import numpy as np
import pytest

from odolab.course import mystery
from odolab.course.mystery import FEEDBACK_ATTEMPTS, TOLERANCES, MysteryRobot, _answers, grade
from odolab.experiments import scatter
from odolab.kinematics.geometry import DiffDriveGeometry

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
    assert grade(MysteryRobot(12), **_answers(12, "diffdrive")).message.startswith("self-check, attempt 1 ")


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


def test_the_runner_draws_what_the_hypothesis_predicts_beside_what_was_measured():
    from odolab.course.runner import EXPERIMENTS, ExperimentRunner
    robot = MysteryRobot(2026)
    app = ExperimentRunner(robot, backend="image")
    for experiment in EXPERIMENTS:
        app.experiment.value = experiment
        app.run()
    assert robot.experiments == 3 and len(app.log) == 3
    truth, nominal = mystery._truth(2026, "diffdrive"), robot.nominal
    for name in ("right_wheel_diameter", "left_wheel_diameter", "wheel_base"):   # the truth as the hypothesis
        app.errors[name].value = round((getattr(truth, name) / getattr(nominal, name) - 1) * 100, 2)
    assert robot.experiments == 3                              # sliders never run an experiment
    predicted = {k: a.get_offsets() for k, a in app._predicted.items()}
    measured = {k: a.get_offsets() for k, a in app._points.items()}
    for i, direction in enumerate(("square cw", "square ccw")):   # within the runs' scatter (mm)
        assert np.hypot(*(predicted["square"][i] - measured[direction].mean(0))) < 25
    spin_sd = scatter.stored().of_mean(3)["spin360"] / 3.6                  # a mean of three 360° runs, in %
    assert abs(predicted["spin"][0, 1] - measured["spin"][:, 1].mean()) < 3 * spin_sd
    assert abs(predicted["line"][0, 1] - measured["line"][:, 1].mean()) < 0.2
    app.errors["wheel_base"].value = 0.0                      # a wrong hypothesis misses the spins
    assert abs(app._predicted["spin"].get_offsets()[0, 1] - measured["spin"][:, 1].mean()) > 2.0
    with pytest.raises(ValueError, match="differential-drive MysteryRobot"):
        ExperimentRunner(MysteryRobot(1, "carlike"))


def test_the_car_bench_predicts_the_laps_orientation_errors_from_a_hypothesis():
    from odolab.course.runner import LapRunner
    car = MysteryRobot(2026, "carlike")
    app = LapRunner(car, backend="image")
    app.preview()                                             # nothing measured: nothing predicted
    assert len(app._predicted.get_offsets()) == 0
    app.laps.value = 5
    app.run()
    truth = _answers(2026, "carlike")
    app.errors["E_b"].value = round((truth["E_b"] - 1) * 100, 2)
    app.errors["E_d"].value = round((truth["E_d"] - 1) * 100, 2)
    assert car.experiments == 2                               # the servo's calibration and the laps, once
    predicted = app._predicted.get_offsets()[:, 1]
    measured = [app._points[d].get_offsets()[:, 1] for d in ("cw", "ccw")]
    for p, m in zip(predicted, measured, strict=True):   # the twin neither slips nor scatters: within a degree or so
        assert abs(p - m.mean()) < 1.2 and abs(p) > 2.0
    app.errors["E_b"].value = 0.0            # no tread error: what is left, the wheels' ratio, is the same both ways
    shifted = app._predicted.get_offsets()[:, 1]
    assert abs(shifted[0] - shifted[1]) < 0.01 and abs(predicted[0] - predicted[1]) > 5.0


def test_the_errors_are_drawn_large_enough_that_the_plan_matters():
    """Over many seeds: the wheels' common scale is off by more than the tolerance (a calibration
    without a straight line cannot pass), and the car's errors are where the small-angle method fails.
    """
    for seed in range(300):
        g, n = mystery._truth(seed, "diffdrive"), DiffDriveGeometry()
        common = (g.right_wheel_diameter + g.left_wheel_diameter) / (n.right_wheel_diameter + n.left_wheel_diameter)
        assert 0.005 - 1e-12 <= abs(common - 1) <= 0.015 + 1e-12
        assert 0.03 - 1e-12 <= abs(g.wheel_base / n.wheel_base - 1)
        car = _answers(seed, "carlike")
        assert abs(car["E_b"] - 1) >= 0.025 - 1e-12 and abs(car["E_d"] - 1) >= 0.015 - 1e-12


def test_the_small_angle_method_fails_the_car_task():
    from odolab.experiments.track import calibrate_all
    car = MysteryRobot(3, "carlike")
    found = calibrate_all(car.track(runs=3), car.nominal, 1.5, 0.75)
    assert grade(car, E_b=found["exact"].E_b, E_d=found["exact"].E_d).ok
    assert not grade(car, E_b=found["small_angle"].E_b, E_d=found["small_angle"].E_d).ok
