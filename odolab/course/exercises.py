"""Check functions for the notebooks' exercises: right or wrong, and why.

Each returns a :class:`Check` that prints as one line, so a learner sees the
verdict, and that a notebook can ``assert`` on (``check.ok``).
"""
from __future__ import annotations

import functools
import math
import re
from dataclasses import dataclass

from odolab.calibration import twincat
from odolab.kinematics.geometry import scale_factor
from odolab.sensors import INCREMENTS_PER_REV_TWINCAT


@dataclass(frozen=True)
class Check:
    """The verdict on an answer: ``ok`` and a sentence saying why."""

    ok: bool
    message: str

    def __repr__(self):
        """The verdict as the learner reads it: ✅ or ❌ and the sentence."""
        return ("✅ Right: " if self.ok else "❌ Not yet: ") + self.message

    def __bool__(self):
        """Whether the answer is right (``assert check_…(answer)`` passes on a right one)."""
        return self.ok


UNANSWERED = "not answered yet"
"""How every check's verdict on a ``None`` answer begins."""


def answer_required(check):
    """A check that says "not answered yet" while the answer is still ``None``."""
    @functools.wraps(check)
    def wrapped(answer, *args):
        if answer is None:
            return Check(False, f"{UNANSWERED}: replace None with your answer and run the cell again.")
        return check(answer, *args)
    return wrapped


def your_prediction(prediction):
    """The line that puts a learner's prediction (a "Predict:" prompt's ``my_prediction``) above its answer.

    >>> your_prediction("less than 1 mm")
    'You predicted: less than 1 mm. What happened:'
    """
    if prediction is None or not str(prediction).strip():
        return ("You wrote no prediction: write one in the cell above (my_prediction = ...) before you run "
                "this cell; a result is worth most against what you expected.")
    return f"You predicted: {prediction}. What happened:"


def _number(answer, name):
    if answer is None:
        return None, Check(False, f"{UNANSWERED}: set {name} to a number.")
    try:
        value = float(answer)
    except (TypeError, ValueError):
        return None, Check(False, f"{name} should be a number, got {answer!r}.")
    if not math.isfinite(value):
        return None, Check(False, f"{name} should be a finite number, got {answer!r}.")
    return value, None


def normal_word(answer):
    """A short text answer in one form: lower case, trimmed, spaces and hyphens as ``_``,
    and the parts of a pair (``+``) or a ratio (``/``) in a fixed order, so ``"HR + FL"`` is
    ``"fl+hr"`` and ``"D/b"`` is ``"b/d"``.

    >>> normal_word(" Right "), normal_word("HR + FL"), normal_word("D/b"), normal_word("small-angle")
    ('right', 'fl+hr', 'b/d', 'small_angle')
    """
    text = re.sub(r"[\s\-]+", "_", str(answer).strip().lower())
    for sign in "+/":
        if sign in text:
            text = sign.join(sorted(part.strip("_") for part in text.split(sign)))
    return text


def _word(answer, choices):
    """``answer`` normalised (:func:`normal_word`) if it is one of ``choices`` (normalised), else None."""
    word = normal_word(answer)
    return word if word in {normal_word(c) for c in choices} else None


def _close(value, truth, tolerance, what, unit, hint):
    if abs(value - truth) <= tolerance:
        return Check(True, f"{what} is {truth:.6g} {unit} (you said {value:.6g}).")
    return Check(False, f"{what} is not {value:.6g} {unit}. {hint}")


def check_increments_per_metre(answer):
    """Check the answer to: how many encoder increments does 1 m of wheel travel give (100 mm wheel)."""
    value, problem = _number(answer, "increments_per_metre")
    if problem is not None:
        return problem
    truth = 1.0 / scale_factor(0.100, INCREMENTS_PER_REV_TWINCAT)
    return _close(value, truth, 1.0, "1 m of travel", "increments",
                  "Divide 1 m by the scale factor SF = π·D / 20480 (Eq. 14).")


@answer_required
def check_curving_wheel(answer):
    """Check the answer to: which wheel must be larger for the robot to curve left when driving 'straight'."""
    if _word(answer, ("right",)):
        return Check(True, "a larger right wheel travels further per turn, so the robot "
                           "turns toward the smaller, left wheel: it curves left.")
    return Check(False, "think about which wheel travels further for the same number of "
                        "increments, and which way that turns the robot (answer 'right' or 'left').")


def check_corrected_scale_factor(answer_mm_per_inc, percent_error):
    """Eq. (15) for a line test whose mean %Error is ``percent_error`` (in %)."""
    value, problem = _number(answer_mm_per_inc, "sf_corrected")
    if problem is not None:
        return problem
    truth = twincat.corrected_scale_factor(scale_factor(0.100, INCREMENTS_PER_REV_TWINCAT),
                                           percent_error / 100) * 1000
    return _close(value, truth, 1e-6 * truth, "the corrected scale factor", "mm/increment",   # 1 ppm: SF·(1 − e) fails
                  "Eq. (15) exactly: SF / (1 + %Error), with %Error as a fraction (−1 % is −0.01), "
                  "from sf_mm itself (its print is rounded) and your robot's table, not the paper's.")


