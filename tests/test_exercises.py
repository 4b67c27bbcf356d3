"""The notebooks' check functions accept right answers and reject wrong ones."""
import numpy as np
import pytest

from odolab.course import exercises as ex
from odolab.kinematics.geometry import scale_factor
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT


@pytest.mark.parametrize("bad", [None, "many", float("nan"), 1000.0])
def test_increments_per_metre(bad):
    assert ex.check_increments_per_metre(1 / scale_factor(0.1, INCREMENTS_PER_REV_TWINCAT)).ok
    result = ex.check_increments_per_metre(bad)
    assert not result.ok and "Not yet" in repr(result)


def test_curving_wheel():
    assert ex.check_curving_wheel("right").ok
    assert not ex.check_curving_wheel("left").ok
    assert not ex.check_curving_wheel(None).ok


def test_corrected_scale_factor_and_wheel_base():
    sf = np.pi * 100 / 20480                                                        # mm per increment, Eq. (14)
    assert ex.check_corrected_scale_factor(sf / (1 - 0.0102), -1.02).ok
    assert not ex.check_corrected_scale_factor(sf * (1 - 0.0102), -1.02).ok
    assert ex.check_corrected_wheel_base(550 * (1 - 0.0084), 550.0, -0.84).ok
    assert not ex.check_corrected_wheel_base(550 / (1 - 0.0084), 550.0, -0.84).ok
    assert not ex.check_corrected_wheel_base(None, 550.0, -0.84).ok


def test_the_scale_factor_check_refuses_first_order_and_the_papers_printed_figure():
    sf = np.pi * 100 / 20480
    assert not ex.check_corrected_scale_factor(sf * (1 - 0.003), 0.3).ok          # first order, a 0.3 % robot
    assert ex.check_corrected_scale_factor(sf / (1 + 0.003), 0.3).ok
    assert not ex.check_corrected_scale_factor(0.015498, -1.0127).ok              # the paper's, for another table


def test_the_error_rate_check_refuses_the_estimates_denominator():
    import math
    measured, mbo = (2050, 90, 5), (2046, -58, -2.7)
    gap = math.hypot(*((a - b) * w for a, b, w in zip(measured, mbo, (1, 1, 10), strict=True)))
    assert ex.check_table2_error_rate(gap / math.hypot(2050, 90, 50)).ok
    assert not ex.check_table2_error_rate(gap / math.hypot(2046, -58, -27)).ok    # 0.0815: MBO's norm
    assert not ex.check_table2_error_rate(0.081).ok                               # the paper's rounded rate


def test_every_unanswered_exercise_says_not_answered_yet():
    from odolab.course import exercises
    checks = [getattr(exercises, n) for n in dir(exercises) if n.startswith("check_")]
    assert len(checks) >= 10
    for check in checks:
        extra = {"check_corrected_scale_factor": (-1.0,), "check_corrected_wheel_base": (550.0, 0.3),
                 "check_straight_for_eq2": (0.75,)}.get(check.__name__, ())
        verdict = check(None, *extra)
        assert not verdict.ok and exercises.UNANSWERED in verdict.message, check.__name__


@pytest.mark.parametrize(("check", "forms"), [
    (ex.check_curving_wheel, ["right", "Right", "right ", " RIGHT"]),
    (ex.check_what_agrees, ["b/D", "D/b", "d / b", "ratio"]),
    (ex.check_support_pair, ["FL+HR", "HR+FL", "fl + hr", "HR + FL"]),
    (ex.check_leg_error_direction, ["under", "Under", "underestimates", " under"]),
    (ex.check_method_for_large_errors, ["exact", "Exact", "least squares", "least_squares", "Least-Squares"]),
])
def test_a_right_answer_passes_in_any_form(check, forms):
    for form in forms:
        assert check(form).ok, (form, check(form))


def test_a_wrong_answer_is_not_told_the_right_one():
    pair = ex.check_support_pair("FR+HL")
    assert not pair.ok and not any(p in pair.message for p in ("FL", "HR", "−240"))
    direction = ex.check_leg_error_direction("over")
    assert not direction.ok and "under" not in direction.message.lower()
