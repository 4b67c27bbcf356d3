"""The function exercises' checks: a right implementation passes, a wrong one fails naming its case."""
import re

import numpy as np
import pytest

import odolab.calibration.twincat
from odolab.calibration import carlike, recorded, twincat
from odolab.course import function_checks as fc
from odolab.kinematics import legs
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.kinematics.odometry import step
from odolab.recordings.datasets import fetch
from odolab.recordings.optiodom import read_dataset


def pose_update(pose, counts_right, counts_left, metres_per_increment, wheel_base):
    """The arc update written out as a learner would (Eqs. 5–10)."""
    x, y, th = pose
    d_r, d_l = counts_right * metres_per_increment, counts_left * metres_per_increment
    dx, dth = (d_r + d_l) / 2, (d_r - d_l) / wheel_base
    d = dx if dth == 0 else dx * np.sin(dth / 2) / (dth / 2)
    return x + d * np.cos(th + dth / 2), y + d * np.sin(th + dth / 2), th + dth


def corrections(sf, wheel_base, line_error, spin_error):
    return sf / (1 + line_error), wheel_base * (1 + spin_error)


def rescale(d_right, d_left, wheel_base, line_error):
    return tuple(x / (1 + line_error) for x in (d_right, d_left, wheel_base))


def umbmark(x_cw, x_ccw, side, wheel_base):
    alpha, beta = (x_cw + x_ccw) / (-4 * side), (x_cw - x_ccw) / (-4 * side)
    if beta == 0:
        return (np.pi / 2) / (np.pi / 2 - alpha), 1.0
    r = (side / 2) / np.sin(beta / 2)
    return (np.pi / 2) / (np.pi / 2 - alpha), (r + wheel_base / 2) / (r - wheel_base / 2)


def exact_inversion(counts_cw, counts_ccw, turn_cw, turn_ccw, increments_per_rev, mean_diameter):
    a = np.pi / increments_per_rev * np.array([[counts_cw[0], -counts_cw[1]], [counts_ccw[0], -counts_ccw[1]]])
    x, y = np.linalg.solve(a, [turn_cw, turn_ccw])
    b = 2 * mean_diameter / (x + y)
    return x * b, y * b, b


def support_pair(paws):
    a, u, v = paws[1], paws[2] - paws[1], paws[3] - paws[1]
    n = np.cross(u, v)
    return 0 if np.dot(paws[0] - a, n) * np.sign(n[2]) < 0 else 1


def stance_step(fore_before, hind_before, fore_after, hind_after):
    f0, h0, f1, h1 = map(np.asarray, (fore_before, hind_before, fore_after, hind_after))
    dx, dy = ((f0 - f1) + (h0 - h1)) / 2
    before, c = f0 - h0, f1 - h1
    return dx, dy, np.arctan2(c[0] * before[1] - c[1] * before[0], c @ before)


RIGHT = [(fc.check_pose_update, pose_update), (fc.check_corrections, corrections), (fc.check_umbmark, umbmark),
         (fc.check_rescale, rescale),
         (fc.check_exact_inversion, exact_inversion), (fc.check_support_pair_rule, support_pair),
         (fc.check_stance_step, stance_step)]


@pytest.mark.parametrize("check, fn", RIGHT, ids=[f.__name__ for _, f in RIGHT])
def test_an_independent_implementation_passes(check, fn):
    verdict = check(fn)
    assert verdict.ok, verdict.message


@pytest.mark.parametrize("check, fn", RIGHT, ids=[f.__name__ for _, f in RIGHT])
def test_an_unanswered_body_says_not_answered_yet(check, fn):
    def stub(*args):
        ...
    verdict = check(stub)
    assert not verdict.ok and "not answered yet" in verdict.message


def test_degrees_for_radians_fails_naming_the_case():
    def in_degrees(pose, r, left, sf, b):
        x, y, th = pose_update(pose, r, left, sf, b)
        return x, y, np.degrees(th)
    verdict = fc.check_pose_update(in_degrees)
    assert not verdict.ok and "case 'a straight line (equal counts)'" in verdict.message
    assert "expected" in verdict.message and "got" in verdict.message


def test_a_flipped_sign_fails_naming_the_case():
    def flipped(x_cw, x_ccw, side, b):
        return umbmark(x_cw, -x_ccw, side, b)
    verdict = fc.check_umbmark(flipped)
    assert not verdict.ok and "case 'only the wheel base wrong" in verdict.message
    verdict = fc.check_corrections(lambda sf, b, line, spin: (sf * (1 + line), b * (1 + spin)))
    assert not verdict.ok and "the paper's line and spin" in verdict.message


def test_the_straight_line_case_catches_a_division_by_zero():
    def no_straight_case(pose, r, left, sf, b):
        x, y, th = pose
        dx, dth = (r + left) * sf / 2, (r - left) * sf / b
        rad = dx / dth
        return (x + rad * (np.sin(th + dth) - np.sin(th)), y - rad * (np.cos(th + dth) - np.cos(th)), th + dth)
    with np.errstate(divide="ignore", invalid="ignore"):
        verdict = fc.check_pose_update(no_straight_case)
    assert not verdict.ok and "a straight line" in verdict.message


def test_an_exception_is_a_verdict_not_a_traceback():
    verdict = fc.check_support_pair_rule(lambda paws: paws[7])
    assert not verdict.ok and "raised IndexError" in verdict.message
    assert not fc.check_stance_step("not a function").ok


