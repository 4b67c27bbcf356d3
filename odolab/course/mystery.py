"""The capstone: a robot with hidden systematic errors, and a grader.

``MysteryRobot(seed, kind)`` is a differential-drive robot (``kind="diffdrive"``)
or a car (``kind="carlike"``) whose true geometry is drawn from the seed the
learner chooses.  The object keeps only the seed and the kind: the truth is
drawn afresh, from a salted generator, inside each experiment, so no attribute
of the robot holds the answer.  Experiments return only what a lab measures
(odometry, ruler and protractor readings, UMBmark end points, Stargazer poses);
:func:`grade` compares the learner's estimates with the hidden truth.
"""
from __future__ import annotations

import numpy as np

from odolab._validate import check_finite, check_seed
from odolab.course.exercises import Check
from odolab.experiments.diffdrive import run_tests, square_errors
from odolab.experiments.track import steering_calibration, track_runs
from odolab.kinematics.geometry import CarGeometry, DiffDriveGeometry
from odolab.robots.carlike import Steering

KINDS = ("diffdrive", "carlike")
TOLERANCES = {"diffdrive": {"right_wheel_diameter": 0.002, "left_wheel_diameter": 0.002, "wheel_base": 0.003},
              "carlike": {"E_b": 0.003, "E_d": 0.003}}
"""Largest relative error of each estimate that passes (0.002 = 0.2 %)."""
_SALT = 0x0D0_1AB


def _truth(seed, kind):
    """The hidden geometry of robot ``seed`` (drawn, never stored)."""
    rng = np.random.default_rng([seed, _SALT, KINDS.index(kind)])
    if kind == "diffdrive":
        n = DiffDriveGeometry()
        right, left, base = rng.uniform([-0.02, -0.02, -0.04], [0.02, 0.02, 0.04])
        return DiffDriveGeometry(n.right_wheel_diameter * (1 + right), n.left_wheel_diameter * (1 + left),
                                 n.wheel_base * (1 + base))
    e_b, e_d = rng.uniform([0.96, 0.97], [1.04, 1.03])
    return CarGeometry().with_errors(float(e_b), float(e_d))


def _answers(seed, kind):
    true = _truth(seed, kind)
    if kind == "diffdrive":
        return {"right_wheel_diameter": true.right_wheel_diameter, "left_wheel_diameter": true.left_wheel_diameter,
                "wheel_base": true.wheel_base}
    n = CarGeometry()
    return {"E_b": true.tread / n.tread, "E_d": true.right_wheel_diameter / true.left_wheel_diameter}


class MysteryRobot:
    """A robot of hidden geometry, drawn from ``seed`` (an integer ≥ 0).

    ``kind`` is ``"diffdrive"`` or ``"carlike"``; :attr:`nominal` is what its
    data sheet says (and what its odometry uses unless told otherwise).
    """

    def __init__(self, seed, kind="diffdrive"):
        check_seed(seed)
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {KINDS}, got {kind!r}")
        self.seed, self.kind = int(seed), kind
        self.nominal = DiffDriveGeometry() if kind == "diffdrive" else CarGeometry()

    def __repr__(self):
        return f"MysteryRobot(seed={self.seed}, kind={self.kind!r})"

    def _need(self, kind):
        if self.kind != kind:
            raise ValueError(f"this experiment needs a {kind} robot; this one is {self.kind!r}")

    def run_tests(self, tests, runs=3, nominal=None, progress=False):
        """Line and spin tests (differential drive): see :func:`odolab.experiments.run_tests`.

        ``tests`` are ``("line", length_m, speed_mps)`` or ``("spin", angle_rad, rate_radps)``;
        the results hold the odometry and the ruler's or protractor's reading of each run.
        """
        self._need("diffdrive")
        return run_tests(tests, nominal or self.nominal, _truth(self.seed, self.kind), runs=runs,
                         seed=self.seed, progress=progress)

    def umbmark(self, side=2.0, runs=3, nominal=None, progress=False):
        """UMBmark squares (differential drive): end-point errors (true − odometry) of the CW
        and the CCW runs, arrays (runs, 2) in m, in each run's start frame."""
        self._need("diffdrive")
        cw, ccw, _ = square_errors(nominal or self.nominal, _truth(self.seed, self.kind), side, runs,
                                   seed=self.seed + 1, progress=progress)
        return cw, ccw

    def track(self, runs=10, straight=1.5, radius=0.75, progress=False):
        """Laps of the stadium track each way (car): :class:`~odolab.experiments.track.TrackRun`\\ s
        with their Stargazer readings, after the steering servo's calibration."""
        self._need("carlike")
        true = _truth(self.seed, self.kind)
        fit = steering_calibration(Steering(), self.nominal, true, seed=self.seed)
        return track_runs(true, self.nominal, belief=fit.belief, straight=straight, radius=radius,
                          runs=runs, seed=self.seed + 1, progress=progress)


def grade(robot, **estimates):
    """Grade estimates of a :class:`MysteryRobot`'s hidden geometry.

    Differential drive: ``right_wheel_diameter``, ``left_wheel_diameter`` and
    ``wheel_base`` in m.  Car: ``E_b`` (true tread / nominal) and ``E_d`` (D_R / D_L).
    Each passes within :data:`TOLERANCES`; the verdict says which did not.
    """
    if not isinstance(robot, MysteryRobot):
        raise ValueError(f"robot must be a MysteryRobot, got {robot!r}")
    tolerances = TOLERANCES[robot.kind]
    missing = sorted(set(tolerances) - set(estimates))
    extra = sorted(set(estimates) - set(tolerances))
    if missing or extra:
        return Check(False, f"give exactly {sorted(tolerances)}" + (f"; missing {missing}" if missing else "")
                     + (f"; unknown {extra}" if extra else "") + ".")
    truth = _answers(robot.seed, robot.kind)
    wrong = []
    for name, tol in tolerances.items():
        value = check_finite(name, estimates[name])
        if abs(value / truth[name] - 1) > tol:
            wrong.append(f"{name} is off by more than {tol:.1%}")
    if wrong:
        return Check(False, "; ".join(wrong) + ". Which experiment would see that error better?")
    return Check(True, "every estimate is within tolerance: " + ", ".join(
        f"{n} {estimates[n]:.6g} (true {truth[n]:.6g})" for n in tolerances) + ".")