def check_corrected_wheel_base(answer_mm, wheel_base_mm, percent_error):
    """Eq. (16) for a spin test whose mean %Error is ``percent_error`` (in %)."""
    value, problem = _number(answer_mm, "b_corrected")
    if problem is not None:
        return problem
    truth = twincat.corrected_wheel_base(wheel_base_mm / 1000, percent_error / 100) * 1000
    return _close(value, truth, 0.005, "the corrected wheel base", "mm",
                  "Eq. (16): B · (1 + %Error), with %Error as a fraction.")


def check_alpha_from_table1(answer_deg):
    """Eq. (8) on the paper's Table 1: α (°) from θ_CW = −74.8° and θ_CCW = −49.2°."""
    value, problem = _number(answer_deg, "alpha_deg")
    if problem is not None:
        return problem
    return _close(value, (-74.8 - -49.2) / -4, 0.01, "α", "°",
                  "Eq. (8): α = (θ_CW − θ_CCW) / (−4).")


def check_straight_for_eq2(answer_m, radius_m):
    """Check the answer to: for which straight length S does Lee's γ = (π/2)·β (Eq. 2) hold on a track of radius ρ."""
    value, problem = _number(answer_m, "straight_m")
    if problem is not None:
        return problem
    return _close(value, 2 * radius_m, 1e-6, "the straight length for Eq. (2)", "m",
                  "β builds up over a straight of length S, γ over a semicircle of length πρ, "
                  "both at the same rate per metre: γ/β = πρ/S.")


@answer_required
def check_method_for_large_errors(answer):
    """Check the answer to: which method still recovers E_b and E_d when the errors are large (8 %)."""
    if (word := _word(answer, ("exact", "least_squares", "least squares"))):
        return Check(True, f"'{word}' uses no small-angle approximation, so its error does not "
                           "grow with the size of the systematic error.")
    return Check(False, "look at the sweep: which curves stay flat as the injected error grows? "
                        "(answer 'small_angle', 'paper', 'exact' or 'least_squares')")


@answer_required
def check_what_agrees(answer):
    """Check the answer to: across datasets recorded with wrong nominal values, which UMBmark estimate agrees."""
    if _word(answer, ("b/D", "wheel_base/diameter", "wheel base/diameter", "ratio")):
        return Check(True, "a square only sees angles, and angles depend on wheel travel over wheel "
                           "base: D/b. The common scale needs a distance, i.e. a straight-line test.")
    return Check(False, "compare the wheel bases, the diameters, and the wheel base divided by the "
                        "mean diameter across the three datasets (answer 'b', 'D' or 'b/D').")


@answer_required
def check_support_pair(answer):
    """Check the answer to: paw heights FL −121, FR −112, HL −118, HR −119 mm; which diagonal pair carries the robot."""
    word = _word(answer, ("FL+HR", "FR+HL"))
    if word is None:
        return Check(False, f"answer with a diagonal pair, 'FL+HR' or 'FR+HL' (got {answer!r}).")
    if word == normal_word("FL+HR"):
        return Check(True, "FL + HR sum to −240 mm, FR + HL to −230 mm: FL lies 10 mm below the "
                           "plane of the other three, so FL and its diagonal partner carry the robot.")
    return Check(False, "add the heights of each diagonal pair (or put a plane through three paws and "
                        "look where the fourth lies): which pair reaches lower?")


def check_table2_error_rate(answer):
    """The error rate of MBO in Table 2's first row, from measured (2050, 90, 5) and MBO (2046, −58, −2.7)."""
    from odolab.calibration.mbo import WEIGHTS, combined_error
    value, problem = _number(answer, "answer")
    if problem is not None:
        return problem
    truth = combined_error((2050, 90, 5), (2046, -58, -2.7)) / math.hypot(*(v * w for v, w in
                                                                             zip((2050, 90, 5), WEIGHTS, strict=True)))
    return _close(value, truth, 5e-5, "the error rate", "",
                  "‖(Δx, Δy, 10·Δθ)‖ divided by ‖(x, y, 10·θ)‖ of the measurement (not of MBO's estimate), "
                  "in mm and degrees, to four digits.")


@answer_required
def check_leg_error_direction(answer):
    """Check the answer to: true lower legs 8 % longer than nominal; does MBO with nominal legs
    under- or overestimate.
    """
    word = _word(answer, ("under", "over", "underestimate", "overestimate", "underestimates", "overestimates"))
    if word is None:
        return Check(False, f"answer 'under' or 'over' (got {answer!r}).")
    if word.startswith("under"):
        return Check(True, "the same joint swing moves a longer paw farther: the robot walks farther "
                           "than the nominal legs say.")
    return Check(False, "follow one step: the same joint swing, a longer leg. Does the paw's stroke get "
                        "longer or shorter than the one MBO computes from the nominal legs?")
