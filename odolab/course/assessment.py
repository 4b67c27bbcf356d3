"""The capstone graded from the student's own measurements.

A :class:`~odolab.course.mystery.MysteryRobot` writes every experiment to its log. :func:`assess`
grades a submission from that log alone:

1. **The log replays** — every experiment is run again on a fresh robot of the same seed, as the
   same numbered experiment, and must measure exactly what the log says (an edited or invented
   log does not replay, and then nothing scores).  In a graded course the robot must also be the
   student's own: its seed comes from the student id and the course secret (:func:`student_seed`).
2. **The plan** — the differential drive: do the measurements determine every estimate (a model
   of the ideal robot fitted to all of them by least squares; a closed square cannot see the
   wheels' common scale, a line can), and was a fresh experiment run with the estimates as the
   robot's belief (the check the notebook asks for).  The car: laps both ways.
3. **The estimates** — each within its tolerance of the truth *and* of what the student's own
   measurements give (the fit): the truth handed in without the experiments that show it earns nothing.

The fit is the reference method: the differential drive's is the ideal twin
(:func:`~odolab.experiments.diffdrive.ideal_path`: no slip, the robot's own encoder logic) fitted to
every logged square, line and spin; the car's is the exact inversion of the laps' counts and
Stargazer turns (:func:`~odolab.calibration.carlike.exact`).  Both are models of the kit's own
physics, not its internals: they see only what the log holds.
"""
from __future__ import annotations

import hashlib
import hmac
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares

from odolab import tracks
from odolab.calibration import carlike
from odolab.course import mystery
from odolab.experiments.diffdrive import ideal_counts, ideal_path
from odolab.kinematics.geometry import DiffDriveGeometry
from odolab.kinematics.odometry import wrap_angle
from odolab.sensors import INCREMENTS_PER_REV_CAR

EXPERIMENTS = ("run_tests", "umbmark", "track")
SIGMA = {"line": 2e-4, "spin": 5e-4, "square": 2.5e-3}
"""The spread of one experiment's mean reading, relative (line, spin) or per m of side (square)."""
POINTS = {"diffdrive": {"log": 1, "plan": 2, "estimates": 3}, "carlike": {"log": 1, "plan": 1, "estimates": 2}}


def student_seed(secret, student_id):
    """The seed of a student's robot: an HMAC of the student id under the course secret (an int < 2³²)."""
    digest = hmac.new(bytes(secret), f"robot/{student_id}".encode(), hashlib.sha256).digest()
    return int.from_bytes(digest[:4], "big")


def student_id():
    """The student whose submission nbgrader is grading: ``autograded/<student>/<assignment>/`` is where it runs."""
    return Path.cwd().parent.name