def test_the_hidden_cases_do_not_depend_on_the_learners_seed():
    np.random.seed(123)
    first = [c.expected for c in fc.pose_update_cases()]
    np.random.seed(7)
    assert np.array_equal(first, [c.expected for c in fc.pose_update_cases()])


def test_the_residual_check_on_a_real_log():
    dataset = read_dataset(fetch("diff/square/230620202042"))
    def residuals(p, runs, metadata):
        d = metadata.wheel_diameters
        g = recorded.LogGeometry((d[0] * p[0], d[1] * p[1]), metadata.wheel_base * p[2])
        return recorded.final_errors(runs, metadata, g).ravel()
    assert fc.check_residuals(residuals, dataset).ok
    wrong = fc.check_residuals(lambda p, runs, m: -residuals(p, runs, m), dataset)
    assert not wrong.ok and "case 'no correction" in wrong.message

    def in_the_world_frame(p, runs, metadata):
        d = metadata.wheel_diameters
        g = recorded.LogGeometry((d[0] * p[0], d[1] * p[1]), metadata.wheel_base * p[2])
        return np.array([run.pose[-1, :2] - recorded.dead_reckon(run, metadata, g)[-1, :2] for run in runs]).ravel()
    verdict = fc.check_residuals(in_the_world_frame, dataset)
    assert not verdict.ok and "turned by 90°" in verdict.message


def _kit_umbmark(x_cw, x_ccw, side, b):
    from odolab.calibration.umbmark import umbmark as kit  # an import inside the function
    found = kit([(x_cw, 0.0)], [(x_ccw, 0.0)], side, DiffDriveGeometry(wheel_base=b))
    return found.E_b, found.E_d


def _kit_stance(f0, h0, f1, h1):
    dx, dy, rot, _ = legs.stance_increments((np.array([f0[0], f1[0]]), np.array([f0[1], f1[1]])),
                                           (np.array([h0[0], h1[0]]), np.array([h0[1], h1[1]])))
    return dx[0], dy[0], rot[0]


SHORTCUTS = [
    (fc.check_pose_update, lambda pose, r, left, sf, b: step(pose, r * sf, left * sf, b, "arc")),   # an alias
    (fc.check_corrections, lambda sf, b, line, spin: (twincat.corrected_scale_factor(sf, line),
                                                      twincat.corrected_wheel_base(b, spin))),
    (fc.check_rescale, lambda dr, dl, b, e: (lambda g: (g.right_wheel_diameter, g.left_wheel_diameter, g.wheel_base))(
        odolab.calibration.twincat.rescaled(DiffDriveGeometry(dr, dl, b), e))),                    # a full path
    (fc.check_umbmark, _kit_umbmark),
    (fc.check_exact_inversion, carlike.solve_headings),                                              # the kit's own
    (fc.check_support_pair_rule, lambda paws: legs.support_pair(paws)),
    (fc.check_stance_step, _kit_stance)]


@pytest.mark.parametrize("check, fn", SHORTCUTS, ids=[c.__name__ for c, _ in SHORTCUTS])
def test_a_call_to_the_kits_own_solution_fails_and_says_so(check, fn):
    verdict = check(fn)
    assert not verdict.ok and "calls the kit's own" in verdict.message, verdict


@pytest.mark.parametrize("check, fn", RIGHT, ids=[f.__name__ for _, f in RIGHT])
def test_a_salt_draws_other_hidden_cases_that_a_right_answer_passes(check, fn):
    assert check(fn, salt=12345).ok
    cases = getattr(fc, check.__name__.removeprefix("check_").replace("_rule", "") + "_cases")
    assert repr(cases(12345)[-1].args) != repr(cases()[-1].args)


def test_a_near_miss_shows_the_digits_that_differ_and_the_difference():
    def nearly(pose, r, left, sf, b):
        x, y, th = pose_update(pose, r, left, sf, b)
        return x + 3e-9, y, th
    verdict = fc.check_pose_update(nearly)
    expected, got = (re.search(rf"{w} \[([^\]]*)\]", verdict.message).group(1) for w in ("expected", "got"))
    assert not verdict.ok and expected != got and "difference [" in verdict.message and "3e-09" in verdict.message


def test_a_body_without_return_says_it_returned_none():
    def forgot_return(pose, r, left, sf, b):
        x, y, th = pose_update(pose, r, left, sf, b)          # noqa: F841 (the learner's bug)
    verdict = fc.check_pose_update(forgot_return)
    assert not verdict.ok and "returned None" in verdict.message and "not answered yet" not in verdict.message


def _no_flip(paws):
    fl, fr, hl, hr = np.asarray(paws, dtype=float)
    return 0 if (fl - fr) @ np.cross(hl - fr, hr - fr) < 0 else 1


def _diagonal_sums(paws):
    z = np.asarray(paws, dtype=float)[:, 2]
    return 0 if z[0] + z[3] < z[1] + z[2] else 1


def _lowest_paw(paws):
    return 0 if int(np.argmin(np.asarray(paws, dtype=float)[:, 2])) in (0, 3) else 1


@pytest.mark.parametrize("rule, case", [(_no_flip, "crossed"), (_diagonal_sums, "long stride"),
                                        (_lowest_paw, "rolled")])
def test_a_look_alike_of_the_plane_rule_fails_on_the_stance_that_tells_them_apart(rule, case):
    verdict = fc.check_support_pair_rule(rule)
    assert not verdict.ok and case in verdict.message