@dataclass
class Assessment:
    """Points earned (``points``, of ``max_points``), the fitted reference values and what was found."""

    kind: str
    points: dict = field(default_factory=dict)
    fitted: dict = field(default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def max_points(self):
        """The points each part of this kind of capstone is worth ({part: points})."""
        return POINTS[self.kind]

    def __repr__(self):
        """The score, part by part, and what was found, as the capstone's cell prints it."""
        head = ", ".join(f"{k} {self.points.get(k, 0)}/{v}" for k, v in self.max_points.items())
        return "\n".join([f"capstone ({self.kind}): {head}", *(f"  - {n}" for n in self.notes)])


def replay(robot):
    """The robot's experiments run again on a fresh robot of its seed: its log, or ``None`` with the reason."""
    fresh = mystery.MysteryRobot(robot.seed, robot.kind)
    for entry in robot.log:
        if entry.call not in EXPERIMENTS:
            continue
        fresh.experiments = entry.n - 1
        try:
            getattr(fresh, entry.call)(**entry.args)
        except (TypeError, ValueError) as error:
            return None, f"experiment {entry.n} ({entry.call}) does not run again: {error}"
        if not _same(fresh.log[-1].measured, entry.measured):
            return None, f"experiment {entry.n} ({entry.call}) measures something else when run again"
    return fresh.log, None


def _same(a, b):
    if isinstance(a, str) or isinstance(b, str):
        return a == b
    if isinstance(a, (list, tuple)) and isinstance(b, (list, tuple)):
        return len(a) == len(b) and all(_same(x, y) for x, y in zip(a, b, strict=True))
    try:
        return bool(np.allclose(np.asarray(a, dtype=float), np.asarray(b, dtype=float), rtol=0, atol=1e-12))
    except (TypeError, ValueError):
        return False


# -- the differential drive: the ideal twin fitted to every reading --------------------------

def _readings(log):
    """(kind, program, belief, measured mean, side m or 1) of every logged square, line and spin."""
    out = []
    for entry in log:
        if entry.call == "umbmark":
            side, belief = entry.args["side"], entry.args["nominal"]
            for direction, runs in zip(("cw", "ccw"), entry.measured, strict=True):
                out.append(("square", tracks.square(side, direction), belief, np.mean(runs, axis=0) / side, side))
        elif entry.call == "run_tests":
            for (kind, amount, speed), trials in zip(entry.args["tests"], entry.measured, strict=True):
                program = tracks.line(amount, speed) if kind == "line" else tracks.spin(amount, speed)
                out.append((kind, program, entry.args["nominal"], np.mean([m / o for o, m in trials]), 1.0))
    return out


def _twin_reading(kind, counts, belief, hypothesis, side=1.0):
    true, odometry = ideal_path(counts, hypothesis)[-1], ideal_path(counts, belief)[-1]
    if kind == "square":                               # UMBmark's end point: true − odometry, per m of side
        return (true[:2] - odometry[:2]) / side
    if kind == "line":                                 # the ruler over the odometry
        return np.hypot(*true[:2]) / np.hypot(*odometry[:2])
    return true[2] / odometry[2]                       # the protractor over the odometry


def fit_diffdrive(log, nominal=DiffDriveGeometry()):
    """The geometry that explains every logged reading, and each length's standard error (m), as dicts."""
    readings = _readings(log)
    if not readings:
        return {}, {}
    counts = [ideal_counts(program, nominal=belief) for _, program, belief, _, _ in readings]

    def geometry(p):
        return DiffDriveGeometry(nominal.right_wheel_diameter * (1 + p[0]), nominal.left_wheel_diameter * (1 + p[1]),
                                 nominal.wheel_base * (1 + p[2]))

    def residuals(p):
        g = geometry(p)
        return np.concatenate([np.atleast_1d((_twin_reading(k, c, b, g, s) - m) / SIGMA[k])
                               for (k, _, b, m, s), c in zip(readings, counts, strict=True)])

    fit = least_squares(residuals, np.zeros(3), x_scale=0.01, diff_step=1e-6)
    best = geometry(fit.x)
    names = ("right_wheel_diameter", "left_wheel_diameter", "wheel_base")
    scale = np.array([nominal.right_wheel_diameter, nominal.left_wheel_diameter, nominal.wheel_base])
    s = np.linalg.svd(fit.jac, compute_uv=False)
    if s.size < 3 or s[-1] < 1e-8 * s[0]:
        spread = np.full(3, np.inf)
    else:
        spread = np.sqrt(np.diag(np.linalg.pinv(fit.jac.T @ fit.jac))) * scale
    return ({n: getattr(best, n) for n in names}, dict(zip(names, spread, strict=True)))


# -- the car: the exact inversion of its laps ------------------------------------------------

def fit_carlike(log, nominal=None):
    """E_b and E_d by the exact inversion of every logged lap (counts, Stargazer turns), as a dict."""
    laps = [lap for entry in log if entry.call == "track" for lap in entry.measured]
    by = {d: [lap for lap in laps if lap[0] == d] for d in ("cw", "ccw")}
    if not by["cw"] or not by["ccw"]:
        return {}
    nominal = nominal or mystery.MysteryRobot(0, "carlike").nominal
    counts, turns = {}, {}
    for d, rows in by.items():
        counts[d] = np.mean([row[1] for row in rows], axis=0)
        turn = np.mean([wrap_angle(row[3][2] - row[2][2]) for row in rows])
        turns[d] = turn + (-2 * np.pi if d == "cw" else 2 * np.pi)      # one lap: a full turn each way
    found = carlike.exact(counts["cw"], counts["ccw"], turns["cw"], turns["ccw"], INCREMENTS_PER_REV_CAR, nominal)
    return {"E_b": found.E_b, "E_d": found.E_d}


# -- the grade ---------------------------------------------------------------------------------

def assess(robot, estimates, *, seed=None):
    """Grade ``estimates`` (a dict, as :func:`~odolab.course.mystery.grade` takes) of ``robot`` from its log.

    ``seed``: the seed the robot must have (a graded course's :func:`student_seed`); ``None`` in self-study.
    """
    kind = robot.kind
    result = Assessment(kind, {k: 0 for k in POINTS[kind]})
    if seed is not None and robot.seed != seed:
        result.notes.append("this is not your robot: use the seed your teacher gave you")
        return result
    log, problem = replay(robot)
    if log is None:
        result.notes.append(f"the log does not replay: {problem}")
        return result
    estimates = estimates if isinstance(estimates, dict) else {}
    ran = [e for e in log if e.call in EXPERIMENTS]
    checks = [e for e in ran if "nominal" in e.args and _believes(e.args["nominal"], estimates)]
    calibrating = [e for e in ran if not any(e is c for c in checks)]   # a check of the estimates is no calibration
    if not calibrating:
        result.notes.append("no experiment was run to calibrate the robot")
        return result
    result.points["log"] = 1
    result.notes.append(f"the log replays: {len(ran)} experiments ({len(checks)} with your estimates as belief), "
                        f"{sum(e.call == 'grade' for e in robot.log)} graded attempts")
    tolerances = mystery.TOLERANCES[kind]
    if kind == "diffdrive":
        fitted, spread = fit_diffdrive(calibrating)
        determined = bool(fitted) and all(spread[n] * 2 <= tolerances[n] * fitted[n] for n in tolerances)
        result.points["plan"] += determined
        result.notes.append("your measurements determine every length" if determined else
                            "your measurements do not determine every length (what does a square not see?)")
        result.points["plan"] += bool(checks) and determined
        result.notes.append("you checked your estimates on a fresh experiment" if checks else
                            "no experiment was run with your estimates as the robot's belief")
    else:
        fitted = fit_carlike(ran)
        determined = bool(fitted)
        result.points["plan"] += determined
        result.notes.append("laps both ways" if determined else "the laps do not go both ways")
    result.fitted = fitted
    truth = mystery._answers(robot.seed, kind)
    for name, tolerance in tolerances.items():
        value = estimates.get(name)
        if value is None or not determined or not np.isfinite(value):
            continue
        right = abs(value / truth[name] - 1) <= tolerance
        consistent = abs(value / fitted[name] - 1) <= tolerance
        result.points["estimates"] += right and consistent
        result.notes.append(f"{name}: " + ("within tolerance, and what your measurements say" if right and consistent
                                           else "not what your measurements say" if not consistent
                                           else "what your measurements say, but off"))
    return result


def _believes(belief, estimates):
    try:
        return all(np.isclose(getattr(belief, name), float(estimates[name]), rtol=1e-9, atol=0)
                   for name in ("right_wheel_diameter", "left_wheel_diameter", "wheel_base"))
    except (KeyError, TypeError, ValueError, AttributeError):
        return False
